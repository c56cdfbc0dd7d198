"""Shared fixtures of the pytest suite of the Python package (ctest -R python.)."""

import hashlib
import os
import pathlib

import pytest

import wpg

# The SHA-256 of `wpg-learn --seed 1 --log L` (400 one-flap trials), as tests/cli/wpg_learn.sh
# checks it.
DEFAULT_LOG_SHA256 = "738ef8653e055f23e4f54f6e6502ea8a7c67a822bf94247df3a8854da4ae8b38"


def sha256(path):
    return hashlib.sha256(pathlib.Path(path).read_bytes()).hexdigest()


def default_learner(rig, trials=400):
    """wpg-learn's default run (seed 1) over `rig`, without durable writes."""
    w0 = wpg.SymmetricStroke.square()
    return wpg.Learner(rig, wpg.SymmetricStroke(), wpg.StrokeLearningParams().shell_optimizer(w0),
                       wpg.LearnerParams(trials=trials, seed=wpg.learner_seed(1), durable=False))


class WrappedPlate:
    """A Python rig with a MockPlate behind it; counts its calls."""

    def __init__(self, seed=1):
        self.plate = wpg.MockPlate(wpg.MockPlateParams(seed=seed))
        self.runs = 0
        self.stops = 0

    def info(self):
        return self.plate.info()

    def run(self, setpoints, request, record):
        self.runs += 1
        return self.plate.run(setpoints, request, record)

    def stop(self):
        self.stops += 1
        return self.plate.stop()


@pytest.fixture
def source_dir():
    return pathlib.Path(os.environ.get("WPG_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
