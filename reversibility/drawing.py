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
from lts._files import save_figure, write_file
from lts._validate import require_count, require_path
from reversibility.checking import CheckReport, check

__all__ = [
    "FOCUS_PAIRS",
    "MAX_PNG_STATES",
    "draw_png",
    "focus",
    "picture_graph",
    "to_dot",
    "write_dot",
]

#: Pictures of more states are refused by :func:`draw_png`: the picture would be a blot.
MAX_PNG_STATES = 200
#: The irreversible pairs whose witnesses a picture draws by default (:func:`focus`).
FOCUS_PAIRS = 1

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
    # Each label quoted once, here, as Graphviz reads a quoted string (``\\`` and
    # ``\"``); pydot leaves a quoted value as it is. Left to pydot, a backslash would
    # stay single (Graphviz reads ``\n`` in a label as a line break) and a repr like
    # ``"it's"`` would pass for a quoted value and lose its quotes.
    for _, d in P.nodes(data=True):
        d["label"] = _quote(d["label"])
    for u, v, k in list(P.edges(keys=True)):
        d = P.edges[u, v, k]
        d.pop("key", None)
        d["label"] = _quote(d["label"])
    P.graph["graph"] = {"rankdir": "LR"}
    dot = to_pydot(P)
    text: str = dot.to_string()
    return text


def _quote(label: str) -> str:
    """``label`` as a DOT quoted string that Graphviz reads back as ``label``."""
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
    write_file(path, to_dot(G, report=report, witness=witness))


def focus(
    G: nx.MultiDiGraph,
    report: CheckReport,
    *,
    pairs: Any = None,
    depth: int = 1,
) -> set[Any]:
    """The states a picture of ``report`` draws: the witnesses and their neighbourhood.

    For each pair (by default the first :data:`FOCUS_PAIRS` irreversible pairs
    of the report, or the initial states when none is irreversible): the
    states of its witness trace, the pair's state and its outcomes; then
    every state within ``depth`` steps of those, either way along a
    transition.

    Parameters
    ----------
    G : networkx.MultiDiGraph
        The world of ``report``.
    report : CheckReport
        A report of ``G``.
    pairs : iterable of tuple, optional
        The pairs whose witnesses are drawn.
    depth : int
        Steps around the witnesses.

    Returns
    -------
    set
        States of ``G``.

    Raises
    ------
    LtsTypeError
        If ``report`` is not a CheckReport or ``depth`` not a count.
    LtsError
        If a pair is not an enabled pair of the report.

    Notes
    -----
    ``O(k (n + m))`` for ``k`` pairs: one trace each, and a breadth-first
    search to ``depth`` over the transitions both ways.

    Examples
    --------
    >>> from lts.examples import door
    >>> G = door()
    >>> sorted(focus(G, check(G), depth=0))
    ['broken', 'closed']
    >>> sorted(focus(G, check(G), depth=1))
    ['broken', 'closed', 'open']
    """
    lts.check_world(G)
    if not isinstance(report, CheckReport):
        raise lts.LtsTypeError(
            f"report={report!r} is {type(report).__name__}, expected a CheckReport"
        )
    require_count(depth, "depth")
    chosen = list(report.irreversible[:FOCUS_PAIRS]) if pairs is None else list(pairs)
    core: set[Any] = set()
    for pair in chosen:
        if not isinstance(pair, tuple) or len(pair) != 2:
            raise lts.LtsTypeError(f"pairs holds {pair!r}, not a pair (state, action)")
        s, a = pair
        report.verdict(s, a)  # an enabled pair of the report, or LtsError
        core.add(report.start(s))
        core.update(x for u, _, x in report.trace(s) for x in (u, x))
        core.add(s)
        core.update(lts.post(G, s, a))
    if not chosen:
        core.update(x for x in report.initial if x in G)
    return set(_rings(G, core, depth))


def _rings(G: nx.MultiDiGraph, core: set[Any], depth: int) -> dict[Any, int]:
    """Each state within ``depth`` steps of ``core`` (either way), with its distance."""
    dist = dict.fromkeys(core, 0)
    layer = set(core)
    for k in range(1, depth + 1):
        nxt: set[Any] = set()
        for x in layer:
            nxt.update(y for y in G.successors(x) if y not in dist)
            nxt.update(y for y in G.predecessors(x) if y not in dist)
        for y in nxt:
            dist[y] = k
        layer = nxt
        if not layer:
            break
    return dist


