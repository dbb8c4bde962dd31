"""The lecture's figures, one function per figure: a notebook shows each in one line.

Projections: :func:`point_onto_plane` (notebook 01), :func:`segment_onto_plane`
(notebook 02), :func:`perspective` (notebook 03), :func:`camera_screen_rays`
(notebook 07). Spheres: :func:`sphere`, :func:`sphere_basis` (notebook 04),
:func:`ray_sphere`, :func:`ray_sphere_distance` (notebook 05). Notebook 00's flat
picture of the dot product, :func:`dot_product_shadow`, is drawn with matplotlib. Each computes its points with :mod:`course.numeric`
and draws them with :mod:`.primitives`; what it shows is in ``figure.items``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pyvista as pv
from numpy.typing import ArrayLike, NDArray

from course import numeric, validate
from course.figures.labels import default_labels, item_name
from course.figures.primitives import (CourseFigure, SceneItem, add_arrow, add_camera,
                                       add_plane, add_point, add_ray, add_segment, extent,
                                       in_plane_axes, many_points, new_figure, oblique_view,
                                       one_direction, one_point, polyline, scene_size,
                                       side_view, unit_vector)
from course.figures.style import PALETTE, STYLE
from course.tolerances import TOL

__all__ = [
    "point_onto_plane",
    "segment_onto_plane",
    "perspective",
    "camera_screen_rays",
    "sphere",
    "sphere_basis",
    "ray_sphere",
    "ray_sphere_distance",
    "dot_product_shadow",
]


# --------------------------------------------------------------------------------------
# Scenes for the projections
# --------------------------------------------------------------------------------------


def point_onto_plane(P: ArrayLike, plane: numeric.PlaneLike,
                     labels: Sequence[str] | None = None) -> CourseFigure:
    """P, the plane, the perpendicular ray v̂ from P and its foot P₁.

    Parameters
    ----------
    P : (3,) or (N, 3) float
        One point, or several (e.g. one on each side of the plane, to see the sign
        rule: v̂ = ±n̂ always points from P towards the plane).
    plane : (A, B, C, D)
    labels : sequence of str, optional
        One per point; default ``P``, ``P′``, ``P″``, ``P‴``. The feet get ``₁``.

    Returns
    -------
    CourseFigure
        Items ``"plane"``, ``"n"`` (the normal n̂), and per point with label L (names
        use ``'`` for ``′``): ``L`` (the point), ``L1`` (its foot P₁, from
        :func:`course.numeric.project_point_onto_plane`), ``"v " + L`` (the arrow v̂
        from :func:`course.numeric.perpendicular_ray`) and ``"ray " + L`` (P to P₁).

    See Also
    --------
    symbolic.point_onto_plane, numeric.project_point_onto_plane,
    numeric.perpendicular_ray; notebook 01
    """
    checked = numeric.as_plane(plane)
    points = many_points(P, "P")
    feet = np.atleast_2d(numeric.project_point_onto_plane(points, checked))
    v, a = numeric.perpendicular_ray(points, checked)
    v = np.atleast_2d(v)
    a = np.atleast_1d(a)
    if isinstance(labels, str):
        raise ValueError(f"labels must be a list of texts, one per point, not the text {labels!r}")
    texts = list(labels) if labels is not None else default_labels(len(points))
    if len(texts) != len(points):
        raise ValueError(f"there are {len(points)} points P but {len(texts)} labels")
    if not all(isinstance(text, str) and text for text in texts):
        raise ValueError(f"labels must be non-empty texts, not {texts!r}")
    names = [item_name(text) for text in texts]
    if len(set(names + [name + "1" for name in names])) != 2 * len(names):
        raise ValueError(f"labels must name the points and their feet apart, got {texts!r}")

    scale = scene_size(np.concatenate([points, feet]))
    unit_normal = checked.unit_normal
    figure = new_figure(scale, oblique_view(unit_normal))
    in_plane_spread = extent(feet)
    patch_size = max(1.6 * in_plane_spread, 1.2 * scale)
    centre = feet.mean(axis=0)
    plane_item = add_plane(figure, checked, centre, patch_size)

    # The normal n̂ stands on the plane where it is farthest from every foot P₁.
    corners = plane_item.geometry
    candidates = centre + 0.6 * (corners - centre)
    clearance = [float(np.min(np.linalg.norm(feet - candidate, axis=1))) for candidate in candidates]
    normal_foot = candidates[int(np.argmax(clearance))]
    add_arrow(figure, normal_foot, unit_normal, "n̂", role="normal", name="n",
              length=0.3 * scale)

    for point, foot, direction, distance, text in zip(points, feet, v, a, texts):
        key = item_name(text)
        foot_text = text + "₁"
        add_point(figure, point, text, role="P", name=key, away_from=direction)
        if distance > TOL.degenerate * scale:
            add_segment(figure, point, foot, role="ray", name=f"ray {key}", line_width=2.0)
            # The label v̂ goes beside the ray, on the side away from the normal n̂.
            towards_normal = normal_foot - foot
            beside = towards_normal - (towards_normal @ direction) * direction
            add_arrow(figure, point, direction, "v̂", role="ray", name=f"v {key}",
                      length=min(0.45 * distance, 0.3 * scale),
                      away_from=beside if np.linalg.norm(beside) > 0 else None,
                      side=None if np.linalg.norm(beside) > 0 else "right")
        add_point(figure, foot, foot_text, role="projected", name=key + "1",
                  away_from=-direction, side="lower right")
    return figure.frame()


def _segment_end(P: NDArray[np.float64], u: ArrayLike, l: float) -> NDArray[np.float64]:
    """Q = P + l·û (û = u/|u|), the other end of the lecture's segment."""
    return P + float(l) * one_direction(u, "u")


