"""``lts.explore(..., workers=N, scheduler=...)``: the serial world, whatever the partitioning.

The partitioned search is held to the serial one on drawn systems with
bounds: in this process with one to three partitions (many examples, the
outcomes still pickled between them), in two local worker processes, and
on a Dask ``LocalCluster``. Errors in a worker are reported as the serial
search reports them, and an interrupt leaves no worker process behind.
"""

from __future__ import annotations

import os
import pickle
import signal
import subprocess
import sys
import textwrap
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import lts
from lts import _parallel, _search
from tests.lts.explore_support import (
    BOUNDS,
    SYSTEMS,
    Table,
    bounds,
    same_compiled,
    same_graph,
    tables,
)


def in_process(
    initial: Any, successors: Any, parts: int, *, compiled: bool = False, **options: Any
) -> Any:
    """The partitioned search with ``parts`` partitions in this process."""
    rec = _parallel.explore_partitioned(
        initial if isinstance(initial, list) else [initial],
        successors,
        options.pop("key", None),
        max_states=options.get("max_states"),
        max_depth=options.get("max_depth"),
        workers=parts,
        scheduler=None,
        progress=_search.ProgressBar(False, None, after=0),
        transport=lambda payload: _parallel.InProcess(parts, payload),
    )
    core = _search.compiled_core or _search.python_core
    return _search.to_compiled(rec, core) if compiled else _search.to_graph(rec)


def keyed(table: Table) -> Any:
    """The table's system with states wrapped in a list (unhashable) and a key that unwraps."""

    def successors(state: list[int]) -> list[tuple[Any, ...]]:
        return [(o[0], [o[1]], *o[2:]) for o in table[state[0]]]

    return successors


def first(state: list[int]) -> int:
    return state[0]


class TestPartitionsInThisProcess:
    @settings(max_examples=150)
    @given(tables(), bounds(), st.integers(1, 3))
    def test_drawn_systems(self, table: Table, options: dict[str, int], parts: int) -> None:
        same_graph(
            in_process(0, table.__getitem__, parts, **options),
            lts.explore(0, table.__getitem__, **options),
        )
        same_compiled(
            in_process(0, table.__getitem__, parts, compiled=True, **options),
            lts.explore(0, table.__getitem__, compiled=True, **options),
        )

    @given(tables(), bounds(), st.integers(2, 3))
    def test_drawn_systems_with_a_key(
        self, table: Table, options: dict[str, int], parts: int
    ) -> None:
        same_graph(
            in_process([[0]], keyed(table), parts, key=first, **options),
            lts.explore([[0]], keyed(table), key=first, **options),
        )

    @pytest.mark.parametrize("name", sorted(SYSTEMS))
    @pytest.mark.parametrize("options", BOUNDS, ids=str)
    def test_every_system_of_the_suite(self, name: str, options: dict[str, int]) -> None:
        initial, successors, key = SYSTEMS[name]()
        same_graph(
            in_process(initial, successors, 3, key=key, **options),
            lts.explore(initial, successors, key=key, **options),
        )


class Tagged:
    """Equal by ``v`` alone, but pickled with its ``tag``: equal states whose pickles differ."""

    def __init__(self, v: int, tag: int) -> None:
        self.v, self.tag = v, tag

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Tagged) and other.v == self.v

    def __hash__(self) -> int:
        return hash(self.v)

    def __repr__(self) -> str:
        return f"Tagged({self.v})"


def _tagged(x: Tagged) -> list[tuple[Any, ...]]:
    return [("a", Tagged((x.v + 1) % 5, x.tag + 1)), ("b", Tagged((x.v + 2) % 5, x.tag + 7))]


class TestStatesHashedByTheirPickles:
    def test_equal_states_that_pickle_differently_are_an_error(self) -> None:
        assert len(lts.explore(Tagged(0, 0), _tagged)) == 5  # serially: five states
        with pytest.raises(lts.ExplorationError, match="are equal but their hashes differ"):
            in_process(Tagged(0, 0), _tagged, 3)

    def test_only_hashes_of_pickles_are_noted(self) -> None:
        # In a fresh process: values hashed by value leave the note unset (the final
        # comparison of every state is skipped), a value hashed by its pickle sets it.
        code = textwrap.dedent(
            """
            import fractions
            from lts import _partition
            for x in (1, 2.5, True, None, "s", b"b", (1, ("a", 2.0)), frozenset({3}), 1 + 2j):
                _partition.stable_hash(x)
            print(_partition.hashed_by_pickle())
            _partition.stable_hash((1, fractions.Fraction(1, 3)))  # a Number: by value
            print(_partition.hashed_by_pickle())
            _partition.stable_hash((1, [2]))
            print(_partition.hashed_by_pickle())
            """
        )
        out = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, check=True
        ).stdout.split()
        assert out == ["False", "False", "True"]


def _failing(x: int) -> list[tuple[Any, ...]]:
    if x == 6:
        raise KeyError("no rule for six")
    return [("inc", x + 1), ("double", 2 * x)]


