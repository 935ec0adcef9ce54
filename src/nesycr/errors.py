"""The project's one exception hierarchy.

Every error says what was wrong, where, and what to do. Layers raise the most specific
subclass; callers that must record a failure (the bench, the sandbox) catch `NesycrError`.
"""

from __future__ import annotations


def writable(text: str) -> str:
    """`text` with every lone surrogate written as its backslash escape, so that it encodes as UTF-8.

    A program's exception, a model's answer or a server's error can hold a lone surrogate
    (U+D800-U+DFFF) even when its source is plain ASCII (`'\\ud800'` in a string literal); such
    text cannot be written to a record, so every text from outside passes here first.
    """
    return text.encode("utf-8", "backslashreplace").decode("utf-8")


class NesycrError(Exception):
    """Base of every error the project raises on purpose."""


class ParseError(NesycrError):
    """Text that does not parse: names the source, line and column and quotes the text."""

    def __init__(self, message: str, *, text: str = "", line: int = 0, column: int = 0, source: str = "") -> None:
        self.reason = message
        self.text = text
        self.line = line
        self.column = column
        self.source = source
        where = f"{source or '<text>'}:{line}:{column}" if line else (source or "<text>")
        quoted = f"\n    {text!r}" if text else ""
        super().__init__(f"{where}: {message}{quoted}")


class SymbolicError(NesycrError):
    """An invalid symbolic value: bad name, unknown predicate, wrong arity, unbound variable."""


class UnknownPredicateError(SymbolicError):
    """An atom names a predicate that is not in the predicate set."""


class ArityError(SymbolicError):
    """An atom has the wrong number of arguments for its predicate."""


class PatchError(NesycrError):
    """A SEARCH/REPLACE patch that does not parse or does not apply to the procedure."""


class ConfigError(NesycrError):
    """An episode configuration or settings file that does not validate."""


class EnvError(NesycrError):
    """A failure inside the simulated world."""


class EmbodimentError(EnvError):
    """A primitive called on the wrong end effector (finger call on suction, or the reverse)."""


class MotionError(EnvError):
    """A motion that cannot be done: unreachable, blocked, or an unknown object."""


class UnknownObjectError(EnvError):
    """A name that is not an object of the scene."""


class InvalidArgumentError(EnvError, ValueError):
    """A primitive called with a bad argument (unknown direction, non-positive offset, bad position)."""


class NoFreeSpaceError(EnvError):
    """No free spot on the table for an object (`get_empty_floor_xy`)."""


class DemonstrationError(NesycrError):
    """A demonstration folder that is missing, incomplete, or whose manifest does not validate."""


class ReasonerError(NesycrError):
    """A reasoner stage that could not produce a usable answer."""


class OperatorRefused(ReasonerError):
    """The code writer cannot realise one operator of the procedure with the primitives.

    It names the operator, so the world-model stage can label the transition that taught it
    again, or merge that transition into its neighbour, instead of refusing the whole program.
    """

    def __init__(self, operator: str, message: str, effects: tuple[str, ...] = ()) -> None:
        self.operator = operator
        self.reason = message
        self.effects = effects
        """The refused operator's effects as text, to tell it from others of the same name."""
        super().__init__(message)


class NoRobotAction(ReasonerError):
    """The labeller reads a demonstrated step as none of the robot's doing: what changed settled,
    rolled or was brushed. The world model then joins the step to its neighbour instead of
    teaching an operator no primitive can realise."""

    def __init__(self, reason: str) -> None:
        self.reason = reason
        super().__init__(f"no robot action in this step: {reason}")


class ReplayMissError(ReasonerError):
    """Replay mode met a request that is not in the cache."""


class AnswerError(ReasonerError):
    """A model's answer that does not parse or names what does not exist; re-asked with this message."""


class EndpointError(ReasonerError):
    """The model server failed: unreachable, timing out, refusing the key, or failing past the retries."""


class PolicyError(NesycrError):
    """Generated code that was refused by the static check or failed while running."""


class PolicyRejected(PolicyError):
    """The static check refused the program before it ran: names the line, column and offending code."""

    def __init__(self, message: str, *, line: int = 0, column: int = 0, code: str = "") -> None:
        self.reason = message
        self.line = line
        self.column = column
        self.code = code
        where = f"line {line}, column {column}: " if line else ""
        quoted = f"\n    {code!r}" if code else ""
        super().__init__(f"{where}{message}{quoted}")


class PolicyTimeout(PolicyError):
    """The program ran past its CPU-time or wall-clock limit."""


class SandboxError(PolicyError):
    """The sandbox itself could not do its job: the worker did not start, or the API broke its contract."""


class PlanningError(NesycrError):
    """A classical planner found no plan (unsolvable, out of time, or an input it could not read)."""


class BenchError(NesycrError):
    """A benchmark run that cannot proceed (bad run folder, mismatched resume)."""


UNRECOVERABLE: tuple[type[ReasonerError], ...] = (ReplayMissError,)
"""Reasoner failures that asking again cannot mend: a replay miss stays a miss, so a stage
that re-asks after a bad answer lets it end the run at once. A failing server is not here:
it may recover, so its failures are recorded and the exploration goes on within budget."""
