"""Storm's explicit DRN format: probabilistic worlds exchanged with Storm (SPEC §13, issue 25).

`Storm <https://www.stormchecker.org>`_ reads and writes models in its
explicit "DRN" format (``--explicit-drn``; ``stormpy.build_model_from_drn``).
A world with ``prob`` is an MDP: each state is a ``state`` line, each
enabled action of it an ``action`` line (a *choice*), each outcome a
``target : probability`` line::

    @type: MDP
    @parameters

    @reward_models

    @nr_states
    2
    @nr_choices
    2
    @model
    state 0 init
    \taction go
    \t\t0 : 0.25
    \t\t1 : 0.75
    state 1
    \taction back
    \t\t0 : 1

:func:`write_drn` writes any world (``prob`` required where a pair has
several outcomes, see ``uniform``) so that Storm can check it, and keeps
what DRN cannot hold (the labels of states and actions, the graph
attributes, whether the world had ``prob``) in comment lines that start with
``//lts:``, which Storm skips and :func:`read_drn` reads back, so a world
written and read again is the same world. :func:`read_drn` reads Storm's
own files too (DTMCs and MDPs with numeric probabilities). The conventions
are in ``docs/interchange.md``.
"""

from __future__ import annotations

import json
import math
import os
import re
from collections.abc import Hashable, Iterable, Iterator, Mapping
from fractions import Fraction
from typing import Any, Literal, overload

import networkx as nx
import numpy as np

from lts._codec import decode, encode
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
from lts.compiled import CompiledLTS, compile
from lts.errors import LtsError, LtsFormatError, LtsTypeError

__all__ = ["DEADLOCK_ACTION", "LINE_LIMIT", "read_drn", "write_drn"]

#: The action of the self-loop :func:`write_drn` gives a state without
#: actions (Storm expects a choice in every state); :func:`read_drn` drops
#: such a self-loop again.
DEADLOCK_ACTION = "__deadlock__"
#: The longest line read, in bytes, so an endless line is refused.
LINE_LIMIT = 1 << 20
#: States written per block, so that writing never holds the whole text.
_WRITE_STATES = 1 << 15
#: Storm's name for a choice without a label.
_NOLABEL = "__NOLABEL__"
#: Comment lines that carry what DRN cannot hold.
_TAG = "//lts:"
_FORMAT_VERSION = 1
#: How far a choice's probabilities may sum from 1 (Storm's own default).
_SUM_TOLERANCE = 1e-6
#: Model types read: both have probabilities, neither rates.
_TYPES = {"DTMC", "MDP"}
_LABEL = re.compile(r'"([^"]+)"|(\S+)')


def _choice_names(texts: list[str]) -> list[str]:
    """A DRN name per action: its text without blanks, distinct, never a reserved name."""
    names: list[str] = []
    used: set[str] = {DEADLOCK_ACTION, _NOLABEL}
    for j, text in enumerate(texts):
        name = re.sub(r"\s", "_", text) or "_"
        if name.startswith("["):
            name = "_" + name  # a name beginning with [ would read as rewards
        if name in used:
            name = f"{name}#{j}"
        used.add(name)
        names.append(name)
    return names


def _label_name(name: Any) -> str:
    if not isinstance(name, str):
        raise LtsTypeError(f"a DRN label must be a str, got {name!r}")
    if not name or '"' in name or "\n" in name or "\r" in name:
        raise LtsError(f"the label {name!r} cannot be written in DRN (empty, or a quote or break)")
    if name == "init":
        raise LtsError("the label 'init' is written for the initial states; choose another name")
    return f'"{name}"' if re.search(r"\s", name) else name


