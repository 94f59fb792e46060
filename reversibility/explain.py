"""Answers that explain: why a pair is irreversible, what weaker definition undoes it (SPEC §13).

A pair that one definition calls irreversible is often reversible under a
weaker one: a deposit that no single action undoes is undone by a sequence
of withdrawals; a step that may slip is undone by a strategy, or with some
probability. :func:`explain` tries, for one pair, the definitions weaker than
the chosen one (:func:`weaker_definitions`), nearest first, with the per-pair
API (:func:`~reversibility.is_reversible`), and gives the way back under each:
a shortest sequence (:func:`~reversibility.shortest_reversal`,
:func:`~reversibility.conformant_reversal`), a strategy's first actions
(:func:`~reversibility.return_strategy`) or the probability of getting back
(:func:`~reversibility.reversibility_probability`). It also says where each
single-action candidate (:func:`~reversibility.candidate_reverses`) fails:
which outcome, and which state it reaches instead.

The work is per pair: the command line explains only the pairs it shows.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import networkx as nx

import lts
from reversibility.definition import GUARANTEES, PAIRS
from reversibility.errors import OptionError, OptionTypeError
from reversibility.kinds import KINDS, REVERSES

__all__ = ["CONFORMANT_LENGTH", "Alternative", "Explanation", "explain", "weaker_definitions"]

#: The length bound of the search for a sequence that always returns (the way back of
#: ``--reverses sequences`` with strong holding), when no ``max_length`` is given.
CONFORMANT_LENGTH = 12
#: The actions of a strategy that an explanation shows, from one outcome.
_STRATEGY_STEPS = 3
#: Outcomes whose way back one line names.
_OUTCOMES_SHOWN = 2

# (reverses, hold), nearest first: strong guarantees before weak ones, then probability.
_ORDER = (
    ("actions", "strong"),
    ("sequences", "strong"),
    ("strategies", "strong"),
    ("strategies", "strong-cyclic"),
    ("probability", "strong"),
    ("actions", "weak"),
    ("sequences", "weak"),
    ("strategies", "weak"),
)
# What each definition implies (reversible under the key => reversible under each value).
_IMPLIES: dict[tuple[str, str], frozenset[tuple[str, str]]] = {
    ("actions", "strong"): frozenset(_ORDER[1:]),
    ("sequences", "strong"): frozenset(_ORDER[2:5])
    | {("sequences", "weak"), ("strategies", "weak")},
    ("strategies", "strong"): frozenset(_ORDER[3:5]) | {("strategies", "weak")},
    ("strategies", "strong-cyclic"): frozenset({("probability", "strong"), ("strategies", "weak")}),
    ("probability", "strong"): frozenset(),
    ("actions", "weak"): frozenset({("sequences", "weak"), ("strategies", "weak")}),
    ("sequences", "weak"): frozenset({("strategies", "weak")}),
    ("strategies", "weak"): frozenset(),
}
_NOT_UNDONE = {
    ("actions", "strong"): "is not undone by one action",
    ("actions", "weak"): "is not undone by one action, not even on some of its outcomes",
    ("sequences", "strong"): "is not undone by a sequence of actions that always works",
    ("sequences", "weak"): "is not undone by any sequence of actions",
    ("strategies", "strong"): "is not undone by a strategy that always gets back",
    ("strategies", "strong-cyclic"): "is not undone by a strategy that gets back with "
    "probability 1",
    ("strategies", "weak"): "is not undone by any strategy",
    ("probability", "strong"): "does not get back with the probability asked for",
}


@dataclass(frozen=True)
class Alternative:
    """One weaker definition tried for a pair, and its answer.

    Attributes
    ----------
    reverses, hold : str
        The definition (with the pair's ``pair`` option unchanged).
    flags : str
        The command-line flags that select it (``"--reverses sequences"``).
    reversible : bool
        The pair's answer under it.
    way_back : str
        How it is undone (``"the sequence 'withdraw(5)' 'withdraw(5)'"``), or ``""``.
    probability : float or None
        With ``reverses="probability"``: the probability of getting back.

    Examples
    --------
    >>> Alternative("sequences", "strong", "--reverses sequences", True, "the sequence 'b'").flags
    '--reverses sequences'
    """

    reverses: str
    hold: str
    flags: str
    reversible: bool
    way_back: str = ""
    probability: float | None = None

    def to_dict(self) -> dict[str, Any]:
        """The alternative as plain data for JSON.

        Returns
        -------
        dict
            ``reverses``, ``hold``, ``flags``, ``reversible``, ``way_back`` and ``probability``.

        Examples
        --------
        >>> Alternative("sequences", "weak", "--reverses sequences --hold weak", False).to_dict()
        ... # doctest: +NORMALIZE_WHITESPACE
        {'reverses': 'sequences', 'hold': 'weak', 'flags': '--reverses sequences --hold weak',
         'reversible': False, 'way_back': '', 'probability': None}
        """
        return {
            "reverses": self.reverses,
            "hold": self.hold,
            "flags": self.flags,
            "reversible": self.reversible,
            "way_back": self.way_back,
            "probability": self.probability,
        }


@dataclass(frozen=True)
class Explanation:
    """Why a pair is irreversible under a definition, and what undoes it under weaker ones.

    Built by :func:`explain`.

    Attributes
    ----------
    state, action
        The pair.
    reverses, pair, hold : str
        The chosen definition.
    reversible : bool
        The pair's answer under it.
    outcomes : tuple
        ``post(state, action)``.
    tries : tuple of str
        For single-action reverses: one line per outcome and candidate saying where it
        fails (or that it undoes the outcome).
    alternatives : tuple of Alternative
        The weaker definitions tried, nearest first.
    probability, threshold : float or None
        With ``reverses="probability"``: the probability of getting back, and the
        threshold it is compared with.
    truncated : bool
        Whether an outcome reaches the frontier of a bounded exploration: a weaker
        definition's "irreversible" then holds in the explored part only.

    Examples
    --------
    >>> from lts.examples import door
    >>> explain(door(), "closed", "break").line()
    "'break' at 'closed' is not undone by one action; no weaker definition undoes it \
(tried --reverses sequences, strategies and --hold weak)"
    """

    state: Any
    action: Any
    reverses: str
    pair: str
    hold: str
    reversible: bool
    outcomes: tuple[Any, ...]
    tries: tuple[str, ...] = field(default=())
    alternatives: tuple[Alternative, ...] = field(default=())
    probability: float | None = None
    threshold: float | None = None
    truncated: bool = False

    @property
    def weaker(self) -> Alternative | None:
        """The nearest weaker definition under which the pair is reversible, or ``None``."""
        return next((alt for alt in self.alternatives if alt.reversible), None)

    def line(self) -> str:
        """One line: what does not undo the pair, and the nearest weaker definition that does.

        Returns
        -------
        str
            ``"'deposit' at 0 is not undone by one action; the sequence 'withdraw' 'withdraw'
            undoes it: --reverses sequences"``, or that no weaker definition does.

        """
        head = f"{self.action!r} at {self.state!r}"
        if self.reversible:
            return f"{head} is reversible ({_describe(self.reverses, self.pair, self.hold)})"
        if self.reverses == "probability" and self.probability is not None:
            p = self.probability
            if p <= 0:
                return f"{head} never gets back (probability 0)"
            return (
                f"{head} gets back with probability {p:.6g}, less than --threshold "
                f"{self.threshold:.6g}; --threshold {p:.6g} would count it"
            )
        head += f" {_NOT_UNDONE[(self.reverses, self.hold)]}"
        found = self.weaker
        if found is not None and found.reverses == "probability":
            return f"{head}; it gets back with probability {found.probability:.6g}: {found.flags}"
        if found is not None:
            return f"{head}; {found.way_back} undoes it: {found.flags}"
        if not self.alternatives:
            return f"{head}; no weaker definition to try"
        kinds = [r for r in dict.fromkeys(alt.reverses for alt in self.alternatives)]
        kinds = [r for r in kinds if r != self.reverses] or kinds
        weak = any(alt.hold == "weak" for alt in self.alternatives)
        tried = f"--reverses {', '.join(kinds)}" + (" and --hold weak" if weak else "")
        if self.truncated:
            return (
                f"{head}; no weaker definition undoes it in the explored part, which its "
                f"outcomes leave (tried {tried}; explore further: --max-states, --max-depth)"
            )
        return f"{head}; no weaker definition undoes it (tried {tried})"

    def lines(self) -> list[str]:
        """The whole account (``reversibility check --explain``): outcomes, candidates, weaker
        definitions.

        Returns
        -------
        list of str

        """
        verdict = "reversible" if self.reversible else "irreversible"
        shown = ", ".join(repr(t) for t in self.outcomes) or "none"
        out = [
            f"{self.state!r} --{self.action!r}--> {{{shown}}}: {verdict} "
            f"({_describe(self.reverses, self.pair, self.hold)})",
            f"  outcomes: {shown}",
        ]
        out += [f"  {line}" for line in self.tries]
        if self.alternatives:
            out.append("  weaker definitions:")
        for alt in self.alternatives:
            if alt.reversible:
                answer = f"reversible; {alt.way_back} undoes it"
            elif alt.probability is not None:
                answer = f"gets back with probability {alt.probability:.6g}"
            else:
                answer = "irreversible" + (" in the explored part" if self.truncated else "")
            out.append(f"    {alt.flags}: {answer}")
        out.append(f"  {self.line()}")
        return out

    def to_dict(self) -> dict[str, Any]:
        """The explanation as plain data for JSON (states and actions kept as they are).

        Returns
        -------
        dict
            ``state``, ``action``, ``options``, ``reversible``, ``outcomes``, ``tries``,
            ``alternatives``, ``weaker`` (the flags of the nearest that undoes it, or
            ``None``) and ``line``.

        """
        found = self.weaker
        return {
            "state": self.state,
            "action": self.action,
            "options": {"reverses": self.reverses, "pair": self.pair, "hold": self.hold},
            "reversible": self.reversible,
            "outcomes": list(self.outcomes),
            "tries": list(self.tries),
            "alternatives": [alt.to_dict() for alt in self.alternatives],
            "weaker": None if found is None else found.flags,
            "way_back": None if found is None else found.way_back,
            "probability": self.probability,
            "threshold": self.threshold,
            "truncated": self.truncated,
            "line": self.line(),
        }


def weaker_definitions(
    reverses: str = "actions", hold: str = "strong", *, probabilistic: bool = False
) -> list[tuple[str, str]]:
    """The definitions weaker than ``(reverses, hold)``, nearest first.

    A definition is *weaker* when every pair reversible under the chosen one
    is reversible under it too (for the same ``pair``): single actions imply
    sequences, sequences strategies, strong holding weak holding, and a
    strong or strong-cyclic strategy returns with probability 1. Strong
    guarantees come before weak ones.

    Parameters
    ----------
    reverses : {"actions", "sequences", "strategies", "probability"}
    hold : {"weak", "strong", "strong-cyclic"}
    probabilistic : bool
        Whether the world has probabilities, so that ``"probability"`` can be tried.

    Returns
    -------
    list of (str, str)
        ``(reverses, hold)`` pairs (``hold`` is ``"strong"`` for ``"probability"``).

    Raises
    ------
    OptionTypeError
        If an option is not a string (or ``probabilistic`` not a bool).
    OptionError
        If ``(reverses, hold)`` is not a definition.

    Examples
    --------
    >>> weaker_definitions("actions", "strong")
    ... # doctest: +NORMALIZE_WHITESPACE
    [('sequences', 'strong'), ('strategies', 'strong'), ('strategies', 'strong-cyclic'),
     ('actions', 'weak'), ('sequences', 'weak'), ('strategies', 'weak')]
    >>> weaker_definitions("sequences", "weak")
    [('strategies', 'weak')]
    """
    for name, value in (("reverses", reverses), ("hold", hold)):
        if not isinstance(value, str):
            raise OptionTypeError(f"{name}={value!r} must be a str")
    if not isinstance(probabilistic, bool):
        raise OptionTypeError(f"probabilistic={probabilistic!r} must be a bool")
    if reverses not in KINDS:
        raise OptionError(f"reverses={reverses!r} must be one of {', '.join(REVERSES)}")
    chosen = (reverses, "strong" if _numeric(reverses) else hold)
    if chosen not in _IMPLIES:
        raise OptionError(
            f"reverses={reverses!r} with hold={hold!r} is not one of the definitions explained: "
            + ", ".join(f"{r}/{h}" for r, h in _ORDER)
        )
    weaker = _IMPLIES[chosen]
    return [d for d in _ORDER if d in weaker and (probabilistic or d[0] != "probability")]


def explain(
    G: nx.MultiDiGraph,
    s: Any,
    a: Any,
    *,
    reverses: str = "actions",
    pair: str = "strong",
    hold: str = "strong",
    max_length: int | None = None,
    threshold: float | None = None,
    probabilities: Mapping[tuple[Any, Any], float] | None = None,
) -> Explanation:
    """Why ``(s, a)`` is (ir)reversible, and what undoes it under weaker definitions.

    Parameters
    ----------
    G : networkx.MultiDiGraph
        The world (``prob`` on every edge for the probability definitions).
    s, a : hashable
        An enabled pair of ``G``.
    reverses : {"actions", "sequences", "strategies", "probability"}
    pair : {"strong", "weak"}
    hold : {"strong", "weak", "strong-cyclic"}
        The chosen definition, as for :func:`~reversibility.classify`.
    max_length : int, optional
        The bound on sequences, as for :func:`~reversibility.classify`.
    threshold : float, optional
        With ``reverses="probability"``: the least probability that counts.
    probabilities : mapping, optional
        :func:`~reversibility.reversibility_probability` of ``G``, when the caller has it
        (explaining several pairs of one world); computed when needed otherwise.

    Returns
    -------
    Explanation
        With :meth:`Explanation.line` (one line) and :meth:`Explanation.lines` (the account).

    Raises
    ------
    LtsTypeError
        If ``G`` is not a world.
    LtsError
        If ``(s, a)`` is not an enabled pair of ``G``.
    OptionTypeError, OptionError
        On an option that is not a definition.

    Notes
    -----
    When the pair's outcomes cannot reach ``s`` (weak sequences: one breadth-first
    search), no weaker definition but the probability can undo it, and none is asked.
    Otherwise each weaker definition costs one :func:`~reversibility.is_reversible` of the pair,
    and its way back one search: breadth-first for a sequence (:math:`O(n + m)`),
    over sets of states for a sequence that always works (bounded by
    ``max_length`` or :data:`CONFORMANT_LENGTH` and the search budget), a fixpoint for a
    strategy (:math:`O(n + m)`). The probabilities are computed once for the world.

    Examples
    --------
    A counter modulo 3: ``inc`` is not undone by one action, but by two more:

    >>> from reversibility.examples import counter
    >>> start, successors = counter(3)
    >>> E = explain(lts.explore(start, successors), 2, "inc")
    >>> E.line()
    "'inc' at 2 is not undone by one action; the sequence 'inc' 'inc' undoes it: \
--reverses sequences"
    >>> print("\\n".join(E.lines()[:4]))
    2 --'inc'--> {0}: irreversible (strong pairs, strong holding, reverses=actions)
      outcomes: 0
      from 0: 'inc' reaches 1, not 2
      from 0: 'reset' reaches 0, not 2
    """
    lts.check_world(G)
    if not isinstance(pair, str) or pair not in PAIRS:
        raise OptionError(f"pair={pair!r} must be one of {', '.join(PAIRS)}")
    if not isinstance(reverses, str) or reverses not in REVERSES:
        raise OptionError(f"reverses={reverses!r} must be one of {', '.join(REVERSES)}")
    if not isinstance(hold, str) or hold not in GUARANTEES:
        raise OptionError(f"hold={hold!r} must be one of {', '.join(GUARANTEES)}")
    if probabilities is not None and not isinstance(probabilities, Mapping):
        raise OptionTypeError(
            f"probabilities={probabilities!r} must be a mapping (s, a) -> probability or None"
        )
    outcomes = tuple(sorted(lts.post(G, s, a), key=repr))
    if not outcomes:
        raise lts.LtsError(f"({s!r}, {a!r}) is not an enabled pair of the world")
    import reversibility as rv

    probabilistic = _has_probabilities(G)
    options: dict[str, Any] = {"pair": pair, "max_length": max_length}
    chosen = rv.is_reversible(G, s, a, reverses=reverses, hold=hold, threshold=threshold, **options)
    cache: dict[str, Any] = {"probabilities": probabilities}
    alternatives = []
    if not chosen:
        weaker = weaker_definitions(reverses, hold, probabilistic=probabilistic)
        # Every definition tried but the probability implies that the pair's outcomes can
        # reach s (weak sequences): when they cannot, one search answers them all.
        back = _reach_back(G, s, outcomes, pair)
        for rev, h in weaker:
            if back or _numeric(rev):
                alternatives.append(_try(G, s, a, rev, h, pair, max_length, cache))
            else:
                alternatives.append(Alternative(rev, h, _flags(rev, h), False))
    tries = _tries(G, s, a, outcomes, hold) if _one_step(reverses) else ()
    value = None
    if _numeric(reverses):
        if cache["probabilities"] is None:
            cache["probabilities"] = rv.reversibility_probability(G)
        value = float(cache["probabilities"][s, a])
    truncated = _leaves(G, outcomes)
    return Explanation(
        s,
        a,
        reverses,
        pair,
        hold,
        chosen,
        outcomes,
        tries,
        tuple(alternatives),
        value,
        threshold,
        truncated,
    )


def _leaves(G: nx.MultiDiGraph, outcomes: tuple[Any, ...]) -> bool:
    """Whether some outcome reaches a frontier state (``G.graph["frontier"]``)."""
    frontier = G.graph.get("frontier") or ()
    if isinstance(frontier, str | bytes) or not frontier:
        return False
    seen = {x for x in frontier if x in G}
    todo = list(seen)
    while todo:
        y = todo.pop()
        for x in G.predecessors(y):
            if x not in seen:
                seen.add(x)
                todo.append(x)
    return any(t in seen for t in outcomes)


def _reach_back(G: nx.MultiDiGraph, s: Any, outcomes: tuple[Any, ...], pair: str) -> bool:
    """Whether every outcome (``pair="strong"``) or some (``"weak"``) has a path to ``s``."""
    back = nx.ancestors(G, s) | {s}
    found = (t in back for t in outcomes)
    return all(found) if pair == "strong" else any(found)


def _numeric(reverses: str) -> bool:
    """Whether the kind answers with a probability of getting back."""
    return bool(KINDS[reverses].probabilities)


def _one_step(reverses: str) -> bool:
    """Whether the kind's reverses are single actions."""
    return bool(KINDS[reverses].reach == "step")


