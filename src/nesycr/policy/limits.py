"""The resource limits a policy program runs under.

The defaults are sized for one benchmark episode: a policy makes up to about 300 API
calls, and each may spend up to about 2 s of simulation in the parent process. That
simulation time is the parent's, not the program's, so the limits split time in two:

* `cpu_seconds` counts only the child process's own CPU (the program's arithmetic and
  its pipe traffic); the kernel enforces it, so no loop can outrun it.
* `wall_seconds` is a clock the parent keeps for the whole run; every API call extends
  the deadline by the time it took, up to `api_call_allowance_seconds`, so a long but
  legitimate episode is not cut short by the simulator's own speed, while a program
  that sleeps in a blocking call or a simulator stuck in one call still ends.
"""

from __future__ import annotations

from dataclasses import dataclass

from nesycr.errors import ConfigError


@dataclass(frozen=True)
class Limits:
    """What one run of a policy program may use before the sandbox stops it."""

    cpu_seconds: float = 60.0
    """CPU time of the child process (the kernel's RLIMIT_CPU counts whole seconds: this is rounded up)."""
    wall_seconds: float = 900.0
    """Elapsed time of the whole run, before the per-call allowances are added."""
    api_call_allowance_seconds: float = 5.0
    """How much of each API call's duration is added to the wall-clock deadline."""
    memory_mb: int = 512
    """Address-space limit of the child process (RLIMIT_AS), interpreter included (about 15 MB)."""
    max_api_calls: int = 5000
    """API calls beyond this many stop the run. Perception counts too, and a program that reads
    every object's box before each drop makes some fifty calls a drop: the limit stops a runaway
    loop, not a careful program."""
    max_output_bytes: int = 65536
    """Bytes the program may print (UTF-8); printing more stops the run."""

    def __post_init__(self) -> None:
        for name in ("cpu_seconds", "wall_seconds", "memory_mb", "max_api_calls", "max_output_bytes"):
            value = getattr(self, name)
            if not value > 0:
                raise ConfigError(f"sandbox limit {name}={value!r} must be positive")
        if self.api_call_allowance_seconds < 0:
            raise ConfigError(
                f"sandbox limit api_call_allowance_seconds={self.api_call_allowance_seconds!r} must be >= 0"
            )
        if self.memory_mb < 32:
            raise ConfigError(
                f"sandbox limit memory_mb={self.memory_mb!r} is below the 32 MB the worker needs to start"
            )
