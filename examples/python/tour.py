"""The README's C++ tour in Python: learn the 13-knot symmetric stroke by ask/tell, measuring
each candidate on the simulated plate and scoring it with the cost of transport.

    PYTHONPATH=build/dev/python /usr/bin/python3 examples/python/tour.py [TRIALS]
"""

import sys

import numpy as np

import wpg

trials = int(sys.argv[1]) if len(sys.argv) > 1 else 400
stroke = wpg.SymmetricStroke(amplitude_m=0.03, period_s=1.0)
w0 = wpg.SymmetricStroke.square()
wp = wpg.WeightPerturbation(                      # = StrokeLearningParams().shell_optimizer(w0)
    w0, wpg.ShellSampler(5, 0.10 * np.linalg.norm(w0)),     # shell radius: 10 % of |w|
    wpg.MovingAverageBaseline(0.2),
    learning_rate=0.15, goal=wpg.Goal.maximize,
    fixed_norm=np.linalg.norm(w0))                # the stroke ignores |w|: stay on a sphere
rng = wpg.Rng(42)                                 # every draw takes your generator

plate = wpg.MockPlate(wpg.MockPlateParams(seed=1))
reward = wpg.CostOfTransport.of_rig(plate.info())
record = wpg.StrokeRecord()
request = wpg.RunRequest(period_s=1.0, periods=1)
t = np.arange(plate.info().samples_per_period(1.0)) / plate.info().sample_rate_hz
for trial in range(trials):
    z = stroke.waveform(wp.ask(rng))              # z(t), z.velocity(t) on numpy arrays
    status = plate.run(z(t), request, record)     # a fault is a value, not an exception
    if not status:
        wp.discard()
        continue
    wp.tell(reward.reward(record))                # dw = +eta (J - b) z, paper eq. (2)
    if trial % 100 == 0 or trial == trials - 1:
        print(f"trial {trial + 1}: reward {reward.reward(record):.3f}")
print("w =", np.round(wp.parameters / np.linalg.norm(wp.parameters), 4))