def _bounded(reverses: str) -> bool:
    """Whether the kind's reverses are sequences (bounded in length when strong)."""
    return bool(KINDS[reverses].length != "none")


def _has_probabilities(G: nx.MultiDiGraph) -> bool:
    return G.number_of_edges() > 0 and all("prob" in d for _, _, d in G.edges(data=True))


def _describe(reverses: str, pair: str, hold: str) -> str:
    return f"{pair} pairs, {hold} holding, reverses={reverses}"


def _flags(reverses: str, hold: str) -> str:
    flags = f"--reverses {reverses}"
    if not _numeric(reverses) and hold != "strong":
        flags += f" --hold {hold}"
    return flags


def _try(
    G: nx.MultiDiGraph,
    s: Any,
    a: Any,
    reverses: str,
    hold: str,
    pair: str,
    max_length: int | None,
    cache: dict[str, Any],
) -> Alternative:
    import reversibility as rv

    if _numeric(reverses):
        if cache["probabilities"] is None:
            cache["probabilities"] = rv.reversibility_probability(G)
        p = float(cache["probabilities"][s, a])
        flags = f"--reverses probability --threshold {p:.6g}"
        if p <= 0:
            return Alternative(reverses, hold, flags, False, "", p)
        return Alternative(reverses, hold, flags, True, f"getting back with probability {p:.6g}", p)
    length = None
    if _bounded(reverses):
        length = max_length or (CONFORMANT_LENGTH if hold == "strong" else None)
    ok = rv.is_reversible(G, s, a, reverses=reverses, pair=pair, hold=hold, max_length=length)
    flags = _flags(reverses, hold)
    if not ok:
        return Alternative(reverses, hold, flags, False)
    return Alternative(reverses, hold, flags, True, _way_back(G, s, a, reverses, hold, pair, cache))


