"""Parameter sweeps: seeds × arenas × parameters, on local processes or on Dask.

After the reproduction (SPEC §5) the next question is how the result depends
on ``δ``, ``ε``, noise and arena over many seeds. A sweep is a grid of
parameters crossed with a list of seeds; every pair (grid point, seed) is one
*run* of a run function, by default :func:`robot.experiment.run_config`, which
takes the fields of a :class:`~robot.experiment.RunConfig` and returns a
:class:`~robot.experiment.RunMetrics` (scalar metrics, read by name).

The engine is not home-made: runs go to a
:class:`concurrent.futures.ProcessPoolExecutor` on this machine by default, or
to a Dask cluster (:mod:`dask.distributed`, the optional extra ``cluster``:
``python -m pip install -e '.[cluster]'`` from a clone) when a scheduler is
given. Results are
appended to ``results.csv`` as they arrive, one row per run, keyed by a stable
hash of the run's parameters and seed, so that an interrupted sweep resumes
and runs only what is missing. A failed run is recorded with its error and
does not stop the sweep; it is retried only on request. At the end come a
summary (mean and 95 % Student-t confidence interval per grid point and
metric) and a sensitivity plot (each metric against each swept parameter).

A sweep is described by a TOML file::

    [sweep]
    seeds = 5                        # seeds 0..4, or a list such as [0, 1, 7]
    metrics = ["accuracy_last", "balanced_accuracy_last"]
    out = "sweep-delta-eps"          # the command line: under the current folder
    # run = "robot.experiment:run_config"   # the default

    [base]                           # fixed fields of every run's RunConfig
    arena = "I"
    steps = 300

    [grid]                           # swept parameters: every combination
    delta = [50, 100, 200]
    eps = [10, 20]

The package's modules, one responsibility each: :mod:`~robot.sweep.config`
(what a sweep is), :mod:`~robot.sweep.runs` (its runs and their keys),
:mod:`~robot.sweep.results` (``results.csv``), :mod:`~robot.sweep.summary`
(the statistics), :mod:`~robot.sweep.plot` (the sensitivity plot),
:mod:`~robot.sweep.run` (:func:`run_sweep`). The executors are
:mod:`robot.engine`'s, shared with :mod:`robot.reproduce`; the subcommand
``reversibility sweep`` is :mod:`reversibility_cli.sweep`'s.
"""

from __future__ import annotations

from robot.engine import LOCAL_CLUSTER, SYNCHRONOUS
from robot.errors import SweepError
from robot.sweep.config import (
    DEFAULT_RUN,
    ID_COLUMNS,
    PLOT_FILE,
    RESULTS_FILE,
    SUMMARY_FILE,
    TAIL_COLUMNS,
    SweepConfig,
    load_config,
)
from robot.sweep.plot import LOG_RATIO, MAX_LINES, plot_sensitivity
from robot.sweep.results import read_results
from robot.sweep.run import SweepResult, run_sweep
from robot.sweep.runs import KEY_DIGITS, SweepRun, expand, run_key
from robot.sweep.summary import CI_LEVEL, SummaryRow, mean_ci, summarize

__all__ = [
    "CI_LEVEL",
    "DEFAULT_RUN",
    "ID_COLUMNS",
    "KEY_DIGITS",
    "LOCAL_CLUSTER",
    "LOG_RATIO",
    "MAX_LINES",
    "PLOT_FILE",
    "RESULTS_FILE",
    "SUMMARY_FILE",
    "SYNCHRONOUS",
    "TAIL_COLUMNS",
    "SummaryRow",
    "SweepConfig",
    "SweepError",
    "SweepResult",
    "SweepRun",
    "expand",
    "load_config",
    "mean_ci",
    "plot_sensitivity",
    "read_results",
    "run_key",
    "run_sweep",
    "summarize",
]
