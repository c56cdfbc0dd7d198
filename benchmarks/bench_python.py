"""The overheads of the Python package against the C++ figures of the same run
(docs/performance.md, "Python"). Run by benchmarks/run_python_bench.sh, which builds the release
package and the C++ benchmarks and passes their paths.

Usage: bench_python.py BENCH_FOUNDATION BENCH_LEARNER
"""

import json
import subprocess
import sys
import tempfile
import time

import numpy as np

import wpg
from wpg import snr


def best_of(repeats, f):
    """The least CPU time [s] of `repeats` calls of f(): CPU time, not wall time, because the
    machine is shared (everything measured here runs on the calling thread)."""
    times = []
    for _ in range(repeats):
        start = time.process_time()
        f()
        times.append(time.process_time() - start)
    return min(times)


def cpp_benchmark(binary, name):
    """The CPU time per iteration [us] of Google Benchmark `name` (best of 5 repetitions)."""
    out = subprocess.run([binary, f"--benchmark_filter=^{name}$", "--benchmark_repetitions=5",
                          "--benchmark_format=json"], check=True, capture_output=True, text=True)
    runs = [b for b in json.loads(out.stdout)["benchmarks"] if b.get("run_type") == "iteration"]
    scale = {"ns": 1e-3, "us": 1.0, "ms": 1e3}
    return min(b["cpu_time"] * scale[b["time_unit"]] for b in runs)


def ask_tell_us(cost):
    """ask + tell from Python, as bench_foundation's BM_AskTellShell5 sets it up [us per call]."""
    wp = wpg.WeightPerturbation(np.ones(5), wpg.ShellSampler(5, 0.1), learning_rate=1e-3,
                                fixed_norm=2.0)
    rng = wpg.Rng(2)
    n = 200000

    def loop():
        for _ in range(n):
            wp.tell(cost(wp.ask(rng)))

    return best_of(5, loop) / n * 1e6


class WrappedPlate:
    """A Python rig around a MockPlate: its own time is the plate's."""

    def __init__(self):
        self.plate = wpg.MockPlate(wpg.MockPlateParams(seed=1))

    def info(self):
        return self.plate.info()

    def run(self, setpoints, request, record):
        return self.plate.run(setpoints, request, record)

    def stop(self):
        return self.plate.stop()


def trial_us(make_rig, trials=1000):
    """One Learner trial with log and checkpoint, not durable, as BM_LearnerTrialOnMockPlate."""

    def run():
        w0 = wpg.SymmetricStroke.square()
        learner = wpg.Learner(make_rig(), wpg.SymmetricStroke(),
                              wpg.StrokeLearningParams().shell_optimizer(w0),
                              wpg.LearnerParams(trials=trials, durable=False))
        with tempfile.TemporaryDirectory() as d:
            learner.set_log(f"{d}/log.csv")
            learner.set_checkpoint(f"{d}/log.csv.ckpt")
            start = time.process_time()
            learner.run()
            return time.process_time() - start

    return min(run() for _ in range(5)) / trials * 1e6


def monte_carlo_s(cost, sampler, samples=1_000_000):
    return best_of(5, lambda: snr.monte_carlo(sampler, cost, np.zeros(5), samples=samples,
                                              noise_std=0.1, seed=1))


def main():
    foundation, learner = sys.argv[1], sys.argv[2]
    rows = []
    cpp = cpp_benchmark(foundation, "BM_AskTellShell5")
    constant = ask_tell_us(lambda w: 1.0)
    numpy_cost = ask_tell_us(lambda w: float(w @ w))
    rows.append(("ask + tell, shell N = 5 (us per call)", f"{cpp:.3f}",
                 f"{constant:.3f} (tell(1.0)); {numpy_cost:.3f} (tell(w @ w))"))
    cpp_trial = cpp_benchmark(learner, "BM_LearnerTrialOnMockPlate")
    on_mock = trial_us(lambda: wpg.MockPlate(wpg.MockPlateParams(seed=1)))
    on_python_rig = trial_us(WrappedPlate)
    rows.append(("Learner trial on MockPlate (us)", f"{cpp_trial:.1f}",
                 f"{on_mock:.1f} (MockPlate); {on_python_rig:.1f} (Python rig around it): "
                 f"+{on_python_rig - on_mock:.1f} us for the Python rig"))
    g = np.linspace(1.0, 2.0, 5)
    quadratic = snr.QuadraticCost(np.zeros(5), g, curvature=0.5, value=1.0)
    for name, sampler in (("shell", wpg.ShellSampler(5, 0.3)), ("gaussian", wpg.GaussianSampler(5, 0.1))):
        in_cpp = monte_carlo_s(quadratic, sampler)
        in_numpy = monte_carlo_s(lambda w: 1.0 + w @ g + 0.25 * np.einsum("ij,ij->i", w, w),
                                 sampler)
        batch_cpp = monte_carlo_s(lambda w: quadratic(w), sampler)
        rows.append((f"monte_carlo, {name} N = 5, 1e6 samples (ms)", f"{in_cpp * 1e3:.1f}",
                     f"{in_numpy * 1e3:.1f} (numpy cost, {in_numpy / in_cpp:.2f}x); "
                     f"{batch_cpp * 1e3:.1f} (QuadraticCost called as a batch, "
                     f"{batch_cpp / in_cpp:.2f}x)"))
    print("| what | C++ | from Python |")
    print("|---|---|---|")
    for row in rows:
        print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
