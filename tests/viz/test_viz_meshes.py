"""Tests of coopik.viz.meshes: the display copies of mesh files keep their place and size."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import coopik
from coopik import viz


@pytest.fixture(scope="module")
def panda():
    return coopik.CooperativeRobot.from_example_robot_data("panda", ["panda_hand_tcp"])


@pytest.fixture(scope="module")
def panda_visuals(panda):
    """Panda's visual geometry: COLLADA meshes, as Pinocchio (assimp) loads them."""
    return panda.visual_model()[1]


def test_display_meshes_keep_their_place_and_size(tiago_visuals, tmp_path):
    import trimesh

    geom = tiago_visuals
    before = after = 0
    for g in geom.geometryObjects:
        if Path(g.meshPath).suffix != ".stl":
            continue
        original = trimesh.load(g.meshPath, force="mesh", process=False)
        mesh = viz.display_mesh(g.meshPath, g.meshScale)
        scale = np.abs(g.meshScale)
        lo, hi = original.vertices.min(axis=0), original.vertices.max(axis=0)
        for a, b in ((mesh.vertices.min(axis=0), lo), (mesh.vertices.max(axis=0), hi)):
            assert np.all(np.abs(a - b) * scale <= viz.DISPLAY_MESH_TOLERANCE), g.meshPath
        assert mesh.faces.max() < len(mesh.vertices)
        assert mesh.colors is None  # an STL file takes the URDF's colour
        before, after = before + len(original.faces), after + len(mesh.faces)
    assert after < 0.5 * before, f"{after} triangles left of {before}"

    # A mesh in millimetres (URDF scale 0.001): simplified within 3 mm once scaled, not 3 um.
    ball = trimesh.creation.icosphere(subdivisions=5, radius=50.0)  # 20480 triangles, 2 mm edges
    ball.export(tmp_path / "ball_mm.stl")
    mesh = viz.display_mesh(tmp_path / "ball_mm.stl", [0.001] * 3)
    assert 500 < len(mesh.faces) < 0.5 * len(ball.faces)
    assert np.allclose(mesh.vertices.min(axis=0), -50.0, atol=3.0)
    assert np.allclose(mesh.vertices.max(axis=0), 50.0, atol=3.0)
    radii = np.linalg.norm(mesh.vertices, axis=1)
    assert np.all(np.abs(radii - 50.0) < 3.0 * np.sqrt(3))
    assert viz.display_mesh(tmp_path / "missing.stl") is None


def test_decimation_meets_the_face_budget_and_keeps_the_shape():
    import trimesh

    ball = trimesh.creation.icosphere(subdivisions=5, radius=0.1)  # 20480 triangles
    vertices, faces = viz.simplify_mesh(ball.vertices, ball.faces, tolerance=1e-6, max_faces=1000)
    assert 500 <= len(faces) <= 1000
    assert faces.max() < len(vertices) and vertices.dtype == np.float32
    radii = np.linalg.norm(vertices, axis=1)
    assert np.all(np.abs(radii - 0.1) < 0.01), f"radii in [{radii.min():.4f}, {radii.max():.4f}]"


def test_collada_meshes_are_simplified_in_place_with_their_colours(panda_visuals):
    files = [g for g in panda_visuals.geometryObjects if Path(g.meshPath).suffix == ".dae"]
    assert len(files) >= 10
    for g in files:
        mesh = viz.display_mesh(g.meshPath, g.meshScale)
        assert mesh is not None, g.meshPath
        # Where Pinocchio (assimp) puts the file's triangles: same units and axes, same box.
        g.geometry.computeLocalAABB()
        box = g.geometry.aabb_local
        scale = np.asarray(g.meshScale)
        assert np.allclose(mesh.vertices.min(axis=0) * scale, box.min_, atol=viz.DISPLAY_MESH_TOLERANCE), g.name
        assert np.allclose(mesh.vertices.max(axis=0) * scale, box.max_, atol=viz.DISPLAY_MESH_TOLERANCE), g.name
        assert len(mesh.faces) <= viz.DISPLAY_MESH_MAX_FACES
        assert mesh.colors is not None and mesh.colors.shape == (len(mesh.vertices), 3)
    # The panda's links are white with dark joint caps: the file's own colours, not one grey.
    colours = np.concatenate([viz.display_mesh(g.meshPath, g.meshScale).colors for g in files])
    assert colours.max() >= 240 and colours.min() <= 80


def test_a_scene_of_meshes_stays_within_its_triangle_budget(panda_visuals):
    files = [(g.meshPath, g.meshScale) for g in panda_visuals.geometryObjects if g.meshPath.endswith(".dae")]
    alone = viz.display_meshes(files)
    budget = 30_000
    shared = viz.display_meshes(files + files[:3], total_faces=budget)  # repeats count once
    assert set(shared) == set(alone) and len(shared) == len(set(p for p, _ in files))
    have = sum(len(m.faces) for m in alone.values())
    assert have > budget, "the panda alone should need more than the budget for this test to mean anything"
    total = sum(len(m.faces) for m in shared.values())
    assert 0.8 * budget <= total <= budget
    for key, mesh in shared.items():  # shares in proportion to size: the big links give most
        assert len(mesh.faces) <= len(alone[key].faces)


