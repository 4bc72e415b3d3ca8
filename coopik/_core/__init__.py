"""The plumbing every layer shares: registries, seeds, memory checks, numba's cache, interrupts.

These modules import only :mod:`coopik.exceptions`. Nothing here knows robots; what it knows of
the solvers is names and labels that several layers print alike (a solve's phases, how a run's
per-point times were measured), never their code.
"""
