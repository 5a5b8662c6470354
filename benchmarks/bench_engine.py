"""Benchmark of the collision-moment engine and the HCS solver.

Measures (medians; see ``docs/performance.md``)

1. ``exact_K4_d3``, ``exact_K4_d2``: the exact sympy moments R[p, j, k] of the scalar family,
   slot 1 (the HCS tables), p, j, k <= 4, j, k != 1 -- target < 1 min for both dimensions;
2. ``float_K10_fresh``, ``float_K10_cleared``, ``float_K10_cached``: the float table
   ``collision_moments("scalar", 1, 10, 10, 10, 3)`` in a fresh process, after ``cache_clear()``,
   and from the cache -- target < 5 s cold;
3. ``hcs_K6``: ``hcs(alpha, order=6, method="sonine")`` for 1000 alpha values, nonlinear, warm (orders 5, 6, 7:
   the error estimate) -- target < 50 ms; ``hcs_solve_K6``: the single-order ``solve``.

Usage::

    python benchmarks/bench_engine.py [--quick] [--json out.json] [--no-profile]
"""
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

import numpy as np  # noqa: E402

from run_all import bench_main, fresh_process_times, profile_top, record, timed  # noqa: E402

KEYS = ("exact_K4_d3", "exact_K4_d2", "exact_K4_total", "float_K10_fresh", "float_K10_cleared",
        "float_K10_cached", "hcs_K6", "hcs_solve_K6")


def exact_moments(K, dim):
    from granular_transport.collision.moments import collision_moment_exact

    n = 0
    for p in range(K + 1):
        for j in range(K + 1):
            for k in range(K + 1):
                if j != 1 and k != 1:
                    collision_moment_exact("scalar", 1, p, j, k, dim)
                    n += 1
    return n


def clear_exact():
    from granular_transport.collision import moments as collision

    collision._collision_moment_exact.cache_clear()


def clear_float():
    from granular_transport.collision import moments as collision

    collision.collision_moments.cache_clear()
    collision._rules.cache_clear()


