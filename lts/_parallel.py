"""The coordinator of a parallel exploration, and where its partitions run.

:func:`explore_partitioned` runs the breadth-first search of :func:`lts.explore` level
by level over ``N`` partitions (``lts._partition.Partition``): each expands
the states it owns and sends their outcomes to the owners of the targets;
the owners report the earliest transition into each state new to them; the
coordinator sorts those by (source, position), which is the order the
serial search would have found them in, and numbers them so. Bounds are
applied the same way: the first source whose new states would pass
``max_states`` is cut, with everything after it. The partitions live in
local processes (:class:`Processes`, started with ``spawn``), on Dask
workers (:class:`DaskWorkers`, one Dask actor per partition, each pinned
to a worker), or in this process (:class:`InProcess`, for the
tests).

Worker processes ignore interrupts and end when their parent does (on
Linux the kernel sends them ``SIGKILL``; elsewhere a watchdog thread polls
the parent), so an interrupt leaves none behind.
"""

from __future__ import annotations

import contextlib
import itertools
import logging
import os
import pickle
import signal
import sys
import threading
import time
from array import array
from collections.abc import Callable, Hashable
from typing import Any

import numpy as np

from lts._dask import quiet_dask_logs, quiet_workers, workers_ignore_sigint
from lts._partition import Partition, pick, stable_hash
from lts._search import ProgressBar, Recording, error_for, initial, where
from lts.errors import ExplorationError, ExplorationInterrupted, LtsError
from lts.labels import Path

__all__ = [
    "LOCAL_CLUSTER",
    "DaskWorkers",
    "InProcess",
    "Processes",
    "RemotePartition",
    "Transport",
    "explore_partitioned",
    "transport_for",
]

#: The value of ``scheduler`` that starts a Dask ``LocalCluster`` for the call.
LOCAL_CLUSTER = "local-cluster"
#: How often a worker's watchdog looks for its parent, in seconds.
WATCHDOG_PERIOD_S = 0.5
#: How long to try reaching a Dask scheduler by its address.
CONNECT_TIMEOUT = "10s"
#: How to install Dask's distributed scheduler, from a clone of the project.
INSTALL_HINT = "python -m pip install -e '.[cluster]'"


# --------------------------------------------------------------------------- transports


def dumps(value: Any) -> bytes:
    """``value`` pickled for another process: by cloudpickle when it is installed (Dask
    brings it; it also sends lambdas and local functions), else by :mod:`pickle`."""
    try:
        import cloudpickle
    except ImportError:  # pragma: no cover - installed with the test and cluster extras
        return pickle.dumps(value, protocol=5)
    return bytes(cloudpickle.dumps(value, protocol=5))


class Transport:
    """Where the partitions run: one call of a :class:`Partition` method on every partition."""

    parts: int

    def call(self, method: str, args: list[tuple[Any, ...]]) -> list[Any]:
        """``partition.method(*args[p])`` on every partition ``p``, the results in order."""
        raise NotImplementedError

    def expand(self, numbering: list[Any]) -> list[dict[str, Any]]:
        """Every partition's :meth:`Partition.expand`; the outboxes stay with the transport."""
        results = self.call("expand", [(nb,) for nb in numbering])
        self._blobs = [blobs for _, blobs in results]
        return [meta for meta, _ in results]

    def absorb(self) -> list[Any]:
        """Deliver the outboxes of the last :meth:`expand` and return what each owner found."""
        blobs, self._blobs = self._blobs, []
        inbox = [[row[w] for row in blobs if row[w] is not None] for w in range(self.parts)]
        return self.call("absorb", [(box,) for box in inbox])

    def close(self) -> None:
        """End the partitions (every process this transport started)."""

    def __enter__(self) -> Transport:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class InProcess(Transport):
    """The partitions in this process, one after another (the outboxes still pickled)."""

    def __init__(self, parts: int, payload: tuple[Any, ...]) -> None:
        self.parts = parts
        self.partitions = [Partition(p, parts, *payload) for p in range(parts)]

    def call(self, method: str, args: list[tuple[Any, ...]]) -> list[Any]:
        return [getattr(p, method)(*a) for p, a in zip(self.partitions, args, strict=True)]


