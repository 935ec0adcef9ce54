"""The geometry functions the offline code writer puts at the top of a program.

They are policy code, not project code: plain Python on the lists the perception API
returns, no imports, no names that start with "_", so the sandbox's static check accepts
them. Each reads the scene when it is called, that is right before the motion that uses
its answer. The only thing that differs between the end effectors is where the tool holds
an object: at its centre for the fingers (grasped h/2 below the top), at its top for the
suction cup.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

from nesycr.embodiment import Embodiment

RELEASE_CALL = {Embodiment.GRIPPER: "open_gripper()", Embodiment.SUCTION: "deactivate_vacuum()"}
ENGAGE_CALL = {Embodiment.GRIPPER: "close_gripper()", Embodiment.SUCTION: "activate_vacuum()"}
GRASP_HANDLE = {Embodiment.GRIPPER: "grasp_handle", Embodiment.SUCTION: "attach_vacuum_handle"}
RELEASE_HANDLE = {Embodiment.GRIPPER: "release_handle()", Embodiment.SUCTION: "detach_vacuum_handle()"}
"""The calls that engage and release the tool, and grasp and let go a handle, per end effector."""

HOLD_HEIGHT = {Embodiment.GRIPPER: "size[2] / 2", Embodiment.SUCTION: "size[2]"}
"""Height of the tool point above a held object's bottom, for setting an object down on a support."""
PADDLE_OFF = {Embodiment.GRIPPER: "0.015", Embodiment.SUCTION: "0.035"}
"""How far from a piece's side the tool point starts a push: the closed fingers are 2 cm thick; the
cup's tip is 1.8 cm in radius and its body, 5 cm up, 3 cm. Started 1.5 cm off, the cup came down
on the piece and tipped it (stress grid 141421, grip_high 1003)."""
PUSH_FACE = {Embodiment.GRIPPER: "0.01", Embodiment.SUCTION: "0.018"}
"""How far ahead of the tool point the pushing face is: half the closed fingers' 2 cm, the cup tip's
radius. A push ends with the piece's centre over the tray's, as the expert's does; pushed 2 cm
past it besides, a piece was jammed against the tray's far wall and into the fingers, which then
flung it out as they opened (stress grid 173205, comb_medium 1011)."""

