"""Every exception type, raised from C++ with its message."""

import numpy as np
import pytest

import wpg


def test_invalid_argument_is_a_value_error_with_the_cpp_message():
    with pytest.raises(wpg.InvalidArgument) as error:
        wpg.ShellSampler(5, -1.0)
    assert str(error.value) == "ShellSampler: radius must be finite and > 0 (got -1)"
    assert isinstance(error.value, ValueError)
    wp = wpg.WeightPerturbation(np.ones(2), wpg.ShellSampler(2, 0.1))
    wp.ask(wpg.Rng())
    with pytest.raises(wpg.InvalidArgument, match=r"^WeightPerturbation::tell: value must be "
                                                  r"finite \(got nan\); the candidate is still"):
        wp.tell(float("nan"))
    with pytest.raises(wpg.InvalidArgument, match=r"^LearnerParams: trials must be >= 1 \(got 0\)"):
        wpg.Learner(wpg.MockPlate(), wpg.SymmetricStroke(),
                    wpg.StrokeLearningParams().shell_optimizer(wpg.SymmetricStroke.square()),
                    wpg.LearnerParams(trials=0))


def test_trajectory_rejected_is_an_invalid_argument():
    info = wpg.RigInfo()
    with pytest.raises(wpg.TrajectoryRejected) as error:
        wpg.check_trajectory(info, np.zeros(999), wpg.RunRequest())
    assert isinstance(error.value, wpg.InvalidArgument)
    assert str(error.value).startswith("RigInterface::run: setpoints length must be "
                                       "period_s * sample_rate_hz = 1000")


def test_format_error():
    with pytest.raises(wpg.FormatError, match=r"^Rng.state: '1 2 3' is not four decimal"):
        wpg.Rng.from_state("1 2 3")
    wp = wpg.WeightPerturbation(np.ones(2), wpg.ShellSampler(2, 0.1))
    with pytest.raises(wpg.FormatError):
        wp.load("wpg.weight_perturbation 7\n")
    with pytest.raises(wpg.FormatError, match="unsupported wpg.weight_perturbation version"):
        wp.load("wpg.weight_perturbation 2\n")
    assert isinstance(wpg.FormatError("x"), RuntimeError)


def test_io_error_names_the_file(tmp_path):
    learner = wpg.Learner(wpg.MockPlate(), wpg.SymmetricStroke(),
                          wpg.StrokeLearningParams().shell_optimizer(wpg.SymmetricStroke.square()))
    with pytest.raises(wpg.IoError) as error:
        learner.set_checkpoint(tmp_path)  # a directory
    assert str(tmp_path) in str(error.value) and isinstance(error.value, OSError)


def test_logic_error():
    wp = wpg.WeightPerturbation(np.ones(2), wpg.ShellSampler(2, 0.1))
    with pytest.raises(wpg.LogicError,
                       match=r"^WeightPerturbation::tell: no pending candidate; call ask\(\) first"):
        wp.tell(1.0)
    learner = wpg.Learner(wpg.MockPlate(), wpg.SymmetricStroke(),
                          wpg.StrokeLearningParams().shell_optimizer(wpg.SymmetricStroke.square()))
    with pytest.raises(wpg.LogicError, match="no checkpoint; call set_checkpoint"):
        learner.resume()