def _layers(
    G: nx.MultiDiGraph, P: nx.MultiDiGraph, names: dict[Any, str], roots: Any
) -> dict[str, tuple[float, float]]:
    """Positions: columns by breadth-first depth from the initial states, rows ordered by
    the mean row of their predecessors (one sweep), so that no two states overlap."""
    drawn = {names[x]: x for x in names}
    depth: dict[str, int] = {}
    frontier = [names[x] for x in roots if x in names]
    for n in frontier:
        depth[n] = 0
    while frontier:
        nxt = []
        for u in frontier:
            for v in P.successors(u):
                if v not in depth:
                    depth[v] = depth[u] + 1
                    nxt.append(v)
        frontier = nxt
    # States not reached inside the picture: after the deepest, by their order in G.
    column = max(depth.values(), default=-1) + 1
    for n in P:
        if n not in depth:
            depth[n] = column
    columns: dict[int, list[str]] = {}
    for n in P:
        columns.setdefault(depth[n], []).append(n)
    pos: dict[str, tuple[float, float]] = {}
    for c in sorted(columns):
        members = columns[c]

        def weight(n: str) -> float:
            rows = [pos[u][1] for u in P.predecessors(n) if u in pos]
            return sum(rows) / len(rows) if rows else 0.0

        members.sort(key=lambda n: (weight(n), repr(drawn[n])))
        middle = (len(members) - 1) / 2
        for i, n in enumerate(members):
            pos[n] = (float(c), middle - i)
    return _folded(pos, columns)


def _folded(
    pos: dict[str, tuple[float, float]], columns: dict[int, list[str]]
) -> dict[str, tuple[float, float]]:
    """Long pictures (more than :data:`_BAND_COLUMNS` columns) folded into bands, one under
    the other, so that the picture stays about as wide as it is high."""
    if len(columns) <= _BAND_COLUMNS:
        return pos
    height = max(len(members) for members in columns.values()) + 1.5
    folded = {}
    for n, (x, y) in pos.items():
        band, column = divmod(int(x), _BAND_COLUMNS)
        folded[n] = (float(column), y - band * height)
    return folded


def _short(text: str, limit: int) -> str:
    return text if len(text) <= limit else text[: limit - 1] + "\u2026"