_SOURCES: dict[str, str] = {
    "rise": '''
def rise(offset):
    """Straight up by offset, or by as much of it as the arm reaches keeping the tool's yaw: at the
    workspace's edge the wrist can run out of turn below the full height, and the API refuses such
    a move before it starts."""
    for share in [1.0, 0.75, 0.5, 0.25]:
        try:
            move_parallel("up", offset * share)
            return
        except MotionError:
            if share == 0.25:
                raise
''',
    "is_table": '''
def is_table(name):
    """The table is the one support wider than half a metre both ways."""
    box = get_obj_bbox(name)
    return box[1][0] - box[0][0] > 0.5 and box[1][1] - box[0][1] > 0.5
''',
    "open_part": '''
def open_part(container, obj):
    """The container's footprint less what is covered by anything that rises above its rim: behind
    an open drawer's front the cabinet, the drawer above and its handle overhang it, and an object
    dropped under them lands on the rim or drags them along. Each cover is cut off along the side
    that keeps the most of the footprint (a lid standing at one edge trims that edge)."""
    box = get_obj_bbox(container)
    low = [box[0][0], box[0][1]]
    high = [box[1][0], box[1][1]]
    covers = []
    for name in get_obj_names():
        if name == container or name == obj or is_table(name):
            continue
        other = get_obj_bbox(name)
        if other[1][2] > box[1][2] + 0.002:
            covers.append(other)
    changed = True
    while changed:
        changed = False
        for other in covers:
            if other[1][0] <= low[0] or other[1][1] <= low[1] or other[0][0] >= high[0] or other[0][1] >= high[1]:
                continue
            best = None
            for axis in range(2):
                for side in range(2):
                    cut_low = [low[0], low[1]]
                    cut_high = [high[0], high[1]]
                    if side == 0:
                        cut_low[axis] = max(low[axis], other[1][axis])
                    else:
                        cut_high[axis] = min(high[axis], other[0][axis])
                    area = max(0.0, cut_high[0] - cut_low[0]) * max(0.0, cut_high[1] - cut_low[1])
                    if best is None or area > best[0]:
                        best = [area, cut_low, cut_high]
            low = best[1]
            high = best[2]
            changed = True
    return [low, high]
''',
    "drop_pose": '''
def drop_pose(obj, container, slot):
    """Where and at what yaw to let obj go over a container. Over its open part, half obj's width
    from the middle toward one corner (at most a quarter of the part, 1 cm inside its edges), the
    tool an object's height plus 3 cm above the rim so whatever holds obj clears the walls, one
    height more for each full round of the corners; the hand's long side along the part's long
    side, so the fingers clear whatever bounds a narrow opening (yaw 0 when it is square)."""
    box = get_obj_bbox(container)
    size = get_obj_size(obj)
    height = box[1][2] + 0.03 + size[2] * (1 + slot // 4)
    if is_table(container):
        return [get_empty_floor_xy(obj) + [height], 0.0]
    part = open_part(container, obj)
    signs = [[-1, -1], [-1, 1], [1, -1], [1, 1]][slot % 4]
    target = []
    for axis in range(2):
        span = part[1][axis] - part[0][axis]
        offset = max(0.0, min(span / 4, size[axis] / 2, (span - size[axis]) / 2 - 0.01))
        target.append((part[0][axis] + part[1][axis]) / 2 + signs[axis] * offset)
    long_x = part[1][0] - part[0][0] > part[1][1] - part[0][1]
    return [[target[0], target[1], height], 1.5707963267948966 if long_x else 0.0]
''',
    "place_position": '''
def place_position(obj, support):
    """5 mm above the support (tall figures tip when dropped further): a free spot on the table, or
    over the support's footprint."""
    box = get_obj_bbox(support)
    size = get_obj_size(obj)
    if is_table(support):
        target = get_empty_floor_xy(obj)
    else:
        pos = get_obj_pos(obj)
        target = []
        for axis in range(2):
            low = box[0][axis] + size[axis] / 2
            high = box[1][axis] - size[axis] / 2
            if low <= pos[axis] <= high:
                target.append(pos[axis])
            else:
                target.append((box[0][axis] + box[1][axis]) / 2)
    return [target[0], target[1], box[1][2] + 0.005 + HOLD]
''',
    "toward": '''
def toward(start, end):
    """The move_parallel direction along the larger horizontal gap from start's centre to end's."""
    a = get_obj_pos(start)
    b = get_obj_pos(end)
    dx = b[0] - a[0]
    dy = b[1] - a[1]
    if abs(dy) >= abs(dx):
        return "right" if dy > 0 else "left"
    return "front" if dx > 0 else "back"
''',
    "distance_along": '''
def distance_along(start, end):
    """The larger horizontal gap between the two centres: how far a push must go."""
    a = get_obj_pos(start)
    b = get_obj_pos(end)
    return max(abs(b[0] - a[0]), abs(b[1] - a[1]))
''',
    "main_axis": '''
def main_axis(a, b):
    """0 (x) or 1 (y): the table axis of the larger gap from position a to position b (y on a tie)."""
    return 1 if abs(b[1] - a[1]) >= abs(b[0] - a[0]) else 0
''',
    "paddle_start": '''
def paddle_start(obj, goal):
    """Behind obj as seen from goal, PADDLE m off its side (clear of the tool's width), h/1.3
    below its top: where the closed fingers or the active cup start a push."""
    pos = get_obj_pos(obj)
    aim = get_obj_pos(goal)
    size = get_obj_size(obj)
    axis = main_axis(pos, aim)
    side = 1 if aim[axis] > pos[axis] else -1
    start = [pos[0], pos[1], get_obj_bbox(obj)[1][2] - size[2] / 1.3]
    start[axis] = pos[axis] - side * (size[axis] / 2 + PADDLE)
    return start
''',
    "paddle_angle": '''
def paddle_angle(obj, goal):
    """The tool yaw that lays the closed fingers across the push (along x for a push along y)."""
    pos = get_obj_pos(obj)
    aim = get_obj_pos(goal)
    return 1.5707963 if main_axis(pos, aim) == 1 else 0.0
''',
    "paddle_travel": '''
def paddle_travel(obj, goal):
    """From the start behind obj (PADDLE m off its side) until obj's centre is over the goal's:
    the tool's face, FACE m ahead of the tool point, then touches obj's back."""
    pos = get_obj_pos(obj)
    aim = get_obj_pos(goal)
    axis = main_axis(pos, aim)
    return abs(aim[axis] - pos[axis]) + PADDLE - FACE
''',
    "is_lid": '''
def is_lid(part):
    """A hinged lid is a thin plate, lying flat or standing up; a drawer is a box."""
    size = get_obj_size(part)
    thin = min(size)
    middle = size[0] + size[1] + size[2] - thin - max(size)
    return thin < 0.25 * middle
''',
    "body_under": '''
def body_under(part, handle):
    """The widest object whose top meets the part's lower edge: the body a lid closes onto."""
    box = get_obj_bbox(part)
    best = ""
    best_key = [2, 0.0]
    for name in get_obj_names():
        if name == part or name == handle:
            continue
        other = get_obj_bbox(name)
        gap = max(other[0][0] - box[1][0], box[0][0] - other[1][0], other[0][1] - box[1][1],
                  box[0][1] - other[1][1], 0.0)
        step = abs(other[1][2] - box[0][2])
        area = (other[1][0] - other[0][0]) * (other[1][1] - other[0][1])
        key = [0, -area] if gap <= 0.02 and step <= 0.03 else [1, gap + step]
        if key < best_key:
            best = name
            best_key = key
    return best
''',
    "swing_target": '''
def swing_target(lid, handle, closing):
    """Where a lid's handle goes: straight above the hinge to open, onto the body's free edge to close."""
    centre = get_obj_pos(lid)
    grip = get_obj_pos(handle)
    if closing:
        body = get_obj_bbox(body_under(lid, handle))
        middle = [(body[0][0] + body[1][0]) / 2, (body[0][1] + body[1][1]) / 2]
        axis = 0 if abs(centre[0] - middle[0]) >= abs(centre[1] - middle[1]) else 1
        hinge_side = 1 if centre[axis] > middle[axis] else -1
        target = [middle[0], middle[1], body[1][2]]
        target[axis] = middle[axis] - hinge_side * (body[1][axis] - body[0][axis]) / 2
        return target
    size = get_obj_size(lid)
    axis = 0 if abs(grip[0] - centre[0]) >= abs(grip[1] - centre[1]) else 1
    handle_side = 1 if grip[axis] > centre[axis] else -1
    hinge = centre[axis] - handle_side * size[axis] / 2
    target = [centre[0], centre[1], grip[2] + abs(grip[axis] - hinge)]
    target[axis] = hinge
    return target
''',
    "handle_top": '''
def handle_top(handle):
    """The middle of a handle's top: where the tool takes it from above."""
    low, high = get_obj_bbox(handle)
    return [(low[0] + high[0]) / 2, (low[1] + high[1]) / 2, high[2]]
''',
    "handle_front": '''
def handle_front(handle, part, back):
    """The point `back` metres before a handle's face on the side toward the handle, level with the
    bar, and the side it is faced from: a closed drawer's handle is held there pointing down,
    because onto its top the wrist sweeps what waits on the cabinet. A part that does not slide
    along y has no such face: its side is "down", and the point is on the handle's top."""
    side = toward(handle, part)
    low, high = get_obj_bbox(handle)
    if side == "left":
        face = high[1] + back
    elif side == "right":
        face = low[1] - back
    else:
        return [handle_top(handle), "down"]
    return [[(low[0] + high[0]) / 2, face, (low[2] + high[2]) / 2], side]
''',
    "bar_yaw": '''
def bar_yaw(handle):
    """The tool yaw, pointing down, that lays the hand's long side along the handle's bar."""
    size = get_obj_size(handle)
    return 1.5707963267948966 if size[0] >= size[1] else 0.0
''',
    "safe_height": '''
def safe_height(part):
    """Where the tool comes down from in front of a drawer: 9 cm over the tallest thing whose
    footprint meets the drawer's and that starts below its top (its cabinet), high above what
    stands beside it and within the arm's reach."""
    box = get_obj_bbox(part)
    top = box[1][2]
    for name in get_obj_names():
        if name == part or is_table(name):
            continue
        other = get_obj_bbox(name)
        meets_x = other[0][0] < box[1][0] and box[0][0] < other[1][0]
        meets_y = other[0][1] < box[1][1] and box[0][1] < other[1][1]
        if meets_x and meets_y and other[0][2] < box[1][2]:
            top = max(top, other[1][2])
    return top + 0.09
''',
    "table_top": '''
def table_top():
    """The height of the table's top."""
    for name in get_obj_names():
        if is_table(name):
            return get_obj_bbox(name)[1][2]
    return 0.0
''',
    "climb": '''
def climb(part):
    """How far the tool rises before it travels to a drawer's safe height: from the table's top to
    there, so that wherever the last step left it (low on the board after a push, say) it crosses
    the cabinet top above what waits there, as the expert does, not on a slope through it."""
    return safe_height(part) - table_top()
''',
    "slide_travel": '''
def slide_travel(drawer, handle):
    """0.85 of the drawer's depth along the line from its centre to its handle."""
    size = get_obj_size(drawer)
    a = get_obj_pos(drawer)
    b = get_obj_pos(handle)
    return 0.85 * size[main_axis(a, b)]
''',
}

HELPERS: Mapping[str, tuple[str, ...]] = MappingProxyType(
    {
        "rise": (),
        "is_table": (),
        "open_part": ("is_table",),
        "drop_pose": ("is_table", "open_part"),
        "place_position": ("is_table",),
        "toward": (),
        "distance_along": (),
        "main_axis": (),
        "paddle_start": ("main_axis",),
        "paddle_angle": ("main_axis",),
        "paddle_travel": ("main_axis",),
        "is_lid": (),
        "body_under": (),
        "swing_target": ("body_under",),
        "handle_top": (),
        "handle_front": ("toward", "handle_top"),
        "bar_yaw": (),
        "safe_height": ("is_table",),
        "table_top": ("is_table",),
        "climb": ("safe_height", "table_top"),
        "slide_travel": ("main_axis",),
    }
)
"""Every helper in the order a program defines them, with the helpers it calls."""


def helper_source(name: str, embodiment: Embodiment) -> str:
    """The text of one helper for one end effector."""
    text = _SOURCES[name].strip("\n").replace("HOLD", HOLD_HEIGHT[embodiment])
    return text.replace("PADDLE", PADDLE_OFF[embodiment]).replace("FACE", PUSH_FACE[embodiment])
