"""Check a world and give counterexamples a model checker would give (SPEC §9).

:func:`check` classifies every state-action pair reachable from the initial
states and, for each irreversible one, keeps a *witness*: a shortest action
sequence from an initial state that ends with the irreversible action, which
the user can replay on their own system. A world built by
:func:`lts.explore` with a bound has a frontier of states it did not expand;
a pair whose answer depends on them is *unknown*, never irreversible by
truncation. :func:`assert_reversible` turns the report into a test.

The options become one :class:`~reversibility.Definition` (:func:`reversibility.kinds.define`),
answered by its kind as :func:`~reversibility.classify` answers it; the
report carries that definition.
"""

from __future__ import annotations

import inspect
from collections.abc import Iterable, Mapping
from collections.abc import Set as AbstractSet
from typing import Any

import networkx as nx
import numpy as np
import numpy.typing as npt

import lts
from lts._validate import require_hashable
from lts.compiled import CompiledLTS, IntegerStates
from lts.errors import ReversibilityError
from reversibility._kernels import (
    forward_search,
    is_state,
    reach_mask,
    restrict,
    segment_any,
)
from reversibility.definition import DEFAULT_BUDGET, Definition, Kind
from reversibility.errors import OptionTypeError
from reversibility.holding import Metric
from reversibility.kinds import define

__all__ = [
    "CheckReport",
    "IrreversibleError",
    "assert_reversible",
    "check",
    "initial_states",
]

IntArray = npt.NDArray[np.int64]

#: How many counterexamples ``str(report)`` shows with their traces.
SHOWN = 5


class IrreversibleError(AssertionError, ReversibilityError):
    """A world has an irreversible pair reachable from its initial states.

    An :class:`AssertionError`, so pytest reports it as a failed check, and a
    :class:`~reversibility.ReversibilityError`. The message is the report:
    the summary and the first counterexamples with their shortest traces.
    ``err.report`` is the :class:`CheckReport`.
    """

    def __init__(self, report: CheckReport) -> None:
        self.report = report
        super().__init__(str(report))


def initial_states(G: nx.MultiDiGraph | CompiledLTS, initial: Any = None) -> frozenset[Any]:
    """The initial states of ``G``: ``initial`` if given, else ``G.graph["initial"]``.

    Either may be one state or a collection of states: a frozenset (as
    :func:`lts.explore` records), set, list or other set (a
    :class:`~lts.CompiledLTS` from a search of codes records a set of ints),
    or a one-dimensional array, whose elements are all states, is a
    collection; any other value is one state (``.aut`` files and the
    shipped examples record one). A world with neither has every state
    initial.

    Parameters
    ----------
    G : networkx.MultiDiGraph or lts.CompiledLTS
        The world.
    initial : state or collection of states, optional
        The initial states given; ``None`` reads ``G.graph["initial"]``.

    Returns
    -------
    frozenset
        The initial states (every state of ``G`` when neither names any).

    Raises
    ------
    LtsTypeError
        If ``G`` is not a world, or the value (or an element of it) is
        unhashable and not a collection.
    LtsError
        If a named initial state is not a state of ``G``; the message says
        whether the value came from ``initial=`` or from ``G.graph["initial"]``.

    Examples
    --------
    >>> from lts.examples import door
    >>> initial_states(door()), sorted(initial_states(door(), ["open", "broken"]))
    (frozenset({'closed'}), ['broken', 'open'])
    """
    W = _world(G)
    value, where = _initial_value(W, initial)
    if value is None:
        return frozenset(W.states if isinstance(W, CompiledLTS) else W.nodes)
    return frozenset(_named_states(W, value, where, collection_only=False))


def _world(G: Any) -> nx.MultiDiGraph | CompiledLTS:
    """``G`` if it is a world (a graph or a compiled world), else the error saying so."""
    if isinstance(G, CompiledLTS):
        return G
    return lts.check_world(G)


def _initial_value(W: Any, initial: Any) -> tuple[Any, str]:
    """The value naming the initial states, and where it came from (for messages)."""
    if initial is not None:
        return initial, "initial="
    return W.graph.get("initial"), _attribute(W, "initial")


def _attribute(W: Any, name: str) -> str:
    return f"{'C' if isinstance(W, CompiledLTS) else 'G'}.graph[{name!r}]"


