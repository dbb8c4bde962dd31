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
no bounded rectangle: it is paired with every ray. Rays that spread further than
``MAX_ANGLE_FROM_AXIS`` from their mean direction get six screens instead, on the
faces of a cube around the apex, as in a cube map. The sphere's radius is widened by the tangent tolerance and by rounding, so a
ray that the exact test would report as grazing is never dropped.

This is a two-level spatial index, flat and vectorised (one NumPy pass per step,
no loop over spheres or rays): the same broad phase / narrow phase split that a
bounding-volume hierarchy (BVH) makes, specialised to rays that share an apex.
Rays that do not share one (mirror rays) walk a BVH itself, :func:`sphere_hierarchy`
and :func:`pairs_in_hierarchy`, one NumPy pass per level of the tree.

Used by :mod:`course.raytrace` (notebook 07, "Many spheres").
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from course import validate
from course.tolerances import EPS, TOL

__all__ = [
    "LARGE_SPHERE_RATIO", "MAX_ANGLE_FROM_AXIS", "RAYS_PER_CELL", "SPHERES_PER_CLUSTER",
    "SPHERES_PER_LEAF", "PixelRectangles", "SphereClusters", "SphereHierarchy",
    "candidate_pairs", "cluster_spheres", "pairs_in_hierarchy", "pairs_near_rays", "sphere_hierarchy",
]

#: The widest angle between a ray and its bundle's axis that the screen of the apex
#: can hold: at 60° a cell on the screen is 4× wider than at the axis, still small.
MAX_ANGLE_FROM_AXIS = math.radians(60.0)

#: Rays per cell of the grid, on average. Fewer cells cost less to fill; smaller cells
#: pair a small sphere with fewer rays it misses. A pair the sphere misses costs a whole
#: exact test, a cell of the rectangle only a few index operations, so cells as fine as
#: the rays pay: counted over one 1920×1080 render (shadows and one bounce) of 10,000
#: random spheres, 32 rays per cell gave 12.1 M pairs (in the shadow rays of a few hundred
#: mirror hits, cells of 32 rays paired each with thousands of spheres), 8 gave 4.6 M,
#: 1 gave 0.71 M, and the index work fell with them (13.4 M entries to 2.2 M).
RAYS_PER_CELL = 1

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


def _ray_columns(array, name: str, what: str) -> NDArray[np.float64]:
    """A (3, N) array of finite ray origins or directions, N ≥ 0, checked with course.validate."""
    columns = validate.real_array(array, name, f"a (3, N) array of {what}s, one column per ray")
    if columns.ndim != 2 or columns.shape[0] != 3:
        raise ValueError(f"{name} has shape {columns.shape}; give a (3, N) array of {what}s, "
                         "one column (x, y, z) per ray")
    if not np.all(np.isfinite(columns)):
        raise ValueError(f"{name} contains NaN or inf; every {what} must be finite numbers")
    return columns


#: How far |d|² may be from 1 for a direction to count as a unit vector as it is: far above
#: the rounding of a normalised vector (~1e-16), far below anything the culling would notice.
_UNIT_SLACK = 1e-12


def _ray_directions(directions, name: str = "directions") -> NDArray[np.float64]:
    """(3, N) unit directions d̂ = d/|d|; a zero direction is refused.

    Directions that are unit vectors already (the ray tracer's) are returned as they are,
    without a copy: the check costs one pass over them.
    """
    columns = _ray_columns(directions, name, "direction")
    squares = np.einsum("ij,ij->j", columns, columns)
    if np.all(np.abs(squares - 1.0) <= _UNIT_SLACK):
        return columns
    unit = validate.unit_rows(columns.T, name, single=False)
    return np.ascontiguousarray(unit.T)


def _checked_spheres(centres, radii) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(S, 3) finite centres (h, k, l) and (S,) radii r > 0, S ≥ 0, as many of each."""
    centre_rows = validate.real_array(centres, "centres", "an (S, 3) array of centres (h, k, l)")
    if centre_rows.ndim != 2 or centre_rows.shape[1] != 3:
        raise ValueError(f"centres has shape {centre_rows.shape}; give an (S, 3) array, one "
                         "centre (h, k, l) per sphere")
    radius_values = validate.real_array(radii, "radii", "an (S,) array of radii r")
    if radius_values.ndim != 1:
        raise ValueError(f"radii has shape {radius_values.shape}; give an (S,) array, one "
                         "radius r per sphere")
    if len(radius_values) != len(centre_rows):
        raise ValueError(f"centres has {len(centre_rows)} spheres and radii has "
                         f"{len(radius_values)}; give one radius r per centre (h, k, l)")
    if len(radius_values):
        validate.points(centre_rows, "centres", what="a centre (h, k, l)")
        validate.scalars(radius_values, "radii", positive=True, meaning=" (a radius r > 0)")
    return centre_rows, radius_values


def _rays_of_their_own(origins, directions) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(3, N) ray origins and unit directions, one origin per direction, checked."""
    origins = _ray_columns(origins, "origins", "ray origin")
    directions = _ray_directions(directions)
    if origins.shape[1] != directions.shape[1]:
        raise ValueError(f"origins has {origins.shape[1]} rays and directions has "
                         f"{directions.shape[1]}; give one origin per direction")
    return origins, directions


