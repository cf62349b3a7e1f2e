#!/usr/bin/env python3
"""A first sinew script: a model, a trial made from arrays, muscle forces, a replay.

Run from the project root after scripts/setup:  /usr/bin/python3 scripts/python_example.py
(from elsewhere: PYTHONPATH=/path/to/sinew /usr/bin/python3 python_example.py)."""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
import sinew  # noqa: E402

# a two-joint arm with six muscles: names, and moment arms (m) at a pose (rad)
model = sinew.Model("arm2_6m")
print(model)
arms = model.moment_arms([0.5, 1.0])  # (muscles, coordinates)
for muscle, row in zip(model.muscles, arms):
    print(f"  {muscle:22s} shoulder {100 * row[0]:6.2f} cm  elbow {100 * row[1]:6.2f} cm")

# a trial from arrays: 2 s of reaching at 100 Hz (time in s, q in rad, one column per coordinate)
t = np.linspace(0.0, 2.0, 201)
q = np.column_stack([0.3 + 0.5 * (1 - np.cos(np.pi * t)) / 2, 1.4 - 0.8 * (1 - np.cos(np.pi * t)) / 2])
trial = sinew.Trial.from_arrays(model, t, q, name="reach")

# static optimisation, with `sinew solve`'s options as keywords (help(sinew.solve) lists them)
so = sinew.solve(model, trial, lowpass=6)
print(so)
peak = so.forces.values.max(axis=0)  # (muscles,) N
for muscle, f in zip(so.forces.labels, peak):
    print(f"  {muscle:22s} peak force {f:7.1f} N")
print("max torque residual", so.summary["max_torque_residual_Nm"], "N·m")

# replay the forces through the forward dynamics and see how long the motion stays on track
rec = sinew.reconstruct(model, trial, so)
exceed = rec.summary["time_to_exceed_deg"]  # None: never left the 5° band
print(f"replay: RMS error {rec.summary['overall_rms_error_deg']:.3f}°,",
      "on track throughout" if exceed is None else f"off track after {exceed:.2f} s")

# bad input is an exception carrying the command's message
try:
    sinew.solve(model, trial, reserves="maybe")
except sinew.InputError as e:
    print("InputError:", e)
