"""PRISM's explicit model files: ``.tra``, ``.lab`` and ``.sta`` (SPEC §13, issue 25).

`PRISM <https://www.prismmodelchecker.org>`_ imports a model from explicit
files (``prism -importtrans w.tra -importlabels w.lab -importstates w.sta
-mdp``), and Storm reads them too (``--explicit w.tra w.lab``):

- ``.tra``: a line ``n_states n_choices n_transitions``, then one line
  ``source choice target probability action`` per transition (an MDP);
- ``.lab``: a line declaring the labels, ``0="init" 1="target"``, then one
  line ``state: label numbers`` per labelled state;
- ``.sta``: the state variables, ``(v)``, then ``number:(value)`` per state:
  written when every state is an int, a bool, or a tuple (of one length) of
  those, PRISM's values, and the states are not simply ``0..n-1``.

:func:`write_prism` writes the three, :func:`read_prism` reads them back (and
DTMC ``.tra`` files, ``n_states n_transitions`` then ``source target
probability``). The files have no room for other labels or graph
attributes: a world with other state labels is written with state numbers
only (use :func:`lts.write_drn` or :func:`lts.save` to keep them).
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Hashable, Iterable, Mapping
from fractions import Fraction
from typing import Any

import networkx as nx
import numpy as np

from lts._flat import (
    TextOut,
    distributions,
    flatten,
    initial_indices,
    is_range,
    label_texts,
    numbering,
    pair_starts,
)
from lts._validate import require_path
from lts.compiled import CompiledLTS
from lts.drn import DEADLOCK_ACTION
from lts.errors import LtsError, LtsFormatError, LtsTypeError

__all__ = ["read_prism", "write_prism"]

_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
#: States written per block, so that writing never holds the whole text.
_WRITE_STATES = 1 << 15
#: How far a choice's probabilities may sum from 1 (PRISM's own default).
_SUM_TOLERANCE = 1e-6


def _action_names(texts: list[str]) -> list[str]:
    """A PRISM identifier per action, distinct, never the deadlock loop's."""
    names: list[str] = []
    used = {DEADLOCK_ACTION}
    for j, text in enumerate(texts):
        name = re.sub(r"[^A-Za-z0-9_]", "_", text) or "_"
        if not _IDENTIFIER.fullmatch(name):
            name = "a_" + name
        if name in used:
            name = f"{name}_{j}"
        used.add(name)
        names.append(name)
    return names


def _prism_value(x: Any) -> str | None:
    if type(x) is bool:
        return "true" if x else "false"
    if type(x) is int:
        return str(x)
    return None


def _valuations(states: Any) -> list[str] | None:
    """Each state as PRISM values ``(1,true)``, or ``None`` if some state is not one."""
    out: list[str] = []
    width = None
    for s in states:
        items = s if type(s) is tuple else (s,)
        if width is None:
            width = len(items)
        values = [_prism_value(x) for x in items]
        if len(items) != width or not items or None in values:
            return None
        out.append("(" + ",".join(v for v in values if v is not None) + ")")
    return out


def _label_name(name: Any) -> str:
    if not isinstance(name, str):
        raise LtsTypeError(f"a PRISM label must be a str, got {name!r}")
    if not _IDENTIFIER.fullmatch(name) or name in ("init", "deadlock"):
        raise LtsError(
            f"the label {name!r} cannot be written: PRISM labels are identifiers, "
            "and init and deadlock are written for the initial and deadlock states"
        )
    return name


