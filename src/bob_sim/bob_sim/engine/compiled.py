"""The numba options every kernel of the batch engine is compiled with."""

import numba
from numba import njit


def compiled(**options):
    """numba.njit, cached on disk, with numpy's error model: a float division by zero gives inf or nan
    instead of a check and a raise around every division. The model never divides by zero (distances
    are floored at eps, counts are at least 1), so the bits are the same, and the checks cost about 4%
    of a step (README, "The batch simulator")."""
    return njit(cache=True, error_model="numpy", **options)


def use_threads(count: int) -> None:
    """Run the parallel kernels (many replicas) on `count` threads."""
    numba.set_num_threads(count)