def write_drn(
    G: nx.MultiDiGraph | CompiledLTS,
    target: Any,
    *,
    initial: Hashable | None = None,
    labels: Mapping[str, Iterable[Hashable]] | None = None,
    uniform: bool = False,
) -> dict[Hashable, int]:
    """Write a world in Storm's explicit DRN format.

    Parameters
    ----------
    G : networkx.MultiDiGraph or CompiledLTS
        The world; its ``prob`` gives the probabilities. Without ``prob``, a
        pair's only outcome has probability 1 (see ``uniform``).
    target : str, os.PathLike or file object
        A path, or a file object open for writing (text or binary).
    initial : state, set or frozenset, optional
        The initial state, or a set of them (labelled ``init``, as Storm expects); by default
        ``G.graph["initial"]``; none if neither is given.
    labels : mapping, optional
        More state labels, ``{name: collection of states}``, for Storm's
        properties: ``{"target": {s1, s2}}``
        lets ``Pmax=? [F "target"]`` ask for reaching them.
    uniform : bool, default False
        For a world without ``prob``: write ``1/k`` for each of a pair's
        ``k`` outcomes (an MDP Storm can read, not the world's own numbers:
        :func:`read_drn` gives the world back without ``prob``). Without it,
        a pair with several outcomes and no ``prob`` is an error.

    Returns
    -------
    dict
        The state numbering used: state -> number in the file (the states'
        order in ``G``).

    Raises
    ------
    LtsTypeError
        If ``G`` is not a world, ``target`` not a path or file object, a
        label not a str, ``uniform`` not a bool, or a state or action label
        one the comment lines cannot write faithfully.
    LtsError
        If an initial or labelled state is not a state, a label cannot be
        written or is ``init``, a transition has no ``prob`` in a world with
        ``prob``, or a pair has several outcomes, no ``prob`` and
        ``uniform`` is false.
    OSError
        If the file cannot be written.

    See Also
    --------
    read_drn : The reader.
    write_prism : PRISM's explicit files.

    Notes
    -----
    States are numbered in the world's state order. A state without
    actions gets one choice, :data:`DEADLOCK_ACTION`, a self-loop of
    probability 1 (Storm expects a choice in every state; the loop reaches
    nothing new, so reachability probabilities are those of the world).
    Action names are the labels' text with blanks replaced by ``_`` (made
    distinct with ``#k`` where two would print alike); probabilities are
    written with ``repr``, exactly. The ``//lts:`` comment lines hold the
    labels (JSON, as in :mod:`lts.storage`), the graph attributes and
    whether ``prob`` was given. ``O(n + m)``.

    References
    ----------
    The DRN format of the Storm model checker: its ``DirectEncodingParser``
    and exporter.

    Examples
    --------
    >>> import io
    >>> import lts
    >>> G = lts.from_transitions([("dry", "step", "dry"), ("dry", "step", "wet"),
    ...                           ("wet", "dry off", "dry")])
    >>> G.edges["dry", "dry", "step"]["prob"] = 0.75
    >>> G.edges["dry", "wet", "step"]["prob"] = 0.25
    >>> G.edges["wet", "dry", "dry off"]["prob"] = 1.0
    >>> out = io.StringIO()
    >>> lts.write_drn(G, out, initial="dry", labels={"target": ["wet"]})
    {'dry': 0, 'wet': 1}
    >>> print("\\n".join(line for line in out.getvalue().splitlines()
    ...                 if not line.startswith("//")))
    @type: MDP
    @parameters
    <BLANKLINE>
    @reward_models
    <BLANKLINE>
    @nr_states
    2
    @nr_choices
    2
    @model
    state 0 init
        action step
            0 : 0.75
            1 : 0.25
    state 1 target
        action dry_off
            0 : 1.0
    >>> H = lts.read_drn(io.StringIO(out.getvalue()))
    >>> sorted((s, a, t, d["prob"]) for s, t, a, d in H.edges(keys=True, data=True))
    [('dry', 'step', 'dry', 0.75), ('dry', 'step', 'wet', 0.25), ('wet', 'dry off', 'dry', 1.0)]
    """
    if isinstance(target, str | os.PathLike):
        require_path(target, "the DRN path")
    elif not callable(getattr(target, "write", None)):
        raise LtsTypeError(
            f"expected a path or a file object to write DRN to, got {type(target).__name__}"
        )
    if not isinstance(uniform, bool):
        raise LtsTypeError(f"uniform must be True or False, got {uniform!r}")
    if labels is not None and not isinstance(labels, Mapping):
        raise LtsTypeError(f"labels must be a mapping of names to states, got {labels!r}")
    flat = flatten(G)
    n = flat.n_states
    has_initial = initial is not None or flat.graph.get("initial") is not None
    inits = initial_indices(flat, initial) if has_initial else []
    state_labels: dict[int, list[str]] = {i: ["init"] for i in inits}
    for name, members in (labels or {}).items():
        written = _label_name(name)
        if isinstance(members, str | bytes) or not isinstance(members, Iterable):
            raise LtsTypeError(f"the states of the label {name!r} must be a collection")
        for s in members:
            state_labels.setdefault(flat.index.state_index(s), []).append(written)
    prob = distributions(flat, uniform=uniform, fmt="DRN")
    texts = label_texts(flat.actions)
    names = _choice_names(texts)
    starts = pair_starts(flat)
    pair_src = flat.src[starts[:-1]] if len(starts) > 1 else np.empty(0, dtype=np.int32)
    has_pair = np.zeros(n, dtype=bool)
    has_pair[pair_src] = True
    n_choices = len(starts) - 1 + int(n - np.count_nonzero(has_pair))

    graph = dict(flat.graph)
    if initial is not None:
        graph["initial"] = initial
    named = not is_range(flat.states)
    header = [
        "// Written by lts.write_drn (reversibility-models). Storm skips the //lts: lines,",
        "// which keep the labels and graph attributes for lts.read_drn.",
        f"{_TAG}version {_FORMAT_VERSION}",
        f"{_TAG}graph {_json(encode(graph, 'graph attribute', attribute=True))}",
    ]
    if flat.prob is None:
        header.append(f"{_TAG}no-prob")
    header += [
        f"{_TAG}action {name} {_json(encode(a, 'action'))}"
        for name, a in zip(names, flat.actions, strict=True)
    ]
    header += [
        "@type: MDP",
        "@parameters",
        "",
        "@reward_models",
        "",
        "@nr_states",
        str(n),
        "@nr_choices",
        str(n_choices),
        "@model",
    ]
    if named:  # a label the comment lines cannot write fails before any file
        state_names = [_json(encode(s, "state")) for s in flat.states]
    ptr = flat.index.out_ptr
    out = TextOut(target)
    ok = False
    try:
        out.write("".join(line + "\n" for line in header))
        for lo in range(0, n, _WRITE_STATES):  # a block of states at a time: bounded memory
            hi = min(lo + _WRITE_STATES, n)
            first, last = int(ptr[lo]), int(ptr[hi])
            src = flat.src[first:last].tolist()
            act = flat.act[first:last].tolist()
            dst = flat.dst[first:last].tolist()
            probs = prob[first:last].tolist()
            lines: list[str] = []
            k, m = 0, last - first
            for s in range(lo, hi):
                extra = state_labels.get(s)
                lines.append(f"state {s} {' '.join(extra)}\n" if extra else f"state {s}\n")
                if named:
                    lines.append(f"{_TAG}state {state_names[s]}\n")
                if k == m or src[k] != s:
                    lines.append(f"\taction {DEADLOCK_ACTION}\n\t\t{s} : 1\n")
                    continue
                while k < m and src[k] == s:
                    a = act[k]
                    lines.append(f"\taction {names[a]}\n")
                    while k < m and src[k] == s and act[k] == a:
                        lines.append(f"\t\t{dst[k]} : {probs[k]!r}\n")
                        k += 1
            out.write("".join(lines))
        ok = True
    finally:
        out.close(ok)
    return numbering(flat.states)


