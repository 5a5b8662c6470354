"""Benchmark of granular_transport.dsmc on this machine.

Measures

1. collisions per second of :func:`granular_transport.dsmc.hcs` for a few sizes and both
   dimensions, with both backends on the same run (same arguments and seeds): ``numpy``
   (target >= 1e6/s) and, when numba is installed, ``numba`` on one thread (target >= 1e7/s)
   and on all cores. Medians of ``--repeat`` runs, burn-in included in the count; the rate per
   CPU second (``time.process_time``) is given too, since it is less sensitive to other jobs on
   the machine. The numba compilation is done (and cached) before timing.  The repeats run round
   robin over the sizes (and in 3. over the points), so that a slow spell of the shared machine
   costs every configuration a repeat or two rather than all the repeats of one;
2. the wall time to obtain a2 at alpha = 0.5 (d = 3) with a standard error of 0.001 or less
   (target: under a minute), counting a short pilot run that sizes the main run;
3. collisions per CPU second of :func:`granular_transport.dsmc.transport` (the Green-Kubo runs, numba,
   one thread) at the settings of the validation grid (N = 1000, basis K = 3, dt = 0.2) for
   alpha = 1, 0.5, 0.1 and d = 3, 2 (target >= 1e7 on one core), and the same with the default
   settings (N = 2000, K = 2);
4. the machine itself: ns per step of a fixed compiled reference loop (:func:`reference_step_ns`,
   defined here and never changed, so that a slower machine can be told from slower code), at the
   start and at the end of the run;
5. with ``--green-kubo``: Green-Kubo points (``dsmc.transport`` against ``transport`` with methods
   radial, first-sonine, modified-sonine), one JSON line per point; the validation of
   docs/validation.md ("Transport coefficients by Green-Kubo DSMC") is run and rendered by
   scripts/make_validation_transport.py with the same row format.

Usage::

    python benchmarks/bench_dsmc.py [--repeat 7] [--json out.json]
    python benchmarks/bench_dsmc.py --green-kubo [--gk-collisions 60000] [--gk-points 3:1.0,3:0.5] [--json out.jsonl]
    python benchmarks/bench_dsmc.py --gk-markdown out.jsonl      # the table of that file
"""
import argparse
import functools
import json
import math
import os
import platform
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import numpy as np  # noqa: E402

from granular_transport import dsmc  # noqa: E402

SIZES = ((3, 10000, 8), (3, 50000, 8), (2, 10000, 8), (3, 2000, 8))


def _rate(backend, workers, dim, particles, replicas, seed, collisions=10):
    c0 = time.process_time()
    r = dsmc.hcs(0.5, dim=dim, particles=particles, collisions=collisions, burn_in=2, seed=seed,
                 replicas=replicas, backend=backend, workers=workers)
    cpu = time.process_time() - c0
    n = r.metadata["total_collisions"] + r.metadata["burn_in_collisions"]
    return r.metadata["collisions_per_second"], n / cpu


def collisions_per_second(repeat):
    """Rows {backend, workers, dim, particles, replicas, collisions_per_second (median), ...}."""
    configs = [("numpy", None)]
    if dsmc.numba_available():
        dsmc.hcs(0.5, particles=200, collisions=1, replicas=2, seed=0, backend="numba")  # compile / load cache
        configs += [("numba", 1), ("numba", None)]
    rows = []
    for backend, workers in configs:
        # the numba loop is ~10x faster: give it 10x the collisions so timings are not too short
        coll = 10 if backend == "numpy" else 100
        # round robin over the sizes, so that a slow spell of the shared machine (seconds to tens of
        # seconds) costs each size one or two of its repeats instead of all of one size's
        runs_of = {size: [] for size in SIZES}
        for k in range(repeat):
            for size in SIZES:
                dim, particles, replicas = size
                runs_of[size].append(_rate(backend, workers, dim, particles, replicas, seed=k, collisions=coll))
        for dim, particles, replicas in SIZES:
            runs = runs_of[(dim, particles, replicas)]
            wall = float(np.median([x[0] for x in runs]))
            cpu = float(np.median([x[1] for x in runs]))
            threads = 1 if backend == "numpy" else (workers or os.cpu_count())   # the numpy rounds use one thread
            rows.append(dict(backend=backend, workers=threads, dim=dim, particles=particles,
                             replicas=replicas, collisions_per_second=wall, collisions_per_cpu_second=cpu,
                             best_per_cpu_second=float(max(x[1] for x in runs)), repeats=repeat))
            print(f"{backend:5s} threads={threads} d={dim} N={particles:6d} R={replicas}: "
                  f"{wall:.3g} collisions/s (median wall), {cpu:.3g} per CPU second", flush=True)
    return rows