def _bad_probability(x: int) -> list[tuple[Any, ...]]:
    return [("inc", x + 1, 1.0)] if x < 3 else [("slip", 0, 0.25)]


def _key_fails(x: int) -> int:
    if x == 5:
        raise ValueError("no key for five")
    return x


def _found_then_fails(x: int) -> Any:
    if x != 0:
        return
    yield ("a", 1)
    yield ("a", 2)
    yield ("a", 3)
    raise RuntimeError("after the bound")


def _same_error(serial: BaseException, parallel: BaseException) -> None:
    assert type(parallel) is type(serial)
    assert str(parallel) == str(serial)
    assert parallel.state == serial.state  # type: ignore[attr-defined]
    assert parallel.trace == serial.trace  # type: ignore[attr-defined]
    assert type(parallel.__cause__) is type(serial.__cause__)


ERRORS = [
    ({"successors": _failing}, {}),
    ({"successors": _bad_probability}, {}),
    ({"successors": _failing}, {"max_depth": 4}),
    ({"successors": lambda x: [("inc", x + 1)]}, {"key": _key_fails}),
]


class TestErrors:
    @pytest.mark.parametrize(("system", "options"), ERRORS)
    @pytest.mark.parametrize("parts", [1, 2, 3])
    def test_reported_as_the_serial_search_reports_them(
        self, system: dict[str, Any], options: dict[str, Any], parts: int
    ) -> None:
        with pytest.raises(lts.ExplorationError) as serial:
            lts.explore(1, system["successors"], **options)
        with pytest.raises(lts.ExplorationError) as parallel:
            in_process(1, system["successors"], parts, **options)
        _same_error(serial.value, parallel.value)

    def test_an_error_past_the_bound_is_no_error(self) -> None:
        G = lts.explore(0, _found_then_fails, max_states=3)  # 0 is cut before it fails
        assert list(G) == [0] and G.graph["frontier"] == {0}
        same_graph(in_process(0, _found_then_fails, 2, max_states=3), G)
        with pytest.raises(lts.ExplorationError, match="after the bound"):
            in_process(0, _found_then_fails, 2, max_states=4)

    def test_a_changed_state(self) -> None:
        from tests.lts.test_explore import Counter, bump

        with pytest.raises(lts.ExplorationError) as serial:
            lts.explore(Counter(0), bump)
        with pytest.raises(lts.ExplorationError) as parallel:
            in_process(Counter(0), bump, 2)
        _same_error(serial.value, parallel.value)


class Unpicklable:
    """A successor function that refuses to be pickled (it holds a live resource, say)."""

    def __call__(self, x: int) -> list[tuple[str, int]]:
        return []

    def __reduce__(self) -> Any:
        raise TypeError("a live connection cannot be pickled")


