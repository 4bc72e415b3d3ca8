"""World obstacles and the held object's shape in the youBot pair's collision model, against coal."""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin
import pytest
import trimesh

import coopik
from coopik.exceptions import SettingsError
from coopik.model.collision import OBJECT, WORLD, CollisionModel
from coopik.model.collision.obstacles import Obstacle, as_obstacles

N = 40  # random configurations per obstacle kind
EXACT = (coal.Box, coal.Sphere, coal.Capsule)  # shapes the kernels hold exactly


def _rotation(rng: np.random.Generator) -> np.ndarray:
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    return pin.Quaternion(q[3], q[0], q[1], q[2]).matrix()


def _obstacle(kind: str, rng: np.random.Generator, mesh: str) -> Obstacle:
    # near the bases and arms at x0 (the pair stands about the origin, 0.5 m apart in y)
    xyz = tuple(rng.uniform([-0.2, -0.7, 0.0], [0.8, 0.2, 0.6]))
    rpy = tuple(rng.uniform(-np.pi, np.pi, 3))
    if kind == "box":
        return Obstacle.box(tuple(rng.uniform(0.05, 0.3, 3)), xyz=xyz, rpy=rpy)
    if kind == "sphere":
        return Obstacle.sphere(float(rng.uniform(0.03, 0.2)), xyz=xyz)
    if kind in ("cylinder", "capsule"):
        maker = Obstacle.cylinder if kind == "cylinder" else Obstacle.capsule
        return maker(float(rng.uniform(0.02, 0.1)), float(rng.uniform(0.1, 0.6)), xyz=xyz, rpy=rpy)
    return Obstacle.mesh(mesh, scale=float(rng.uniform(0.5, 1.5)), xyz=xyz, rpy=rpy)


@pytest.fixture(scope="module")
def mesh_file(tmp_path_factory) -> str:
    path = tmp_path_factory.mktemp("mesh") / "crate.stl"
    # two shells in one file (a union would need a boolean backend trimesh does not bring)
    trimesh.util.concatenate([trimesh.creation.box((0.3, 0.2, 0.1)), trimesh.creation.icosphere(radius=0.09)]).export(
        path
    )
    return str(path)


def _configurations(robot, rng: np.random.Generator, n: int) -> np.ndarray:
    lower = np.where(np.isfinite(robot.lower), robot.lower, -0.3)
    upper = np.where(np.isfinite(robot.upper), robot.upper, 0.3)
    X = coopik.paper.x0(1) + rng.uniform(-0.3, 0.3, (n, robot.dof))
    return np.clip(X, lower, upper)


