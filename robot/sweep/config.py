"""A sweep's description: the grid, the seeds, the metrics (``[sweep]``, ``[base]``, ``[grid]``).

Responsibility: read and validate what a sweep is, from a TOML file or its
tables, with errors that name the offending key; nothing here runs anything.
"""

from __future__ import annotations

import json
import math
import os
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lts._validate import require_path
from robot.errors import SweepError, SweepTypeError

__all__ = ["DEFAULT_RUN", "SweepConfig", "load_config"]

#: The run function used when neither the caller nor the config names one.
DEFAULT_RUN = "robot.experiment:run_config"
#: The file names inside a sweep's output folder.
RESULTS_FILE, SUMMARY_FILE, PLOT_FILE = "results.csv", "summary.csv", "sensitivity.png"
#: Columns of ``results.csv`` that are not parameters or metrics.
ID_COLUMNS = ("key", "status", "seed")
TAIL_COLUMNS = ("elapsed_s", "error")

_SWEEP_KEYS = ("seeds", "metrics", "out", "run", "workers")
_TABLES = ("sweep", "base", "grid")


def canonical(value: Any) -> str:
    return json.dumps(value, sort_keys=True, separators=(",", ":"), default=str)


def _check_name(name: Any, where: str) -> str:
    if not isinstance(name, str) or not name:
        raise SweepError(f"{where}: names must be non-empty strings, got {name!r}")
    if name in ID_COLUMNS or name in TAIL_COLUMNS:
        raise SweepError(
            f"{where}: {name!r} is a reserved column of {RESULTS_FILE}; "
            f"reserved: {', '.join(ID_COLUMNS + TAIL_COLUMNS)}"
        )
    return name


def _flatten(grid: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    # A TOML table inside [grid] (``sim.noise = [...]``) sweeps a nested option.
    flat: dict[str, Any] = {}
    for name, value in grid.items():
        if isinstance(value, Mapping):
            flat.update(_flatten(value, f"{prefix}{name}."))
        else:
            flat[f"{prefix}{name}"] = value
    return flat


def _check_path(base: Mapping[str, Any], name: str) -> None:
    node: Any = base
    parts = name.split(".")
    for depth, part in enumerate(parts):
        if not isinstance(node, Mapping) or part not in node:
            return
        node = node[part]
        if depth + 1 < len(parts) and not isinstance(node, Mapping):
            inner = ".".join(parts[: depth + 1])
            raise SweepError(f"grid.{name}: base.{inner} is {node!r}, not a table of options")
    raise SweepError(f"grid.{name}: {name!r} is both fixed (in base) and swept")


def set_dotted(params: dict[str, Any], name: str, value: Any) -> None:
    *outer, last = name.split(".")
    node = params
    for part in outer:
        inner = node.get(part)
        node[part] = dict(inner) if isinstance(inner, Mapping) else {}
        node = node[part]
    node[last] = value


def _seeds(value: Any) -> tuple[int, ...]:
    if isinstance(value, int) and not isinstance(value, bool):
        if value < 1:
            raise SweepError(f"sweep.seeds: a count of seeds must be at least 1, got {value}")
        return tuple(range(value))
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence) or not value:
        raise SweepError(
            f"sweep.seeds: expected a count (5 means seeds 0..4) or a non-empty list "
            f"of integers, got {value!r}"
        )
    for seed in value:
        if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
            raise SweepError(f"sweep.seeds: seeds are non-negative integers, got {seed!r}")
    if len(set(value)) != len(value):
        dup = sorted({s for s in value if list(value).count(s) > 1})
        raise SweepError(f"sweep.seeds: seed {dup[0]} is listed more than once")
    return tuple(value)


