"""Which pairs are checked: adjacent and same-joint objects excluded, SRDF and listed pairs disabled, labels."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import coopik
from coopik.exceptions import FrameNotFound, InputError
from coopik.model.collision import BETWEEN, WITHIN, WORLD, CollisionModel, Obstacle, parse_srdf, read_srdf

DATA = Path(__file__).resolve().parents[2] / "data"
SRDF = Path(__file__).resolve().parents[3] / "urdf" / "coop_youbots.srdf"
PAIR = Path(coopik.__file__).parent.parent / "urdf" / "coop_youbots.urdf.xacro"


@pytest.fixture(scope="module")
def collision(youbot_pair) -> CollisionModel:
    return CollisionModel(youbot_pair)


def _links(collision: CollisionModel) -> set[frozenset[str]]:
    return {frozenset(p.links) for p in collision.pairs}


def test_adjacent_and_rigidly_joined_links_are_not_checked(collision):
    links = _links(collision)
    for prefix in ("mm1_", "mm2_"):
        chain = ["base_link", "arm_link_1", "arm_link_2", "arm_link_3", "arm_link_4", "arm_link_5"]
        for a, b in zip(chain, chain[1:]):  # parent and child joints
            assert frozenset((prefix + a, prefix + b)) not in links
        assert frozenset((prefix + "arm_base", prefix + "arm_link_1")) not in links  # arm_base rides on the base
        assert frozenset((prefix + "base_link", prefix + "arm_base")) not in links  # one joint, a fixed mount
    # two apart on the chain are checked
    assert frozenset(("mm1_base_link", "mm1_arm_link_2")) in links
    assert frozenset(("mm1_arm_link_1", "mm1_arm_link_3")) in links
    assert all(collision.objects[p.first].joint != collision.objects[p.second].joint for p in collision.pairs)


def test_pairs_are_labelled_within_or_between_robots(collision):
    for pair in collision.pairs:
        same = pair.links[0][:4] == pair.links[1][:4]
        assert pair.kind == (WITHIN if same else BETWEEN)
    # every object of one youBot against every one of the other: 10 x 10
    assert sum(p.kind == BETWEEN for p in collision.pairs) == 100
    assert any(p.name == "mm1_base_link / mm2_base_link" for p in collision.pairs)


def test_srdf_entries_are_read():
    assert read_srdf(SRDF) == [
        ("mm1_arm_base", "mm1_arm_link_2"),
        ("mm1_arm_link_3", "mm1_arm_link_5"),
        ("mm2_arm_base", "mm2_arm_link_2"),
        ("mm2_arm_link_3", "mm2_arm_link_5"),
    ]
    text = '<robot name="r"><group name="g"/><disable_collisions link1="a" link2="b" reason="Adjacent"/></robot>'
    assert parse_srdf(text) == [("a", "b")]


@pytest.mark.parametrize(
    ("text", "match"),
    [("<robot><disable_collisions link1='a'/></robot>", "needs both link1 and link2"), ("<robot>", "not valid XML")],
)
def test_bad_srdf_is_refused(text, match, tmp_path):
    path = tmp_path / "bad.srdf"
    path.write_text(text)
    with pytest.raises(InputError, match=match) as err:
        read_srdf(path)
    assert err.value.name == str(path)
    with pytest.raises(InputError, match="cannot read"):
        read_srdf(tmp_path / "missing.srdf")


def test_disabled_pairs_from_srdf_and_list_are_dropped(youbot_pair, collision):
    with_srdf = CollisionModel(youbot_pair, srdf=SRDF)
    dropped = _links(collision) - _links(with_srdf)
    assert dropped == {frozenset(p) for p in read_srdf(SRDF)}
    # per youBot: arm_base against link 2's two objects (the link, its hub), and links 3 and 5
    # with two each (link 3 and its hub, link 5 and its gripper)
    assert collision.n_pairs - with_srdf.n_pairs == 2 * (1 * 2 + 2 * 2)
    listed = CollisionModel(youbot_pair, disabled=[("mm1_base_link", "mm2_base_link")], srdf=SRDF)
    assert _links(with_srdf) - _links(listed) == {frozenset(("mm1_base_link", "mm2_base_link"))}


def test_a_disabled_pair_naming_an_unknown_link_is_refused(youbot_pair):
    with pytest.raises(FrameNotFound, match="mm1_arm_link_9") as err:
        CollisionModel(youbot_pair, disabled=[("mm1_arm_link_9", "mm1_base_link")])
    assert err.value.name == "mm1_arm_link_9" and "mm1_base_link" in err.value.frames


def test_the_srdf_holds_exactly_the_pairs_that_always_collide(collision, youbot_pair):
    X = youbot_pair.sample(3000, rng=7)
    always = {frozenset(p.links) for p in collision.always_colliding(X)}
    assert always == {frozenset(p) for p in read_srdf(SRDF)}


@pytest.mark.parametrize("margin", [0.0, 0.02, 0.3])
def test_always_colliding_is_every_pair_closer_than_the_margin_in_every_configuration(collision, youbot_pair, margin):
    X = youbot_pair.sample(200, rng=3)
    close = np.all(collision.pair_distances(X) < margin, axis=0)  # the definition, every pair in every x
    assert collision.always_colliding(X, margin) == [p for p, c in zip(collision.pairs, close) if c]
    among = np.flatnonzero(collision.pair_kinds() == WITHIN)[::-1]  # a subset, given in another order
    assert collision.always_colliding(X, margin, among=among) == [collision.pairs[i] for i in among if close[i]]
    np.testing.assert_array_equal(
        collision.pair_distances(X[:5], among=among), collision.pair_distances(X[:5])[:, among]
    )
    mask = collision.pair_kinds() == WITHIN  # the same pairs as a mask: indices, not 0 and 1
    assert collision.always_colliding(X, margin, among=mask) == [
        p for p, c, m in zip(collision.pairs, close, mask) if c and m
    ]


def test_links_locked_in_the_world_make_world_pairs():
    robot = coopik.CooperativeRobot.from_file(PAIR, end_effectors=["mm1_tool"])
    collision = CollisionModel(robot, srdf=SRDF)
    kinds = collision.pair_kinds()
    assert set(kinds) == {WITHIN, WORLD}
    # mm2's objects are all fixed in the world, so none of their pairs among themselves is checked
    assert all("mm1_" in p.links[0] or "mm1_" in p.links[1] for p in collision.pairs)
    assert np.sum(kinds == WORLD) == 100


_CHAIN = """<robot name="chain">
  <link name="base"/>
  {links}
  {joints}