#: Length of the reference loop's array: 150000 doubles, 1.2 MB, the size of the velocities at N = 5·10^4 (d = 3).
REFERENCE_SIZE = 150_000


@functools.lru_cache(maxsize=None)
def _reference_loop():
    """The compiled loop of :func:`reference_step_ns` (compiled once per process)."""
    from numba import njit, uint64

    @njit(cache=False)
    def loop(x, steps):
        r = uint64(0x9E3779B97F4A7C15)
        n = uint64(x.shape[0])
        s = 0.0
        for _ in range(steps):
            r ^= r << uint64(13)
            r ^= r >> uint64(7)
            r ^= r << uint64(17)
            y = x[((r >> uint64(32)) * n) >> uint64(32)]
            if y > 0.8:
                s += math.sqrt(y)
        return s

    return loop


def reference_step_ns(repeat=5, steps=20_000_000):
    """Median ns per step of a fixed compiled loop: the speed of the machine, not of the package.

    Each step draws an index from a xorshift generator, reads that entry of a fixed random array of
    :data:`REFERENCE_SIZE` doubles (1.2 MB, more than one core's L2 cache here, like the velocities
    at N = 5·10^4) and adds its square root when it exceeds 0.8 (a branch taken one time in five,
    like the acceptance of a candidate pair): the kind of work the collision chain does.  The loop
    is defined in this script and is the same in every revision, so its figure moves only with the
    machine (clock, other jobs, cache sharing); a DSMC rate that moves with it is the machine, one
    that moves against it is the code.
    """
    loop = _reference_loop()
    x = np.random.default_rng(20261225).random(REFERENCE_SIZE)
    loop(x, 1000)     # compile (first call only) and warm the cache
    times = []
    for _ in range(repeat):
        t0 = time.process_time()
        loop(x, steps)
        times.append((time.process_time() - t0) / steps * 1e9)
    return float(np.median(times))


GK_RATE_POINTS = ((3, 1.0), (3, 0.5), (3, 0.1), (2, 1.0), (2, 0.5), (2, 0.1))


def green_kubo_rates(repeat, collisions=3000):
    """Rows {dim, alpha, particles, basis, collisions_per_cpu_second (median), best, ...} of dsmc.transport.

    One thread, two replicas, CPU time of the collision loop (``metadata["cpu_time"]``: the analysis
    of the correlations is not counted); burn-in counted.
    """
    import warnings
    dsmc.transport(0.5, 3, particles=200, collisions=50, replicas=2, seed=0, workers=1)   # compile / load cache
    rows = []
    validation = dict(particles=1000, basis=3, label="validation settings")
    defaults = dict(particles=2000, basis=2, label="defaults")
    points = [(validation, d, alpha) for d, alpha in GK_RATE_POINTS] + [(defaults, 3, 0.5), (defaults, 2, 0.5)]
    rates_of = {k: [] for k in range(len(points))}
    for k in range(repeat):          # round robin over the points (see collisions_per_second)
        for q, (cfg, d, alpha) in enumerate(points):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                r = dsmc.transport(alpha, d, particles=cfg["particles"], collisions=collisions, replicas=2,
                                   seed=k, basis=cfg["basis"], dt=0.2, workers=1)
            rates_of[q].append(r.metadata["collisions_per_cpu_second"])
    for q, (cfg, d, alpha) in enumerate(points):
        rates = rates_of[q]
        row = dict(dim=d, alpha=alpha, particles=cfg["particles"], basis=cfg["basis"], dt=0.2,
                   settings=cfg["label"], collisions_per_cpu_second=float(np.median(rates)),
                   best=float(max(rates)), repeats=repeat)
        rows.append(row)
        print(f"green-kubo d={d} alpha={alpha} N={cfg['particles']} K={cfg['basis']}: "
              f"{row['collisions_per_cpu_second']:.3g} collisions per CPU second (median), best {row['best']:.3g}",
              flush=True)
    return rows