@pytest.mark.parametrize("kind", ["box", "sphere", "capsule", "cylinder", "mesh"])
def test_obstacle_distances_match_coal_and_never_exceed_it(youbot_pair, mesh_file, kind):
    """Box, sphere, capsule: the compiled distance is coal's; cylinder, mesh: a fitted hull, never farther.

    Against every link; equal where the link's own shape is exact too (the bases' and grippers'
    boxes; the arms' cylinders are capsules that hold them, never farther either).
    """
    rng = np.random.default_rng(["box", "sphere", "capsule", "cylinder", "mesh"].index(kind))
    compared = 0
    for _ in range(4):
        model = CollisionModel(youbot_pair, obstacles=[_obstacle(kind, rng, mesh_file)])
        world = np.array([p.kind == WORLD and "obstacle_0" in p.links for p in model.pairs])
        assert world.sum() == sum(o.joint != 0 for o in model.objects[: model.n_links])
        shapes = model.geometry.geometryObjects
        exact = np.array([all(isinstance(shapes[k].geometry, EXACT) for k in (p.first, p.second)) for p in model.pairs])
        X = _configurations(youbot_pair, rng, N // 4)
        ours, reference = model.pair_distances(X), model.reference_distances(X)
        assert np.all(ours[:, world] <= reference[:, world] + 1e-7)
        # coal's penetration depth is EPA's estimate: compare where the shapes are apart
        both = (world & exact)[None] & (reference > 1e-4)
        np.testing.assert_allclose(ours[both], reference[both], atol=1e-7)
        compared += int(both.sum())
    assert compared > (40 if kind in ("box", "sphere", "capsule") else -1)


def test_a_mesh_obstacle_is_fitted_by_a_primitive_that_holds_every_vertex(youbot_pair, mesh_file):
    obstacle = Obstacle.mesh(mesh_file, scale=(1.0, 2.0, 0.5), xyz=(0.5, -0.2, 0.3), rpy=(0.3, -0.2, 1.0))
    model = CollisionModel(youbot_pair, obstacles=[obstacle])
    fitted = model.objects[model.n_links]
    vertices = obstacle.mesh_data()[0]
    placement = obstacle.placement
    assert fitted.link == "obstacle_0"
    assert fitted.primitive.contains(vertices @ placement.rotation.T + placement.translation, tol=1e-9).all()


def _bar_model(robot, obstacles=()) -> CollisionModel:
    return CollisionModel(robot, obstacles=obstacles, held=Obstacle.box((0.03, 0.6, 0.03)))


def test_the_held_object_is_not_checked_against_the_grippers_and_their_wrists(youbot_pair):
    model = _bar_model(youbot_pair, [Obstacle.sphere(0.1, xyz=(1.0, 0.0, 0.5))])
    grasped = {f"mm{i}_arm_link_{k}" for i in (1, 2) for k in (4, 5)}
    assert set(model.grasped_links) == grasped
    held = [p for p in model.pairs if p.kind == OBJECT]
    partners = {p.links[0] for p in held}
    assert partners.isdisjoint(grasped)
    assert {"mm1_base_link", "mm2_base_link", "mm1_arm_link_3", "mm2_arm_link_3", "obstacle_0"} <= partners
    assert all(p.links[1] == "object" for p in held)


def test_the_held_objects_distance_follows_its_pose_as_coal_says(youbot_pair):
    """The bar placed per configuration: compiled distances within coal's, equal where apart."""
    model = _bar_model(youbot_pair)
    rng = np.random.default_rng(3)
    X = _configurations(youbot_pair, rng, 12)
    rotations = np.array([_rotation(rng) for _ in X])
    positions = rng.uniform([0.0, -0.6, 0.1], [0.7, 0.1, 0.6], (len(X), 3))
    held = np.array([p.kind == OBJECT for p in model.pairs])
    shapes = model.geometry.geometryObjects
    exact = np.array([isinstance(shapes[p.first].geometry, EXACT) for p in model.pairs])[held]
    ours = model.pair_distances(X, (rotations, positions))[:, held]
    reference = model.reference_distances(X, (rotations, positions))[:, held]
    apart = (reference > 1e-4) & exact[None]
    assert apart.sum() > 20
    np.testing.assert_allclose(ours[apart], reference[apart], atol=1e-7)
    assert np.all(ours <= reference + 1e-7)
    # at the origin (no poses) the bar is elsewhere: the pose is what moved it
    assert not np.allclose(model.pair_distances(X)[:, held], ours)
    clearance, _ = model.clearances(X, (rotations, positions))
    np.testing.assert_allclose(clearance, model.pair_distances(X, (rotations, positions)).min(axis=1))


def test_obstacle_entries_are_checked_and_name_the_field(tmp_path):
    with pytest.raises(SettingsError) as err:
        as_obstacles([{"box": [0.2, 0.2, 0.3]}, {"sphere": -0.1}])
    assert err.value.field == "obstacles[1].sphere"
    with pytest.raises(SettingsError) as err:
        as_obstacles([{"box": [0.2, 0.2], "pose": {"xyz": [0, 0, 0]}}])
    assert "3 finite numbers" in str(err.value)
    with pytest.raises(SettingsError) as err:
        Obstacle.from_dict(
            {
                "cylinder": {"radius": 0.05, "length": 0.8},
                "pose": {"xyz": [0, 1, 0.4], "rpy": [0] * 3, "quaternion": [0, 0, 0, 1]},
            }
        )
    assert err.value.field == "pose.quaternion"
    with pytest.raises(SettingsError) as err:
        Obstacle.from_dict({"mesh": "table.stl"}, tmp_path)
    assert err.value.field == "mesh"
    quarter = Obstacle.from_dict(
        {"capsule": {"radius": 0.05, "length": 0.8}, "pose": {"quaternion": [0, 0, 0.7071068, 0.7071068]}}
    )
    np.testing.assert_allclose(np.array(quarter.rotation) @ [1, 0, 0], [0, 1, 0], atol=1e-6)
    again = Obstacle.from_dict(quarter.to_dict())
    assert (again.kind, again.size, again.xyz) == (quarter.kind, quarter.size, quarter.xyz)
    np.testing.assert_allclose(again.rotation, quarter.rotation, atol=1e-12)
