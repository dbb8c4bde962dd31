"""Which sphere can which ray meet? Culling before the ray–sphere test.

A ray tracer that tests every ray against every sphere does S·N tests for S spheres
and N rays: a thousand spheres cost a thousand times one. Yet each small sphere covers
only a few pixels. This module finds, before any ray–sphere test, the few (ray, sphere)
pairs that *can* meet, so that the exact test of :func:`course.numeric.ray_sphere_roots`
runs on those pairs only. The image stays the same to the last bit: a pair is dropped
only when the sphere lies outside every direction the ray could take.

The idea is the lecture's perspective projection, turned around. All rays of a bundle
leave one apex (the camera E for primary rays, the light for shadow rays walked
backwards). Put a screen at distance 1 in front of the apex, perpendicular to the
bundle's mean direction â (the axis), with unit vectors right and up in it; a ray
along d̂ crosses that screen at

    (u, v) = (right·d̂, up·d̂) / (â·d̂).

1. **Rays into cells.** A grid of cells over the (u, v) the rays take; every ray goes
   into the cell its (u, v) falls in.
2. **Spheres onto the screen.** A sphere with centre c (relative to the apex) and
   radius R, seen from the apex, fills the cone of half-angle α with sin α = R/|c|. In
   the plane spanned by â and right, its silhouette lies between the angles
   atan2(c·right, c·â) ± α' (α' from the sphere's shadow on that plane, R and the
   distance √((c·right)² + (c·â)²)), so every ray that meets it has u between the
   tangents of those angles; likewise for v. That rectangle of cells holds every ray
   that can meet the sphere.
3. **Pairs.** Each sphere is paired with the rays of the cells of its rectangle.

A sphere that reaches the plane through the apex parallel to the screen (c·â ≤ R) has
no bounded rectangle: it is paired with every ray. Bundles whose rays spread further
than ``MAX_ANGLE_FROM_AXIS`` from the axis are not culled (the caller tests every
pair). The sphere's radius is widened by the tangent tolerance and by rounding, so a
ray that the exact test would report as grazing is never dropped.

This is a two-level spatial index, flat and vectorised (one NumPy pass per step,
no loop over spheres or rays): the same broad phase / narrow phase split that a
bounding-volume hierarchy (BVH) makes, specialised to rays that share an apex.

Used by :mod:`course.raytrace` (notebook 07, "Many spheres").
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from course.tolerances import TOL

__all__ = ["MAX_ANGLE_FROM_AXIS", "RAYS_PER_CELL", "candidate_pairs"]

#: The widest angle between a ray and its bundle's axis that the screen of the apex
#: can hold: at 60° a cell on the screen is 4× wider than at the axis, still small.
MAX_ANGLE_FROM_AXIS = math.radians(60.0)

#: Rays per cell of the grid, on average. Fewer cells cost less to fill; smaller cells
#: pair a small sphere with fewer rays it misses. 16–64 measure alike.
RAYS_PER_CELL = 32

#: At most this many cells, so that a cell number fits in 16 bits (NumPy then sorts
#: the rays by cell with a radix sort).
_MAX_CELLS = 1 << 16


def _spread(starts: NDArray[np.intp], counts: NDArray[np.intp]) -> NDArray[np.intp]:
    """Concatenate the ranges starts[i], …, starts[i] + counts[i] − 1 in one pass."""
    total = int(counts.sum())
    if total == 0:
        return np.empty(0, dtype=np.intp)
    ends = np.cumsum(counts)
    return np.arange(total) + np.repeat(starts - (ends - counts), counts)


def _tangent_bounds(side: NDArray[np.float64], depth: NDArray[np.float64],
                    R: NDArray[np.float64]):
    """The range of side/depth over a sphere at (side, depth) of radius R, for depth > R.

    The sphere's shadow on the plane (side, depth) is the disc of radius R around
    (side, depth); the lines from the apex that touch it make the angles
    atan2(side, depth) ± asin(R/ρ), ρ = √(side² + depth²), and side/depth is the
    tangent of the angle. depth > R keeps both angles inside (−90°, 90°).
    """
    rho = np.hypot(side, depth)
    middle = np.arctan2(side, depth)
    half = np.arcsin(np.minimum(R / rho, 1.0))
    return np.tan(middle - half), np.tan(middle + half)


def candidate_pairs(apex: NDArray[np.float64], directions: NDArray[np.float64],
                    centres: NDArray[np.float64], radii: NDArray[np.float64],
                    scale: float = 1.0):
    """The (ray, sphere) pairs that can meet, for rays that leave one apex.

    Parameters
    ----------
    apex : (3,) float
        Where every ray starts (E for primary rays).
    directions : (3, N) float
        Unit directions d̂ of the rays, one column per ray.
    centres : (S, 3) float
        (h, k, l) of every sphere.
    radii : (S,) float
        r of every sphere.
    scale : float
        The size of the coordinates involved (largest absolute coordinate of the apex,
        the centres and the rays' real origins, at least 1), for the rounding margin.

    Returns
    -------
    rays, spheres : (M,) int, or None
        Pair i is ray ``rays[i]`` and sphere ``spheres[i]``. Every pair the exact test
        would report as a hit is among them. None when the rays spread too wide to cull
        (then every pair must be tested).

    Examples
    --------
    Rays along −z from the origin, over a 3° fan, and two spheres: one straight ahead,
    one far to the side. Only the first is paired, and with the rays near the middle:

    >>> angles = np.linspace(-0.05, 0.05, 101)
    >>> d = np.stack([np.sin(angles), np.zeros(101), -np.cos(angles)])
    >>> rays, spheres = candidate_pairs(np.zeros(3), d, np.array([[0, 0, -10], [8, 0, -1]]),
    ...                                 np.array([0.1, 0.5]))
    >>> sorted(set(spheres.tolist())), bool(0 < len(rays) < 101)
    ([0], True)
    """
    count = directions.shape[1]
    empty = (np.empty(0, dtype=np.intp), np.empty(0, dtype=np.intp))
    if count == 0 or len(radii) == 0:
        return empty
    axis = directions.sum(axis=1)
    axis_length = float(np.sqrt(axis @ axis))
    if not axis_length > 0:
        return None
    axis /= axis_length
    depth = axis @ directions
    if not np.min(depth) >= math.cos(MAX_ANGLE_FROM_AXIS):
        return None
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    right = np.cross(axis, helper)
    right /= np.sqrt(right @ right)
    up = np.cross(axis, right)
    u = (right @ directions) / depth
    v = (up @ directions) / depth

    # 1. Rays into cells: a grid over the (u, v) the rays take, cells about square.
    u_low, u_high = float(u.min()), float(u.max())
    v_low, v_high = float(v.min()), float(v.max())
    cells = min(_MAX_CELLS, max(1, count // RAYS_PER_CELL))
    u_extent = max(u_high - u_low, 1e-300)
    v_extent = max(v_high - v_low, 1e-300)
    columns = int(np.clip(round(math.sqrt(cells * u_extent / v_extent)), 1, cells))
    rows = max(1, min(cells // columns, _MAX_CELLS // columns))
    u_cell = u_extent / columns
    v_cell = v_extent / rows
    ray_column = np.minimum(((u - u_low) / u_cell).astype(np.intp), columns - 1)
    ray_row = np.minimum(((v - v_low) / v_cell).astype(np.intp), rows - 1)
    ray_cell = (ray_row * columns + ray_column).astype(np.uint16 if columns * rows <= _MAX_CELLS else np.intp)
    by_cell = np.argsort(ray_cell, kind="stable")
    cell_counts = np.bincount(ray_cell, minlength=columns * rows)
    cell_starts = np.cumsum(cell_counts) - cell_counts

    # 2. Spheres onto the screen. R covers the tangent band of the exact test and the
    # rounding of the rays' directions and of the (u, v) above.
    offsets = centres - apex
    side_u = offsets @ right
    side_v = offsets @ up
    ahead = offsets @ axis
    distance = np.sqrt(np.einsum("ij,ij->i", offsets, offsets))
    R = radii * (1.0 + TOL.tangent) + 8.0 * TOL.rounding * (distance + scale)
    everywhere = ahead <= R
    behind = ahead < -R
    bounded = np.flatnonzero(~everywhere)
    u_from, u_to = _tangent_bounds(side_u[bounded], ahead[bounded], R[bounded])
    v_from, v_to = _tangent_bounds(side_v[bounded], ahead[bounded], R[bounded])
    # A margin far above the rounding of u and v (≈ 1e-16 relative) and far below a cell.
    margin_u = 1e-9 * (1.0 + np.abs(u_from) + np.abs(u_to))
    margin_v = 1e-9 * (1.0 + np.abs(v_from) + np.abs(v_to))
    first_column = np.floor((u_from - margin_u - u_low) / u_cell)
    last_column = np.floor((u_to + margin_u - u_low) / u_cell)
    first_row = np.floor((v_from - margin_v - v_low) / v_cell)
    last_row = np.floor((v_to + margin_v - v_low) / v_cell)
    seen = (last_column >= 0) & (first_column <= columns - 1) & (last_row >= 0) & (first_row <= rows - 1)
    bounded = bounded[seen]
    first_column = np.clip(first_column[seen], 0, columns - 1).astype(np.intp)
    last_column = np.clip(last_column[seen], 0, columns - 1).astype(np.intp)
    first_row = np.clip(first_row[seen], 0, rows - 1).astype(np.intp)
    last_row = np.clip(last_row[seen], 0, rows - 1).astype(np.intp)

    # 3. Pairs: every cell of each sphere's rectangle, then every ray of each cell.
    widths = last_column - first_column + 1
    heights = last_row - first_row + 1
    local = _spread(np.zeros(len(bounded), dtype=np.intp), widths * heights)
    owner = np.repeat(np.arange(len(bounded)), widths * heights)
    cell = ((first_row[owner] + local // widths[owner]) * columns
            + first_column[owner] + local % widths[owner])
    in_cell = cell_counts[cell]
    rays = by_cell[_spread(cell_starts[cell], in_cell)]
    spheres = np.repeat(bounded[owner], in_cell)
    around = np.flatnonzero(everywhere & ~behind)
    if around.size:
        rays = np.concatenate([rays, np.tile(np.arange(count), around.size)])
        spheres = np.concatenate([spheres, np.repeat(around, count)])
    return rays, spheres
