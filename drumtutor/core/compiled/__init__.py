"""Compiled code: numba imported only when a kernel first runs (``lazyjit``) and the
kernels compiled ahead of time into one extension module (``aot``)."""
