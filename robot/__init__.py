"""The Khepera II robot: interface, simulator, serial driver and the paper's experiment."""

# The interface is light (no pymunk): the simulator stays behind ``robot.sim``.
from robot.interface import (
    A1,
    A2,
    A3,
    A4,
    A5,
    A6,
    ACTIONS_1D,
    ACTIONS_2D,
    Action,
    MoveResult,
    Robot,
    State,
)

__all__: list[str] = [
    "A1",
    "A2",
    "A3",
    "A4",
    "A5",
    "A6",
    "ACTIONS_1D",
    "ACTIONS_2D",
    "Action",
    "MoveResult",
    "Robot",
    "State",
]

# ``import robot`` changes no other library's state: the ``khepera-sim://`` URLs are
# opened by the driver itself, or by pyserial inside ``robot.emulator.registered()``.