def _checked_scale(scale) -> float:
    scale_value = validate.scalar(scale, "scale")
    if scale_value < 1.0:
        raise ValueError(f"scale must be ≥ 1 (the size of the coordinates involved, at least 1), "
                         f"got {scale_value:g}")
    return scale_value


def candidate_pairs(apex: NDArray[np.float64], directions: NDArray[np.float64],
                    centres: NDArray[np.float64], radii: NDArray[np.float64],
                    scale: float = 1.0):
    """The (ray, sphere) pairs that can meet, for rays that leave one apex.

    Only hits in front of the apex count (t > 0 along the ray): a sphere entirely
    behind the apex is paired with no ray.

    Parameters
    ----------
    apex : (3,) float
        Where every ray starts (E for primary rays).
    directions : (3, N) float
        Directions d̂ of the rays, one column per ray (any non-zero length: normalised here).
    centres : (S, 3) float
        (h, k, l) of every sphere.
    radii : (S,) float
        r of every sphere.
    scale : float
        The size of the coordinates involved (largest absolute coordinate of the apex,
        the centres and the rays' real origins, at least 1), for the rounding margin.

    Returns
    -------
    rays, spheres : (M,) int
        Pair i is ray ``rays[i]`` and sphere ``spheres[i]``. Every pair the exact test
        would report as a hit in front of the apex is among them.

    Examples
    --------
    Raises
    ------
    ValueError
        For arrays of the wrong shape, NaN or inf, a zero direction, a radius r ≤ 0 and a
        scale below 1.

    Rays along −z from the origin, over a 6° fan, and two spheres: one straight ahead,
    one far to the side. Only the first is paired, and only with the rays near the middle:

    >>> angles = np.linspace(-0.05, 0.05, 101)
    >>> d = np.stack([np.sin(angles), np.zeros(101), -np.cos(angles)])
    >>> rays, spheres = candidate_pairs(np.zeros(3), d, np.array([[0, 0, -10], [8, 0, -1]]),
    ...                                 np.array([0.1, 0.5]))
    >>> sorted(set(spheres.tolist())), bool(0 < len(rays) < 101)
    ([0], True)
    """
    apex = validate.point(apex, "apex", what="the apex (x, y, z)")
    directions = _ray_directions(directions)
    centres, radii = _checked_spheres(centres, radii)
    scale = _checked_scale(scale)
    count = directions.shape[1]
    if count == 0 or len(radii) == 0:
        return np.empty(0, dtype=np.intp), np.empty(0, dtype=np.intp)
    axis = directions.sum(axis=1)
    axis_length = float(np.sqrt(axis @ axis))
    if axis_length > 0:
        axis /= axis_length
        if np.min(axis @ directions) >= math.cos(MAX_ANGLE_FROM_AXIS):
            return _grid_pairs(apex, directions, np.arange(count), axis, centres, radii, scale)
    # Rays in every direction: one screen per face of a cube around the apex (each ray
    # on the face its largest component points to, at most 54.7° from the face's axis).
    face_axis = np.argmax(np.abs(directions), axis=0)
    face_sign = np.take_along_axis(directions, face_axis[None], axis=0)[0] > 0
    found = []
    for axis_number in range(3):
        for positive in (False, True):
            members = np.flatnonzero((face_axis == axis_number) & (face_sign == positive))
            if members.size:
                axis = np.zeros(3)
                axis[axis_number] = 1.0 if positive else -1.0
                rays, spheres = _grid_pairs(apex, np.take(directions, members, axis=1), members,
                                            axis, centres, radii, scale)
                found.append((rays, spheres))
    return (np.concatenate([rays for rays, _ in found]),
            np.concatenate([spheres for _, spheres in found]))


