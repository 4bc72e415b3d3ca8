"""Tests of coopik.paths.registry: the path types, their specs, and the paper paths by name."""

from __future__ import annotations

from typing import Literal

import pytest
from pydantic import TypeAdapter, ValidationError

from coopik import paper, paths
from coopik.exceptions import InputError

# ---- registry and validation -------------------------------------------------------------


def test_paper_paths_registry_holds_the_four_paths_in_the_paper_order():
    assert list(paths.PAPER_PATHS) == list(paper.PATHS)
    assert paths.names() == list(paths.PAPER_PATHS)
    assert paths.get("rose") is paths.rose


def test_get_unknown_name_lists_the_valid_names():
    with pytest.raises(InputError, match="spiral.*sinusoidal, circular, trapezoidal, rose"):
        paths.get("spiral")


def test_path_types_lists_the_paper_paths_first_then_the_user_paths():
    assert paths.path_types() == (*paths.names(), "waypoints", "csv")


@pytest.mark.parametrize("name", paths.path_types())
def test_every_path_type_has_a_spec_tagged_with_its_name_that_makes_points(name):
    entry = paths.path_type(name)
    assert entry.name == name
    assert issubclass(entry.spec, paths.PathSpec)
    assert entry.spec.model_fields["type"].annotation == Literal[name]
    assert entry.spec.generate is not paths.PathSpec.generate
    assert entry.curve is not None or not entry.paper  # a paper path is a curve, get(name) gives it


def test_unknown_path_type_is_an_input_error_listing_the_types():
    with pytest.raises(InputError, match="spiral.*" + ", ".join(paths.path_types())) as info:
        paths.path_type("spiral")
    assert info.value.name == "type"


def test_spec_union_tells_the_types_apart_by_their_type_key():
    union = TypeAdapter(paths.spec_union())
    for name in paths.names():
        assert type(union.validate_python({"type": name})) is paths.path_type(name).spec
    spec = union.validate_python({"type": "waypoints", "waypoints": [[0, 0, 0], [1, 0, 0]]})
    assert isinstance(spec, paths.WaypointsPath)
    with pytest.raises(ValidationError, match="union_tag_invalid|does not match any of the expected tags"):
        union.validate_python({"type": "spiral"})


def test_a_type_registered_twice_or_without_a_literal_type_is_refused():
    with pytest.raises(ValueError, match="registered already"):
        paths.register(paths.CircularPath)

    class Untagged(paths.PathSpec):
        type: str

    with pytest.raises(ValueError, match="Literal"):
        paths.register(Untagged)
    assert "Untagged" not in paths.path_types()
