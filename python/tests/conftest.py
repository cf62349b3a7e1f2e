"""Shared fixtures: the project's sinew package and command, and a small arm2_6m trial.

The trial is written by Trial.from_arrays, so the command and the Python calls read the same files:
1 s of shoulder and elbow motion at 100 Hz, a hand load and EMG for two channels."""
import os
import subprocess
import sys

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, ROOT)
BUILD = os.environ.get("SINEW_BUILD_DIR", os.path.join(ROOT, "build"))
SINEW = os.path.join(BUILD, "bin", "sinew")

import sinew  # noqa: E402


def run_sinew(*args):
    """The command's exit code and output, run as a separate process."""
    p = subprocess.run([SINEW, *map(str, args)], capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


def arm_motion(n=101, duration=1.0):
    t = np.linspace(0.0, duration, n)
    q = np.column_stack([0.6 + 0.4 * np.sin(2 * np.pi * t), 1.2 + 0.5 * np.sin(2 * np.pi * t + 1.0)])
    return t, q


@pytest.fixture(scope="session")
def model():
    return sinew.Model("arm2_6m")


@pytest.fixture(scope="session")
def trial(model, tmp_path_factory):
    t, q = arm_motion()
    hand = {"name": "hand", "segment": "forearm",
            "force": np.column_stack([5 * np.cos(3 * t), -10 - 5 * t, 0 * t]),
            "point": np.tile([0.0, -0.25, 0.0], (len(t), 1))}
    emg = np.column_stack([0.2 + 0.1 * np.sin(2 * np.pi * t), 0.3 + 0.1 * np.cos(2 * np.pi * t)])
    return sinew.Trial.from_arrays(model, t, q, loads=[hand], emg=emg,
                                   emg_channels={"flexors": ["elbow_flexor", "biarticular_flexor"],
                                                 "extensors": "elbow_extensor"},
                                   name="arm_swing", folder=str(tmp_path_factory.mktemp("trial")))