def green_kubo_table(collisions, particles, replicas, basis, dt, seed, points, path=None, workers=None,
                     save_dir=None):
    """Green-Kubo DSMC against transport(method=radial / first-sonine / modified-sonine), JSON lines.

    ``collisions`` and ``particles`` are numbers or ``{(dim, alpha): number}`` overrides of them
    per point; ``save_dir`` keeps the raw accumulators of each point (``.npz``) for re-analysis.
    """
    import warnings

    import granular_transport as gt
    rows = []
    for k, (d, alpha) in enumerate(points):
        coll = collisions.get((d, alpha)) if isinstance(collisions, dict) else collisions
        npart = particles.get((d, alpha)) if isinstance(particles, dict) else particles
        t0 = time.perf_counter()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            r = dsmc.transport(alpha, d, particles=npart, collisions=coll, replicas=replicas,
                               seed=seed + k, basis=basis, dt=dt, workers=workers)
        row = green_kubo_row(r, wall=time.perf_counter() - t0, workers=workers, requested_collisions=coll,
                             caught=caught)
        if save_dir:
            os.makedirs(save_dir, exist_ok=True)
            acc = {k: np.asarray(v) for k, v in r.accumulators.items()}
            np.savez_compressed(os.path.join(save_dir, f"gk_d{d}_a{alpha:g}_N{npart}_s{seed + k}.npz"),
                                alpha=alpha, dim=d, particles=npart, replicas=replicas, basis=basis,
                                seed=seed + k, **acc)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for m in ("radial", "first-sonine", "modified-sonine"):
                t = gt.transport(alpha, d, method=m)
                row[m] = dict(eta=float(t.eta), kappa=float(t.kappa), mu=float(t.mu), a2=float(t.a2),
                              zeta=float(t.zeta))
        print(json.dumps(row), flush=True)
        rows.append(row)
        if path:
            with open(path, "a") as fh:
                fh.write(json.dumps(row) + "\n")
    return rows


WINDOW_FACTORS = (3.0, 4.0, 6.0, 8.0)


def green_kubo_row(r, wall=None, workers=None, requested_collisions=None, caught=(), window_factors=WINDOW_FACTORS):
    """JSON-able summary of a GreenKuboResult ``r`` (one line of ``--green-kubo --json``).

    Besides the scalar results, the diagnostics and the basis check it holds the same run
    re-analysed with the integration window at ``window_factors`` times the 1/e lag
    (``window_scan``: the dependence of the values on the window, a systematic check).
    """
    import warnings

    row = dict(r.as_dict(), wall=wall, basis_check={str(b): v for b, v in r.basis_check.items()},
               rates={c: r.tail[c]["rate"] for c in r.tail}, seed=r.metadata.get("seed"),
               collisions_per_second=r.metadata.get("collisions_per_second"),
               cpu_time=r.metadata.get("cpu_time"), workers=workers, requested_collisions=requested_collisions,
               basis=r.metadata["basis"], dt=r.metadata["dt"], max_lag=r.metadata["max_lag"],
               run_tau=r.metadata["run_tau"], warnings=[str(w.message) for w in caught],
               diagnostics={k: v for k, v in r.diagnostics.items()})
    scan = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for f in window_factors:
            x = r.reanalyse(window_factor=f)
            scan[f"{f:g}"] = {c: {"value": float(getattr(x, c)), "err": float(getattr(x, c + "_err")),
                                  "window": float(x.window[c]), "decaying": bool(x.decaying[c])}
                              for c in ("eta", "kappa", "mu")}
    row["window_scan"] = scan
    return row


def time_to_a2(target=0.001, alpha=0.5, dim=3, particles=10000, replicas=16, seed=2024):
    """Pilot run, then a main run sized from the pilot's variance; returns timings."""
    t0 = time.perf_counter()
    pilot = dsmc.hcs(alpha, dim=dim, particles=particles, collisions=10, seed=seed, replicas=replicas)
    # a2_err ~ 1/sqrt(collisions): size the main run with a 30% margin
    need = 10 * (pilot.a2_err / target) ** 2 * 1.3
    main = dsmc.hcs(alpha, dim=dim, particles=particles, collisions=max(need, 5.0), seed=seed + 1,
                    replicas=replicas)
    wall = time.perf_counter() - t0
    out = dict(alpha=alpha, dim=dim, particles=particles, replicas=replicas, target=target,
               pilot_a2_err=pilot.a2_err, collisions=main.collisions, a2=main.a2, a2_err=main.a2_err,
               wall_time=wall, main_wall_time=main.metadata["wall_time"],
               collisions_per_second=main.metadata["collisions_per_second"])
    print(f"alpha={alpha} d={dim}: a2 = {main.a2:.5f} +- {main.a2_err:.5f} after {main.collisions:.0f} "
          f"collisions/particle x {replicas} replicas x {particles} particles; "
          f"wall time {wall:.1f} s (pilot included)", flush=True)
    return out