def _is_collection(value: Any) -> bool:
    """Whether ``value`` is read as a collection of states rather than one state."""
    if isinstance(value, np.ndarray):
        return value.ndim == 1
    return isinstance(value, list | AbstractSet)


def _codes(value: Any) -> npt.NDArray[Any] | None:
    """The integer codes of an array-held collection (an array, a set of codes), else ``None``."""
    arr = value if isinstance(value, np.ndarray) else getattr(value, "array", None)
    if not isinstance(arr, np.ndarray) or arr.ndim != 1:
        return None
    if arr.dtype == np.bool_ or not np.issubdtype(arr.dtype, np.integer):
        return None
    return arr


def _named_states(W: Any, value: Any, where: str, *, collection_only: bool) -> list[Any]:
    """The states ``value`` names, as a list of labels, or the error naming ``where``.

    ``value`` is a collection of states or, unless ``collection_only``, one
    state; a collection whose elements are not all states but which is
    itself a state is that one state.
    """
    itself = is_state(W, value)
    if collection_only:
        if isinstance(value, str | bytes | Mapping) or not isinstance(value, Iterable):
            hint = f"; for the one state {value!r} write frozenset({{{value!r}}})" if itself else ""
            raise lts.LtsTypeError(
                f"{where} = {value!r} must be a collection of states (a frozenset, as "
                f"lts.explore records), got {type(value).__name__}{hint}"
            )
    elif not _is_collection(value):
        require_hashable(value, f"{where} =")
        if not itself:
            raise lts.LtsError(
                f"{where} = {value!r} is not a state of the world (nor a collection of states)"
            )
        return [value]
    items = list(value)
    bad = [x for x in items if not is_state(W, x)]
    if not bad:
        return items
    if itself and not collection_only:
        return [value]
    require_hashable(bad[0], f"{where} holds")
    more = f" (and {len(bad) - 1} more)" if len(bad) > 1 else ""
    hint = f"; {value!r} is itself a state: write frozenset({{{value!r}}})" if itself else ""
    raise lts.LtsError(f"{where} holds {bad[0]!r}, which is not a state of the world{more}{hint}")


def _indices(C: CompiledLTS, named: Any, where: str) -> IntArray:
    """The distinct state indices of ``named``, ascending.

    ``named`` is a list of labels already checked (:func:`_named_states`),
    or integer codes held in one array (a set of codes from a search of
    codes, an integer array; :func:`_named_or_codes`), which are looked up
    in one sorted search without a Python object per code.
    """
    if isinstance(named, list):
        return np.unique(np.fromiter(map(C.state_index, named), np.int64, len(named)))
    codes = _codes(named)
    assert codes is not None and isinstance(C.states, IntegerStates)
    labels = C.states.array
    order = np.argsort(labels, kind="stable")
    ordered = labels[order]
    found = np.searchsorted(ordered, codes)
    found[found == len(labels)] = 0
    known = ordered[found] == codes if len(labels) else np.zeros(len(codes), dtype=bool)
    if not bool(known.all()):
        x = int(codes[np.argmin(known)])
        raise lts.LtsError(f"{where} holds {x!r}, which is not a state of the world")
    return np.unique(order[found].astype(np.int64))


#: The verdict codes of a report's array: reversible, irreversible, unknown.
REVERSIBLE, IRREVERSIBLE, UNKNOWN = 1, 0, -1


