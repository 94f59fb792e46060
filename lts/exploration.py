"""Turn a system given by a successor function into a world (SPEC §9, §12).

Users have code, not graphs: a puzzle, a state machine, an environment whose
state can be copied. :func:`explore` runs a breadth-first search from the
initial states, calling ``successors(state)`` once per state it expands, and
records what it saw as a world (SPEC §2.1): a networkx graph, or with
``compiled=True`` the array form directly; with ``workers=`` the states are
partitioned over processes or a Dask cluster. :func:`explore_arrays` is the
same search for systems whose states fit in 64 bits and whose successor
function works on arrays of them. Bounds stop either early; the states seen
but not expanded are kept in ``graph["frontier"]`` so that
:func:`reversibility.check` never mistakes truncation for irreversibility.
"""

from __future__ import annotations

import gc
from collections.abc import Callable, Hashable, Iterable, Sequence
from typing import Any, Literal, overload

import networkx as nx
import numpy as np
import numpy.typing as npt

from lts._codes import CodeSet
from lts._search import (
    ProgressBar,
    compiled_core,
    python_core,
    search_states,
    to_compiled,
    to_graph,
)
from lts._validate import require_hashable
from lts.compiled import CompiledLTS
from lts.errors import LtsError, LtsTypeError

__all__ = ["CodeSet", "explore", "explore_arrays"]

#: Explorations that expand more states than this show a progress bar on a terminal.
PROGRESS_AFTER = 10_000
#: States expanded between two looks at the bar (and at the clock): an update per state costs time.
_PROGRESS_EVERY = 1024

#: The value of ``scheduler`` that starts a Dask ``LocalCluster`` for the call.
LOCAL_CLUSTER = "local-cluster"
#: The most partitions of a parallel search (their numbers are int16).
MAX_WORKERS = 2**15 - 1


def _check_bound(name: str, value: Any, *, least: int) -> int | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise LtsTypeError(f"{name}={value!r} must be None or an integer of at least {least}")
    if value < least:
        raise LtsError(f"{name}={value!r} must be None or an integer of at least {least}")
    return int(value)


def _check_flag(name: str, value: Any, *, optional: bool = False) -> Any:
    if (value is None and optional) or isinstance(value, bool):
        return value
    raise LtsTypeError(f"{name}={value!r} must be {'None or ' if optional else ''}a bool")


class _Paused:
    """Pause the cyclic garbage collector for a block, restoring what the caller had.

    The search creates millions of objects that live as long as the world;
    the collector would rescan them again and again as they grow (it
    tripled the time at 10^6 transitions).
    """

    def __enter__(self) -> None:
        self.collecting = gc.isenabled()
        gc.disable()

    def __exit__(self, *exc: object) -> None:
        if self.collecting:
            gc.enable()


@overload
def explore(
    initial: Any,
    successors: Callable[[Any], Iterable[tuple[Any, ...]]],
    *,
    max_states: int | None = ...,
    max_depth: int | None = ...,
    key: Callable[[Any], Hashable] | None = ...,
    progress: bool | None = ...,
    compiled: Literal[False] = ...,
    workers: int | None = ...,
    scheduler: Any = ...,
) -> nx.MultiDiGraph: ...


@overload
def explore(
    initial: Any,
    successors: Callable[[Any], Iterable[tuple[Any, ...]]],
    *,
    max_states: int | None = ...,
    max_depth: int | None = ...,
    key: Callable[[Any], Hashable] | None = ...,
    progress: bool | None = ...,
    compiled: Literal[True],
    workers: int | None = ...,
    scheduler: Any = ...,
) -> CompiledLTS: ...


