"""The expert takes a small fruit off the closed lid before it opens the lid (stress-grid artefact)."""

from __future__ import annotations

from nesycr.embodiment import Embodiment
from nesycr.env.config import ScenarioSide, Side, SubtaskConfig
from nesycr.env.demonstration import record_demonstration


def test_a_lemon_on_the_closed_lid_is_gripped_deep_enough_to_be_taken_off() -> None:
    """Variant 970 puts the lemon (5.4 cm tall) on the lid. Taken a quarter of its height down, it sank
    below the fingertip pads' line as the fingers closed, and the lid was opened with it on top."""
    lemon_on_lid = SubtaskConfig(task="put_in_hinge", variant=970, obst_level=2, multi_level=2)
    side = ScenarioSide(0, Side.SOURCE, 0, (lemon_on_lid,), Embodiment.GRIPPER, False)
    demo = record_demonstration(side)
    assert demo.result.success, demo.result
    grasp = next(k for k in demo.keyframes if "GripperHolding" in " ".join(map(str, k.state)))
    assert "(GripperHolding lemon)" in {str(a) for a in grasp.state}
