"""Every kind of world the test suite builds, collected for the interchange round trips.

The shipped examples (``lts.examples`` and the systems of
``reversibility.examples`` explored), explorations with several initial
states and with a frontier, path worlds (``lts.Path`` labels), the shared
``.aut`` files, and the Gymnasium toy-text worlds (``prob`` on every edge)
when Gymnasium is installed; the drawn worlds come from
``lts.strategies.worlds`` in the tests themselves.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import networkx as nx

import lts
from lts import examples
from reversibility import examples as systems

#: The Gymnasium toy-text worlds (environment id, options) and, for the
#: comparison with Storm, the states to reach (None: the terminal states).
GYM = [
    ("FrozenLake-v1", {"map_name": "4x4", "is_slippery": True}, "last"),
    ("FrozenLake-v1", {"map_name": "8x8", "is_slippery": True}, "last"),
    ("FrozenLake-v1", {"map_name": "4x4", "is_slippery": False}, "last"),
    ("CliffWalking-v1", {}, None),
    ("Taxi-v4", {}, None),
]


def gym_world(env_id: str, options: dict[str, object]) -> nx.MultiDiGraph:
    return lts.from_gymnasium(env_id, env_kwargs=options)


def gym_targets(G: nx.MultiDiGraph, which: str | None) -> set[object]:
    if which == "last":
        return {max(G.nodes)}  # FrozenLake's goal cell
    return set(G.graph["terminal"])


def example_worlds() -> Iterator[tuple[str, nx.MultiDiGraph]]:
    yield "door", examples.door()
    yield "slippery_ledge", examples.slippery_ledge()
    yield "wheel_line", examples.wheel_line()
    yield "pushing_corridor", examples.pushing_corridor()
    yield "sokoban", examples.sokoban()
    yield "door, paths of length 2", lts.path_closure(examples.door(), 2)
    for name in ("sliding_puzzle", "hanoi", "counter", "migrations"):
        initial, successors = getattr(systems, name)()
        yield f"explored {name}", lts.explore(initial, successors)
    env, successors, key = systems.lava_grid()
    yield "explored lava_grid", lts.explore(env, successors, key=key)
    initial, successors = systems.counter(6)
    yield "explored from two states", lts.explore([0, 3], successors)
    yield "explored with a frontier", lts.explore(initial, successors, max_states=3)
    yield (
        "explored, string states",
        lts.explore("a", lambda s: [("grow", s + "a")] if len(s) < 4 else [("reset", "a")]),
    )


def shared_worlds(shared: Path) -> Iterator[tuple[str, nx.MultiDiGraph]]:
    for path in sorted((shared / "aut").glob("*.aut")):
        yield path.name, lts.read_aut(path)
