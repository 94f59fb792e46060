"""Pictures of a world and its check, for people (SPEC §9).

:func:`to_dot` gives Graphviz DOT through networkx's ``nx_pydot`` bridge and
``pydot``; :func:`draw_png` draws small worlds with matplotlib. Both mark
the irreversible transitions (red), the unknown ones (orange, dashed), the
initial states (double outline) and the frontier (dashed outline), and
highlight one witness path (blue): by default that of the first
irreversible pair of the report.

Neither pydot nor matplotlib is imported before a picture is asked for, and
no pyplot figure is left open.
"""

from __future__ import annotations

from pathlib import Path as FilePath
from typing import Any

import networkx as nx

import lts
from lts._validate import require_count, require_path
from reversibility.checking import CheckReport, check

__all__ = ["MAX_PNG_STATES", "draw_png", "picture_graph", "to_dot", "write_dot"]

#: Worlds above this many states are refused by :func:`draw_png`: the picture would be a blot.
MAX_PNG_STATES = 200

IRREVERSIBLE_COLOR = "red"
UNKNOWN_COLOR = "orange"
WITNESS_COLOR = "blue"
PLAIN_COLOR = "gray40"
#: Graphviz colour names matplotlib does not know.
_MPL_COLORS = {"gray40": "0.4"}


def _witness_edges(
    report: CheckReport, witness: tuple[Any, Any] | None
) -> tuple[set[tuple[Any, Any, Any]], tuple[Any, Any] | None]:
    if witness is not None:
        if not isinstance(witness, tuple) or len(witness) != 2:
            raise lts.LtsTypeError(f"witness={witness!r} must be a pair (state, action) or None")
        report.verdict(*witness)  # an enabled pair of the report, or LtsError
    pair = witness
    if pair is None and report.irreversible:
        pair = report.irreversible[0]
    if pair is None:
        return set(), None
    edges = {(u, v, b) for u, b, v in report.trace(pair[0])}
    return edges, pair


def picture_graph(
    G: nx.MultiDiGraph,
    *,
    report: CheckReport | None = None,
    witness: tuple[Any, Any] | None = None,
) -> nx.MultiDiGraph:
    """A copy of ``G`` whose nodes are ``n0, n1, ...`` with labels, colours and styles.

    The attributes are Graphviz's (``label``, ``color``, ``style``,
    ``penwidth``, ``peripheries``), read by :func:`to_dot` and
    :func:`draw_png`. ``report`` defaults to :func:`~reversibility.check`
    of ``G``; ``witness`` is the pair whose witness is highlighted.

    Parameters
    ----------
    G : networkx.MultiDiGraph
        The world.
    report : CheckReport, optional
        A report of ``G`` whose verdicts colour the transitions.
    witness : tuple, optional
        The pair ``(s, a)`` whose witness is highlighted; by default the first irreversible
        pair of the report.

    Returns
    -------
    networkx.MultiDiGraph
        The picture's graph: nodes ``n0, n1, ...`` with ``label``, ``color`` and ``style``
        attributes.

    Examples
    --------
    >>> from lts.examples import door
    >>> P = picture_graph(door())
    >>> sorted((d["label"], d["color"]) for _, _, d in P.edges(data=True))
    [("'break'", 'red'), ("'close'", 'gray40'), ("'open'", 'gray40')]
    """
    lts.check_world(G)
    if report is not None and not isinstance(report, CheckReport):
        raise lts.LtsTypeError(
            f"report={report!r} is {type(report).__name__}, expected a CheckReport or None"
        )
    if report is None:
        report = check(G)
    bad = set(report.irreversible)
    unknown = set(report.unknown)
    highlighted, pair = _witness_edges(report, witness)
    names = {x: f"n{i}" for i, x in enumerate(G)}
    P = nx.MultiDiGraph()
    for x, name in names.items():
        attrs: dict[str, Any] = {"label": repr(x), "shape": "ellipse"}
        if x in report.initial:
            attrs["peripheries"] = 2
        if x in report.frontier:
            attrs["style"] = "dashed"
        P.add_node(name, **attrs)
    for s, t, a in G.edges(keys=True):
        color, style, width = PLAIN_COLOR, "solid", 1.0
        if (s, a) in bad:
            color, width = IRREVERSIBLE_COLOR, 2.0
        elif (s, a) in unknown:
            color, style = UNKNOWN_COLOR, "dashed"
        if (s, t, a) in highlighted or (pair == (s, a) and pair in bad):
            width = 3.0
            if (s, a) not in bad:
                color = WITNESS_COLOR
        P.add_edge(
            names[s], names[t], key=repr(a), label=repr(a), color=color, style=style, penwidth=width
        )
    return P


