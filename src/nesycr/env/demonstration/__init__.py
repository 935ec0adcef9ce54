"""Demonstrations: what one is (`types`), how it is kept on disk (`storage`), how it is recorded (`recording`)."""

from nesycr.env.demonstration.recording import KeyframeRecorder, record_demonstration
from nesycr.env.demonstration.storage import (
    MANIFEST,
    atom_from_text,
    demonstration_folder,
    frame_path,
    is_saved,
    load,
    save,
)
from nesycr.env.demonstration.types import RESET_ACTION, Demonstration, ExpertResult, Keyframe, ObjectState

__all__ = [
    "MANIFEST",
    "RESET_ACTION",
    "Demonstration",
    "ExpertResult",
    "Keyframe",
    "KeyframeRecorder",
    "ObjectState",
    "atom_from_text",
    "demonstration_folder",
    "frame_path",
    "is_saved",
    "load",
    "record_demonstration",
    "save",
]
