"""Collision rates of the compiled DSMC kernels of this checkout against another one, in one session.

Runs, in alternating fresh processes (``--rounds`` times each), the same two calls in both checkouts,
on one thread, and reports collisions per CPU second (medians over the rounds, and the best round: the
figure least affected by other jobs on a shared machine) and their ratios
new / old:

- ``dsmc.hcs(0.5, dim, particles=10000, replicas=2, collisions=100, burn_in=2, backend="numba")``
  (default sampling every 0.5 collisions per particle; burn-in counted), d = 3 and 2;
- ``dsmc.transport(alpha, dim, particles=1000, collisions=3000, replicas=2, basis=3, dt=0.2)``
  (the validation grid's settings), alpha = 0.5 and 0.1, d = 3 and 2; the CPU time of the collision loop.

The compilation is done (and cached) in each process before timing.

Usage::

    git worktree add /tmp/old <revision>
    python benchmarks/compare_dsmc_kernels.py --old /tmp/old [--rounds 3]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
NEW = os.path.join(HERE, "..")

CHILD = r"""
import json, sys, time, warnings
sys.path.insert(0, sys.argv[1])
warnings.simplefilter("ignore")
from granular_transport import dsmc
out = {}
dsmc.hcs(0.5, particles=200, collisions=1, replicas=2, seed=0, backend="numba", workers=1)
dsmc.transport(0.5, 3, particles=200, collisions=50, replicas=2, seed=0, workers=1, basis=3, dt=0.2)
for d in (3, 2):
    c0 = time.process_time()
    r = dsmc.hcs(0.5, dim=d, particles=10000, collisions=100, burn_in=2, seed=1, replicas=2, backend="numba",
                 workers=1)
    cpu = time.process_time() - c0
    out[f"hcs d={d} N=10000"] = (r.metadata["total_collisions"] + r.metadata["burn_in_collisions"]) / cpu
for d in (3, 2):
    for alpha in (0.5, 0.1):
        r = dsmc.transport(alpha, d, particles=1000, collisions=3000, replicas=2, seed=1, basis=3, dt=0.2, workers=1)
        m = r.metadata
        out[f"transport d={d} alpha={alpha} N=1000 K=3"] = (m["total_collisions"] * (1 + m["burn_in"] / 3000)
                                                             / m["cpu_time"])
print(json.dumps(out))
"""


def measure(checkout):
    env = dict(os.environ, NUMBA_NUM_THREADS="1", OMP_NUM_THREADS="1")
    res = subprocess.run([sys.executable, "-c", CHILD, os.path.abspath(checkout)], capture_output=True, text=True,
                         env=env, cwd=os.path.abspath(checkout), check=True)
    return json.loads(res.stdout.strip().splitlines()[-1])


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--old", required=True, help="path of the other checkout (e.g. a git worktree)")
    p.add_argument("--rounds", type=int, default=3)
    args = p.parse_args(argv)
    runs = {"old": [], "new": []}
    for k in range(args.rounds):
        for name, path in (("old", args.old), ("new", NEW)):
            runs[name].append(measure(path))
            print(f"round {k + 1} {name}: " + ", ".join(f"{key} {v:.3g}" for key, v in runs[name][-1].items()),
                  flush=True)
    print("\n| measurement | old [collisions per CPU s] | new | new / old | best old | best new | best new / best old |"
          "\n|---|---|---|---|---|---|---|")
    for key in runs["new"][0]:
        o = statistics.median(r[key] for r in runs["old"])
        n = statistics.median(r[key] for r in runs["new"])
        bo = max(r[key] for r in runs["old"])
        bn = max(r[key] for r in runs["new"])
        print(f"| {key} | {o:.3g} | {n:.3g} | {n / o:.2f} | {bo:.3g} | {bn:.3g} | {bn / bo:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
