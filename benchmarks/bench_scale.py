"""Benchmark of large tables: 10^6 first-Sonine values against inline numpy, and memory.

Measures (medians; see ``docs/performance.md``)

1. ``inline_numpy``: the BDKS first-Sonine formulas of docs/theory.md, "First Sonine approximation" (van Noije-Ernst a2,
   zeta* linear in a2, nu_eta*, nu_kappa*, eta*, kappa*, mu*) typed here, vectorised, 10^6 alpha;
2. ``transport_first_sonine``: ``transport(alpha, method="first-sonine", warn=False)``, same alpha,
   and ``table_first_sonine``: ``granular_transport.io.table(alpha, method="first-sonine")``, both
   against the inline formulas -- target within 3x; the profile says where the time goes;
3. ``high_order_1e5``: ``transport(alpha, order=12, hcs_order=8, method="sonine")`` for 10^5 alpha in a fresh
   process: time (first call, tables included, and a second call) and peak memory (tracemalloc
   peak of the second call; ru_maxrss of the process);
4. ``table_21``: a 21-point alpha table of all coefficients with default settings, cold (fresh
   process) and warm.

Usage::

    python benchmarks/bench_scale.py [--quick] [--json out.json] [--no-profile]
"""
import json
import os
import subprocess
import sys
import warnings

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

import numpy as np  # noqa: E402

from run_all import REPO, bench_main, fresh_process_times, profile_top, record, repo_env, summarise, timed  # noqa: E402

KEYS = ("inline_numpy", "transport_first_sonine", "table_first_sonine", "high_order_1e5", "table_21_cold",
        "table_21_warm")


def _n(n):
    """10^6 for 1000000, else the plain number."""
    e = len(str(n)) - 1
    return f"10^{e}" if n == 10 ** e and e >= 4 else str(n)


def bdks_inline(a, d=3):
    """First-Sonine eta*, kappa*, mu*, zeta*, a2 (docs/theory.md, "First Sonine approximation"), linear a2; vectorised numpy."""
    a2 = 16 * (1 - a) * (1 - 2 * a * a) / (9 + 24 * d - a * (41 - 8 * d) + 30 * a * a * (1 - a))
    zeta = (d + 2) / (4 * d) * (1 - a * a) * (1 + 3 * a2 / 16)
    nu_eta = 3 / (4 * d) * (1 - a + 2 * d / 3) * (1 + a) * (1 - a2 / 32)
    nu_kappa = (1 + a) / d * ((d - 1) / 2 + 3 * (d + 8) * (1 - a) / 16 + (4 + 5 * d - 3 * (4 - d) * a) * a2 / 512)
    eta = 1 / (nu_eta - zeta / 2)
    kappa = (d - 1) / d * (1 + 2 * a2) / (nu_kappa - 2 * zeta)
    # mu* = 2 zeta* [kappa* + (d-1) a2 / (d zeta*)] / (2 nu_kappa* - 3 zeta*), written without 0/0 at alpha = 1
    mu = (2 * zeta * kappa + 2 * (d - 1) / d * a2) / (2 * nu_kappa - 3 * zeta)
    return {"a2": a2, "zeta": zeta, "eta": eta, "kappa": kappa, "mu": mu}


MEMORY_CHILD = r"""
import json, resource, sys, time, tracemalloc, warnings
import numpy as np
from granular_transport import transport
n, order, hcs_order = {n}, {order}, {hcs_order}
a = np.linspace(0.5, 1.0, n)
rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
t0 = time.perf_counter(); transport(a, order=order, hcs_order=hcs_order, warn=False, method="sonine"); cold = time.perf_counter() - t0
rss1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
tracemalloc.start()
t0 = time.perf_counter(); transport(a, order=order, hcs_order=hcs_order, warn=False, method="sonine"); warm = time.perf_counter() - t0
cur, peak = tracemalloc.get_traced_memory()
tracemalloc.stop()
print(json.dumps(dict(cold_s=cold, warm_s=warm, tracemalloc_peak_bytes=peak, maxrss_after_import_kb=rss0,
                      maxrss_kb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, maxrss_after_cold_kb=rss1)))
"""


