"""Saved worlds (``lts.save`` / ``lts.load``, issue 24 criterion 2).

A world saved and loaded -- read or memory-mapped -- answers every question
as the original does; a folder truncated, altered, incomplete or with the
wrong dtypes, shapes or indices is an ``LtsFormatError``, never a crash or
another world. With ``mmap=True`` the content is checked on first use: a
file damaged after loading is still caught, when it is read.
"""

from __future__ import annotations

import json
import os
import pickle
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
import pytest

import lts
import reversibility as rv
from lts import examples
from lts.errors import LtsError, LtsFormatError, LtsTypeError
from reversibility import examples as systems
from tests.lts.worlds import gym_targets, gym_world


def saved(C, tmp_path: Path, name: str = "w.lts") -> Path:
    folder = tmp_path / name
    lts.save(C, folder)
    return folder


def assert_same_compiled(C, D) -> None:
    assert list(D.states) == list(C.states)
    assert D.actions == C.actions
    for field in ("src", "act", "dst", "out_ptr", "in_ptr", "in_src", "in_act"):
        assert np.array_equal(getattr(D, field), getattr(C, field)), field
    assert D.graph == C.graph and D.duplicates == C.duplicates
    assert (D.prob is None) == (C.prob is None)
    if C.prob is not None:
        assert np.array_equal(D.prob, C.prob)


class TestRoundTrip:
    @pytest.mark.parametrize("mmap", [False, True])
    def test_the_arrays_labels_graph_and_prob_come_back(self, tmp_path, mmap) -> None:
        initial, successors = systems.hanoi(3)
        G = lts.explore(initial, successors)
        C = lts.compile(G)
        C.prob = np.full(C.n_transitions, 0.5)
        D = lts.load(saved(C, tmp_path), mmap=mmap)
        assert_same_compiled(C, D)
        assert D.state_index(initial) == C.state_index(initial)

    @pytest.mark.parametrize(
        "states",
        [range(4), range(3, 7), [10, -2, 5, 7], ["a", ("b", 1), frozenset({2}), lts.Path("xy")]],
    )
    def test_every_kind_of_state_labels(self, tmp_path, states) -> None:
        C = lts.CompiledLTS.from_arrays(
            4, [0, 1, 2], [0, 0, 1], [1, 2, 3], states=list(states), actions=["a", 2.5]
        )
        for mmap in (False, True):
            D = lts.load(saved(C, tmp_path), mmap=mmap)
            assert list(D.states) == list(states)
            assert D.state_index(list(states)[3]) == 3

    def test_a_networkx_world_is_compiled_first(self, tmp_path) -> None:
        D = lts.load(saved(examples.door(), tmp_path))
        assert_same_compiled(lts.compile(examples.door()), D)

    def test_saving_again_replaces_the_saved_world(self, tmp_path) -> None:
        folder = saved(lts.compile(examples.door()), tmp_path)
        lts.save(lts.compile(examples.pushing_corridor()), folder)
        assert lts.load(folder).n_states == lts.compile(examples.pushing_corridor()).n_states
        assert sorted(os.listdir(tmp_path)) == ["w.lts"]  # no temporary left behind

    def test_it_never_replaces_anything_else(self, tmp_path) -> None:
        (tmp_path / "mine").mkdir()
        (tmp_path / "mine" / "thesis.tex").write_text("precious")
        with pytest.raises(LtsError, match="not a saved world"):
            lts.save(lts.compile(examples.door()), tmp_path / "mine")
        assert (tmp_path / "mine" / "thesis.tex").read_text() == "precious"

    def test_a_label_it_cannot_write_is_named(self, tmp_path) -> None:
        C = lts.compile(lts.from_transitions([(0, np.int64(3), 1)]))
        with pytest.raises(LtsTypeError, match=r"np.int64\(3\) faithfully: its type is int64"):
            lts.save(C, tmp_path / "w")
        assert not (tmp_path / "w").exists()

    def test_a_memory_mapped_world_pickles_as_a_plain_one(self, tmp_path) -> None:
        C = lts.compile(examples.slippery_ledge())
        D = lts.load(saved(C, tmp_path), mmap=True)
        E = pickle.loads(pickle.dumps(D))
        assert type(E) is lts.CompiledLTS
        assert_same_compiled(C, E)

    def test_a_memory_mapped_world_reads_nothing_until_used(self, tmp_path) -> None:
        C = (
            lts.read_aut(
                Path(__file__).parents[3] / "shared" / "data" / "aut" / "abp.aut", compiled=True
            )
            if (Path(__file__).parents[3] / "shared").is_dir()
            else lts.compile(examples.door())
        )
        folder = saved(C, tmp_path)
        D = lts.load(folder, mmap=True)
        assert D.n_transitions == C.n_transitions  # from the metadata
        # Damaged after loading: the check comes with the first use.
        _flip_last_byte(folder / "act.npy")
        with pytest.raises(LtsFormatError, match="CRC-32"):
            D.src  # noqa: B018 - the first use reads and verifies the arrays