@dataclass(frozen=True)
class SweepConfig:
    """A sweep: the grid of parameters, the seeds, the metrics to collect.

    Parameters
    ----------
    grid : mapping of str to sequence
        The swept parameters, each with its non-empty list of values; the
        sweep runs every combination (in the order given). A nested table
        or a dotted name (``"sim.noise"``) sweeps an option inside a fixed
        table. May be empty: then the sweep repeats one configuration over
        the seeds.
    seeds : sequence of int
        The seeds; every grid point runs once per seed.
    metrics : sequence of str
        The metrics to collect from what the run function returns.
    base : mapping of str to object
        Fixed parameters, passed to every run beside the grid point.
    out : path or None
        The output folder; ``None`` leaves it to :func:`run_sweep`'s ``out``.
    run : str or None
        The run function as ``"module:function"``; ``None`` means
        :data:`DEFAULT_RUN`.
    workers : int or None
        How many runs at a time; ``None`` means the number of CPUs (local
        processes) or the cluster's size.

    Raises
    ------
    SweepError
        Naming the offending key: an empty value list, a parameter both fixed
        and swept, a repeated value or seed, a reserved column name.

    Examples
    --------
    >>> config = SweepConfig(grid={"delta": [50, 100]}, seeds=range(2), metrics=["accuracy_last"])
    >>> config.grid, config.seeds, config.size
    ({'delta': (50, 100)}, (0, 1), 4)
    """

    grid: Mapping[str, Sequence[Any]]
    seeds: Sequence[int]
    metrics: Sequence[str]
    base: Mapping[str, Any] = field(default_factory=dict)
    out: Path | None = None
    run: str | None = None
    workers: int | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.grid, Mapping):
            raise SweepTypeError(f"grid: expected a table of parameter lists, got {self.grid!r}")
        if not isinstance(self.base, Mapping):
            raise SweepError(f"base: expected a table of fixed parameters, got {self.base!r}")
        grid: dict[str, tuple[Any, ...]] = {}
        for name, values in _flatten(self.grid).items():
            _check_name(name, "grid")
            if isinstance(values, (str, bytes)) or not isinstance(values, Sequence) or not values:
                raise SweepError(
                    f"grid.{name}: expected a non-empty list of values, got {values!r}"
                )
            seen = [canonical(v) for v in values]
            if len(set(seen)) != len(seen):
                raise SweepError(f"grid.{name}: a value is listed more than once in {values!r}")
            _check_path(self.base, name)
            grid[name] = tuple(values)
        base = {_check_name(name, "base"): value for name, value in self.base.items()}
        if isinstance(self.metrics, str) or not isinstance(self.metrics, Sequence):
            raise SweepError(f"sweep.metrics: expected a list of names, got {self.metrics!r}")
        if not self.metrics:
            raise SweepError("sweep.metrics: name at least one metric to collect")
        metrics = tuple(_check_name(m, "sweep.metrics") for m in self.metrics)
        if len(set(metrics)) != len(metrics):
            raise SweepError(f"sweep.metrics: a metric is listed twice in {list(metrics)}")
        for metric in metrics:
            if metric in grid or metric in base:
                raise SweepError(f"sweep.metrics: {metric!r} is also the name of a parameter")
        if self.run is not None and not isinstance(self.run, str):
            raise SweepError(f"sweep.run: expected 'module:function', got {self.run!r}")
        if self.workers is not None and (
            not isinstance(self.workers, int) or isinstance(self.workers, bool) or self.workers < 1
        ):
            raise SweepError(f"sweep.workers: expected a positive integer, got {self.workers!r}")
        object.__setattr__(self, "grid", grid)
        object.__setattr__(self, "base", base)
        object.__setattr__(self, "seeds", _seeds(self.seeds))
        object.__setattr__(self, "metrics", metrics)
        if self.out is not None:
            object.__setattr__(self, "out", Path(self.out))

    @property
    def points(self) -> int:
        """The number of grid points (combinations of the swept values)."""
        return math.prod(len(v) for v in self.grid.values())

    @property
    def size(self) -> int:
        """The number of runs: grid points × seeds."""
        return self.points * len(self.seeds)

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], *, root: Path | None = None) -> SweepConfig:
        """A config from the tables of a parsed TOML file.

        Parameters
        ----------
        data : mapping
            With the tables ``sweep`` (``seeds``, ``metrics``, optional
            ``out``, ``run``, ``workers``), ``base`` (optional) and ``grid``.
        root : path, optional
            The folder a relative ``out`` is taken from (the config file's).

        Examples
        --------
        >>> config = SweepConfig.from_mapping(
        ...     {"sweep": {"seeds": [3], "metrics": ["m"]}, "grid": {"eps": [0, 10]}}
        ... )
        >>> config.seeds, config.size
        ((3,), 2)
        >>> SweepConfig.from_mapping({"sweep": {"seeds": 1, "metrics": ["m"], "seed": 4}})
        Traceback (most recent call last):
        ...
        robot.errors.SweepError: sweep.seed: unknown key; known keys: seeds, metrics, ...
        """
        if not isinstance(data, Mapping):
            raise SweepTypeError(f"a sweep is a table of tables, got {type(data).__name__}")
        for table in data:
            if table not in _TABLES:
                raise SweepError(f"{table}: unknown table; a sweep has {', '.join(_TABLES)}")
        sweep = data.get("sweep")
        if not isinstance(sweep, Mapping):
            raise SweepError("sweep: missing table [sweep] with seeds and metrics")
        for key in sweep:
            if key not in _SWEEP_KEYS:
                raise SweepError(f"sweep.{key}: unknown key; known keys: {', '.join(_SWEEP_KEYS)}")
        for key in ("seeds", "metrics"):
            if key not in sweep:
                raise SweepError(f"sweep.{key}: missing")
        out = sweep.get("out")
        if out is not None:
            if not isinstance(out, str):
                raise SweepError(f"sweep.out: expected a folder name, got {out!r}")
            out = Path(out) if root is None else root / out
        return cls(
            grid=data.get("grid", {}),
            seeds=sweep["seeds"],
            metrics=sweep["metrics"],
            base=data.get("base", {}),
            out=out,
            run=sweep.get("run"),
            workers=sweep.get("workers"),
        )