def write_prism(
    G: nx.MultiDiGraph | CompiledLTS,
    prefix: str | os.PathLike[str],
    *,
    initial: Hashable | None = None,
    labels: Mapping[str, Iterable[Hashable]] | None = None,
    uniform: bool = False,
) -> dict[Hashable, int]:
    """Write a world as PRISM's explicit files ``PREFIX.tra``, ``PREFIX.lab`` (and ``.sta``).

    Parameters
    ----------
    G : networkx.MultiDiGraph or CompiledLTS
        The world; its ``prob`` gives the probabilities (see ``uniform``).
    prefix : str or os.PathLike
        The files' path without extension.
    initial : state, set or frozenset, optional
        The initial state, or a set of them (label ``init``); by default
        ``G.graph["initial"]``.
    labels : mapping, optional
        More labels, ``{name: collection of states}`` with identifiers as
        names, e.g. ``{"target": goals}``.
    uniform : bool, default False
        As for :func:`lts.write_drn`: ``1/k`` for each of ``k`` outcomes of
        a pair in a world without ``prob``.

    Returns
    -------
    dict
        The state numbering used: state -> number (the world's state order).

    Raises
    ------
    LtsTypeError
        If ``G`` is not a world, ``prefix`` not a path, a label not a str,
        or ``uniform`` not a bool.
    LtsError
        If a label is not an identifier or is ``init``/``deadlock``, a
        named state is not a state, or probabilities are missing (as for
        :func:`lts.write_drn`).
    OSError
        If the files cannot be written.

    See Also
    --------
    read_prism : The reader.
    write_drn : Storm's DRN, which keeps every label.

    Notes
    -----
    Actions are written as identifiers: the label's text with other
    characters replaced by ``_`` (``a_`` before a leading digit, ``_j`` to
    keep two apart). A state without actions gets a self-loop of
    probability 1 with action :data:`lts.drn.DEADLOCK_ACTION` and the label
    ``deadlock``, as PRISM itself does. ``.sta`` is written only when every
    state is a PRISM value (int, bool, or a tuple of them of one length) and
    the states are not ``0..n-1`` (their own numbers); otherwise an existing
    ``PREFIX.sta`` is removed, so that it cannot be read as this world's.
    ``O(n + m)``, written a block of states at a time.

    Examples
    --------
    >>> import os, tempfile
    >>> import lts
    >>> G = lts.from_transitions([(0, "go", 1), (1, "back", 0)])
    >>> prefix = os.path.join(tempfile.mkdtemp(), "ring")
    >>> lts.write_prism(G, prefix, initial=0)
    {0: 0, 1: 1}
    >>> print(open(prefix + ".tra").read(), end="")
    2 2 2
    0 0 1 1.0 go
    1 0 0 1.0 back
    >>> print(open(prefix + ".lab").read(), end="")
    0="init" 1="deadlock"
    0: 0
    >>> sorted(lts.read_prism(prefix + ".tra").edges(keys=True))
    [(0, 1, 'go'), (1, 0, 'back')]
    """
    base = os.fspath(require_path(prefix, "the PRISM files' prefix"))
    if not isinstance(uniform, bool):
        raise LtsTypeError(f"uniform must be True or False, got {uniform!r}")
    if labels is not None and not isinstance(labels, Mapping):
        raise LtsTypeError(f"labels must be a mapping of names to states, got {labels!r}")
    flat = flatten(G)
    n = flat.n_states
    has_initial = initial is not None or flat.graph.get("initial") is not None
    inits = initial_indices(flat, initial) if has_initial else []
    names = ["init", "deadlock"]
    members: list[list[int]] = [list(inits), []]
    for name, states in (labels or {}).items():
        names.append(_label_name(name))
        if isinstance(states, str | bytes) or not isinstance(states, Iterable):
            raise LtsTypeError(f"the states of the label {name!r} must be a collection")
        members.append([flat.index.state_index(s) for s in states])
    prob = distributions(flat, uniform=uniform, fmt="PRISM's .tra")
    actions = _action_names(label_texts(flat.actions))
    ptr = flat.index.out_ptr
    m = len(flat.src)
    # Choices per state (a state without pairs has its deadlock loop), for the header.
    starts = pair_starts(flat)
    pairs_per_state = np.bincount(flat.src[starts[:-1]], minlength=n) if n else np.zeros(0)
    deadlocks = np.flatnonzero(pairs_per_state == 0)
    members[1] = deadlocks.tolist()
    choices = int(pairs_per_state.sum()) + len(deadlocks)
    out = TextOut(base + ".tra")
    ok = False
    try:
        out.write(f"{n} {choices} {m + len(deadlocks)}\n")
        for lo in range(0, n, _WRITE_STATES):
            hi = min(lo + _WRITE_STATES, n)
            first, last = int(ptr[lo]), int(ptr[hi])
            src = flat.src[first:last].tolist()
            act = flat.act[first:last].tolist()
            dst = flat.dst[first:last].tolist()
            probs = prob[first:last].tolist()
            rows: list[str] = []
            k, count = 0, last - first
            for s in range(lo, hi):
                if k == count or src[k] != s:
                    rows.append(f"{s} 0 {s} 1 {DEADLOCK_ACTION}\n")
                    continue
                c = 0
                while k < count and src[k] == s:
                    a = act[k]
                    while k < count and src[k] == s and act[k] == a:
                        rows.append(f"{s} {c} {dst[k]} {probs[k]!r} {actions[a]}\n")
                        k += 1
                    c += 1
            out.write("".join(rows))
        ok = True
    finally:
        out.close(ok)
    by_state: dict[int, list[int]] = {}
    for j, states in enumerate(members):
        for s in sorted(set(states)):
            by_state.setdefault(s, []).append(j)
    lab = " ".join(f'{j}="{name}"' for j, name in enumerate(names)) + "\n"
    lab += "".join(f"{s}: {' '.join(map(str, js))}\n" for s, js in sorted(by_state.items()))
    _write(base + ".lab", lab)
    # States 0..n-1 are their own numbers: no .sta needed to give them back.
    valuations = None if is_range(flat.states) else _valuations(flat.states)
    if valuations is not None:
        head = flat.states[0] if n else 0
        width = len(head) if isinstance(head, tuple) else 1
        variables = ",".join(f"v{i}" for i in range(width)) if width > 1 else "v"
        _write(
            base + ".sta",
            f"({variables})\n" + "".join(f"{s}:{v}\n" for s, v in enumerate(valuations)),
        )
    elif os.path.exists(base + ".sta"):
        os.remove(base + ".sta")
    return numbering(flat.states)