</robot>"""


def _chain_urdf(folder: Path, with_geometry: dict[str, bool]) -> Path:
    """A chain base -> l1 -> l2 -> l3 -> l4 of revolute joints j1..j4; links boxes where ``with_geometry`` says."""
    box = '<collision><geometry><box size="0.05 0.05 0.05"/></geometry></collision>'
    links = "\n  ".join(f'<link name="{n}">{box if g else ""}</link>' for n, g in with_geometry.items())
    names = ["base", *with_geometry]
    joints = "\n  ".join(
        f'<joint name="j{i}" type="revolute"><parent link="{names[i - 1]}"/><child link="{names[i]}"/>'
        f'<origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        for i in range(1, len(names))
    )
    file = folder / "chain.urdf"
    file.write_text(_CHAIN.format(links=links, joints=joints))
    return file


def test_links_separated_only_by_a_joint_without_geometry_count_as_adjacent(tmp_path):
    # l2 has no geometry: l1 and l3 touch at the joints between them, as l3 and l4 do; l1 and l4 do not
    urdf = _chain_urdf(tmp_path, {"l1": True, "l2": False, "l3": True, "l4": True})
    robot = coopik.CooperativeRobot.from_file(urdf, ["l4"])
    assert _links(CollisionModel(robot)) == {frozenset(("l1", "l4"))}


def test_links_two_joints_apart_with_geometry_between_them_are_checked(tmp_path):
    urdf = _chain_urdf(tmp_path, {"l1": True, "l2": True, "l3": True, "l4": True})
    robot = coopik.CooperativeRobot.from_file(urdf, ["l4"])
    assert _links(CollisionModel(robot)) == {frozenset(p) for p in (("l1", "l3"), ("l1", "l4"), ("l2", "l4"))}


def test_a_chain_bolted_to_the_world_is_adjacent_to_its_mount_and_checked_against_the_rest(tmp_path):
    # a fixed arm: the world link "base" has geometry; l1 touches it at j1, l2 and l3 do not
    urdf = _chain_urdf(tmp_path, {"l1": True, "l2": True, "l3": True})
    box = '<collision><geometry><box size="0.05 0.05 0.05"/></geometry></collision>'
    urdf.write_text(urdf.read_text().replace('<link name="base"/>', f'<link name="base">{box}</link>'))
    robot = coopik.CooperativeRobot.from_file(urdf, ["l3"])
    pairs = CollisionModel(robot).pairs
    assert {frozenset(p.links) for p in pairs} == {frozenset(p) for p in (("base", "l2"), ("base", "l3"), ("l1", "l3"))}
    assert {p.kind for p in pairs if "base" in p.links} == {WORLD}


def test_a_base_that_drives_is_checked_against_the_world_and_an_obstacle_is_no_joints_mount(tmp_path):
    box = '<collision><geometry><box size="0.05 0.05 0.05"/></geometry></collision>'
    # a world link with geometry, then a base on x and y joints without geometry and a heading joint
    urdf = _chain_urdf(tmp_path, {"bx": False, "by": False, "body": True, "arm": True})
    urdf.write_text(urdf.read_text().replace('<link name="base"/>', f'<link name="base">{box}</link>'))
    robot = coopik.CooperativeRobot.from_file(urdf, ["arm"])
    assert {frozenset(p.links) for p in CollisionModel(robot).pairs} == {
        frozenset(p) for p in (("base", "body"), ("base", "arm"))
    }
    # a fixed arm on a mount without geometry, and an obstacle named after the mount: still checked
    urdf = _chain_urdf(tmp_path, {"l1": True, "l2": True})
    robot = coopik.CooperativeRobot.from_file(urdf, ["l2"])
    named = Obstacle.box((0.1, 0.1, 0.1), xyz=(0.0, 0.0, 0.3), name="base")
    links = {frozenset(p.links) for p in CollisionModel(robot, obstacles=[named]).pairs}
    assert frozenset(("l1", "base")) in links and frozenset(("l2", "base")) in links
