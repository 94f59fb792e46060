"""The runs of a sweep: their identity (a stable key), the grid expanded, one run executed.

Responsibility: turn a :class:`~robot.sweep.config.SweepConfig` into runs and
execute one run in a worker, turning every failure into a record.
"""

from __future__ import annotations

import hashlib
import importlib
import itertools
import math
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from lts._validate import require_seed
from robot.errors import SweepError, SweepTypeError
from robot.sweep.config import DEFAULT_RUN, SweepConfig, canonical, set_dotted

__all__ = ["SweepRun", "expand", "run_key"]

#: Hex digits of the SHA-256 kept in a run key: 64 bits, collisions are negligible.
KEY_DIGITS = 16


def check_config(config: object) -> None:
    """Raise :class:`~robot.errors.SweepTypeError` unless ``config`` is a :class:`SweepConfig`."""
    if not isinstance(config, SweepConfig):
        raise SweepTypeError(f"config must be a SweepConfig, got {type(config).__name__}")


def run_key(params: Mapping[str, Any], seed: int) -> str:
    """The identity of a run: a stable hash of its parameters and seed.

    The same parameters (whatever their order) and seed give the same key on
    every machine and Python version; a change to any fixed or swept
    parameter gives another key, so old results are never taken for new.

    Examples
    --------
    >>> run_key({"delta": 50, "eps": 10}, 0) == run_key({"eps": 10, "delta": 50}, 0)
    True
    >>> run_key({"delta": 50}, 0) == run_key({"delta": 50}, 1)
    False
    >>> len(run_key({}, 0))
    16
    """
    if not isinstance(params, Mapping):
        raise SweepTypeError(f"params must be a mapping, got {type(params).__name__}")
    require_seed(seed)
    text = canonical({"params": dict(params), "seed": seed})
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:KEY_DIGITS]


@dataclass(frozen=True)
class SweepRun:
    """One run of a sweep: a grid point with a seed.

    Attributes
    ----------
    key : str
        :func:`run_key` of ``params`` and ``seed``.
    point : tuple of (str, object)
        The swept parameters' values, in grid order.
    seed : int
    params : mapping
        Everything passed to the run function: the fixed parameters and the point.

    Examples
    --------
    >>> run = expand(SweepConfig(grid={"eps": [10]}, seeds=[7], metrics=["m"]))[0]
    >>> run.point, run.seed, run.params, run.key == run_key({"eps": 10}, 7)
    ((('eps', 10),), 7, {'eps': 10}, True)
    """

    key: str
    point: tuple[tuple[str, Any], ...]
    seed: int
    params: Mapping[str, Any]


def expand(config: SweepConfig) -> list[SweepRun]:
    """Every run of a sweep, seed by seed, so early results cover the whole grid.

    Examples
    --------
    >>> config = SweepConfig(grid={"d": [1, 2]}, seeds=[0, 1], metrics=["m"], base={"a": "I"})
    >>> [(run.point, run.seed) for run in expand(config)]
    [((('d', 1),), 0), ((('d', 2),), 0), ((('d', 1),), 1), ((('d', 2),), 1)]
    >>> expand(config)[0].params
    {'a': 'I', 'd': 1}

    A dotted name sweeps a nested option (in TOML, ``sim.noise = [0, 5]``
    under ``[grid]``), merged into the fixed table:

    >>> config = SweepConfig(
    ...     grid={"sim": {"noise": [0, 5]}}, seeds=[0], metrics=["m"], base={"sim": {"dt": 1}}
    ... )
    >>> [run.params for run in expand(config)]
    [{'sim': {'dt': 1, 'noise': 0}}, {'sim': {'dt': 1, 'noise': 5}}]
    """
    check_config(config)
    names = list(config.grid)
    points = [tuple(zip(names, values, strict=True)) for values in _product(config)]
    runs = []
    for seed in config.seeds:
        for point in points:
            params = dict(config.base)
            for name, value in point:
                set_dotted(params, name, value)
            runs.append(SweepRun(run_key(params, seed), point, seed, params))
    return runs


def _product(config: SweepConfig) -> Iterable[tuple[Any, ...]]:
    return itertools.product(*config.grid.values())


def resolve_run(run: Callable[..., Any] | str | None, config: SweepConfig) -> Callable[..., Any]:
    if callable(run):
        return run
    if run is not None and not isinstance(run, str):
        raise SweepTypeError(f"run must be a callable or 'module:function', got {run!r}")
    name = run if run is not None else (config.run or DEFAULT_RUN)
    module_name, sep, attr = name.partition(":")
    if not sep:
        module_name, _, attr = name.rpartition(".")
    if not module_name or not attr:
        raise SweepError(f"sweep.run: expected 'module:function', got {name!r}")
    try:
        module = importlib.import_module(module_name)
    except ImportError as err:
        raise SweepError(f"sweep.run: cannot import {module_name!r} for {name!r}: {err}") from err
    function = getattr(module, attr, None)
    if not callable(function):
        raise SweepError(f"sweep.run: module {module_name!r} has no function {attr!r}")
    return function


def one_line(err: BaseException) -> str:
    text = " ".join(str(err).split())
    return f"{type(err).__name__}: {text}" if text else type(err).__name__


def execute_run(
    run: Callable[..., Any], params: Mapping[str, Any], seed: int, metrics: Sequence[str]
) -> dict[str, Any]:
    """Run one configuration in a worker; every failure becomes a record, not a raise."""
    start = time.perf_counter()
    try:
        result = run(dict(params), seed=seed)
        if not isinstance(result, Mapping):
            raise TypeError(f"the run function returned {type(result).__name__}, not a mapping")
        values = {}
        for metric in metrics:
            if metric not in result:
                raise KeyError(
                    f"the run returned no metric {metric!r}; it returned {sorted(result)}"
                )
            if result[metric] is None:  # undefined, e.g. a run too short for its window
                values[metric] = math.nan
                continue
            try:
                values[metric] = float(result[metric])
            except (TypeError, ValueError):
                raise TypeError(f"metric {metric!r} is not a number: {result[metric]!r}") from None
    except Exception as err:
        return {"status": "error", "error": one_line(err), "elapsed_s": _since(start)}
    return {"status": "ok", "metrics": values, "error": "", "elapsed_s": _since(start)}


def _since(start: float) -> float:
    return round(time.perf_counter() - start, 6)