def _write(path: str, text: str) -> None:
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8", newline="\n") as f:
        f.write(text)
    os.replace(tmp, path)


# --------------------------------------------------------------------------
# reading


def _numbers(line: str, number: int, count: int, what: str) -> list[int]:
    fields = line.split()
    if len(fields) != count or not all(f.isdigit() for f in fields):
        raise LtsFormatError(f"expected {what}, got {line.strip()!r}", line=number)
    return [int(f) for f in fields]


def _probability(text: str, number: int) -> float:
    try:
        value = float(Fraction(text)) if "/" in text else float(text)
    except (ValueError, ZeroDivisionError, OverflowError):
        raise LtsFormatError(f"expected a probability, got {text!r}", line=number) from None
    if not (math.isfinite(value) and 0.0 <= value <= 1.0):
        raise LtsFormatError(f"the probability {text} is not in [0, 1]", line=number)
    return value


def _read_lines(path: str) -> list[tuple[int, str]]:
    with open(path, encoding="utf-8") as f:
        return [(k, line) for k, line in enumerate(f, start=1) if line.strip()]


def _read_sta(path: str, n: int) -> list[Hashable]:
    lines = _read_lines(path)
    if not lines or not re.fullmatch(r"\s*\(.*\)\s*", lines[0][1]):
        raise LtsFormatError(f"{path}: expected the variables '(v1,...)'", line=1)
    states: list[Hashable] = list(range(n))
    seen = set()
    for number, line in lines[1:]:
        match = re.fullmatch(r"\s*(\d+)\s*:\s*\((.*)\)\s*", line)
        if match is None or int(match[1]) >= n:
            raise LtsFormatError(f"{path}: expected 'state:(values)'", line=number)
        values: list[Hashable] = []
        for text in match[2].split(","):
            text = text.strip()
            if text in ("true", "false"):
                values.append(text == "true")
            elif re.fullmatch(r"-?\d+", text):
                values.append(int(text))
            else:
                raise LtsFormatError(f"{path}: the value {text!r} is no int or bool", line=number)
        i = int(match[1])
        states[i] = values[0] if len(values) == 1 else tuple(values)
        seen.add(i)
    if len(seen) != n or len(set(states)) != n:
        raise LtsFormatError(f"{path}: expected one distinct valuation per state", line=None)
    return states


def _read_lab(path: str, n: int) -> dict[str, set[int]]:
    lines = _read_lines(path)
    if not lines:
        return {}
    names: dict[int, str] = {}
    for item in lines[0][1].split():
        match = re.fullmatch(r'(\d+)="([^"]*)"', item)
        if match is None:
            raise LtsFormatError(f"{path}: expected labels 'k=\"name\"'", line=lines[0][0])
        names[int(match[1])] = match[2]
    out: dict[str, set[int]] = {name: set() for name in names.values()}
    for number, line in lines[1:]:
        head, colon, rest = line.partition(":")
        if not colon or not head.strip().isdigit() or int(head) >= n:
            raise LtsFormatError(f"{path}: expected 'state: labels'", line=number)
        for j in rest.split():
            if not j.isdigit() or int(j) not in names:
                raise LtsFormatError(f"{path}: an undeclared label {j!r}", line=number)
            out[names[int(j)]].add(int(head))
    return out


