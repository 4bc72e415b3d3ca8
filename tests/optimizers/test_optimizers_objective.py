"""Tests of coopik.optimizers.objective: the package knows no problem; objectives plug themselves in."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from typing import NamedTuple

import numpy as np
import pytest
from optimizer_support import box, cooperative_problem, sphere

from coopik.optimizers import compiled_objective, make_settings, minimize, register_objective
from coopik.problem.paper_objective import CooperativeKernel


def test_the_optimizer_package_does_not_import_the_cooperative_problem():
    # `import coopik.optimizers` would run coopik/__init__.py, which imports everything; so the
    # subprocess loads the subpackage under a bare parent package, as a user of it alone would.
    code = textwrap.dedent("""
        import importlib.util, sys, types
        spec = importlib.util.find_spec("coopik")
        parent = types.ModuleType("coopik")
        parent.__path__ = list(spec.submodule_search_locations)
        sys.modules["coopik"] = parent
        import coopik._core.numba_cache
        coopik._core.numba_cache.configure()
        import coopik.optimizers
        loaded = sorted(m for m in sys.modules if m.startswith("coopik"))
        assert "coopik.optimizers.sde" in loaded, loaded
        assert not [m for m in ("coopik.problem.paper_objective", "coopik.model.robot", "coopik.model.kinematics") if m in loaded], loaded
    """)
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr


def test_the_cooperative_problem_registers_its_kernel_and_a_plain_callable_has_none():
    _, problem = cooperative_problem()
    entry = compiled_objective(problem)
    assert entry is not None and entry.kernel_type is CooperativeKernel
    assert isinstance(problem.kernel, CooperativeKernel)
    assert compiled_objective(sphere) is None
    assert compiled_objective(lambda X: X[:, 0]) is None


class _Shift(NamedTuple):
    c: np.ndarray


def test_register_objective_wants_a_new_namedtuple_class():
    with pytest.raises(ValueError, match="NamedTuple"):
        register_objective(tuple, sphere, sphere, sphere)
    with pytest.raises(ValueError, match="NamedTuple"):
        register_objective(dict, sphere, sphere, sphere)
    with pytest.raises(ValueError, match="registered already"):
        register_objective(CooperativeKernel, sphere, sphere, sphere)
    # an unregistered NamedTuple as ``kernel`` is just an attribute: the Python driver runs
    objective = type("WithKernel", (), {"kernel": _Shift(np.zeros(2)), "__call__": lambda self, X: sphere(X)})()
    assert compiled_objective(objective) is None
    assert minimize(objective, box(2, 1.0), settings=make_settings("sde", max_generations=3), rng=0).generations == 3
