"""A kernel defined after numba is loaded (its module imported later) is numba's own
dispatcher, so kernels that call it type-check: with a cold numba cache the planner's
collision kernels (drumtutor/core/motion/collide.py) failed with 'Untyped global name'."""
from __future__ import annotations

import types

from drumtutor.core.compiled import lazyjit


def test_a_kernel_defined_after_loading_is_callable_from_another_kernel():
    lazyjit.materialize()
    mod = types.ModuleType("drumtutor.core._late_kernels_for_test")
    exec(  # noqa: S102 - a module of kernels defined late, as a user script would
        "from drumtutor.core.compiled.lazyjit import njit\n"
        "@njit\n"
        "def inner(x):\n"
        "    return x + 1\n"
        "@njit\n"
        "def outer(x):\n"
        "    return inner(x) * 2\n",
        mod.__dict__,
    )
    assert type(mod.inner) is not lazyjit.LazyKernel
    assert mod.outer(3) == 8
