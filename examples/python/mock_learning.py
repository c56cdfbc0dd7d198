"""Learning on the simulated plate with the Learner: the trial log, a checkpoint after every trial
and resume. Run it twice with --resume after interrupting it (Ctrl-C or kill): the log it ends with
is the uninterrupted run's, byte for byte (with the defaults, that of `wpg-learn --seed 1`).

    PYTHONPATH=build/dev/python /usr/bin/python3 examples/python/mock_learning.py \\
        --log out/py/log.csv [--trials 400] [--seed 1] [--resume]
"""

import argparse
import pathlib

import wpg

parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
parser.add_argument("--log", default="out/py/log.csv")
parser.add_argument("--trials", type=int, default=400)
parser.add_argument("--seed", type=int, default=1)
parser.add_argument("--resume", action="store_true")
args = parser.parse_args()

plate = wpg.MockPlate(wpg.MockPlateParams(seed=args.seed))
w0 = wpg.SymmetricStroke.square()
learner = wpg.Learner(plate, wpg.SymmetricStroke(), wpg.StrokeLearningParams().shell_optimizer(w0),
                      wpg.LearnerParams(trials=args.trials, seed=wpg.learner_seed(args.seed),
                                        durable=False, config=f"seed={args.seed}"))
pathlib.Path(args.log).parent.mkdir(parents=True, exist_ok=True)
learner.set_log(args.log)
learner.set_checkpoint(args.log + ".ckpt")
if args.resume:
    learner.resume()


def progress(result):
    if result.trial % 50 == 0:
        print(f"trial {result.trial}: {result.status.name}, reward {result.reward:.3f}")


summary = learner.run(progress)
print(f"{summary.trials} trials ({summary.ok} ok this run), stopped: {summary.reason.name}")
print("log:", args.log)