def _json(value: Any) -> str:
    return json.dumps(value, allow_nan=False, separators=(",", ":"), ensure_ascii=False)


# --------------------------------------------------------------------------
# reading


def _lines(source: Any) -> Iterator[tuple[int, str]]:
    """``(number, line)`` without its line break, each at most :data:`LINE_LIMIT` bytes."""
    if isinstance(source, str | os.PathLike):
        with open(require_path(source, "the DRN path"), "rb") as f:
            yield from _lines(f)
        return
    readline = getattr(source, "readline", None)
    if not callable(readline):
        raise LtsTypeError(
            f"expected a path or a file object to read DRN from, got {type(source).__name__}"
        )
    number = 0
    while True:
        number += 1
        raw = readline(LINE_LIMIT + 1)
        if not raw:
            return
        if isinstance(raw, bytes | bytearray):
            try:
                line = bytes(raw).decode("utf-8")
            except UnicodeDecodeError as err:
                raise LtsFormatError(f"expected UTF-8 text ({err.reason})", line=number) from err
        elif isinstance(raw, str):
            line = raw
        else:
            raise LtsTypeError(f"reading the file object gave {type(raw).__name__}")
        if len(line) > LINE_LIMIT and not line.endswith("\n"):
            raise LtsFormatError(f"the line is longer than {LINE_LIMIT} bytes", line=number)
        yield number, line.rstrip("\r\n")


