"""Labelled transition systems ("worlds") for reversibility analysis.

A world is a :class:`networkx.MultiDiGraph` whose edge keys are the action
labels (SPEC §2.1). This package holds the constructors and queries, the
metrics, the compiled numpy form, the bounded path world and Hypothesis
strategies. It knows nothing of reversibility.

Examples
--------
>>> import lts
>>> G = lts.from_transitions([("closed", "open", "open"), ("open", "close", "closed")])
>>> sorted(lts.post(G, "closed", "open"))
['open']
"""

from lts import metrics
from lts.aut import read_aut, write_aut
from lts.compiled import CompiledLTS, compile
from lts.core import (
    actions,
    check_world,
    enabled,
    from_transitions,
    is_deterministic,
    post,
    pre,
    transitions,
)
from lts.drn import read_drn, write_drn
from lts.errors import (
    BudgetExceeded,
    ExplorationError,
    ExplorationInterrupted,
    LtsError,
    LtsFormatError,
    LtsTypeError,
    OutcomeError,
    OutcomeTypeError,
    ReversibilityError,
)
from lts.exploration import explore, explore_arrays
from lts.gym import from_gymnasium
from lts.labels import Path
from lts.paths import DEFAULT_PATH_BUDGET, loops, path_closure, post_sequence
from lts.prism import read_prism, write_prism
from lts.storage import load, save

__all__ = [
    "DEFAULT_PATH_BUDGET",
    "BudgetExceeded",
    "CompiledLTS",
    "ExplorationError",
    "ExplorationInterrupted",
    "LtsError",
    "LtsFormatError",
    "LtsTypeError",
    "OutcomeError",
    "OutcomeTypeError",
    "Path",
    "ReversibilityError",
    "actions",
    "check_world",
    "compile",
    "enabled",
    "explore",
    "explore_arrays",
    "from_gymnasium",
    "from_transitions",
    "is_deterministic",
    "load",
    "loops",
    "metrics",
    "path_closure",
    "post",
    "post_sequence",
    "pre",
    "read_aut",
    "read_drn",
    "read_prism",
    "save",
    "transitions",
    "write_aut",
    "write_drn",
    "write_prism",
]

# ``lts.examples`` and ``lts.strategies`` (which imports Hypothesis) load on
# first use, so ``import lts`` stays light while ``lts.strategies.worlds``
# works as SPEC §4 writes it.
_LAZY_SUBMODULES = ("examples", "strategies")


def __getattr__(name: str) -> object:
    if name in _LAZY_SUBMODULES:
        import importlib

        return importlib.import_module(f"lts.{name}")
    raise AttributeError(f"module 'lts' has no attribute {name!r}")
