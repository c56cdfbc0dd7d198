"""The README's Python tour, run as it is written."""

import re

from conftest import DEFAULT_LOG_SHA256, sha256


def test_readme_python_tour_runs_and_writes_the_reference_logs(source_dir, tmp_path, monkeypatch):
    readme = (source_dir / "README.md").read_text()
    section = readme[readme.index("## From Python"):]
    blocks = re.findall(r"```python\n(.*?)```", section, re.S)
    assert blocks, "the README has no Python tour"
    monkeypatch.chdir(tmp_path)
    exec(compile(blocks[0], "README.md", "exec"), {})
    assert sha256(tmp_path / "log.csv") == DEFAULT_LOG_SHA256
    assert sha256(tmp_path / "python_rig.csv") == DEFAULT_LOG_SHA256