class TestAnswers:
    """Answers on a loaded world equal those on the original (every kind run at test scale)."""

    KINDS: ClassVar[list[dict[str, Any]]] = [
        {},
        {"pair": "weak"},
        {"hold": "weak"},
        {"reverses": "sequences", "max_length": 2},
        {"reverses": "strategies"},
        {"reverses": "strategies", "hold": "strong-cyclic"},
    ]

    @pytest.mark.parametrize("mmap", [False, True])
    def test_classify_of_every_kind(self, tmp_path, mmap) -> None:
        for G in (examples.pushing_corridor(), examples.sokoban(), examples.slippery_ledge()):
            C = lts.compile(G)
            D = lts.load(saved(C, tmp_path), mmap=mmap)
            for options in self.KINDS:
                assert np.array_equal(
                    rv.classify(D, **options).array, rv.classify(C, **options).array
                )

    @pytest.mark.parametrize("mmap", [False, True])
    def test_probabilities(self, tmp_path, mmap) -> None:
        pytest.importorskip("gymnasium")
        G = gym_world("FrozenLake-v1", {"map_name": "4x4", "is_slippery": True})
        C = lts.compile(G)
        D = lts.load(saved(C, tmp_path), mmap=mmap)
        targets = gym_targets(G, "last")
        assert np.array_equal(
            rv.return_probability(D, targets).array, rv.return_probability(C, targets).array
        )
        assert np.array_equal(
            rv.classify(D, reverses="probability", threshold=0.5),
            rv.classify(C, reverses="probability", threshold=0.5),
        )
        assert np.array_equal(
            rv.reversibility_probability(D).array, rv.reversibility_probability(C).array
        )


# --------------------------------------------------------------------------
# damage


def _flip_last_byte(path: Path) -> None:
    data = bytearray(path.read_bytes())
    data[-1] ^= 0x01
    path.write_bytes(bytes(data))


def _edit_meta(folder: Path, edit) -> None:
    meta = folder / "world.json"
    doc = json.loads(meta.read_text())
    edit(doc)
    meta.write_text(json.dumps(doc))


def _resave_array(folder: Path, name: str, arr: np.ndarray, *, fix_meta: bool) -> None:
    np.save(folder / f"{name}.npy", arr)
    if fix_meta:  # the metadata agrees: only the content checks can catch it

        def edit(doc) -> None:
            entry = doc["arrays"][name]
            entry["bytes"] = (folder / f"{name}.npy").stat().st_size
            entry["crc32"] = __import__("zlib").crc32(np.ascontiguousarray(arr).tobytes())

        _edit_meta(folder, edit)