def _grid_pairs(apex, directions, ray_ids, axis, centres, radii, scale):
    """candidate_pairs for rays within MAX_ANGLE_FROM_AXIS of ``axis``; rays numbered by ray_ids."""
    count = directions.shape[1]
    depth = axis @ directions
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
    with np.errstate(over="ignore", invalid="ignore"):
        # Beyond ~1e154 the squares overflow: such a sphere is paired with every ray
        # (comparisons with NaN are False, so it lands in "everywhere", never dropped).
        distance = np.sqrt(np.einsum("ij,ij->i", offsets, offsets))
        R = radii * (1.0 + TOL.tangent) + 8.0 * TOL.rounding * (distance + scale)
        everywhere = ~(ahead > R) | ~np.isfinite(R)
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
    rays = ray_ids[by_cell[_spread(cell_starts[cell], in_cell)]]
    spheres = np.repeat(bounded[owner], in_cell)
    around = np.flatnonzero(everywhere & ~behind)
    if around.size:
        rays = np.concatenate([rays, np.tile(ray_ids, around.size)])
        spheres = np.concatenate([spheres, np.repeat(around, count)])
    return rays, spheres


class PixelRectangles:
    """Which pixels' primary rays can meet which sphere: a rectangle of pixels per sphere.

    The culling of :func:`candidate_pairs` for the primary rays, with the
    image's own pixel grid as its grid of cells. Every primary ray leaves E, and the ray
    through the pixel at (across, down) on the screen (offsets from the screen's centre,
    along right and up) crosses the plane at distance 1 in front of E, perpendicular to
    forward, at (u, v) = (across, down)/D_s, D_s the distance from E to the screen. So the
    tangent bounds of a sphere (as in :func:`candidate_pairs`) in u and v give, by the same linear
    map, the columns and rows of the pixels it can cover: no (u, v) per ray, no sorting of
    rays into cells, and the bounds are made once per image, not once per tile. A tile of
    rows then pairs each sphere whose rectangle reaches into it with the rays of its rows
    there. The margin covers the rounding of the rays' directions (a few EPS of the
    coordinates of E and the screen over D_s), so no pair the exact test would report as
    a hit in front of E is dropped; a sphere that reaches the plane through E parallel to
    the screen is paired with every ray.

    Parameters
    ----------
    centres : (S, 3) float
    radii : (S,) float
        r > 0 of every sphere.
    frame : course.raytrace.ScreenFrame
        The camera E and its screen rectangle (centre, right, up, forward, width, height).
    width, height : int
        The image size in pixels.
    within : (float, float)
        Where in its pixel each ray passes, as fractions from the pixel's left and top
        edges ((0.5, 0.5): the centre), as in ``raytrace.subpixel_positions``.
    scale : float
        The size of the coordinates involved, at least 1, for the rounding margin.

    Raises
    ------
    ValueError
        For arrays of the wrong shape, NaN or inf, a radius r ≤ 0, an image size that is no
        whole number of pixels ≥ 1, ``within`` outside [0, 1] and a scale below 1.
    """

    def __init__(self, centres: NDArray[np.float64], radii: NDArray[np.float64], frame,
                 width: int, height: int, within: tuple[float, float] = (0.5, 0.5),
                 scale: float = 1.0):
        centres, radii = _checked_spheres(centres, radii)
        width, height = validate.image_size(width, height)
        scale = _checked_scale(scale)
        within = tuple(validate.fraction(part, "within") for part in within)
        self.width = width
        towards_centre = frame.centre - frame.E
        D_s = float(np.sqrt(towards_centre @ towards_centre))
        offsets = centres - frame.E
        side_u = offsets @ frame.right
        side_v = offsets @ frame.up
        ahead = offsets @ frame.forward
        with np.errstate(over="ignore", invalid="ignore"):
            # As in _grid_pairs: R covers the tangent band of the exact test and
            # the rounding of the rays; a sphere beyond ~1e154 is paired with every ray.
            distance = np.sqrt(np.einsum("ij,ij->i", offsets, offsets))
            R = radii * (1.0 + TOL.tangent) + 8.0 * TOL.rounding * (distance + scale)
            everywhere = ~(ahead > R) | ~np.isfinite(R)
            behind = ahead < -R
        self.everywhere = np.flatnonzero(everywhere & ~behind)
        bounded = np.flatnonzero(~everywhere)
        u_from, u_to = _tangent_bounds(side_u[bounded], ahead[bounded], R[bounded])
        v_from, v_to = _tangent_bounds(side_v[bounded], ahead[bounded], R[bounded])
        # The rays' (u, v) err by the rounding of their directions, E + the screen's centre
        # + across·right + down·up, a few EPS of those coordinates over D_s, and of the
        # bounds by ~1e-16 relative: 1e-9 and 16 EPS are far above both, far below a pixel.
        u_most = frame.width / (2.0 * D_s)
        v_most = frame.height / (2.0 * D_s)
        size = (float(np.max(np.abs(frame.E))) + float(np.max(np.abs(frame.centre))) + D_s
                + frame.width + frame.height)
        margin = (1e-9 + 16.0 * EPS * size / D_s) * (1.0 + u_most + v_most)
        margin_u = margin + 1e-9 * (np.abs(u_from) + np.abs(u_to))
        margin_v = margin + 1e-9 * (np.abs(v_from) + np.abs(v_to))
        # Pixel column j has across = ((j + within[0])/width − 0.5)·screen width; row i
        # has down = (0.5 − (i + within[1])/height)·screen height. Solved for j and i,
        # widened by a thousandth of a pixel for the rounding of this division.
        to_column = D_s / frame.width * width
        to_row = D_s / frame.height * height
        first_column = np.ceil((u_from - margin_u) * to_column + 0.5 * width - within[0] - 1e-3)
        last_column = np.floor((u_to + margin_u) * to_column + 0.5 * width - within[0] + 1e-3)
        first_row = np.ceil(0.5 * height - (v_to + margin_v) * to_row - within[1] - 1e-3)
        last_row = np.floor(0.5 * height - (v_from - margin_v) * to_row - within[1] + 1e-3)
        with np.errstate(invalid="ignore"):
            seen = ((last_column >= 0) & (first_column <= width - 1)
                    & (last_row >= 0) & (first_row <= height - 1))
        self.spheres = bounded[seen]
        self.first_column = np.clip(first_column[seen], 0, width - 1).astype(np.intp)
        self.widths = np.clip(last_column[seen], 0, width - 1).astype(np.intp) - self.first_column + 1
        self.first_row = np.clip(first_row[seen], 0, height - 1).astype(np.intp)
        self.last_row = np.clip(last_row[seen], 0, height - 1).astype(np.intp)

    def pairs(self, rows: slice, everywhere: bool = True):
        """The (ray, sphere) pairs of the tile of image rows ``rows``; rays numbered in the tile.

        ``everywhere=False`` leaves out the spheres paired with every ray (``self.everywhere``),
        for a caller that tests those against all the rays at once.
        """
        top, bottom = rows.start, rows.stop - 1
        first = np.maximum(self.first_row, top)
        last = np.minimum(self.last_row, bottom)
        inside = np.flatnonzero(first <= last)
        heights = last[inside] - first[inside] + 1
        owner = np.repeat(inside, heights)
        row = first[owner] + _spread(np.zeros(len(inside), dtype=np.intp), heights)
        widths = self.widths[owner]
        rays = _spread((row - top) * self.width + self.first_column[owner], widths)
        spheres = np.repeat(self.spheres[owner], widths)
        if everywhere and self.everywhere.size:
            count = (bottom - top + 1) * self.width
            rays = np.concatenate([rays, np.tile(np.arange(count), self.everywhere.size)])
            spheres = np.concatenate([spheres, np.repeat(self.everywhere, count)])
        return rays, spheres