def _assert_drawn_as_pinocchio_loads(geom, full, meshes) -> None:
    """The viewer's ``geom`` is Pinocchio's ``full`` visual model, object for object, but for the mesh files it drew itself."""
    import coal
    import pinocchio as pin

    assert [g.name for g in geom.geometryObjects] == [g.name for g in full.geometryObjects]
    for drawn, loaded in zip(geom.geometryObjects, full.geometryObjects):
        assert (drawn.parentJoint, drawn.parentFrame) == (loaded.parentJoint, loaded.parentFrame), drawn.name
        assert np.array_equal(drawn.placement.homogeneous, loaded.placement.homogeneous), drawn.name
        assert drawn.meshPath == loaded.meshPath and np.array_equal(drawn.meshScale, loaded.meshScale), drawn.name
        assert np.array_equal(drawn.meshColor, loaded.meshColor) and drawn.overrideMaterial == loaded.overrideMaterial
        assert drawn.meshTexturePath == loaded.meshTexturePath
        assert type(drawn.meshMaterial) is type(loaded.meshMaterial)
        if isinstance(loaded.meshMaterial, pin.GeometryPhongMaterial):
            assert np.array_equal(drawn.meshMaterial.meshEmissionColor, loaded.meshMaterial.meshEmissionColor)
            assert np.array_equal(drawn.meshMaterial.meshSpecularColor, loaded.meshMaterial.meshSpecularColor)
            assert drawn.meshMaterial.meshShininess == loaded.meshMaterial.meshShininess
        if isinstance(loaded.geometry, coal.BVHModelBase):  # a mesh file: the viewer did not load it
            assert not isinstance(drawn.geometry, coal.BVHModelBase), drawn.name
            assert meshes[drawn.meshPath, tuple(float(s) for s in drawn.meshScale)] is not None
        else:  # a box, cylinder or sphere of the URDF, as Pinocchio builds it
            assert type(drawn.geometry) is type(loaded.geometry), drawn.name


@pytest.mark.parametrize("name", ["panda", "tiago"])
def test_the_viewer_places_every_visual_as_pinocchio_does_and_reads_each_mesh_file_once(name, request):
    """The viewer's geometry is Pinocchio's, but no mesh file drawn from its display copy is loaded into coal."""
    from coopik.viz.visuals import display_model, mesh_files

    robot, full = request.getfixturevalue(name), request.getfixturevalue(f"{name}_visuals")
    model, geom, meshes = display_model(robot)
    assert model is robot.full_model
    assert set(meshes) == set(mesh_files(full)) and all(m is not None for m in meshes.values())
    _assert_drawn_as_pinocchio_loads(geom, full, meshes)


_ODD_VISUALS = """<robot name="odd">
  <link name="base">
    <visual><geometry><sphere radius="0.03"/><mesh filename="{ball}"/></geometry></visual>
    <visual><origin xyz="0.1 0 0"/><geometry><mesh filename="{ball}" scale="2 2 2"/></geometry></visual>
  </link>
  <link name="tip"><visual><origin xyz="0 0 0.1"/><geometry><mesh filename="{ball}"/></geometry></visual></link>
  <joint name="turn" type="revolute">
    <parent link="base"/><child link="tip"/><origin xyz="0 0 0.2"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <gazebo reference="tip"><link name="tip"><visual><geometry><mesh filename="{box}"/></geometry></visual></link></gazebo>
</robot>
"""


def test_the_viewer_draws_what_urdfdom_reads_a_geometrys_first_element_and_the_robots_own_links(tmp_path):
    """A mesh after a sphere in one <geometry> is not drawn (urdfdom takes the first), nor a <link> nested in <gazebo>."""
    import trimesh

    from coopik.viz.visuals import display_model

    trimesh.creation.icosphere(subdivisions=2, radius=0.05).export(tmp_path / "ball.stl")
    trimesh.creation.box(extents=(0.3, 0.3, 0.3)).export(tmp_path / "box.stl")
    urdf = tmp_path / "odd.urdf"
    urdf.write_text(_ODD_VISUALS.format(ball=tmp_path / "ball.stl", box=tmp_path / "box.stl"))
    robot = coopik.CooperativeRobot.from_file(urdf, end_effectors=["tip"])
    _, full = robot.visual_model()
    model, geom, meshes = display_model(robot)
    _assert_drawn_as_pinocchio_loads(geom, full, meshes)
    assert [g.meshPath.endswith("ball.stl") for g in geom.geometryObjects] == [False, True, True]
