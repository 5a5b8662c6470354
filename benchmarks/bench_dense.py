"""Benchmark of the dense-gas (Enskog) coefficients: the speed targets of ``transport(alpha, phi=...)``.

Measures (medians; figures in ``docs/performance.md``)

1. ``dense_table_21x11``: ``transport(alpha, phi=phi)`` (converged default, every dense quantity with
   error bounds) on the 21 alpha x 11 phi grid, warm, against the dilute converged 21-alpha table
   ``transport(alpha)`` in the same run -- target at most 3x;
2. ``dense_first_sonine_1e6``: ``transport(alpha, phi=phi, method="first-sonine")`` at 10^6 (alpha, phi)
   points (1000 alpha x 1000 phi, all dense quantities, errors measured against the converged dense
   values), against the inline numpy GD99 formulas (``enskog.gd99_first_sonine.gd99``, log convention)
   on the same 10^6 points with the contact values given -- target at most 3x;
3. ``dense_converged_1e6``: the same grid with the converged default.

Usage::

    python benchmarks/bench_dense.py [--quick] [--json out.json]
"""
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

import numpy as np  # noqa: E402

from run_all import bench_main, record, timed  # noqa: E402

KEYS = ("dilute_table_21", "dense_table_21x11", "gd99_inline_1e6", "dense_first_sonine_1e6", "dense_converged_1e6")


def run(quick=False, profile=True):
    import granular_transport as gt
    from granular_transport.enskog import gd99_first_sonine as gd
    from granular_transport.enskog.chi import carnahan_starling

    res = {}
    rep = 3 if quick else 9
    a21 = np.linspace(0.0, 1.0, 21)
    p11 = np.linspace(0.0, 0.5, 11)
    gt.transport(a21)
    gt.transport(a21[None, :], phi=p11[:, None])
    base = record("transport(21 alpha), converged default, warm", timed(lambda: gt.transport(a21), 5 * rep, warmup=2))
    res["dilute_table_21"] = base
    res["dense_table_21x11"] = record(
        "transport(21 alpha x 11 phi, phi=...), converged default, warm (all dense quantities + error bounds)",
        timed(lambda: gt.transport(a21[None, :], phi=p11[:, None]), 5 * rep, warmup=2),
        baseline=dict(base, label="dilute 21-alpha converged table"), ratio_target=3.0)
    n = 100 if quick else 1000
    alpha = np.linspace(0.0, 1.0, n)[None, :]
    phi = np.linspace(0.0, 0.5, n)[:, None]
    chi, dln = carnahan_starling(phi)
    dchi = chi * dln
    inline = record(f"inline numpy GD99 formulas (log convention), {n * n} (alpha, phi) points, chi given",
                    timed(lambda: gd.gd99(alpha, phi, chi, dchi, "log"), rep, warmup=1))
    res["gd99_inline_1e6"] = inline
    gt.transport(alpha, phi=phi, method="first-sonine", warn=False)
    res["dense_first_sonine_1e6"] = record(
        f'transport({n} alpha x {n} phi, phi=..., method="first-sonine"), all dense quantities + measured errors',
        timed(lambda: gt.transport(alpha, phi=phi, method="first-sonine", warn=False), rep, warmup=1),
        baseline=dict(inline, label="inline numpy GD99"), ratio_target=3.0)
    res["dense_converged_1e6"] = record(
        f"transport({n} alpha x {n} phi, phi=...), converged default, all dense quantities + error bounds",
        timed(lambda: gt.transport(alpha, phi=phi, warn=False), rep, warmup=1),
        baseline=dict(inline, label="inline numpy GD99"))
    return res, {}


def main(argv=None):
    out = bench_main("bench_dense.py", __doc__.splitlines()[0], run, argv)
    return 0 if out else 1


if __name__ == "__main__":
    sys.exit(main())
