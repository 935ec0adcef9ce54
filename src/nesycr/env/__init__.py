"""env layer: the benchmark world, the robot, physics and the primitive API."""

import os

# Off-screen rendering needs a GL backend chosen before the first mujoco import.
os.environ.setdefault("MUJOCO_GL", "egl")
