"""What the thesis states about its own programs, as data to set beside ours (thesis §7.2, §7.6-7.8, appendix A.3).

Appendix A.3 gives the hierarchy of each experiment's program; figure 7-4
lists the ground and non-ground modules; §7.8 the size of the system; §7.6
and §3.6.2 which modules were reused unchanged or modified.  ``somass
analyse`` compares what it derives from the registry with these, so a
difference is shown, not hidden.  Reading notes on the damaged passages:
A.3 is printed in two columns that the text layout interleaves; each
``parent: children`` row below is one column's entry, read in order.
"""
from __future__ import annotations

#: Appendix A.3: each program's non-ground modules and their children, in the thesis's order.
A3: dict[str, tuple[tuple[str, tuple[str, ...]], ...]] = {
    "single camera": (
        ("reach", ("meeting", "head-follow-hand-to", "find-part", "hand-approach")),
        ("meeting", ("hand-move-to", "head-move-to", "find-hand-marker")),
        ("head-follow-hand-to", ("find-hand-marker", "hand-move-to", "head-follow", "head-look-down")),
        ("find-part", ("find-hand", "get-blocks")),
        ("hand-approach", ("hand-move-track", "hand-move-above", "hand-rotate-to-parallel")),
        ("hand-move-track", ("find-fingertips", "hand-move", "camera-track-tips")),
        ("find-hand", ("close-fingers", "take-picture", "open-fingers", "subtract-pictures", "find-fingertips")),
        ("head-follow", ("find-moving", "head-rotate")),
        ("head-look-down", ("find-hand-marker", "head-rotate")),
        ("hand-move-above", ("hand-move-track",)),
        ("hand-rotate-to-parallel", ("hand-rotate", "camera-track-tips")),
    ),
    "stereo vision": (
        ("stack-blocks", ("get-three-blocks", "pick", "hand-move-to", "put-on")),
        ("pick", ("find-hand-stereo", "calibrate", "hand-move-above-stereo", "hand-move-down-half-stereo",
                  "hand-rotate-to-parallel", "open-fingers", "close-fingers", "hand-move-down", "hand-move-up")),
        ("hand-move-above-stereo", ("hand-move",)),
        ("hand-move-down-half-stereo", ("hand-move-down",)),
        ("put-on", ("hand-move-down", "open-fingers", "hand-move-up")),
    ),
    "active mobile vision": (
        ("stack-two-blocks", ("view-separate", "view-facing", "view-closeup", "pick", "head-vertical",
                              "align-blocks", "view-gap", "hand-put-block-down")),
        ("view-separate", ("get-blocks", "head-horizontal")),
        ("view-facing", ("head-horizontal",)),
        ("view-closeup", ("head-centre", "head-zoom")),
        ("view-gap", ("head-vertical",)),
        ("align-blocks", ("find-hand-stereo", "calibrate-with-block", "hand-move-above-approximate",
                          "hand-with-block-rotate-to-parallel")),
        ("hand-move-above-approximate", ("get-two-blocks", "hand-move")),
        ("hand-move-above-precise", ("get-two-blocks", "get-vertical-edges", "hand-move")),
        ("hand-put-block-down", ("calibrate-with-block", "hand-move-above-approximate", "hand-move-down",
                                 "hand-move-above-precise", "mate-blocks", "open-fingers", "hand-move-up")),
        ("mate-blocks", ("hand-move-down-slowly", "get-two-blocks", "hand-stop")),
        ("hand-with-block-rotate-to-parallel", ("get-two-blocks", "hand-rotate")),
    ),
}

#: Figure 7-4: the list of behavioural modules (find-moving is missing from it, though A.3 has it).
FIG_7_4_VISUAL: tuple[str, ...] = (
    "find-hand-marker", "get-blocks", "find-fingertips", "camera-track-tips", "take-picture", "subtract-pictures",
    "get-three-blocks", "get-two-blocks", "get-vertical-edges")
FIG_7_4_MOTIONS: tuple[str, ...] = (
    "head-move-to", "head-move", "head-rotate", "close-fingers", "open-fingers", "hand-move-to", "hand-move",
    "hand-rotate", "hand-move-up", "hand-move-down", "hand-move-down-slowly", "hand-stop")
FIG_7_4_NON_GROUND: dict[str, tuple[str, ...]] = {
    "single camera": ("reach", "meeting", "head-follow-hand-to", "find-part", "hand-approach", "head-follow",
                      "head-look-down", "find-hand", "hand-move-above", "hand-move-track", "hand-rotate-to-parallel"),
    "stereo vision": ("stack-blocks", "find-hand-stereo", "calibrate", "pick", "put-on", "hand-move-above-stereo",
                      "hand-move-down-half-stereo"),
    "active mobile vision": ("stack-two-blocks", "view-separate", "view-facing", "view-closeup", "view-gap",
                             "align-blocks", "calibrate-with-block", "hand-move-above-approximate",
                             "hand-move-above-precise", "hand-with-block-rotate-to-parallel", "hand-put-block-down",
                             "head-vertical", "head-horizontal", "head-centre", "head-zoom", "mate-blocks"),
}

#: §7.8: the approximate size of the system, lines of code.
SIZES: tuple[tuple[str, str, int], ...] = (
    ("planner", "PROLOG", 6000),
    ("behavioural modules", "PROLOG", 1300),
    ("behavioural modules", "C", 3400),
    ("visual routines", "C", 9700),
    ("robot control", "C", 2000),
    ("robot control", "VAL-II", 200),
)
SIZE_TOTAL = 22600           #: §7.8's total (the rows add up to it)
PLANS_LINES = 502            #: §7.8: "6 plans, with a total amount of 502 lines in the top-level plan"
PLANS_COUNT = 6

#: §7.6 and §3.6.2: how modules were carried from one experiment to the next.
REUSE: tuple[tuple[str, str, str, str], ...] = (
    # module, from, to, how
    ("pick", "stereo vision", "active mobile vision", "unchanged (§7.5, §7.6)"),
    ("calibrate", "stereo vision", "active mobile vision", "unchanged (§7.6)"),
    ("hand-rotate-to-parallel", "single camera", "stereo vision", "unchanged (§7.4)"),
    ("find-hand", "single camera", "stereo vision", "unchanged, in find-hand-stereo's calibration (§3.6.2)"),
    ("head-follow", "single camera", "active mobile vision", "unchanged but for its target's parameters, as head-centre (§3.6.2)"),
    ("hand-move-above-approximate", "stereo vision", "active mobile vision", "modified from hand-move-above-stereo (§7.6)"),
    ("hand-move-down-stereo", "stereo vision", "active mobile vision", "modified (§7.6)"),
)

#: §7.2's pick-and-place of one part, as a plan (the arguments are plan56's for l1ell, b1).
SOMASS_PICK_AND_PLACE = """\
; thesis §7.2: the sequence of calls for the pick-and-place of one part
CALL zpatget(b1.get, RZ(90), -0.5,1.5, RZ(0), -0.5,0.5)
CALL zget(b1.get:RZ(-90))
CALL zmanip(table, RZ(0):RY(90),0,0,2,RZ(180),0,0,2)
CALL zput(b1.put:RZ(0))
"""