def _die_with_parent(parent: int) -> None:
    """In a worker: exit when ``parent`` is gone; leave interrupts to it."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        with contextlib.suppress(Exception):  # no libc (static builds): the watchdog remains
            import ctypes

            pr_set_pdeathsig = 1
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(pr_set_pdeathsig, signal.SIGKILL, 0, 0, 0)
    if os.getppid() != parent:  # it died before we got here
        os._exit(1)

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(WATCHDOG_PERIOD_S)
        os._exit(1)

    threading.Thread(target=watch, name="parent-watchdog", daemon=True).start()


def worker_main(conn: Any, parent: int, part: int, parts: int, payload: bytes) -> None:
    """A worker process: build the partition, then answer calls until told to stop."""
    _die_with_parent(parent)
    try:
        partition = Partition(part, parts, *pickle.loads(payload))
    except BaseException as err:
        conn.send(("error", _portable_error(err)))
        return
    conn.send(("ok", None))
    while True:
        try:
            message = conn.recv()
        except (EOFError, OSError):
            return
        if message is None:
            return
        method, args = message
        try:
            result = ("ok", getattr(partition, method)(*args))
        except BaseException as err:
            result = ("error", _portable_error(err))
        try:
            conn.send(result)
        except Exception as err:  # a result that does not pickle
            conn.send(("error", _portable_error(err)))


def _portable_error(err: BaseException) -> BaseException:
    from lts._partition import portable

    out = portable(err)
    return out if isinstance(out, BaseException) else RuntimeError(str(out))


class Processes(Transport):
    """The partitions in local worker processes (``spawn``), one each, talking over pipes."""

    def __init__(self, parts: int, payload: tuple[Any, ...]) -> None:
        import multiprocessing

        self.parts = parts
        try:
            blob = dumps(payload)
        except Exception as err:
            raise ExplorationError(
                f"successors or key cannot be sent to worker processes ({type(err).__name__}: "
                f"{err}); define them at module level (without cloudpickle installed, a "
                "lambda or a local function does not pickle), or explore without workers",
                state=None,
                trace=Path(),
            ) from err
        context = multiprocessing.get_context("spawn")
        self.processes: list[Any] = []
        self.conns: list[Any] = []
        try:
            for p in range(parts):
                here, there = context.Pipe()
                process = context.Process(
                    target=worker_main,
                    args=(there, os.getpid(), p, parts, blob),
                    name=f"lts-explore-{p}",
                    daemon=True,
                )
                process.start()
                there.close()
                self.processes.append(process)
                self.conns.append(here)
            for result in self._receive():
                del result
        except BaseException:
            self.close()
            raise

    def _receive(self) -> list[Any]:
        """One answer from every worker; a worker that dies or fails is an error."""
        from multiprocessing.connection import wait

        results: list[Any] = [None] * self.parts
        waiting = dict(enumerate(self.conns))
        while waiting:
            by_sentinel = {self.processes[p].sentinel: p for p in waiting}
            by_conn = {id(conn): p for p, conn in waiting.items()}
            for ready in wait([*waiting.values(), *by_sentinel]):
                p = by_conn[id(ready)] if id(ready) in by_conn else by_sentinel[ready]
                conn = waiting.get(p)
                if conn is None:
                    continue  # answered already in this round
                if not conn.poll():
                    self.processes[p].join(timeout=1)
                    raise ExplorationError(
                        f"worker process {p} died (exit code {self.processes[p].exitcode}: "
                        "killed, or out of memory)",
                        state=None,
                        trace=Path(),
                    )
                try:
                    status, value = conn.recv()
                except (EOFError, OSError) as err:
                    raise ExplorationError(
                        f"worker process {p} died (exit code {self.processes[p].exitcode})",
                        state=None,
                        trace=Path(),
                    ) from err
                del waiting[p]
                if status == "error":
                    cause = value if isinstance(value, BaseException) else None
                    raise ExplorationError(
                        f"worker process {p} failed: {type(value).__name__}: {value}",
                        state=None,
                        trace=Path(),
                    ) from cause
                results[p] = value
        return results

    def call(self, method: str, args: list[tuple[Any, ...]]) -> list[Any]:
        for conn, a in zip(self.conns, args, strict=True):
            conn.send((method, a))
        return self._receive()

    def close(self) -> None:
        for conn in self.conns:
            with contextlib.suppress(Exception):
                conn.send(None)
        deadline = time.monotonic() + 2.0
        for process in self.processes:
            process.join(timeout=max(0.0, deadline - time.monotonic()))
        for process in self.processes:
            if process.is_alive():
                process.terminate()
        for process in self.processes:
            process.join(timeout=5)
            if process.is_alive():  # pragma: no cover - a process that ignores SIGTERM
                process.kill()
                process.join(timeout=5)
        for conn in self.conns:
            with contextlib.suppress(Exception):
                conn.close()
        self.processes, self.conns = [], []


class RemotePartition(Partition):
    """A :class:`Partition` built from its pickled ``(successors, key, max_states)``."""

    def __init__(self, part: int, parts: int, payload: bytes) -> None:
        super().__init__(part, parts, *pickle.loads(payload))


class DaskWorkers(Transport):
    """The partitions on Dask workers, one Dask actor each, pinned to one worker.

    A level is one call of each actor's ``expand`` and one of its
    ``absorb``: an actor's method call goes straight to its worker (a few
    milliseconds), where a chain of tasks would pass through the scheduler
    at every step. The outboxes pass through this process, as with local
    processes.

    Parameters
    ----------
    scheduler : str or distributed.Client
        ``"local-cluster"``, a scheduler's address, or a client (left open).
    parts : int or None
        Partitions; by default the cluster's workers (or the CPUs, for a
        local cluster).
    payload : tuple
        ``(successors, key, max_states)``.
    """

    def __init__(self, scheduler: Any, parts: int | None, payload: tuple[Any, ...]) -> None:
        try:
            import distributed
        except ImportError as err:
            raise LtsError(
                "exploring on a Dask cluster needs dask.distributed, which is not installed; "
                f"install the cluster extra: {INSTALL_HINT}"
            ) from err
        self.stack = contextlib.ExitStack()
        self.client: Any = None
        self.actors: list[Any] = []
        self.futures: list[Any] = []  # held while the actors are used, released at the end
        self.local = False  # whether the cluster is this call's own
        try:
            if isinstance(scheduler, str) and scheduler == LOCAL_CLUSTER:
                with workers_ignore_sigint():  # a Ctrl-C is this process's to handle
                    local = distributed.LocalCluster(
                        n_workers=parts or os.cpu_count() or 1,
                        threads_per_worker=1,
                        processes=True,
                        host="127.0.0.1",
                        dashboard_address=":0",  # a free port (None still opens :8787)
                        silence_logs=logging.ERROR,
                    )
                self.local = True
                cluster = self.stack.enter_context(local)
                self.client = self.stack.enter_context(distributed.Client(cluster))
            elif isinstance(scheduler, str):
                try:
                    self.client = self.stack.enter_context(
                        distributed.Client(scheduler, timeout=CONNECT_TIMEOUT)
                    )
                except (OSError, TimeoutError, ValueError, TypeError) as err:
                    raise LtsError(
                        f"cannot reach the Dask scheduler at {scheduler!r}: {err}; give an "
                        f"address such as tcp://host:8786, or {LOCAL_CLUSTER!r}"
                    ) from err
            else:
                self.client = scheduler
            workers = sorted(self.client.scheduler_info()["workers"])
            if not workers:
                raise LtsError(f"the Dask cluster at {scheduler!r} has no workers")
            self.parts = parts or len(workers)
            try:
                # Pickled here, by cloudpickle: it sends a system loaded from a file
                # (registered to be pickled by value), which Dask's pickle would send
                # by a module name the workers cannot import.
                blob = dumps(payload)
            except Exception as err:
                raise ExplorationError(
                    f"successors or key cannot be sent to the Dask workers "
                    f"({type(err).__name__}: {err})",
                    state=None,
                    trace=Path(),
                ) from err
            self.futures = futures = [
                self.client.submit(
                    RemotePartition,
                    p,
                    self.parts,
                    blob,
                    actor=True,
                    workers=[workers[p % len(workers)]],
                    allow_other_workers=False,
                    pure=False,
                )
                for p in range(self.parts)
            ]
            self.actors = self._results(futures)
        except BaseException:
            self.close()
            raise

    def _results(self, futures: list[Any]) -> list[Any]:
        """The futures' results in order; a failure is an :class:`ExplorationError`."""
        try:
            return [f.result() for f in futures]
        except (ExplorationError, LtsError):
            raise
        except Exception as err:
            raise ExplorationError(
                f"a Dask worker failed: {type(err).__name__}: {err}", state=None, trace=Path()
            ) from err

    def call(self, method: str, args: list[tuple[Any, ...]]) -> list[Any]:
        return self._results(
            [getattr(actor, method)(*a) for actor, a in zip(self.actors, args, strict=True)]
        )

    def __exit__(self, *exc: object) -> None:
        if isinstance(exc[1], KeyboardInterrupt):  # one line from the caller, no Dask warnings
            with quiet_dask_logs():
                if self.local and self.client is not None:
                    quiet_workers(self.client)
                self.close()
        else:
            self.close()

    def close(self) -> None:
        self.actors = []
        for future in self.futures:
            with contextlib.suppress(Exception):
                future.release()
        self.futures = []
        self.client = None
        with contextlib.suppress(Exception):
            self.stack.close()


