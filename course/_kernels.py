"""The ray–sphere intersection of :mod:`course.numeric`, tuned for millions of rays.

:func:`course.numeric.intersect_ray_sphere` is written to be read: it evaluates the
lecture's formula (:func:`course.numeric.ray_sphere_hits`) on all rays at once. For
1920×1080 rays every temporary of that evaluation is a 16 MB array that lives in main
memory, not in the CPU cache. Here the same function runs on blocks of rays small
enough for their temporaries to stay in the cache, writing into the output arrays.
Each row's arithmetic is the same, so the results are the same to the last bit
(tests/test_kernels.py proves it); only the order in which memory is touched differs.

This module sits above :mod:`course.numeric` and uses only its public names; nothing in
:mod:`course.numeric` imports it.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from course.numeric import RaySphereIntersection, ray_sphere_hits

__all__ = ["RAYS_PER_BLOCK", "intersect_rows"]

#: Rays per block: 16384 keeps each (n,) temporary at 128 KB, in the L2 cache.
RAYS_PER_BLOCK = 16384

_CASE_NAMES = np.array(["none", "tangent", "two"])


def intersect_rows(eye: NDArray[np.float64], d: NDArray[np.float64], centre: NDArray[np.float64],
                   r: float, block: int = RAYS_PER_BLOCK) -> RaySphereIntersection:
    """:func:`course.numeric.intersect_ray_sphere` for checked rows, block by block.

    Parameters
    ----------
    eye : (3,) or (N, 3) float
        One eye E for every ray, or one per ray; finite.
    d : (N, 3) float
        Unit directions v̂, finite.
    centre : (3,) float
        (h, k, l).
    r : float
        r > 0.
    block : int
        Rays per block.

    Returns
    -------
    RaySphereIntersection
        With (N,) and (N, 3) arrays, equal bit for bit to intersect_ray_sphere(E, v, centre, r).
    """
    count = len(d)
    code = np.empty(count, dtype=np.intp)
    t1 = np.empty(count)
    t2 = np.empty(count)
    P1 = np.empty((count, 3))
    P2 = np.empty((count, 3))
    t_visible = np.empty(count)
    discriminant = np.empty(count)
    outputs = (code, t1, t2, P1, P2, t_visible, discriminant)
    for start in range(0, count, block):
        rows = slice(start, start + block)
        results = ray_sphere_hits(eye if eye.ndim == 1 else eye[rows], d[rows], centre, r)
        for output, result in zip(outputs, results):
            output[rows] = result
    return RaySphereIntersection(_CASE_NAMES[code], t1, t2, P1, P2, t_visible, discriminant)