def _count(text: str, number: int, what: str) -> int:
    if not text.strip().isdigit():
        raise LtsFormatError(f"expected the number of {what}, got {text!r}", line=number)
    return int(text.strip())


def _probability(text: str, number: int) -> float:
    text = text.strip()
    try:
        value = float(Fraction(text)) if "/" in text else float(text)
    except (ValueError, ZeroDivisionError, OverflowError):
        raise LtsFormatError(
            f"expected a probability (a number or p/q), got {text!r}", line=number
        ) from None
    if not (math.isfinite(value) and 0.0 <= value <= 1.0):
        raise LtsFormatError(f"the probability {text} is not in [0, 1]", line=number)
    return value


class _Model:
    """What the model section holds, as it is read."""

    def __init__(self, n_states: int) -> None:
        self.n_states = n_states
        self.state = -1
        self.names: dict[int, Hashable] = {}
        self.labels: dict[str, set[int]] = {}
        self.edges: dict[tuple[int, str, int], float] = {}
        self.choices = 0
        self.choice: tuple[str, int] | None = None  # (name, line) of the open choice
        self.choice_targets: dict[int, float] = {}
        self.seen: set[str] = set()  # choice names of the current state

    def close_choice(self) -> None:
        if self.choice is None:
            return
        name, number = self.choice
        total = sum(self.choice_targets.values())
        if not self.choice_targets:
            raise LtsFormatError(f"the choice {name!r} has no transitions", line=number)
        if abs(total - 1.0) > _SUM_TOLERANCE:
            raise LtsFormatError(
                f"the probabilities of the choice {name!r} of state {self.state} sum to "
                f"{total!r}, not 1",
                line=number,
            )
        s = self.state
        if not (name == DEADLOCK_ACTION and self.choice_targets.keys() == {s} and total == 1.0):
            for t, p in self.choice_targets.items():
                self.edges[(s, name, t)] = p
        self.choice = None
        self.choice_targets = {}


@overload
def read_drn(source: Any, *, compiled: Literal[False] = ...) -> nx.MultiDiGraph: ...
@overload
def read_drn(source: Any, *, compiled: Literal[True]) -> CompiledLTS: ...
@overload
def read_drn(source: Any, *, compiled: bool = ...) -> nx.MultiDiGraph | CompiledLTS: ...


