import numpy as np
import numpy.typing as npt

def end_components(
    n: int,
    ps: npt.NDArray[np.int64],
    ptr: npt.NDArray[np.int64],
    dst: npt.NDArray[np.int32],
    cand: npt.NDArray[np.uint8],
    labels: npt.NDArray[np.int64],
) -> int: ...