class CheckReport:
    """What :func:`check` found: reversible, irreversible and unknown pairs, with witnesses.

    A frozen value: its attributes cannot be set, and its collections are
    tuples and frozensets. The report holds arrays over the reachable part
    of the world (a verdict per pair, a parent and a breadth-first position
    per state); the tuples and frozensets are built when first read, and
    :meth:`summary`, :meth:`verdict`, :meth:`trace` and :meth:`witness`
    build none of them.

    Attributes
    ----------
    reversible, irreversible, unknown : list
        The enabled pairs ``(s, a)`` at states reachable from the initial states, in
        breadth-first order of their states. ``unknown`` pairs are those
        whose answer depends on the frontier of a bounded exploration.
    initial, frontier : frozenset
        The initial states the witnesses start from; the reachable frontier
        states (empty for a complete world).
    definition : Definition
        The question checked (:class:`~reversibility.Definition`).
    n_states, n_transitions : int
        The size of the reachable part of the world.
    world, codes : lts.CompiledLTS, numpy.ndarray of int8
        The reachable part of the world, compiled; one verdict per pair of
        ``world.pairs()``: ``1`` reversible, ``0`` irreversible, ``-1``
        unknown (read-only).
    """

    __slots__ = (
        "_built",
        "_codes",
        "_frontier",
        "_keys",
        "_parent",
        "_position",
        "_starts",
        "_via",
        "definition",
        "n_states",
        "n_transitions",
        "world",
    )

    definition: Definition
    n_states: int
    n_transitions: int
    world: CompiledLTS
    _codes: npt.NDArray[np.int8]
    _position: IntArray
    _parent: npt.NDArray[np.int32]
    _via: npt.NDArray[np.int32]
    _starts: IntArray
    _frontier: IntArray
    _keys: IntArray | None
    _built: dict[Any, Any]

    def __init__(
        self,
        world: CompiledLTS,
        *,
        codes: npt.ArrayLike,
        position: npt.ArrayLike,
        parent: npt.ArrayLike,
        via: npt.ArrayLike,
        starts: npt.ArrayLike,
        frontier: npt.ArrayLike,
        definition: Definition,
    ) -> None:
        if not isinstance(definition, Definition):
            raise OptionTypeError(
                f"definition={definition!r} must be a Definition (reversibility.kinds.define)"
            )
        if not isinstance(world, CompiledLTS):
            raise lts.LtsTypeError(f"world={world!r} must be a CompiledLTS")
        fields = {
            "world": world,
            "_codes": _frozen(codes, np.int8),
            "_position": _frozen(position, np.int64),
            "_parent": _frozen(parent, np.int32),
            "_via": _frozen(via, np.int32),
            "_starts": _frozen(starts, np.int64),
            "_frontier": _frozen(frontier, np.int64),
            "_keys": None,
            "_built": {},
            "definition": definition,
            "n_states": world.n_states,
            "n_transitions": world.n_transitions,
        }
        for name, value in fields.items():
            object.__setattr__(self, name, value)

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"a CheckReport is read-only: {name} cannot be set")

    @property
    def codes(self) -> npt.NDArray[np.int8]:
        """The verdict of each pair of ``world.pairs()``: 1, 0 or -1 (read-only)."""
        return self._codes

    @property
    def reversible(self) -> list[tuple[Any, Any]]:
        """The reversible pairs, in breadth-first order of their states."""
        return self._pairs_with(REVERSIBLE)

    @property
    def irreversible(self) -> list[tuple[Any, Any]]:
        """The irreversible pairs, in breadth-first order of their states."""
        return self._pairs_with(IRREVERSIBLE)

    @property
    def unknown(self) -> list[tuple[Any, Any]]:
        """The pairs whose answer depends on the frontier, in breadth-first order."""
        return self._pairs_with(UNKNOWN)

    @property
    def initial(self) -> frozenset[Any]:
        """The initial states the witnesses start from."""
        return self._states("initial", self._starts)

    @property
    def frontier(self) -> frozenset[Any]:
        """The reachable frontier states (empty for a complete world)."""
        return self._states("frontier", self._frontier)

    def _states(self, name: str, indices: IntArray) -> frozenset[Any]:
        built = self._built.get(name)
        if built is None:
            st = self.world.states
            built = self._built[name] = frozenset(map(st.__getitem__, indices.tolist()))
        return built

    def _ordered(self, code: int, limit: int | None = None) -> IntArray:
        """The pairs with verdict ``code`` in breadth-first order (the first ``limit`` of them)."""
        found = np.flatnonzero(self._codes == code)
        key = self._position[self.world.pairs().src[found]] * max(len(self._codes), 1) + found
        if limit is not None and len(found) > limit:
            found = found[np.argpartition(key, limit)[:limit]]
            key = self._position[self.world.pairs().src[found]] * len(self._codes) + found
        return found[np.argsort(key, kind="stable")]

    def _labels(self, pairs: IntArray) -> tuple[tuple[Any, Any], ...]:
        ps, pa, _ = self.world.pairs()
        st, ac = self.world.states, self.world.actions
        return tuple(
            zip(
                map(st.__getitem__, ps[pairs].tolist()),
                map(ac.__getitem__, pa[pairs].tolist()),
                strict=True,
            )
        )

    def _pairs_with(self, code: int) -> list[tuple[Any, Any]]:
        # SPEC: lists of (s, a). A new list each time, so the report stays as it was.
        built = self._built.get(code)
        if built is None:
            built = self._built[code] = self._labels(self._ordered(code))
        return list(built)

    def _count(self, code: int) -> int:
        return int(np.count_nonzero(self._codes == code))

    def __bool__(self) -> bool:
        """True iff no pair reachable from the initial states is irreversible."""
        return not bool((self._codes == IRREVERSIBLE).any())

    def verdict(self, s: Any, a: Any) -> bool | None:
        """``True`` (reversible), ``False`` (irreversible) or ``None`` (unknown) for ``(s, a)``.

        Parameters
        ----------
        s, a : hashable
            An enabled pair reachable from the initial states.

        Returns
        -------
        bool or None
            The verdict of the pair.

        Raises
        ------
        LtsTypeError
            If ``s`` or ``a`` is unhashable.
        LtsError
            If ``(s, a)`` is not an enabled pair reachable from the initial states.

        Examples
        --------
        >>> from lts.examples import door
        >>> check(door()).verdict("closed", "break")
        False
        """
        code = int(self._codes[self._pair(s, a)[2]])
        return None if code == UNKNOWN else code == REVERSIBLE

    def _pair(self, s: Any, a: Any) -> tuple[int, int, int]:
        """The state, action and pair indices of ``(s, a)``, or the error saying it is none."""
        require_hashable(s, "state")
        require_hashable(a, "action")
        C = self.world
        try:
            i, j = C.state_index(s), C.action_index(a)
        except lts.LtsTypeError:
            raise
        except lts.LtsError:
            i = j = -1
        k = -1
        if i >= 0:
            keys = self._keys
            if keys is None:
                ps, pa, _ = C.pairs()
                keys = ps.astype(np.int64) * max(C.n_actions, 1) + pa
                object.__setattr__(self, "_keys", keys)
            wanted = i * max(C.n_actions, 1) + j
            k = int(np.searchsorted(keys, wanted))
            if k == len(keys) or int(keys[k]) != wanted:
                k = -1
        if k < 0:
            raise lts.LtsError(
                f"({s!r}, {a!r}) is not an enabled pair reachable from the initial states"
            )
        return i, j, k

    def _state(self, s: Any) -> int:
        require_hashable(s, "state")
        try:
            return self.world.state_index(s)
        except lts.LtsTypeError:
            raise
        except lts.LtsError:
            raise lts.LtsError(f"state {s!r} is not reachable from the initial states") from None

    def _steps(self, i: int) -> list[tuple[int, int, int]]:
        """The indices ``(state, action, next)`` of the shortest run the search found to ``i``."""
        steps = []
        parent, via = self._parent, self._via
        x = i
        while (u := int(parent[x])) >= 0:
            steps.append((u, int(via[x]), x))
            x = u
        return steps[::-1]

    def trace(self, s: Any) -> list[tuple[Any, Any, Any]]:
        """A shortest run from an initial state to ``s``, as ``(state, action, next)`` steps.

        Parameters
        ----------
        s : hashable
            A state reachable from the initial states.

        Returns
        -------
        list of tuple
            The steps ``(state, action, next)`` of a shortest run, empty when ``s`` is
            initial.

        Raises
        ------
        LtsError
            If ``s`` is not reachable from the initial states.

        Examples
        --------
        >>> from lts.examples import door
        >>> check(door(), initial="open").trace("closed")
        [('open', 'close', 'closed')]
        """
        st, ac = self.world.states, self.world.actions
        return [(st[u], ac[b], st[x]) for u, b, x in self._steps(self._state(s))]

    def witness(self, s: Any, a: Any) -> lts.Path:
        """A shortest action sequence from an initial state that ends with ``a`` at ``s``.

        Replaying it from :meth:`start` reaches ``s`` and then takes ``a``
        (checked against breadth-first search in the tests).

        Parameters
        ----------
        s, a : hashable
            An enabled pair reachable from the initial states.

        Returns
        -------
        lts.Path
            The actions of a shortest run to ``s``, then ``a``.

        Raises
        ------
        LtsError
            If ``(s, a)`` is not an enabled pair reachable from the initial states.

        Examples
        --------
        >>> from lts.examples import door
        >>> check(door(), initial="open").witness("closed", "break")
        Path(('close', 'break'))
        """
        i, _, _ = self._pair(s, a)
        ac = self.world.actions
        return lts.Path([ac[b] for _, b, _ in self._steps(i)] + [a])

    def start(self, s: Any) -> Any:
        """The initial state the witnesses of pairs at ``s`` start from.

        Parameters
        ----------
        s : hashable
            A state reachable from the initial states.

        Returns
        -------
        hashable
            The initial state a shortest run to ``s`` starts from (``s`` itself when it is
            initial).

        """
        i = self._state(s)
        steps = self._steps(i)
        return self.world.states[steps[0][0] if steps else i]

    def format_witness(self, s: Any, a: Any) -> str:
        """The witness of ``(s, a)`` as indented lines: the states and actions of the run.

        Parameters
        ----------
        s, a : hashable
            An enabled pair reachable from the initial states.

        Returns
        -------
        str
            The run, one state and action a line, ending with the outcomes of ``a``.

        """
        i, j, _ = self._pair(s, a)
        C = self.world
        st, ac = C.states, C.actions
        steps = self._steps(i)
        lines = [f"    {st[steps[0][0] if steps else i]!r}"]
        lines += [f"      --{ac[b]!r}--> {st[x]!r}" for _, b, x in steps]
        outcomes = sorted((st[t] for t in C.post(i, j).tolist()), key=repr)
        shown = ", ".join(repr(t) for t in outcomes)
        lines.append(f"      --{a!r}--> {{{shown}}}   (irreversible here)")
        return "\n".join(lines)

    def summary(self) -> str:
        """One line: the size, the counts and the definition.

        Returns
        -------
        str
            The summary line that ``str(report)`` starts with.

        """
        d = self.definition
        n = len(self._codes)
        kind = d.kind if d.model is None else repr(d.model)
        frontier = len(self._frontier)
        tail = f", {self._count(UNKNOWN)} unknown ({frontier} frontier states)"
        return (
            f"{self.n_states} states, {self.n_transitions} transitions, {n} enabled pairs; "
            f"{self._count(REVERSIBLE)} reversible, {self._count(IRREVERSIBLE)} irreversible"
            f"{tail if frontier else ''} ({d.pair} pairs, {d.hold} holding, "
            f"reverses={kind})"
        )

    def __str__(self) -> str:
        lines = [self.summary()]
        for s, a in self._labels(self._ordered(IRREVERSIBLE, SHOWN)):
            k = len(self.trace(s)) + 1
            lines.append(
                f"  irreversible: state {s!r}, action {a!r}; a shortest trace (length {k}):"
            )
            lines.append(self.format_witness(s, a))
        more = self._count(IRREVERSIBLE) - SHOWN
        if more > 0:
            lines.append(f"  ... and {more} more irreversible pairs")
        return "\n".join(lines)

    def __repr__(self) -> str:
        return (
            f"<CheckReport {self._count(REVERSIBLE)} reversible, "
            f"{self._count(IRREVERSIBLE)} irreversible, {self._count(UNKNOWN)} unknown>"
        )

    def to_dict(self) -> dict[str, Any]:
        """The report as plain data for JSON: pairs, witnesses and the definition.

        States and actions are kept as they are; ``json.dumps(...,
        default=repr)`` writes any that JSON cannot (tuples become lists).

        Returns
        -------
        dict
            ``options``, ``states``, ``transitions``, ``frontier``, ``verdict``,
            ``reversible``, ``unknown`` and ``irreversible`` (each with its witness).
        """
        return {
            "options": _plain(self.definition),
            "states": self.n_states,
            "transitions": self.n_transitions,
            "frontier": len(self._frontier),
            "verdict": "reversible" if self else "irreversible",
            "reversible": [list(p) for p in self.reversible],
            "unknown": [list(p) for p in self.unknown],
            "irreversible": [
                {
                    "state": s,
                    "action": a,
                    "start": self.start(s),
                    "witness": list(self.witness(s, a)),
                }
                for s, a in self.irreversible
            ],
        }