def segment_onto_plane(P: ArrayLike, u: ArrayLike, l: float,
                       plane: numeric.PlaneLike) -> CourseFigure:
    """The segment PQ (Q = P + l·û), its orthogonal projection P₁Q₁ and the length t.

    Returns
    -------
    CourseFigure
        Items ``"plane"``, ``"P"``, ``"Q"``, ``"PQ"`` (label l), ``"u"`` (the arrow û at
        P), ``"ray P"``, ``"ray Q"`` (the perpendicular rays v̂), ``"P1"``, ``"Q1"`` (from
        :func:`course.numeric.project_segment_onto_plane`) and ``"P1Q1"`` (label t).

    See Also
    --------
    symbolic.segment_onto_plane, numeric.project_segment_onto_plane; notebook 02
    """
    checked = numeric.as_plane(plane)
    start = one_point(P, "P")
    P1, Q1, t = numeric.project_segment_onto_plane(start, u, l, checked)
    Q = _segment_end(start, u, l)
    scale = scene_size(np.array([start, Q, P1, Q1]))
    unit_normal = checked.unit_normal
    figure = new_figure(scale, oblique_view(unit_normal))
    add_plane(figure, checked, 0.5 * (P1 + Q1), max(1.5 * float(t), 1.2 * scale))

    # Labels go outwards from the middle of the quadrilateral P Q Q₁ P₁.
    middle = (start + Q + P1 + Q1) / 4.0
    # A short segment far from the plane gets small glyphs, so that P and Q stay apart.
    glyph = figure.point_radius if float(l) == 0 else min(figure.point_radius, 0.12 * float(l))
    arrow_length = min(0.4 * float(l), 0.3 * scale)
    if float(l) > 0:
        # l is labelled halfway between the tip of û and the glyph of Q, and off the
        # segment by more than û's head is wide, so that the arrowhead does not cover it.
        label_at = 0.5 * (arrow_length + float(l) - glyph) / float(l)
        label_gap = 2.0 * min(figure.point_radius, 0.12 * arrow_length)
    else:
        label_at, label_gap = 0.5, 0.0
    add_segment(figure, start, Q, "l", role="segment", name="PQ",
                away_from=middle - 0.5 * (start + Q), label_at=label_at, label_gap=label_gap)
    for point, foot, key in ((start, P1, "P"), (Q, Q1, "Q")):
        add_segment(figure, point, foot, "v̂", role="ray", name=f"ray {key}", line_width=2.0,
                    away_from=middle - 0.5 * (point + foot))
    if float(l) > 0:
        add_arrow(figure, start, Q - start, "û", role="direction", name="u",
                  length=arrow_length, away_from=0.5 * (start + Q) - middle)
    add_segment(figure, P1, Q1, "t", role="projected", name="P1Q1",
                away_from=middle - 0.5 * (P1 + Q1))
    image_glyph = glyph if float(t) == 0 else min(glyph, 0.12 * float(t))
    add_point(figure, start, "P", role="P", away_from=middle - start, radius=glyph)
    add_point(figure, Q, "Q", role="Q", away_from=middle - Q, radius=glyph, marker="cube")
    add_point(figure, P1, "P₁", role="projected", name="P1", away_from=middle - P1,
              radius=image_glyph)
    add_point(figure, Q1, "Q₁", role="projected", name="Q1", away_from=middle - Q1,
              radius=image_glyph, marker="cube")
    return figure.frame()