def draw_png(
    G: nx.MultiDiGraph,
    path: str | FilePath,
    *,
    report: CheckReport | None = None,
    witness: tuple[Any, Any] | None = None,
    seed: int = 0,
    max_states: int = MAX_PNG_STATES,
    pairs: Any = None,
    depth: int | None = None,
) -> None:
    """Draw a world, or the part of it that matters, to a PNG with matplotlib.

    With ``depth`` the picture holds the witnesses of ``pairs`` (by default
    the first irreversible pairs of the report) and their neighbourhood to
    ``depth`` steps (:func:`focus`), whatever the size of the world; without
    it, the whole world. States stand in columns by breadth-first depth from
    the initial states; irreversible transitions are red, a witness blue,
    unknown ones orange and dashed; initial states have a green outline,
    frontier states a dashed one, and states with transitions that are not
    drawn a dotted one. Labels keep one font size whatever the picture's size;
    long ones are shortened and written in full in a table under the legend.

    Parameters
    ----------
    G : networkx.MultiDiGraph
        The world.
    path : str or pathlib.Path
        Where the PNG goes.
    report, witness
        As for :func:`picture_graph`.
    seed : int
        Kept for callers of the former spring layout; the layered layout is
        deterministic and does not use it.
    max_states : int
        Refuse a picture of more states than this (default :data:`MAX_PNG_STATES`).
    pairs : iterable of tuple, optional
        With ``depth``: the pairs whose witnesses are drawn.
    depth : int, optional
        Draw the witnesses' neighbourhood to this many steps; ``None`` draws the world.

    Raises
    ------
    LtsError
        If the picture would hold more than ``max_states`` states: the message
        says to choose a smaller ``--depth`` (of ``reversibility check --png``).

    Notes
    -----
    ``O(n + m)`` for the picture's ``n`` states and ``m`` transitions after
    :func:`focus`; matplotlib's drawing dominates.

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
    if depth is not None:
        require_count(depth, "depth")
    if report is not None and not isinstance(report, CheckReport):
        raise lts.LtsTypeError(
            f"report={report!r} is {type(report).__name__}, expected a CheckReport or None"
        )
    if report is None:
        report = check(G)
    states = set(G) if depth is None else focus(G, report, pairs=pairs, depth=depth)
    if len(states) > max_states:
        hint = (
            "a smaller --depth draws fewer"
            if depth is not None
            else "--png with --depth K draws the witnesses and K steps around them"
        )
        raise lts.LtsError(
            f"the picture would have {len(states)} states; a picture draws at most "
            f"{max_states} ({hint})"
        )
    if witness is None and pairs is not None:
        pairs = list(pairs)
        witness = pairs[0] if pairs else None
    if depth is None:
        sub = G
    else:
        core = focus(G, report, pairs=pairs, depth=0)
        dist = _rings(G, core, depth)
        sub = nx.MultiDiGraph()
        sub.add_nodes_from((x, G.nodes[x]) for x in G if x in dist)
        sub.graph.update(G.graph)
        sub.add_edges_from(
            (u, v, a, d)
            for u, v, a, d in G.edges(keys=True, data=True)
            if u in dist and v in dist and min(dist[u], dist[v]) < max(depth, 1)
        )
    full = picture_graph(sub, report=report, witness=witness)
    _draw(G, full, states, report, path, focus(G, report, pairs=pairs, depth=0))


_NODE_CHARS = 18
#: Columns (breadth-first levels) side by side before a picture folds into another band.
_BAND_COLUMNS = 10
#: Pictures with more drawn edges than this label only the witness and the focus pairs'.
_LABELLED_EDGES = 24
#: The light colours of the unlabelled edges.
_LIGHT = {IRREVERSIBLE_COLOR: "#f0a8a8", PLAIN_COLOR: "0.75", UNKNOWN_COLOR: "#ffd59a"}
_EDGE_CHARS = 16
_FONT = 9


def _draw(
    G: nx.MultiDiGraph,
    P: nx.MultiDiGraph,
    states: set[Any],
    report: CheckReport,
    path: str | FilePath,
    core: set[Any],
) -> None:
    # A Figure of its own rather than pyplot.figure: no window, no figure left open.
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    order = [x for x in G if x in states]
    names = {x: f"n{i}" for i, x in enumerate(order)}
    pos = _layers(G, P, names, sorted((x for x in report.initial if x in states), key=repr))
    columns = max((x for x, _ in pos.values()), default=0) + 1
    ys = [y for _, y in pos.values()] or [0.0]
    rows = max(ys) - min(ys) + 1
    table: list[str] = []

    def label(text: str, limit: int) -> str:
        if len(text) <= limit:
            return text
        key = f"[{len(table) + 1}]"
        table.append(f"{key} {text}")
        return f"{_short(text, limit - len(key) - 1)} {key}"

    node_labels = {n: label(P.nodes[n]["label"], _NODE_CHARS) for n in P}
    width = max(6.0, 2.2 * columns)
    height = max(3.0, 0.9 * rows) + 0.3 * (len(table) + 8)
    fig = Figure(figsize=(width, height), dpi=100)
    ax = fig.add_subplot()
    ax.set_axis_off()
    nodes = list(P)
    cut = {
        names[x]
        for x in states
        if any(y not in states for y in G.successors(x))
        or any(y not in states for y in G.predecessors(x))
    }
    initial = {names[x] for x in report.initial if x in names}
    frontier = {names[x] for x in report.frontier if x in names}
    for n in nodes:
        style = "dashed" if n in frontier else "dotted" if n in cut else "solid"
        x, y = pos[n]
        ax.text(
            x,
            y,
            node_labels[n],
            ha="center",
            va="center",
            fontsize=_FONT,
            zorder=3,
            bbox={
                "boxstyle": "round,pad=0.3",
                "fc": "white",
                "ec": "green" if n in initial else "black",
                "lw": 2.5 if n in initial else 1.2,
                "ls": style,
            },
        )
    rank = {PLAIN_COLOR: 0, WITNESS_COLOR: 1, UNKNOWN_COLOR: 2, IRREVERSIBLE_COLOR: 3}
    merged: dict[tuple[str, str], dict[str, Any]] = {}
    for u, v, d in P.edges(data=True):
        m = merged.setdefault(
            (u, v), {"labels": [], "color": PLAIN_COLOR, "width": 1.0, "style": "solid"}
        )
        m["labels"].append(d["label"])
        if rank[d["color"]] > rank[m["color"]]:
            m["color"] = d["color"]
        if d["style"] == "dashed":
            m["style"] = "dashed"
        m["width"] = max(m["width"], d["penwidth"])
    edges = list(merged)
    # Few edges: every one labelled; more: the witness and the focus's own, the rest
    # thin and light, so that the labels that matter can be read.
    inner = {names[x] for x in core if x in names}
    quiet = set()
    if len(edges) > _LABELLED_EDGES:
        quiet = {
            e for e in edges if merged[e]["width"] < 3.0 and not (e[0] in inner and e[1] in inner)
        }
    for e in quiet:
        light = _LIGHT.get(merged[e]["color"], merged[e]["color"])
        merged[e]["color"], merged[e]["width"] = light, 0.8
    nx.draw_networkx_edges(
        P,
        pos,
        ax=ax,
        edgelist=edges,
        edge_color=[_MPL_COLORS.get(merged[e]["color"], merged[e]["color"]) for e in edges],
        width=[merged[e]["width"] for e in edges],
        style=[merged[e]["style"] for e in edges],
        arrows=True,
        arrowsize=14,
        connectionstyle="arc3,rad=0.12",
        nodelist=nodes,
        # Where an arrow stops: about the box of the state's label (an area in points²).
        node_size=[min(18 + 5.4 * len(node_labels[n]), 64) ** 2 for n in nodes],
    )
    edge_labels = {
        e: label(", ".join(merged[e]["labels"]), _EDGE_CHARS)
        for e in edges
        if e[0] != e[1] and e not in quiet
    }
    nx.draw_networkx_edge_labels(
        P,
        pos,
        ax=ax,
        edge_labels=edge_labels,
        font_size=_FONT - 1,
        connectionstyle="arc3,rad=0.12",
        bbox={"boxstyle": "round,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.8},
    )
    for (u, v), m in merged.items():
        if u == v and (u, v) not in quiet:  # self-loops: the label above the state
            x, y = pos[u]
            ax.annotate(
                label(", ".join(m["labels"]), _EDGE_CHARS),
                (x, y + 0.3),
                ha="center",
                fontsize=_FONT - 1,
            )
    colors = {P.edges[e]["color"] for e in P.edges}
    box: dict[str, Any] = {"marker": "s", "ls": "", "mfc": "white", "ms": 11}
    entries: list[tuple[bool, dict[str, Any], str]] = [
        (
            IRREVERSIBLE_COLOR in colors,
            {"color": IRREVERSIBLE_COLOR, "lw": 2},
            "irreversible transition",
        ),
        (
            WITNESS_COLOR in colors,
            {"color": WITNESS_COLOR, "lw": 3},
            "witness: a shortest way there",
        ),
        (
            UNKNOWN_COLOR in colors,
            {"color": UNKNOWN_COLOR, "lw": 1, "ls": "--"},
            "unknown: depends on the frontier",
        ),
        (PLAIN_COLOR in colors, {"color": "0.4", "lw": 1}, "transition"),
        (
            bool(quiet),
            {"color": _LIGHT[IRREVERSIBLE_COLOR], "lw": 1},
            "light: away from the witness (no label)",
        ),
        (bool(initial), {**box, "mec": "green", "mew": 2.5}, "initial state"),
        (True, {**box, "mec": "black"}, "state"),
        (
            bool(cut - frontier),
            {**box, "mec": "black", "ls": ""},
            "dotted: has transitions not drawn",
        ),
        (bool(frontier), {**box, "mec": "black"}, "dashed: frontier (not explored)"),
    ]
    handles = [Line2D([], [], label=text, **style) for wanted, style, text in entries if wanted]
    shown = f"{len(states)} of {report.n_states} states"
    ax.legend(
        handles=handles,
        loc="upper left",
        bbox_to_anchor=(0, 0),
        fontsize=_FONT,
        title=shown,
        title_fontsize=_FONT,
        frameon=False,
        ncols=2,
    )
    if table:
        fig.text(0.02, 0.0, "\n".join(table), fontsize=_FONT - 1, va="top", family="monospace")
    ax.margins(0.12)
    ax.set_xlim(-0.5, columns - 0.5)
    save_figure(fig, path, format="png", bbox_inches="tight")