DAMAGE = {
    "a truncated array": lambda f: os.truncate(f / "dst.npy", (f / "dst.npy").stat().st_size - 4),
    "an array cut to its header": lambda f: os.truncate(f / "src.npy", 80),
    "a flipped byte in an array": lambda f: _flip_last_byte(f / "dst.npy"),
    "a flipped byte in the labels": lambda f: _flip_last_byte(f / "states.json"),
    "a missing array": lambda f: os.remove(f / "act.npy"),
    "a missing labels file": lambda f: os.remove(f / "states.json"),
    "a missing world.json": lambda f: os.remove(f / "world.json"),
    "world.json not JSON": lambda f: (f / "world.json").write_text("{"),
    "world.json truncated": lambda f: os.truncate(f / "world.json", 40),
    "another format": lambda f: _edit_meta(f, lambda d: d.update(format="other")),
    "another version": lambda f: _edit_meta(f, lambda d: d.update(version=2)),
    "a wrong count": lambda f: _edit_meta(f, lambda d: d.update(n_transitions=4)),
    "a negative count": lambda f: _edit_meta(f, lambda d: d.update(n_states=-1)),
    "a count that is a string": lambda f: _edit_meta(f, lambda d: d.update(n_actions="2")),
    "an unknown array": lambda f: _edit_meta(f, lambda d: d["arrays"].update(extra={})),
    "a wrong recorded dtype": lambda f: _edit_meta(
        f, lambda d: d["arrays"]["src"].update(dtype="<i8")
    ),
    "a wrong recorded shape": lambda f: _edit_meta(
        f, lambda d: d["arrays"]["dst"].update(shape=[2])
    ),
    "an array of another dtype": lambda f: _resave_array(
        f, "src", np.zeros(3, dtype=np.int64), fix_meta=True
    ),
    "an array of another shape": lambda f: _resave_array(
        f, "dst", np.zeros((3, 1), dtype=np.int32), fix_meta=True
    ),
    "an index out of range": lambda f: _resave_array(
        f, "dst", np.array([1, 2, 9], dtype=np.int32), fix_meta=True
    ),
    "a negative index": lambda f: _resave_array(
        f, "act", np.array([0, -1, 0], dtype=np.int32), fix_meta=True
    ),
    "transitions out of order": lambda f: _resave_array(
        f, "src", np.array([1, 0, 2], dtype=np.int32), fix_meta=True
    ),
    "not a .npy file": lambda f: (f / "src.npy").write_bytes(b"\x93NUMPY garbage" * 9),
    "a bad action label": lambda f: _edit_meta(f, lambda d: d.update(actions=[{"set": []}, "b"])),
    "actions alike": lambda f: _edit_meta(f, lambda d: d.update(actions=["a", "a"])),
    "a bad graph": lambda f: _edit_meta(f, lambda d: d.update(graph=[1, 2])),
    "an unknown kind of states": lambda f: _edit_meta(f, lambda d: d["states"].update(kind="x")),
}


@pytest.mark.parametrize("mmap", [False, True])
@pytest.mark.parametrize("damage", sorted(DAMAGE))
def test_a_damaged_world_is_a_format_error(tmp_path, damage, mmap) -> None:
    C = lts.compile(lts.from_transitions([("x", "a", "y"), ("y", "b", "z"), ("z", "a", "x")]))
    folder = saved(C, tmp_path)
    DAMAGE[damage](folder)
    with pytest.raises(LtsFormatError):
        D = lts.load(folder, mmap=mmap)
        # A memory-mapped world checks its arrays' content on first use.
        D.src, D.prob  # noqa: B018


def test_nothing_at_the_path_is_file_not_found(tmp_path) -> None:
    with pytest.raises(FileNotFoundError):
        lts.load(tmp_path / "nowhere")


def test_a_file_is_not_a_saved_world(tmp_path) -> None:
    (tmp_path / "w").write_text("x")
    with pytest.raises(LtsFormatError, match="not a folder"):
        lts.load(tmp_path / "w")
