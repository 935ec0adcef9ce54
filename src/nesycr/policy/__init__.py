"""policy layer: check generated policy code, then run it in a limited worker process against an API.

`run_policy(source, api, limits)` is the entry point; `check_program` is the static
check on its own (for a code writer that wants to re-ask before running anything).
"""

from nesycr.policy.check import MAX_SOURCE_CHARS, CheckedProgram, check_program
from nesycr.policy.limits import Limits
from nesycr.policy.outcome import ApiCall, PlainValue, PolicyOutcome, PolicyStatus
from nesycr.policy.sandbox import run_policy
from nesycr.policy.vocabulary import API_ERROR, SAFE_BUILTINS, SAFE_EXCEPTIONS, SAFE_METHODS, describe_rules

__all__ = [
    "API_ERROR",
    "MAX_SOURCE_CHARS",
    "SAFE_BUILTINS",
    "SAFE_EXCEPTIONS",
    "SAFE_METHODS",
    "ApiCall",
    "CheckedProgram",
    "Limits",
    "PlainValue",
    "PolicyOutcome",
    "PolicyStatus",
    "check_program",
    "describe_rules",
    "run_policy",
]
