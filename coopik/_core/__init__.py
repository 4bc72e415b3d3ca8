"""The plumbing every layer shares: registries, seeds, memory checks, numba's cache, interrupts.

Nothing here knows robots or solvers; these modules import only :mod:`coopik.exceptions`.
"""
