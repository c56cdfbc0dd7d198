"""examples/python/ runs, on short settings."""

import os
import pathlib
import subprocess
import sys

import pytest

from conftest import DEFAULT_LOG_SHA256, sha256


def run(source_dir, name, *args, cwd=None):
    done = subprocess.run([sys.executable, str(source_dir / "examples" / "python" / name), *args],
                          capture_output=True, text=True, env=os.environ, cwd=cwd, timeout=250)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_tour_learns(source_dir):
    out = run(source_dir, "tour.py", "150")
    first, last = [float(line.split()[-1]) for line in out.splitlines() if "reward" in line][::2]
    assert last > 2 * first  # the square (about 1.2) towards the optimum (about 5.5)


def test_mock_learning_resumes_to_wpg_learns_log(source_dir, tmp_path):
    log = str(tmp_path / "log.csv")
    run(source_dir, "mock_learning.py", "--log", log, "--trials", "120")
    run(source_dir, "mock_learning.py", "--log", log, "--resume")
    assert sha256(log) == DEFAULT_LOG_SHA256


def test_rig_stub_runs_against_mock_plate(source_dir):
    assert run(source_dir, "rig_stub.py", "20").startswith("20 trials, 20 ok")


def test_fig4_curves_draws(source_dir, tmp_path):
    run(source_dir, "fig4_curves.py", str(tmp_path / "fig4.png"), "500")
    assert (tmp_path / "fig4.png").stat().st_size > 10000
