"""``stack-two-blocks``: the top-level module of chapter 6 (thesis §6.3, §7.5, appendix A).

    view-separate; view-facing; b = choose a block; pick(b)
    view-closeup; head-vertical(y); align-blocks; view-gap; hand-put-block-down

``pick`` is chapter 5's, reused unchanged (§6.3).  ``head-vertical(y)``
"increases the tilt angle" (§7.5): the head rises :data:`RISE` mm round the
blocks so it looks down on them at some 20-30° more (§6.3: "moves up and looks
down at the block at an angle of about 20-30 degrees").
``plans/stack-two-blocks.txt`` is the same sequence written as a plan.
"""
from __future__ import annotations

from typing import Any

from somass.modules.active.design import FAMILY
from somass.registry import Ref, behaviour

RISE = 120.0    #: mm the head rises round the blocks after the close-up (head-vertical's y)


@behaviour(
    "stack-two-blocks",
    objective="Stack one block on the other with the moving stereo head: separate and face the blocks, pick "
              "one, close up, look down, align, come down to the gap, put the block down.",
    assumptions=("two blocks a few cm apart at random yaw, in view of the head", "the hand is empty, in view"),
    uses=("view-separate", "view-facing", "choose-block", "pick", "view-closeup", "head-vertical",
          "align-blocks", "view-gap", "hand-put-block-down"),
    failures=("(its callees')",),
    requires=("hand-empty",), ensures=("hand-empty",),
    knows=("height: the head's rise before align-blocks, 120 mm",), senses=(), coupling="blind",
    section="§6.3, §7.5, appendix A", family=FAMILY,
)
def stack_two_blocks(ctx):
    box: dict[str, Any] = {}
    b = Ref("b", lambda: box["b"], lambda v: box.__setitem__("b", v))
    ctx.call("view-separate")
    ctx.call("view-facing")
    ctx.call("choose-block", b)
    ctx.call("pick", box["b"])
    ctx.call("view-closeup")
    ctx.call("head-vertical", RISE)
    ctx.call("align-blocks")
    ctx.call("view-gap")
    ctx.call("hand-put-block-down")
