# The compiled loops of lts/_explore.c (see its header comment; the twins are
# in lts/_search.py, lts/_codes.py and lts/_partition.py).
from collections.abc import Callable, Hashable
from typing import Any

class Tape:
    m: int
    expanded: int
    probabilistic: bool
    def __init__(self) -> None: ...
    def arrays(self) -> tuple[bytes, bytes, bytes, bytes | None]: ...

class Buffer:
    def __init__(self, format: str, capacity: int = 0) -> None: ...
    def __len__(self) -> int: ...
    def reserve(self, need: int, /) -> None: ...
    def shrink(self, size: int, /) -> None: ...

def expand(
    tape: Tape,
    successors: Callable[[Any], Any],
    key: Callable[[Any], Hashable] | None,
    index: dict[Hashable, int],
    labels: list[Hashable],
    reps: list[Any] | None,
    act_index: dict[Hashable, int],
    act_labels: list[Hashable],
    lo: int,
    hi: int,
    limit: int,
    real: Callable[[Any], float | None],
    /,
) -> tuple[Any, ...]: ...
def verify(index: dict[Hashable, int], labels: list[Hashable], /) -> int: ...
def sort_segments(cnt: Any, act: Any, dst: Any, prob: Any, /) -> int: ...
def intern_codes(
    table: Any,
    codes: Any,
    n: int,
    s0: int,
    b: int,
    index: Any,
    action: Any,
    nxt: Any,
    src: Any,
    act: Any,
    dst: Any,
    out_ptr: Any,
    m: int,
    limit: int,
    n_actions: int,
    /,
) -> tuple[int, int, int, int]: ...
def rehash(table: Any, codes: Any, n: int, /) -> None: ...
def stable_hash(x: object, fallback: Callable[[object], int], /) -> int: ...
def intern_labels(index: dict[Hashable, int], labels: list[Hashable], keys: Any, /) -> bytes: ...
def owners(keys: Any, parts: int, fallback: Callable[[object], int], /) -> bytes: ...
