"""env layer: the benchmark world (configs, tasks, rules, observer, primitive API, expert,
demonstrations) and, in `env/mujoco`, the simulator that realises it."""
