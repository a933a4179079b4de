"""``stack-blocks``: the top-level module of chapter 5 (thesis §5.3.2, §7.4, appendix A).

"At this level, the sequence of operations is simply: locate the parts,
pick them up one by one, and stack them at a predefined location" (§7.4).
It "can be regarded as 'a plan'" (§5.6): ``plans/stack-blocks.txt`` is the
same sequence written as one.
"""
from __future__ import annotations

from somass.modules.stereo.design import FAMILY
from somass.registry import Ref, behaviour, param


@behaviour(
    "stack-blocks",
    objective="Pick up the three blocks one by one and stack them at place, at predefined heights.",
    params=(param("place", "transform", "in", "where the stack is built (predefined)"),
            param("view", "transform", "in", "where the hand is in view of both cameras (predefined)")),
    assumptions=("three blocks in view of both cameras, in a line, apart", "place is clear and out of the way"),
    uses=("get-three-blocks-stereo", "pick", "hand-move-to-place", "put-on"),
    failures=("(its callees')",),
    requires=("hand-empty",), ensures=("hand-empty",),
    knows=("location: place, predefined", "location: view, where the cameras see the hand", "height: the stacking heights, 0, one and two cubes"),
    senses=(), coupling="blind",
    section="§5.3.2, §7.4, appendix A", family=FAMILY,
)
def stack_blocks(ctx, place, view):
    box: dict[str, object] = {}
    refs = [Ref(n, lambda n=n: box[n], lambda v, n=n: box.__setitem__(n, v)) for n in ("b1", "b2", "b3")]
    ctx.call("get-three-blocks-stereo", *refs)
    for level, name in enumerate(("b1", "b2", "b3")):
        ctx.call("pick", box[name])
        ctx.call("hand-move-to-place", place)
        ctx.call("put-on", level * ctx.cube)
        ctx.call("hand-move-to-place", view)
