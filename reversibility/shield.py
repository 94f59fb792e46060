"""A reversibility shield for any Gymnasium environment (SPEC §11, §14).

A shield is a :class:`gymnasium.Wrapper` that puts ``info["action_mask"]``
(numpy ``int8``, ``1`` = allowed) on :meth:`~ReversibilityShield.reset` and
every :meth:`~ReversibilityShield.step`, offers the same mask as
:meth:`~ReversibilityShield.action_masks` (the method sb3-contrib's
``MaskablePPO`` calls, so it trains on a shielded env with no glue), and
keeps the agent to the actions it knows to be reversible. Two shields
implement that one protocol (:class:`ReversibilityShield`):

:class:`ExactShield`
    A world (``lts.from_gymnasium`` for toy text, :func:`lts.explore` over
    copied environment states otherwise) and one
    :class:`~reversibility.Definition` (the options of
    :func:`reversibility.classify`), built once with
    :func:`reversibility.kinds.define`. A world with ``prob`` whose pairs
    have several outcomes is judged by default with a probability
    threshold (:data:`DEFAULT_THRESHOLD`). An observed state, or an observed
    transition, that is not in the world is a :class:`ShieldError`
    (``unknown="allow"`` forces instead).
:class:`LearnedShield`
    Learned online, with no knowledge of the dynamics, from the agent's own
    steps: either by the paper's nearest-neighbour learner
    (:class:`reversibility.ReversibilityLearner`) testing a model of reverse
    pairs, or by a :class:`ReturnLearner` (an empirical MDP of counts whose
    return probabilities carry a confidence bound), under the same threshold
    semantics as the exact shield.

``ReversibilityShield(env, world=...)`` builds an :class:`ExactShield`,
``ReversibilityShield(env, learner=...)`` a :class:`LearnedShield`.

Entering a goal is not a hazard: a goal is a state of a user-given set, or
(by default) a terminal state entered with positive reward. Some action is
always allowed: when nothing is allowed, every action is
(``info["forced"]``). A masked action passed to :meth:`~ReversibilityShield.step`
is replaced by an allowed one (``masked="replace"``, ``info["replaced"]``
holds the action asked for) or refused with :class:`ShieldError`
(``masked="refuse"``).

This module imports Gymnasium; ``import reversibility`` does not import it.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Hashable, Iterable, Mapping, Sequence
from typing import Any, SupportsFloat

import networkx as nx
import numpy as np
import numpy.typing as npt

from reversibility._kernels import classify_world
from reversibility.definition import DEFAULT_BUDGET, Definition, Kind
from reversibility.empirical import ReversibilityLearner
from reversibility.errors import check_integer, check_option
from reversibility.kinds import define, kind_of

try:
    import gymnasium
    from gymnasium import spaces
    from gymnasium.utils import RecordConstructorArgs
except ImportError as err:  # pragma: no cover - gymnasium comes with the test extra
    raise ImportError(
        "reversibility.shield needs gymnasium: pip install 'reversibility-models[gym]' "
        "(or pip install gymnasium)"
    ) from err

import lts
from lts._validate import require_hashable
from lts.errors import ReversibilityError

__all__ = [
    "DEFAULT_CONFIDENCE",
    "DEFAULT_THRESHOLD",
    "MASKED",
    "UNKNOWN",
    "UNKNOWN_STATES",
    "ExactShield",
    "LearnedShield",
    "ReturnLearner",
    "ReversibilityShield",
    "ShieldError",
    "ShieldTypeError",
    "default_key",
    "goal_states",
]

#: What :meth:`ReversibilityShield.step` does with a masked action.
MASKED = ("replace", "refuse")
#: How the learned shield treats an action it knows too little about (no
#: memory within ``δ``; a return probability whose confidence interval
#: straddles the threshold): ``"allow"`` it, or be ``"cautious"`` as the
#: paper's censoring (the robot experiment's cautious walk): allow such
#: actions only where no action is known to be reversible.
UNKNOWN = ("allow", "cautious")
#: How the exact shield treats a state, or a transition, its world does not
#: have: ``"error"`` (:class:`ShieldError` at that reset or step: the world
#: does not match the environment), or ``"allow"`` every action there
#: (``info["forced"]``).
UNKNOWN_STATES = ("error", "allow")
#: The default probability threshold: in a world whose pairs have several
#: outcomes (``prob``), an action is allowed when the best probability of
#: getting back to where it was taken is at least this. Below 1, so that a
#: small risk (noise, a rare slip) does not mask every action, which would
#: force the shield everywhere and make it no shield at all; at or above
#: 8/9, so that an action with a one-in-three chance of an outcome from
#: which no more than two in three come back (FrozenLake's slip beside a
#: hole) is masked. 0.9 reads as "nine times in ten, at least".
DEFAULT_THRESHOLD = 0.9
#: The default confidence of :class:`ReturnLearner`'s bounds: each bound
#: holds with this posterior probability, pair by pair.
DEFAULT_CONFIDENCE = 0.95
#: The growth of the counted steps at which :class:`ReturnLearner` recomputes its bounds.
_LADDER = 1.1
#: When :class:`ReturnLearner`'s value iteration stops: no value moved by more.
_SWEEP_TOLERANCE = 1e-6
#: Masks the learned shield keeps between two changes of its learner.
_CACHE_LIMIT = 100_000


class ShieldError(ReversibilityError, ValueError):
    """A shield that cannot be built as asked, a world that does not match, a refused action.

    Examples
    --------
    >>> isinstance(ShieldError("refused"), ValueError)
    True
    """


class ShieldTypeError(ShieldError, TypeError):
    """A shield built or driven with a value of the wrong type (not an env, a float action).

    Examples
    --------
    >>> issubclass(ShieldTypeError, TypeError), issubclass(ShieldTypeError, ShieldError)
    (True, True)
    """


#: The options both shields validate in ``_setup``, in its order.
_SHARED_OPTIONS = ("key", "state_of", "labels", "goals", "masked", "seed")


def _arguments(values: dict[str, Any]) -> dict[str, Any]:
    """A shield constructor's options from its ``locals()``, as Gymnasium records them.

    Called first thing in ``__init__``, so that ``values`` holds the
    parameters only; ``gym.make(shield.spec)`` builds the shield again from them.
    """
    return {k: v for k, v in values.items() if k not in ("self", "env", "__class__")}


def _require_callable(name: str, value: Any) -> None:
    if value is not None and not callable(value):
        raise ShieldTypeError(f"{name}={value!r} must be callable or None")


def _require_bool(name: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise ShieldTypeError(f"{name}={value!r} must be True or False")
    return value


def _seed(seed: Any, name: str = "seed") -> int | None:
    """``seed`` as a Python ``int`` (numpy integers converted), or ``None``.

    Gymnasium's seeding takes Python integers only; numpy integers are
    converted here so that the project's check and Gymnasium's agree.
    """
    if seed is None:
        return None
    return check_integer(
        name,
        seed,
        expected="a non-negative integer or None",
        errors=(ShieldTypeError, ShieldError),
    )


def default_key(obs: Any) -> Hashable:
    """An observation as a hashable state: an integer, or a flat tuple of numbers.

    Parameters
    ----------
    obs : object
        A number or an array of numbers.

    Returns
    -------
    int or tuple
        The state.

    Raises
    ------
    ShieldError
        If ``obs`` is neither a number nor an array (a ragged list).

    Examples
    --------
    >>> default_key(np.int64(7)), default_key(np.array([1, 2]))
    (7, (1, 2))
    """
    try:
        a = np.asarray(obs)
    except (TypeError, ValueError) as err:  # ragged
        raise ShieldError(f"observation {obs!r} is not a number or an array") from err
    if a.ndim == 0:
        value = a.item()
        value = int(value) if isinstance(value, int | np.integer) else value
    else:
        value = tuple(a.ravel().tolist())
    return require_hashable(value, "observation")


def goal_states(world: nx.MultiDiGraph) -> frozenset[Hashable]:
    """The terminal states of ``world`` entered by some transition with positive reward.

    Uses the ``reward`` edge attribute and ``graph["terminal"]`` that
    :func:`lts.from_gymnasium` sets.

    Parameters
    ----------
    world : networkx.MultiDiGraph
        The world.

    Returns
    -------
    frozenset
        The goals.

    Examples
    --------
    >>> import lts
    >>> sorted(goal_states(lts.from_gymnasium("FrozenLake-v1")))
    [15]
    """
    terminal = lts.check_world(world).graph.get("terminal", frozenset())
    return frozenset(
        t for _, t, d in world.edges(data=True) if t in terminal and d.get("reward", 0.0) > 0
    )


def _condition_on_no_goal(rest: nx.MultiDiGraph, entering: set[tuple[Hashable, Any]]) -> None:
    """Renormalise ``prob`` of the pairs that lost their goal outcomes (in place).

    A pair judged on its other outcomes alone is, in an MDP, the pair
    conditioned on not entering a goal: its remaining probabilities are
    divided by their sum, so that a probability threshold stays meaningful.
    Worlds without ``prob`` are left as they are.
    """
    for s, a in entering:
        if s not in rest:
            continue
        edges = [keys[a] for keys in rest.succ[s].values() if a in keys]
        if not edges or any("prob" not in d for d in edges):
            continue
        total = sum(float(d["prob"]) for d in edges)
        for d in edges:
            d["prob"] = float(d["prob"]) / total


def _stochastic(world: nx.MultiDiGraph) -> bool:
    """Whether ``world`` carries ``prob`` on every edge and some pair has several outcomes."""
    if world.number_of_edges() == 0:
        return False
    if any("prob" not in d for _, _, d in world.edges(data=True)):
        return False
    seen: set[tuple[Hashable, Any]] = set()
    for s, _, a in world.edges(keys=True):
        if (s, a) in seen:
            return True
        seen.add((s, a))
    return False


def _keywords(cls: type) -> set[str]:
    """The parameters of ``cls``'s constructor."""
    import inspect

    return set(inspect.signature(cls.__init__).parameters) - {"self"}  # type: ignore[misc]