def _frozen(values: npt.ArrayLike, dtype: Any) -> npt.NDArray[Any]:
    """``values`` as a one-dimensional read-only array of ``dtype`` (a view where it can)."""
    array = np.asarray(values, dtype=dtype).reshape(-1).view()
    array.setflags(write=False)
    return array


def _plain(d: Definition) -> dict[str, Any]:
    """The definition as JSON values, under the names of the options of :func:`check`."""
    given = {
        "reverses": d.kind if d.model is None else d.model,
        "pair": d.pair,
        "hold": d.hold,
        "metric": d.metric,
        "eps": d.eps,
        "eps_prime": d.eps_prime,
        "max_length": d.max_length,
        "budget": None if d.budget == DEFAULT_BUDGET else d.budget,
        "threshold": d.threshold,
    }
    kept = {k: v for k, v in given.items() if v is not None or k == "metric"}
    return {
        k: v if isinstance(v, str | float | int) or v is None else repr(v) for k, v in kept.items()
    }


def _one_step(kind: Kind, d: Definition, s: Any, a: Any, outcomes: Iterable[Any]) -> bool:
    """Whether the answer for ``(s, a)`` looks only one step past its outcomes."""
    if d.model is not None:
        return not any(
            isinstance(b, lts.Path) for t in outcomes for b in d.model.reverses_for(s, a, t)
        )
    return kind.reach == "step"


