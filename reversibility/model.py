"""Reversibility models: sets of reversibilities expected to hold (SPEC §2.5).

A model may be explicit (finite entries) or schematic: a **rule**
``(a, ā, expect)`` stands for ``{((x, a), (expect(x), ā)) | x ∈ S}``, and
``expect=None`` means "for any ``s'``". A model is *pruned* against a world:
what holds is kept, what fails is reported. That is how the paper's robot
learns (§III).

:class:`ModelBase` is the protocol every model follows (the refined models
of :mod:`refinement` too): a model answers :meth:`ModelBase.reverses_for`,
and membership, candidates and pruning follow from it.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterable, Iterator
from typing import Any, NamedTuple

import networkx as nx

import lts
from lts._validate import require_finite
from reversibility.definition import STRENGTHS
from reversibility.errors import (
    ModelError,
    ModelTypeError,
    check_metric,
    check_option,
    check_tolerance,
)
from reversibility.holding import Metric, Reversibility, as_reversibility, holds

__all__ = ["ModelBase", "ReversibilityModel", "Rule", "Shift"]


class Shift:
    """The expectation ``x ↦ x + delta`` on numeric tuples, with a readable repr.

    Examples
    --------
    >>> Shift((100, 100))((0, 0))
    (100, 100)
    >>> Shift((100, -100))
    Shift((100, -100))
    """

    __slots__ = ("delta",)

    def __init__(self, delta: Iterable[float]) -> None:
        if isinstance(delta, str | bytes) or not isinstance(delta, Iterable):
            raise ModelTypeError(
                f"delta={delta!r} must be a sequence of numbers, got {type(delta).__name__}"
            )
        self.delta = tuple(delta)
        for v in self.delta:
            require_finite(v, "shift coordinate")

    def __call__(self, x: Any) -> tuple[Any, ...]:
        if not isinstance(x, tuple):
            raise ModelTypeError(f"state {x!r} is not a tuple; the shift {self.delta!r} needs one")
        if len(x) != len(self.delta):
            raise ModelError(
                f"state {x!r} has {len(x)} coordinates, the shift "
                f"{self.delta!r} has {len(self.delta)}"
            )
        return tuple(u + v for u, v in zip(x, self.delta, strict=True))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Shift) and other.delta == self.delta

    def __hash__(self) -> int:
        return hash((Shift, self.delta))

    def __repr__(self) -> str:
        return f"Shift({self.delta!r})"


class Rule(NamedTuple):
    """A schematic entry: ``((x, action), (expect(x), reverse))`` for every state ``x``.

    ``expect=None`` accepts any target.

    Examples
    --------
    >>> Rule("push", "pull")
    Rule(action='push', reverse='pull', expect=None)
    """

    action: Hashable
    reverse: Hashable
    expect: Callable[[Any], Any] | None = None

    def matches(self, r: Reversibility) -> bool:
        """Whether the reversibility ``r`` is an instance of this rule.

        Parameters
        ----------
        r : Reversibility
            The reversibility.

        Returns
        -------
        bool
            Whether the rule stands for ``r``.

        Examples
        --------
        >>> rule = Rule("a", "b", Shift((1,)))
        >>> rule.matches(Reversibility((0,), "a", (1,), "b"))
        True
        >>> rule.matches(Reversibility((0,), "a", (2,), "b"))
        False
        """
        r = as_reversibility(r)
        if r.action != self.action or r.reverse != self.reverse:
            return False
        return self.expect is None or self.expect(r.source) == r.target


class ModelBase:
    """What every reversibility model offers, given :meth:`reverses_for`.

    Subclasses implement :meth:`reverses_for` (the reverses the model
    expects for one transition) and :meth:`explicit` (the finite part that
    does not come from transitions); the rest follows, and any subclass can
    be passed as ``reverses=`` to :func:`~reversibility.is_reversible` and
    :func:`~reversibility.classify`.

    Examples
    --------
    A model, not a set: every action ``x`` is undone by ``("un", x)``.

    >>> class Undo(ModelBase):
    ...     def reverses_for(self, source, action, target):
    ...         return {("un", action)}
    >>> (0, "a", 1, ("un", "a")) in Undo(), (0, "a", 1, "b") in Undo()
    (True, False)
    >>> G = lts.from_transitions([(0, "a", 1), (1, ("un", "a"), 0)])
    >>> [tuple(r) for r in Undo().prune(G)[0]]
    [(0, 'a', 1, ('un', 'a'))]
    """

    def reverses_for(self, source: Any, action: Any, target: Any) -> set[Any]:
        """The reverses ``ā`` with ``((source, action), (target, ā))`` in the model.

        Parameters
        ----------
        source, action, target : hashable
            The pair and one of its outcomes.

        Returns
        -------
        set
            The reverses ``ā`` the model expects to undo it.

        """
        raise NotImplementedError  # pragma: no cover - abstract

    def explicit(self) -> Iterator[Reversibility]:
        """Finitely many entries, to be checked even without a matching transition.

        The default is none; :meth:`prune` tests those whose source is a
        state of the world and keeps the others.

        Returns
        -------
        iterator of Reversibility
            The explicit entries (none by default).
        """
        return iter(())

    def __contains__(self, r: object) -> bool:
        """Whether ``r`` (a 4-tuple or ``((s, a), (s', ā))``) is in the model."""
        try:
            r = as_reversibility(r)
        except lts.LtsError:
            return False
        return r.reverse in self.reverses_for(r.source, r.action, r.target)

    def candidates(self, G: nx.MultiDiGraph) -> list[Reversibility]:
        """The model's reversibilities in ``G``: one per matching transition and reverse.

        Sorted by ``repr`` so the order is deterministic.

        Parameters
        ----------
        G : networkx.MultiDiGraph
            The world.

        Returns
        -------
        list of Reversibility
            One per transition of ``G`` that matches an entry or rule, with each reverse the
            model gives.

        Examples
        --------
        >>> R = ReversibilityModel(rules=[("open", "close")])
        >>> R.candidates(lts.from_transitions([("c", "open", "o"), ("o", "close", "c")]))
        [Reversibility(source='c', action='open', target='o', reverse='close')]
        """
        found = {
            Reversibility(s, a, t, b)
            for s, a, t in lts.transitions(G)
            for b in self.reverses_for(s, a, t)
        }
        return sorted(found, key=repr)

    def prune(
        self,
        G: nx.MultiDiGraph,
        *,
        hold: str = "strong",
        metric: Metric | None = None,
        eps: float = 0.0,
        eps_prime: float = 0.0,
    ) -> tuple[ReversibilityModel, list[Reversibility]]:
        """Test the model against ``G``: keep what holds, report what fails.

        The candidates are those of :meth:`candidates` plus the explicit
        entries whose source is a state of ``G``; an explicit entry whose
        source is not in ``G`` cannot be tested and is kept unchanged (the
        world says nothing against it).

        Parameters
        ----------
        G : networkx.MultiDiGraph
            The world to test against.
        hold : {"strong", "weak"}
            How each candidate must hold.
        metric, eps, eps_prime
            As for :func:`~reversibility.holds`.


        Returns
        -------
        (kept, failures)
            ``kept`` is an explicit :class:`ReversibilityModel` of the
            candidates that hold (plus the untestable entries); ``failures``
            lists those that do not, sorted by ``repr``.

        Examples
        --------
        >>> R = ReversibilityModel()
        >>> R.add_rule("open", "close")
        >>> kept, failures = R.prune(lts.from_transitions(
        ...     [("c", "open", "o"), ("o", "close", "c"), ("x", "open", "y")]))
        >>> list(kept), failures
        ([Reversibility(source='c', action='open', target='o', reverse='close')], \
[Reversibility(source='x', action='open', target='y', reverse='close')])
        """
        check_option("hold", hold, STRENGTHS)
        check_metric("metric", metric)
        check_tolerance("eps", eps)
        check_tolerance("eps_prime", eps_prime)
        tested = set(self.candidates(G))
        kept = ReversibilityModel()
        for r in self.explicit():
            if r.source in G:
                tested.add(r)
            else:
                kept.add(r)
        failures = []
        for r in sorted(tested, key=repr):
            if holds(G, r, hold=hold, metric=metric, eps=eps, eps_prime=eps_prime):
                kept.add(r)
            else:
                failures.append(r)
        return kept, failures


class ReversibilityModel(ModelBase):
    """A reversibility model: explicit entries and rules.

    Examples
    --------
    The paper's initial wheel-world model (§III, SPEC §2.5) in three lines:

    >>> from reversibility import ReversibilityModel, Shift
    >>> R = ReversibilityModel()
    >>> R.add_rule((100, 100), (-100, -100), expect=Shift((100, 100)))
    >>> R.add_rule((300, 300), (-300, -300), expect=Shift((300, 300)))
    >>> R.add_rule((100, -100), (-100, 100), expect=Shift((100, -100)))
    >>> ((0, 0), (100, 100), (100, 100), (-100, -100)) in R
    True
    >>> ((0, 0), (100, 100), (300, 300), (-100, -100)) in R
    False
    >>> R
    ReversibilityModel(rules=[Rule((100, 100) -> (-100, -100), expect=Shift((100, 100))), \
Rule((300, 300) -> (-300, -300), expect=Shift((300, 300))), \
Rule((100, -100) -> (-100, 100), expect=Shift((100, -100)))])
    """

    def __init__(self, entries: Iterable[Any] = (), rules: Iterable[Any] = ()) -> None:
        self._entries: dict[Reversibility, None] = {}
        self._by_transition: dict[tuple[Any, Any, Any], set[Any]] = {}
        self._rules: list[Rule] = []
        self._rules_by_action: dict[Any, list[Rule]] = {}
        for what, value in (("entries", entries), ("rules", rules)):
            if isinstance(value, str | bytes) or not isinstance(value, Iterable):
                raise ModelTypeError(
                    f"{what}={value!r} must be an iterable of tuples, got {type(value).__name__}"
                )
        for r in entries:
            self.add(r)
        for rule in rules:
            if not isinstance(rule, tuple) or not 2 <= len(rule) <= 3:
                raise ModelTypeError(
                    f"rule {rule!r} must be a tuple (action, reverse) or (action, reverse, expect)"
                )
            self.add_rule(*rule)

    def add(self, r: Any) -> None:
        """Add an explicit reversibility (a :class:`Reversibility` or its tuple forms).

        Parameters
        ----------
        r : Reversibility or tuple
            The reversibility, in any form :func:`~reversibility.as_reversibility` accepts.

        Raises
        ------
        LtsError
            If ``r`` is not a reversibility or one of its parts is unhashable.

        Examples
        --------
        >>> R = ReversibilityModel()
        >>> R.add(((0, "a"), (1, "b")))
        >>> Reversibility(0, "a", 1, "b") in R, (0, "a", 2, "b") in R
        (True, False)
        """
        r = as_reversibility(r)
        for value, what in (
            (r.source, "state"),
            (r.action, "action"),
            (r.target, "state"),
            (r.reverse, "reverse"),
        ):
            try:
                hash(value)
            except TypeError as err:
                raise ModelTypeError(f"{what} {value!r} is not hashable") from err
        if r not in self._entries:
            self._entries[r] = None
            self._by_transition.setdefault((r.source, r.action, r.target), set()).add(r.reverse)

    def add_rule(
        self, action: Any, reverse: Any, expect: Callable[[Any], Any] | None = None
    ) -> None:
        """Add the rule ``((x, action), (expect(x), reverse))`` for every state ``x``.

        ``expect=None`` accepts any target state.

        Parameters
        ----------
        action : hashable
            The action the rule undoes.
        reverse : hashable
            Its reverse (an action or an :class:`lts.Path`).
        expect : callable, optional
            ``expect(s)`` is where ``action`` is expected to lead from ``s``; ``None`` means
            anywhere.

        Raises
        ------
        LtsError
            If ``expect`` is neither callable nor ``None``, or the action or
            the reverse is unhashable.

        Examples
        --------
        >>> R = ReversibilityModel()
        >>> R.add_rule("push", "pull")
        >>> ("here", "push", "anywhere", "pull") in R
        True
        """
        if expect is not None and not callable(expect):
            raise ModelTypeError(f"expect={expect!r} must be callable or None")
        for value, what in ((action, "action"), (reverse, "reverse")):
            try:
                hash(value)
            except TypeError as err:
                raise ModelTypeError(f"{what} {value!r} of a rule is not hashable") from err
        rule = Rule(action, reverse, expect)
        self._rules.append(rule)
        self._rules_by_action.setdefault(action, []).append(rule)

    @property
    def entries(self) -> list[Reversibility]:
        """The explicit entries, in the order they were added."""
        return list(self._entries)

    @property
    def rules(self) -> list[Rule]:
        """The rules, in the order they were added."""
        return list(self._rules)

    def explicit(self) -> Iterator[Reversibility]:
        """The explicit entries, in the order they were added.

        Returns
        -------
        iterator of Reversibility
            The entries of :meth:`add`.

        Examples
        --------
        >>> R = ReversibilityModel()
        >>> R.add((0, "a", 1, "b"))
        >>> list(R.explicit())
        [Reversibility(source=0, action='a', target=1, reverse='b')]
        """
        return iter(self._entries)

    def reverses_for(self, source: Any, action: Any, target: Any) -> set[Any]:
        """The reverses the model expects for the transition ``(source, action, target)``.

        Parameters
        ----------
        source, action, target : hashable
            The pair and one of its outcomes.

        Returns
        -------
        set
            The reverses of the entries and rules that stand for it.

        Examples
        --------
        >>> R = ReversibilityModel(rules=[("a", "b"), ("a", "c", Shift((1,)))])
        >>> sorted(R.reverses_for((0,), "a", (1,))), sorted(R.reverses_for((0,), "a", (5,)))
        (['b', 'c'], ['b'])
        """
        try:
            found = set(self._by_transition.get((source, action, target), ()))
        except TypeError as err:
            raise ModelTypeError(
                f"transition {(source, action, target)!r} is not hashable; states and "
                "actions must be"
            ) from err
        for rule in self._rules_by_action.get(action, ()):
            if rule.expect is None or rule.expect(source) == target:
                found.add(rule.reverse)
        return found

    def __iter__(self) -> Iterator[Reversibility | Rule]:
        """The explicit entries, then the rules."""
        yield from self._entries
        yield from self._rules

    def __len__(self) -> int:
        """The number of explicit entries plus the number of rules."""
        return len(self._entries) + len(self._rules)

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, ReversibilityModel)
            and set(self._entries) == set(other._entries)
            and self._rules == other._rules
        )

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        parts = []
        if self._entries:
            shown = ", ".join(repr(tuple(r)) for r in list(self._entries)[:3])
            more = f", ... ({len(self._entries)} in all)" if len(self._entries) > 3 else ""
            parts.append(f"entries=[{shown}{more}]")
        if self._rules:
            rs = ", ".join(
                f"Rule({r.action!r} -> {r.reverse!r}"
                + (f", expect={r.expect!r})" if r.expect is not None else ")")
                for r in self._rules
            )
            parts.append(f"rules=[{rs}]")
        return f"ReversibilityModel({', '.join(parts)})"