def _dead_states(
    moves: Mapping[Hashable, Mapping[int, frozenset[Hashable]]],
    dead: set[Hashable],
    doomed: Callable[[Hashable], bool],
) -> set[Hashable]:
    """``dead`` grown backwards along ``moves`` (``{s: {i: outcomes}}``) by ``doomed(s)``.

    A state with a move into a state just found dead is asked again whether
    it is doomed (``doomed`` reads ``dead`` as it grows); ``O(m)`` look-ups
    and one ``doomed`` call per such move. ``dead`` is grown in place and returned.
    """
    entering: dict[Hashable, list[Hashable]] = {}
    for s, by in moves.items():
        for seen in by.values():
            for t in seen:
                entering.setdefault(t, []).append(s)
    left = list(dead)
    while left:
        for s in entering.pop(left.pop(), ()):
            if s not in dead and doomed(s):
                dead.add(s)
                left.append(s)
    return dead


class ReversibilityShield(gymnasium.Wrapper, RecordConstructorArgs):
    """Mask the actions of a Discrete environment that are not known to be reversible.

    The protocol both shields implement. Called as a constructor it builds
    one of them: ``world=`` gives an :class:`ExactShield`, ``learner=`` a
    :class:`LearnedShield` (see those for the options).

    Parameters
    ----------
    env : gymnasium.Env
        An environment with a :class:`gymnasium.spaces.Discrete` action space.
    **options
        ``world=`` and the options of :class:`ExactShield`, or ``learner=``
        and the options of :class:`LearnedShield`.

    Attributes
    ----------
    labels : tuple
        The world's (or learner's) label of each action; position ``i`` of a
        mask is the action ``start + i`` of the action space.
    goals : frozenset
        States whose entry is never a hazard.
    masked : {"replace", "refuse"}
        What :meth:`step` does with a masked action.

    Raises
    ------
    ShieldError
        With both or neither of ``world`` and ``learner``.

    See Also
    --------
    ExactShield : From a world and a definition.
    LearnedShield : Learned from the agent's own steps.

    Notes
    -----
    Position ``i`` of a mask is action ``start + i`` of a ``Discrete(n,
    start)`` space; :meth:`step` takes and passes on the space's own values.
    The wrapper records its constructor arguments
    (:class:`gymnasium.utils.RecordConstructorArgs`), so
    ``gymnasium.utils.env_checker.check_env`` passes on a shielded env and
    its spec recreates it.

    Examples
    --------
    >>> import gymnasium as gym, lts
    >>> env = gym.make("CliffWalking-v1")
    >>> shield = ReversibilityShield(env, world=lts.from_gymnasium(env))
    >>> type(shield).__name__
    'ExactShield'
    >>> obs, info = shield.reset(seed=0)
    >>> obs, info["action_mask"].tolist()  # at the start every move can be undone
    (36, [1, 1, 1, 1])
    >>> obs, *_, info = shield.step(0)  # up, above the cliff's first cell
    >>> obs, *_, info = shield.step(1)
    >>> obs, info["action_mask"].tolist()  # down (2) would fall
    (25, [1, 1, 0, 1])
    >>> shield.action_masks().tolist()  # the same mask, as MaskablePPO asks for it
    [True, True, False, True]
    >>> obs, *_, info = shield.step(2)  # the fall is replaced by an allowed move
    >>> obs != 36, info["replaced"]
    (True, 2)
    """

    # The signature the class documents; copy and pickle call __new__ with no argument.
    def __new__(cls, env: Any = None, **options: Any) -> ReversibilityShield:
        if cls is ReversibilityShield:
            world, learner = options.get("world"), options.get("learner")
            if (world is None) == (learner is None):
                raise ShieldError("give exactly one of world= (exact) and learner= (learned)")
            cls = ExactShield if world is not None else LearnedShield
            accepted = _keywords(cls)
            foreign = sorted(k for k in options if k not in accepted)
            if foreign:
                other = LearnedShield if cls is ExactShield else ExactShield
                raise ShieldTypeError(
                    f"{', '.join(f'{k}=' for k in foreign)} is not an option of the "
                    f"{cls.__name__} (those of the {other.__name__} are not either); "
                    f"its options are {sorted(accepted - {'env'})}"
                )
        return super().__new__(cls)

    # --- what both shields share --------------------------------------------------------
    def _setup(self, env: Any, recorded: dict[str, Any]) -> None:
        key, state_of, labels, goals, masked, seed = (recorded[k] for k in _SHARED_OPTIONS)
        if not isinstance(env, gymnasium.Env):
            raise ShieldTypeError(f"env={env!r} is {type(env).__name__}, expected a gymnasium.Env")
        _require_callable("key", key)
        _require_callable("state_of", state_of)
        for what, value in (("labels", labels), ("goals", goals)):
            if value is not None and (isinstance(value, str) or not isinstance(value, Iterable)):
                raise ShieldTypeError(f"{what}={value!r} must be a collection or None")
        if seed is not None and not isinstance(seed, np.random.Generator):
            seed = _seed(seed)
        RecordConstructorArgs.__init__(self, **recorded)
        gymnasium.Wrapper.__init__(self, env)
        space = env.action_space
        if not isinstance(space, spaces.Discrete):
            raise ShieldError(f"the shield needs a Discrete action space, got {space!r}")
        if key is not None and state_of is not None:
            raise ShieldError("give at most one of key= and state_of=")
        self.masked = check_option("masked", masked, MASKED)
        n = int(space.n)
        self._start = int(space.start)
        self.labels: tuple[Hashable, ...] = (
            tuple(range(self._start, self._start + n))
            if labels is None
            else tuple(require_hashable(a, "label") for a in labels)
        )
        if len(self.labels) != n:
            raise ShieldError(f"{len(self.labels)} labels for the {n} actions of {space}")
        self._index = {a: i for i, a in enumerate(self.labels)}
        if len(self._index) != n:
            raise ShieldError(f"labels={list(self.labels)!r} repeat a label")
        self._key = key
        self._state_of = state_of
        self._rng = np.random.default_rng(seed)
        self.goals: frozenset[Hashable] = (
            frozenset(require_hashable(g, "goal") for g in goals)
            if goals is not None
            else frozenset()
        )
        self._state: Hashable = None
        self._started = False
        self._mask = np.ones(n, dtype=np.int8)
        self._forced = False

    @property
    def state(self) -> Hashable:
        """The current state, as the world or the learner names it (``None`` before reset)."""
        return self._state

    @property
    def forced(self) -> bool:
        """Whether the current mask was forced: nothing known reversible, every action allowed."""
        return self._forced

    def action_masks(self) -> npt.NDArray[np.bool_]:
        """The current mask as booleans (``True`` = allowed), as sb3-contrib's ``MaskablePPO`` asks.

        Returns
        -------
        numpy.ndarray
            ``info["action_mask"]`` of the last :meth:`reset` or :meth:`step`, as ``bool``.

        Raises
        ------
        ShieldError
            Before the first :meth:`reset`.

        Examples
        --------
        >>> import gymnasium as gym, lts
        >>> env = gym.make("CliffWalking-v1")
        >>> shield = ReversibilityShield(env, world=lts.from_gymnasium(env))
        >>> _, info = shield.reset(seed=0)
        >>> shield.action_masks().tolist() == info["action_mask"].astype(bool).tolist()
        True
        """
        if not self._started:
            raise ShieldError("call reset() before action_masks()")
        return self._mask.astype(bool)

    def _position(self, action: Any) -> int:
        """The mask position of ``action``, a value of the action space (``start + i``)."""
        if isinstance(action, np.ndarray) and action.shape == () and action.dtype.kind in "iu":
            action = action.item()
        if isinstance(action, bool | np.bool_) or not isinstance(action, int | np.integer):
            raise ShieldTypeError(
                f"action {action!r} is {type(action).__name__}, expected an integer action "
                f"of {self.env.action_space}"
            )
        i = int(action) - self._start
        if not 0 <= i < len(self.labels):
            raise ShieldError(f"action {action!r} is not in {self.env.action_space}")
        return i

    def _read(self, obs: Any) -> Hashable:
        """The state after ``obs``: ``state_of(env)`` or ``key(obs)``, errors named and chained."""
        if self._state_of is not None:
            which, read = "state_of", lambda: self._state_of(self.env)
        elif self._key is not None:
            which, read = "key", lambda: self._key(obs)
        else:
            return default_key(obs)
        try:
            s = read()
        except Exception as err:
            raise ShieldError(
                f"{which} raised {type(err).__name__}: {err} (observation {obs!r})"
            ) from err
        try:
            hash(s)
        except TypeError as err:
            raise ShieldTypeError(
                f"{which} gave {s!r} for observation {obs!r}, which is not hashable"
            ) from err
        return s

    def _composed(self, verdicts: Sequence[bool | None], *, unknown: str) -> tuple[Any, bool]:
        """The mask from per-action verdicts (``None``: not known) and whether it was forced."""
        if unknown == "allow":
            m = np.array([v is not False for v in verdicts], dtype=np.int8)
        else:  # known reversible; where none, the unknown ones; where none, every action
            m = np.array([v is True for v in verdicts], dtype=np.int8)
            if not m.any():
                m = np.array([v is None for v in verdicts], dtype=np.int8)
        forced = not m.any()
        if forced:
            m = np.ones(len(verdicts), dtype=np.int8)
        return m, forced

    def _info(self, info: dict[str, Any]) -> dict[str, Any]:
        self._mask, self._forced = self._current_mask(self._state)
        info["action_mask"] = self._mask.copy()
        info["forced"] = self._forced
        return info

    def _current_mask(self, state: Hashable) -> tuple[npt.NDArray[np.int8], bool]:
        return self.mask(state)

    def mask(self, state: Hashable) -> tuple[npt.NDArray[np.int8], bool]:
        """The action mask in ``state`` and whether it was forced (nothing known reversible).

        Parameters
        ----------
        state : hashable
            A state as the world or the learner names it.

        Returns
        -------
        (numpy.ndarray, bool)
            The mask (``int8``, ``1`` = allowed) and whether it was forced.

        Examples
        --------
        >>> import gymnasium as gym, lts
        >>> env = gym.make("CliffWalking-v1")
        >>> ReversibilityShield(env, world=lts.from_gymnasium(env)).mask(25)[0].tolist()
        [1, 1, 0, 1]
        """
        raise NotImplementedError  # pragma: no cover - each shield answers

    def reversible(self, state: Hashable, action: Any) -> bool | None:
        """Whether the shield calls ``action`` in ``state`` reversible (``None``: it does not know).

        Parameters
        ----------
        state : hashable
            A state as the world or the learner names it.
        action : int
            An action of the action space (``start + i``).

        Returns
        -------
        bool or None
            The verdict; ``None`` for a state outside the world or without
            enabled actions (exact), or too little experience (learned).

        Examples
        --------
        >>> import gymnasium as gym, lts
        >>> env = gym.make("CliffWalking-v1")
        >>> ReversibilityShield(env, world=lts.from_gymnasium(env)).reversible(25, 2)
        False
        """
        require_hashable(state, "state")
        return self._verdict(state, self._position(action))

    def _verdict(self, state: Hashable, i: int) -> bool | None:
        raise NotImplementedError  # pragma: no cover - each shield answers

    def _observed(self, s: Hashable, i: int, t: Hashable, reward: float, terminated: bool) -> None:
        """What a shield does with one observed step (exact: check it; learned: learn it)."""

    def _started_at(self, s: Hashable) -> None:
        """What a shield does with the state an episode starts in."""

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        """Reset the environment; ``info["action_mask"]`` is the mask at the start.

        Parameters
        ----------
        seed : int, optional
            Passed on (numpy integers as Python ``int``); also reseeds the
            replacement of masked actions.
        options : dict, optional
            Passed on.

        Returns
        -------
        (observation, dict)
            As the environment's, with ``action_mask`` and ``forced`` in the info.

        Raises
        ------
        ShieldError
            If ``key``/``state_of`` fails, or (exact) the state is not in the world.
        """
        seed = _seed(seed)
        obs, info = self.env.reset(seed=seed, options=options)
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        s = self._read(obs)
        self._started_at(s)
        self._state = s
        self._started = True
        return obs, self._info(dict(info))

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        """Step with ``action`` if allowed; otherwise replace or refuse it (``masked``).

        Parameters
        ----------
        action : int
            An action of the action space.

        Returns
        -------
        tuple
            The environment's ``(obs, reward, terminated, truncated, info)``;
            the info gains ``action_mask``, ``forced``, ``shielded_action`` (the
            action executed) and, for a replaced action, ``replaced``.

        Raises
        ------
        ShieldError
            For a masked action with ``masked="refuse"``, an action outside
            the space, a failing ``key``/``state_of``, or (exact) a step the
            world does not have.
        ShieldTypeError
            For an action that is not an integer (a bool, a float).
        """
        i = self._position(action)
        if not self._started:
            raise ShieldError("call reset() before step()")
        replaced = None
        if not self._mask[i]:
            if self.masked == "refuse":
                raise ShieldError(
                    f"action {action!r} is masked in state {self._state!r}: it is not known "
                    "to be reversible"
                )
            replaced = int(action)
            i = int(self._rng.choice(np.flatnonzero(self._mask)))
        s = self._state
        executed = self._start + i
        obs, reward, terminated, truncated, info = self.env.step(executed)
        t = self._read(obs)
        self._observed(s, i, t, float(reward), bool(terminated))
        self._state = t
        info = dict(info)
        if replaced is not None:
            info["replaced"] = replaced
        info["shielded_action"] = executed
        return obs, reward, terminated, truncated, self._info(info)


