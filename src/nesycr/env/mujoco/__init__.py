"""The MuJoCo realisation of the benchmark: model building, the running world, the arm's motion, rendering.

Everything here knows MuJoCo; nothing outside it does, but `nesycr.env.scenario`, which
picks this backend. A second simulator writes its own version of these modules against the
same contracts (`nesycr.env.interfaces`).
"""

import os

# Off-screen rendering needs a GL backend chosen before the first mujoco import.
os.environ.setdefault("MUJOCO_GL", "egl")
