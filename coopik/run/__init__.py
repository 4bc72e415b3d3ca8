"""Runs: one point, many points, a whole path, and what a run leaves on disk.

:mod:`~coopik.run.ik` solves one point, :mod:`~coopik.run.batch` many, :mod:`~coopik.run.tracking`
a path; :mod:`~coopik.run.result`, :mod:`~coopik.run.result_files` and
:mod:`~coopik.run.checkpoint` hold, read and write its results. The modules load on their own.
"""
