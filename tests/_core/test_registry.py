"""Tests of coopik._core.registry: named entries in registration order, and the registries built on it."""

from __future__ import annotations

import doctest
import pickle
from types import SimpleNamespace

import pytest

import coopik
import coopik._core.registry
from coopik._core.registry import Registry
from coopik.exceptions import SettingsError
from coopik.optimizers import get, names
from coopik.solvers import get_solver

# every registry of the package as (get, names): the same behaviour is expected of each
REGISTRIES = {"optimizers": (get, names), "solvers": (get_solver, coopik.algorithms)}


@pytest.fixture
def colours() -> Registry:
    registry = Registry("colour", field="colour")
    for name in ("red", "green", "blue"):
        registry.register(SimpleNamespace(name=name))
    return registry


def test_names_are_listed_in_registration_order_not_sorted(colours):
    assert colours.names() == ["red", "green", "blue"]
    assert len(colours) == 3


def test_register_returns_the_entry_and_get_gives_it_back(colours):
    cyan = SimpleNamespace(name="cyan")
    assert colours.register(cyan) is cyan
    assert colours.get("cyan") is cyan


def test_an_explicit_name_overrides_the_entrys_own():
    registry: Registry[object] = Registry("function", field="type")
    registry.register(len, name="length")
    assert registry.names() == ["length"] and registry.get("length") is len


def test_a_name_registered_twice_is_a_value_error_naming_the_kind_and_name(colours):
    with pytest.raises(ValueError, match="colour 'red' is registered already"):
        colours.register(SimpleNamespace(name="red"))
    assert colours.names() == ["red", "green", "blue"]  # the first entry stays


@pytest.mark.parametrize("name", ["purple", "", None, 3, ["red"]])
def test_an_unknown_name_is_a_settings_error_with_the_field_and_the_valid_names(colours, name):
    with pytest.raises(SettingsError) as info:
        colours.get(name)
    error = info.value
    assert str(error) == f"unknown colour '{name}'; choose one of red, green, blue"
    assert error.field == "colour"
    assert error.choices == ("red", "green", "blue")
    assert name not in colours


def test_the_unknown_name_error_survives_pickling_with_its_data(colours):
    with pytest.raises(SettingsError) as info:
        colours.get("purple")
    copy = pickle.loads(pickle.dumps(info.value))
    assert (str(copy), copy.field, copy.choices) == (str(info.value), "colour", ("red", "green", "blue"))


def test_membership_is_by_name_and_an_unhashable_name_is_no_member(colours):
    assert "red" in colours and "purple" not in colours
    assert ["red"] not in colours


def test_the_module_example_runs():
    assert doctest.testmod(coopik._core.registry).failed == 0


# ---- the package's registries ---------------------------------------------------------------


@pytest.mark.parametrize("registry", list(REGISTRIES))
def test_each_registry_names_entries_that_carry_their_name(registry):
    get_entry, list_names = REGISTRIES[registry]
    assert list_names() and len(set(list_names())) == len(list_names())
    for name in list_names():
        assert get_entry(name).name == name


@pytest.mark.parametrize("registry", list(REGISTRIES))
def test_each_registry_refuses_an_unknown_algorithm_naming_the_field_and_every_choice(registry):
    get_entry, list_names = REGISTRIES[registry]
    with pytest.raises(SettingsError, match="unknown algorithm 'nope'") as info:
        get_entry("nope")
    assert info.value.field == "algorithm"
    assert info.value.choices == tuple(list_names())
    for name in list_names():
        assert name in str(info.value)