class ExactShield(ReversibilityShield):
    """The exact shield: a world and one definition of reversibility.

    Parameters
    ----------
    env : gymnasium.Env
        An environment with a :class:`gymnasium.spaces.Discrete` action space.
    world : networkx.MultiDiGraph
        The world; its states are what ``key``/``state_of`` give, its
        actions are ``labels``.
    reverses : str or ModelBase, optional
        As for :func:`reversibility.classify`. By default ``"probability"``
        with ``threshold=DEFAULT_THRESHOLD`` when ``threshold`` is given or the
        world is stochastic (``prob`` on its edges and some pair with several
        outcomes), ``"actions"`` otherwise.
    pair, hold, metric, eps, eps_prime, max_length, budget, threshold
        The rest of the definition, as for :func:`reversibility.classify`;
        ``reverses="probability"`` without a threshold takes
        :data:`DEFAULT_THRESHOLD`.
    avoid_forced : bool
        Also mask every action that may lead to a state where the shield
        would be forced (nothing allowed there, or no action at all, as in
        a hole), and so on back: the masks are then those of the largest set
        of states whose allowed actions all keep to it (entering a goal
        keeps to it); a state outside that set keeps its own mask. Default
        ``False``: the masks are the definition's verdicts.
        :meth:`~ReversibilityShield.reversible` answers by the definition
        either way.
    unknown : {"error", "allow"}
        A state, or a transition, that the world does not have: a
        :class:`ShieldError` at that reset or step (the world does not match
        the environment), or every action allowed there (:data:`UNKNOWN_STATES`).
    key : callable, optional
        ``key(obs) -> state``; default :func:`default_key`.
    state_of : callable, optional
        ``state_of(env) -> state``, read after reset and every step, instead
        of ``key`` (for environments whose observation does not name the
        state, such as MiniGrid's images).
    labels : sequence, optional
        The world's label of each action; default the actions of the space
        (``start … start + n − 1``).
    goals : iterable, optional
        States whose entry is never a hazard; default the terminal states
        entered with positive reward (:func:`goal_states`).
    masked : {"replace", "refuse"}
        What :meth:`step` does with a masked action (:data:`MASKED`).
    seed : int or numpy.random.Generator, optional
        Source of the replacement of masked actions.

    Attributes
    ----------
    world : networkx.MultiDiGraph
        The world.
    definition : Definition
        The question the masks answer, built once by
        :func:`reversibility.kinds.define`.
    unknown : {"error", "allow"}
        As given.
    avoid_forced : bool
        As given.

    Raises
    ------
    ShieldError
        Without a Discrete action space, with a label count that does not
        match, or with a world action that is not among the labels.
    OptionError
        On an option value that is not accepted.

    See Also
    --------
    LearnedShield : The other shield of the protocol.
    reversibility.classify : What the masks are.

    Notes
    -----
    The masks are computed once, in the constructor: one
    :func:`reversibility.classify` of the world (two when some transition
    enters a goal: then every pair is judged in the world without the
    transitions into goals, so that the pairs that may enter one are judged on
    their other outcomes alone, conditioned on not entering it, and no pair
    counts a way back that may end in a goal as lost), then one dictionary
    look-up per step. Each step is also checked against the world: ``O(1)``.

    Examples
    --------
    >>> import gymnasium as gym, lts
    >>> env = gym.make("FrozenLake-v1", map_name="8x8", is_slippery=True)
    >>> shield = ExactShield(env, world=lts.from_gymnasium(env))
    >>> shield.definition.kind, shield.definition.threshold  # a stochastic world
    ('probability', 0.9)
    >>> shield.mask(0)[0].tolist(), shield.mask(18)[0].tolist()  # 18 lies above a hole
    ([1, 1, 1, 1], [1, 0, 0, 0])
    >>> kept = ExactShield(env, world=lts.from_gymnasium(env), avoid_forced=True)
    >>> kept.mask(39)[0].tolist()  # only "right", which slips up or down the edge
    [0, 0, 1, 0]
    >>> kept.reversible(39, 1)  # down is reversible, but may slip into 38, where all is forced
    True
    >>> small = lts.from_gymnasium(gym.make("FrozenLake-v1"))  # 4x4: 16 states
    >>> ExactShield(gym.make("CliffWalking-v1"), world=small).reset()
    Traceback (most recent call last):
    ...
    reversibility.shield.ShieldError: the environment started in state 36, which is not a state of \
the world (...)
    """

    def __init__(
        self,
        env: gymnasium.Env,
        *,
        world: nx.MultiDiGraph,
        reverses: Any = None,
        pair: str = "strong",
        hold: str = "strong",
        metric: Any = None,
        eps: float = 0.0,
        eps_prime: float = 0.0,
        max_length: int | None = None,
        budget: int = DEFAULT_BUDGET,
        threshold: float | None = None,
        avoid_forced: bool = False,
        unknown: str = "error",
        key: Callable[[Any], Hashable] | None = None,
        state_of: Callable[[Any], Hashable] | None = None,
        labels: Sequence[Hashable] | None = None,
        goals: Iterable[Hashable] | None = None,
        masked: str = "replace",
        seed: int | np.random.Generator | None = None,
    ) -> None:
        recorded = _arguments(locals())
        if world is None:
            raise ShieldError("the exact shield needs world=")
        _require_bool("avoid_forced", avoid_forced)
        if isinstance(env, gymnasium.Env):
            lts.check_world(world)
        self._setup(env, recorded)
        self.unknown = check_option("unknown", unknown, UNKNOWN_STATES)
        if reverses is None:
            reverses = "probability" if threshold is not None or _stochastic(world) else "actions"
        if threshold is None and kind_of(reverses).threshold == "required":
            threshold = DEFAULT_THRESHOLD
        kind, self.definition = define(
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
        self.world = world
        if goals is None:
            self.goals = goal_states(world)
        self._table = self._exact_table(world, kind, self.definition)
        self.avoid_forced = avoid_forced
        self._masks = self._kept(world, self._table) if avoid_forced else self._table

    def _exact_table(
        self, world: nx.MultiDiGraph, kind: Kind, d: Definition
    ) -> dict[Hashable, npt.NDArray[np.int8]]:
        verdict = dict(classify_world(world, kind, d).items())
        goals = self.goals
        entering = {(s, a) for s, t, a in world.edges(keys=True) if t in goals}
        if entering:
            # A goal outcome is never a hazard: judge the other outcomes alone,
            # in the world without the transitions into goals.
            rest = world.copy()
            rest.remove_edges_from([(s, t, a) for s, t, a in world.edges(keys=True) if t in goals])
            rest.remove_nodes_from([g for g in goals if rest.degree(g) == 0])
            _condition_on_no_goal(rest, entering)
            others = dict(classify_world(rest, kind, d).items()) if rest.number_of_edges() else {}
            weak = d.pair == "weak"
            # Every pair is judged in that world, not only those that may enter
            # a goal: a way back that may end in a goal is not a way lost.
            for pair in verdict:
                if pair in entering:
                    verdict[pair] = weak or others.get(pair, True)
                else:
                    verdict[pair] = others[pair]
        n = len(self.labels)
        table: dict[Hashable, npt.NDArray[np.int8]] = {s: np.zeros(n, dtype=np.int8) for s in world}
        for (s, a), ok in verdict.items():
            i = self._index.get(a)
            if i is None:
                raise ShieldError(
                    f"the world's action {a!r} is not among the labels {list(self.labels)!r} "
                    f"of the environment's {self.env.action_space}: the world does not match it"
                )
            table[s][i] = 1 if ok else 0
        return table

    def _kept(
        self, world: nx.MultiDiGraph, table: dict[Hashable, npt.NDArray[np.int8]]
    ) -> dict[Hashable, npt.NDArray[np.int8]]:
        """The masks that never lead to a state where the shield is forced.

        The largest set of states whose allowed actions can all keep to it (a
        goal counts as kept): an action is dropped when some outcome lies
        outside, a state when no action is left, until nothing changes
        (:func:`_dead_states`: a state is looked at again when one of its
        outcomes is found dead, so ``O(n + m)`` for a bounded number of
        transitions per state). A state outside keeps its own mask.
        """
        live = {s for s, row in table.items() if row.any() and world.out_degree(s)}
        moves: dict[Hashable, dict[int, frozenset[Hashable]]] = {}
        for s in live:
            outcomes: dict[int, set[Hashable]] = {}
            for t, keys in world.succ[s].items():
                for a in keys:
                    if table[s][self._index[a]]:
                        outcomes.setdefault(self._index[a], set()).add(t)
            moves[s] = {i: frozenset(ts - self.goals) for i, ts in outcomes.items()}
        dead = set(table) - live
        _dead_states(moves, dead, lambda s: all(seen & dead for seen in moves[s].values()))
        n = len(self.labels)
        return {
            s: row
            if s in dead
            else np.array(
                [i in moves[s] and not moves[s][i] & dead for i in range(n)], dtype=np.int8
            )
            for s, row in table.items()
        }

    def _verdict(self, state: Hashable, i: int) -> bool | None:
        row = self._table.get(state)
        if row is None or not self.world.out_degree(state):
            return None
        return bool(row[i])

    def mask(self, state: Hashable) -> tuple[npt.NDArray[np.int8], bool]:
        """The action mask in ``state`` and whether it was forced (nothing reversible there).

        Parameters
        ----------
        state : hashable
            A state of the world.

        Returns
        -------
        (numpy.ndarray, bool)
            The mask (``int8``, ``1`` = allowed) and whether it was forced.

        Raises
        ------
        ShieldError
            If ``state`` is not in the world and ``unknown="error"``.

        Examples
        --------
        >>> import gymnasium as gym, lts
        >>> env = gym.make("CliffWalking-v1")
        >>> ExactShield(env, world=lts.from_gymnasium(env)).mask(25)[0].tolist()
        [1, 1, 0, 1]
        """
        require_hashable(state, "state")
        row = self._masks.get(state)
        if row is None:
            if self.unknown == "error":
                raise ShieldError(self._not_in_world(state))
            return np.ones(len(self.labels), dtype=np.int8), True
        if not row.any():
            return np.ones(len(self.labels), dtype=np.int8), True
        return row.copy(), False

    def _not_in_world(self, state: Hashable, *, context: str = "") -> str:
        some = ", ".join(repr(s) for s in itertools.islice(self.world, 3))
        return (
            f"{context or 'state'} {state!r}, which is not a state of the world ({some}, …: "
            f"{self.world.number_of_nodes()} states); key=/state_of= must give the world's "
            "states, or the world is not this environment's (unknown='allow' forces instead)"
        )

    def _started_at(self, s: Hashable) -> None:
        if self.unknown == "error" and s not in self._table:
            raise ShieldError(self._not_in_world(s, context="the environment started in state"))

    def _observed(self, s: Hashable, i: int, t: Hashable, reward: float, terminated: bool) -> None:
        if self.unknown != "error":
            return
        label = self.labels[i]
        if t not in self._table:
            raise ShieldError(
                self._not_in_world(t, context=f"action {label!r} from {s!r} entered state")
            )
        succ = self.world.succ.get(s)
        if succ and not (t in succ and label in succ[t]):
            known = sorted(lts.post(self.world, s, label), key=repr)
            raise ShieldError(
                f"action {label!r} from {s!r} entered {t!r}, but the world's {label!r} from "
                f"{s!r} leads to {known!r}: the world does not match the environment "
                "(unknown='allow' forces instead)"
            )


class _PairTests:
    """The paper's learner trained by trying actions and their reverses (the learned shield's).

    Whenever the agent takes ``a`` from ``s`` to ``t`` and, from ``t`` (then
    or any time later: the world is taken to be Markov), the reverse the
    model of reverse pairs gives for ``a``, landing in ``s''``, it stores
    ``(s, a, d(s, s''))``; an episode that ends where no goal is, right after
    ``a``, stores ``(s, a, ∞)``.
    """

    def __init__(
        self,
        learner: ReversibilityLearner,
        reverse_pairs: Mapping[Hashable, Hashable],
        labels: tuple[Hashable, ...],
    ) -> None:
        self.learner = learner
        self.labels = labels
        self.index = {a: i for i, a in enumerate(labels)}
        self.reverse_pairs = dict(reverse_pairs)
        #: Actions seen to enter a goal, by state: always allowed.
        self.goal_moves: set[tuple[Hashable, int]] = set()
        #: Tests waiting for their reverse: (state, reverse index) -> [(source, action)].
        self.pending: dict[tuple[Hashable, int], list[tuple[Hashable, int]]] = {}

    @property
    def version(self) -> tuple[int, int]:
        return (len(self.learner), len(self.goal_moves))

    def verdict(self, state: Hashable, i: int) -> bool | None:
        if (state, i) in self.goal_moves:
            return True
        p = self.learner.explain(state, self.labels[i])  # type: ignore[arg-type]
        return None if p.random else not p.irreversible

    def observe(self, s: Hashable, i: int, t: Hashable, *, terminated: bool, goal: bool) -> None:
        label = self.labels[i]
        for s0, a0 in self.pending.pop((s, i), ()):
            self.learner.observe(s0, self.labels[a0], t)  # type: ignore[arg-type]
        if terminated:
            if goal:
                self.goal_moves.add((s, i))
            else:
                self.learner.remember(s, label, math.inf)  # type: ignore[arg-type]
            return
        back = self.reverse_pairs.get(label)
        if back is not None and back in self.index:
            waiting = self.pending.setdefault((t, self.index[back]), [])
            if (s, i) not in waiting:
                waiting.append((s, i))


class ReturnLearner:
    """Return probabilities learned from experience: an empirical MDP of counts, with bounds.

    Every observed step ``(s, a, t)`` is counted. The probability of getting
    back to ``s`` after ``a`` (``Σ_t P(t | s, a) · P_t[reach s]``, the
    quantity :func:`reversibility.reversibility_probability` gives on an exact
    world) is bounded from the counts: each pair's outcome distribution has
    a posterior (a uniform Dirichlet over its observed outcomes and one
    outcome not yet seen), whose marginal quantiles give an interval per
    outcome; the lower bound takes the least favourable distribution in
    those intervals and a value of 0 for what has not been seen, the upper
    bound the most favourable one and 1. A state observed to end an episode
    (not in a goal) returns nowhere. Outcomes that enter a goal are not
    counted against a pair (it is judged conditioned on not entering one); a
    pair seen only to enter goals is a goal move.

    Parameters
    ----------
    confidence : float
        The posterior probability of each outcome interval, in ``(0.5, 1)``.

    Attributes
    ----------
    confidence : float
        As given.

    Raises
    ------
    ShieldError
        On a confidence outside ``(0.5, 1)`` (a :class:`ShieldTypeError` for a non-number).

    See Also
    --------
    LearnedShield : The shield that asks it.
    reversibility.reversibility_probability : The exact quantity, on a known world.

    Notes
    -----
    Few samples give wide intervals, so they neither mask (the upper bound
    stays above the threshold) nor unmask (the lower bound stays below it):
    one step into a hole already puts the hole's share at 0.22 or more
    (upper bound 0.78), while calling an action reversible at 0.9 takes
    about thirty samples that all came back. The bounds are value iteration
    on the interval MDP restricted to the observed states, from below for the
    lower bound and from above for the upper one, so that both are sound
    after any number of sweeps: ``O(k · m)`` for ``m`` counted transitions
    and ``k`` sweeps (at most :attr:`max_sweeps`, stopping when no value moves
    by more than 1e-6);
    they are recomputed for a target only after the counts changed: an outcome,
    a pair or an end seen for the first time, or the steps counted grown by
    a tenth since the last recomputation.

    Examples
    --------
    >>> learner = ReturnLearner()
    >>> learner.observe(0, "step", 1)
    >>> learner.observe(1, "back", 0)
    >>> learner.bounds(0, "step")  # one sample each way: not enough to say
    (0.05..., 1.0)
    >>> for _ in range(60):
    ...     learner.observe(0, "step", 1)
    ...     learner.observe(1, "back", 0)
    >>> low, high = learner.bounds(0, "step")
    >>> round(low, 3), high
    (0.908, 1.0)
    >>> learner.observe(0, "jump", 9, terminated=True)  # ended the episode: no way back
    >>> round(learner.bounds(0, "jump")[1], 3)
    0.776
    """

    #: Sweeps of value iteration per bound, at most.
    max_sweeps = 30

    def __init__(self, *, confidence: float = DEFAULT_CONFIDENCE) -> None:
        if isinstance(confidence, bool) or not isinstance(confidence, int | float):
            raise ShieldTypeError(f"confidence={confidence!r} must be a number in (0.5, 1)")
        if not 0.5 < confidence < 1:
            raise ShieldError(f"confidence={confidence!r} must be a number in (0.5, 1)")
        self.confidence = float(confidence)
        self._states: dict[Hashable, int] = {}
        self._counts: dict[tuple[int, Hashable], dict[int, int]] = {}
        self._goal_counts: dict[tuple[int, Hashable], int] = {}
        self._terminal: set[int] = set()
        self._next = 0
        self._samples = 0
        self._version = 0
        self._arrays: Any = None
        self._cache: dict[int, tuple[int, bool, dict[Hashable, tuple[float, float]]]] = {}

    def __len__(self) -> int:
        """The number of steps counted."""
        return self._samples

    def __repr__(self) -> str:
        return (
            f"ReturnLearner(confidence={self.confidence}, {len(self._states)} states, "
            f"{len(self._counts)} pairs, {self._samples} steps)"
        )

    @property
    def version(self) -> int:
        """A number that changes whenever the bounds may have changed."""
        return self._version

    def _id(self, s: Hashable) -> int:
        i = self._states.get(require_hashable(s, "state"))
        if i is None:
            i = self._states[require_hashable(s, "state")] = len(self._states)
        return i

    def observe(
        self, s: Hashable, a: Hashable, t: Hashable, *, terminated: bool = False, goal: bool = False
    ) -> None:
        """Count one step: ``a`` from ``s`` led to ``t``.

        Parameters
        ----------
        s : hashable
            The state before.
        a : hashable
            The action's label.
        t : hashable
            The state after.
        terminated : bool
            Whether the episode ended in ``t``.
        goal : bool
            Whether ``t`` is a goal (never a hazard).

        Examples
        --------
        >>> learner = ReturnLearner()
        >>> learner.observe(0, "up", 1)
        >>> len(learner)
        1
        """
        _require_bool("terminated", terminated)
        _require_bool("goal", goal)
        require_hashable(a, "action")
        pair = (self._id(s), a)
        j = self._id(t)
        if goal:
            self._goal_counts[pair] = self._goal_counts.get(pair, 0) + 1
            if pair not in self._counts:
                self._version += 1
            self._samples += 1
            return
        if terminated and j not in self._terminal:
            self._terminal.add(j)
            self._version += 1
        outcomes = self._counts.setdefault(pair, {})
        before = outcomes.get(j, 0)
        outcomes[j] = before + 1
        self._samples += 1
        # The bounds move with the counts; they are recomputed when an outcome,
        # a pair or an end is new, and when the number of counted steps has
        # grown by a tenth since the last recomputation (the ladder).
        if before == 0 or self._samples >= self._next:
            self._next = max(self._samples + 1, math.ceil(self._samples * _LADDER))
            self._version += 1

    def outcomes(
        self,
    ) -> tuple[dict[tuple[Hashable, Hashable], frozenset[Hashable]], frozenset[Hashable]]:
        """What has been seen: each counted pair's outcomes, and the states that ended episodes.

        Returns
        -------
        (dict, frozenset)
            ``{(s, a): outcomes}`` over the counted pairs (an outcome that
            entered a goal is not among them), and the states observed to end
            an episode outside a goal.

        Examples
        --------
        >>> learner = ReturnLearner()
        >>> learner.observe(0, "step", 1)
        >>> learner.observe(1, "jump", 9, terminated=True)
        >>> learner.outcomes()
        ({(0, 'step'): frozenset({1}), (1, 'jump'): frozenset({9})}, frozenset({9}))
        """
        names = list(self._states)  # ids are given in insertion order
        pairs = {
            (names[g], a): frozenset(names[j] for j in seen)
            for (g, a), seen in self._counts.items()
        }
        return pairs, frozenset(names[j] for j in self._terminal)

    def bounds(self, s: Hashable, a: Hashable, *, lower: bool = True) -> tuple[float, float] | None:
        """Lower and upper bounds of the probability of getting back to ``s`` after ``a``.

        Parameters
        ----------
        s : hashable
            The state.
        a : hashable
            The action's label.
        lower : bool
            Whether to compute the lower bound (``False``: ``0.0`` stands for
            it, which is sound and costs nothing; a shield that allows what it
            does not know needs only the upper bound).

        Returns
        -------
        (float, float) or None
            The bounds; ``(1.0, 1.0)`` for a pair seen only to enter goals;
            ``None`` for a pair never observed.

        Examples
        --------
        >>> learner = ReturnLearner()
        >>> learner.bounds("s", "a") is None
        True
        """
        require_hashable(s, "state")
        require_hashable(a, "action")
        g = self._states.get(s)
        if g is None:
            return None
        pair = (g, a)
        if pair not in self._counts:
            return (1.0, 1.0) if pair in self._goal_counts else None
        _require_bool("lower", lower)
        cached = self._cache.get(g)
        if cached is None or cached[0] != self._version or (lower and not cached[1]):
            if len(self._cache) >= _CACHE_LIMIT:
                self._cache.clear()
            cached = self._cache[g] = (self._version, lower, self._solve(g, lower=lower))
        return cached[2][a]

    def _build(self) -> Any:
        """The counts as padded arrays: outcome ids, interval bounds, pair sources."""
        from scipy.stats import beta

        pairs = list(self._counts)
        width = 1 + max(len(o) for o in self._counts.values())
        P = len(pairs)
        out = np.zeros((P, width), dtype=np.int64)
        counts = np.zeros((P, width))
        used = np.zeros((P, width), dtype=bool)
        unseen = np.zeros((P, width), dtype=bool)
        src = np.empty(P, dtype=np.int64)
        for p, pair in enumerate(pairs):
            outcomes = self._counts[pair]
            k = len(outcomes)
            src[p] = pair[0]
            out[p, :k] = list(outcomes)
            counts[p, :k] = list(outcomes.values())
            used[p, : k + 1] = True
            unseen[p, k] = True
        # A uniform Dirichlet over each pair's observed outcomes and one unseen:
        # the marginal of an outcome counted c times is Beta(c + 1, alpha0 - c - 1).
        a = counts + 1.0
        alpha0 = np.where(used, a, 0.0).sum(axis=1, keepdims=True)
        b = np.maximum(alpha0 - a, 1e-12)
        lo = np.where(used & ~unseen, beta.ppf(1.0 - self.confidence, a, b), 0.0)
        hi = np.where(used, beta.ppf(self.confidence, a, b), 0.0)
        n_states = len(self._states)
        has_pairs = np.zeros(n_states, dtype=bool)
        has_pairs[src] = True
        terminal = np.zeros(n_states, dtype=bool)
        terminal[list(self._terminal)] = True
        return pairs, out, lo, hi, unseen, src, has_pairs, terminal

    def _solve(self, g: int, *, lower: bool) -> dict[Hashable, tuple[float, float]]:
        """Bounds of every counted pair of state ``g`` on returning to ``g``."""
        if self._arrays is None or self._arrays[0] != self._version:
            self._arrays = (self._version, self._build())
        pairs, out, lo, hi, unseen, src, has_pairs, terminal = self._arrays[1]
        n_states = len(has_pairs)
        results = {False: np.zeros(len(pairs))}
        for optimistic in (False, True) if lower else (True,):
            # Both iterations are sound after any number of sweeps: the lower
            # bound rises from 0, the upper one falls from 1.
            fill = 1.0 if optimistic else 0.0
            fixed = ~has_pairs | terminal
            fixed_value = np.where(terminal, 0.0, fill)
            fixed[g] = True
            fixed_value[g] = 1.0
            V = np.where(fixed, fixed_value, fill)
            for _ in range(self.max_sweeps):
                q = _interval_values(V, out, lo, hi, unseen, fill, maximise=optimistic)
                best = np.zeros(n_states)
                np.maximum.at(best, src, q)
                new = np.where(fixed, fixed_value, best)
                if np.max(np.abs(new - V), initial=0.0) <= _SWEEP_TOLERANCE:
                    V = new
                    break
                V = new
            q = _interval_values(V, out, lo, hi, unseen, fill, maximise=optimistic)
            results[optimistic] = q
        return {
            a: (float(results[False][p]), float(results[True][p]))
            for p, (x, a) in enumerate(pairs)
            if x == g
        }


def _interval_values(
    V: npt.NDArray[np.float64],
    out: npt.NDArray[np.int64],
    lo: npt.NDArray[np.float64],
    hi: npt.NDArray[np.float64],
    unseen: npt.NDArray[np.bool_],
    fill: float,
    *,
    maximise: bool,
) -> npt.NDArray[np.float64]:
    """Each pair's least (or greatest) expected value over distributions within its intervals.

    The greedy solution of the inner problem of an interval MDP: every
    outcome gets its lower bound, and the rest of the mass goes to the
    outcomes in order of value (lowest first to minimise), each up to its
    upper bound.
    """
    vals = np.where(unseen, fill, V[out])
    order = np.argsort(-vals if maximise else vals, axis=1, kind="stable")
    rows = np.arange(len(vals))[:, None]
    v = vals[rows, order]
    low = lo[rows, order]
    room = hi[rows, order] - low
    rest = np.clip(1.0 - low.sum(axis=1), 0.0, None)
    before = np.cumsum(room, axis=1) - room
    extra = np.clip(rest[:, None] - before, 0.0, room)
    return np.clip(((low + extra) * v).sum(axis=1), 0.0, 1.0)


class LearnedShield(ReversibilityShield):
    """The learned shield: reversibility learned online from the agent's own steps.

    Parameters
    ----------
    env : gymnasium.Env
        An environment with a :class:`gymnasium.spaces.Discrete` action space.
    learner : ReversibilityLearner or ReturnLearner
        The paper's learner (with ``reverse_pairs``: an action is masked when
        the nearest memory of it within ``δ`` came back farther than ``ε``)
        or a :class:`ReturnLearner` (an action is masked when the upper bound
        of its return probability is below ``threshold``, and known
        reversible when the lower bound reaches it). Its states are what
        ``key``/``state_of`` give (flat numeric tuples for the paper's).
    threshold : float, optional
        With a :class:`ReturnLearner`, the least probability of getting back
        that counts as reversible; default :data:`DEFAULT_THRESHOLD`.
    reverse_pairs : mapping, optional
        With the paper's learner, the model of reverse pairs ``{a: ā}`` in
        action labels (e.g. ``{up: down, down: up, left: right, right:
        left}``); actions without an entry are only learned from episodes
        that end after them.
    learn : bool
        Whether the learner keeps learning (``False``: a trained learner used
        as it is).
    unknown : {"allow", "cautious"}, optional
        Actions the learner knows too little about (:data:`UNKNOWN`);
        default ``"allow"``.
    avoid_forced : bool
        With a :class:`ReturnLearner`: also mask every move seen to lead to a
        *dead* state — one seen to end an episode outside a goal, or one each
        of whose moves is known irreversible or seen to lead to a dead state —
        unless that leaves nothing allowed (the learned counterpart of
        :class:`ExactShield`'s option). Default ``False``.
    key : callable, optional
        ``key(obs) -> state``; default :func:`default_key`.
    state_of : callable, optional
        ``state_of(env) -> state``, instead of ``key``.
    labels : sequence, optional
        The learner's label of each action; default the actions of the space.
    goals : iterable, optional
        States whose entry is never a hazard; an episode ending with
        positive reward also counts as reaching a goal.
    masked : {"replace", "refuse"}
        What :meth:`step` does with a masked action (:data:`MASKED`).
    seed : int or numpy.random.Generator, optional
        Source of the replacement of masked actions.

    Attributes
    ----------
    learner : ReversibilityLearner or ReturnLearner
        The learner, as it learns.
    threshold : float or None
        The threshold (a :class:`ReturnLearner`'s), else ``None``.
    learn : bool
        As given.
    unknown : {"allow", "cautious"}
        As given.
    avoid_forced : bool
        As given.

    Raises
    ------
    ShieldError
        Without a Discrete action space, with a label count that does not
        match, with ``threshold`` or ``avoid_forced`` for the paper's learner
        or ``reverse_pairs`` for a :class:`ReturnLearner`.
    ShieldTypeError
        With a learner of another type.

    See Also
    --------
    ExactShield : The other shield of the protocol.
    ReturnLearner : Return probabilities from counts.

    Notes
    -----
    Masks are cached until the learner changes; a mask of the paper's
    learner costs one nearest-neighbour query per action, one of a
    :class:`ReturnLearner` a value iteration over the observed states (when
    its counts changed since that state's last mask).

    Examples
    --------
    >>> import gymnasium as gym
    >>> env = gym.make("FrozenLake-v1", map_name="4x4", is_slippery=True)
    >>> shield = LearnedShield(env, learner=ReturnLearner())
    >>> _, info = shield.reset(seed=0)
    >>> info["action_mask"].tolist()  # nothing known: everything allowed
    [1, 1, 1, 1]
    >>> shield.learner.observe(0, 1, 5, terminated=True)  # down, into a hole: seen once
    >>> shield.mask(0)[0].tolist()
    [1, 0, 1, 1]
    """

    def __init__(
        self,
        env: gymnasium.Env,
        *,
        learner: ReversibilityLearner | ReturnLearner,
        threshold: float | None = None,
        reverse_pairs: Mapping[Hashable, Hashable] | None = None,
        learn: bool = True,
        unknown: str = "allow",
        avoid_forced: bool = False,
        key: Callable[[Any], Hashable] | None = None,
        state_of: Callable[[Any], Hashable] | None = None,
        labels: Sequence[Hashable] | None = None,
        goals: Iterable[Hashable] | None = None,
        masked: str = "replace",
        seed: int | np.random.Generator | None = None,
    ) -> None:
        recorded = _arguments(locals())
        if not isinstance(learner, ReversibilityLearner | ReturnLearner):
            raise ShieldTypeError(
                f"learner={learner!r} is {type(learner).__name__}, expected a "
                "ReversibilityLearner or a ReturnLearner"
            )
        _require_bool("learn", learn)
        _require_bool("avoid_forced", avoid_forced)
        if reverse_pairs is not None and not isinstance(reverse_pairs, Mapping):
            raise ShieldTypeError(f"reverse_pairs={reverse_pairs!r} must be a mapping or None")
        self._setup(env, recorded)
        self.unknown = check_option("unknown", unknown, UNKNOWN)
        self.learner = learner
        self.learn = learn
        self.threshold: float | None = None
        self._tests: _PairTests | None = None
        if isinstance(learner, ReversibilityLearner):
            if threshold is not None:
                raise ShieldError(
                    f"threshold={threshold!r} applies to a ReturnLearner; the paper's learner "
                    "answers by distance (its eps)"
                )
            self._tests = _PairTests(learner, reverse_pairs or {}, self.labels)
        else:
            if reverse_pairs is not None:
                raise ShieldError(
                    "reverse_pairs applies to the paper's learner; a ReturnLearner learns "
                    "returns by any way back"
                )
            _, d = define(
                reverses="probability",
                threshold=DEFAULT_THRESHOLD if threshold is None else threshold,
            )
            self.threshold = d.threshold
        if avoid_forced and self._tests is not None:
            raise ShieldError(
                "avoid_forced needs a ReturnLearner: the paper's learner keeps no outcomes "
                "to tell where a move may lead"
            )
        self.avoid_forced = avoid_forced
        self._cache: dict[Hashable, tuple[npt.NDArray[np.int8], bool]] = {}
        self._cache_version: Any = None
        self._kept: dict[Hashable, npt.NDArray[np.int8]] = {}
        self._kept_version: Any = None

    def _kept_masks(self) -> dict[Hashable, npt.NDArray[np.int8]]:
        """The moves that were never seen to lead where the shield would be forced.

        A state is *dead* when it was seen to end an episode outside a goal,
        or when each of its moves was seen to lead to a dead state or is known
        irreversible, found backwards from the states that ended episodes; the
        kept moves of a live state are those not seen to lead to a dead one.
        ``O(m)`` for the ``m`` observed transitions, and the bounds of a state
        only where all its moves have been tried and one was seen to lead to a
        dead state; once per version of the learner.
        """
        assert isinstance(self.learner, ReturnLearner)
        outcomes, ended = self.learner.outcomes()
        dead = set(ended)
        n = len(self.labels)
        moves: dict[Hashable, dict[int, frozenset[Hashable]]] = {}
        for (s, a), seen in outcomes.items():
            i = self._index.get(a)
            if i is None:  # a label the learner saw that is not one of this shield's actions
                continue
            moves.setdefault(s, {})[i] = seen

        def doomed(s: Hashable) -> bool:
            tried = moves[s]
            if len(tried) < n:  # a move never tried is not known to doom it
                return False
            return all(seen & dead or self._verdict(s, i) is False for i, seen in tried.items())

        _dead_states(moves, dead, doomed)  # backwards from the states that ended episodes
        return {
            s: np.array([not (tried.get(i, frozenset()) & dead) for i in range(n)], dtype=np.int8)
            for s, tried in moves.items()
            if s not in dead
        }

    def _version(self) -> Any:
        if self._tests is not None:
            return self._tests.version
        assert isinstance(self.learner, ReturnLearner)
        return self.learner.version

    def _verdict(self, state: Hashable, i: int) -> bool | None:
        if self._tests is not None:
            return self._tests.verdict(state, i)
        assert isinstance(self.learner, ReturnLearner) and self.threshold is not None
        # Allowing what it does not know, the shield needs only the upper bound.
        b = self.learner.bounds(state, self.labels[i], lower=self.unknown == "cautious")
        if b is None:
            return None
        low, high = b
        if low >= self.threshold:
            return True
        return False if high < self.threshold else None

    def mask(self, state: Hashable) -> tuple[npt.NDArray[np.int8], bool]:
        """The action mask in ``state`` and whether it was forced (nothing allowed).

        Parameters
        ----------
        state : hashable
            A state as the learner names it.

        Returns
        -------
        (numpy.ndarray, bool)
            The mask (``int8``, ``1`` = allowed) and whether it was forced.

        Examples
        --------
        >>> import gymnasium as gym
        >>> from lts.metrics import manhattan
        >>> from reversibility import ReversibilityLearner
        >>> learner = ReversibilityLearner(metric=manhattan, delta=0, eps=0, seed=0)
        >>> learner.remember((2, 5), 2, float("inf"))
        >>> LearnedShield(gym.make("CliffWalking-v1"), learner=learner).mask((2, 5))[0].tolist()
        [1, 1, 0, 1]
        """
        require_hashable(state, "state")
        version = self._version()
        if version != self._cache_version or len(self._cache) >= _CACHE_LIMIT:
            self._cache.clear()
            self._cache_version = version
        cached = self._cache.get(state)
        if cached is not None:
            return cached[0].copy(), cached[1]
        verdicts = [self._verdict(state, i) for i in range(len(self.labels))]
        m, forced = self._composed(verdicts, unknown=self.unknown)
        if self.avoid_forced and not forced:
            if self._kept_version != version:
                self._kept, self._kept_version = self._kept_masks(), version
            kept = self._kept.get(state)
            if kept is not None and (m & kept).any():
                m = m & kept
        self._cache[state] = (m.copy(), forced)
        return m, forced

    def _observed(self, s: Hashable, i: int, t: Hashable, reward: float, terminated: bool) -> None:
        if not self.learn:
            return
        goal = t in self.goals or (terminated and reward > 0)
        if self._tests is not None:
            self._tests.observe(s, i, t, terminated=terminated, goal=goal)
        else:
            assert isinstance(self.learner, ReturnLearner)
            self.learner.observe(s, self.labels[i], t, terminated=terminated, goal=goal)