class SphereClusters(NamedTuple):
    """Spheres in groups of neighbours, each group inside one bounding sphere.

    Attributes
    ----------
    centres, radii : (G, 3) float and (G,) float
        The bounding sphere of each group: every sphere of the group lies inside it.
    members : (S,) int
        The sphere numbers, group after group.
    starts, counts : (G,) int
        Group g is ``members[starts[g]:starts[g] + counts[g]]``.
    """

    centres: NDArray[np.float64]
    radii: NDArray[np.float64]
    members: NDArray[np.intp]
    starts: NDArray[np.intp]
    counts: NDArray[np.intp]


#: Spheres per group of :func:`cluster_spheres`: about √S for a thousand spheres.
SPHERES_PER_CLUSTER = 32

#: A sphere whose radius is more than this many times the median radius gets a group of
#: its own in :func:`cluster_spheres`: a group's bound is at least as large as its largest
#: sphere, so a ground sphere of radius 1000 among spheres of radius 0.2 would make every
#: ray "near" the 30 small spheres grouped with it.
LARGE_SPHERE_RATIO = 10.0


def cluster_spheres(centres: NDArray[np.float64], radii: NDArray[np.float64],
                    per_cluster: int = SPHERES_PER_CLUSTER,
                    alone_above: float | None = LARGE_SPHERE_RATIO) -> SphereClusters:
    """Group the spheres by halving the set along its longest side until groups are small.

    This is the top of a bounding-volume hierarchy, cut off after a few levels: a ray
    that misses a group's bounding sphere misses all its spheres. A sphere of radius
    above ``alone_above`` times the median radius is a group of its own (its bound is the
    sphere itself); None groups every sphere with its neighbours.

    Parameters
    ----------
    centres : (S, 3) float
    radii : (S,) float
        r > 0 of every sphere.
    per_cluster : int
        At most this many spheres per group, ≥ 1.
    alone_above : float or None
        A sphere larger than this many median radii is a group of its own (> 0), or None.

    Raises
    ------
    ValueError
        For arrays of the wrong shape, NaN or inf, a radius r ≤ 0, ``per_cluster`` < 1
        and ``alone_above`` ≤ 0.
    """
    centres, radii = _checked_spheres(centres, radii)
    per_cluster = validate.count(per_cluster, "per_cluster", minimum=1)
    if alone_above is not None:
        alone_above = validate.positive(alone_above, "alone_above",
                                        " (a multiple of the median radius)")
    if not len(radii):
        nothing = np.empty(0, dtype=np.intp)
        return SphereClusters(np.empty((0, 3)), np.empty(0), nothing, nothing, nothing.copy())
    everyone = np.arange(len(radii))
    done = []
    if alone_above is not None and len(radii):
        large = radii > alone_above * np.median(radii)
        done = [np.array([k]) for k in np.flatnonzero(large)]
        everyone = everyone[~large]
    groups = [everyone] if len(everyone) else []
    while groups:
        group = groups.pop()
        if len(group) <= per_cluster:
            done.append(group)
            continue
        points = centres[group]
        longest = int(np.argmax(points.max(axis=0) - points.min(axis=0)))
        order = group[np.argsort(points[:, longest], kind="stable")]
        half = len(order) // 2
        groups += [order[:half], order[half:]]
    bound_centres = np.array([centres[g].mean(axis=0) for g in done]).reshape(-1, 3)
    with np.errstate(over="ignore"):
        # A group beyond ~1e154 gets an infinite bound: every ray is paired with it.
        bound_radii = np.array([np.max(np.sqrt(np.sum((centres[g] - c) ** 2, axis=1)) + radii[g])
                                for g, c in zip(done, bound_centres)])
    counts = np.array([len(g) for g in done], dtype=np.intp)
    members = np.concatenate(done) if done else np.empty(0, dtype=np.intp)
    return SphereClusters(bound_centres, bound_radii, members, np.cumsum(counts) - counts, counts)


