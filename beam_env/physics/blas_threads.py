"""One BLAS thread for the solver's small linear algebra, scoped to the library's own calls.

The solver's matrices have 5 to 16 rows. On them an OpenBLAS thread pool only costs: its threads
spin-wait for work, and when the other cores are busy (a second env process, the ES workers, a
test run) a batched ``expm`` of a few hundred 7 x 7 matrices that takes a millisecond on one thread
takes hundreds. :func:`one_blas_thread` limits BLAS to one thread for the duration of a call
(threadpoolctl, the field's library for this) and restores the user's setting after; the numbers
are the same (OpenBLAS splits a product's output, not its sums, over its threads).
"""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Iterator
from typing import Any

__all__ = ["one_blas_thread"]

_controller: Any = None
_lock = threading.Lock()


@contextlib.contextmanager
def one_blas_thread() -> Iterator[None]:
    """A context in which the loaded BLAS libraries use one thread (their setting is restored on exit)."""
    global _controller
    if _controller is None:
        with _lock:
            if _controller is None:
                import numpy  # noqa: F401  (their BLAS libraries must be loaded to be found)
                import scipy.linalg  # noqa: F401
                from threadpoolctl import ThreadpoolController

                _controller = ThreadpoolController()
    with _controller.limit(limits=1, user_api="blas"):
        yield
