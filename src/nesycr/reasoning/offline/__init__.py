"""The offline reasoner: deterministic, no network, from symbolic states and object lists alone.

* `labelling`: one operator per demonstrated transition (effects = the state difference,
  necessary preconditions by rule);
* `roles`: object roles (movable, handle, openable, container, support, surface) from what
  objects are seen doing, never from their names;
* `lifting`: demonstrated operators as typed schemas;
* `library`: general tabletop schemas (clear a support, open or close through a handle,
  pick and put down) for the gripper and, renamed, for suction;
* `search`: bounded breadth-first search over their groundings;
* `repair`: embodiment counterparts, redundancy removal, prerequisite insertion;
* `reasoner`: `OfflineReasoner`, the protocol's implementation.
"""

from nesycr.reasoning.offline.reasoner import OfflineReasoner

__all__ = ["OfflineReasoner"]