class SphereHierarchy(NamedTuple):
    """A bounding-volume hierarchy (BVH) over spheres: boxes inside boxes, spheres in the leaves.

    Every node is an axis-aligned box that holds its spheres; a node that is not a leaf
    has two children, whose boxes lie inside its own. A ray that misses a node's box
    misses every sphere below it, so a ray meets only the few leaves along its path:
    about log₂ S boxes and a few spheres per leaf, where the groups of
    :class:`SphereClusters` cost every group's bound and all spheres of the groups met.

    Attributes
    ----------
    lows, highs : (B, 3) float
        The corners of each node's box: every sphere of the node, widened by the tangent
        band (r·(1 + TOL.tangent)), lies inside.
    children : (B,) int
        The first of the node's two children (the second is the next node), −1 for a leaf.
    members : (S,) int
        The sphere numbers, so ordered that every node's spheres are one run of them.
    starts, counts : (B,) int
        Node b holds ``members[starts[b]:starts[b] + counts[b]]``.
    roots : (R,) int
        The nodes no other node holds: the top of the tree, and each sphere larger than
        ``alone_above`` median radii, a leaf of its own.
    """

    lows: NDArray[np.float64]
    highs: NDArray[np.float64]
    children: NDArray[np.intp]
    members: NDArray[np.intp]
    starts: NDArray[np.intp]
    counts: NDArray[np.intp]
    roots: NDArray[np.intp]


#: Spheres per leaf of :func:`sphere_hierarchy`, at most. A box test costs about what a
#: sphere test costs, so a leaf of a few spheres saves two levels of boxes for a few
#: extra sphere tests. Measured (render at 960×540, interleaved): 1, 2 and 4 alike on the
#: RTIOW cover and on 10,000 random spheres; 8 took 1.4× as long on the RTIOW cover.
SPHERES_PER_LEAF = 4


