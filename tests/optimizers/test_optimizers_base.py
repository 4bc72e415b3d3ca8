"""Tests of coopik.optimizers.base: each algorithm's settings, built and checked (errors name the field)."""

from __future__ import annotations

import math
from dataclasses import fields

import pytest
from optimizer_support import box, sphere

from coopik.exceptions import SettingsError
from coopik.optimizers import CFPSOSettings, FPASettings, KABCSettings, get, make_settings, minimize, names, sde

# the registered algorithms built on SDE's operators (sde, de), from the registry
DE_FAMILY = [n for n in names() if issubclass(get(n).settings_class, sde.SDESettings)]


def test_every_algorithm_has_its_own_settings_class_and_a_summary():
    classes = {get(a).settings_class for a in names()}
    assert len(classes) == len(names())
    assert all(get(a).summary for a in names())


# ---- settings validation -----------------------------------------------------------------


@pytest.mark.parametrize("algorithm", names())
@pytest.mark.parametrize("population", [0, -3])
def test_zero_or_negative_population_raises_naming_population(algorithm, population):
    with pytest.raises(SettingsError, match="'population'"):
        make_settings(algorithm, population=population)


@pytest.mark.parametrize("algorithm", names())
def test_population_below_the_algorithm_minimum_raises_naming_population(algorithm):
    cls = get(algorithm).settings_class
    extra = {"food_sources": 2} if algorithm == "kabc" else {}
    make_settings(algorithm, population=cls.min_population, **extra)  # the minimum itself is fine
    with pytest.raises(SettingsError, match="'population'"):
        make_settings(algorithm, population=cls.min_population - 1, **extra)


@pytest.mark.parametrize("algorithm", names())
@pytest.mark.parametrize("value", [0, 2.5, "30"])
def test_bad_max_generations_raises_naming_it(algorithm, value):
    with pytest.raises(SettingsError, match="'max_generations'"):
        make_settings(algorithm, max_generations=value)


@pytest.mark.parametrize("algorithm", DE_FAMILY)
@pytest.mark.parametrize(("name", "value"), [("F", -0.1), ("F", 2.01), ("F", math.nan), ("CR", -0.01), ("CR", 1.5)])
def test_de_weight_or_crossover_out_of_range_raises_naming_it(algorithm, name, value):
    with pytest.raises(SettingsError, match=f"'{name}'"):
        make_settings(algorithm, **{name: value})


@pytest.mark.parametrize(
    ("algorithm", "name", "value"),
    [("sde", "mutation", "rand2"), ("sde", "switch", "late"), ("de", "mutation", ""), ("fpa", "global_if", "rand=p")],
)
def test_unknown_choice_string_raises_naming_the_field_and_choices(algorithm, name, value):
    with pytest.raises(SettingsError, match=f"'{name}'") as info:
        make_settings(algorithm, **{name: value})
    assert "one of" in str(info.value)


@pytest.mark.parametrize("algorithm", names())
def test_unknown_setting_name_raises_listing_the_valid_ones(algorithm):
    with pytest.raises(SettingsError, match="bogus") as info:
        make_settings(algorithm, bogus=1)
    assert "population" in str(info.value)


@pytest.mark.parametrize(
    ("name", "value"),
    [("C1", 0.0), ("C2", -1.0), ("C1", math.inf), ("vmax_fraction", 0.0), ("vmax_fraction", -0.5)],
)
def test_cfpso_non_positive_values_raise_naming_them(name, value):
    with pytest.raises(SettingsError, match=f"'{name}'"):
        CFPSOSettings(**{name: value})


def test_cfpso_phi_at_most_4_raises_because_the_constriction_is_undefined():
    with pytest.raises(SettingsError, match="'C1' \\+ 'C2' must exceed 4"):
        CFPSOSettings(C1=2.0, C2=2.0)
    CFPSOSettings(C1=2.0, C2=2.0001)  # just above 4 is fine


@pytest.mark.parametrize(
    ("name", "value"),
    [("p", -0.1), ("p", 1.1), ("lam", 0.0), ("lam", 2.0), ("lam", 2.5), ("levy_scale", 0.0), ("levy_scale", math.nan)],
)
def test_fpa_values_out_of_range_raise_naming_them(name, value):
    with pytest.raises(SettingsError, match=f"'{name}'"):
        FPASettings(**{name: value})


@pytest.mark.parametrize(
    ("values", "name"),
    [
        (dict(food_sources=1), "food_sources"),
        (dict(food_sources=20.0), "food_sources"),
        (dict(population=10), "food_sources"),
        (dict(limit=0), "limit"),
        (dict(limit=2.5), "limit"),
    ],
)
def test_kabc_bad_food_sources_or_limit_raise_naming_them(values, name):
    with pytest.raises(SettingsError, match=f"'{name}'"):
        KABCSettings(**values)


def test_settings_of_the_wrong_algorithm_are_rejected():
    with pytest.raises(SettingsError, match="CFPSOSettings") as info:
        minimize(sphere, box(2, 1.0), algorithm="cfpso", settings=FPASettings())
    assert info.value.field == "settings"


@pytest.mark.parametrize(
    ("values", "field", "choices"),
    [
        (dict(F=5.0), "F", ()),
        (dict(population=1), "population", ()),
        (dict(max_generations=0), "max_generations", ()),
        (dict(mutation="rand2"), "mutation", sde.MUTATIONS),
        (dict(bogus=1, other=2), "bogus", tuple(f.name for f in fields(sde.SDESettings))),
    ],
)
def test_a_settings_error_carries_the_field_and_the_valid_choices(values, field, choices):
    with pytest.raises(SettingsError) as info:
        make_settings("sde", **values)
    assert (info.value.field, info.value.choices) == (field, choices)
