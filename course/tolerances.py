"""The one home for the workbook's numerical tolerances.

Its thresholds are shown in notebooks 05 (tangent rays) and 06 (precision).

Every comparison with "zero" in :mod:`course.numeric` uses a field of :data:`TOL`,
scaled by the size of the inputs it compares, so that the same test behaves the
same whether the scene is measured in millimetres or in light years. Tests import
:data:`TOL` instead of repeating literals.

One rule needs no tolerance: what an eye or a pixel sees is the first hit with t > 0,
strictly (``numeric.intersect_ray_sphere(...).t_visible`` and :mod:`course.raytrace`
alike). t = 0 is the eye itself, so an eye on a sphere's surface sees its far side
when it looks in and nothing of that sphere when it looks out or along the tangent
plane. Rays that start on a surface *by rounding* (shadow rays from a hit point) are
moved off it first instead (``raytrace.shadow_rays_blocked``'s offset).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Tolerances", "TOL", "EPS"]

#: Machine epsilon of float64, the unit every tolerance below is measured in.
EPS = float(np.finfo(np.float64).eps)


@dataclass(frozen=True)
class Tolerances:
    """Relative tolerances of the workbook, each documented with the reason for its size.

    Attributes
    ----------
    degenerate : float
        A normal (A, B, C), a direction û, or the distance from the camera to P counts
        as zero when its length is below ``degenerate`` times the size of the scene it
        lives in (the largest absolute coordinate involved, at least 1). 64 ulp:
        above the rounding of a subtraction of two coordinates, far below anything
        drawn on purpose.
    parallel : float
        A ray counts as parallel to a plane when |n̂ · v̂| < ``parallel``: it would
        meet the plane more than 1/parallel = 10¹² scene sizes away, far outside
        any picture.
    on_plane : float
        A point (the camera) counts as lying on a plane when its distance to the plane
        is below ``on_plane`` times the size of the scene.
    tangent : float
        A ray counts as tangent to a sphere of radius r when it passes the centre at a
        distance within ``tangent · r`` of r. 1e-9 is far above the rounding of the
        Ray Tracing Gems form for a nearby sphere (≈ 1e-16 r) and far below the
        1e-5·r offsets a lecturer would draw on purpose.
    rounding : float
        Relative rounding error of the ray's closest approach to the centre. Measured
        against mpmath: computing |f − (f·d̂)d̂| from f = E − centre in float64 errs by
        < 1·EPS·|f|, and rounding the inputs of a ray built to graze moves it by
        < 0.9·EPS·|f|. The tangent band grows by ``rounding`` times the size of the
        inputs (|f| and the coordinates of E and the centre), so that a ray built to
        graze a sphere 10¹⁰ radii away still reports "tangent"; 2·EPS covers both and
        keeps that band (4.4e-6·r at 10¹⁰ radii) below the 1e-5·r offsets that must
        report "two" or "none".
    """

    degenerate: float = 64 * EPS
    parallel: float = 1e-12
    on_plane: float = 1e-12
    tangent: float = 1e-9
    rounding: float = 2 * EPS


TOL = Tolerances()