def read_prism(
    path: str | os.PathLike[str],
    *,
    lab: str | os.PathLike[str] | None = None,
    sta: str | os.PathLike[str] | None = None,
) -> nx.MultiDiGraph:
    """Read a world from PRISM's explicit files: a ``.tra`` and its ``.lab`` and ``.sta``.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.tra`` file (MDP or DTMC).
    lab, sta : str or os.PathLike, optional
        The labels and state files; by default the ``.lab`` and ``.sta``
        beside ``path`` (the same name), read when they exist.

    Returns
    -------
    networkx.MultiDiGraph
        A world with ``prob``. States are the ``.sta`` valuations (one
        variable: its value; several: a tuple) or the numbers; actions the
        names in the ``.tra`` (for a choice without one, its number in the
        state; a DTMC's only choice: ``0``); ``graph["initial"]`` the states
        labelled ``init`` (one state, or a frozenset), ``graph["labels"]``
        the other labels. Self-loops of :data:`lts.drn.DEADLOCK_ACTION`
        are dropped.

    Raises
    ------
    LtsFormatError
        On malformed files, with the line; for counts that do not match the
        first line, states or choices out of range, or choices whose
        probabilities do not sum to 1 (within ``1e-6``).
    LtsTypeError
        If a path is not a path.
    OSError
        If a file cannot be opened.

    See Also
    --------
    write_prism : The writer.
    read_drn : Storm's DRN.

    Examples
    --------
    >>> import os, tempfile
    >>> folder = tempfile.mkdtemp()
    >>> with open(os.path.join(folder, "coin.tra"), "w") as f:
    ...     _ = f.write("2 2\\n0 0 0.5\\n0 1 0.5\\n")
    >>> G = read_prism(os.path.join(folder, "coin.tra"))
    >>> sorted((s, t, a, d["prob"]) for s, t, a, d in G.edges(keys=True, data=True))
    [(0, 0, '0', 0.5), (0, 1, '0', 0.5)]
    """
    tra = os.fspath(require_path(path, "the .tra path"))
    stem = tra[: -len(".tra")] if tra.endswith(".tra") else tra
    lab_path = os.fspath(require_path(lab, "the .lab path")) if lab is not None else stem + ".lab"
    sta_path = os.fspath(require_path(sta, "the .sta path")) if sta is not None else stem + ".sta"
    lines = _read_lines(tra)
    if not lines:
        raise LtsFormatError(f"{tra}: empty", line=1)
    head = lines[0][1].split()
    mdp = len(head) == 3
    if len(head) not in (2, 3):
        raise LtsFormatError(
            f"{tra}: expected 'n_states n_choices n_transitions' (MDP) or "
            "'n_states n_transitions' (DTMC)",
            line=lines[0][0],
        )
    counts = _numbers(lines[0][1], lines[0][0], len(head), "the counts")
    n, m = counts[0], counts[-1]
    choices: dict[tuple[int, int], tuple[str, dict[int, float], int]] = {}
    if len(lines) - 1 != m:
        raise LtsFormatError(
            f"{tra}: the first line declares {m} transitions, the file holds {len(lines) - 1}",
            line=lines[0][0],
        )
    for number, line in lines[1:]:
        fields = line.split()
        if mdp:
            if len(fields) not in (4, 5) or not all(f.isdigit() for f in fields[:3]):
                raise LtsFormatError(
                    f"{tra}: expected 'source choice target probability [action]'", line=number
                )
            s, c, t = (int(f) for f in fields[:3])
            p, name = _probability(fields[3], number), (fields[4] if len(fields) == 5 else None)
        else:
            if len(fields) != 3 or not all(f.isdigit() for f in fields[:2]):
                raise LtsFormatError(f"{tra}: expected 'source target probability'", line=number)
            s, t = int(fields[0]), int(fields[1])
            c, p, name = 0, _probability(fields[2], number), None
        if s >= n or t >= n:
            raise LtsFormatError(f"{tra}: a state out of range 0..{n - 1}", line=number)
        label = name if name is not None else str(c)
        entry = choices.setdefault((s, c), (label, {}, number))
        if entry[0] != label:
            raise LtsFormatError(f"{tra}: the choice {c} of state {s} has two actions", line=number)
        if p > 0.0:
            entry[1][t] = entry[1].get(t, 0.0) + p
    if mdp and len(choices) != counts[1]:
        raise LtsFormatError(
            f"{tra}: the first line declares {counts[1]} choices, the file holds {len(choices)}",
            line=lines[0][0],
        )
    states = _read_sta(sta_path, n) if os.path.exists(sta_path) else list(range(n))
    labels = _read_lab(lab_path, n) if os.path.exists(lab_path) else {}
    G = nx.MultiDiGraph()
    G.add_nodes_from(states)
    named: set[tuple[int, str]] = set()
    for (s, _), (label, targets, number) in sorted(choices.items()):
        total = sum(targets.values())
        if abs(total - 1.0) > _SUM_TOLERANCE:
            raise LtsFormatError(
                f"{tra}: the probabilities of the choice of state {s} sum to {total!r}, not 1",
                line=number,
            )
        if label == DEADLOCK_ACTION and set(targets) == {s}:
            continue
        if (s, label) in named:
            raise LtsFormatError(f"{tra}: state {s} has two choices {label!r}", line=number)
        named.add((s, label))
        for t, p in targets.items():
            G.add_edge(states[s], states[t], key=label, prob=p)
    init = sorted(labels.pop("init", set()))
    if len(init) == 1:
        G.graph["initial"] = states[init[0]]
    elif init:
        G.graph["initial"] = frozenset(states[i] for i in init)
    G.graph["labels"] = {name: frozenset(states[i] for i in ss) for name, ss in labels.items()}
    return G
