# A small parameter sweep of the paper's SDE: F in {0.4, 0.5, 0.6} x CR in {0.7, 0.9}, two seeds,
# on the paper's circular path cut to 20 points: 12 jobs, about half a minute on two cores.
#
#   coopik study examples/studies/sde_F_CR_sweep.yaml            # on a LocalCluster of this machine
#   coopik study examples/studies/sde_F_CR_sweep.yaml --scheduler tcp://HOST:8786   # on a Dask cluster
#
# tasks       task files, relative to this file; each job takes its robot, path, x0, objective and
#             the rest of its solver settings from its task.
# algorithms  default: each task's solver.algorithm.
# seeds       a list, or {first: 1, count: 25}; default: each task's solver.seed.
# settings    solver settings of the algorithms: a list of values is swept (every combination of the
#             lists is run), a single value is fixed.
# points      path points M, overriding the tasks' task.path.points (--points overrides this).
# output.dir  the study folder, relative to this file (--out overrides it). It gets one results folder
#             per job, <task>/<algorithm>/<settings>/seed_<s>/ (e.g. circular/sde/F=0.4,CR=0.7/seed_1),
#             results.csv (one row per job), summary.md (one row per task, algorithm and settings,
#             over the seeds) and study.json.

tasks: [../tasks/circular.yaml]
algorithms: [sde]
seeds: [1, 2]
settings:
  F: [0.4, 0.5, 0.6]
  CR: [0.7, 0.9]
points: 20
output:
  dir: ../../results/sde_F_CR_sweep