def _monotone(d: Definition, one_step: bool) -> bool:
    """Whether "reversible in the explored world" stays true in every completion (see check)."""
    if d.model is not None:
        return one_step or d.hold == "weak"
    return True  # actions, sequences (executions must complete), strategies


def _settled(
    H: CompiledLTS, kind: Kind, d: Definition, ok: npt.NDArray[np.bool_], frontier: IntArray
) -> npt.NDArray[np.int8]:
    """The verdict codes of ``H``'s pairs: the answers of ``H``, unknown where the frontier
    may change them (the rules of :func:`check`'s Notes, on arrays)."""
    codes = ok.astype(np.int8)
    if not len(frontier) or not len(codes):
        return codes
    F = np.zeros(H.n_states, dtype=bool)
    F[frontier] = True
    starts = H.pairs().ptr[:-1]
    touching = reach_mask(H, F)  # R_F: the states from which the frontier is reachable
    far = segment_any(touching[H.dst], starts)  # some outcome in R_F
    if d.model is None:
        # The kind says how far its answers read; every kind is monotone.
        near = segment_any(F[H.dst], starts) if kind.reach == "step" else far
        codes[near & ~ok] = UNKNOWN
        return codes
    # A model: how far one pair reads depends on its reverses. A pair with no
    # outcome in R_F has none in F either, so only those are asked.
    ps, pa, ptr = H.pairs()
    st, ac, dst = H.states, H.actions, H.dst
    for k in np.flatnonzero(far).tolist():
        outcomes = dst[ptr[k] : ptr[k + 1]]
        s, a = st[int(ps[k])], ac[int(pa[k])]
        one_step = _one_step(kind, d, s, a, (st[t] for t in outcomes.tolist()))
        touches = bool(F[outcomes].any()) if one_step else True
        if touches and not (ok[k] and _monotone(d, one_step)):
            codes[k] = UNKNOWN
    return codes