class TestLocalProcesses:
    """Two worker processes (spawned: each call starts them, so few examples)."""

    @settings(max_examples=6, deadline=None, suppress_health_check=list(HealthCheck))
    @given(tables(max_states=6), bounds())
    def test_drawn_systems(self, table: Table, options: dict[str, int]) -> None:
        same_graph(
            lts.explore(0, table.__getitem__, workers=2, **options),
            lts.explore(0, table.__getitem__, **options),
        )

    @pytest.mark.parametrize(
        ("name", "options"),
        [("lava-grid", {}), ("slippery-ledge", {}), ("hanoi-3", {"max_states": 11})],
    )
    def test_systems_of_the_suite(self, name: str, options: dict[str, int]) -> None:
        initial, successors, key = SYSTEMS[name]()
        same_compiled(
            lts.explore(initial, successors, key=key, workers=2, compiled=True, **options),
            lts.explore(initial, successors, key=key, compiled=True, **options),
        )

    def test_an_error_in_a_worker(self) -> None:
        with pytest.raises(lts.ExplorationError) as serial:
            lts.explore(1, _failing)
        with pytest.raises(lts.ExplorationError) as parallel:
            lts.explore(1, _failing, workers=2)
        _same_error(serial.value, parallel.value)
        assert "no rule for six" in str(parallel.value)

    def test_an_unpicklable_successor_function_before_any_work(
        self, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        import multiprocessing

        started = []
        monkeypatch.setattr(
            multiprocessing.get_context("spawn"), "Process", lambda *a, **k: started.append(1)
        )
        with pytest.raises(lts.ExplorationError, match="cannot be sent to worker processes"):
            lts.explore(0, Unpicklable(), workers=2)
        assert started == []


@pytest.fixture(scope="module")
def dask_client() -> Iterator[Any]:
    distributed = pytest.importorskip("distributed")
    import logging

    with (
        distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=":0",
            silence_logs=logging.ERROR,
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        yield client


class TestDask:
    @settings(max_examples=12, deadline=None, suppress_health_check=list(HealthCheck))
    @given(tables(max_states=6), bounds())
    def test_drawn_systems_on_a_local_cluster(
        self, dask_client: Any, table: Table, options: dict[str, int]
    ) -> None:
        same_graph(
            lts.explore(0, table.__getitem__, workers=2, scheduler=dask_client, **options),
            lts.explore(0, table.__getitem__, **options),
        )

    def test_the_local_cluster_by_name(self) -> None:
        pytest.importorskip("distributed")
        initial, successors, key = SYSTEMS["lava-grid"]()
        same_compiled(
            lts.explore(
                initial, successors, key=key, workers=2, scheduler="local-cluster", compiled=True
            ),
            lts.explore(initial, successors, key=key, compiled=True),
        )

    def test_an_error_on_a_dask_worker(self, dask_client: Any) -> None:
        with pytest.raises(lts.ExplorationError) as serial:
            lts.explore(1, lambda x: [("inc", x + 1)], key=_key_fails)
        with pytest.raises(lts.ExplorationError) as parallel:
            lts.explore(1, lambda x: [("inc", x + 1)], key=_key_fails, scheduler=dask_client)
        _same_error(serial.value, parallel.value)

    def test_an_unpicklable_successor_function(self, dask_client: Any) -> None:
        with pytest.raises(lts.ExplorationError, match="cannot be sent to the Dask workers"):
            lts.explore(0, Unpicklable(), scheduler=dask_client)

    def test_an_unreachable_scheduler(self, monkeypatch: pytest.MonkeyPatch) -> None:
        pytest.importorskip("distributed")
        monkeypatch.setattr(_parallel, "CONNECT_TIMEOUT", "1s")
        with pytest.raises(lts.LtsError, match="cannot reach the Dask scheduler"):
            lts.explore(0, lambda x: [], scheduler="tcp://127.0.0.1:9")


class TestOptions:
    @pytest.mark.parametrize(
        ("options", "error"),
        [
            ({"workers": 0}, lts.LtsError),
            ({"workers": 1.5}, lts.LtsTypeError),
            ({"workers": True}, lts.LtsTypeError),
            ({"scheduler": 5}, lts.LtsTypeError),
            ({"compiled": "yes"}, lts.LtsTypeError),
        ],
        ids=str,
    )
    def test_bad_options(self, options: dict[str, Any], error: type) -> None:
        with pytest.raises(error):
            lts.explore(0, lambda x: [], **options)

    def test_one_worker_is_the_serial_search(self) -> None:
        G = lts.explore(0, lambda x: [("inc", (x + 1) % 3)], workers=1)
        assert sorted(G) == [0, 1, 2]

    def test_the_payload_pickles_for_a_worker(self) -> None:
        blob = _parallel.dumps((lambda x: [("a", x)], None, None))
        assert pickle.loads(blob)[0](3) == [("a", 3)]


SCRIPT = """
import os, sys, time
from pathlib import Path
import lts

MARK = Path(sys.argv[1])

def slow(x):
    MARK.touch()  # in a worker: the exploration has begun
    time.sleep(0.002)
    return [("inc", x + 1), ("double", 2 * x)]

if __name__ == "__main__":
    try:
        lts.explore(1, slow, workers=2, progress=False)
    except lts.ExplorationInterrupted as err:
        print(err, flush=True)
        sys.exit(130)
    print("finished", flush=True)
"""


def _children(pid: int) -> set[int]:
    """The processes whose parent is ``pid``, and theirs (from /proc)."""
    found: set[int] = set()
    frontier = {pid}
    while frontier:
        parents, frontier = frontier, set()
        for entry in os.listdir("/proc"):
            if not entry.isdigit():
                continue
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
            except OSError:
                continue
            ppid = int(stat.rsplit(")", 1)[1].split()[1])
            if ppid in parents and int(entry) not in found:
                found.add(int(entry))
                frontier.add(int(entry))
    return found


def _alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("whole_group", [True, False], ids=["ctrl-c", "sigint-to-parent"])
def test_sigint_during_a_parallel_exploration_leaves_no_worker(
    tmp_path: Path, whole_group: bool
) -> None:
    script = tmp_path / "explore_and_interrupt.py"
    script.write_text(textwrap.dedent(SCRIPT))
    mark = tmp_path / "started"
    proc = subprocess.Popen(
        [sys.executable, str(script), str(mark)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group, as a terminal's job is
    )
    try:
        deadline = time.monotonic() + 120
        while not mark.exists() and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        assert mark.exists(), "the workers never started"
        children = _children(proc.pid)
        assert len(children) >= 2
        if whole_group:
            os.killpg(proc.pid, signal.SIGINT)  # what Ctrl-C does: every process of the job
        else:
            os.kill(proc.pid, signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:  # pragma: no cover - the test failed
            proc.kill()
            proc.communicate()
    assert proc.returncode == 130, err
    lines = out.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("exploration interrupted after "), out
    assert "every worker process has ended" in lines[0]
    assert "Traceback" not in err
    deadline = time.monotonic() + 10
    while any(_alive(pid) for pid in children) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not [pid for pid in children if _alive(pid)]
