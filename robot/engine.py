"""The one run engine: independent runs on this process, local processes or Dask.

Responsibility: hand each run (a picklable function and its arguments) to an
executor and report every result as it arrives; nothing here knows what a
run computes. Both :mod:`robot.sweep` and :mod:`robot.reproduce` run on it,
so both take the same ``scheduler``:

* ``None`` — local worker processes (:class:`~concurrent.futures.ProcessPoolExecutor`,
  started with ``spawn`` so that workers start clean whatever threads this process has);
* ``"synchronous"`` — this process, one run after another;
* ``"local-cluster"`` — a Dask ``LocalCluster`` started for the call;
* any other string — the address of a Dask scheduler (``"tcp://host:8786"``);
* a ``distributed.Client`` — used as it is, and left open.

Process hygiene. A local worker exits when its parent dies, however it dies
(``SIGKILL`` included): on Linux the kernel sends it ``SIGKILL``
(``PR_SET_PDEATHSIG``), and everywhere a watchdog thread polls the parent's
pid. Workers ignore ``SIGINT``: an interrupt is the parent's to handle, and on
one (``KeyboardInterrupt``) the parent cancels what has not started and
terminates the workers at once, so a ``Ctrl-C`` stops within a few seconds
and keeps every result already reported. Dask's own worker processes exit
with the process that started them; those of a ``"local-cluster"`` ignore
``SIGINT`` too, and an interrupted call quiets Dask's loggers while it
cancels the runs and closes the cluster, so that a Ctrl-C prints the
command's one line and nothing else.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import os
import pickle
import signal
import sys
import threading
import time
from collections.abc import Callable, Sequence
from typing import Any, TypeVar

from lts._dask import quiet_dask_logs, quiet_workers, workers_ignore_sigint
from lts._validate import require_count
from lts.errors import LtsTypeError
from robot.errors import EngineError, RobotError

__all__ = ["LOCAL_CLUSTER", "SYNCHRONOUS", "Progress", "execute", "import_distributed"]

#: The value of ``scheduler`` that starts a Dask ``LocalCluster``.
LOCAL_CLUSTER = "local-cluster"
#: The value of ``scheduler`` that runs everything in this process, one run after another.
SYNCHRONOUS = "synchronous"
#: How often a worker's watchdog looks for its parent, in seconds.
WATCHDOG_PERIOD_S = 0.5
#: The command that installs Dask's distributed scheduler, from a clone of the
#: project (the package is not published on an index).
INSTALL_HINT = "python -m pip install -e '.[cluster]'"

T = TypeVar("T")
#: A run: what identifies it for the caller, and the arguments of the run function.
Call = tuple[T, tuple[Any, ...]]


# --------------------------------------------------------------------------- workers


def _die_with_parent(parent: int) -> None:
    """Worker initializer: exit when ``parent`` is gone; leave interrupts to it."""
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


def _terminate(pool: concurrent.futures.ProcessPoolExecutor) -> None:
    """Cancel what has not started and end the workers now (Python 3.11 has no public call)."""
    processes = list(getattr(pool, "_processes", {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        with contextlib.suppress(Exception):
            process.terminate()
    for process in processes:
        with contextlib.suppress(Exception):
            process.join(timeout=5)


# --------------------------------------------------------------------------- executors


def execute(
    function: Callable[..., Any],
    calls: Sequence[Call[T]],
    on_result: Callable[[T, Any], None],
    *,
    scheduler: Any = None,
    workers: int | None = None,
    on_failure: Callable[[T, BaseException], Any] | None = None,
    error: type[RobotError] = EngineError,
) -> None:
    """Run ``function(*args)`` for every ``(item, args)`` of ``calls``; report each result.

    Parameters
    ----------
    function : callable
        The run function; for processes and Dask it must be picklable (defined
        at module level).
    calls : sequence of (item, args)
        ``item`` identifies the run for ``on_result``; ``args`` are its arguments.
    on_result : callable
        ``on_result(item, result)``, in this process, as each run finishes (in
        the order they finish).
    scheduler : None, str or distributed.Client
        Where the runs go (see the module's description); default local processes.
    workers : int, optional
        Runs at a time (local processes, local cluster); default the number of CPUs.
    on_failure : callable, optional
        ``on_failure(item, exception) -> result`` for a run that raised (or
        whose Dask worker failed); its return value is reported as the result.
        By default the exception propagates and the remaining runs are cancelled.
    error : type
        The class of the errors this call raises (a bad scheduler, a dead worker).

    Raises
    ------
    EngineError
        (or ``error``) An unpicklable function, a worker process that died, Dask
        asked for but not installed, an unreachable scheduler.

    Examples
    --------
    >>> seen = []
    >>> execute(pow, [("a", (2, 3)), ("b", (3, 2))], lambda item, r: seen.append((item, r)),
    ...         scheduler="synchronous")
    >>> seen
    [('a', 8), ('b', 9)]
    """
    for name, value in (("function", function), ("on_result", on_result)):
        if not callable(value):
            raise LtsTypeError(f"{name} must be callable, got {type(value).__name__}")
    if on_failure is not None and not callable(on_failure):
        raise LtsTypeError(f"on_failure must be callable or None, got {type(on_failure).__name__}")
    if isinstance(calls, str | bytes) or not isinstance(calls, Sequence):
        raise LtsTypeError(f"calls must be a sequence of (item, args), got {type(calls).__name__}")
    if workers is not None:
        require_count(workers, "workers", minimum=1)
    if not (scheduler is None or isinstance(scheduler, str) or hasattr(scheduler, "submit")):
        raise LtsTypeError(
            f"scheduler must be None, an address or a Dask client, got {type(scheduler).__name__}"
        )
    if not calls:
        return
    if scheduler == SYNCHRONOUS:
        for item, args in calls:
            try:
                result = function(*args)
            except Exception as err:
                if on_failure is None:
                    raise
                result = on_failure(item, err)
            on_result(item, result)
    elif scheduler is None:
        n = min(workers or os.cpu_count() or 1, len(calls))
        _run_processes(function, calls, on_result, workers=n, on_failure=on_failure, error=error)
    else:
        _run_dask(
            function,
            calls,
            on_result,
            scheduler=scheduler,
            workers=workers,
            on_failure=on_failure,
            error=error,
        )


def _run_processes(
    function: Callable[..., Any],
    calls: Sequence[Call[T]],
    on_result: Callable[[T, Any], None],
    *,
    workers: int,
    on_failure: Callable[[T, BaseException], Any] | None,
    error: type[RobotError],
) -> None:
    import multiprocessing

    try:
        pickle.dumps((function, calls[0][1]))
    except Exception as err:
        raise error(
            f"the run {function!r} with its arguments cannot be sent to worker processes "
            f"({err}); define the run function at module level, or use "
            "scheduler='synchronous'"
        ) from err
    context = multiprocessing.get_context("spawn")
    pool = concurrent.futures.ProcessPoolExecutor(
        max_workers=workers,
        mp_context=context,
        initializer=_die_with_parent,
        initargs=(os.getpid(),),
    )
    try:
        futures = {pool.submit(function, *args): item for item, args in calls}
        for future in concurrent.futures.as_completed(futures):
            item = futures[future]
            try:
                result = future.result()
            except concurrent.futures.process.BrokenProcessPool as err:
                raise error(
                    "a worker process died (killed, or out of memory); the runs finished "
                    "so far are saved, run again to resume"
                ) from err
            except Exception as err:
                if on_failure is None:
                    raise
                result = on_failure(item, err)
            on_result(item, result)
    except BaseException:
        _terminate(pool)
        raise
    pool.shutdown(wait=True)


def import_distributed(*, error: type[RobotError] = EngineError) -> Any:
    """``dask.distributed``, or an error that says how to install it.

    Examples
    --------
    >>> import_distributed().__name__
    'distributed'
    """
    if not (isinstance(error, type) and issubclass(error, RobotError)):
        raise LtsTypeError(f"error must be a RobotError class, got {error!r}")
    try:
        import distributed
    except ImportError as err:
        raise error(
            "running on a Dask cluster (--scheduler) needs dask.distributed, "
            f"which is not installed; install it from a clone of the project with: {INSTALL_HINT}"
        ) from err
    return distributed


def _run_dask(
    function: Callable[..., Any],
    calls: Sequence[Call[T]],
    on_result: Callable[[T, Any], None],
    *,
    scheduler: Any,
    workers: int | None,
    on_failure: Callable[[T, BaseException], Any] | None,
    error: type[RobotError],
) -> None:
    distributed = import_distributed(error=error)
    # Outside the cluster's stack: quiet until the cluster has closed.
    with contextlib.ExitStack() as quiet, contextlib.ExitStack() as stack:
        if isinstance(scheduler, str):
            if scheduler == LOCAL_CLUSTER:
                with workers_ignore_sigint():
                    local = distributed.LocalCluster(
                        n_workers=workers or os.cpu_count() or 1,
                        threads_per_worker=1,
                        processes=True,
                        host="127.0.0.1",
                        dashboard_address=None,
                    )
                cluster = stack.enter_context(local)
                client = stack.enter_context(distributed.Client(cluster))
            else:
                try:
                    client = stack.enter_context(distributed.Client(scheduler, timeout="10s"))
                except (OSError, TimeoutError, ValueError, TypeError) as err:
                    raise error(
                        f"cannot reach the Dask scheduler at {scheduler!r}: {err}; give "
                        f"an address such as tcp://host:8786, or '{LOCAL_CLUSTER}'"
                    ) from err
        else:  # a Client made by the caller; it stays open
            client = scheduler
        futures = [client.submit(function, *args, pure=False) for _, args in calls]
        by_key = {future.key: item for future, (item, _) in zip(futures, calls, strict=True)}
        try:
            for future in distributed.as_completed(futures):
                item = by_key[future.key]
                try:
                    result = future.result()
                except Exception as err:
                    if on_failure is None:
                        raise
                    result = on_failure(item, err)
                on_result(item, result)
                future.release()
        except BaseException as err:
            if not isinstance(err, Exception):  # Ctrl-C: one line from us, no Dask warnings
                quiet.enter_context(quiet_dask_logs())
                if scheduler == LOCAL_CLUSTER:
                    quiet_workers(client)
            with contextlib.suppress(Exception):
                client.cancel(futures)
            raise


# --------------------------------------------------------------------------- progress


class Progress:
    """Progress of a batch of runs: a bar on a terminal, otherwise one line per finished run.

    Parameters
    ----------
    total : int
        Runs to do.
    desc : str
        What is running (the bar's label and each line's prefix).
    enabled : bool
        ``False``: say nothing.
    stream : file, optional
        Where to write; default ``sys.stderr``.

    Examples
    --------
    >>> import io
    >>> out = io.StringIO()
    >>> with Progress(2, desc="sweep", stream=out) as progress:
    ...     progress.done("seed 0")
    ...     progress.done("seed 1")
    >>> print(out.getvalue().replace("\\r", ""), end="")  # doctest: +ELLIPSIS
    sweep: 1/2 runs done (seed 0; ... s)
    sweep: 2/2 runs done (seed 1; ... s)
    """

    def __init__(self, total: int, *, desc: str, enabled: bool = True, stream: Any = None) -> None:
        total = require_count(total, "total")
        if not isinstance(desc, str):
            raise LtsTypeError(f"desc must be a str, got {type(desc).__name__}")
        self.total, self.desc, self.count = total, desc, 0
        self.stream = sys.stderr if stream is None else stream
        self.enabled = enabled and total > 0
        self._start = time.monotonic()
        self._bar: Any = None
        isatty = getattr(self.stream, "isatty", None)
        if self.enabled and callable(isatty) and isatty():
            from tqdm import tqdm

            self._bar = tqdm(total=total, unit="run", desc=desc, file=self.stream)

    def done(self, what: str = "") -> None:
        """One more run finished (``what`` names it on the line)."""
        if not isinstance(what, str):
            raise LtsTypeError(f"what must be a str, got {type(what).__name__}")
        self.count += 1
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.update()
            return
        took = time.monotonic() - self._start
        detail = f"{what}; {took:.0f} s" if what else f"{took:.0f} s"
        print(
            f"{self.desc}: {self.count}/{self.total} runs done ({detail})",
            file=self.stream,
            flush=True,
        )

    def close(self) -> None:
        """Close the bar (if any)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
