"""Products of single 3-vectors in plain floats.

``numpy.cross`` is general (broadcasting, axis moves) and costs ~100 us a call on this
machine for two 3-vectors; the arm planner makes thousands of such calls for one kit
(the elbow's cone, the forearm's frame, stroke axes). This gives the same numbers (the
same products and differences in the same order, so bit for bit) in a few microseconds.
"""
from __future__ import annotations

import numpy as np


def cross(a, b) -> np.ndarray:
    """``numpy.cross(a, b)`` for two 3-vectors (float arrays, lists or tuples)."""
    a0, a1, a2 = a.tolist() if isinstance(a, np.ndarray) else map(float, a)
    b0, b1, b2 = b.tolist() if isinstance(b, np.ndarray) else map(float, b)
    return np.array((a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0))
