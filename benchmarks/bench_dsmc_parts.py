"""Where the time of a compiled DSMC run goes: each part of the numba kernels timed on its own.

The rates of whole runs are in ``bench_dsmc.py`` (and ``compare_dsmc_kernels.py`` compares two
checkouts); this script times the parts those rates are made of, each inside a compiled loop (no
Python call per repetition), on one thread, with random input of the sizes the runs use:

- the bare collision chain (``kernels._hcs_chunk``: candidates, collisions, bounds), ns per collision
  and candidates per collision, d = 3, alpha = 0.5 and 0.1, N = 1000, 10^4, 5·10^4;
- the measurements of one HCS sample (``_refresh``, the momentum zeroed at every fourth as in the
  run, the speed histogram, the pair |g|^3 estimator) and those passes one by one, ns per particle
  (the bare chain is timed with its refreshes subtracted); one sample every N/4 collisions at the
  default ``sample_every = 0.5``, so x ns per particle per sample cost 4x ns per collision;
- the Green-Kubo refresh every 1/nu0 (energy and |v|^2, the speed bounds, the one-particle moments,
  the centring), ns per particle; about 0.62 N collisions per refresh at N = 1000;
- the Green-Kubo fold of the logged velocities (K = 2, 3; d = 3, 2), ns per velocity, four per collision;
- the lag products of one sample at the lag ranges of the validation's d = 3, alpha = 0.1 run
  (103 tensor and 304 vector lags, K = 3), microseconds per sample, one sample every about 124
  collisions at N = 1000, dt = 0.2.

Usage::

    python benchmarks/bench_dsmc_parts.py [--repeat 7] [--json out.json]
    python benchmarks/bench_dsmc_parts.py --quick --json out.json     # smoke run (tests): small sizes, short loops

Every figure is the median of ``--repeat`` timings; the machine may be shared, so the minimum is
printed too.  Needs numba (the ``fast`` extra).
"""
import argparse
import json
import math
import os
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from numba import njit  # noqa: E402

from granular_transport.dsmc import gk_kernels, kernels  # noqa: E402


#: The HCS run's schedule: the momentum is zeroed at every ``EVERY``-th refresh.
EVERY = kernels._CENTER_EVERY


@njit
def _chain(v, st, alpha, n_coll, m12, energy, acc, dirs, dpos, c2, reps):
    for r in range(reps):
        kernels._hcs_chunk(v, st, alpha, n_coll, m12, energy, acc, dirs, dpos)
        kernels._refresh(v, c2, m12, energy, r % EVERY == 0)


@njit
def _hcs_sample(v, c2, m12, energy, hist, idx, counts, zero_every, reps):
    s = 0.0
    for r in range(reps):
        a, b = kernels._refresh(v, c2, m12, energy, zero_every > 0 and r % zero_every == 0)
        x0 = 4.0 * energy[0] / (v.shape[0] * v.shape[1])
        kernels._speed_histogram(c2, x0, 0.05, hist, idx, counts)
        s += kernels._pair_g3(v, x0) + a
    return s


@njit
def _refresh_only(v, c2, m12, energy, zero_every, reps):
    """``reps`` refreshes, the momentum zeroed at every ``zero_every``-th (never if 0)."""
    s = 0.0
    for r in range(reps):
        a, b = kernels._refresh(v, c2, m12, energy, zero_every > 0 and r % zero_every == 0)
        s += a
    return s


@njit
def _histogram_only(v, c2, hist, idx, counts, reps):
    for r in range(reps):
        kernels.squares(v, c2)
        kernels._speed_histogram(c2, 1.0, 0.05, hist, idx, counts)


@njit
def _squares_only(v, c2, reps):
    s = 0.0
    for r in range(reps):
        s += kernels.squares(v, c2)
    return s


@njit
def _g3_only(v, reps):
    s = 0.0
    for r in range(reps):
        s += kernels._pair_g3(v, 1.0)
    return s


@njit
def _top2_only(c2, reps):
    s = 0.0
    for r in range(reps):
        q1, q2 = kernels.top2(c2)
        s += q2
    return s


@njit
def _moments_only(c2, out, reps):
    for r in range(reps):
        gk_kernels._moments(c2, 1.0, out)


@njit
def _center_only(v, reps):
    for r in range(reps):
        kernels.center(v)


@njit
def _fold_only(tot, K, d, log, nb, reps):
    for r in range(reps):
        gk_kernels._fold(tot, K, d, log[0], log[1], log[2], nb, 1.0)


@njit
def _lags_only(ct, cv, ring_t, ring_v, a_t, a_v, bt, bv, reps):
    Lt = ct.shape[1]
    Lv = cv.shape[1]
    for r in range(reps):
        gk_kernels._lag_products(ct, ring_t, a_t, bt, Lt - 1 - r % Lt, Lt)
        gk_kernels._lag_products(cv, ring_v, a_v, bv, Lv - 1 - r % Lv, Lv)


def _median_time(fn, repeat):
    fn()                                   # compile (first call) / warm the caches
    ts = []
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        ts.append(time.process_time() - t0)
    return statistics.median(ts), min(ts)


def _gas(n, d, seed=1):
    v = np.random.default_rng(seed).standard_normal((n, d)) / math.sqrt(2.0)
    return v