def run(quick=False, profile=True):
    import sympy  # noqa: F401  (imported once, outside the timings: its import is not engine work)

    from granular_transport.collision.moments import collision_moments
    from granular_transport.api import hcs
    from granular_transport.cooling_state.sonine import solve

    K_exact = 2 if quick else 4
    K_float = 6 if quick else 10
    rep_exact = 1 if quick else 3
    rep_fresh = 2 if quick else 5
    rep_hcs = 5 if quick else 30
    n_alpha = 1000
    res, prof = {}, {}

    # 1. exact moments
    n_mom = {}
    tot = []
    for dim in (3, 2):
        t = timed(lambda: n_mom.__setitem__(dim, exact_moments(K_exact, dim)), rep_exact, setup=clear_exact)
        tot.append(t)
        res[f"exact_K4_d{dim}"] = record(
            f"exact moments K={K_exact}, d={dim} ({n_mom[dim]} R[p,j,k])", t, moments=n_mom[dim], K=K_exact,
            dominant=("as for d = 3." if dim == 2 else
                      "expanding the integrand in sympy's sparse polynomial ring over QQ (products of Sonine "
                      "polynomials in G, g, u1, u2, w, beta: `PolyElement.__mul__`, whose time is mostly the "
                      "rational coefficient arithmetic of `PythonMPQ`) and the per-monomial Fraction moments of "
                      "`_exact_expectation`; the cost grows with the number of monomials, i.e. steeply with "
                      "p + j + k (the K = 4 corner moments dominate)."))
    both = {"median_s": tot[0]["median_s"] + tot[1]["median_s"], "min_s": tot[0]["min_s"] + tot[1]["min_s"],
            "max_s": tot[0]["max_s"] + tot[1]["max_s"], "runs": tot[0]["runs"]}
    res["exact_K4_total"] = record(f"exact moments K={K_exact}, d=3 and d=2 together", both, target_s=60.0)
    if profile:
        clear_exact()
        prof[f"exact moments K={K_exact}, d=3"] = profile_top(lambda: exact_moments(K_exact, 3))
        res["exact_K4_d3"]["profile"] = f"exact moments K={K_exact}, d=3"

    # 2. float moments K = 10
    code = ("import time\n"
            "from granular_transport.collision.moments import collision_moments\n"
            f"t0 = time.perf_counter(); collision_moments('scalar', 1, {K_float}, {K_float}, {K_float}, 3)\n"
            "print('__T__', time.perf_counter() - t0)\n")
    inner, outer, _ = fresh_process_times(code, rep_fresh)
    res["float_K10_fresh"] = record(
        f"float moments K={K_float}, d=3, fresh process (first call)", inner, target_s=5.0,
        process_wall=outer,
        dominant="the first call also imports scipy.special (Gauss rules, `roots_genlaguerre`); the rest is the "
                 "one GEMM per alpha chunk of `collision_moments` and evaluating Sonine polynomials on the "
                 "quadrature grid.")
    t = timed(lambda: collision_moments("scalar", 1, K_float, K_float, K_float, 3), rep_fresh, setup=clear_float,
              warmup=1)
    res["float_K10_cleared"] = record(
        f"float moments K={K_float}, d=3, in-process after cache_clear()", t, target_s=5.0,
        dominant="the matrix product (Sonine values of psi_p at every beta node x particle-2 marginals) "
                 "inside `gain`, and `sonine_values` on the (G, v, u1) grid.")
    t2 = timed(lambda: collision_moments("scalar", 1, K_float, K_float, K_float, 2), rep_fresh, setup=clear_float)
    res["float_K10_cleared_d2"] = record(f"float moments K={K_float}, d=2, in-process after cache_clear()", t2,
                                         target_s=5.0)
    collision_moments("scalar", 1, K_float, K_float, K_float, 3)
    t = timed(lambda: collision_moments("scalar", 1, K_float, K_float, K_float, 3), 1000)
    res["float_K10_cached"] = record(f"float moments K={K_float}, d=3, cached (lru_cache hit)", t,
                                     dominant="a dictionary look-up.")
    if profile:
        clear_float()
        prof[f"float moments K={K_float}, d=3 (cache cleared)"] = profile_top(
            lambda: collision_moments("scalar", 1, K_float, K_float, K_float, 3))
        res["float_K10_cleared"]["profile"] = f"float moments K={K_float}, d=3 (cache cleared)"

    # 3. HCS, K = 6 nonlinear, 1000 alpha values, warm
    alpha = np.linspace(0.0, 1.0, n_alpha)
    hcs(alpha, dim=3, order=6, warn=False, method="sonine")  # build and cache the tables of orders 5, 6, 7
    t = timed(lambda: hcs(alpha, dim=3, order=6, warn=False, method="sonine"), rep_hcs, warmup=2)
    res["hcs_K6"] = record(
        f"hcs({n_alpha} alpha, K=6, nonlinear), warm (solves K=5, 6, 7)", t, target_s=0.05,
        dominant="the Newton iterations (`newton_step`): 12 steps at K = 6 (six along the homotopy, six at "
                 "lambda = 1) and 5 + 5 plain Newton steps at K = 5 and 7, each a few batched matmuls and einsums "
                 "and a batched `linalg.solve` of 1000 small (K-1) x (K-1) systems, where numpy's per-matrix "
                 "overhead outweighs the arithmetic; the table evaluation (`AlphaPoly.__call__`) is the rest. "
                 "The full call solves three orders, hence about twice the single-order time below.")
    t = timed(lambda: solve(alpha, 6, 3, True), rep_hcs, warmup=2)
    res["hcs_solve_K6"] = record(f"solve({n_alpha} alpha, K=6, nonlinear), warm (single order)", t, target_s=0.05,
                                 dominant="one table evaluation and 12 Newton steps (same kernels as above).")
    if profile:
        prof[f"hcs({n_alpha} alpha, K=6), warm"] = profile_top(lambda: hcs(alpha, dim=3, order=6, warn=False, method="sonine"))
        res["hcs_K6"]["profile"] = f"hcs({n_alpha} alpha, K=6), warm"
    return res, prof


def main(argv=None):
    bench_main("bench_engine.py", __doc__.splitlines()[0], run, argv)
    return 0


if __name__ == "__main__":
    sys.exit(main())