def perspective(P: ArrayLike, u: ArrayLike | None, l: float | None, camera: ArrayLike,
                plane: numeric.PlaneLike) -> CourseFigure:
    """Perspective projection: rays from the camera through P (v̂) and Q (ŵ) to the screen.

    Parameters
    ----------
    P : (3,) float
    u, l : the direction û and length l of PQ; ``None`` for either draws P alone.
    camera : (3,) float
    plane : (A, B, C, D)
        The screen.

    Returns
    -------
    CourseFigure
        Items ``"camera"``, ``"screen"`` (its corners lie on the screen plane), ``"P"``,
        ``"P1"`` (from :func:`course.numeric.perspective_project_point`), ``"ray P"``
        (from the camera through P and P₁) and ``"v"``; with a segment also ``"Q"``,
        ``"Q1"``, ``"ray Q"``, ``"w"``, ``"PQ"`` (label l) and ``"P1Q1"`` (label t), from
        :func:`course.numeric.perspective_project_segment`.

    See Also
    --------
    symbolic.perspective_projection, numeric.perspective_project_point,
    numeric.perspective_project_segment; notebook 03
    """
    screen = numeric.as_plane(plane, "screen")
    start = one_point(P, "P")
    eye = one_point(camera, "camera")
    with_segment = u is not None and l is not None
    if with_segment:
        P1, Q1, t = numeric.perspective_project_segment(start, u, l, eye, screen)
        Q = _segment_end(start, u, l)
        rays = [("P", start, P1, "v̂", "v"), ("Q", Q, Q1, "ŵ", "w")]
    else:
        P1 = numeric.perspective_project_point(start, eye, screen)
        rays = [("P", start, P1, "v̂", "v")]
    images = np.array([ray[2] for ray in rays])
    scale = scene_size(np.concatenate([np.array([start, eye]), images]
                                        + ([np.array([Q])] if with_segment else [])))
    figure = new_figure(scale)
    seen = np.array([ray[1] for ray in rays])
    foot = numeric.project_point_onto_plane(eye, screen)
    figure.set_view(*side_view(unit_vector(foot - eye), seen - eye))
    directions = [numeric.perspective_ray(ray[1], eye, screen) for ray in rays]
    # v̂ and ŵ stay between the camera and its screen, so that a screen close to the
    # camera does not get arrows longer than the rays they stand for.
    screen_distance = float(np.linalg.norm(foot - eye))
    arrow_length = min(0.12 * scale, 0.5 * screen_distance)
    # Heads thin enough that v̂ and ŵ stay apart at their tips (where they are
    # |v̂ − ŵ|·length apart), but not so thin that they vanish.
    thickness = min(figure.point_radius, 0.08 * arrow_length)
    if len(rays) == 2:
        tips_apart = float(np.linalg.norm(directions[0][0] - directions[1][0])) * arrow_length
        thickness = max(min(thickness, 0.5 * tips_apart), 0.05 * arrow_length)
    # The camera's pyramid is short next to the arrows, so that an arrow pointing
    # (almost) along the view still shows beyond it.
    add_camera(figure, eye, screen, images,
               glyph_size=min(3.5 * figure.point_radius, 0.3 * arrow_length))

    for index, ((key, point, image, hat, arrow_name), (direction, a)) in enumerate(
            zip(rays, directions)):
        reach = max(float(a), float(np.linalg.norm(point - eye)))
        add_segment(figure, eye, eye + reach * direction, role="ray", name=f"ray {key}",
                    line_width=2.0)
        # v̂ and ŵ start together at the camera: their labels go beyond the tips and
        # away from the other arrow.
        keep_clear = -direction
        if len(rays) == 2:
            towards_other = directions[1 - index][0] - direction
            if np.linalg.norm(towards_other) > 1e-9:
                keep_clear = unit_vector(towards_other) - direction
        add_arrow(figure, eye, direction, hat, role="ray", name=arrow_name,
                  length=arrow_length, radius=thickness, away_from=keep_clear)
    # The images on the screen are small when the screen is near the camera: so are
    # their glyphs, to keep P₁ and Q₁ apart.
    image_radius = min(figure.point_radius, 0.04 * float(directions[0][1]))
    if with_segment:
        if float(t) > 0:
            image_radius = min(image_radius, 0.15 * float(t))
        add_segment(figure, start, Q, "l", role="segment", name="PQ",
                    away_from=eye - 0.5 * (start + Q))
        add_segment(figure, P1, Q1, "t", role="projected", name="P1Q1",
                    away_from=eye - 0.5 * (P1 + Q1))
        add_point(figure, Q, "Q", role="Q", away_from=eye - Q, marker="cube")
        add_point(figure, Q1, "Q₁", role="projected", name="Q1", away_from=P1 - Q1,
                  radius=image_radius, marker="cube")
    add_point(figure, start, "P", role="P", away_from=eye - start)
    add_point(figure, P1, "P₁", role="projected", name="P1",
              away_from=(Q1 - P1) if with_segment else None, side="lower right",
              radius=image_radius)
    return figure.frame()


def _as_spheres(spheres) -> list[tuple[NDArray[np.float64], float]]:
    checked = []
    for index, entry in enumerate(spheres):
        try:
            centre, r = entry
        except (TypeError, ValueError):
            raise ValueError(f"spheres[{index}] must be a pair (centre, r), not {entry!r}") from None
        checked.append(validate.sphere(centre, r))
    return checked


