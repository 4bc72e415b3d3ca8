"""The youBot's collision geometry: loaded on the reduced model, covering the visuals, placed like Pinocchio."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import coopik
from coopik.exceptions import ModelError
from coopik.model.collision import BOX, CollisionModel, collision_geometry, collision_objects, fit_primitive
from coopik.model.collision.geometry import robot_roots

PAIR = Path(coopik.__file__).parent.parent / "urdf" / "coop_youbots.urdf.xacro"


@pytest.fixture(scope="module")
def collision(youbot_pair) -> CollisionModel:
    return CollisionModel(youbot_pair)


def test_each_youbot_has_a_base_box_and_its_arm_links(collision):
    links = [o.link for o in collision.objects]
    for prefix in ("mm1_", "mm2_"):
        assert links.count(prefix + "base_link") == 1
        for link in ("arm_base", "arm_link_1", "arm_link_3", "arm_link_4"):
            assert prefix + link in links
        assert links.count(prefix + "arm_link_5") == 2  # the link and its gripper
    assert len(collision.objects) == 20


def test_the_base_box_is_the_footprint_from_the_floor(collision, youbot_pair):
    base = next(o for o in collision.objects if o.link == "mm1_base_link")
    assert base.primitive.kind == BOX
    np.testing.assert_allclose(2 * base.primitive.half[:2], [0.58, 0.38])
    # the base frame is the footprint's centre, the world origin on the floor
    np.testing.assert_allclose(base.primitive.a[:2], 0.0, atol=1e-15)
    assert base.primitive.a[2] - base.primitive.half[2] == pytest.approx(0.0, abs=1e-12)
    assert youbot_pair.model.names[base.joint] == "mm1_base_theta"


def _visual_points(geometry) -> np.ndarray:
    """Corners of a box, rim points of a cylinder, in the shape's frame."""
    if hasattr(geometry, "halfSide"):
        h = np.asarray(geometry.halfSide)
        return np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
    angles = np.linspace(0, 2 * np.pi, 48, endpoint=False)
    rim = np.column_stack([geometry.radius * np.cos(angles), geometry.radius * np.sin(angles)])
    return np.vstack([np.column_stack([rim, np.full(48, z)]) for z in (-geometry.halfLength, geometry.halfLength)])


def test_the_collision_primitives_cover_every_visual(collision, youbot_pair):
    visual = pin.buildGeomFromUrdfString(
        youbot_pair.model, youbot_pair.source.xml, pin.GeometryType.VISUAL, package_dirs=youbot_pair.source.package_dirs
    )
    for geom in visual.geometryObjects:
        points = _visual_points(geom.geometry) @ geom.placement.rotation.T + geom.placement.translation
        # each visual is convex: inside one primitive of its joint when all its extreme points are
        holders = [
            o for o in collision.objects if o.joint == geom.parentJoint and np.all(o.primitive.contains(points, 1e-12))
        ]
        assert holders, geom.name


def test_compiled_placements_match_pinocchios(collision, youbot_pair):
    X = youbot_pair.sample(20, rng=0)
    data, gdata = youbot_pair.model.createData(), pin.GeometryData(collision.geometry)
    assert collision.compiled
    for x in X:
        pin.updateGeometryPlacements(youbot_pair.model, data, collision.geometry, gdata, youbot_pair.to_q(x))
        rows = collision.world_rows(x[None])[0]
        for o in collision.objects:
            placement = gdata.oMg[o.index]
            expected = o.local.moved(placement.rotation, placement.translation).row()
            np.testing.assert_allclose(rows[o.index], expected, atol=1e-12)


def test_geometry_on_a_reduced_model_hangs_locked_links_in_the_world():
    robot = coopik.CooperativeRobot.from_file(PAIR, end_effectors=["mm1_tool"])
    assert robot.locked_joints  # mm2's joints
    geometry = collision_geometry(robot)
    objects = collision_objects(robot.model, geometry)
    mm2 = [o for o in objects if o.link.startswith("mm2_")]
    assert mm2 and all(o.joint == 0 and o.robot == 0 for o in mm2)
    # where the full model puts them at the locked (neutral) configuration
    full = coopik.CooperativeRobot.youbots()
    full_geometry = collision_geometry(full)
    data, gdata = full.model.createData(), pin.GeometryData(full_geometry)
    pin.updateGeometryPlacements(full.model, data, full_geometry, gdata, pin.neutral(full.model))
    for o in mm2:
        k = full_geometry.getGeometryId(o.name)
        np.testing.assert_allclose(
            o.primitive.row(),
            fit_primitive(full_geometry.geometryObjects[k].geometry)
            .moved(gdata.oMg[k].rotation, gdata.oMg[k].translation)
            .row(),
            atol=1e-12,
        )


def test_robot_roots_split_the_pair(youbot_pair):
    roots = robot_roots(youbot_pair.model)
    names = youbot_pair.model.names
    assert {names[int(r)] for r in roots[1:]} == {"mm1_base_x", "mm2_base_x"}
    assert roots[0] == 0


def test_a_bare_model_has_no_collision_geometry():
    robot = coopik.CooperativeRobot(coopik.CooperativeRobot.youbots().full_model, ["mm1_tool", "mm2_tool"])
    with pytest.raises(ModelError, match="bare Pinocchio model"):
        collision_geometry(robot)
