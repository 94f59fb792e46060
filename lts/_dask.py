"""Process hygiene shared by every Dask cluster the library starts (explorations, sweeps).

A Ctrl-C on a terminal goes to every process of the foreground group, Dask's
worker processes included; these helpers leave the interrupt to the process
that started the cluster and keep Dask's shutdown warnings off the screen,
so that an interrupted command prints its one line and nothing else.
"""

from __future__ import annotations

import contextlib
import logging
import signal
import threading
from collections.abc import Iterator
from typing import Any

__all__ = [
    "QUIET_WORKERS_S",
    "quiet_dask_logs",
    "quiet_worker_logs",
    "quiet_workers",
    "workers_ignore_sigint",
]


@contextlib.contextmanager
def workers_ignore_sigint() -> Iterator[None]:
    """Processes started in the block ignore ``SIGINT``, as the local workers do.

    A Ctrl-C on a terminal goes to every process of the foreground group:
    without this, each Dask worker would print its own ``KeyboardInterrupt``
    traceback while the parent stops the call. An ignored signal stays
    ignored across ``exec`` and Python then installs no handler for it, so
    the workers leave the interrupt to the parent, which closes the cluster.
    A Ctrl-C in the block itself (the cluster starting, about a second) is
    not seen; outside the main thread nothing is changed.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


#: How long an interrupted call waits for its local cluster's workers to quiet their logs.
QUIET_WORKERS_S = 5.0


@contextlib.contextmanager
def quiet_dask_logs() -> Iterator[None]:
    """Dask's loggers in this process at ``CRITICAL`` (then as they were).

    An interrupted call cancels its runs and closes its cluster: Dask warns
    about each (a cancelled task, a worker killed after a grace time, a
    heartbeat to the closed scheduler), which says nothing to someone who
    pressed Ctrl-C.
    """
    loggers = [logging.getLogger("distributed"), logging.getLogger("dask")]
    loggers += [
        logging.getLogger(name)
        for name in list(logging.root.manager.loggerDict)
        if name.startswith(("distributed.", "dask."))
    ]
    levels = [(logger, logger.level) for logger in loggers]
    for logger, _ in levels:
        logger.setLevel(logging.CRITICAL)
    try:
        yield
    finally:
        for logger, level in levels:
            logger.setLevel(level)


def quiet_worker_logs() -> None:
    """In a worker of a local cluster being shut down: Dask's loggers at ``CRITICAL``."""
    for name in ["distributed", "dask", *list(logging.root.manager.loggerDict)]:
        if name in ("distributed", "dask") or name.startswith(("distributed.", "dask.")):
            logging.getLogger(name).setLevel(logging.CRITICAL)


def quiet_workers(client: Any) -> None:
    """Quiet the workers of the call's own cluster (never a cluster the caller gave)."""

    def run() -> None:
        with contextlib.suppress(Exception):
            client.run(quiet_worker_logs, on_error="ignore")

    thread = threading.Thread(target=run, name="quiet-dask-workers", daemon=True)
    thread.start()
    thread.join(QUIET_WORKERS_S)  # a wedged worker does not hold the interrupt up for long