def read_drn(source: Any, *, compiled: bool = False) -> nx.MultiDiGraph | CompiledLTS:
    """Read a world from Storm's explicit DRN format.

    Parameters
    ----------
    source : str, os.PathLike or file object
        A path, or a file object open for reading (text or binary).
    compiled : bool, default False
        Return a :class:`~lts.CompiledLTS` instead of a networkx graph.

    Returns
    -------
    networkx.MultiDiGraph or CompiledLTS
        A world with ``prob`` on every transition. A file :func:`write_drn`
        wrote gives back the world written (labels, graph attributes, and no
        ``prob`` if it had none). Any other file: the states are the numbers
        ``0..n-1``, the actions the choices' names (a name repeated within
        a state gets ``#k``, its place among the state's choices; a DTMC's
        single choice is named as in the file, Storm writes ``0``),
        ``graph["initial"]`` the state labelled ``init`` (a frozenset if
        several), and ``graph["labels"]`` the other labels as
        ``{name: frozenset of states}``.

    Raises
    ------
    LtsFormatError
        On malformed input, with the line: an unknown or unsupported model
        type (rates, parameters, placeholders, observations), counts that
        do not match the ``@nr_states`` and ``@nr_choices`` declared, a
        state out of order or range, a probability outside ``[0, 1]`` or a
        choice whose probabilities do not sum to 1 (within ``1e-6``).
    LtsTypeError
        If ``source`` is not a path or file object, or ``compiled`` not a bool.
    OSError
        If the file cannot be opened.

    See Also
    --------
    write_drn : The writer.
    read_prism : PRISM's explicit files.

    Notes
    -----
    One pass over the lines, ``O(n + m)``; rewards are read past and not
    kept. A repeated target within a choice has its probabilities summed.
    Self-loops of :data:`DEADLOCK_ACTION` (what :func:`write_drn` gives a
    state without actions) are dropped.

    Examples
    --------
    >>> import io
    >>> text = '''@type: DTMC
    ... @parameters
    ...
    ... @reward_models
    ...
    ... @nr_states
    ... 2
    ... @nr_choices
    ... 2
    ... @model
    ... state 0 init
    ... \\taction 0
    ... \\t\\t0 : 1/4
    ... \\t\\t1 : 3/4
    ... state 1 goal
    ... \\taction 0
    ... \\t\\t1 : 1
    ... '''
    >>> G = read_drn(io.StringIO(text))
    >>> sorted((s, a, t, d["prob"]) for s, t, a, d in G.edges(keys=True, data=True))
    [(0, '0', 0, 0.25), (0, '0', 1, 0.75), (1, '0', 1, 1.0)]
    >>> G.graph["initial"], G.graph["labels"]
    (0, {'goal': frozenset({1})})
    """
    if not isinstance(compiled, bool):
        raise LtsTypeError(f"compiled must be True or False, got {compiled!r}")
    kind = None
    n_states = n_choices = None
    counts_line = {"states": 1, "choices": 1}
    graph_tag: dict[Any, Any] | None = None
    no_prob = False
    action_labels: dict[str, Hashable] = {}
    model: _Model | None = None
    lines = _lines(source)
    pending: str | None = None  # the line that follows a header keyword
    for number, line in lines:
        if model is None:
            if pending is not None:
                key, pending = pending, None
                if key == "parameters":
                    if line.strip():
                        raise LtsFormatError(
                            f"parametric models are not supported (parameters {line.strip()!r})",
                            line=number,
                        )
                elif key == "states":
                    n_states, counts_line["states"] = _count(line, number, "states"), number
                elif key == "choices":
                    n_choices, counts_line["choices"] = _count(line, number, "choices"), number
                continue
            if line.startswith(_TAG):
                tag, _, rest = line[len(_TAG) :].partition(" ")
                if tag == "graph":
                    graph_tag = _decode_tag(rest, number, "graph attribute", attribute=True)
                    if not isinstance(graph_tag, dict):
                        raise LtsFormatError("expected the graph attributes", line=number)
                elif tag == "no-prob":
                    no_prob = True
                elif tag == "action":
                    name, _, label = rest.partition(" ")
                    action_labels[name] = _decode_tag(label, number, "action")
                elif tag == "version" and rest.strip() != str(_FORMAT_VERSION):
                    raise LtsFormatError(
                        f"written by a version {rest.strip()!r} of lts.write_drn; this "
                        f"reader knows {_FORMAT_VERSION}",
                        line=number,
                    )
                continue
            if not line.strip() or line.startswith("//"):
                continue
            if line.startswith("@type:"):
                kind = line[len("@type:") :].strip()
                if kind not in _TYPES:
                    raise LtsFormatError(
                        f"the model type {kind!r} is not supported: expected one of "
                        f"{sorted(_TYPES)} (probabilities, no rates)",
                        line=number,
                    )
            elif line.startswith("@value_type:"):
                pass  # double or exact: numbers are read alike
            elif line.strip() == "@parameters":
                pending = "parameters"
            elif line.strip() == "@reward_models":
                pending = "rewards"
            elif line.strip() == "@nr_states":
                pending = "states"
            elif line.strip() == "@nr_choices":
                pending = "choices"
            elif line.strip() == "@placeholders":
                raise LtsFormatError("placeholders are not supported", line=number)
            elif line.strip() == "@model":
                if kind is None or n_states is None:
                    raise LtsFormatError(
                        "@model before the @type and @nr_states it needs", line=number
                    )
                model = _Model(n_states)
            else:
                raise LtsFormatError(
                    f"expected a header line such as @type:, got {line!r}", line=number
                )
            continue
        _model_line(model, line, number)
    if model is None:
        raise LtsFormatError("no @model section", line=None)
    model.close_choice()
    if model.state + 1 != model.n_states:
        raise LtsFormatError(
            f"@nr_states declares {model.n_states} states, but the model holds {model.state + 1}",
            line=counts_line["states"],
        )
    if n_choices is not None and model.choices != n_choices:
        raise LtsFormatError(
            f"@nr_choices declares {n_choices} choices, but the model holds {model.choices}",
            line=counts_line["choices"],
        )
    G = _world(model, graph_tag, no_prob, action_labels)
    return compile(G) if compiled else G