def camera_screen_rays(camera: ArrayLike, plane: numeric.PlaneLike, targets: ArrayLike,
                       spheres: Sequence[tuple[ArrayLike, float]] = (),
                       planes: Sequence[numeric.PlaneLike] = (), *,
                       screen_size: tuple[float, float] | None = None,
                       screen_up: ArrayLike | None = None,
                       miss_length: float | None = None) -> CourseFigure:
    """A camera, its screen and one ray from the camera through each target point.

    With ``targets`` the centres of a few pixels of the screen this is the ray
    tracer's "one primary ray per pixel". Each ray stops at the nearest thing it hits
    (a sphere, by :func:`course.numeric.intersect_ray_sphere`, or an extra plane), else
    runs on to a fixed length.

    Parameters
    ----------
    camera : (3,) float
    plane : (A, B, C, D)
        The screen.
    targets : (N, 3) float
        Points the rays go through (pixel centres on the screen, or scene points).
    spheres : sequence of (centre, r)
    planes : sequence of (A, B, C, D)
        Extra planes, e.g. a floor.
    screen_size : (width, height) float, optional
        Draw the screen of exactly this size, centred at the foot of the perpendicular
        from the camera, e.g. ``(frame.width, frame.height)`` of
        :func:`course.raytrace.screen_frame`. Default: a 4:3 rectangle around the
        points where the rays cross the screen.
    screen_up : (3,) float, optional
        With ``screen_size``: which way the screen's height runs (as ``Camera.up`` of
        :mod:`course.raytrace`); see :func:`add_camera`.
    miss_length : float, optional
        How far from the camera a ray that hits nothing is drawn. Default 1.15 times
        the distance to the farthest thing in the scene (target, sphere or hit).

    Returns
    -------
    CourseFigure
        Items ``"camera"``, ``"screen"``, ``"sphere i"``, ``"plane i"``, and per ray i
        ``"ray i"``, ``"pixel i"`` (where it crosses the screen, from
        :func:`course.numeric.perspective_project_point`) and ``"hit i"`` if it hits.

    See Also
    --------
    numeric.perspective_project_point, raytrace.primary_rays; notebook 07
    """
    screen = numeric.as_plane(plane, "screen")
    eye = one_point(camera, "camera")
    target_points = many_points(targets, "targets")
    crossings = np.atleast_2d(numeric.perspective_project_point(target_points, eye, screen))
    directions, _ = numeric.perspective_ray(target_points, eye, screen)
    directions = np.atleast_2d(directions)
    solids = _as_spheres(spheres)
    extra_planes = [numeric.as_plane(entry, f"planes[{index}]") for index, entry in enumerate(planes)]

    nearest = np.full(len(target_points), np.inf)
    for centre, r in solids:
        hit = numeric.intersect_ray_sphere(eye, directions, centre, r)
        visible = np.nan_to_num(np.atleast_1d(hit.t_visible), nan=np.inf)
        nearest = np.minimum(nearest, np.where(visible > 0, visible, np.inf))
    for extra in extra_planes:
        cosine = directions @ extra.unit_normal
        meets = np.abs(cosine) >= TOL.parallel
        safe = np.where(meets[:, None], directions, extra.unit_normal)
        a = numeric.ray_plane_parameter(np.broadcast_to(eye, directions.shape), safe,
                                        extra.normal, extra.D)
        nearest = np.minimum(nearest, np.where(meets & (a > 0), a, np.inf))

    reach_points = [eye[None, :], target_points, crossings]
    reach_points += [np.array([centre + r, centre - r]) for centre, r in solids]
    scale = scene_size(np.concatenate(reach_points))
    figure = new_figure(scale)
    figure.set_view(*side_view(unit_vector(numeric.project_point_onto_plane(eye, screen) - eye)))
    add_camera(figure, eye, screen, crossings, screen_size=screen_size, screen_up=screen_up)
    for index, (centre, r) in enumerate(solids):
        mesh = pv.Sphere(radius=r, center=centre, theta_resolution=48, phi_resolution=32)
        figure.add_mesh(mesh, color=PALETTE.sphere, opacity=0.6, smooth_shading=True)
        figure.record(f"sphere {index}", SceneItem("sphere", "sphere", None,
                                                   np.append(centre, r), mesh, "surface"))
    scene_middle = np.concatenate(reach_points).mean(axis=0)
    for index, extra in enumerate(extra_planes):
        add_plane(figure, extra, scene_middle, scale, name=f"plane {index}", opacity=0.25)

    # A ray that hits nothing runs on past everything else in the scene.
    everything = np.concatenate(reach_points
                                + [eye + nearest[np.isfinite(nearest), None]
                                   * directions[np.isfinite(nearest)]])
    if miss_length is None:
        missed = 1.15 * float(np.max(np.linalg.norm(everything - eye, axis=1)))
    else:
        missed = validate.positive(miss_length, "miss_length",
                                   " (the length of a ray that hits nothing)")
    # Pixel dots a third of the way to their nearest neighbour at most, so that the
    # pixels of a small screen stay apart.
    pixel_radius = 0.5 * figure.point_radius
    if len(crossings) > 1:
        apart = np.linalg.norm(crossings[:, None, :] - crossings[None, :, :], axis=2)
        np.fill_diagonal(apart, np.inf)
        closest = float(np.min(apart))
        if closest > 0:
            pixel_radius = min(pixel_radius, closest / 6.0)
    for index, (direction, crossing, distance) in enumerate(zip(directions, crossings, nearest)):
        length = float(distance) if np.isfinite(distance) else missed
        add_ray(figure, eye, direction, length, role="ray", name=f"ray {index}",
                head=not np.isfinite(distance), line_width=2.0)
        add_point(figure, crossing, None, role="projected", name=f"pixel {index}",
                  radius=pixel_radius)
        if np.isfinite(distance):
            add_point(figure, eye + length * direction, None, role="P", name=f"hit {index}",
                      radius=0.6 * figure.point_radius)
    return figure.frame()


# --------------------------------------------------------------------------------------
# Scenes for the spheres
# --------------------------------------------------------------------------------------