def transport_for(scheduler: Any, workers: int | None, payload: tuple[Any, ...]) -> Transport:
    """The transport ``scheduler`` names: local processes (``None``) or Dask."""
    if scheduler is None:
        return Processes(workers or os.cpu_count() or 1, payload)
    return DaskWorkers(scheduler, workers, payload)


# --------------------------------------------------------------------------- the search


def explore_partitioned(
    starts: list[Any],
    successors: Callable[[Any], Any],
    key: Callable[[Any], Hashable] | None,
    *,
    max_states: int | None,
    max_depth: int | None,
    workers: int | None,
    scheduler: Any,
    progress: ProgressBar,
    transport: Callable[[tuple[Any, ...]], Transport] | None = None,
) -> Recording:
    """The parallel search; the same recording as the serial one (see the module docstring)."""
    _, labels0, reps0 = initial(starts, key)
    n0 = len(labels0)
    if max_states is not None and n0 > max_states:
        raise LtsError(f"max_states={max_states} is fewer than the {n0} initial states")
    payload = (successors, key, max_states)
    counts = {"states": n0, "transitions": 0, "level": 0}
    try:
        with (transport or (lambda p: transport_for(scheduler, workers, p)))(payload) as T:
            return _search_levels(T, labels0, reps0, max_states, max_depth, progress, counts)
    except KeyboardInterrupt as err:
        raise ExplorationInterrupted(
            f"exploration interrupted after {counts['states']} states and "
            f"{counts['transitions']} transitions, at level {counts['level']} "
            "(every worker process has ended)",
            states=counts["states"],
            transitions=counts["transitions"],
            level=counts["level"],
        ) from err