def memory_run(n, order, hcs_order):
    code = MEMORY_CHILD.format(n=n, order=order, hcs_order=hcs_order)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=repo_env(), cwd=REPO)
    if proc.returncode != 0:
        raise RuntimeError(proc.stderr)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def run(quick=False, profile=True):
    import granular_transport as gt
    n = 10_000 if quick else 1_000_000
    rep = 2 if quick else 3
    alpha = np.linspace(0.0, 1.0, n)
    res, prof = {}, {}

    # correctness of the inline formulas against the library (same numbers, else the comparison is moot)
    lib = gt.transport(alpha[:: max(1, n // 10000)], method="first-sonine", warn=False)
    ref = bdks_inline(alpha[:: max(1, n // 10000)])
    agree = max(float(np.max(np.abs(getattr(lib, q) - ref[q]) / np.maximum(1.0, np.abs(ref[q]))))
                for q in ("a2", "zeta", "eta", "kappa", "mu"))

    base = record(f"inline numpy BDKS formulas, {_n(n)} alpha", timed(lambda: bdks_inline(alpha), rep * 3, warmup=1),
                  dominant="about 60 elementwise numpy operations on 10^6 doubles (memory bound).",
                  max_rel_difference_from_library=agree, in_summary=True,
                  note=f"agrees with the library to {agree:.1e} (max relative difference)")
    res["inline_numpy"] = base
    ibase = dict(base, label="inline numpy")
    gt.transport(alpha[:10], method="first-sonine", warn=False)  # tables built, scipy imported
    t = timed(lambda: gt.transport(alpha, method="first-sonine", warn=False), rep)
    res["transport_first_sonine"] = record(
        f'transport({_n(n)} alpha, method="first-sonine", warn=False)', t, baseline=ibase, ratio_target=3.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t = timed(lambda: gt.table(alpha, method="first-sonine"), rep)
    res["table_first_sonine"] = record(f'table({_n(n)} alpha, method="first-sonine") (default columns)', t,
                                       baseline=ibase, ratio_target=3.0)
    # where the time goes
    want = ("eta", "kappa", "mu")
    tr = res["transport_first_sonine"]
    res["table_first_sonine"]["dominant"] = "the `transport` call above (the table adds column copies)."
    from granular_transport.symbolic import converged as series
    from granular_transport.symbolic import shipped as fastforms

    names = tuple(want) + ("zeta", "a2")
    deg_v = fastforms._matrix("first-sonine", 3, names).shape[0] - 1
    t_val = timed(lambda: fastforms.evaluate(alpha, "first-sonine", 3, names), rep)
    res["first_sonine_values_only"] = record(
        f"  part: fastforms.evaluate of the 5 closed forms (degree {deg_v}), {_n(n)} alpha", t_val, baseline=ibase,
        dominant="a Chebyshev Vandermonde per block of alpha and its matrix product with the "
                 "numerator/denominator coefficients.")
    t_ref = timed(lambda: series.evaluate(alpha, 3, names), rep)
    res["first_sonine_error_estimate"] = record(
        f"  part: the converged series the error is measured against (symbolic.converged.evaluate), {_n(n)} alpha",
        t_ref, baseline=ibase, dominant="the Chebyshev basis of the series and one matrix product per chunk.")
    rest = tr["median_s"] - t_val["median_s"] - t_ref["median_s"]
    tr["dominant"] = (f"`fastforms.evaluate`: the values ({t_val['median_s']:.3g} s, "
                      f"{t_val['median_s'] / base['median_s']:.2g}x the inline formulas), the converged series the "
                      f"error is measured against ({t_ref['median_s']:.3g} s); the remaining {max(rest, 0.0):.3g} s "
                      "is the error and convergence bookkeeping and output copies.")
    cum = ("evaluate", "measure", "converged", "shaped")
    if profile:
        key = f'transport({_n(n)} alpha, method="first-sonine")'
        prof[key] = profile_top(lambda: gt.transport(alpha, method="first-sonine", warn=False), n=8,
                                cumulative_of=cum)
        tr["profile"] = key

    # high-order path: memory and time, fresh process
    n_mem, order, hcs_order = (1000, 4, 3) if quick else (100_000, 12, 8)
    m = memory_run(n_mem, order, hcs_order)
    one = summarise([m["cold_s"]])
    gib = n_mem * 8 / 2**30
    vec = gib * (order + 2) * (order + 2) * (hcs_order + 1)  # V1, V2 of the (N+1, K) solve
    ten = gib * (order + 1) * (order + 2) * (hcs_order + 1)  # T1, T2
    res["high_order_1e5"] = record(
        f"transport({_n(n_mem)} alpha, order={order}, hcs_order={hcs_order}, method='sonine'), fresh process, first call", one,
        second_call_s=m["warm_s"], tracemalloc_peak_bytes=m["tracemalloc_peak_bytes"], maxrss_kb=m["maxrss_kb"],
        maxrss_after_import_kb=m["maxrss_after_import_kb"],
        memory=f"tracemalloc peak {m['tracemalloc_peak_bytes'] / 2**30:.2f} GiB (second call); process maxrss "
               f"{m['maxrss_kb'] / 2**20:.2f} GiB ({m['maxrss_after_import_kb'] / 2**10:.0f} MiB after import)",
        dominant=(f"memory: the collision tables evaluated at the alpha values. Unblocked, the (N+1, K) solve "
                  f"would hold V1, V2 (n, {order + 2}, {order + 2}, {hcs_order + 1}) and T1, T2 (n, {order + 1}, "
                  f"{order + 2}, {hcs_order + 1}) float64 plus a V1 + V2 temporary, "
                  f"{3 * vec + 2 * ten:.2f} GiB for this n; "
                  + ("the measured peak is far below that, so the library evaluates them per block of alpha "
                     "values (peak = one block's tables and the result arrays)."
                     if m["tracemalloc_peak_bytes"] < 0.5 * (3 * vec + 2 * ten) * 2**30 else
                     "the measured peak matches it: the tables are evaluated for all alpha at once.")
                  + " Time: table evaluation and the einsum contractions over those arrays."),
        in_summary=True)
    res["high_order_1e5_second"] = record(
        f"  same call again (tables cached, under tracemalloc)", summarise([m["warm_s"]]), in_summary=True)

    # 21-point table, default settings
    code = ("import time, warnings, numpy as np\n"
            "import granular_transport as gt\n"
            "warnings.simplefilter('ignore')\n"
            "t0 = time.perf_counter(); gt.table(np.linspace(0, 1, 21))\n"
            "print('__T__', time.perf_counter() - t0)\n")
    inner, outer, _ = fresh_process_times(code, 1 if quick else 3)
    res["table_21_cold"] = record("table(21 alpha), default settings (sonine N=8, K=6), fresh process", inner,
                                  process_wall=outer, in_summary=True,
                                  dominant="building the collision tables for N + 1 = 9 and K + 1 = 7 "
                                           "(vector and tensor families, both slots) and the HCS tables.")
    a21 = np.linspace(0, 1, 21)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        gt.table(a21)
        t = timed(lambda: gt.table(a21), 3 if quick else 20)
    res["table_21_warm"] = record("table(21 alpha), default settings, warm", t, in_summary=True,
                                  dominant="Python overhead of the four Galerkin solve sets and three HCS "
                                           "orders (small arrays: per-call costs of einsum and solve).")
    return res, prof


def main(argv=None):
    bench_main("bench_scale.py", __doc__.splitlines()[0], run, argv)
    return 0


if __name__ == "__main__":
    sys.exit(main())