def load_config(
    source: str | os.PathLike[str] | Mapping[str, Any],
    *,
    root: str | os.PathLike[str] | None = None,
) -> SweepConfig:
    """Read a sweep from a TOML file (or from its already parsed tables).

    A relative ``out`` in the file is taken from ``root``, by default the
    file's folder, so that the sweep writes to the same place wherever it is
    started from; ``reversibility sweep`` passes the current directory.

    Parameters
    ----------
    source : path or mapping
        A TOML file, or a mapping with its tables.
    root : path, optional
        The folder a relative ``out`` is taken from (default: the file's
        folder; for a mapping, ``out`` is left as written).

    Returns
    -------
    SweepConfig

    Raises
    ------
    SweepError
        If the file cannot be read or parsed, or names an unknown key.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = pathlib.Path(tmp, "s.toml")
    ...     _ = path.write_text('[sweep]\\nseeds = 2\\nmetrics = ["m"]\\n[grid]\\nd = [1, 2]\\n')
    ...     load_config(path).size
    4
    """
    if root is not None:
        root = Path(require_path(root, "root"))
    if isinstance(source, Mapping):
        return SweepConfig.from_mapping(source, root=root)
    path = Path(require_path(source, "sweep config"))
    try:
        with path.open("rb") as f:
            data = tomllib.load(f)
    except OSError as err:
        raise SweepError(f"cannot read sweep config {str(path)!r}: {err.strerror or err}") from err
    except tomllib.TOMLDecodeError as err:
        raise SweepError(f"sweep config {str(path)!r} is not valid TOML: {err}") from err
    return SweepConfig.from_mapping(data, root=path.resolve().parent if root is None else root)
