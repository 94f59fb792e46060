# The compiled .aut line parser of lts/_autparse.c (see its header comment).
from typing import Any

class Parser:
    def __init__(self, n_states: int, n_transitions: int, line_limit: int) -> None: ...
    def feed(
        self,
        buffer: Any,
        start: int,
        end: int,
        src: Any,
        act: Any,
        dst: Any,
        count: int,
        line: int,
        /,
    ) -> tuple[int, int, int, int]: ...
    def intern(self, raw: bytes, /) -> int: ...
    @property
    def labels(self) -> list[str]: ...

def sort_by_source(src: Any, act: Any, dst: Any, /) -> int: ...
def count_touched(n: int, initial: int, src: Any, dst: Any, /) -> int: ...
