"""Benchmark of the transport solver against the linear-algebra floor.

Measures (medians; see ``docs/performance.md``)

1. ``transport_maxwellian``, ``transport_hcs``: ``transport(alpha, order=8, hcs_order=4,
   weight=w, method="sonine")`` for 1000 alpha values, warm, against the floor: ``numpy.linalg.solve`` of exactly
   the Galerkin systems one call solves -- (N, K), (N+1, K), (N-1, K), (N, K+1), each a vector
   N x N system twice and a tensor N x N system once, batch 1000 -- stacked into one call per
   matrix size (``floor_stacked``); the 12 separate calls are ``floor_separate``.  Target: within 20x.
2. ``galerkin_maxwellian``, ``galerkin_hcs``: one ``sonine_galerkin`` call (N = 8, K = 4, its HCS
   solve included) against its own floor (3000 solves of 8 x 8).
3. ``transport_cold_maxwellian``, ``transport_cold_hcs``: the first call in a fresh process.

Usage::

    python benchmarks/bench_transport.py [--quick] [--json out.json] [--no-profile]
"""
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

import numpy as np  # noqa: E402

from run_all import bench_main, fresh_process_times, profile_top, record, timed  # noqa: E402

KEYS = ("floor_stacked", "floor_separate", "transport_maxwellian", "transport_hcs", "galerkin_floor",
        "galerkin_maxwellian", "galerkin_hcs", "transport_cold_maxwellian", "transport_cold_hcs")
WANT = ("eta", "kappa", "mu")


def floor_systems(N, n_alpha, rng):
    """The (matrix, rhs) pairs of one transport call: 3 systems (2 vector, 1 tensor) per solve set."""
    sizes = []
    for n in (N, N + 1, N - 1, N):  # (N, K), (N+1, K), (N-1, K), (N, K+1)
        if n >= 1:
            sizes += [n, n, n]
    systems = []
    for n in sizes:
        A = rng.standard_normal((n_alpha, n, n)) + n * np.eye(n)
        b = rng.standard_normal((n_alpha, n, 1))
        systems.append((A, b))
    return systems


def stacked(systems):
    by = {}
    for A, b in systems:
        by.setdefault(A.shape[-1], []).append((A, b))
    return [(np.concatenate([a for a, _ in v]), np.concatenate([b for _, b in v])) for v in by.values()]


def solve_all(systems):
    for A, b in systems:
        np.linalg.solve(A, b)


def run(quick=False, profile=True):
    from granular_transport.api import transport
    from granular_transport.ce.sonine import sonine_galerkin

    N, K = 8, 4
    n_alpha = 1000
    rep = 3 if quick else 30
    rep_cold = 1 if quick else 3
    rng = np.random.default_rng(0)
    alpha = np.linspace(0.0, 1.0, n_alpha)
    res, prof = {}, {}

    systems = floor_systems(N, n_alpha, rng)
    big = stacked(systems)
    sizes = ", ".join(f"{A.shape[0]}x{A.shape[1]}^2" for A, _ in big)
    floor = record(f"floor: linalg.solve, one call per size ({sizes})", timed(lambda: solve_all(big), rep * 3, warmup=3))
    floor["label_short"] = "floor"
    res["floor_stacked"] = floor
    res["floor_separate"] = record(f"floor: the same {len(systems)} solves as separate calls of {n_alpha}",
                                   timed(lambda: solve_all(systems), rep * 3, warmup=3))
    base = dict(floor, label="stacked floor")
    doms = {
        "maxwellian": "the einsum contractions that assemble the Galerkin matrices and right-hand sides "
                      "(`transport_galerkin`), the batched solves (the floor itself plus the HCS Newton solves at "
                      "K - 1, K, K + 1) and the evaluation of the collision tables at the 1000 alpha values "
                      "(`AlphaPoly.__call__`); the profile gives the split.",
        "hcs": "as for the Maxwellian weight, with larger tables (r up to N + K) and the einsums of the "
               "re-expansion of the HCS-weighted trial functions (`trial_expansion`).",
    }
    for w in ("maxwellian", "hcs"):
        transport(alpha, order=N, hcs_order=K, weight=w, warn=False, method="sonine")
        t = timed(lambda: transport(alpha, order=N, hcs_order=K, weight=w, warn=False, method="sonine"), rep, warmup=1)
        res[f"transport_{w}"] = record(f"transport({n_alpha} alpha, N={N}, K={K}, weight={w}, method='sonine'), warm", t,
                                       baseline=base, ratio_target=20.0, dominant=doms[w])
        if profile:
            prof[f"transport(N={N}, K={K}, weight={w}, method='sonine'), warm"] = profile_top(
                lambda: transport(alpha, order=N, hcs_order=K, weight=w, warn=False, method="sonine"))
            res[f"transport_{w}"]["profile"] = f"transport(N={N}, K={K}, weight={w}, method='sonine'), warm"

    own = stacked(floor_systems(N, n_alpha, rng)[:3])
    gfloor = record(f"floor: linalg.solve of 3x{n_alpha} {N}x{N} systems", timed(lambda: solve_all(own), rep * 3,
                                                                                   warmup=3))
    res["galerkin_floor"] = gfloor
    gbase = dict(gfloor, label="own floor")
    for w in ("maxwellian", "hcs"):
        sonine_galerkin(alpha, 3, N, K, w, True, WANT)
        t = timed(lambda: sonine_galerkin(alpha, 3, N, K, w, True, WANT), rep, warmup=1)
        res[f"galerkin_{w}"] = record(f"sonine_galerkin({n_alpha} alpha, N={N}, K={K}, weight={w}), one call", t,
                                      baseline=gbase, ratio_target=20.0,
                                      dominant="its own HCS solve at K = 4 (12 Newton steps: a single call does "
                                               "not share the HCS state and tables the way the four solve sets "
                                               "of `transport` do), the table evaluation (`AlphaPoly.__call__`) "
                                               "and the einsums; the floor counts only its 3 solves, hence a "
                                               "larger ratio than for the full call.")
        if profile and w == "maxwellian":
            key = f"sonine_galerkin(N={N}, K={K}, weight={w})"
            prof[key] = profile_top(lambda: sonine_galerkin(alpha, 3, N, K, w, True, WANT))
            res[f"galerkin_{w}"]["profile"] = key

    for w in ("maxwellian", "hcs"):
        code = ("import time, numpy as np\n"
                "from granular_transport import transport\n"
                f"a = np.linspace(0.0, 1.0, {n_alpha})\n"
                f"t0 = time.perf_counter(); transport(a, order={N}, hcs_order={K}, weight='{w}', warn=False, method='sonine')\n"
                "print('__T__', time.perf_counter() - t0)\n")
        inner, outer, _ = fresh_process_times(code, rep_cold)
        res[f"transport_cold_{w}"] = record(
            f"transport({n_alpha} alpha, N={N}, K={K}, weight={w}, method='sonine'), cold (fresh process, first call)", inner,
            process_wall=outer,
            dominant=("building the collision tables (`collision_moments` for the vector and tensor families, "
                      "both slots, and the scalar HCS tables of orders 3-5), plus the scipy.special import."
                      if w == "maxwellian" else "as for the Maxwellian weight, with the larger tables (r up to "
                      "N + 1 + K + 1)."))
    return res, prof


def main(argv=None):
    bench_main("bench_transport.py", __doc__.splitlines()[0], run, argv)
    return 0


if __name__ == "__main__":
    sys.exit(main())
