"""The Learner from Python on MockPlate and through a Python rig: the reference log byte for byte,
kill and resume, callbacks, faults as values, exceptions that stop the rig."""

import os
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import wpg
from conftest import DEFAULT_LOG_SHA256, WrappedPlate, default_learner, sha256


def test_400_trials_on_mock_plate_write_wpg_learns_log(tmp_path):
    learner = default_learner(wpg.MockPlate(wpg.MockPlateParams(seed=1)))
    learner.set_log(tmp_path / "log.csv")
    learner.set_checkpoint(tmp_path / "log.csv.ckpt")
    summary = learner.run()
    assert (summary.reason, summary.trials, summary.ok) == (wpg.StopReason.completed, 400, 400)
    assert sha256(tmp_path / "log.csv") == DEFAULT_LOG_SHA256


def test_a_python_rig_around_mock_plate_writes_the_same_log(tmp_path):
    rig = WrappedPlate()
    learner = default_learner(rig)
    learner.set_log(tmp_path / "log.csv")
    seen = []
    learner.run(lambda r: seen.append((r.trial, r.status)))
    assert sha256(tmp_path / "log.csv") == DEFAULT_LOG_SHA256
    assert rig.runs == 400 and rig.stops == 1
    assert seen == [(i, wpg.TrialStatus.ok) for i in range(1, 401)]


KILLED_RUN = textwrap.dedent("""
    import os, signal, sys
    sys.path.insert(0, {tests!r})
    import wpg
    from conftest import default_learner
    learner = default_learner(wpg.MockPlate(wpg.MockPlateParams(seed=1)))
    learner.set_log({log!r})
    learner.set_checkpoint({log!r} + ".ckpt")
    learner.run(lambda r: r.trial < 150 or os.kill(os.getpid(), signal.SIGKILL))
""")


def test_kill_and_resume_gives_the_uninterrupted_log(tmp_path):
    log = str(tmp_path / "log.csv")
    script = KILLED_RUN.format(tests=os.path.dirname(__file__), log=log)
    done = subprocess.run([sys.executable, "-c", script], env=os.environ)
    assert done.returncode == -signal.SIGKILL
    learner = default_learner(wpg.MockPlate(wpg.MockPlateParams(seed=1)))
    learner.set_log(log)
    learner.set_checkpoint(log + ".ckpt")
    learner.resume()
    assert learner.trials_done == 150
    summary = learner.run()
    assert (summary.trials, summary.ok) == (400, 250)
    assert sha256(log) == DEFAULT_LOG_SHA256


def test_callback_stops_and_state_round_trips(tmp_path):
    learner = default_learner(wpg.MockPlate(wpg.MockPlateParams(seed=1)), trials=30)
    summary = learner.run(lambda r: r.trial < 10)
    assert (summary.reason, summary.trials) == (wpg.StopReason.callback, 10)
    result = learner.last_result
    assert result.trial == 10 and result.status == wpg.TrialStatus.ok and len(result.w) == 5
    np.testing.assert_array_equal(result.w, learner.optimizer.parameters)
    state = learner.save()
    assert state.startswith("config \ntrial 10\n")
    other = default_learner(wpg.MockPlate(wpg.MockPlateParams(seed=1)), trials=30)
    other.restore(state)
    learner.run()
    other.run()
    np.testing.assert_array_equal(learner.optimizer.parameters, other.optimizer.parameters)
    assert learner.log_header.startswith("trial,reward,baseline,w1,")


class FaultyRig(WrappedPlate):
    """Faults on some trials, rejects others; raises on the trial numbered `raise_on`."""

    def __init__(self, faults=(), rejects=(), raise_on=None):
        super().__init__()
        self.faults, self.rejects, self.raise_on = faults, rejects, raise_on

    def run(self, setpoints, request, record):
        self.runs += 1
        assert not setpoints.flags.writeable and setpoints.shape == (1000,)
        if self.runs == self.raise_on:
            raise RuntimeError(f"the DAQ died on run {self.runs}")
        if self.runs in self.rejects:
            raise wpg.TrajectoryRejected("too fast for this rig")
        if self.runs in self.faults:
            return wpg.RigFault(wpg.RigFaultCode.overload, recoverable=self.runs != 4,
                                detail="load cell")
        return self.plate.run(setpoints, request, record)


def test_python_rig_faults_are_values_and_rejections_are_logged(tmp_path):
    rig = FaultyRig(faults=(2, 4), rejects=(3,))
    learner = default_learner(rig, trials=10)
    learner.set_log(tmp_path / "log.csv")
    statuses = []
    summary = learner.run(lambda r: statuses.append((r.status, r.detail)))
    assert summary.reason == wpg.StopReason.rig_fault  # run 4's fault is not recoverable
    assert (summary.trials, summary.ok, summary.faults, summary.rejected) == (4, 1, 2, 1)
    assert summary.fault.code == wpg.RigFaultCode.overload and not summary.fault.recoverable
    assert statuses[1] == (wpg.TrialStatus.rig_fault, "overload: load cell")
    assert statuses[2] == (wpg.TrialStatus.rejected, "too fast for this rig")
    assert rig.stops == 1
    assert ",rig_fault," in (tmp_path / "log.csv").read_text().splitlines()[2]


def test_python_rig_exception_stops_the_rig_and_propagates(tmp_path):
    rig = FaultyRig(raise_on=5)
    learner = default_learner(rig, trials=10)
    learner.set_checkpoint(tmp_path / "run.ckpt")
    with pytest.raises(RuntimeError, match="the DAQ died on run 5"):
        learner.run()
    assert rig.stops == 1 and learner.trials_done == 4


def test_a_rig_without_the_methods_is_refused():
    with pytest.raises(wpg.InvalidArgument, match=r"the rig has no run\(\) method"):
        default_learner(type("Half", (), {"info": lambda self: wpg.RigInfo(), "stop": None})())
    with pytest.raises(TypeError, match="must return None, a wpg.RigStatus or a wpg.RigFault"):
        rig = WrappedPlate()
        rig.run = lambda *args: 42
        default_learner(rig, trials=2).run()


def test_a_callbacks_exception_stops_the_rig_and_propagates():
    rig = WrappedPlate()
    learner = default_learner(rig, trials=10)

    def callback(result):
        if result.trial == 3:
            raise ValueError("enough")

    with pytest.raises(ValueError, match="enough"):
        learner.run(callback)
    assert rig.stops == 1 and learner.trials_done == 3
