"""One BLAS thread for the course's tiny matrices, as an explicit call.

The models' matrices are at most 12 x 12. For such sizes OpenBLAS threads only
add synchronization, and on a busy 2-core machine they wait for each other:
a 5 s half-car simulation measured 72 ms with the default two threads and
3.5 ms with one (benchmarks/). Importing ``suspension`` changes nothing; the
lessons, the benchmarks and the test suite call :func:`limit_blas_threads`
in their first cell or setup, so a user's own NumPy code in another process
or a kernel that never asks keeps its BLAS threads.
"""

from __future__ import annotations

from numbers import Integral

__all__ = ["limit_blas_threads"]


def limit_blas_threads(threads: int = 1):
    """Limit BLAS/LAPACK (NumPy's and SciPy's) to ``threads`` threads in this process.

        threads  number of BLAS threads [-] (default 1: fastest for the course's
                 matrices of at most 12 x 12)

    Returns threadpoolctl's limiter: call its ``restore_original_limits()`` to
    undo the limit, or use it as a context manager
    (``with suspension.limit_blas_threads(): ...``) to limit one block only.
    """
    if isinstance(threads, bool) or not isinstance(threads, Integral) or threads < 1:
        raise ValueError(f"threads = {threads!r} [-] must be a positive integer")
    # Load NumPy's and SciPy's BLAS first, so that the limit reaches both libraries.
    import numpy  # noqa: F401
    import scipy.linalg  # noqa: F401
    from threadpoolctl import threadpool_limits

    return threadpool_limits(limits=int(threads), user_api="blas")