def _search_levels(
    T: Transport,
    labels0: list[Hashable],
    reps0: list[Any] | None,
    max_states: int | None,
    max_depth: int | None,
    progress: ProgressBar,
    counts: dict[str, int],
) -> Recording:
    parts = T.parts
    n0 = len(labels0)
    seeds: list[list[tuple[int, Hashable, Any]]] = [[] for _ in range(parts)]
    owner_list: list[int] = []
    for g, k in enumerate(labels0):
        w = stable_hash(k) % parts
        owner_list.append(w)
        seeds[w].append((g, k, k if reps0 is None else reps0[g]))
    T.call("seed", [(s,) for s in seeds])
    # Per state, 8 + 2 bytes: who discovered it (for traces) and who owns it.
    parent = array("q", [-1] * n0)
    owner = array("h", owner_list)
    total, level_lo, depth = n0, 0, 0
    expanded = n0
    numbering: list[Any] = [None] * parts
    cut: int | None = None
    while True:
        if level_lo == total:
            expanded = total
            break
        if max_depth is not None and depth >= max_depth:
            expanded = level_lo
            break
        metas = T.expand(numbering)
        found = T.absorb()
        counts["transitions"] += sum(meta["outcomes"] for meta in metas)
        sizes = [len(f[0]) for f in found]
        disc = np.concatenate([f[0] for f in found]) if found else np.zeros(0, np.int64)
        pos = np.concatenate([f[1] for f in found]) if found else np.zeros(0, np.int64)
        part_of = np.repeat(np.arange(parts), sizes)
        order = np.lexsort((pos, disc))  # the order the serial search finds them in
        disc_sorted = disc[order]
        new = len(disc)
        if max_states is not None and total + new > max_states:
            cut = int(disc_sorted[max_states - total])
        overflow = [g for meta in metas for g in meta["overflow"]]
        if overflow:
            cut = min(overflow) if cut is None else min(cut, *overflow)
        errors = [e for meta in metas for e in meta["errors"]]
        if errors:
            g, status, *_ = min(errors, key=lambda e: e[0])
            if cut is None or g < cut:
                raise _worker_error(T, status, g, parent, owner, n0, labels0, reps0)
        kept = new if cut is None else int(np.searchsorted(disc_sorted, cut))
        gids = np.full(new, -2, dtype=np.int64)
        gids[order[:kept]] = total + np.arange(kept, dtype=np.int64)
        parent.frombytes(disc_sorted[:kept].astype(np.int64).tobytes())
        owner.frombytes(part_of[order[:kept]].astype(np.int16).tobytes())
        numbering = np.split(gids, np.cumsum(sizes)[:-1]) if parts > 1 else [gids]
        level_lo, total = total, total + kept
        counts["states"] = total
        if cut is not None:
            expanded = cut
            break
        depth += 1
        counts["level"] = depth
        progress.update(
            states=total, expanded=level_lo, transitions=counts["transitions"], level=depth
        )
    T.call("cut", [(nb, cut) for nb in numbering])
    changed = [c for c in T.call("verify", [() for _ in range(parts)]) if c is not None]
    if changed:
        g, label = min(changed, key=lambda c: c[0])
        trace = _trace(T, g, parent, owner, n0)
        raise ExplorationError(
            f"the state {label!r} changed after it was stored: its hash or equality is not "
            "what it was when the search stored it (did successors modify a state instead of "
            f"returning a new one?); {where(trace)}",
            state=label,
            trace=trace,
        )
    return _recording(T.call("collect", [() for _ in range(parts)]), total, expanded, n0)


