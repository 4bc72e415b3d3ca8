"""Each shape's primitive contains it (so its distances never exceed coal's of the shape)."""

from __future__ import annotations

import math

import coal
import numpy as np
import pinocchio as pin
import pytest

from coopik.exceptions import ModelError
from coopik.model.collision.distance import BOX, CAPSULE, pair_distance
from coopik.model.collision.fitting import Primitive, axial_capsule, fit_primitive


def _rotation(rng: np.random.Generator) -> np.ndarray:
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    return pin.Quaternion(q[3], q[0], q[1], q[2]).matrix()


def _cylinder_points(radius: float, half: float, n: int, rng: np.random.Generator, apex: bool = False) -> np.ndarray:
    """Points filling a cylinder (or a cone, apex at +half) about z, rims included."""
    z = rng.uniform(-half, half, n)
    scale = (half - z) / (2 * half) if apex else np.ones(n)
    r = radius * scale * np.sqrt(rng.uniform(0, 1, n))
    r[: n // 4] = radius * scale[: n // 4]  # on the mantle
    z[: n // 8] = -half
    phi = rng.uniform(0, 2 * np.pi, n)
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def _mesh(points: np.ndarray) -> coal.BVHModelOBBRSS:
    mesh = coal.BVHModelOBBRSS()
    mesh.beginModel(len(points) // 3, len(points))
    for i in range(0, len(points) - 2, 3):
        mesh.addTriangle(points[i], points[i + 1], points[i + 2])
    mesh.endModel()
    return mesh


@pytest.mark.parametrize(("radius", "length"), [(0.035, 0.155), (0.075, 0.06), (0.06, 0.05), (0.1, 1.0), (0.05, 0.0)])
def test_a_cylinders_capsule_contains_it_and_is_no_bigger_than_the_obvious_ones(radius, length):
    capsule = fit_primitive(coal.Cylinder(radius, length))
    assert capsule.kind == CAPSULE
    points = _cylinder_points(radius, length / 2, 4000, np.random.default_rng(0))
    rims = np.array(
        [
            [radius * math.cos(a), radius * math.sin(a), z]
            for a in np.linspace(0, 6.3, 64)
            for z in (-length / 2, length / 2)
        ]
    )
    assert np.all(capsule.contains(np.vstack([points, rims])))
    along = Primitive.capsule([0, 0, -length / 2], [0, 0, length / 2], radius)  # holds it too
    sphere = Primitive.capsule(np.zeros(3), np.zeros(3), math.hypot(radius, length / 2))
    assert capsule.volume <= min(along.volume, sphere.volume) + 1e-15


def test_axial_capsule_holds_every_point():
    rng = np.random.default_rng(1)
    for _ in range(50):
        t, rho = rng.normal(size=30), rng.uniform(0, 1, 30)
        lo, hi, radius = axial_capsule(t, rho)
        assert lo <= hi
        reach = np.sqrt(np.maximum(radius**2 - rho**2, 0))
        assert np.all(rho <= radius) and np.all(t - reach <= hi + 1e-12) and np.all(t + reach >= lo - 1e-12)


def test_a_cone_becomes_a_capsule_that_holds_base_and_apex():
    cone = coal.Cone(0.1, 0.4)
    capsule = fit_primitive(cone)
    assert np.all(capsule.contains(_cylinder_points(0.1, 0.2, 4000, np.random.default_rng(2), apex=True)))
    assert capsule.contains(np.array([[0, 0, 0.2]]))[0]
    # coal's apex is at +halfLength: a tiny sphere there touches the cone
    request = coal.DistanceRequest()
    d = coal.distance(
        cone,
        coal.Transform3s(),
        coal.Sphere(1e-4),
        coal.Transform3s(np.eye(3), np.array([0, 0, 0.2])),
        request,
        coal.DistanceResult(),
    )
    assert d == pytest.approx(-1e-4, abs=1e-6)


@pytest.mark.parametrize("kind", ["mesh", "convex"])
def test_a_mesh_becomes_the_capsule_about_its_principal_axis_that_holds_its_vertices(kind):
    rng = np.random.default_rng(3)
    stretch = np.diag([0.3, 0.08, 0.05])
    points = rng.normal(size=(300, 3)) @ stretch @ _rotation(rng).T + np.array([0.1, -0.2, 0.3])
    if kind == "mesh":
        geometry = _mesh(points)
    else:
        vertices = coal.StdVec_Vec3s()
        for point in points:
            vertices.append(point)
        geometry = coal.Convex.convexHull(vertices, False, None)
    capsule = fit_primitive(geometry)
    assert capsule.kind == CAPSULE
    assert np.all(capsule.contains(points))
    axis = (capsule.b - capsule.a) / np.linalg.norm(capsule.b - capsule.a)
    own = np.asarray(geometry.vertices() if kind == "mesh" else geometry.points())  # a hull keeps its corners only
    principal = np.linalg.svd(own - own.mean(0))[2][0]
    assert abs(axis @ principal) == pytest.approx(1.0, abs=1e-9)


def _conservative(geometry: coal.CollisionGeometry, primitive: Primitive, seed: int) -> None:
    """Against random capsules and boxes: the primitive's distance never exceeds coal's of the shape."""
    rng = np.random.default_rng(seed)
    request = coal.DistanceRequest()
    gaps = []
    for _ in range(400):
        R, t = _rotation(rng), rng.uniform(-0.4, 0.4, 3)
        if rng.uniform() < 0.5:
            r, half = rng.uniform(0.01, 0.1), rng.uniform(0, 0.2)
            other, fitted = coal.Capsule(r, 2 * half), Primitive.capsule([0, 0, -half], [0, 0, half], r)
        else:
            h = rng.uniform(0.01, 0.2, 3)
            other, fitted = coal.Box(*(2 * h)), Primitive.box(np.zeros(3), np.eye(3), h)
        reference = coal.distance(
            geometry, coal.Transform3s(), other, coal.Transform3s(R, t), request, coal.DistanceResult()
        )
        moved = fitted.moved(R, t)
        ours = pair_distance(
            np.array([primitive.kind, moved.kind]), np.array([primitive.row(), moved.row()]), 0, 1, np.empty(9)
        )
        gaps.append(reference - ours)
    gaps = np.array(gaps)
    assert np.all(gaps >= -1e-9)
    return gaps


def test_fitted_distances_never_exceed_coals_of_the_true_shapes():
    rng = np.random.default_rng(4)
    points = rng.normal(size=(90, 3)) @ np.diag([0.2, 0.05, 0.04])
    shapes = [coal.Cylinder(0.035, 0.155), coal.Cylinder(0.075, 0.06), coal.Cone(0.1, 0.3), _mesh(points)]
    for i, geometry in enumerate(shapes):
        gaps = _conservative(geometry, fit_primitive(geometry), seed=10 + i)
        if isinstance(geometry, coal.Cylinder):  # and for a cylinder not by much: its caps [m]
            assert np.median(gaps) < 0.005


def test_spheres_capsules_and_boxes_are_kept():
    sphere = fit_primitive(coal.Sphere(0.1))
    assert sphere.kind == CAPSULE and sphere.radius == 0.1 and np.all(sphere.a == sphere.b)
    capsule = fit_primitive(coal.Capsule(0.05, 0.3))
    assert capsule.radius == 0.05 and np.allclose(capsule.b - capsule.a, [0, 0, 0.3])
    box = fit_primitive(coal.Box(0.58, 0.38, 0.1583))
    assert box.kind == BOX and np.allclose(box.half, [0.29, 0.19, 0.07915])


def test_other_shapes_are_refused_by_name():
    with pytest.raises(ModelError, match="'lens'"):
        fit_primitive(coal.Ellipsoid(0.1, 0.2, 0.3), "lens")


def test_moved_rows_place_the_primitive():
    rng = np.random.default_rng(5)
    R, t = _rotation(rng), rng.normal(size=3)
    box = Primitive.box([0.1, 0, 0], np.eye(3), [0.1, 0.2, 0.3]).moved(R, t)
    row = box.row()
    assert np.allclose(row[0:3], R @ [0.1, 0, 0] + t) and np.allclose(row[3:12].reshape(3, 3), R)
    capsule = Primitive.capsule([0, 0, 0], [1, 0, 0], 0.2).moved(R, t)
    assert np.allclose(capsule.row()[3:6], R @ [1, 0, 0] + t) and capsule.row()[6] == 0.2
