"""Every public function of ``lts`` refuses bad values with the project's errors.

The sweep enumerates ``__all__`` of ``lts`` and of each of its submodules
(and the public methods of the classes they export), so a new public
function without a case here fails :func:`test_every_public_callable_has_a_case`.
Each case calls a function with one bad value and names the kind of error
expected:

* ``TYPE``: a :class:`~lts.ReversibilityError` that is also a :class:`TypeError`;
* ``VALUE``: a :class:`~lts.ReversibilityError` that is also a :class:`ValueError`;
* ``BUDGET``: a :class:`~lts.BudgetExceeded`.
"""

from __future__ import annotations

import io
import math
import os
from collections.abc import Callable
from typing import Any

import networkx as nx
import numpy as np
import pytest
from hypothesis import strategies as st

import lts
import lts.aut
import lts.compiled
import lts.core
import lts.drn
import lts.errors
import lts.examples
import lts.exploration
import lts.gym
import lts.labels
import lts.metrics
import lts.paths
import lts.prism
import lts.storage
import lts.strategies
from lts import CompiledLTS, Path
from lts.metrics import discrete, manhattan, weighted_manhattan
from tests.misuse import (
    assert_every_callable_has_a_case,
    assert_exempt_take_no_parameters,
    assert_misuse,
    case_params,
    public_callables,
)

MODULES = [
    lts,
    lts.aut,
    lts.compiled,
    lts.core,
    lts.drn,
    lts.errors,
    lts.examples,
    lts.exploration,
    lts.gym,
    lts.labels,
    lts.metrics,
    lts.paths,
    lts.prism,
    lts.storage,
    lts.strategies,
]

TYPE, VALUE, BUDGET, HYPOTHESIS = "type", "value", "budget", "hypothesis"

G = lts.from_transitions([(0, "a", 1), (1, "b", 0)])
C = lts.compile(G)
TWO_LOOPS = lts.from_transitions([(0, "a", 0), (0, "b", 0)])
TWO_OUTCOMES = lts.from_transitions([(0, "a", 0), (0, "a", 1)])
AUT = "des (0, 1, 2)\n(0, a, 1)\n"
NAN = math.nan


