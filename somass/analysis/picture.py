"""Figure 7-5 drawn: the modules in their levels, each joined to the modules it uses (thesis §7.7).

The graph is a :mod:`networkx` directed graph laid out by its
``multipartite_layout`` with the level as the layer (ground at the bottom),
and drawn with matplotlib: the library lays it out, not code of ours.
Nodes are coloured by figure 7-4's groups.  The format follows the file's
suffix (``.svg`` or ``.png``).
"""
from __future__ import annotations

from pathlib import Path

from somass.analysis.classify import classify
from somass.analysis.hierarchy import children, levels, reachable
from somass.registry import Registry

#: The formats a picture may be written in (matplotlib's names).
FORMATS = ("svg", "png")
#: Colours of figure 7-4's groups (matplotlib's tab10 palette); any other non-ground family takes the last.
COLOURS = {"ground: visual routines": "tab:green", "ground: hand and head motions": "tab:orange",
           "ground: SOMASS sensorless modules": "tab:gray", "ground: other": "tab:olive",
           "non-ground: single": "tab:blue", "non-ground: vision": "tab:cyan", "non-ground: stereo": "tab:purple"}
OTHER = "tab:red"
INCH_PER_NODE = 1.4     #: figure width per module of the widest level (inches), so that labels do not overlap
INCH_PER_LEVEL = 1.3    #: figure height per level (inches)
PNG_DPI = 100           #: resolution of a PNG (dots per inch)


def graph(registry: Registry, roots=None):
    """The networkx DiGraph of the modules (all, or those reached from *roots*), with 'level' and 'group'."""
    import networkx as nx

    kids = children(registry)
    names = list(kids) if not roots else reachable(registry, roots)
    lv = levels(registry)
    groups = {c.name: c.group for c in classify(registry)}
    g = nx.DiGraph()
    families = {s.name: s.family for s in registry}
    for n in sorted(names, key=lambda n: (families[n], n)):   # a layer keeps this order: families side by side
        g.add_node(n, level=lv[n], group=groups[n])
    for n in names:
        for c in kids[n]:
            g.add_edge(n, c)
    return g


def draw(registry: Registry, path: str | Path, roots=None, fmt: str | None = None) -> None:
    """Write the picture to *path* in *fmt* (default: from its suffix)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import networkx as nx

    fmt = fmt or Path(path).suffix.lstrip(".").lower()
    if fmt not in FORMATS:
        raise ValueError(f"a picture is written as {' or '.join(FORMATS)}, not {fmt!r}")
    g = graph(registry, roots)
    pos = nx.multipartite_layout(g, subset_key="level", align="horizontal")
    top = max((d["level"] for _, d in g.nodes(data=True)), default=0)
    widest = max((sum(1 for _, d in g.nodes(data=True) if d["level"] == k) for k in range(top + 1)), default=1)
    fig, ax = plt.subplots(figsize=(max(8.0, INCH_PER_NODE * widest), INCH_PER_LEVEL * (top + 2)))
    try:
        colours = [COLOURS.get(d["group"], OTHER) for _, d in g.nodes(data=True)]
        nx.draw_networkx_edges(g, pos, ax=ax, arrows=True, arrowsize=8, edge_color="0.6", width=0.6)
        nx.draw_networkx_nodes(g, pos, ax=ax, node_color=colours, node_size=120)
        nx.draw_networkx_labels(g, pos, ax=ax, font_size=7, verticalalignment="bottom")
        ax.set_title("Levels in the hierarchy of behavioural modules (thesis figure 7-5): ground at level 0")
        ax.set_axis_off()
        for name, colour in COLOURS.items():
            if any(d["group"] == name for _, d in g.nodes(data=True)):
                ax.scatter([], [], color=colour, label=name)
        ax.legend(loc="upper left", fontsize=7, frameon=False)
        fig.savefig(path, format=fmt, dpi=PNG_DPI, bbox_inches="tight", metadata=_metadata(fmt))
    finally:
        plt.close(fig)


def _metadata(fmt: str) -> dict:
    """No date in an SVG, so the same registry draws the same file."""
    return {"Date": None} if fmt == "svg" else {}