def _add_sphere(figure: CourseFigure, centre: NDArray[np.float64], r: float,
                opacity: float | None = None, name: str = "sphere") -> SceneItem:
    mesh = pv.Sphere(radius=r, center=centre, theta_resolution=60, phi_resolution=40)
    figure.add_mesh(mesh, color=PALETTE.sphere,
                    opacity=STYLE.sphere_opacity if opacity is None else opacity,
                    smooth_shading=True, specular=0.2)
    return figure.record(name, SceneItem("sphere", "sphere", None, np.append(centre, r), mesh, "surface"))


def sphere(centre: ArrayLike, r: float) -> CourseFigure:
    """The sphere (x − h)² + (y − k)² + (z − l)² = r² with its centre and a radius r.

    Returns
    -------
    CourseFigure
        Items ``"sphere"`` (geometry (h, k, l, r)), ``"centre"``, ``"equator"`` (a curve)
        and ``"radius"`` (from the centre to a point of the equator, from
        :func:`course.numeric.spherical_point`, chosen to point to the right in the
        picture so that r shows at full length).

    See Also
    --------
    symbolic.sphere_implicit, symbolic.sphere_parametric, numeric.spherical_point;
    notebook 04
    """
    centre_point, radius = validate.sphere(centre, r)
    figure = new_figure(2.0 * radius)
    _add_sphere(figure, centre_point, radius)
    phis = np.linspace(0.0, 2.0 * np.pi, 97)
    equator = numeric.spherical_point(centre_point, radius, np.full_like(phis, np.pi / 2), phis)
    mesh = polyline(equator)
    figure.add_mesh(mesh, color=PALETTE.angle, line_width=1.5)
    figure.record("equator", SceneItem("curve", "angle", None, equator, mesh, "line"))
    to_the_right = np.cross([0.0, 0.0, 1.0], unit_vector(STYLE.view_direction))
    phi_right = float(np.arctan2(to_the_right[1], to_the_right[0]))
    surface_point = numeric.spherical_point(centre_point, radius, np.pi / 2, phi_right)
    add_segment(figure, centre_point, surface_point, "r", role="camera", name="radius",
                side="above")
    add_point(figure, centre_point, "(h, k, l)", role="centre", name="centre", side="upper left")
    return figure.frame()


def sphere_basis(centre: ArrayLike, r: float, theta: float, phi: float,
                 show_angles: bool = True) -> CourseFigure:
    """The frame (û_r, û_θ, û_φ) and the tangent plane at the point P(θ, φ) of a sphere.

    Parameters
    ----------
    centre : (3,) float
        (h, k, l).
    r : float
    theta, phi : float
        θ from +z and φ from +x, in radians.
    show_angles : bool
        Draw the x-, y- and z-axes through the centre and the arcs of θ and φ.

    Returns
    -------
    CourseFigure
        Items ``"sphere"``, ``"P"`` (from :func:`course.numeric.spherical_point`),
        ``"u_r"``, ``"u_theta"``, ``"u_phi"`` (arrows of length r/2 along
        :func:`course.numeric.spherical_basis`), ``"tangent plane"`` (a patch of
        :func:`course.numeric.tangent_plane`), and with the angles ``"theta"`` and
        ``"phi"`` (arcs, as curves).

    See Also
    --------
    symbolic.spherical_basis, symbolic.tangent_plane, numeric.spherical_basis,
    numeric.tangent_plane; notebook 04
    """
    centre_point, radius = validate.sphere(centre, r)
    validate.instance(show_angles, (bool, np.bool_), "show_angles", "True or False")
    theta_value = _angle(theta, "θ")
    phi_value = _angle(phi, "φ")
    point = numeric.spherical_point(centre_point, radius, theta_value, phi_value)
    u_r, u_theta, u_phi = numeric.spherical_basis(theta_value, phi_value)
    tangent = numeric.tangent_plane(centre_point, radius, theta_value, phi_value)

    view = unit_vector(unit_vector(STYLE.view_direction) + 0.8 * u_r)
    figure = new_figure(2.0 * radius, view)
    _add_sphere(figure, centre_point, radius)
    add_plane(figure, tangent, point, 1.1 * radius, role="tangent_plane",
              name="tangent plane", opacity=0.3)
    arrow_length = 0.5 * radius
    add_arrow(figure, point, u_r, "û_r", role="u_r", name="u_r", length=arrow_length)
    add_arrow(figure, point, u_theta, "û_θ", role="u_theta", name="u_theta",
              length=arrow_length)
    add_arrow(figure, point, u_phi, "û_φ", role="u_phi", name="u_phi", length=arrow_length)
    add_point(figure, point, "P(θ, φ)", role="P", name="P", away_from=u_r + u_theta + u_phi)

    if show_angles:
        _add_angles(figure, centre_point, radius, theta_value, phi_value, point)
    return figure.frame()


def _angle(value: float, name: str) -> float:
    try:
        return validate.scalar(value, name)
    except ValueError:
        raise ValueError(f"{name} must be one finite angle in radians, not {value!r}") from None


