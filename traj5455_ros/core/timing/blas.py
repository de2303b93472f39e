"""One BLAS thread while planning (threadpoolctl, when installed)."""

from __future__ import annotations

import contextlib
from functools import lru_cache


def single_blas_thread():
    """A context limiting BLAS to one thread when threadpoolctl is installed.

    Planning is small dense algebra, where threads cost more than they give (docs/method.md).
    """
    controller = _blas_controller()
    return controller.limit(limits=1, user_api="blas") if controller else contextlib.nullcontext()


@lru_cache(maxsize=1)
def _blas_controller():
    # Building the controller scans the loaded libraries (milliseconds): do it once.
    try:
        from threadpoolctl import ThreadpoolController
    except ImportError:
        return None
    return ThreadpoolController()