def check(
    G: nx.MultiDiGraph | CompiledLTS,
    *,
    reverses: Any = "actions",
    pair: str = "strong",
    hold: str = "strong",
    metric: Metric | None = None,
    eps: float = 0.0,
    eps_prime: float = 0.0,
    max_length: int | None = None,
    budget: int = DEFAULT_BUDGET,
    threshold: float | None = None,
    initial: Any = None,
) -> CheckReport:
    """Classify the pairs reachable from the initial states, with shortest witnesses.

    Parameters
    ----------
    G : networkx.MultiDiGraph or lts.CompiledLTS
        The world, e.g. from :func:`lts.explore` (whose ``G.graph["frontier"]``
        is honoured), :func:`lts.read_aut` or :func:`lts.compile`. A
        compiled world is checked on its arrays, without networkx.
    reverses, pair, hold, metric, eps, eps_prime, max_length, budget, threshold
        The definition, as for :func:`~reversibility.classify`.
    initial : state or collection of states, optional
        Where witnesses start; defaults to ``G.graph["initial"]``, and to
        every state when the world records none (see :func:`initial_states`).

    Returns
    -------
    CheckReport
        ``report.reversible``, ``.irreversible``, ``.unknown`` (lists of
        pairs), ``report.witness(s, a)``, ``report.definition``;
        ``bool(report)`` is true iff nothing reachable is irreversible.

    Raises
    ------
    OptionError
        On an option :func:`~reversibility.classify` refuses.
    LtsTypeError
        If ``G`` is not a world, or ``G.graph["frontier"]`` is not a
        collection of states (a number, a string).
    LtsError
        If an initial state is not one of its states, or
        ``G.graph["frontier"]`` holds something that is not a state (the
        message names the attribute).

    See Also
    --------
    assert_reversible : the same, as a test assertion.
    lts.explore : build the world from a successor function.
    reversibility.classify : the answers without witnesses.

    Notes
    -----
    Only the part of ``G`` reachable from the initial states is classified:
    every definition's answer for ``(s, a)`` depends only on ``post(s, a)``
    and what is reachable from it, so the part gives the same answers as the
    whole. A graph is compiled once (:func:`lts.compile`); from there on a
    graph and a compiled world take the same path, on arrays: one
    breadth-first search over the CSR arrays, level by level, gives every
    reachable state its parent (so witnesses are shortest, and the report
    lists states in breadth-first order), the reachable part becomes a
    compiled sub-world by index arrays (:math:`O(n + m)`, no Python object
    per state or transition), and the kind's compiled entry point
    classifies it, costing what :func:`~reversibility.classify` costs on
    that part. The report keeps arrays (a verdict per pair, a parent per
    state); its tuples are built when read.

    **Truncation is never irreversibility.** Let ``W`` be the explored world
    and ``F`` its frontier: states seen but not expanded, with no
    transitions in ``W``. Every other state of ``W`` was expanded and has
    all of its transitions. The true world ``W*`` is some *completion*:
    it agrees with ``W`` on expanded states and may give frontier states any
    transitions, to seen states or to new ones. Let ``R_F`` be the states of
    ``W`` from which ``F`` is reachable. For an enabled pair ``(s, a)``
    (``s`` is expanded, so ``post(s, a)`` is exact) the report says

    * the answer of ``W``, if the pair does not *touch* the frontier: for
      single actions (and models whose reverses are single actions) no
      outcome is in ``F``; otherwise no outcome is in ``R_F``. Then
      everything the answer reads — the outcomes, and the transitions of
      the states reachable from them (one step of them for single actions)
      — is made of expanded states, which every completion keeps as they
      are; the answer is the same in ``W*``;
    * *reversible*, if the pair touches the frontier but is reversible in
      ``W`` and the definition is monotone under completion. It is for
      single actions (a reverse that holds in ``W``, weakly or strongly,
      reads only states with transitions in ``W``, hence expanded), for
      sequences (a weak return is a path, kept in ``W*``; a strong return is
      a sequence all of whose executions *complete* in ``W``, so none passes
      through a frontier state before its end, and its executions in ``W*``
      are the same), for strategies (a winning region of ``W`` with its
      policy uses only expanded states outside the targets, and stays
      winning in ``W*``: the weak and strong fixpoints grow with the
      explored part, and the strong-cyclic region of ``W`` is a
      post-fixpoint in ``W*``), and for models under weak holding or with
      single-action reverses. A model's sequence reverse under strong
      holding counts only *completed* executions, which a completion can
      add, so it is not monotone;
    * *unknown* otherwise: the pair touches the frontier and ``W`` alone
      cannot settle it. An irreversible verdict is therefore only given
      where ``W*`` has the same answer.

    This is sound and may be cautious: a strongly reversible pair with one
    outcome that reaches the frontier is unknown even when another of its
    outcomes certainly cannot be undone.

    On arrays, ``R_F`` is one backward breadth-first search from ``F`` and
    "touches" is a segmented *any* over the pairs' outcomes, ``O(n + m)``;
    only a model asks its reverses, and only for the pairs with an outcome
    in ``R_F``.

    Examples
    --------
    >>> import lts, reversibility as rv
    >>> from lts.examples import door
    >>> report = rv.check(door())
    >>> report.irreversible, bool(report)
    ([('closed', 'break')], False)
    >>> print(report)
    3 states, 3 transitions, 3 enabled pairs; 2 reversible, 1 irreversible (strong pairs, \
strong holding, reverses=actions)
      irreversible: state 'closed', action 'break'; a shortest trace (length 1):
        'closed'
          --'break'--> {'broken'}   (irreversible here)

    A bounded exploration leaves what it did not see unknown:

    >>> G = lts.explore(0, lambda x: [("inc", (x + 1) % 5), ("reset", 0)], max_depth=2)
    >>> r = rv.check(G, reverses="sequences", hold="weak")
    >>> r.reversible, r.irreversible, r.unknown
    ([(0, 'inc'), (0, 'reset'), (1, 'reset')], [], [(1, 'inc')])

    A compiled world gives the same report:

    >>> rv.check(lts.compile(G), reverses="sequences", hold="weak").unknown
    [(1, 'inc')]
    """
    W = _world(G)
    kind, d = define(
        reverses=reverses,
        pair=pair,
        hold=hold,
        metric=metric,
        eps=eps,
        eps_prime=eps_prime,
        max_length=max_length,
        budget=budget,
        threshold=threshold,
    )
    # The attributes are read (and refused) before the world is compiled.
    value, where = _initial_value(W, initial)
    named = None if value is None else _named_or_codes(W, value, where, collection_only=False)
    frontier_value = W.graph.get("frontier")
    where_f = _attribute(W, "frontier")
    named_f = (
        None
        if frontier_value is None
        else _named_or_codes(W, frontier_value, where_f, collection_only=True)
    )
    graph = None if isinstance(W, CompiledLTS) else W
    C = W if graph is None else lts.compile(graph, probabilities=kind.probabilities)
    starts = np.arange(C.n_states, dtype=np.int64) if named is None else _indices(C, named, where)
    frontier = np.zeros(0, dtype=np.int64) if named_f is None else _indices(C, named_f, where_f)
    found = forward_search(C, starts)
    reached = np.zeros(C.n_states, dtype=bool)
    reached[found.order] = True
    H = restrict(C, reached)
    if H is C:
        number: IntArray | None = None
        parent, via = found.parent, found.action
    else:
        number = np.cumsum(reached, dtype=np.int64) - 1
        kept = np.flatnonzero(reached)
        up = found.parent[kept]
        parent = np.where(up >= 0, number[np.maximum(up, 0)], -1).astype(np.int32)
        via = found.action[kept]
    order = found.order if number is None else number[found.order]
    position = np.empty(H.n_states, dtype=np.int64)
    position[order] = np.arange(len(order), dtype=np.int64)
    frontier = frontier[reached[frontier]]
    if number is not None:
        starts, frontier = number[starts], number[frontier]
    ok = kind.classify(H, d, graph) if H.n_transitions else np.zeros(0, dtype=bool)
    return CheckReport(
        H,
        codes=_settled(H, kind, d, np.asarray(ok, dtype=bool), frontier),
        position=position,
        parent=parent,
        via=via,
        starts=starts,
        frontier=frontier,
        definition=d,
    )


