"""Benchmark of the converged default (method "converged"): the speed targets of the shipped series.

Measures (medians; figures in ``docs/performance.md``)

1. ``converged_1e6``: ``transport(alpha)`` for 10^6 alpha in [0, 1], d = 3 (eta*, kappa*, mu*, zeta*,
   a2 with error bounds), against the inline numpy first-Sonine formulas of ``bench_scale.py``
   measured in the same run -- target at most 2x;
2. ``converged_scalar``: one warm scalar call ``transport(0.3)`` -- target 50 us; the first-Sonine
   scalar call in the same run for comparison;
3. ``cli_table_101``: ``granular-transport table --alpha 0:1:0.01`` as a whole process against
   ``python -c "import numpy"`` (interleaved fresh processes) -- target at most 1.5x, and neither
   sympy nor scipy imported;
4. ``radial_table_21``: ``granular-transport table --alpha 0:1:0.05 --method radial`` (the radial
   solver from scratch at its default level) as a whole process -- target 2 s.

Usage::

    python benchmarks/bench_converged.py [--quick] [--json out.json]
"""
import os
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

import numpy as np  # noqa: E402

from bench_scale import bdks_inline  # noqa: E402
from run_all import REPO, bench_main, record, repo_env, summarise, timed  # noqa: E402

KEYS = ("inline_numpy", "converged_1e6", "first_sonine_scalar", "converged_scalar", "import_numpy",
        "cli_table_101", "radial_table_21")


def _cli():
    exe = shutil.which("granular-transport")
    return [exe] if exe else [sys.executable, "-m", "granular_transport"]


def _interleaved(commands, repeat):
    times = {k: [] for k in commands}
    for _ in range(repeat):
        for k, argv in commands.items():
            t0 = time.perf_counter()
            proc = subprocess.run(argv, capture_output=True, text=True, env=repo_env(), cwd=REPO)
            times[k].append(time.perf_counter() - t0)
            if proc.returncode != 0:
                raise RuntimeError(f"{argv} failed:\n{proc.stderr}")
    return {k: summarise(v) for k, v in times.items()}


def run(quick=False, profile=True):
    import granular_transport as gt

    res = {}
    n = 10_000 if quick else 1_000_000
    rep = 3 if quick else 7
    alpha = np.linspace(0.0, 1.0, n)
    base = record(f"inline numpy BDKS formulas, {n} alpha", timed(lambda: bdks_inline(alpha), rep, warmup=1))
    res["inline_numpy"] = base
    gt.transport(alpha[:10])
    res["converged_1e6"] = record(f"transport({n} alpha) (converged default: 5 quantities + error bounds)",
                                  timed(lambda: gt.transport(alpha, warn=False), rep, warmup=1),
                                  baseline=dict(base, label="inline numpy"), ratio_target=2.0)
    calls = 2000 if quick else 20000

    def loop(fn):
        def go():
            for _ in range(calls):
                fn()
        return go

    gt.transport(0.3, method="first-sonine", warn=False)
    t = timed(loop(lambda: gt.transport(0.3, method="first-sonine", warn=False)), 5)
    res["first_sonine_scalar"] = record('transport(0.3, method="first-sonine", warn=False), one call',
                                        {k: (v / calls if k.endswith("_s") else v) for k, v in t.items()
                                         if k != "times_s"})
    gt.transport(0.3)
    t = timed(loop(lambda: gt.transport(0.3)), 5)
    res["converged_scalar"] = record("transport(0.3), one warm call (converged default)",
                                     {k: (v / calls if k.endswith("_s") else v) for k, v in t.items()
                                      if k != "times_s"}, target_s=50e-6)
    fresh = _interleaved({"numpy": [sys.executable, "-c", "import numpy"],
                          "cli": _cli() + ["table", "--alpha", "0:1:0.01"]}, 3 if quick else 9)
    res["import_numpy"] = record('python -c "import numpy" (fresh process)', fresh["numpy"])
    probe = subprocess.run([sys.executable, "-c", "import sys, io, contextlib\nfrom granular_transport.io.cli "
                            "import main\nwith contextlib.redirect_stdout(io.StringIO()): main(['table', '--alpha', "
                            "'0:1:0.01'])\nprint(sorted(m for m in ('sympy', 'scipy') if m in sys.modules))"],
                           capture_output=True, text=True, env=repo_env(), cwd=REPO).stdout.strip()
    res["cli_table_101"] = record("granular-transport table --alpha 0:1:0.01 (whole process)", fresh["cli"],
                                  baseline=dict(res["import_numpy"], label='python -c "import numpy"'),
                                  ratio_target=1.5, heavy_imports=probe,
                                  note=f"heavy modules imported: {probe}")
    args = ["table", "--alpha", "0:1:0.05", "--method", "radial"] if not quick else \
        ["table", "--alpha", "0:1:0.5", "--method", "radial", "--level", "1"]  # smoke run: 3 rows, level 1
    t = _interleaved({"radial": _cli() + args}, 1 if quick else 3)["radial"]
    res["radial_table_21"] = record(f"granular-transport {' '.join(args)} (whole process)", t, target_s=2.0,
                                    dominant="the collision kernels of the radial discretisation (see the radial "
                                             "section): the shipped series make this the slow path")
    return res, {}


def main(argv=None):
    out = bench_main("bench_converged.py", __doc__.splitlines()[0], run, argv)
    return 0 if out else 1


if __name__ == "__main__":
    sys.exit(main())