def explore(
    initial: Any,
    successors: Callable[[Any], Iterable[tuple[Any, ...]]],
    *,
    max_states: int | None = None,
    max_depth: int | None = None,
    key: Callable[[Any], Hashable] | None = None,
    progress: bool | None = None,
    compiled: bool = False,
    workers: int | None = None,
    scheduler: Any = None,
) -> nx.MultiDiGraph | CompiledLTS:
    """Build the world reachable from ``initial`` by breadth-first search.

    Parameters
    ----------
    initial : object or list
        A :class:`list` holds several initial states; any other value (a
        tuple included, since robot states are tuples) is one state.
    successors : callable
        ``successors(state)`` returns an iterable of ``(action, next_state)``
        pairs, or of ``(action, next_state, probability)`` triples for a
        probabilistic system (a Markov decision process). The same action
        with several next states is nondeterminism; a repeated pair is one
        transition, and a repeated triple one transition whose probability
        is their sum. The iterable is consumed lazily (a generator may be
        endless if a bound cuts it).
    max_states : int, optional
        At most this many states in the world, which bounds the memory as
        well as the work. A state whose successors would exceed it is not
        expanded (it stays in the frontier, with no transitions, and the
        states it found are dropped), and the search stops there.
    max_depth : int, optional
        States at this many steps from an initial state are not expanded.
    key : callable, optional
        Maps a state to the hashable value stored as the node (a canonical
        form). ``successors`` is called on the first state seen with each
        key. Without it the states themselves are the nodes.
    progress : bool, optional
        Show a tqdm progress bar (states, transitions, level, states per
        second) once more than :data:`PROGRESS_AFTER` states are expanded.
        The default shows it only when standard error is a terminal;
        ``False`` never does.
    compiled : bool, default False
        Return a :class:`~lts.CompiledLTS` built directly from the search's
        arrays, without a networkx graph in between.
    workers : int, optional
        Partition the states over this many processes. More than 1 with no
        ``scheduler`` starts local worker processes; 1 (or None) with no
        ``scheduler`` searches in this process.
    scheduler : None, str or distributed.Client
        ``"local-cluster"`` starts a Dask ``LocalCluster`` of ``workers``
        processes for the call; another string is the address of a Dask
        scheduler (``"tcp://host:8786"``) whose workers have this library
        installed; a ``distributed.Client`` is used as it is and left open.
        Dask is the optional ``cluster`` extra.

    Returns
    -------
    networkx.MultiDiGraph or CompiledLTS
        The world, with actions as edge keys (and ``prob`` on the edges of
        triples). ``graph["initial"]`` is the frozenset of initial states
        and ``graph["frontier"]`` the frozenset of states seen but not
        expanded because a bound stopped the search (empty when the
        exploration is complete). A frontier state has no outgoing
        transitions; every other state has all of its own. Nodes (or
        ``C.states``) are in discovery order; a compiled world numbers its
        actions as :func:`~lts.compile` would number the graph's, and its
        ``prob`` is aligned with its transitions (``nan`` for a pair
        without probabilities), or ``None`` if no transition has one.

    Raises
    ------
    ExplorationError
        If ``successors`` or ``key`` raises (the message names which),
        returns something that is not an iterable of pairs or triples,
        gives an unhashable state or action, or changes a state after it
        was stored (its hash or equality is then no longer the one it was
        stored with). The message names the state and a shortest action
        sequence from an initial state to it; the original exception is the
        ``__cause__``.
    OutcomeError
        (an ``ExplorationError`` and an ``LtsError``) If the probabilities
        of a state-action pair do not sum to 1 within ``1e-9``, one is not
        in ``[0, 1]``, or a pair mixes pairs and triples;
        :class:`~lts.OutcomeTypeError` if a probability is not a real
        number (a bool, a string).
    ExplorationInterrupted
        (a ``KeyboardInterrupt``) On an interrupt, with the counts so far,
        once every worker process has ended.
    LtsTypeError
        If ``successors`` or ``key`` is not callable, a bound is not an
        integer, an option has the wrong type, an initial state is
        unhashable (without ``key=``), or ``successors`` cannot be sent to
        worker processes.
    LtsError
        On a negative bound, fewer ``max_states`` than initial states, or
        Dask asked for but not installed or not reachable.

    See Also
    --------
    explore_arrays : the same search on int64 codes, with array successors.
    reversibility.check : classify the explored world, with witnesses.

    Notes
    -----
    ``O(n + m)`` for ``n`` states and ``m`` transitions, plus the calls of
    ``successors``: one per expanded state. The search keeps a dictionary
    of the states and records the transitions in int32 arrays
    (``lts._explore``, a compiled loop, or its pure-Python twin); the
    compiled world is made from those arrays, the graph by filling
    networkx's adjacency directly, which is several times faster than
    ``add_edge`` (``benchmarks/bench_explore.py``). Python's cyclic garbage
    collector is paused during the search and restored afterwards, also
    when ``successors`` raises.

    The frontier is what was *not expanded*: a state at the depth bound is
    in it even if it has no successors, since the search never asked. A
    state whose expansion ``max_states`` cuts is in it too, with none of
    its transitions, so that the frontier's rule (no transitions there,
    all transitions everywhere else) holds for :func:`reversibility.check`.

    A state must not change once :func:`explore` has it: ``successors``
    returns new states rather than modifying the one it is given. A change
    of a stored state's hash is detected (after each expansion, and for
    every state at the end) and reported, never turned into a second node.

    With ``workers``, states are owned by the process their stable hash
    (the same in every process: Python's ``hash`` of strings is not) picks;
    each level's successors are sent to their owners, which keep what is
    new. The result is the serial one exactly, node order included.
    ``successors`` and ``key`` must pickle (functions defined at module
    level; Dask's cloudpickle also sends lambdas); a script that starts
    local worker processes guards its entry point with
    ``if __name__ == "__main__":``. Each level costs a round trip to every
    worker, so the processes pay when a call of ``successors`` is costly
    (tens of microseconds and more).

    Examples
    --------
    A counter modulo 4 that can also be reset:

    >>> import lts
    >>> G = lts.explore(0, lambda x: [("inc", (x + 1) % 4), ("reset", 0)])
    >>> sorted(G.nodes), G.number_of_edges(), sorted(G.graph["frontier"])
    ([0, 1, 2, 3], 8, [])

    Stopped after two steps, the states at depth 2 are the frontier:

    >>> H = lts.explore(0, lambda x: [("inc", (x + 1) % 4)], max_depth=2)
    >>> sorted(H.edges(keys=True)), H.graph["frontier"]
    ([(0, 1, 'inc'), (1, 2, 'inc')], frozenset({2}))

    The same world in array form, and a coin with probabilities:

    >>> C = lts.explore(0, lambda x: [("inc", (x + 1) % 4), ("reset", 0)], compiled=True)
    >>> C.states, C.n_transitions, C.graph["initial"]
    ([0, 1, 2, 3], 8, frozenset({0}))
    >>> coin = lts.explore("toss", lambda s: [("flip", "heads", 0.5), ("flip", "tails", 0.5)]
    ...                    if s == "toss" else [], compiled=True)
    >>> coin.prob.tolist()
    [0.5, 0.5]
    """
    if not callable(successors):
        raise LtsTypeError(f"successors={successors!r} must be a callable: state -> pairs")
    if key is not None and not callable(key):
        raise LtsTypeError(f"key={key!r} must be None or a callable: state -> hashable value")
    max_states = _check_bound("max_states", max_states, least=0)
    max_depth = _check_bound("max_depth", max_depth, least=0)
    workers = _check_bound("workers", workers, least=1)
    if workers is not None and workers > MAX_WORKERS:
        raise LtsError(f"workers={workers} is more than the {MAX_WORKERS} partitions supported")
    progress = _check_flag("progress", progress, optional=True)
    compiled = _check_flag("compiled", compiled)
    if not (scheduler is None or isinstance(scheduler, str) or hasattr(scheduler, "submit")):
        raise LtsTypeError(
            f"scheduler must be None, {LOCAL_CLUSTER!r}, a Dask scheduler's address or a "
            f"distributed.Client, got {type(scheduler).__name__}"
        )
    starts = list(initial) if isinstance(initial, list) else [initial]
    if key is None:
        for x in starts:
            require_hashable(x, "initial state")
    bar = ProgressBar(progress, max_states, after=PROGRESS_AFTER)
    with _Paused():
        try:
            if scheduler is None and (workers is None or workers == 1):
                rec = search_states(
                    starts,
                    successors,
                    key,
                    max_states=max_states,
                    max_depth=max_depth,
                    progress=bar,
                    chunk=_PROGRESS_EVERY,
                )
            else:
                from lts._parallel import explore_partitioned

                rec = explore_partitioned(
                    starts,
                    successors,
                    key,
                    max_states=max_states,
                    max_depth=max_depth,
                    workers=workers,
                    scheduler=scheduler,
                    progress=bar,
                )
            core = compiled_core or python_core
            return to_compiled(rec, core) if compiled else to_graph(rec)
        finally:
            bar.close()