def chain_rates(repeat, sizes, scale):
    rows = []
    for n in sizes:
        for alpha in (0.5, 0.1):
            v = _gas(n, 3)
            st = kernels.replica_streams(5, 1)[0].copy()
            c2 = np.empty(n)
            m12 = np.zeros(2)
            energy = np.zeros(1)
            acc = np.zeros(2)
            dirs = np.empty((3, kernels.NDIR))
            dpos = np.full(1, kernels.NDIR)
            m12[0], m12[1] = kernels.renormalise(v, c2)
            energy[0] = 0.75 * n
            chunk = max(1, n // 4)
            reps = max(1, int(400000 * scale) // chunk)
            _chain(v, st, alpha, chunk, m12, energy, acc, dirs, dpos, c2, 4 * reps)   # relax towards the HCS
            # the chain with one refresh (no histogram, no pair estimator) per N/4 collisions
            med, best = _median_time(lambda: _chain(v, st, alpha, chunk, m12, energy, acc, dirs, dpos, c2, reps),
                                     repeat)
            a0 = acc[0]
            _chain(v, st, alpha, chunk, m12, energy, acc, dirs, dpos, c2, reps)
            cand = (acc[0] - a0) / (chunk * reps)
            refresh, _ = _median_time(lambda: _refresh_only(v, c2, m12, energy, EVERY, reps), repeat)
            per = 1e9 / (chunk * reps)
            rows.append(dict(part="chain", dim=3, alpha=alpha, particles=n, ns_per_collision=(med - refresh) * per,
                             best=(best - refresh) * per, candidates_per_collision=cand))
    return rows


def pass_costs(repeat, sizes, scale):
    rows = []
    for n in sizes:
        v = _gas(n, 3)
        c2 = np.empty(n)
        m12 = np.zeros(2)
        energy = np.zeros(1)
        hist = np.zeros(120)
        idx = np.empty(n, np.int32)
        counts = np.empty((4, hist.shape[0] + 1), np.int64)
        reps = max(1, int(20_000_000 * scale) // n)
        per = 1e9 / (n * reps)
        for name, fn in (("HCS sample (refresh, histogram, |g|^3)",
                          lambda: _hcs_sample(v, c2, m12, energy, hist, idx, counts, EVERY, reps)),
                         ("HCS refresh", lambda: _refresh_only(v, c2, m12, energy, 0, reps)),
                         ("HCS refresh with momentum zeroing", lambda: _refresh_only(v, c2, m12, energy, 1, reps)),
                         ("|v|^2 and energy (squares)", lambda: _squares_only(v, c2, reps)),
                         ("speed histogram (with squares)", lambda: _histogram_only(v, c2, hist, idx, counts, reps)),
                         ("pair |g|^3", lambda: _g3_only(v, reps)),
                         ("speed bounds (top2)", lambda: _top2_only(c2, reps)),
                         ("one-particle moments, 2K+1 = 7", lambda: _moments_only(c2, np.zeros(7), reps)),
                         ("centring", lambda: _center_only(v, reps))):
            med, best = _median_time(fn, repeat)
            rows.append(dict(part=name, dim=3, particles=n, ns_per_particle=med * per, best=best * per))
    return rows


def fold_costs(repeat, scale):
    rows = []
    nb = 248                              # 124 collisions between two samples at N = 1000, dt = 0.2
    for d in (3, 2):
        for K in (2, 3):
            log = np.random.default_rng(2).standard_normal((3, 1024)) * 0.7
            if d == 2:
                log[2] = 0.0
            tot = np.zeros(K * (6 if d == 3 else 3) + K * d)
            reps = max(1, int(20000 * scale))
            med, best = _median_time(lambda: _fold_only(tot, K, d, log, nb, reps), repeat)
            per = 1e9 / (nb * reps)
            rows.append(dict(part="fold", dim=d, basis=K, ns_per_velocity=med * per, best=best * per))
    return rows


def lag_costs(repeat, scale):
    K, Lt, Lv = 3, 103, 304
    rng = np.random.default_rng(3)
    ring_t, ring_v = rng.standard_normal((6 * K, 2 * Lt)), rng.standard_normal((3 * K, 2 * Lv))
    ct, cv = np.zeros((K, Lt)), np.zeros((K, Lv))
    a_t, a_v = rng.standard_normal(6 * K), rng.standard_normal(3 * K)
    reps = max(1, int(5000 * scale))
    med, best = _median_time(lambda: _lags_only(ct, cv, ring_t, ring_v, a_t, a_v, 6, 3, reps), repeat)
    return [dict(part="lag products", dim=3, basis=K, tensor_lags=Lt, vector_lags=Lv,
                 us_per_sample=med * 1e6 / reps, best=best * 1e6 / reps)]


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeat", type=int, default=7)
    p.add_argument("--json", default=None)
    p.add_argument("--quick", action="store_true", help="N = 1000 and 10^4 only, loops 1/50 as long (smoke test)")
    args = p.parse_args(argv)
    kernels.set_workers(1)
    sizes, scale = ((1000, 10000), 0.02) if args.quick else ((1000, 10000, 50000), 1.0)
    out = {"quick": args.quick, "chain": chain_rates(args.repeat, sizes, scale),
           "passes": pass_costs(args.repeat, sizes, scale),
           "fold": fold_costs(args.repeat, scale), "lag_products": lag_costs(args.repeat, scale)}
    for r in out["chain"]:
        print(f"chain d=3 alpha={r['alpha']} N={r['particles']:6d}: {r['ns_per_collision']:.1f} ns per collision "
              f"(best {r['best']:.1f}), {r['candidates_per_collision']:.2f} candidates per collision")
    for r in out["passes"]:
        print(f"{r['part']:40s} N={r['particles']:6d}: {r['ns_per_particle']:.2f} ns per particle (best {r['best']:.2f})")
    for r in out["fold"]:
        print(f"fold d={r['dim']} K={r['basis']}: {r['ns_per_velocity']:.2f} ns per logged velocity (best {r['best']:.2f})")
    for r in out["lag_products"]:
        print(f"lag products d=3 K=3 ({r['tensor_lags']} + {r['vector_lags']} lags): {r['us_per_sample']:.2f} us per "
              f"sample (best {r['best']:.2f})")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