def _named_or_codes(W: Any, value: Any, where: str, *, collection_only: bool) -> Any:
    """``value`` checked against ``W``: the labels it names, or itself when held as codes.

    Integer codes in one array (see :func:`_indices`) are left to be looked
    up in one search of the compiled world; anything else is read label by
    label (:func:`_named_states`).
    """
    if (
        _codes(value) is not None
        and isinstance(W, CompiledLTS)
        and isinstance(W.states, IntegerStates)
    ):
        return value
    return _named_states(W, value, where, collection_only=collection_only)


def assert_reversible(G: nx.MultiDiGraph | CompiledLTS, **options: Any) -> CheckReport:
    """Fail with :class:`IrreversibleError` if a reachable pair of ``G`` is irreversible.

    Parameters
    ----------
    G : networkx.MultiDiGraph or lts.CompiledLTS
        The world, as for :func:`check`.
    **options
        The options of :func:`check` (``reverses``, ``pair``, ``hold``, ...).

    Returns
    -------
    CheckReport
        The report, when nothing reachable is irreversible (unknown pairs do
        not fail: see the report for them).

    Raises
    ------
    IrreversibleError
        An :class:`AssertionError` whose message holds the shortest
        counterexample traces.

    Examples
    --------
    >>> import lts, reversibility as rv
    >>> from lts.examples import door
    >>> rv.assert_reversible(door())
    Traceback (most recent call last):
    ...
    reversibility.checking.IrreversibleError: 3 states, ... 1 irreversible ...
      irreversible: state 'closed', action 'break'; a shortest trace (length 1):
    ...
    >>> rv.assert_reversible(lts.from_transitions([(0, "a", 1), (1, "b", 0)]))
    <CheckReport 2 reversible, 0 irreversible, 0 unknown>
    """
    accepted = set(inspect.signature(check).parameters) - {"G"}
    unknown = sorted(set(options) - accepted)
    if unknown:
        raise OptionTypeError(
            f"assert_reversible got unknown options {unknown}; it takes those of "
            f"check: {sorted(accepted)}"
        )
    report = check(G, **options)
    if not report:
        raise IrreversibleError(report)
    return report