class _EndlessJunk:
    """A valid header, then junk for ever (a FIFO fed by a broken program)."""

    def __init__(self) -> None:
        self.given = 0

    def read(self, size: int = -1) -> bytes:
        if size is None or size < 0 or self.given > 1 << 26:
            raise AssertionError("the reader asked for the whole endless input")
        head = b"des (0, 5, 3)\n" if self.given == 0 else b""
        self.given += size
        return (head + b"\x07junk(" * (size // 6 + 1))[:size]


class _ReadsInts:
    def read(self, size: int = -1) -> int:
        return 7


def _codes_moves(codes: Any) -> Any:
    return np.arange(len(codes)), np.zeros(len(codes), int), (codes + 1) % 4


def _read(**options: Any) -> Any:
    return lts.read_aut(io.StringIO(AUT), **options)


class _Unwritable:
    """A label no interchange format writes faithfully (an arbitrary object)."""

    def __repr__(self) -> str:
        return "<unwritable>"


UNWRITABLE = lts.from_transitions([(_Unwritable(), "a", 0)])
MDP = lts.from_transitions([(0, "a", 0), (0, "a", 1), (1, "b", 0)])
for _u, _v, _p in ((0, 0, 0.5), (0, 1, 0.5), (1, 0, 1.0)):
    MDP.edges[_u, _v, "a" if _u == 0 else "b"]["prob"] = _p
DRN = (
    "@type: MDP\n@parameters\n\n@reward_models\n\n@nr_states\n1\n@nr_choices\n1\n"
    "@model\nstate 0 init\n\taction a\n\t\t0 : 1\n"
)


def _drn(text: str) -> Any:
    return lts.read_drn(io.StringIO(text))


def _tmp(name: str) -> str:
    import tempfile

    return os.path.join(tempfile.mkdtemp(), name)


def _tra(text: str) -> Any:
    path = _tmp("w.tra")
    with open(path, "w") as f:
        f.write(text)
    return lts.read_prism(path)


def _saved(edit: Callable[[str], None]) -> Any:
    """Load a saved world after ``edit(folder)`` damaged it."""
    folder = _tmp("w.lts")
    lts.save(C, folder)
    edit(folder)
    return lts.load(folder)


def _truncate(folder: str) -> None:
    with open(os.path.join(folder, "dst.npy"), "r+b") as f:
        f.truncate(f.seek(0, 2) - 1)


def _flip(folder: str) -> None:
    with open(os.path.join(folder, "dst.npy"), "r+b") as f:
        f.seek(-1, 2)
        last = f.read(1)[0]
        f.seek(-1, 2)
        f.write(bytes([last ^ 1]))


# Public callables that take no value that could be bad, with the reason.
NO_BAD_VALUES = {
    "lts.compiled.Pairs": "a named tuple of arrays that CompiledLTS.pairs() builds",
    "lts.examples.door": "takes no parameters",
    "lts.examples.slippery_ledge": "takes no parameters",
    "lts.compiled.CompiledLTS.pairs": "takes no parameters",
    "lts.compiled.CompiledLTS.to_graph": "takes no parameters",
    "lts.compiled.IntegerStates.count": "any value is counted (0 or 1), as list.count does",
    "lts.metrics.Discrete": "takes no parameters",
    "lts.metrics.Manhattan": "takes no parameters",
    "lts.metrics.Metric": "the abstract base of the metrics (NotImplementedError by convention)",
    "lts.metrics.Metric.batch": "the abstract base's loop; subclasses are swept",
    "lts.metrics.discrete": "any two values compare (0 or inf); its batch is swept",
}

# Public callables known to accept bad values, each with the strict xfail test
# that fails once they are fixed (and then moves into CASES).
KNOWN_GAPS: dict[str, str] = {}

# name -> list of (description, call, kind)
CASES: dict[str, list[tuple[str, Callable[[], Any], str]]] = {
    # lts.core
    "lts.core.actions": [("None", lambda: lts.actions(None), TYPE)],
    "lts.core.check_world": [
        ("None", lambda: lts.check_world(None), TYPE),
        ("a DiGraph", lambda: lts.check_world(nx.DiGraph()), TYPE),
    ],
    "lts.core.enabled": [
        ("None world", lambda: lts.enabled(None, 0), TYPE),
        ("unhashable state", lambda: lts.enabled(G, [0]), TYPE),
        ("unknown state", lambda: lts.enabled(G, 9), VALUE),
    ],
    "lts.core.from_transitions": [
        ("None", lambda: lts.from_transitions(None), TYPE),
        ("an int", lambda: lts.from_transitions(5), TYPE),
        ("a pair", lambda: lts.from_transitions([(0, "a")]), VALUE),
        ("unhashable state", lambda: lts.from_transitions([([0], "a", 1)]), TYPE),
        ("unhashable action", lambda: lts.from_transitions([(0, {}, 1)]), TYPE),
        ("states=None", lambda: lts.from_transitions([], states=None), TYPE),
        ("unhashable extra state", lambda: lts.from_transitions([], states=[[1]]), TYPE),
    ],
    "lts.core.is_deterministic": [("None", lambda: lts.is_deterministic(None), TYPE)],
    "lts.core.post": [
        ("None world", lambda: lts.post(None, 0, "a"), TYPE),
        ("unknown state", lambda: lts.post(G, 9, "a"), VALUE),
        ("unhashable state", lambda: lts.post(G, [0], "a"), TYPE),
        ("unhashable action", lambda: lts.post(G, 0, ["a"]), TYPE),
    ],
    "lts.core.pre": [
        ("None world", lambda: lts.pre(None, 0, "a"), TYPE),
        ("unknown state", lambda: lts.pre(G, 9, "a"), VALUE),
        ("unhashable action", lambda: lts.pre(G, 0, ["a"]), TYPE),
    ],
    "lts.core.transitions": [("None", lambda: lts.transitions(None), TYPE)],
    # lts.compiled
    "lts.compiled.compile": [
        ("None", lambda: lts.compile(None), TYPE),
        ("a DiGraph", lambda: lts.compile(nx.DiGraph()), TYPE),
    ],
    "lts.compiled.CompiledLTS.from_arrays": [
        ("2**32 wraps to 0", lambda: CompiledLTS.from_arrays(2, [2**32], [0], [1]), VALUE),
        ("2**31 wraps negative", lambda: CompiledLTS.from_arrays(2, [0], [0], [2**31]), VALUE),
        ("beyond int64", lambda: CompiledLTS.from_arrays(2, [2**70], [0], [1]), VALUE),
        ("negative", lambda: CompiledLTS.from_arrays(2, [-1], [0], [1]), VALUE),
        ("float index", lambda: CompiledLTS.from_arrays(2, [0.5], [0], [1]), TYPE),
        ("integral float", lambda: CompiledLTS.from_arrays(2, [1.0], [0], [1]), TYPE),
        ("bool index", lambda: CompiledLTS.from_arrays(2, [True], [0], [1]), TYPE),
        ("string index", lambda: CompiledLTS.from_arrays(2, ["0"], [0], [1]), TYPE),
        ("None array", lambda: CompiledLTS.from_arrays(2, None, [0], [1]), TYPE),
        ("2-D array", lambda: CompiledLTS.from_arrays(2, [[0]], [[0]], [[1]]), VALUE),
        ("unequal lengths", lambda: CompiledLTS.from_arrays(2, [0], [0], [1, 1]), VALUE),
        ("float n_states", lambda: CompiledLTS.from_arrays(2.0, [0], [0], [1]), TYPE),
        ("negative n_states", lambda: CompiledLTS.from_arrays(-1, [], [], []), VALUE),
        ("n_states 2**31", lambda: CompiledLTS.from_arrays(2**31, [], [], []), VALUE),
        ("too few labels", lambda: CompiledLTS.from_arrays(2, [0], [0], [1], states=["x"]), VALUE),
        (
            "unhashable labels",
            lambda: CompiledLTS.from_arrays(2, [0], [0], [1], states=[[0], [1]]),
            TYPE,
        ),
        ("action beyond actions", lambda: C.from_arrays(2, [0], [1], [1], actions=["a"]), VALUE),
        ("states a string", lambda: C.from_arrays(2, [0], [0], [1], states="xy"), TYPE),
    ],
    "lts.compiled.CompiledLTS.state_index": [
        ("unhashable", lambda: C.state_index([0]), TYPE),
        ("unknown", lambda: C.state_index(9), VALUE),
    ],
    "lts.compiled.CompiledLTS.action_index": [
        ("unhashable", lambda: C.action_index({}), TYPE),
        ("unknown", lambda: C.action_index("zz"), VALUE),
    ],
    "lts.compiled.CompiledLTS.derived": [
        ("a name that is not a string", lambda: C.derived(3, len), TYPE),
        ("build not callable", lambda: C.derived("x", None), TYPE),
    ],
    "lts.compiled.CompiledLTS.post": [
        ("float state", lambda: C.post(0.5, 0), TYPE),
        ("bool action", lambda: C.post(0, True), TYPE),
        ("string state", lambda: C.post("0", 0), TYPE),
        ("state out of range", lambda: C.post(9, 0), VALUE),
        ("negative state", lambda: C.post(-1, 0), VALUE),
    ],
    "lts.compiled.IntegerStates": [
        ("strings", lambda: lts.compiled.IntegerStates(["a", "b"]), TYPE),
        ("floats", lambda: lts.compiled.IntegerStates(np.array([0.5, 1.0])), TYPE),
        ("2-D", lambda: lts.compiled.IntegerStates(np.zeros((2, 2), dtype=int)), TYPE),
        ("a range with a step", lambda: lts.compiled.IntegerStates(range(0, 6, 2)), VALUE),
        (
            "beyond int64",
            lambda: lts.compiled.IntegerStates(np.array([2**64 - 1], dtype=np.uint64)),
            VALUE,
        ),
    ],
    "lts.compiled.IntegerStates.index": [
        ("a string", lambda: lts.compiled.IntegerStates(range(3)).index("1"), VALUE),
        ("a bool", lambda: lts.compiled.IntegerStates(range(3)).index(True), VALUE),
        ("not a label", lambda: lts.compiled.IntegerStates(np.array([4, 2])).index(3), VALUE),
        ("listed twice", lambda: lts.compiled.IntegerStates(np.array([4, 4])).index(4), VALUE),
        ("beyond int64", lambda: lts.compiled.IntegerStates(np.array([4])).index(2**70), VALUE),
    ],
    "lts.compiled.CompiledLTS.pair_dict": [
        ("ints for bools", lambda: C.pair_dict([1, 0]), TYPE),
        ("strings", lambda: C.pair_dict(["yes", "no"]), TYPE),
        ("None", lambda: C.pair_dict(None), TYPE),
        ("too few", lambda: C.pair_dict([True]), VALUE),
        ("2-D", lambda: C.pair_dict([[True], [False]]), VALUE),
        ("a scalar", lambda: C.pair_dict(True), VALUE),
    ],
    "lts.compiled.CompiledLTS.pre": [
        ("float state", lambda: C.pre(0.5, 0), TYPE),
        ("action out of range", lambda: C.pre(0, 7), VALUE),
    ],
    # lts.aut
    "lts.aut.read_aut": [
        ("None", lambda: lts.read_aut(None), TYPE),
        ("an int", lambda: lts.read_aut(5), TYPE),
        ("read() gives an int", lambda: lts.read_aut(_ReadsInts()), TYPE),
        ("empty path", lambda: lts.read_aut(""), VALUE),
        ("NUL in path", lambda: lts.read_aut("a\x00b"), VALUE),
        ("garbage", lambda: lts.read_aut(io.StringIO("garbage")), VALUE),
        ("2**31-1 states", lambda: lts.read_aut(io.BytesIO(b"des (0, 0, 2147483647)")), VALUE),
        ("zeros", lambda: lts.read_aut(io.BytesIO(bytes(1 << 16))), VALUE),
        ("tau a string", lambda: _read(tau="i"), TYPE),
        ("tau of ints", lambda: _read(tau=[1]), TYPE),
        ("tau None", lambda: _read(tau=None), TYPE),
        ("compiled a string", lambda: _read(compiled="yes"), TYPE),
        ("max_isolated negative", lambda: _read(max_isolated=-1), VALUE),
        ("max_isolated float", lambda: _read(max_isolated=1.5), TYPE),
        ("names an int", lambda: _read(names=3), TYPE),
        ("names=True for a file object", lambda: _read(names=True), VALUE),
        ("names a missing file", lambda: _read(names=_tmp("none.json")), VALUE),
        ("names not JSON", lambda: _read(names=lts.storage.__file__), VALUE),
        ("endless junk after the header", lambda: lts.read_aut(_EndlessJunk()), VALUE),
    ],
    "lts.aut.write_aut": [
        ("target None", lambda: lts.write_aut(G, None, initial=0), TYPE),
        ("target an int", lambda: lts.write_aut(G, 3, initial=0), TYPE),
        ("empty path", lambda: lts.write_aut(G, "", initial=0), VALUE),
        ("world None", lambda: lts.write_aut(None, io.StringIO()), TYPE),
        ("no initial state", lambda: lts.write_aut(G, io.StringIO()), VALUE),
        ("unknown initial", lambda: lts.write_aut(G, io.StringIO(), initial=9), VALUE),
        ("unhashable initial", lambda: lts.write_aut(G, io.StringIO(), initial=[0]), TYPE),
        (
            "label with a line break",
            lambda: lts.write_aut(lts.from_transitions([(0, "a\nb", 0)]), io.StringIO(), initial=0),
            VALUE,
        ),
        ("names an int", lambda: lts.write_aut(G, io.StringIO(), initial=0, names=3), TYPE),
        (
            "names=True to a file object",
            lambda: lts.write_aut(G, io.StringIO(), initial=0, names=True),
            VALUE,
        ),
        (
            "names an empty path",
            lambda: lts.write_aut(G, io.StringIO(), initial=0, names=""),
            VALUE,
        ),
        (
            "a state the sidecar cannot write",
            lambda: lts.write_aut(UNWRITABLE, _tmp("w.aut"), initial=0),
            TYPE,
        ),
    ],
    # lts.storage
    "lts.storage.save": [
        ("world None", lambda: lts.save(None, _tmp("w")), TYPE),
        ("path None", lambda: lts.save(C, None), TYPE),
        ("empty path", lambda: lts.save(C, ""), VALUE),
        ("a label it cannot write", lambda: lts.save(UNWRITABLE, _tmp("w")), TYPE),
        ("onto a file that is no saved world", lambda: lts.save(C, lts.storage.__file__), VALUE),
    ],
    "lts.storage.load": [
        ("path None", lambda: lts.load(None), TYPE),
        ("empty path", lambda: lts.load(""), VALUE),
        ("mmap a string", lambda: lts.load(_tmp("w"), mmap="yes"), TYPE),
        ("a file, not a folder", lambda: lts.load(lts.storage.__file__), VALUE),
        ("truncated", lambda: _saved(_truncate), VALUE),
        ("a flipped byte", lambda: _saved(_flip), VALUE),
        ("a missing file", lambda: _saved(lambda d: os.remove(os.path.join(d, "act.npy"))), VALUE),
    ],
    # lts.drn
    "lts.drn.write_drn": [
        ("world None", lambda: lts.write_drn(None, io.StringIO()), TYPE),
        ("target None", lambda: lts.write_drn(MDP, None), TYPE),
        ("empty path", lambda: lts.write_drn(MDP, ""), VALUE),
        ("uniform a string", lambda: lts.write_drn(MDP, io.StringIO(), uniform="no"), TYPE),
        ("labels a list", lambda: lts.write_drn(MDP, io.StringIO(), labels=["t"]), TYPE),
        (
            "a label named init",
            lambda: lts.write_drn(MDP, io.StringIO(), labels={"init": []}),
            VALUE,
        ),
        ("a label of an int", lambda: lts.write_drn(MDP, io.StringIO(), labels={3: [0]}), TYPE),
        (
            "an unknown labelled state",
            lambda: lts.write_drn(MDP, io.StringIO(), labels={"t": [7]}),
            VALUE,
        ),
        ("unknown initial", lambda: lts.write_drn(MDP, io.StringIO(), initial=9), VALUE),
        ("several outcomes, no prob", lambda: lts.write_drn(TWO_OUTCOMES, io.StringIO()), VALUE),
        ("a label it cannot write", lambda: lts.write_drn(UNWRITABLE, io.StringIO()), TYPE),
    ],
    "lts.drn.read_drn": [
        ("None", lambda: lts.read_drn(None), TYPE),
        ("an int", lambda: lts.read_drn(3), TYPE),
        ("empty path", lambda: lts.read_drn(""), VALUE),
        ("compiled a string", lambda: lts.read_drn(io.StringIO(DRN), compiled="yes"), TYPE),
        ("garbage", lambda: _drn("garbage"), VALUE),
        ("a CTMC", lambda: _drn(DRN.replace("MDP", "CTMC")), VALUE),
        ("too many states declared", lambda: _drn(DRN.replace("states\n1", "states\n2")), VALUE),
        ("a probability of 2", lambda: _drn(DRN.replace("0 : 1", "0 : 2")), VALUE),
        ("a sum of 0.5", lambda: _drn(DRN.replace("0 : 1", "0 : 0.5")), VALUE),
        ("a target out of range", lambda: _drn(DRN.replace("0 : 1", "5 : 1")), VALUE),
    ],
    # lts.prism
    "lts.prism.write_prism": [
        ("world None", lambda: lts.write_prism(None, _tmp("w")), TYPE),
        ("prefix None", lambda: lts.write_prism(MDP, None), TYPE),
        ("empty prefix", lambda: lts.write_prism(MDP, ""), VALUE),
        ("uniform None", lambda: lts.write_prism(MDP, _tmp("w"), uniform=None), TYPE),
        (
            "a label with a blank",
            lambda: lts.write_prism(MDP, _tmp("w"), labels={"a b": []}),
            VALUE,
        ),
        ("labels a set", lambda: lts.write_prism(MDP, _tmp("w"), labels={"t"}), TYPE),
        ("several outcomes, no prob", lambda: lts.write_prism(TWO_OUTCOMES, _tmp("w")), VALUE),
    ],
    "lts.prism.read_prism": [
        ("None", lambda: lts.read_prism(None), TYPE),
        ("empty path", lambda: lts.read_prism(""), VALUE),
        ("lab an int", lambda: lts.read_prism(_tmp("w.tra"), lab=3), TYPE),
        ("garbage", lambda: _tra("garbage\n"), VALUE),
        ("a state out of range", lambda: _tra("1 1 1\n0 0 3 1.0\n"), VALUE),
        ("a miscount", lambda: _tra("1 1 2\n0 0 0 1.0\n"), VALUE),
        ("a sum of 0.5", lambda: _tra("1 1 1\n0 0 0 0.5\n"), VALUE),
    ],
    # lts.gym
    "lts.gym.from_gymnasium": [
        ("an int", lambda: lts.from_gymnasium(42), TYPE),
        ("None", lambda: lts.from_gymnasium(None), TYPE),
        ("outcomes an int", lambda: lts.from_gymnasium({0: {0: 7}}), TYPE),
        ("outcomes a string", lambda: lts.from_gymnasium({0: {0: "abcd"}}), TYPE),
        ("a pair outcome", lambda: lts.from_gymnasium({0: {0: [(1.0, 0)]}}), VALUE),
        ("prob a string", lambda: lts.from_gymnasium({0: {0: [("x", 0, 0.0, False)]}}), TYPE),
        ("prob None", lambda: lts.from_gymnasium({0: {0: [(None, 0, 0.0, False)]}}), TYPE),
        ("prob NaN", lambda: lts.from_gymnasium({0: {0: [(NAN, 0, 0.0, False)]}}), VALUE),
        ("reward None", lambda: lts.from_gymnasium({0: {0: [(1.0, 0, None, False)]}}), TYPE),
        ("reward NaN", lambda: lts.from_gymnasium({0: {0: [(1.0, 0, NAN, False)]}}), VALUE),
        ("unhashable next", lambda: lts.from_gymnasium([{0: [(1.0, [0], 0.0, False)]}]), TYPE),
        ("terminated a str", lambda: lts.from_gymnasium({0: {0: [(1.0, 0, 0.0, "no")]}}), TYPE),
        ("unhashable initial", lambda: lts.from_gymnasium({0: {}}, initial=[0]), TYPE),
        ("unknown initial", lambda: lts.from_gymnasium({0: {}}, initial=1), VALUE),
        ("env_kwargs on a table", lambda: lts.from_gymnasium({0: {}}, env_kwargs={"a": 1}), VALUE),
        ("unknown id", lambda: lts.from_gymnasium("NoSuchLake-v9"), VALUE),
        ("env_kwargs an int", lambda: lts.from_gymnasium("FrozenLake-v1", env_kwargs=5), TYPE),
        (
            "unknown env_kwargs",
            lambda: lts.from_gymnasium("FrozenLake-v1", env_kwargs={"bogus": 1}),
            VALUE,
        ),
    ],
    # lts.labels
    "lts.labels.Path": [
        ("None", lambda: Path(None), TYPE),
        ("an int", lambda: Path(5), TYPE),
        ("unhashable action", lambda: Path([[1]]), TYPE),
        ("plus an int", lambda: Path("ab") + 5, TYPE),
    ],
    # lts.metrics
    "lts.metrics.Discrete.batch": [
        ("None", lambda: discrete.batch(None, []), TYPE),
        ("strings", lambda: discrete.batch("ab", "cd"), TYPE),
        ("unequal lengths", lambda: discrete.batch([1], [1, 2]), VALUE),
    ],
    "lts.metrics.manhattan": [
        ("None coordinate", lambda: manhattan((None, 0), (0, 0)), TYPE),
        ("string coordinate", lambda: manhattan(("1",), (1,)), TYPE),
        ("complex coordinate", lambda: manhattan((1j,), (1,)), TYPE),
        ("unequal lengths", lambda: manhattan((0,), (0, 1)), VALUE),
        ("a scalar", lambda: manhattan(5, 5), VALUE),
    ],
    "lts.metrics.Manhattan.batch": [
        ("None coordinate", lambda: manhattan.batch([(None, 0)], [(0, 0)]), TYPE),
        ("None", lambda: manhattan.batch(None, None), TYPE),
        ("unequal counts", lambda: manhattan.batch(np.zeros((2, 2)), np.zeros((3, 2))), VALUE),
        ("1-D", lambda: manhattan.batch([1, 2], [1, 2]), VALUE),
    ],
    "lts.metrics.weighted_manhattan": [
        ("None", lambda: weighted_manhattan(None), TYPE),
        ("strings", lambda: weighted_manhattan(["a"]), TYPE),
        ("negative", lambda: weighted_manhattan([-1]), VALUE),
        ("NaN", lambda: weighted_manhattan([NAN]), VALUE),
        ("wrong length", lambda: weighted_manhattan([1])((0, 0), (0, 0)), VALUE),
        ("None coordinate", lambda: weighted_manhattan([1])((None,), (0,)), TYPE),
    ],
    "lts.metrics.WeightedManhattan": [
        ("None", lambda: lts.metrics.WeightedManhattan(None), TYPE),
    ],
    "lts.metrics.WeightedManhattan.batch": [
        ("None coordinate", lambda: weighted_manhattan([1]).batch([(None,)], [(0,)]), TYPE),
        ("shapes", lambda: weighted_manhattan([1]).batch([(0,)], [(0,), (1,)]), VALUE),
    ],
    # lts.paths
    "lts.paths.loops": [
        ("None world", lambda: lts.loops(None, 0, max_length=1), TYPE),
        ("negative bound", lambda: lts.loops(G, 0, max_length=-1), VALUE),
        ("float bound", lambda: lts.loops(G, 0, max_length=1.5), TYPE),
        ("unknown state", lambda: lts.loops(G, 9, max_length=1), VALUE),
        ("unhashable state", lambda: lts.loops(G, [0], max_length=1), TYPE),
        ("zero budget", lambda: lts.loops(G, 0, max_length=1, budget=0), VALUE),
        ("string budget", lambda: lts.loops(G, 0, max_length=1, budget="x"), TYPE),
        ("two self-loops, 10**6", lambda: lts.loops(TWO_LOOPS, 0, max_length=10**6), BUDGET),
    ],
    "lts.compiled.CompiledLTS": [
        (
            "index beyond int32",
            lambda: CompiledLTS([0, 1], ["a"], np.array([2**32]), [0], [1]),
            VALUE,
        ),
        ("float index", lambda: CompiledLTS([0, 1], ["a"], [0.5], [0], [1]), TYPE),
        ("negative action", lambda: CompiledLTS([0, 1], ["a"], [0], [-1], [1]), VALUE),
    ],
    "lts.exploration.explore": [
        ("successors not callable", lambda: lts.explore(0, 5), TYPE),
        ("key not callable", lambda: lts.explore(0, lambda x: [], key=3), TYPE),
        ("negative max_states", lambda: lts.explore(0, lambda x: [], max_states=-1), VALUE),
        ("string max_depth", lambda: lts.explore(0, lambda x: [], max_depth="x"), TYPE),
        ("unhashable initial state", lambda: lts.explore([[]], lambda x: []), TYPE),
        ("compiled a string", lambda: lts.explore(0, lambda x: [], compiled="yes"), TYPE),
        ("no workers", lambda: lts.explore(0, lambda x: [], workers=0), VALUE),
        ("workers a float", lambda: lts.explore(0, lambda x: [], workers=2.0), TYPE),
        ("scheduler an int", lambda: lts.explore(0, lambda x: [], scheduler=8786), TYPE),
        ("progress a string", lambda: lts.explore(0, lambda x: [], progress="on"), TYPE),
    ],
    "lts._codes.CodeSet": [
        ("floats", lambda: lts.exploration.CodeSet(np.array([0.5])), TYPE),
        ("2-D", lambda: lts.exploration.CodeSet(np.zeros((2, 2), dtype=int)), TYPE),
        ("strings", lambda: lts.exploration.CodeSet(["a"]), TYPE),
    ],
    "lts.exploration.explore_arrays": [
        ("successors not callable", lambda: lts.explore_arrays([0], None), TYPE),
        ("float codes", lambda: lts.explore_arrays([0.5], _codes_moves), TYPE),
        ("a bool code", lambda: lts.explore_arrays(True, _codes_moves), TYPE),
        ("string codes", lambda: lts.explore_arrays(["0"], _codes_moves), TYPE),
        ("codes beyond int64", lambda: lts.explore_arrays([2**64], _codes_moves), VALUE),
        ("2-D codes", lambda: lts.explore_arrays([[0, 1]], _codes_moves), TYPE),
        (
            "negative max_states",
            lambda: lts.explore_arrays([0], _codes_moves, max_states=-1),
            VALUE,
        ),
        ("string max_depth", lambda: lts.explore_arrays([0], _codes_moves, max_depth="2"), TYPE),
        ("actions a string", lambda: lts.explore_arrays([0], _codes_moves, actions="ab"), TYPE),
        ("unhashable action", lambda: lts.explore_arrays([0], _codes_moves, actions=[[1]]), TYPE),
        ("progress an int", lambda: lts.explore_arrays([0], _codes_moves, progress=1), TYPE),
    ],
    "lts.paths.path_closure": [
        ("None world", lambda: lts.path_closure(None, 1), TYPE),
        ("negative bound", lambda: lts.path_closure(G, -1), VALUE),
        ("None bound", lambda: lts.path_closure(G, None), TYPE),
        ("zero budget", lambda: lts.path_closure(G, 1, budget=0), VALUE),
        ("two self-loops, 10**9", lambda: lts.path_closure(TWO_LOOPS, 10**9), BUDGET),
    ],
    "lts.paths.post_sequence": [
        ("None world", lambda: lts.post_sequence(None, [0], "a"), TYPE),
        ("unknown source", lambda: lts.post_sequence(G, [9], "a"), VALUE),
        ("sources None", lambda: lts.post_sequence(G, None, "a"), TYPE),
        ("sources a string", lambda: lts.post_sequence(G, "01", "a"), TYPE),
        ("unhashable source", lambda: lts.post_sequence(G, [[0]], "a"), TYPE),
        ("sequence None", lambda: lts.post_sequence(G, [0], None), TYPE),
        ("unhashable action", lambda: lts.post_sequence(G, [0], [["a"]]), TYPE),
    ],
    # lts.examples
    "lts.examples.probabilistic_ledge": [
        ("slip 1", lambda: lts.examples.probabilistic_ledge(1), VALUE),
        ("slip None", lambda: lts.examples.probabilistic_ledge(None), TYPE),
        ("back_slip negative", lambda: lts.examples.probabilistic_ledge(0.1, -0.1), VALUE),
    ],
    "lts.examples.wheel_line": [
        ("negative length", lambda: lts.examples.wheel_line(-1), VALUE),
        ("string length", lambda: lts.examples.wheel_line("x"), TYPE),
        ("zero step", lambda: lts.examples.wheel_line(2, step=0), VALUE),
        ("float step", lambda: lts.examples.wheel_line(2, step=1.5), TYPE),
    ],
    "lts.examples.pushing_corridor": [
        ("too short", lambda: lts.examples.pushing_corridor(2), VALUE),
        ("None", lambda: lts.examples.pushing_corridor(None), TYPE),
    ],
    "lts.examples.sokoban": [
        ("an int", lambda: lts.examples.sokoban(5), TYPE),
        ("a bad cell", lambda: lts.examples.sokoban("zz"), VALUE),
    ],
    # lts.strategies follows Hypothesis's API style: InvalidArgument.
    "lts.strategies.worlds": [
        ("states an int", lambda: lts.strategies.worlds(states=5), HYPOTHESIS),
        ("negative size", lambda: lts.strategies.worlds(min_transitions=-1), HYPOTHESIS),
    ],
    "lts.strategies.vector_worlds": [
        ("zero dimension", lambda: lts.strategies.vector_worlds(dimension=0), HYPOTHESIS),
        ("coordinates a list", lambda: lts.strategies.vector_worlds(coordinates=[1]), HYPOTHESIS),
    ],
}


def test_every_public_callable_has_a_case() -> None:
    assert_every_callable_has_a_case(
        dict(public_callables(MODULES)),
        CASES,
        NO_BAD_VALUES,
        KNOWN_GAPS,
        globals(),
        package="lts",
    )


def test_the_exempt_ones_take_no_bad_values() -> None:
    assert_exempt_take_no_parameters(dict(public_callables(MODULES)), NO_BAD_VALUES)


ALL_CASES = case_params(CASES)


@pytest.mark.parametrize(("call", "kind"), ALL_CASES)
def test_misuse_raises_the_projects_error(call: Callable[[], Any], kind: str) -> None:
    assert_misuse(call, kind, {"budget": lts.BudgetExceeded})


def test_the_constructor_validates() -> None:
    with pytest.raises(lts.LtsError, match="4294967296"):
        CompiledLTS([0, 1], ["a"], np.array([2**32]), np.array([0]), np.array([1]))
    with pytest.raises(lts.LtsTypeError):
        CompiledLTS([0, 1], ["a"], np.array([0.5]), np.array([0]), np.array([1]))


def test_the_strategies_still_draw() -> None:
    # The sweep's Hypothesis cases fail for their argument, not always.
    assert isinstance(lts.strategies.worlds(), st.SearchStrategy)