# --------------------------------------------------------------------------- arrays


def explore_arrays(
    initial: npt.ArrayLike,
    successors: Callable[[npt.NDArray[np.int64]], tuple[Any, Any, Any]],
    *,
    max_states: int | None = None,
    max_depth: int | None = None,
    actions: Sequence[Hashable] | None = None,
    progress: bool | None = None,
) -> CompiledLTS:
    """Explore a system whose states are int64 codes, with a vectorised successor function.

    Parameters
    ----------
    initial : int or array_like of int
        The initial state codes (repeats count once).
    successors : callable
        ``successors(codes)`` takes a 1-D int64 array of codes and returns
        three aligned 1-D integer arrays ``(index, action, next_codes)``:
        ``index[i]`` is the position in ``codes`` of the source of
        transition ``i``, ``action[i]`` its action id (an int ``>= 0``) and
        ``next_codes[i]`` the code it reaches. A state's transitions are
        the entries with its index, in the order given; a repeated one is
        one transition.
    max_states : int, optional
        At most this many states: a state whose new successors would exceed
        it is not expanded (it stays in the frontier) and the search stops.
        Memory is then allocated for this many states at once.
    max_depth : int, optional
        States at this many steps from an initial state are not expanded.
    actions : sequence, optional
        The action labels, by id (``actions[j]`` for id ``j``); every id
        must index it. By default the labels are the ids ``0..k-1``, ``k``
        one more than the largest id given.
    progress : bool, optional
        As for :func:`explore`.

    Returns
    -------
    CompiledLTS
        ``C.states`` is an :class:`~lts.compiled.IntegerStates` of the codes
        in discovery order; ``C.graph["initial"]`` and
        ``C.graph["frontier"]`` are :class:`CodeSet` s (sets of codes held
        as arrays, equal to the frozensets :func:`explore` gives), by the
        same rules as :func:`explore`'s. The world equals :func:`explore`'s
        on the same system written state by state (same states in the same
        order, transitions, initial states and frontier).

    Raises
    ------
    OutcomeError
        If ``successors`` returns arrays of other shapes or lengths, an
        index outside ``0..len(codes)-1``, or an action id outside the
        labels (``OutcomeTypeError`` for arrays that are not of integers).
        The message names the first state concerned and a shortest trace.
    ExplorationError
        If ``successors`` raises; the batch is split until the one state it
        fails on is found (when it fails the same way again).
    ExplorationInterrupted
        On an interrupt, with the counts so far.
    LtsTypeError
        If an argument has the wrong type (float codes, a bound that is not
        an integer, ``successors`` not callable).
    LtsError
        On a negative bound, fewer ``max_states`` than initial codes, or
        more than ``2**31 - 1`` states.

    See Also
    --------
    explore : the same search on any hashable states.

    Notes
    -----
    Breadth-first, in batches of up to ``2**16`` consecutive states of the
    queue (a batch may span levels when they are small), so the search is
    the serial one exactly and no Python object is made per state. New
    codes are found by an open-addressing table of ``uint32`` slots (state
    index + 1, and hash bits that spare most reads of other codes) at most
    three quarters full, keyed by the codes array itself
    (``lts._explore``; its pure-numpy twin keeps sorted runs instead).
    Memory per state: 8 bytes of code, 8 of CSR offsets, 5.3–10.7 of table
    during the search (and the old table beside the new one while it
    doubles), and 12 per transition (source, action and target as
    ``int32``); the arrays grow in place (``mremap``), so no copy doubles
    them, and a bound sizes the table once. ``O(n + m)`` for ``n`` states
    and ``m`` transitions, plus the calls of ``successors``.

    Examples
    --------
    A counter modulo 8 with two moves, ``+1`` and ``*2``:

    >>> import numpy as np
    >>> import lts
    >>> def moves(codes):
    ...     k = len(codes)
    ...     index = np.concatenate([np.arange(k), np.arange(k)])
    ...     action = np.repeat([0, 1], k)
    ...     return index, action, np.concatenate([(codes + 1) % 8, (codes * 2) % 8])
    >>> C = lts.explore_arrays([0], moves, actions=["inc", "double"])
    >>> list(C.states), C.n_transitions, C.graph["frontier"] == set()
    ([0, 1, 2, 3, 4, 6, 5, 7], 16, True)
    >>> D = lts.explore_arrays(0, moves, max_depth=2)
    >>> list(D.states), D.graph["frontier"]
    ([0, 1, 2], CodeSet({2}, n=1))
    """
    from lts._codes import initial_codes, search_codes

    if not callable(successors):
        raise LtsTypeError(f"successors={successors!r} must be a callable: codes -> arrays")
    max_states = _check_bound("max_states", max_states, least=0)
    max_depth = _check_bound("max_depth", max_depth, least=0)
    progress = _check_flag("progress", progress, optional=True)
    if actions is not None:
        if isinstance(actions, str | bytes) or not isinstance(actions, Sequence | np.ndarray):
            raise LtsTypeError(
                f"actions must be a sequence of labels, got {type(actions).__name__}"
            )
        for a in actions:
            require_hashable(a, "action")
    starts = initial_codes(initial)
    bar = ProgressBar(progress, max_states, after=PROGRESS_AFTER)
    try:
        return search_codes(
            starts,
            successors,
            max_states=max_states,
            max_depth=max_depth,
            actions=None if actions is None else list(actions),
            progress=bar,
        )
    finally:
        bar.close()
