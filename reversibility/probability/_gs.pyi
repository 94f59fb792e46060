import numpy as np
import numpy.typing as npt

def gauss_seidel(
    group_ptr: npt.NDArray[np.int64],
    edge_ptr: npt.NDArray[np.int64],
    edge_node: npt.NDArray[np.int32],
    edge_p: npt.NDArray[np.float64],
    edge_value: npt.NDArray[np.float64],
    scale: npt.NDArray[np.float64],
    values: npt.NDArray[np.float64],
    upper: bool,
    backward: bool,
) -> float: ...