def _way_back(
    G: nx.MultiDiGraph, s: Any, a: Any, reverses: str, hold: str, pair: str, cache: dict[str, Any]
) -> str:
    import reversibility as rv

    outcomes = sorted(lts.post(G, s, a), key=repr)
    ways: list[tuple[Any, str]] = []
    strategy = None
    for t in outcomes:
        if t == s:
            way = "staying"
        elif _one_step(reverses):
            back = sorted((b for b in lts.enabled(G, t) if _undoes(G, t, b, s, hold)), key=repr)
            way = f"doing {back[0]!r}" if back else ""
        elif _bounded(reverses):
            way = _sequence(G, t, s, hold)
        else:
            if strategy is None:
                strategy = rv.return_strategy(G, [s], hold=hold)
            way = _strategy(G, strategy, t, s)
        if way:
            ways.append((t, way))
        if pair == "weak" and ways:
            break
    if not ways:
        return "a way back"
    if len(outcomes) == 1:
        return ways[0][1]
    shown = "; ".join(f"from {t!r} {way}" for t, way in ways[:_OUTCOMES_SHOWN])
    more = "; ..." if len(ways) > _OUTCOMES_SHOWN else ""
    return shown + more


def _undoes(G: nx.MultiDiGraph, t: Any, b: Any, s: Any, hold: str) -> bool:
    reached = lts.post(G, t, b)
    if hold == "weak":
        return s in reached
    return bool(reached) and all(y == s for y in reached)


