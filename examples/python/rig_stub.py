"""A Python rig for a lab to fill in, run here against MockPlate behind it.

The Learner takes any object with three methods (the C++ RigInterface concept):
- info() -> wpg.RigInfo: sample rate, plate mass, lever radius and limits, read once;
- run(setpoints, request, record): play `setpoints` (one period at info().sample_rate_hz, a
  read-only numpy array) settling_periods + periods times, fill `record` (a wpg.StrokeRecord) with
  the last `request.periods` periods, return None on success or a wpg.RigFault (a value: the trial
  is logged as a fault; a non-recoverable one ends the run). Raise wpg.TrajectoryRejected for a
  trajectory the rig refuses before moving; any other exception stops the rig and ends the run;
- stop(): bring the heave to rest; called after every run() call sequence and on any exception.

    PYTHONPATH=build/dev/python /usr/bin/python3 examples/python/rig_stub.py [TRIALS]
"""

import sys

import numpy as np

import wpg


class LabRig:
    def __init__(self):
        # TODO(lab): open the DAQ and the motor controller here. The stand-in is the simulated
        # plate, so that this file runs as it is.
        self.plate = wpg.MockPlate(wpg.MockPlateParams(seed=1))

    def info(self):
        # TODO(lab): your rig's rate, plate and limits, e.g.
        # wpg.RigInfo(sample_rate_hz=1000, plate_mass_kg=0.515, lever_radius_m=0.36,
        #             limits=wpg.RigLimits(max_abs_z_m=0.05))
        return self.plate.info()

    def run(self, setpoints, request, record):
        # The check every rig makes before anything moves (raises wpg.TrajectoryRejected).
        wpg.check_trajectory(self.info(), setpoints, request, held_z_m=self.plate.state.z_m)
        # TODO(lab): stream `setpoints` to the controller, record z, x and F_z at the sample rate,
        # then fill the record, e.g.
        #   record.prepare(rate, request.period_s, request.periods)
        #   record.z_command_m[:] = ...; record.z_measured_m[:] = ...
        #   record.x_rad[:] = ...; record.force_n[:] = ...
        # and on a tracking error return wpg.RigFault(wpg.RigFaultCode.tracking_error,
        #                                             recoverable=True, detail="...")
        status = self.plate.run(setpoints, request, record)
        return None if status else status.fault

    def stop(self):
        # TODO(lab): ramp the heave to rest.
        self.plate.stop()


trials = int(sys.argv[1]) if len(sys.argv) > 1 else 100
rig = LabRig()
learner = wpg.Learner(rig, wpg.SymmetricStroke(),
                      wpg.StrokeLearningParams().shell_optimizer(wpg.SymmetricStroke.square()),
                      wpg.LearnerParams(trials=trials, durable=False))
rewards = []
summary = learner.run(lambda r: rewards.append(r.reward))
print(f"{summary.trials} trials, {summary.ok} ok; mean reward of the first and last 10: "
      f"{np.nanmean(rewards[:10]):.3f} -> {np.nanmean(rewards[-10:]):.3f}")