def _add_angles(figure: CourseFigure, centre: NDArray[np.float64], radius: float,
                theta: float, phi: float, point: NDArray[np.float64]) -> None:
    """The x, y and z axes through the centre, the radius to P, and the arcs of θ and φ.

    θ is measured from the z-axis and φ from the x-axis; the y-axis (φ = π/2) shows
    which way φ turns.
    """
    axis_length = 1.6 * radius
    for axis, text in ((np.array([0.0, 0.0, 1.0]), "z"), (np.array([1.0, 0.0, 0.0]), "x"),
                       (np.array([0.0, 1.0, 0.0]), "y")):
        end = centre + axis_length * axis
        add_segment(figure, centre, end, None, role="angle", name=f"{text} axis",
                    line_width=1.5)
        figure.add_label(end, text, away_from=-axis)
    add_segment(figure, centre, point, None, role="angle", name="radius", line_width=1.5,
                dashed=True)
    equator = numeric.Plane(0.0, 0.0, 1.0, -float(centre[2]))
    foot = numeric.project_point_onto_plane(point, equator)
    add_segment(figure, point, foot, None, role="angle", name="drop", line_width=1.0,
                dashed=True)
    add_segment(figure, centre, foot, None, role="angle", name="azimuth line", line_width=1.0,
                dashed=True)

    arc_radius = 0.35 * radius
    thetas = np.linspace(0.0, theta, 32)
    theta_arc = numeric.spherical_point(centre, arc_radius, thetas, np.full_like(thetas, phi))
    phis = np.linspace(0.0, phi, 32)
    phi_arc = numeric.spherical_point(centre, arc_radius, np.full_like(phis, np.pi / 2), phis)
    for name, arc, text, side in (("theta", theta_arc, "θ", "upper right"),
                                  ("phi", phi_arc, "φ", "below")):
        if np.linalg.norm(arc[-1] - arc[0]) < 1e-9 * radius:
            continue  # an angle of 0 has no arc to draw
        mesh = polyline(arc)
        figure.add_mesh(mesh, color=PALETTE.angle, line_width=2.5)
        figure.record(name, SceneItem("curve", "angle", text, arc, mesh, "line"))
        figure.add_label(arc[len(arc) // 2], text, side=side)


def ray_sphere(E: ArrayLike, v: ArrayLike, centre: ArrayLike, r: float) -> CourseFigure:
    """The eye E, the sphere and one or several rays E + t·v̂ with their hits P1, P2.

    Each ray is intersected by :func:`course.numeric.intersect_ray_sphere`. The point
    the eye sees (``t_visible``) is drawn solid; a hit it does not see (P2 behind the
    visible P1, or any hit with t < 0, behind the eye) is drawn hollow and grey with
    its reason in the label, and the hidden part of the line dashed. A tangent ray
    shows its single point ``P1 = P2``; a missing ray runs on to a fixed length.

    Parameters
    ----------
    E : (3,) float
        The eye.
    v : (3,) or (N, 3) float
        The ray direction(s), any non-zero length.
    centre : (3,) float
    r : float

    Returns
    -------
    CourseFigure
        Items ``"E"``, ``"sphere"``, and per ray (suffix ``a``, ``b``, ... when there are
        several) ``"ray"``, ``"P1"`` and ``"P2"`` (a tangent ray: ``"P1"`` only). A hit
        the eye does not see has role ``"unseen"``.

    See Also
    --------
    symbolic.ray_sphere, numeric.intersect_ray_sphere; notebook 05
    """
    eye = one_point(E, "E")
    centre_point, radius = validate.sphere(centre, r)
    directions_in, single = validate.directions(v, "v")
    hit = numeric.intersect_ray_sphere(eye, directions_in, centre_point, radius)
    count = len(directions_in)
    suffixes = [""] if single else [chr(ord("a") + index) for index in range(count)]
    if count > 26:
        raise ValueError(f"ray_sphere draws at most 26 rays, got {count}")

    far = float(np.linalg.norm(eye - centre_point)) + 1.5 * radius
    finite_hits = [row for row in np.atleast_2d(hit.P2) if np.all(np.isfinite(row))]
    scale = scene_size(np.concatenate([np.array([eye, centre_point + radius,
                                                   centre_point - radius])]
                                        + ([np.array(finite_hits)] if finite_hits else [])))
    figure = new_figure(scale)
    figure.set_view(*_fan_view(eye, centre_point, directions_in))
    _add_sphere(figure, centre_point, radius)
    add_point(figure, eye, "E", role="camera", away_from=centre_point - eye)

    cases = np.atleast_1d(hit.case)
    t1s = np.atleast_1d(hit.t1)
    t2s = np.atleast_1d(hit.t2)
    visibles = np.atleast_1d(hit.t_visible)
    P1s = np.atleast_2d(hit.P1)
    P2s = np.atleast_2d(hit.P2)
    for index, suffix in enumerate(suffixes):
        direction = directions_in[index]
        case = str(cases[index])
        visible = float(visibles[index])
        ray_name = f"ray {suffix}".strip()
        ray_label = f"v̂{suffix}" if suffix else "v̂"
        if case == "none" or not np.isfinite(visible):
            end_t = far
            add_ray(figure, eye, direction, end_t, None, role="ray", name=ray_name)
        else:
            exit_t = max(float(t2s[index]), visible)
            end_t = max(far, exit_t + 0.5 * radius) if case == "tangent" else visible
            add_ray(figure, eye, direction, end_t, None, role="ray", name=ray_name,
                    head=case == "tangent")
            if case == "two" and float(t2s[index]) > visible:
                add_segment(figure, P1s[index] if visible == float(t1s[index]) else P2s[index],
                            P2s[index], None, role="unseen", name=f"hidden {suffix}".strip(),
                            dashed=True, line_width=2.0)
        behind = [t for t in (float(t1s[index]), float(t2s[index])) if np.isfinite(t) and t < 0]
        if behind:
            add_segment(figure, eye, eye + min(behind) * direction, None, role="unseen",
                        name=f"behind {suffix}".strip(), dashed=True, line_width=1.5)
        # The ray's name goes near the eye, on the side away from the sphere's centre.
        eye_to_centre = float(np.linalg.norm(centre_point - eye))
        label_at = eye + (0.35 * min(end_t, eye_to_centre) if eye_to_centre > radius
                          else 0.5 * end_t) * direction
        outward = centre_point - label_at
        outward = outward - (outward @ direction) * direction
        figure.add_label(label_at, ray_label, side="above",
                         away_from=outward if np.linalg.norm(outward) > 0.1 * radius else None)
        _add_hits(figure, case, float(t1s[index]), float(t2s[index]), visible,
                  P1s[index], P2s[index], suffix, centre_point)
    return figure.frame()


def _fan_view(eye: NDArray[np.float64], centre: NDArray[np.float64],
              directions: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """View direction and up that show the rays from E side by side.

    The view is perpendicular to the plane that best holds the rays and the line from
    E to the centre (raised 20° so the sphere looks round and solid), with that line
    running from left to right.
    """
    offset = centre - eye
    axis = unit_vector(offset) if np.linalg.norm(offset) > 0 else unit_vector(directions[0])
    spans = np.vstack([axis, directions])
    _, singular_values, rows = np.linalg.svd(spans)
    normal = rows[-1]
    if len(singular_values) < 2 or singular_values[1] < 1e-6:
        # All rays along the axis: any plane through it will do.
        normal = in_plane_axes(axis)[0]
    normal = unit_vector(normal - (normal @ axis) * axis)
    if normal @ unit_vector(STYLE.view_direction) < 0:
        normal = -normal
    up = np.cross(normal, axis)
    elevation = np.radians(20.0)
    return np.cos(elevation) * normal + np.sin(elevation) * up, up


def _add_hits(figure: CourseFigure, case: str, t1: float, t2: float, visible: float,
              P1: NDArray[np.float64], P2: NDArray[np.float64], suffix: str,
              centre: NDArray[np.float64]) -> None:
    """Draw the hits P1, P2 of one ray; the ones the eye does not see as "unseen"."""
    if case == "none":
        return
    if case == "tangent":
        role = "P" if t1 >= 0 else "unseen"
        text = f"P1{suffix} = P2{suffix}" + ("" if t1 >= 0 else " (behind the eye)")
        add_point(figure, P1, text, role=role, name=f"P1{suffix}", away_from=centre - P1)
        return
    for key, t, point, role_seen, side in (("P1", t1, P1, "P", "upper left"),
                                           ("P2", t2, P2, "P", "lower right")):
        # The label goes outwards from the sphere, but off the line of the ray: for a
        # ray through the centre, P1 is labelled above on its far side from P2, and
        # P2 below on its far side from P1.
        inward = centre - point
        along = (P2 - P1) / max(float(np.linalg.norm(P2 - P1)), 1e-300)
        inward = inward - (inward @ along) * along
        if np.linalg.norm(inward) < 0.3 * float(np.linalg.norm(centre - point)):
            up = figure.view_up if figure.view_up is not None else np.array([0.0, 0.0, 1.0])
            inward = along - up if key == "P1" else -along + up
        text = f"{key}{suffix}"
        if t < 0:
            role, text = "unseen", text + " (behind the eye)"
        elif t != visible:
            role, text = "unseen", text + " (not visible)"
        else:
            role = role_seen
        add_point(figure, point, text, role=role, name=f"{key}{suffix}", side=side,
                  away_from=inward)


def ray_sphere_distance(E: ArrayLike, v: ArrayLike, centre: ArrayLike, r: float) -> CourseFigure:
    """What the discriminant measures: the distance d from the centre to the ray's line.

    Draws the sphere, the eye E and its ray along v̂, the foot F of the perpendicular from
    the centre (h, k, l) onto the ray's line (F = E − b′·v̂ with b′ = v̂·(E − centre) for
    the unit v̂), and the perpendicular itself, of length d. When the line meets the
    sphere (d ≤ r) it also draws the hits P1 and P2, the radius r from the centre to P1
    and the half-chord from F to P1: a right triangle with sides d, √(r² − d²) and r,
    which is (05.4), b′² − c = r² − d².

    Parameters
    ----------
    E : (3,) float
        The eye.
    v : (3,) float
        The ray direction, any non-zero length (normalised to v̂).
    centre : (3,) float
    r : float

    Returns
    -------
    CourseFigure
        Items ``"E"``, ``"sphere"``, ``"ray"``, ``"centre"``, ``"F"`` (the foot),
        ``"d"`` (the segment from the centre to F), and when d ≤ r ``"P1"``, ``"P2"``
        (from :func:`course.numeric.intersect_ray_sphere`), ``"radius"`` (centre to P1)
        and ``"half-chord"`` (F to P1).

    See Also
    --------
    symbolic.ray_sphere (``rtg_identity``), numeric.intersect_ray_sphere; notebook 05
    """
    eye = one_point(E, "E")
    direction = one_direction(v, "v")
    centre_point, radius = validate.sphere(centre, r)
    hit = numeric.intersect_ray_sphere(eye, direction, centre_point, radius)
    half_b = float(direction @ (eye - centre_point))
    foot = eye - half_b * direction
    distance = float(np.linalg.norm(foot - centre_point))
    meets = hit.case != "none"
    far = max(float(np.linalg.norm(eye - centre_point)) + 1.5 * radius, -half_b + 1.5 * radius)
    scale = scene_size(np.array([eye, centre_point + radius, centre_point - radius, foot,
                                 eye + far * direction]))
    figure = new_figure(scale)
    figure.set_view(*_fan_view(eye, centre_point, direction[None, :]))
    _add_sphere(figure, centre_point, radius)
    add_point(figure, eye, "E", role="camera", away_from=centre_point - eye)
    add_ray(figure, eye, direction, far, "v̂", role="ray", name="ray")
    add_point(figure, centre_point, "(h, k, l)", role="centre", name="centre",
              away_from=foot - centre_point if distance > 0 else None)
    add_point(figure, foot, "F", role="projected", name="F",
              away_from=centre_point - foot if distance > 0 else direction)
    add_segment(figure, centre_point, foot, "d", role="projected", name="d", line_width=3.0,
                away_from=direction)
    if meets:
        add_point(figure, hit.P1, "P1", role="P", name="P1", away_from=centre_point - hit.P1)
        add_point(figure, hit.P2, "P2", role="unseen", name="P2",
                  away_from=centre_point - hit.P2)
        add_segment(figure, centre_point, hit.P1, "r", role="camera", name="radius",
                    line_width=1.5, dashed=True, away_from=hit.P2 - hit.P1)
        add_segment(figure, foot, hit.P1, "√(r² − d²)", role="direction", name="half-chord",
                    line_width=7.0, away_from=centre_point - foot if distance > 0 else None)
    return figure.frame()


def dot_product_shadow(u: ArrayLike, v: ArrayLike):
    """The dot product as a projection, drawn flat (matplotlib): v, û and the shadow (û·v)·û.

    Both vectors lie in the plane z = 0, so the picture is 2D: the line along û, the
    vector v, its shadow (û·v)·û on the line and the perpendicular v − (û·v)·û from the
    tip of v down to it. The title gives û·v.

    Parameters
    ----------
    u : (3,) float
        The direction of the line, any non-zero length (normalised to û); z = 0.
    v : (3,) float
        The vector that is projected; z = 0.

    Returns
    -------
    matplotlib.figure.Figure
        Ending a cell with it shows it (once: it is closed in pyplot, so the inline
        backend does not show it a second time).

    See Also
    --------
    numeric.project_point_onto_plane (the same perpendicular, onto a plane); notebook 00
    """
    import matplotlib.pyplot as plt

    u_hat = one_direction(u, "u")
    vector = one_point(v, "v")
    for name, value in (("u", u_hat), ("v", vector)):
        if value[2] != 0.0:
            raise ValueError(f"{name} must lie in the plane z = 0 (its z is {value[2]:g}): "
                             "this figure is drawn flat")
    along = float(u_hat @ vector)
    shadow = along * u_hat
    reach = max(3.0, 1.2 * float(np.linalg.norm(vector)))
    figure, axes = plt.subplots(figsize=(5, 4), dpi=100)
    axes.plot([0, reach * u_hat[0]], [0, reach * u_hat[1]], color="gray", linewidth=1,
              label="the line along û")
    arrow = {"arrowstyle": "->", "lw": 2}
    axes.annotate("", xy=vector[:2], xytext=(0, 0), arrowprops={**arrow, "color": PALETTE.P})
    axes.text(vector[0] + 0.05, vector[1] + 0.05, "v")
    axes.annotate("", xy=shadow[:2], xytext=(0, 0),
                  arrowprops={**arrow, "color": PALETTE.projected})
    axes.text(shadow[0] + 0.05, shadow[1] - 0.2, "(û·v)û")
    axes.plot([vector[0], shadow[0]], [vector[1], shadow[1]], "--", color=PALETTE.ray,
              label="v − (û·v)û, ⊥ û")
    corners = np.array([[0.0, 0.0], vector[:2], shadow[:2], reach * u_hat[:2]])
    low, high = corners.min(axis=0) - 0.2, corners.max(axis=0) + np.array([0.2, 0.5])
    axes.set(aspect="equal", xlim=(low[0], high[0]), ylim=(low[1], high[1]),
             title=f"û·v = {along:.3f}")
    axes.legend(loc="upper right")
    plt.close(figure)
    return figure