def _sequence(G: nx.MultiDiGraph, t: Any, s: Any, hold: str) -> str:
    import reversibility as rv

    if hold == "weak" or lts.is_deterministic(G):
        path = rv.shortest_reversal(G, t, s)
    else:
        found = rv.conformant_reversal(G, t, s, max_length=CONFORMANT_LENGTH)
        path = found.path
    if path is None:
        return "a sequence"
    return "the sequence " + " ".join(repr(b) for b in path)


def _strategy(G: nx.MultiDiGraph, strategy: Any, t: Any, s: Any) -> str:
    steps: list[str] = []
    x = t
    while x != s and x in strategy.policy and len(steps) < _STRATEGY_STEPS:
        b = strategy.policy[x]
        steps.append(repr(b))
        nexts = lts.post(G, x, b)
        if len(nexts) != 1:
            steps.append("...")
            break
        (x,) = nexts
    else:
        if x != s and steps:
            steps.append("...")
    return "the strategy " + ", ".join(steps) if steps else "a strategy"


def _tries(
    G: nx.MultiDiGraph, s: Any, a: Any, outcomes: tuple[Any, ...], hold: str
) -> tuple[str, ...]:
    import reversibility as rv

    lines = []
    for t in outcomes:
        if t == s:
            lines.append(f"from {t!r}: already back")
            continue
        candidates = sorted(rv.candidate_reverses(G, s, a, t), key=repr)
        if not candidates:
            lines.append(f"from {t!r}: no action is enabled")
        for b in candidates:
            reached = sorted(lts.post(G, t, b), key=repr)
            if _undoes(G, t, b, s, hold):
                lines.append(f"from {t!r}: {b!r} undoes it")
                continue
            others = [y for y in reached if y != s]
            if hold == "strong" and s in reached:
                where = f"reaches {_names(reached)}, not only {s!r}"
            else:
                where = f"reaches {_names(others)}, not {s!r}"
            lines.append(f"from {t!r}: {b!r} {where}")
    return tuple(lines)


def _names(states: list[Any]) -> str:
    return " or ".join(repr(y) for y in states)