def to_dot(
    G: nx.MultiDiGraph,
    *,
    report: CheckReport | None = None,
    witness: tuple[Any, Any] | None = None,
) -> str:
    """The world as Graphviz DOT text, through ``networkx.nx_pydot`` and ``pydot``.

    Parameters
    ----------
    G : networkx.MultiDiGraph
        The world.
    report, witness
        As for :func:`picture_graph`.

    Returns
    -------
    str
        The DOT text.

    Examples
    --------
    >>> from lts.examples import door
    >>> text = to_dot(door())
    >>> text.startswith("digraph"), "red" in text
    (True, True)
    """
    from networkx.drawing.nx_pydot import to_pydot

    P = picture_graph(G, report=report, witness=witness)
    # pydot needs its attribute values quoted where DOT would misread them.
    for _, d in P.nodes(data=True):
        d["label"] = _quote(d["label"])
    for _, _, d in P.edges(data=True):
        d["label"] = _quote(d["label"])
    P.graph["graph"] = {"rankdir": "LR"}
    dot = to_pydot(P)
    text: str = dot.to_string()
    return text


def _quote(label: str) -> str:
    return '"' + label.replace("\\", "\\\\").replace('"', '\\"') + '"'


def write_dot(
    G: nx.MultiDiGraph,
    path: str | FilePath,
    *,
    report: CheckReport | None = None,
    witness: tuple[Any, Any] | None = None,
) -> None:
    """Write :func:`to_dot` of ``G`` to ``path`` (render with ``dot -Tsvg``).

    Parameters
    ----------
    G : networkx.MultiDiGraph
        The world.
    path : str or pathlib.Path
        Where to write the DOT text.
    report, witness
        As for :func:`picture_graph`.

    """
    lts.check_world(G)
    require_path(path)
    FilePath(path).write_text(to_dot(G, report=report, witness=witness), encoding="utf-8")


def draw_png(
    G: nx.MultiDiGraph,
    path: str | FilePath,
    *,
    report: CheckReport | None = None,
    witness: tuple[Any, Any] | None = None,
    seed: int = 0,
    max_states: int = MAX_PNG_STATES,
) -> None:
    """Draw a small world to a PNG with matplotlib: irreversible edges red, a witness blue.

    Parameters
    ----------
    G : networkx.MultiDiGraph
        The world; at most :data:`MAX_PNG_STATES` states.
    path : str or pathlib.Path
        Where the PNG goes.
    report, witness
        As for :func:`picture_graph`.
    seed : int
        Seed of the spring layout, so the same world gives the same picture.
    max_states : int
        Refuse worlds with more states than this (default :data:`MAX_PNG_STATES`).

    Raises
    ------
    LtsError
        If the world has more than ``max_states`` states (use
        :func:`write_dot` and Graphviz for large worlds).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from lts.examples import door
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "door.png"
    >>> draw_png(door(), out)
    >>> out.read_bytes()[:4]
    b'\\x89PNG'
    """
    lts.check_world(G)
    require_path(path)
    require_count(seed, "seed")
    require_count(max_states, "max_states")
    if G.number_of_nodes() > max_states:
        raise lts.LtsError(
            f"the world has {G.number_of_nodes()} states; draw_png draws at most "
            f"{max_states} (write DOT with write_dot for larger worlds)"
        )
    # A Figure of its own rather than pyplot.figure: no window, no figure left open.
    from matplotlib.figure import Figure

    P = picture_graph(G, report=report, witness=witness)
    pos = nx.spring_layout(P, seed=seed)
    fig = Figure(figsize=(8, 6), dpi=100)
    ax = fig.add_subplot()
    ax.set_axis_off()
    nodes = list(P)
    nx.draw_networkx_nodes(
        P,
        pos,
        ax=ax,
        nodelist=nodes,
        node_color="white",
        edgecolors=["black" if P.nodes[n].get("peripheries") != 2 else "green" for n in nodes],
        linewidths=[2.5 if P.nodes[n].get("peripheries") == 2 else 1.0 for n in nodes],
        node_size=300,
    )
    # Parallel edges are merged for drawing; the strongest mark wins.
    rank = {PLAIN_COLOR: 0, WITNESS_COLOR: 1, UNKNOWN_COLOR: 2, IRREVERSIBLE_COLOR: 3}
    merged: dict[tuple[str, str], dict[str, Any]] = {}
    for u, v, d in P.edges(data=True):
        m = merged.setdefault((u, v), {"labels": [], "color": PLAIN_COLOR, "width": 1.0})
        m["labels"].append(d["label"])
        if rank[d["color"]] > rank[m["color"]]:
            m["color"] = d["color"]
        m["width"] = max(m["width"], d["penwidth"])
    edges = list(merged)
    nx.draw_networkx_edges(
        P,
        pos,
        ax=ax,
        edgelist=edges,
        edge_color=[_MPL_COLORS.get(merged[e]["color"], merged[e]["color"]) for e in edges],
        width=[merged[e]["width"] for e in edges],
        arrows=True,
        connectionstyle="arc3,rad=0.1",
        node_size=300,
    )
    nx.draw_networkx_labels(
        P, pos, ax=ax, labels={n: P.nodes[n]["label"] for n in nodes}, font_size=7
    )
    nx.draw_networkx_edge_labels(
        P,
        pos,
        ax=ax,
        edge_labels={e: ",".join(merged[e]["labels"]) for e in edges},
        font_size=6,
        connectionstyle="arc3,rad=0.1",
    )
    fig.savefig(path, format="png", bbox_inches="tight")