def green_kubo_markdown(path):
    """Markdown table of a JSON-lines file written by ``--green-kubo --json``."""
    rows = [json.loads(line) for line in open(path) if line.strip()]
    pa = {"eta": 1.016034, "kappa": 1.025218}   # Pekeris & Alterman (1957), hard spheres
    out = ["| d | α | coefficient | DSMC Green–Kubo | rel. error | radial (converged) | first Sonine | "
           "modified Sonine | (DSMC − radial)/σ | naive GK | basis K = 1 / 2 / 3 | window, tail share |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        d, a = int(r["dim"]), r["alpha"]
        for c in ("eta", "kappa", "mu"):
            v, e = r[c], r[c + "_err"]
            ref = pa[c] if (a == 1.0 and d == 3 and c in pa) else r["radial"][c]
            rel = f"{e / abs(v):.1%}" if abs(v) > 1e-3 else "–"
            z = (v - ref) / e if e > 0 else float("nan")
            bc = " / ".join(f"{r['basis_check'][k][c]:.4f}" for k in sorted(r["basis_check"]))
            flag = "" if r[f"decaying_{c}"] else " (not decaying)"
            refname = f"{ref:.4f} (PA)" if (a == 1.0 and d == 3 and c in pa) else f"{ref:.4f}"
            out.append(f"| {d} | {a} | {c}* | {v:.4f} ± {e:.4f} | {rel} | {refname} | {r['first-sonine'][c]:.4f} | "
                       f"{r['modified-sonine'][c]:.4f} | {z:+.1f} | {r[c + '_naive']:.4f} | {bc} | "
                       f"{r['window_' + c]:.1f}, {r['tail_fraction_' + c]:.1%}{flag} |")
    out.append("")
    out.append("| d | α | a2 (DSMC, N per replica) | a2 (radial) | ζ* (DSMC) | ζ* (radial) | wall time [s] |")
    out.append("|---|---|---|---|---|---|---|")
    for r in rows:
        out.append(f"| {int(r['dim'])} | {r['alpha']} | {r['a2']:.4f} ± {r['a2_err']:.4f} ({int(r['particles'])}) | "
                   f"{r['radial']['a2']:.4f} | {r['zeta']:.4f} ± {r['zeta_err']:.4f} | {r['radial']['zeta']:.4f} | "
                   f"{r['wall']:.0f} |")
    return "\n".join(out)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeat", type=int, default=7, help="runs per figure (medians; the machine may be shared)")
    p.add_argument("--json", default=None, help="write the numbers to this JSON file")
    p.add_argument("--green-kubo", action="store_true", help="only the Green-Kubo validation table")
    p.add_argument("--gk-collisions", type=float, default=60000)
    p.add_argument("--gk-particles", type=int, default=1000)
    p.add_argument("--gk-replicas", type=int, default=8)
    p.add_argument("--gk-basis", type=int, default=3)
    p.add_argument("--gk-dt", type=float, default=0.2)
    p.add_argument("--gk-seed", type=int, default=2024)
    p.add_argument("--gk-workers", type=int, default=None, help="threads of the Green-Kubo runs (default: all cores)")
    p.add_argument("--gk-save-dir", default=None, help="keep the raw accumulators of each point here (.npz)")
    p.add_argument("--gk-markdown", default=None, help="print the markdown table of this JSON-lines file and stop")
    p.add_argument("--gk-points", default="3:1.0,3:0.9,3:0.5,3:0.1,2:0.9,2:0.5,2:0.1",
                   help="comma list dim:alpha")
    args = p.parse_args(argv)
    if args.gk_markdown:
        print(green_kubo_markdown(args.gk_markdown))
        return 0
    if args.green_kubo:
        pts = [(int(x.split(":")[0]), float(x.split(":")[1])) for x in args.gk_points.split(",")]
        green_kubo_table(args.gk_collisions, args.gk_particles, args.gk_replicas, args.gk_basis, args.gk_dt,
                         args.gk_seed, pts, args.json, workers=args.gk_workers, save_dir=args.gk_save_dir)
        return 0
    info = dict(python=platform.python_version(), numpy=np.__version__, machine=platform.machine(),
                processor=platform.processor() or platform.machine(), cpus=os.cpu_count(),
                date=time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()))
    print("machine:", info, flush=True)
    ref = [reference_step_ns()] if dsmc.numba_available() else []
    if ref:
        print(f"reference loop: {ref[0]:.3f} ns per step", flush=True)
    rows = collisions_per_second(args.repeat)
    t = time_to_a2()
    gk = green_kubo_rates(args.repeat) if dsmc.numba_available() else []
    if ref:
        ref.append(reference_step_ns())
        print(f"reference loop at the end: {ref[1]:.3f} ns per step", flush=True)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(dict(info=info, throughput=rows, time_to_a2=t, green_kubo=gk, reference_ns=ref), fh, indent=2)
    ok = (min(r["collisions_per_second"] for r in rows[:3]) >= 1e6 and t["wall_time"] < 60 and t["a2_err"] <= 0.001
          and all(r["collisions_per_cpu_second"] >= 1e7 for r in rows
                  if r["backend"] == "numba" and r["workers"] == 1 and r["particles"] == 10000)
          and all(r["collisions_per_cpu_second"] >= 1e7 for r in gk))
    print("targets met" if ok else "targets NOT met", flush=True)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
