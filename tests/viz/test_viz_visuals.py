"""Tests of coopik.viz.visuals: a mesh file that cannot be found or read is drawn as a grey box."""

from __future__ import annotations

import types
import warnings

import numpy as np
import pytest

import coopik
from coopik import viz

MISSING_MESH_URDF = """<?xml version="1.0"?>
<robot name="missing_mesh_arm">
  <link name="base"><visual><geometry><box size="0.2 0.2 0.1"/></geometry></visual></link>
  <link name="upper">
    <visual>
      <origin xyz="0.5 0 0"/>
      <geometry><mesh filename="meshes/does_not_exist.stl" scale="0.001 0.001 0.001"/></geometry>
      <material name="blue"><color rgba="0 0 1 1"/></material>
    </visual>
  </link>
  <link name="tip"><visual><geometry><mesh filename="ball.stl"/></geometry></visual></link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="tip_mount" type="fixed"><parent link="upper"/><child link="tip"/><origin xyz="1 0 0"/></joint>
</robot>
"""


def test_missing_mesh_file_is_drawn_as_a_grey_box_with_one_warning(tmp_path):
    import trimesh

    trimesh.creation.icosphere(radius=0.05).export(tmp_path / "ball.stl")
    (tmp_path / "arm.urdf").write_text(MISSING_MESH_URDF)
    robot = coopik.CooperativeRobot.from_file(tmp_path / "arm.urdf", ["tip"])
    with pytest.raises(coopik.exceptions.ModelError):
        robot.visual_model()  # the robot's own loader stops at the missing file

    x = np.linspace(-1.0, 1.0, 10)[:, None]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = viz.export_html(types.SimpleNamespace(x=x, robot=lambda: robot), tmp_path / "animation.html")
    messages = [str(w.message) for w in caught]
    assert len(messages) == 1 and "meshes/does_not_exist.stl" in messages[0] and "upper" in messages[0], messages

    scene = {c["path"]: c for c in viz.read_scene(out.read_text()) if c["type"] == "set_object"}
    box = scene["/meshcat/coopik/robot/visuals/upper_0"]["object"]
    g = box["geometries"][0]
    assert g["type"] == "BoxGeometry" and g["width"] == g["height"] == g["depth"] == viz.PLACEHOLDER_SIZE
    r, gr, b = (box["materials"][0]["color"] >> s & 0xFF for s in (16, 8, 0))
    assert r == gr == b and 80 < r < 200  # grey, not the visual's blue
    # Where the link is: the visual's origin, half way along the upper arm (shoulder at x = 0).
    commands = viz.read_scene(out.read_text())
    placed = {c["path"]: np.array(c["matrix"]).reshape(4, 4).T for c in commands if c["type"] == "set_transform"}
    assert np.isclose(np.linalg.norm(placed["/meshcat/coopik/robot/visuals/upper_0"][:2, 3]), 0.5)
    # The rest of the robot is drawn as usual.
    assert scene["/meshcat/coopik/robot/visuals/tip_0"]["object"]["geometries"][0]["type"] == "BufferGeometry"
    assert scene["/meshcat/coopik/robot/visuals/base_0"]["object"]["geometries"][0]["type"] == "BoxGeometry"


def test_unreadable_mesh_file_is_drawn_as_a_grey_box_too(tmp_path):
    (tmp_path / "ball.stl").write_bytes(b"\x00not an STL file" * 4)  # Pinocchio's loader fails on it
    (tmp_path / "arm.urdf").write_text(MISSING_MESH_URDF.replace("meshes/does_not_exist.stl", "ball.stl"))
    robot = coopik.CooperativeRobot.from_file(tmp_path / "arm.urdf", ["tip"])
    with pytest.warns(UserWarning, match=r"ball\.stl cannot be loaded \(link tip, upper\)"):
        page = viz.animation_html(robot, np.zeros((3, robot.dof)))
    scene = {c["path"]: c for c in viz.read_scene(page) if c["type"] == "set_object"}
    for name in ("upper_0", "tip_0"):
        assert scene[f"/meshcat/coopik/robot/visuals/{name}"]["object"]["geometries"][0]["type"] == "BoxGeometry"
