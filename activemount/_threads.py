"""One BLAS thread for computations made of many small matrix products.

Their matrices are small (tens of states), so BLAS threads only cost start-up time, and a result should not
depend on the thread count an earlier computation in the process left behind: with one thread the sums run
in one order, the last bits are reproducible.
"""

from __future__ import annotations

import functools

__all__ = ["one_blas_thread"]


def one_blas_thread(fn):
    """Decorator: run ``fn`` with BLAS limited to one thread (``threadpoolctl``), restored afterwards.

    Parameters
    ----------
    fn : callable

    Returns
    -------
    callable
        ``fn`` with the same signature and docstring.
    """

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        from threadpoolctl import threadpool_limits

        with threadpool_limits(limits=1, user_api="blas"):
            return fn(*args, **kwargs)

    return wrapper
