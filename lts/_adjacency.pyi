# The compiled passes of lts/_adjacency.c (see its header comment).
from collections.abc import Hashable
from typing import Any

def walk(
    succ: dict[Any, Any],
    index: dict[Hashable, int] | None,
    numbering: dict[Hashable, int],
    attribute: str | None = None,
    /,
) -> tuple[Any, ...] | None: ...
def label_pairs(
    states: tuple[Hashable, ...],
    actions: tuple[Hashable, ...],
    ps: Any,
    pa: Any,
    values: Any,
    /,
) -> dict[tuple[Hashable, Hashable], bool]: ...