def _decode_tag(text: str, number: int, what: str, *, attribute: bool = False) -> Any:
    try:
        return decode(json.loads(text), what, attribute=attribute)
    except (ValueError, RecursionError) as err:
        raise LtsFormatError(f"a bad {what} in an //lts: line: {err}", line=number) from None


def _model_line(model: _Model, line: str, number: int) -> None:
    if line.startswith(_TAG + "state "):
        if model.state < 0 or model.state in model.names:
            raise LtsFormatError("a state name without its state line", line=number)
        model.names[model.state] = _decode_tag(line[len(_TAG) + 6 :], number, "state")
        return
    if line.startswith("//") or not line.strip():
        return
    if line.startswith("state "):
        model.close_choice()
        fields = line[6:].split(" ", 1)
        if not fields[0].isdigit() or int(fields[0]) != model.state + 1:
            raise LtsFormatError(
                f"expected 'state {model.state + 1}' (states come in order), got {line!r}",
                line=number,
            )
        model.state += 1
        if model.state >= model.n_states:
            raise LtsFormatError(f"a state beyond the {model.n_states} of @nr_states", line=number)
        model.seen = set()
        rest = fields[1] if len(fields) > 1 else ""
        if rest.lstrip().startswith("!") or rest.lstrip().startswith("{"):
            raise LtsFormatError("exit rates and observations are not supported", line=number)
        if rest.lstrip().startswith("["):
            close = rest.find("]")
            if close < 0:
                raise LtsFormatError("expected ']' closing the state's rewards", line=number)
            rest = rest[close + 1 :]
        for match in _LABEL.finditer(rest):
            label = match[1] if match[1] is not None else match[2]
            model.labels.setdefault(label, set()).add(model.state)
        return
    if line.startswith("\taction "):
        if model.state < 0:
            raise LtsFormatError("an action before the first state", line=number)
        model.close_choice()
        name = line[8:].split(" ", 1)[0]
        if not name:
            raise LtsFormatError("expected the action's name", line=number)
        base, k = name, 1
        while name in model.seen:  # the same name twice in one state: tell them apart
            name = f"{base}#{k}"
            k += 1
        model.seen.add(name)
        model.choice = (name, number)
        model.choices += 1
        return
    if line.startswith("\t\t"):
        if model.choice is None:
            raise LtsFormatError("a transition before its action", line=number)
        target, colon, value = line[2:].partition(":")
        if not colon or not target.strip().isdigit():
            raise LtsFormatError(f"expected 'target : probability', got {line!r}", line=number)
        t = int(target.strip())
        if t >= model.n_states:
            raise LtsFormatError(
                f"the target state {t} is out of range: @nr_states declares {model.n_states}",
                line=number,
            )
        p = _probability(value, number)
        if p > 0.0:  # probability 0 is no transition
            model.choice_targets[t] = model.choice_targets.get(t, 0.0) + p
        return
    raise LtsFormatError(
        f"expected a 'state', '\\taction' or '\\t\\ttarget : probability' line, got {line!r}",
        line=number,
    )


def _world(
    model: _Model,
    graph_tag: dict[Any, Any] | None,
    no_prob: bool,
    action_labels: dict[str, Hashable],
) -> nx.MultiDiGraph:
    n = model.n_states
    states: list[Hashable] = [model.names.get(i, i) for i in range(n)]
    if len(set(states)) != n:
        raise LtsFormatError("two states have the same name in the //lts:state lines")
    G = nx.MultiDiGraph()
    G.add_nodes_from(states)
    for (s, name, t), p in model.edges.items():
        a = action_labels.get(name, name)
        if no_prob:
            G.add_edge(states[s], states[t], key=a)
        else:
            G.add_edge(states[s], states[t], key=a, prob=p)
    if graph_tag is not None:
        G.graph.update(graph_tag)
        return G
    init = sorted(model.labels.pop("init", set()))
    if len(init) == 1:
        G.graph["initial"] = states[init[0]]
    elif init:
        G.graph["initial"] = frozenset(states[i] for i in init)
    G.graph["labels"] = {
        name: frozenset(states[i] for i in members) for name, members in model.labels.items()
    }
    return G