def sphere_hierarchy(centres: NDArray[np.float64], radii: NDArray[np.float64],
                     per_leaf: int = SPHERES_PER_LEAF,
                     alone_above: float | None = LARGE_SPHERE_RATIO) -> SphereHierarchy:
    """A bounding-volume hierarchy over the spheres, built by halving along the longest side.

    As :func:`cluster_spheres`, but the halving goes on down to leaves of ``per_leaf``
    spheres, and every level is kept, with a box per node. It is built level by level with
    NumPy (one sort per level, not a Python loop over nodes). A sphere of radius above
    ``alone_above`` times the median radius is a leaf and a root of its own (a ground
    sphere of radius 1000 in a box with small spheres would make that box, and every box
    above it, 2000 across); None puts every sphere in the tree.

    Parameters
    ----------
    centres : (S, 3) float
    radii : (S,) float
        r > 0 of every sphere.
    per_leaf : int
        At most this many spheres per leaf, ≥ 1.
    alone_above : float or None
        A sphere larger than this many median radii is a root of its own (> 0), or None.

    Raises
    ------
    ValueError
        For arrays of the wrong shape, NaN or inf, a radius r ≤ 0, ``per_leaf`` < 1 and
        ``alone_above`` ≤ 0.

    Examples
    --------
    Eight spheres in a row, two per leaf: a root, two nodes below it, four leaves.

    >>> tree = sphere_hierarchy(np.array([[x, 0.0, 0.0] for x in range(8)]), np.full(8, 0.1), 2)
    >>> len(tree.lows), tree.counts.tolist(), tree.children.tolist()
    (7, [8, 4, 4, 2, 2, 2, 2], [1, 3, 5, -1, -1, -1, -1])
    """
    centres, radii = _checked_spheres(centres, radii)
    per_leaf = validate.count(per_leaf, "per_leaf", minimum=1)
    if alone_above is not None:
        alone_above = validate.positive(alone_above, "alone_above",
                                        " (a multiple of the median radius)")
    count = len(radii)
    alone = np.zeros(count, dtype=bool)
    if alone_above is not None and count:
        alone = radii > alone_above * np.median(radii)
    grouped = np.flatnonzero(~alone)
    order = grouped
    # Level by level: the nodes of a level are runs [start, start + size) of ``order``.
    level_starts = [np.zeros(1 if grouped.size else 0, dtype=np.intp)]
    level_counts = [np.full(1 if grouped.size else 0, grouped.size, dtype=np.intp)]
    level_children = []
    while True:
        starts, counts = level_starts[-1], level_counts[-1]
        split = counts > per_leaf
        if not np.any(split):
            level_children.append(np.full(len(starts), -1, dtype=np.intp))
            break
        # Each node to split is sorted along the longest side of its centres' box, then halved.
        node_of = np.repeat(np.arange(len(starts)), counts)
        position = _spread(starts, counts)
        points = centres[order[position]]
        padded = np.concatenate([points, points[-1:]])
        # The nodes of one level are disjoint runs of ``points``: reduce each run.
        local = np.cumsum(counts) - counts
        edges = np.empty(2 * len(starts), dtype=np.intp)
        edges[0::2], edges[1::2] = local, local + counts
        lowest = np.minimum.reduceat(padded, edges, axis=0)[0::2]
        highest = np.maximum.reduceat(padded, edges, axis=0)[0::2]
        longest = np.argmax(highest - lowest, axis=1)
        key = points[np.arange(len(points)), longest[node_of]]
        resorted = np.lexsort((key, node_of))
        order = order.copy()
        order[position] = order[position[resorted]]
        first_child = np.full(len(starts), -1, dtype=np.intp)
        halves = counts[split] // 2
        child_starts = np.empty(2 * int(split.sum()), dtype=np.intp)
        child_counts = np.empty_like(child_starts)
        child_starts[0::2], child_starts[1::2] = starts[split], starts[split] + halves
        child_counts[0::2], child_counts[1::2] = halves, counts[split] - halves
        offset = sum(len(level) for level in level_starts)
        first_child[split] = offset + 2 * np.arange(int(split.sum()))
        level_children.append(first_child)
        level_starts.append(child_starts)
        level_counts.append(child_counts)
    # The spheres larger than alone_above: one leaf and one root each, after the tree.
    big = np.flatnonzero(alone)
    members = np.concatenate([order, big]).astype(np.intp)
    tree_size = sum(len(level) for level in level_starts)
    starts = np.concatenate(level_starts + [grouped.size + np.arange(big.size)]).astype(np.intp)
    counts = np.concatenate(level_counts + [np.ones(big.size, dtype=np.intp)]).astype(np.intp)
    children = np.concatenate(level_children + [np.full(big.size, -1, dtype=np.intp)]).astype(np.intp)
    roots = np.concatenate([np.zeros(1 if grouped.size else 0, dtype=np.intp),
                            tree_size + np.arange(big.size)]).astype(np.intp)
    # Boxes: each leaf over its spheres, then each node as the union of its two children.
    reach = radii * (1.0 + TOL.tangent)
    sphere_lows = centres[members] - reach[members, None]
    sphere_highs = centres[members] + reach[members, None]
    nodes = len(starts)
    lows = np.empty((nodes, 3))
    highs = np.empty((nodes, 3))
    leaves = np.flatnonzero(children < 0)
    if leaves.size:
        leaf_order = leaves[np.argsort(starts[leaves], kind="stable")]
        # Leaves tile ``members`` without gaps, in order of their starts.
        lows[leaf_order] = np.minimum.reduceat(sphere_lows, starts[leaf_order], axis=0)
        highs[leaf_order] = np.maximum.reduceat(sphere_highs, starts[leaf_order], axis=0)
    offset = 0
    offsets = []
    for level in level_starts:
        offsets.append(offset)
        offset += len(level)
    for level in range(len(level_children) - 2, -1, -1):
        first_child = level_children[level]
        parents = np.flatnonzero(first_child >= 0)
        children_of = first_child[parents]
        nodes_here = offsets[level] + parents
        lows[nodes_here] = np.minimum(lows[children_of], lows[children_of + 1])
        highs[nodes_here] = np.maximum(highs[children_of], highs[children_of + 1])
    return SphereHierarchy(lows, highs, children, members, starts, counts, roots)


