"""URDF texts and helpers shared by the model tests (test_robot, test_description, test_urdf_validation, ...)."""

from __future__ import annotations

import textwrap
from pathlib import Path

DATA = Path(__file__).resolve().parent / "data"
TWO_ARGS = DATA / "two_args.urdf.xacro"

ARM_URDF = """\
<?xml version="1.0"?>
<robot name="small_arm">
  <link name="base"/>
  <link name="l1"/>
  <link name="l2"/>
  <link name="tip"/>
  <joint name="spin" type="continuous">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="l2"/><child link="tip"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
  </joint>
</robot>
"""


def write(tmp_path: Path, name: str, text: str) -> Path:
    """``text`` (dedented) written to ``tmp_path / name``."""
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path