def _trace(T: Transport, g: int, parent: Any, owner: Any, n0: int) -> Path:
    """A shortest action sequence to state ``g``: its discoverers, back to the start."""
    chain = []
    while g >= n0:
        chain.append(g)
        g = parent[g]
    asked: list[list[int]] = [[] for _ in range(T.parts)]
    for c in chain:
        asked[owner[c]].append(c)
    answers = T.call("discovered_by", [(a,) for a in asked])
    action: dict[int, Hashable] = {}
    for a, got in zip(asked, answers, strict=True):
        action.update(zip(a, got, strict=True))
    return Path([action[c] for c in reversed(chain)])


def _worker_error(
    T: Transport,
    status: tuple[Any, ...],
    g: int,
    parent: Any,
    owner: Any,
    n0: int,
    labels0: list[Hashable],
    reps0: list[Any] | None,
) -> ExplorationError:
    """The error a worker's status stands for, with the label and trace of its state."""
    trace = _trace(T, g, parent, owner, n0)
    label, shown = T.call("label_of", [((g if owner[g] == p else None),) for p in range(T.parts)])[
        owner[g]
    ]
    return error_for(status, label, shown, trace, keyed=reps0 is not None)


def _recording(pieces: list[dict[str, Any]], n: int, expanded: int, n0: int) -> Recording:
    """The recording of the whole search, from each partition's states and transitions."""
    every: list[Hashable] = list(itertools.chain.from_iterable(p["labels"] for p in pieces))
    if len(every) != n:
        raise ExplorationError(
            f"the partitions hold {len(every)} states, not the {n} numbered",
            state=None,
            trace=Path(),
        )
    labels: list[Hashable] = (
        pick(every, np.argsort(np.concatenate([piece["gid"] for piece in pieces])).tolist())
        if n
        else []
    )
    # Equal states hashed alike have one owner; only hashes of pickles can differ.
    if any(piece["pickled"] for piece in pieces) and len(set(labels)) != n:
        seen: dict[Hashable, int] = {}
        for g, label in enumerate(labels):
            if label in seen:
                raise ExplorationError(
                    f"the states {labels[seen[label]]!r} and {label!r} are equal but their "
                    "hashes differ between processes (they pickle differently); give key= a "
                    "function that maps states to tuples of numbers and strings",
                    state=label,
                    trace=Path(),
                )
            seen[label] = g
    actions: list[Hashable] = []
    act_index: dict[Hashable, int] = {}
    acts = []
    for piece in pieces:
        local = np.array(
            [act_index.setdefault(a, len(act_index)) for a in piece["actions"]] or [0],
            dtype=np.int32,
        )
        acts.append(local[piece["act"]] if len(piece["act"]) else piece["act"])
    actions = list(act_index)
    src = np.concatenate([p["src"] for p in pieces])
    pos = np.concatenate([p["pos"] for p in pieces])
    dst = np.concatenate([p["dst"] for p in pieces])
    act = np.concatenate(acts)
    probs = [p["prob"] for p in pieces]
    prob = None
    if any(p is not None for p in probs):
        prob = np.concatenate(
            [
                p if p is not None else np.full(len(piece["src"]), np.nan)
                for p, piece in zip(probs, pieces, strict=True)
            ]
        )
    order = np.lexsort((pos, src))  # the order the serial search records them in
    src, dst, act = src[order], dst[order], act[order]
    cnt = np.bincount(src, minlength=expanded)[:expanded].astype(np.int32)
    return Recording(
        labels,
        actions,
        n0,
        cnt,
        dst.astype(np.int32),
        act.astype(np.int32),
        None if prob is None else prob[order],
    )