def pairs_in_hierarchy(origins: NDArray[np.float64], directions: NDArray[np.float64],
                       tree: SphereHierarchy, scale: float = 1.0):
    """The (ray, sphere) pairs that can meet, for rays with origins of their own, by the BVH.

    As :func:`pairs_near_rays`, with the boxes of :func:`sphere_hierarchy` in place of the
    groups' bounds: every ray starts at the roots, and at each level the (ray, box) pairs
    whose ray passes through the box (the slab test: the ray is inside the box's three
    slabs x_low ≤ x ≤ x_high, … at once, for some t ≥ 0) go on to the box's two children,
    or, at a leaf, to its spheres. One NumPy pass per level of the tree, none per ray or
    per box. The boxes are widened by far more than the rounding of the test (1e-12 of
    the scale, as in :func:`pairs_near_rays`), a comparison that NaN makes undecided keeps
    the pair, so no hit is dropped.

    Parameters
    ----------
    origins, directions : (3, N) float
        Origin and direction of every ray, one column per ray (directions of any
        non-zero length: normalised here).
    tree : SphereHierarchy
    scale : float
        The size of the coordinates involved, at least 1.

    Returns
    -------
    rays, spheres : (M,) int
        As :func:`candidate_pairs`: every pair the exact test would report as a hit in
        front of the origin is among them, and no pair twice.

    Raises
    ------
    ValueError
        For arrays of the wrong shape or different numbers of rays, NaN or inf, a zero
        direction and a scale below 1; TypeError when ``tree`` is no SphereHierarchy.

    Examples
    --------
    Two rays along +x from (−5, 0, 0), one at height 0 and one at height 3, and eight
    spheres of radius 0.4 in a row along x: the first ray is paired with every sphere,
    the second with none.

    >>> tree = sphere_hierarchy(np.array([[x, 0.0, 0.0] for x in range(8)]), np.full(8, 0.4), 2)
    >>> rays, spheres = pairs_in_hierarchy(np.array([[-5.0, -5.0], [0.0, 3.0], [0.0, 0.0]]),
    ...                                    np.array([[1.0, 1.0], [0.0, 0.0], [0.0, 0.0]]), tree)
    >>> sorted(set(rays.tolist())), sorted(spheres.tolist())
    ([0], [0, 1, 2, 3, 4, 5, 6, 7])
    """
    origins, directions = _rays_of_their_own(origins, directions)
    validate.instance(tree, SphereHierarchy, "tree", "the SphereHierarchy of sphere_hierarchy()")
    scale = _checked_scale(scale)
    count = directions.shape[1]
    nothing = np.empty(0, dtype=np.intp)
    if count == 0 or len(tree.roots) == 0:
        return nothing, nothing.copy()
    margin = 1e-12 * scale
    lows = (tree.lows - margin).T.copy()     # (3, B): one row per axis, for np.take
    highs = (tree.highs + margin).T.copy()
    with np.errstate(divide="ignore"):
        # 1/d̂ per axis, ±inf along an axis the ray does not move along.
        inverse = 1.0 / directions
    rays = np.repeat(np.arange(count), len(tree.roots))
    nodes = np.tile(tree.roots, count)
    found_rays, found_spheres = [nothing], [nothing]
    while rays.size:
        t_enter = np.full(rays.size, -np.inf)
        t_leave = np.full(rays.size, np.inf)
        with np.errstate(invalid="ignore", over="ignore"):
            for axis in range(3):
                origin = np.take(origins[axis], rays)
                step = np.take(inverse[axis], rays)
                t_low = (np.take(lows[axis], nodes) - origin) * step
                t_high = (np.take(highs[axis], nodes) - origin) * step
                # A NaN (0·inf: an origin on a widened face, moving along it) passes on
                # through minimum/maximum, and the comparisons below then keep the pair.
                np.maximum(t_enter, np.minimum(t_low, t_high), out=t_enter)
                np.minimum(t_leave, np.maximum(t_low, t_high), out=t_leave)
            # The rounding of t is a few ulp of it; 1e-9 of |t| is far above that. An
            # infinite t (a ray parallel to a slab, outside it) is exact: no slack.
            slack = 1e-9 * (np.abs(t_enter) + np.abs(t_leave))
            slack[~np.isfinite(slack)] = 0.0
            missed = (t_enter > t_leave + slack) | (t_leave + slack < 0.0)
        rays, nodes = rays[~missed], nodes[~missed]
        first_child = tree.children[nodes]
        leaf = first_child < 0
        leaf_nodes = nodes[leaf]
        sizes = tree.counts[leaf_nodes]
        found_rays.append(np.repeat(rays[leaf], sizes))
        found_spheres.append(tree.members[_spread(tree.starts[leaf_nodes], sizes)])
        inner = ~leaf
        rays = np.repeat(rays[inner], 2)
        nodes = np.repeat(first_child[inner], 2)
        nodes[1::2] += 1
    return np.concatenate(found_rays), np.concatenate(found_spheres)


#: Pairs tested at once by :func:`pairs_near_rays`: bounds its (G, n) temporaries at 8 MB.
_PAIRS_PER_BLOCK = 1 << 20


def pairs_near_rays(origins: NDArray[np.float64], directions: NDArray[np.float64],
                    clusters: SphereClusters, scale: float = 1.0):
    """The (ray, sphere) pairs that can meet, for rays with origins of their own.

    Mirror rays leave from many points, so there is no apex to put a screen in front
    of. Instead the spheres are grouped (:func:`cluster_spheres`) and every ray is
    first tested against each group's bounding sphere, with matrix products (BLAS) in
    place of a Python loop: the squared distance at which the ray passes the bound's
    centre, |f|² − (f·d̂)² with f = origin − centre, must be at most R², and the bound
    must not lie entirely behind the origin (f·d̂ ≤ R). A ray is then paired with
    every sphere of the groups it can meet. The margins are far above the rounding of
    that shortcut, so no hit is dropped.

    Parameters
    ----------
    origins, directions : (3, N) float
        Origin and direction of every ray, one column per ray (directions of any
        non-zero length: normalised here).
    clusters : SphereClusters
    scale : float
        The size of the coordinates involved, at least 1.

    Returns
    -------
    rays, spheres : (M,) int
        As :func:`candidate_pairs`: every pair the exact test would report as a hit in
        front of the origin is among them.

    Raises
    ------
    ValueError
        For arrays of the wrong shape or different numbers of rays, NaN or inf, a zero
        direction and a scale below 1; TypeError when ``clusters`` is no SphereClusters.
    """
    origins, directions = _rays_of_their_own(origins, directions)
    validate.instance(clusters, SphereClusters, "clusters", "the SphereClusters of cluster_spheres()")
    scale = _checked_scale(scale)
    count = directions.shape[1]
    found_rays, found_groups = [np.empty(0, dtype=np.intp)], [np.empty(0, dtype=np.intp)]
    centres, radii = clusters.centres, clusters.radii
    if count == 0 or len(radii) == 0:
        return found_rays[0], found_rays[0]
    with np.errstate(over="ignore"):
        centre_squares = np.einsum("ij,ij->i", centres, centres)
        # Rounding of |f|² − (f·d̂)² from these products is a few ulp of (|origin| + |centre|)²;
        # 1e-12 of it is far above that and far below any radius drawn on purpose.
        slack = 1e-12 * (scale * scale + centre_squares)
        reach = radii * (1.0 + TOL.tangent) + 1e-12 * scale
        reach_squared = reach * reach
    block = max(1, _PAIRS_PER_BLOCK // len(radii))
    for start in range(0, count, block):
        o = origins[:, start:start + block]
        d = directions[:, start:start + block]
        with np.errstate(over="ignore", invalid="ignore"):
            along = np.einsum("ij,ij->j", o, d) - centres @ d                  # f·d̂, (G, n)
            f_squared = np.einsum("ij,ij->j", o, o) - 2.0 * (centres @ o) + centre_squares[:, None]
            # Written as "not far", so that a NaN from an overflow keeps the pair.
            far = f_squared - along * along > (reach_squared + slack)[:, None]
            far |= along > (reach + np.sqrt(slack))[:, None]
        near = ~far
        groups, rays = np.nonzero(near)
        found_rays.append(rays + start)
        found_groups.append(groups)
    rays, groups = np.concatenate(found_rays), np.concatenate(found_groups)
    sizes = clusters.counts[groups]
    return np.repeat(rays, sizes), clusters.members[_spread(clusters.starts[groups], sizes)]
