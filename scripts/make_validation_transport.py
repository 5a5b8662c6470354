"""Green-Kubo DSMC validation of eta*, kappa*, mu*: runs, the section of docs/validation.md, figures.

Measures eta*, kappa*, mu* with :func:`granular_transport.dsmc.transport` (Green-Kubo in the DSMC
homogeneous cooling state, no Sonine expansion) on the full alpha grid of d = 3 and d = 2, and the
finite-N series of eta* at alpha = 0.5, d = 3, and compares them with Pekeris & Alterman (1957)
at alpha = 1, d = 3 and with ``granular_transport.transport`` otherwise: the converged default
(the radial solver, an independent method), first Sonine (Brey, Dufty, Kim & Santos 1998) and
modified Sonine (Garzo, Santos & Montanero 2007).

Writes (generated, do not edit by hand)::

    docs/data/validation_transport.jsonl            one JSON line per grid point (--run)
    docs/data/validation_transport_finite_n.jsonl   the N series (--run-finite-n)
    docs/validation.md                              the section between the two markers below
    docs/figures/validation_transport.png           DSMC against the three theories, and in error bars
    docs/figures/validation_transport_finite_n.png  eta*(alpha = 0.5, d = 3) against 1/N

Usage::

    python scripts/make_validation_transport.py --run [--workers 1]           # grid, about an hour of one core
    python scripts/make_validation_transport.py --run-finite-n [--workers 1]  # N series, about 4 min of one core
    python scripts/make_validation_transport.py --run-extra [--workers 2]     # further runs, about 30 min of two cores
    python scripts/make_validation_transport.py                               # render from the JSON files

``--run`` (and ``--run-finite-n``, ``--run-extra``) add only the points missing from their JSON file.
``--from-npz DIR`` rebuilds the grid JSON from accumulators saved by
``benchmarks/bench_dsmc.py --green-kubo --gk-save-dir DIR`` with the same settings and seeds
(the analysis is deterministic: the same numbers as ``--run``). Seeds are fixed (grid: 2024 +
point index in GRID order; N series: 77 + index; the EXTRA runs name theirs), so every run
reproduces its chain bit for bit: the chain does not depend on how numba compiled the kernels
(``docs/dsmc.md``, "The same chain however the kernel was compiled"; the data were recorded after
that fix, on 2026-12-24).  The measurement passes were reordered after the recording (vectorised
one-particle moments, the lag products summed per block of rows): a rerun gives the same chains
and the recorded values to about 1e-14 relative, their error bars to about 1e-12 (checked at
d = 3 and 2, alpha = 0.9).
"""
import argparse
import glob
import json
import math
import os
import sys
import warnings

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
sys.path.insert(0, ROOT)
sys.path.insert(0, os.path.join(ROOT, "benchmarks"))

import numpy as np  # noqa: E402

import granular_transport as gt  # noqa: E402
from granular_transport import dsmc  # noqa: E402

ALPHAS = (1.0, 0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3, 0.2, 0.1, 0.0)
GRID = [(3, a) for a in ALPHAS] + [(2, a) for a in ALPHAS]
#: settings of every grid point: at least 30000 collisions per particle (2.4e8 collisions per point)
SETTINGS = dict(particles=1000, replicas=16, collisions=30000, basis=3, dt=0.2, seed=2024)
#: collisions per particle where 30000 does not meet the error-bar targets: sized from a first run of the
#: grid at 30000 (relative errors e_kappa, e_mu) as 30000 * max((e_kappa/1%)^2, (e_mu/3%)^2) * 1.5, rounded up
#: to 10^4 (the error falls as run^(-1/2); the factor 1.5 covers the ~18 % scatter of a jackknife error bar);
#: points that came out above a target with that sizing (d = 2, alpha = 0.8, 0.2, 0.1, 0 in an earlier record;
#: d = 3, alpha = 0.2 at 1.21 % and d = 2, alpha = 0.5 at 1.29 % / 3.1 % in the next; d = 2, alpha = 0.7 at
#: 1.13 % / 3.07 % and alpha = 0.3 at 1.45 % / 3.26 % in the re-run of 2026-12-24, whose chains differ from the
#: earlier ones in 2D) were sized again the same way from those errors with the target 0.85 % (2.6 % for mu*)
#: and run again
COLLISIONS = {(3, 0.8): 40000, (3, 0.6): 40000, (3, 0.5): 90000, (3, 0.4): 120000, (3, 0.3): 150000,
              (3, 0.2): 230000, (3, 0.1): 240000, (3, 0.0): 620000,
              (2, 0.8): 70000, (2, 0.7): 80000, (2, 0.6): 130000, (2, 0.5): 300000, (2, 0.4): 300000,
              (2, 0.3): 640000, (2, 0.2): 470000, (2, 0.1): 530000, (2, 0.0): 670000}
#: finite-N series of eta* at alpha = 0.5, d = 3: equal collisions per replica, N x collisions = 3e7
FINITE_N = dict(alpha=0.5, dim=3, particles=(250, 1000, 4000, 16000), particle_collisions=3.0e7, replicas=32,
                basis=3, dt=0.2, seed=77)
#: further runs (series, d, alpha, N, collisions per particle, replicas, seed): the finite-N check of
#: eta* in 2D at equal collisions per replica as the grid (N x collisions = 3e7), and four times the
#: grid's run at alpha = 0.5 (error bars should halve), short runs at alpha = 1 (the run_too_short flag), and
#: the 2D long run again with basis K = 4 (same seed: same trajectory, so K = 3 vs 4 is free of noise);
#: at strong dissipation, where kappa* and mu* fall short of the converged values by a few sigma: the
#: grid points d = 3 alpha = 0.1, 0.0 and d = 2 alpha = 0.2 again with K = 4 (their seeds and settings:
#: the same trajectories, so the K = 3 -> 4 step is free of noise), and d = 3 alpha = 0.1 at N = 250 and
#: 4000 with equal collisions per replica as its grid point (N x collisions = 2.4e8), and d = 2 alpha = 0.2
#: the same way (N x collisions = 4.7e8): the finite-N part; and that N = 4000 run of d = 2 alpha = 0.2 twice
#: more with other seeds, since its two realisations (before and after the kernels' chain was made
#: independent of how they were compiled, 2026-12-24) differed by 3.8 combined error bars in kappa* and mu*;
#: then four more N = 4000 runs and two more N = 250 runs of that point (seeds 317-322), recording the
#: single-replica estimates, to measure the scatter of the runs and the distribution of the replicas
EXTRA = [("finite-N", 2, 1.0, 250, 120000, 16, 300), ("finite-N", 2, 1.0, 4000, 7500, 16, 301),
         ("finite-N", 2, 0.5, 250, 120000, 16, 302), ("finite-N", 2, 0.5, 4000, 7500, 16, 303),
         ("long", 3, 0.5, 1000, 120000, 16, 304), ("long", 2, 0.5, 1000, 120000, 16, 305),
         ("short", 3, 1.0, 1000, 20, 256, 306), ("short", 3, 1.0, 1000, 50, 256, 307),
         ("short", 3, 1.0, 1000, 100, 256, 308), ("short", 3, 1.0, 1000, 300, 256, 309),
         ("short", 3, 1.0, 1000, 300, 16, 310),
         ("basis-4", 2, 0.5, 1000, 120000, 16, 305, 4),
         ("basis-4", 3, 0.1, 1000, 240000, 16, 2033, 4), ("basis-4", 3, 0.0, 1000, 620000, 16, 2034, 4),
         ("basis-4", 2, 0.2, 1000, 470000, 16, 2043, 4),
         ("finite-N", 3, 0.1, 250, 960000, 16, 311), ("finite-N", 3, 0.1, 4000, 60000, 16, 312),
         ("finite-N", 2, 0.2, 250, 1880000, 16, 313), ("finite-N", 2, 0.2, 4000, 117500, 16, 314),
         ("finite-N", 2, 0.2, 4000, 117500, 16, 315), ("finite-N", 2, 0.2, 4000, 117500, 16, 316),
         ("finite-N", 2, 0.2, 4000, 117500, 16, 317), ("finite-N", 2, 0.2, 4000, 117500, 16, 318),
         ("finite-N", 2, 0.2, 4000, 117500, 16, 319), ("finite-N", 2, 0.2, 4000, 117500, 16, 320),
         ("finite-N", 2, 0.2, 250, 1880000, 16, 321), ("finite-N", 2, 0.2, 250, 1880000, 16, 322)]
TARGET = {"eta": 0.01, "kappa": 0.01, "mu": 0.03}          # relative error bars required
PA = {"eta": 1.016034, "kappa": 1.025218}                   # Pekeris & Alterman (1957), alpha = 1, d = 3
COEFFS = ("eta", "kappa", "mu")
SYM = {"eta": "η*", "kappa": "κ*", "mu": "μ*"}

DATA = os.path.join(ROOT, "docs", "data", "validation_transport.jsonl")
DATA_N = os.path.join(ROOT, "docs", "data", "validation_transport_finite_n.jsonl")
DATA_X = os.path.join(ROOT, "docs", "data", "validation_transport_extra.jsonl")
DOC = os.path.join(ROOT, "docs", "validation.md")
FIG = os.path.join(ROOT, "docs", "figures", "validation_transport.png")
FIG_N = os.path.join(ROOT, "docs", "figures", "validation_transport_finite_n.png")
BEGIN = "<!-- BEGIN transport: generated by scripts/make_validation_transport.py, do not edit by hand -->"
END = "<!-- END transport -->"
RUN_CMD = "python scripts/make_validation_transport.py --run --workers 1"
RUN_N_CMD = "python scripts/make_validation_transport.py --run-finite-n --workers 1"
RUN_X_CMD = "python scripts/make_validation_transport.py --run-extra --workers 1"
RENDER_CMD = "python scripts/make_validation_transport.py"


# ----------------------------------------------------------------------------- runs

def theory(alpha, d):
    """Kinetic-theory values at (alpha, d): converged (default method), first and modified Sonine."""
    out = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for key, method in (("converged", None), ("first-sonine", "first-sonine"),
                            ("modified-sonine", "modified-sonine")):
            t = gt.transport(alpha, d) if method is None else gt.transport(alpha, d, method=method)
            out[key] = {q: float(getattr(t, q)) for q in ("eta", "kappa", "mu", "a2", "zeta")}
    return out


def single_replica_values(r):
    """Each replica of the Green-Kubo run ``r`` analysed on its own at the run's integration windows.

    Returns {coefficient: [value of replica 0, 1, ...]}: the distribution of the replica estimates,
    whose skewness the jackknife over the replicas does not see (a right-skewed distribution makes
    most runs' error bars too small and ties a run's error bar to its value).
    """
    from granular_transport.dsmc.green_kubo import GreenKuboResult
    acc = r.accumulators
    R = np.asarray(acc["info"]).shape[0]
    out = {c: [] for c in COEFFS}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")      # one replica: no jackknife, and a short run by construction
        for i in range(R):
            one = {k: (v if k in ("run_tau", "dt") else np.asarray(v)[i:i + 1]) for k, v in acc.items()}
            for window in sorted({r.window[c] for c in COEFFS}):     # kappa* and mu* share theirs
                x = GreenKuboResult.from_accumulators(one, r.alpha, r.dim, r.particles, window=window,
                                                      basis=r.metadata["basis"])
                for c in COEFFS:
                    if r.window[c] == window:
                        out[c].append(float(getattr(x, c)))
    return out


def row_of(r, wall=None, workers=None, caught=(), **extra):
    from bench_dsmc import green_kubo_row
    row = green_kubo_row(r, wall=wall, workers=workers, requested_collisions=extra.pop("requested", None),
                         caught=caught)
    row.update(theory(r.alpha, r.dim))
    row["replica_values"] = single_replica_values(r)
    row.update(extra)
    return row


def run_point(d, alpha, particles, collisions, replicas, basis, dt, seed, workers):
    import time
    t0 = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = dsmc.transport(alpha, d, particles=particles, collisions=collisions, replicas=replicas, seed=seed,
                           basis=basis, dt=dt, workers=workers)
    return row_of(r, wall=time.perf_counter() - t0, workers=workers, caught=caught, requested=collisions)


def append(path, row):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "a") as fh:
        fh.write(json.dumps(row) + "\n")
    print(json.dumps({k: row[k] for k in ("dim", "alpha", "particles", "eta", "eta_err", "kappa", "kappa_err",
                                          "mu", "mu_err", "wall")}), flush=True)


def run_grid(path, workers, points=None):
    s = SETTINGS
    done = {(int(r["dim"]), r["alpha"]) for r in load(path)} if os.path.exists(path) else set()
    for k, (d, a) in enumerate(GRID):
        if (d, a) in done or (points and (d, a) not in points):
            continue
        append(path, run_point(d, a, s["particles"], COLLISIONS.get((d, a), s["collisions"]), s["replicas"],
                               s["basis"], s["dt"], s["seed"] + k, workers))


def run_finite_n(path, workers):
    f = FINITE_N
    done = {int(r["particles"]) for r in load(path)} if os.path.exists(path) else set()
    for k, n in enumerate(f["particles"]):
        if n in done:
            continue
        append(path, run_point(f["dim"], f["alpha"], n, f["particle_collisions"] / n, f["replicas"], f["basis"],
                               f["dt"], f["seed"] + k, workers))


def run_extra(path, workers):
    done = {(r["series"], int(r["dim"]), r["alpha"], int(r["particles"]), int(r["seed"])) for r in load(path)} \
        if os.path.exists(path) else set()
    f = FINITE_N
    for series, d, a, n, coll, reps, seed, *basis in EXTRA:
        if (series, d, a, n, seed) in done:
            continue
        row = run_point(d, a, n, coll, reps, basis[0] if basis else f["basis"], f["dt"], seed, workers)
        row["series"] = series
        append(path, row)


def from_npz(npz_dir, path, timing=None):
    """Grid rows rebuilt from saved accumulators (wall and CPU times from the JSON lines ``timing``)."""
    times = {}
    if timing:
        for r in load(timing):
            times[(int(r["dim"]), r["alpha"])] = r
    rows = []
    for k, (d, a) in enumerate(GRID):
        f = os.path.join(npz_dir, f"gk_d{d}_a{a:g}_N{SETTINGS['particles']}_s{SETTINGS['seed'] + k}.npz")
        if not os.path.exists(f):
            continue
        z = np.load(f)
        acc = {key: z[key] for key in ("cnt", "ctens", "cvec", "mtens", "mvec", "scal", "info", "run_tau", "dt")}
        t = times.get((d, a), {})
        meta = {"seed": int(z["seed"]), "cpu_time": t.get("cpu_time"),
                "collisions_per_second": t.get("collisions_per_second")}
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            r = dsmc.GreenKuboResult.from_accumulators(acc, a, d, int(z["particles"]), metadata=meta)
        rows.append(row_of(r, wall=t.get("wall"), workers=t.get("workers"), caught=caught,
                           requested=SETTINGS["collisions"]))
    with open(path, "w") as fh:
        for row in rows:
            fh.write(json.dumps(row) + "\n")
    return rows


def load(path):
    with open(path) as fh:
        return [json.loads(line) for line in fh if line.strip()]


# ----------------------------------------------------------------------------- analysis

def reference(row, c):
    """(value, label) of the reference: Pekeris-Alterman at alpha = 1, d = 3, else the converged solver."""
    if row["alpha"] == 1.0 and int(row["dim"]) == 3 and c in PA:
        return PA[c], "PA"
    return row["converged"][c], ""


def rel_err(row, c):
    v, e = row[c], row[c + "_err"]
    return e / abs(v) if abs(v) > 1e-2 else float("nan")   # mu* ~ 0 near alpha = 1: no relative error


def target_met(row, c):
    r = rel_err(row, c)
    return None if not np.isfinite(r) else bool(r <= TARGET[c])


def needed_collisions(row, c):
    """Collisions per particle per replica (same N and replicas) for the target: error ~ run^(-1/2)."""
    r = rel_err(row, c)
    return row["requested_collisions"] * (r / TARGET[c]) ** 2


def window_shift(row, c, f="6"):
    """(value with the window at f x 1/e lag) - (value at the default 4), in units of the standard error."""
    s = row["window_scan"]
    return (s[f][c]["value"] - s["4"][c]["value"]) / row[c + "_err"]


def f4(x):
    """x with 4 decimals, without a negative zero."""
    t = f"{x:.4f}"
    return "0.0000" if t == "-0.0000" else t


def fit_finite_n(rows, key="eta"):
    """Weighted least squares value = a + b/N of the coefficient ``key``; returns a, da, b, db, chi2, dof."""
    n = np.array([r["particles"] for r in rows], float)
    y = np.array([r[key] for r in rows])
    e = np.array([r[key + "_err"] for r in rows])
    A = np.vstack([np.ones_like(n), 1.0 / n]).T / e[:, None]
    cov = np.linalg.inv(A.T @ A)
    p = cov @ A.T @ (y / e)
    chi2 = float(((A @ p - y / e) ** 2).sum())
    return float(p[0]), float(math.sqrt(cov[0, 0])), float(p[1]), float(math.sqrt(cov[1, 1])), chi2, len(n) - 2


def fmt_z(z):
    return f"{z:+.1f}" if abs(z) < 100 else f"{z:+.0f}"


# ----------------------------------------------------------------------------- rendering

def render(rows, nrows, xrows=()):
    L = []
    w = L.append
    s = SETTINGS
    total = s["particles"] * s["replicas"] * sum(r["requested_collisions"] for r in rows) / 2
    cpu = sum(r.get("cpu_time") or 0 for r in rows)
    longer = [r for r in rows if r["requested_collisions"] != s["collisions"]]
    w(BEGIN)
    w("")
    w("## Transport coefficients by Green–Kubo DSMC")
    w("")
    w("`granular_transport.dsmc.transport` measures η*, κ*, μ* of the dilute gas as time integrals of flux "
      "correlation functions in the stationary, rescaled DSMC homogeneous cooling state (derivation from the CE "
      "equations, the sources at s = 0 and the finite-N pair correlations: [theory.md](theory.md#greenkubo-formulas-for-the-cooling-state); "
      "windows and error bars: [dsmc.md](dsmc.md), section 6). It uses no Sonine expansion, so it is an independent "
      "check of `granular_transport.transport`.")
    w("")
    w(f"**Run.** N = {s['particles']} particles × {s['replicas']} independent replicas per point, 20 collisions "
      f"per particle of burn-in, then {s['collisions']} collisions per particle per replica, more where that "
      f"would not meet the targets ("
      + ", ".join(f"d = {int(r['dim'])} α = {r['alpha']}: {r['requested_collisions']:.0f}" for r in longer)
      + "; sized from a first run of the grid at 30000 as 30000 × max((ε_κ/1 %)², (ε_μ/3 %)²) × 1.5); "
      f"{total / 1e10:.1f}·10¹⁰ collisions in all, {cpu / 60:.0f} CPU minutes for the {len(rows)} points on one "
      f"thread (about {total / max(cpu, 1e-9) / 1e6:.0f}·10⁶ collisions per CPU second); fluxes sampled "
      f"every {s['dt']}/ν0, time-origin basis K = {s['basis']}, default window (four 1/e lags) and exponential "
      f"tail. Seeds {s['seed']} + point index, in the order of the table. Error bars: jackknife over the "
      f"{s['replicas']} replicas (one standard error; itself uncertain by about 18 %). **Targets:** error bar "
      f"≤ {TARGET['eta']:.0%} of the value for η*, κ*, ≤ {TARGET['mu']:.0%} for μ*.")
    w("")
    w("**References.** α = 1, d = 3: Pekeris & Alterman, Proc. Natl. Acad. Sci. USA 43, 998 (1957), "
      f"η/η₁ = {PA['eta']}, κ/κ₁ = {PA['kappa']} (PA), which are η*, κ* in the package's units (first Sonine "
      "gives 1). Otherwise `granular_transport.transport(alpha, dim, method=...)`: the default (converged: the "
      "radial solver, validated in the sections above and in [accuracy.md](accuracy.md)), \"first-sonine\" "
      "(Brey, Dufty, Kim & Santos 1998) and \"modified-sonine\" (Garzó, Santos & Montanero 2007). At α = 1 the "
      "converged solver gives η* = "
      f"{rows[0]['converged']['eta']:.6f}, κ* = {rows[0]['converged']['kappa']:.6f} (d = 3), PA to six digits.")
    w("")
    w("![Green-Kubo DSMC against the kinetic theory](figures/validation_transport.png)")
    w("")
    w("Columns: \"rel. err.\" the error bar over the value (✓ target met, ✗ not); \"z\" = (DSMC − theory)/σ "
      "for the converged value (PA at α = 1, d = 3), first Sonine (FS) and modified Sonine (MS); \"naive\" the "
      "same run with the time-origin variable normalised by one-particle moments only (pair correlations "
      "ignored, theory.md Green–Kubo §3); \"K = 1 / 2 / 3\" the same run with the first K time-origin basis functions; "
      "\"window, tail\" the integration window [1/ν0] and the share of the value in the fitted exponential tail; "
      "\"W 3 / 6\" the change of the value when the window is three or six 1/e lags instead of four, in σ "
      "(the window systematic). "
      + (f"No point has `run_too_short` set" if not any(r["run_too_short"] for r in rows) else
         "`run_too_short` is set at " + ", ".join(f"d = {int(r['dim'])} α = {r['alpha']}" for r in rows
                                                  if r["run_too_short"]))
      + f" (each replica spans {min(r['windows_per_replica'] for r in rows):.0f}–"
      f"{max(r['windows_per_replica'] for r in rows):.0f} integration windows, at least "
      f"{dsmc.green_kubo.MIN_WINDOWS_PER_REPLICA:.0f} required; dsmc.md 6.4), and no integrand stops decaying "
      "inside its window" + ("" if all(r[f"decaying_{c}"] for r in rows for c in COEFFS) else
                             " except where marked \"(not decaying)\"") + ".")
    w("")
    for d in (3, 2):
        w(f"### d = {d}")
        w("")
        w("| α | coeff. | DSMC Green–Kubo | rel. err. | converged | z | first Sonine | z FS | modified Sonine | "
          "z MS | naive | K = 1 / 2 / 3 | window, tail | W 3 / 6 |")
        w("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for r in [r for r in rows if int(r["dim"]) == d]:
            for c in COEFFS:
                v, e = r[c], r[c + "_err"]
                ref, lab = reference(r, c)
                rel = rel_err(r, c)
                met = target_met(r, c)
                relt = "–" if met is None else f"{rel:.1%} {'✓' if met else '✗'}"
                fs, ms = r["first-sonine"][c], r["modified-sonine"][c]
                bc = " / ".join(f"{r['basis_check'][k][c]:.4f}" for k in sorted(r["basis_check"]))
                flag = "" if r[f"decaying_{c}"] else " (not decaying)"
                refs = f"{ref:.6f} (PA)" if lab else f4(ref)
                w(f"| {r['alpha']} | {SYM[c]} | {v:.4f} ± {e:.4f} | {relt} | {refs} | {fmt_z((v - ref) / e)} | "
                  f"{fs:.4f} | {fmt_z((v - fs) / e)} | {ms:.4f} | {fmt_z((v - ms) / e)} | {r[c + '_naive']:.4f} | "
                  f"{bc} | {r['window_' + c]:.1f}, {r['tail_fraction_' + c]:.1%}{flag} | "
                  f"{window_shift(r, c, '3'):+.1f} / {window_shift(r, c, '6'):+.1f} |")
        w("")
    w("HCS of the same runs:")
    w("")
    w("| d | α | a2 (DSMC, N = 1000) | a2 (converged) | ζ* (DSMC) | ζ* (converged) | CPU time [s] |")
    w("|---|---|---|---|---|---|---|")
    for r in rows:
        w(f"| {int(r['dim'])} | {r['alpha']} | {r['a2']:.4f} ± {r['a2_err']:.4f} | {f4(r['converged']['a2'])} | "
          f"{r['zeta']:.4f} ± {r['zeta_err']:.5f} | {r['converged']['zeta']:.4f} | {r.get('cpu_time') or 0:.0f} |")
    w("")
    w(reading(rows, xrows))
    w("")
    w(finite_n_text(nrows, rows, xrows))
    w("")
    w(extra_text(xrows, rows, nrows))
    w("")
    w("### Commands")
    w("")
    w("```")
    w("pip install 'granular_transport[fast]'     # numba")
    w(f"{RUN_CMD}          # the grid -> docs/data/validation_transport.jsonl")
    w(f"{RUN_N_CMD} # the N series -> docs/data/validation_transport_finite_n.jsonl")
    w(f"{RUN_X_CMD}    # 2D finite-N check, long runs -> docs/data/validation_transport_extra.jsonl")
    w(f"{RENDER_CMD}                          # this section and its two figures")
    w("```")
    w("")
    w("`--run` and the other run options add only the points missing from their JSON file (delete it to redo "
      "them). The recorded data were run from empty files with `--run --run-finite-n --run-extra --workers 2` "
      "(both cores; the numbers do not depend on the number of threads) by the current collision loops "
      "(dsmc.md 4), and the points d = 3, α = 0.2 and d = 2, α = 0.5 run again, longer, after deleting their "
      "first rows (above a target; the sizing is explained in the script). Those draw the collision directions in batches from the replica's stream, so they use "
      "the random numbers in another order than the loops of earlier records: same algorithm and seeds, "
      "new independent samples.")
    w("")
    w(END)
    return "\n".join(L)


def _band(vals, digits=1):
    lo, hi = f"{min(vals):.{digits}%}", f"{max(vals):.{digits}%}"
    return f"{lo}–{hi}" if lo != hi else lo


def reading(rows, xrows=()):
    L = []
    w = L.append
    el = next(r for r in rows if int(r["dim"]) == 3 and r["alpha"] == 1.0)
    ze, zk = (el["eta"] - PA["eta"]) / el["eta_err"], (el["kappa"] - PA["kappa"]) / el["kappa_err"]
    nu_k = 2.0 / 3.0                 # first-Sonine nu_kappa* at alpha = 1, d = 3
    mu_fin = (3 - 1) * el["a2"] / (3 * nu_k)
    w("### Reading")
    w("")
    w(f"- **Elastic limit.** η* = {el['eta']:.4f} ± {el['eta_err']:.4f} and κ* = {el['kappa']:.4f} ± "
      f"{el['kappa_err']:.4f} against Pekeris–Alterman {PA['eta']} and {PA['kappa']} ({ze:+.1f} σ, {zk:+.1f} σ): "
      "the Green–Kubo route, its normalisation and its clock reproduce the exact hard-sphere values and resolve "
      f"their {PA['eta'] - 1:.1%} and {PA['kappa'] - 1:.1%} departure from first Sonine at "
      f"{(el['eta'] - 1) / el['eta_err']:.0f} σ and {(el['kappa'] - 1) / el['kappa_err']:.0f} σ. μ* = "
      f"{el['mu']:.4f} ± {el['mu_err']:.4f} is not noise but the finite-N a2 = {el['a2']:.4f} of the fixed-energy "
      f"gas (−2/(3N) = {-2 / 3000:.4f} at N = 1000), which gives μ* ≈ (d − 1)a2/(dν_κ*) = {mu_fin:.4f} at first "
      "order (ν_κ* = 2/3).")
    e2 = next((r for r in rows if int(r["dim"]) == 2 and r["alpha"] == 1.0), None)
    if e2 is not None:
        w(f"- **Elastic disks (d = 2, α = 1)**, against the converged solver (η* = {e2['converged']['eta']:.4f}, "
          f"κ* = {e2['converged']['kappa']:.4f}): η* = {e2['eta']:.4f} ± {e2['eta_err']:.4f} "
          f"({fmt_z((e2['eta'] - e2['converged']['eta']) / e2['eta_err'])} σ), κ* = {e2['kappa']:.4f} ± "
          f"{e2['kappa_err']:.4f} ({fmt_z((e2['kappa'] - e2['converged']['kappa']) / e2['kappa_err'])} σ), "
          f"{e2['eta'] / e2['converged']['eta'] - 1:+.1%} in η*; see the 2D finite-N runs below for the N "
          "dependence of this point.")
    for c in COEFFS:
        inel = [r for r in rows if r["alpha"] < 1.0]
        zs = [(abs((r[c] - reference(r, c)[0]) / r[c + "_err"]), r) for r in inel]
        out2 = [(z, r) for z, r in zs if z > 2.0]
        met = [r for r in rows if target_met(r, c)]
        notmet = [r for r in rows if target_met(r, c) is False]
        rels = [rel_err(r, c) for r in rows if np.isfinite(rel_err(r, c))]
        txt = (f"- **{SYM[c]}** (error bars {_band(rels)}, target ≤ {TARGET[c]:.0%}): target met at "
               f"{len(met)} of {len([r for r in rows if target_met(r, c) is not None])} points")
        if notmet:
            txt += ", not at " + ", ".join(f"d = {int(r['dim'])} α = {r['alpha']} ({rel_err(r, c):.1%})"
                                          for r in notmet)
        txt += (f". Against the converged value: |z| ≤ 2 at {len(zs) - len(out2)} of {len(zs)} inelastic points, "
                f"largest |z| = {max(z for z, _ in zs):.1f}")
        if out2:
            txt += " (outside 2 σ: " + ", ".join(f"d = {int(r['dim'])} α = {r['alpha']}: {fmt_z((r[c] - reference(r, c)[0]) / r[c + '_err'])}"
                                                 for z, r in out2) + ")"
        fsz = [abs((r[c] - r["first-sonine"][c]) / r[c + "_err"]) for r in inel if r["alpha"] <= 0.5]
        msz = [(abs((r[c] - r["modified-sonine"][c]) / r[c + "_err"]), r) for r in inel]
        txt += (f". First Sonine is excluded (|z| > 3) at {sum(z > 3 for z in fsz)} of {len(fsz)} points with "
                f"α ≤ 0.5, modified Sonine at {sum(z > 3 for z, _ in msz)} of {len(msz)} inelastic points"
                + (" (" + ", ".join(f"d = {int(r['dim'])} α = {r['alpha']}" for z, r in msz if z > 3) + ")"
                   if 0 < sum(z > 3 for z, _ in msz) <= 12 else "") + ".")
        if c == "eta" and out2:
            dev = [r["eta"] / r["converged"]["eta"] - 1 for _, r in out2]
            neg = sum(x < 0 for x in dev)
            txt += (f" {neg} of these {len(out2)} deviations are negative, {_band([-x for x in dev])} below the "
                    "converged value: at N = 1000 η* carries the finite-N bias b/N measured below (at α = 0.5 "
                    "in d = 3 and 2), which error bars of a few 0.01 % resolve; at α = 0.5 the extrapolations "
                    "N → ∞ agree with the converged value (finite-N sections).")
        if out2 and (c == "eta" or any(r["alpha"] <= 0.2 for _, r in out2)):
            txt += strong_text(xrows, rows, c)
        w(txt)
    w("")
    w("**Targets not met, and what would meet them.** The error bars fall as (run length)^(−1/2) "
      "(at fixed N the Green–Kubo noise is per particle and does not fall with N; dsmc.md 6.4), so a point with "
      "relative error ε needs (ε/target)² times the run. Points still short of a target, and the run that "
      "would meet it with N = 1000 and 16 replicas (collisions per particle per replica):")
    w("")
    missed = [(r, c) for r in rows for c in COEFFS if target_met(r, c) is False]
    if not missed:
        w("None: every target is met at every point.")
    else:
        w("| d | α | coefficient | collisions per particle run | error | collisions per particle for the target "
          "| CPU minutes at this run's rate |")
        w("|---|---|---|---|---|---|---|")
        for r, c in missed:
            n = needed_collisions(r, c)
            t = (r.get("cpu_time") or 0) * n / r["requested_collisions"]
            w(f"| {int(r['dim'])} | {r['alpha']} | {SYM[c]} | {r['requested_collisions']:.0f} | {rel_err(r, c):.1%} "
              f"| {n:.2g} | {t / 60:.0f} |")
    w("")
    w("Why κ*, μ* are noisier: their integrands carry e^{+ζ*s/2}, which amplifies the noise at long lags, and "
      "decay slowly at strong dissipation (rate ν_κ* − 2ζ* at first Sonine). The jackknife error bars agree with "
      "an a-priori Gaussian estimate (dsmc.md 6.4): jackknife/estimate = "
      + _band_x([r["error_ratio_eta"] for r in rows]) + " for η*, "
      + _band_x([r["error_ratio_kappa"] for r in rows]) + " for κ* (above 1 at strong dissipation: the tail "
      "fit adds noise the estimate does not count).")
    w("")
    w("**Window systematic.** Each run re-analysed with windows of 3, 6 and 8 instead of 4 times the 1/e lag "
      "(`window_scan` in the JSON; \"W 3 / 6\" in the tables):")
    w("")
    w("| coefficient | α range | median (W3 − W4)/σ | median (W6 − W4)/σ | points with abs(W6 − W4) > σ | largest abs(W6 − W4)/σ |")
    w("|---|---|---|---|---|---|")
    for c in COEFFS:
        for lab, sel in (("0.6–1", lambda r: r["alpha"] >= 0.6), ("0–0.5", lambda r: r["alpha"] <= 0.5)):
            rr = [r for r in rows if sel(r)]
            s3 = [window_shift(r, c, "3") for r in rr]
            s6 = [window_shift(r, c, "6") for r in rr]
            w(f"| {SYM[c]} | {lab} | {np.median(s3):+.2f} | {np.median(s6):+.2f} | {sum(abs(x) > 1 for x in s6)} of "
              f"{len(s6)} | {max(abs(x) for x in s6):.1f} |")
    w("")
    w("A negative median at strong dissipation is the drift of κ*, μ* with the window: the part of the integrand "
      "beyond four 1/e lags, multiplied by e^{ζ*s/2}, is not resolved by the run (its fitted tail and its noise "
      "are of the size of the error bar), so κ*, μ* carry a systematic uncertainty of that median size in σ on "
      "top of the quoted error bar; the isolated large shifts are tail fits on noise at the longest window (the "
      "integrand there is within its noise of zero). The default window of four 1/e lags is used throughout.")
    bc = [(abs(r["basis_check"]["3"][c] - r["basis_check"]["2"][c]) / r[c + "_err"], c, r) for r in rows for c in COEFFS]
    zmax, cmax, rmax = max(bc, key=lambda x: x[0])
    naive = [(r["eta_naive"] / r["eta"] - 1, r) for r in rows]
    w("")
    w(f"**Basis and pair correlations.** From K = 2 to K = 3 the values change by at most {zmax:.1f} σ "
      f"({SYM[cmax]}, d = {int(rmax['dim'])}, α = {rmax['alpha']}). The naive normalisation overestimates η* by "
      + ", ".join(f"{x:.1%} (d = {int(r['dim'])}, α = {r['alpha']})" for x, r in naive
                  if r["alpha"] in (0.5, 0.0)) +
      ": the correction of theory.md Green–Kubo §3 is needed.")
    return "\n".join(L)


def _kappa_mean_text(d, runs):
    """Weighted mean of kappa*/converged - 1 over ``runs`` (same d, alpha), as text with its z."""
    x = np.array([r["kappa"] / r["converged"]["kappa"] - 1 for r in runs])
    s = np.array([r["kappa_err"] / r["converged"]["kappa"] for r in runs])
    w = 1 / s ** 2
    m, e = float((w * x).sum() / w.sum()), float(w.sum() ** -0.5)
    return f"d = {d}: {m:+.2%} ± {e:.2%} ({fmt_z(m / e)} σ, {len(runs)} runs)"


def _finite_n_fit_text(pts, c):
    """Coefficient c of a finite-N series (same d, alpha): the values, the fit a + b/N and a against the converged value."""
    conv = pts[0]["converged"][c]
    A, dA, B, dB, chi2, dof = fit_finite_n(pts, c)
    return (f"{SYM[c]} at N = " + ", ".join(f"{int(r['particles'])}: {r[c]:.4f} ± {r[c + '_err']:.4f}"
                                          for r in sorted(pts, key=lambda r: r["particles"]))
            + f"; fit a + b/N: a = {A:.4f} ± {dA:.4f}, b = {B:.1f} ± {dB:.1f}, χ² = {chi2:.1f} ({dof} d.o.f.); "
            f"converged {conv:.4f}, a − converged = {fmt_z((A - conv) / dA)} σ ({A / conv - 1:+.1%}); "
            f"b/N at N = 1000 is {B / 1000 / conv:+.2%} of {SYM[c]}.")


def _skew_kurt(x):
    """Sample skewness and excess kurtosis of x (moment estimators)."""
    z = (x - x.mean()) / x.std()
    return float(np.mean(z ** 3)), float(np.mean(z ** 4) - 3.0)


def fit_finite_n_averaged(pts, c, min_runs=4):
    """fit_finite_n with the runs at one N averaged first: where there are ``min_runs`` or more, their
    unweighted mean, with the larger of the standard error from their scatter and the one from their
    jackknife bars (which the skewed replica estimates of kappa*, mu* make too small, and an
    inverse-variance weighting then leans on the low runs); elsewhere their inverse-variance
    weighted mean.  With one run per N this is :func:`fit_finite_n`.  Returns a, da, b, db, chi2, dof."""
    byn = {}
    for r in pts:
        byn.setdefault(int(r["particles"]), []).append(r)
    merged = []
    for n, rs in sorted(byn.items()):
        x = np.array([r[c] for r in rs])
        e = np.array([r[c + "_err"] for r in rs])
        if len(rs) >= min_runs:
            m, s = float(x.mean()), max(float(x.std(ddof=1) / math.sqrt(len(x))), float((1 / e ** 2).sum() ** -0.5))
        else:
            w = 1 / e ** 2
            m, s = float((w * x).sum() / w.sum()), float(w.sum() ** -0.5)
        merged.append({"particles": n, c: m, c + "_err": s})
    return fit_finite_n(merged, c)


def replica_distribution_text(xrows, rows=()):
    """The realisations of one finite-N point run several times, and the distribution of their single replicas.

    For each (d, alpha, N) of the finite-N series with at least three runs: the unweighted mean of the
    runs' values with its standard error from their scatter, the inverse-variance weighted mean, the
    scatter against the error bars (chi2) and the correlation of a run's value with its error bar;
    over the runs that record them (``replica_values``), the skewness, excess kurtosis and
    median-to-mean of the single-replica estimates; then, per (d, alpha), the 1/N fit with the runs
    at each N averaged first (:func:`fit_finite_n_averaged`).
    """
    out = []
    grid = {(int(r["dim"]), r["alpha"]): r for r in rows}
    fin = [r for r in xrows if r["series"] == "finite-N"]
    for d, a in sorted({(int(r["dim"]), r["alpha"]) for r in fin}, reverse=True):
        pts = [r for r in fin if (int(r["dim"]), r["alpha"]) == (d, a)]
        sizes = sorted({int(r["particles"]) for r in pts})
        groups = [[r for r in pts if int(r["particles"]) == n] for n in sizes]
        groups = [g for g in groups if len(g) >= 3]
        if not groups:
            continue
        for runs in groups:
            parts = []
            for c in ("kappa", "mu", "eta"):
                conv = runs[0]["converged"][c]
                x = np.array([r[c] for r in runs])
                e = np.array([r[c + "_err"] for r in runs])
                m, se = float(x.mean()), float(x.std(ddof=1) / math.sqrt(len(x)))
                wts = 1 / e ** 2
                wm = float((wts * x).sum() / wts.sum())
                chi2 = float((wts * (x - wm) ** 2).sum())
                txt = (f"{SYM[c]} mean {m:.4f} ± {se:.4f} ({m / conv - 1:+.1%} from the converged {conv:.4f}), weighted "
                       f"mean {wm:.4f}, χ² = {chi2:.1f} for {len(x) - 1} d.o.f."
                       + (f", correlation of a run's value with its error bar {float(np.corrcoef(x, e)[0, 1]):+.2f}"
                          if len(x) >= 4 else ""))
                reps = [v for r in runs if "replica_values" in r for v in r["replica_values"][c]]
                if len(reps) >= 32:
                    v = np.array(reps)
                    sk, ku = _skew_kurt(v)
                    txt += (f"; {len(v)} single-replica estimates: skewness {sk:+.2f}, excess kurtosis {ku:+.2f}, "
                            f"median {float(np.median(v)) / v.mean() - 1:+.1%} from their mean")
                parts.append(txt)
            out.append(f"- d = {d}, α = {a}, N = {int(runs[0]['particles'])}, {len(runs)} runs (seeds "
                       + ", ".join(str(int(r["seed"])) for r in runs) + "): " + "; ".join(parts) + ".")
        pts = pts + ([grid[(d, a)]] if (d, a) in grid else [])
        r4 = next((r for r in xrows if r["series"] == "basis-4" and (int(r["dim"]), r["alpha"]) == (d, a)), None)
        if len({int(r["particles"]) for r in pts}) < 3:
            continue
        fits = []
        for c in ("kappa", "mu", "eta"):
            A, dA, B, dB, chi2, dof = fit_finite_n_averaged(pts, c)
            conv = pts[0]["converged"][c]
            txt = (f"{SYM[c]}: a = {A:.4f} ± {dA:.4f} ({A / conv - 1:+.1%}, {fmt_z((A - conv) / dA)} σ), "
                   f"b = {B:.1f} ± {dB:.1f}, χ² = {chi2:.1f} ({dof} d.o.f.)")
            if r4 is not None:
                step = r4["basis_check"]["4"][c] / r4["basis_check"]["3"][c] - 1
                txt += f", {fmt_z((A * (1 + step) - conv) / dA)} σ with the K = 3 → 4 step ({step:+.2%})"
            fits.append(txt)
        out.append(f"- d = {d}, α = {a}: the 1/N fit with the runs at each N averaged first (where there are four "
                   f"or more runs, the error from their scatter, or from their bars if larger): " + "; ".join(fits) + ".")
    return "\n".join(out)


def strong_finite_n(xrows, rows, amax=0.2):
    """{(d, alpha): {c: (a, da, b, db, converged)}} of the finite-N series at alpha <= amax (grid point included)."""
    grid = {(int(r["dim"]), r["alpha"]): r for r in rows}
    out = {}
    for d, a in sorted({(int(r["dim"]), r["alpha"]) for r in xrows if r["series"] == "finite-N" and r["alpha"] <= amax}):
        pts = [r for r in xrows if r["series"] == "finite-N" and int(r["dim"]) == d and r["alpha"] == a]
        pts += [grid[(d, a)]] if (d, a) in grid else []
        if len({int(r["particles"]) for r in pts}) >= 3:
            out[(d, a)] = {c: fit_finite_n_averaged(pts, c)[:4] + (pts[0]["converged"][c],) for c in COEFFS}
    return out


def basis_steps(xrows, c, k=4):
    """Relative K = k-1 -> k steps of coefficient c in the basis-4 reruns at alpha <= 0.2."""
    return [r["basis_check"][str(k)][c] / r["basis_check"][str(k - 1)][c] - 1 for r in xrows
            if r["series"] == "basis-4" and r["alpha"] <= 0.2]


def strong_text(xrows, rows, c):
    """What the finite-N series and the K = 4 reruns at strong dissipation say about the deficits of c."""
    fits = strong_finite_n(xrows, rows)
    steps = basis_steps(xrows, c)
    if not fits or not steps:
        return ""
    reruns = {(int(r["dim"]), r["alpha"]): r for r in xrows if r["series"] == "basis-4"}
    shrink = [s3 / s4 for s3, s4 in zip(basis_steps(xrows, c, 3), steps)]
    parts, agree, rel = [], True, []
    for (d, a), f in fits.items():
        A, dA, B, dB, conv = f[c]
        txt = (f"at d = {d}, α = {a} the N series (N = 250, 1000, 4000 at equal collisions; further runs; the runs at "
               f"one N averaged first) gives "
               f"b = {B:.1f} ± {dB:.1f}, {B / 1000 / conv:+.2%} at N = 1000, and extrapolates (K = 3) to "
               f"{A:.4f} ± {dA:.4f}, {fmt_z((A - conv) / dA)} σ from the converged value")
        z = (A - conv) / dA
        r4 = reruns.get((d, a))
        if r4 is not None:
            step = r4["basis_check"]["4"][c] / r4["basis_check"]["3"][c] - 1
            z = (A * (1 + step) - conv) / dA
            txt += f", {fmt_z(z)} σ with the K = 3 → 4 step of this point ({step:+.2%}) added"
        agree = agree and abs(z) <= 2
        rel.append(dA / conv)
        parts.append(txt)
    return (" At strong dissipation " + "; ".join(parts) + f". K = 3 → 4 on the same trajectories moves {SYM[c]} by "
            f"{_band([abs(x) for x in steps], 2)} at the α ≤ 0.2 reruns (Strong dissipation, below), "
            f"{_band_x(shrink)} times less than K = 2 → 3. "
            + ("So the finite-N bias, which grows with the dissipation, and the remainder of the K = 3 basis "
               "account for the deficit within two error bars, and the extrapolation confirms the converged value "
               f"to within two of its error bars (one error bar: {_band(rel)}); "
               + ("only this one point has been" if len(fits) == 1 else f"only these {len(fits)} points have been")
               + " extrapolated in N."
               if agree else
               "Finite N and the basis together do not reach the converged value: the deficit is not explained."))


def _strong_dissipation_text(xrows, rows):
    """What the kappa*, mu* deficits of the strongly dissipative grid points are made of: the K = 3 -> 4 step
    of the same trajectory (basis-4 reruns of grid points) and the finite-N series at the same point."""
    grid = {(int(r["dim"]), r["alpha"], int(r["seed"])): r for r in rows}
    twins = [(r4, grid[(int(r4["dim"]), r4["alpha"], int(r4["seed"]))]) for r4 in xrows
             if r4["series"] == "basis-4" and (int(r4["dim"]), r4["alpha"], int(r4["seed"])) in grid]
    if not twins:
        return ""
    same = all(r4["a2"] == g["a2"] and r4["zeta"] == g["zeta"] for r4, g in twins)
    moved = [f"{SYM[c]} at d = {int(g['dim'])}, α = {g['alpha']}: {r4['window_' + c]:.1f} instead of "
             f"{g['window_' + c]:.1f}" for r4, g in twins for c in COEFFS if r4["window_" + c] != g["window_" + c]]
    out = ["**Strong dissipation: the basis remainder.** The grid points rerun with K = 4 (same seed"
           + (": the same trajectory, a2 and ζ* equal the grid's to the last bit" if same else "") + "). The "
           "K = 1, 2, 3, 4 values are those of the rerun, all at the rerun's integration window, so the steps between "
           "them are free of noise; "
           + ("the window is found from the K = 4 integrand, which moves it for " + "; ".join(moved)
              + " (there the K = 3 value differs from the grid's by that window shift). " if moved else
              "the windows are the grid's, so the K = 3 values are the grid's. ")
           + "Deficit = (K = 3 value − converged) in % and in σ of the grid point; step = value at K / value at "
           "K − 1, minus 1; left = (K = 4 value − converged)/σ.", "",
           "| d | α | coefficient | K = 1, 2, 3, 4 | converged | deficit (K = 3) | step 3 → 4 | step 2 → 3 | left (K = 4) |",
           "|---|---|---|---|---|---|---|---|---|"]
    for r4, g in sorted(twins, key=lambda t: (-int(t[0]["dim"]), -t[0]["alpha"])):
        bc = r4["basis_check"]
        for c in COEFFS:
            conv, sig = g["converged"][c], g[c + "_err"]
            k3, k4, k2 = bc["3"][c], bc["4"][c], bc["2"][c]
            out.append(f"| {int(g['dim'])} | {g['alpha']} | {SYM[c]} | " + ", ".join(f"{bc[k][c]:.4f}" for k in sorted(bc))
                       + f" | {conv:.4f} | {k3 / conv - 1:+.2%} ({fmt_z((k3 - conv) / sig)} σ) | {k4 / k3 - 1:+.2%} | "
                       f"{k3 / k2 - 1:+.2%} | {fmt_z((k4 - conv) / sig)} |")
    return "\n".join(out)


def _band_x(vals):
    return f"{min(vals):.2f}–{max(vals):.2f}"


def finite_n_text(nrows, rows, xrows=()):
    L = []
    w = L.append
    w("### Finite-N bias of η* at α = 0.5, d = 3")
    w("")
    if not nrows:
        w(f"(not run yet: `{RUN_N_CMD}`)")
        return "\n".join(L)
    f = FINITE_N
    conv = nrows[0]["converged"]["eta"]
    g = next((r for r in rows if int(r["dim"]) == 3 and r["alpha"] == 0.5), None)
    w(f"{f['replicas']} replicas per N, equal collisions per replica (N × collisions per particle = "
      f"{f['particle_collisions']:.0e}), seeds {f['seed']} + index; otherwise the grid's settings. Converged "
      f"η* = {conv:.4f} (`granular_transport.transport(0.5, dim=3).eta`).")
    w("")
    w("| N | collisions per particle | η* | (η* − converged)/σ | κ* | a2 | run_too_short |")
    w("|---|---|---|---|---|---|---|")
    for r in sorted(nrows, key=lambda r: r["particles"]):
        w(f"| {int(r['particles'])} | {r['requested_collisions']:.0f} | {r['eta']:.4f} ± {r['eta_err']:.4f} | "
          f"{fmt_z((r['eta'] - conv) / r['eta_err'])} | {r['kappa']:.4f} ± {r['kappa_err']:.4f} | {r['a2']:.4f} | "
          f"{bool(r['run_too_short'])} |")
    w("")
    if len(nrows) >= 3:
        a, da, b, db, chi2, dof = fit_finite_n(nrows)
        w(f"Weighted fit η* = a + b/N: **a = {a:.4f} ± {da:.4f}** (extrapolated to N → ∞), b = {b:.1f} ± {db:.1f}, "
          f"χ² = {chi2:.1f} for {dof} degrees of freedom. Against the converged {conv:.4f}: "
          f"{fmt_z((a - conv) / da)} σ ({(a - conv) / conv:+.2%}).")
        w("")
        errs = sorted(nrows, key=lambda r: r["particles"])
        w(f"**Reading.** η* approaches the converged value from below as b/N with b = {b:.1f} ± {db:.1f}: "
          f"{b / 1000 / conv:+.2%} at N = 1000 and {b / 250 / conv:+.2%} at N = 250, and the extrapolation to "
          f"N → ∞ agrees with the converged solver. At equal total collisions the error bar grows like N^(1/2) "
          f"(the noise is per particle, and the scaled run time per replica falls as 1/N): "
          + ", ".join(f"σ = {r['eta_err']:.4f} at N = {int(r['particles'])}" for r in errs)
          + "; so the bias is measured best with small N, and N = 1000 is the efficient choice for the grid.")
        if g is not None:
            inel = [r for r in rows if r["alpha"] < 1.0]
            zs = [(r["eta"] - r["converged"]["eta"]) / r["eta_err"] for r in inel]
            w("")
            w(f"The grid point (N = 1000, 16 replicas, seed {g['seed']}) has η* = {g['eta']:.4f} ± {g['eta_err']:.4f}, "
              f"{fmt_z((g['eta'] - conv) / g['eta_err'])} σ from the converged value; the fit predicts "
              f"{a + b / 1000:.4f} at N = 1000. Over the {len(zs)} inelastic grid points the mean of "
              f"(η* − converged)/σ is {np.mean(zs):+.2f}; a bias b/N with this b is "
              f"{b / 1000 / g['eta_err']:+.2f} σ at N = 1000 (error bar of this point)"
              + (": the grid's excess of negative η* deviations is of the size of this finite-N bias."
                 if abs(np.mean(zs) - b / 1000 / g["eta_err"]) <= 1.0 else
                 ": the grid's excess of negative η* deviations is larger than this finite-N bias; it comes from "
                 "the strongly dissipative points, where the bias is larger"
                 + "".join(f" (b = {f['eta'][2]:.1f} ± {f['eta'][3]:.1f} at d = {d}, α = {a}; further runs)"
                           for (d, a), f in strong_finite_n(xrows, rows).items()) + "."))
    w("")
    w("![eta* against 1/N](figures/validation_transport_finite_n.png)")
    return "\n".join(L)


def extra_text(xrows, rows, nrows=()):
    b3 = fit_finite_n(nrows)[2] if len(nrows) >= 3 else None
    L = []
    w = L.append
    w("### Further runs: finite N, a second run at α = 0.5, and the basis at strong dissipation")
    w("")
    if not xrows:
        w(f"(not run yet: `{RUN_X_CMD}`)")
        return "\n".join(L)
    grid = {(int(r["dim"]), r["alpha"]): r for r in rows}
    w("Same settings as the grid except N, the collisions per particle, the seed or the basis; z against the "
      "converged value (PA for d = 3 at α = 1 does not occur here). \"finite-N\": equal collisions per replica "
      "as the grid point at N = 1000 (N × collisions per particle: 3·10⁷ at α ≥ 0.5, 2.4·10⁸ at d = 3, α = 0.1, "
      "4.7·10⁸ at d = 2, α = 0.2); "
      "\"long\": 120000 collisions per particle, an independent second run of the grid point (other seed); "
      "\"basis-4\": a run again with the time-origin basis K = 4 and the seed of the long run or grid point "
      "it repeats (the same trajectory).")
    w("")
    w("| series | d | α | N | collisions per particle | seed | η* | z | κ* | z | μ* | z | run_too_short |")
    w("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in [r for r in xrows if r["series"] != "short"]:
        cells = []
        for c in COEFFS:
            ref = r["converged"][c]
            rel = rel_err(r, c)
            cells += [f"{r[c]:.4f} ± {r[c + '_err']:.4f}" + (f" ({rel:.1%})" if np.isfinite(rel) else ""),
                      fmt_z((r[c] - ref) / r[c + "_err"])]
        w(f"| {r['series']} | {int(r['dim'])} | {r['alpha']} | {int(r['particles'])} | {r['requested_collisions']:.0f} | "
          f"{r['seed']} | " + " | ".join(cells) + f" | {bool(r['run_too_short'])} |")
    w("")
    for d, a in sorted({(int(r["dim"]), r["alpha"]) for r in xrows if r["series"] == "finite-N"}, reverse=True):
        pts = [r for r in xrows if r["series"] == "finite-N" and int(r["dim"]) == d and r["alpha"] == a]
        if (d, a) in grid:
            pts = pts + [grid[(d, a)]]
        if len(pts) >= 3:
            A, dA, B, dB, chi2, dof = fit_finite_n(pts)
            conv = pts[0]["converged"]["eta"]
            w(f"- d = {d}, α = {a}: η* at N = " + ", ".join(f"{int(r['particles'])}: {r['eta']:.4f} ± {r['eta_err']:.4f}"
                                                             for r in sorted(pts, key=lambda r: r["particles"]))
              + f" (N = 1000: the grid point); fit a + b/N: a = {A:.4f} ± {dA:.4f}, b = {B:.1f} ± {dB:.1f}, χ² = "
              f"{chi2:.1f} ({dof} d.o.f.); converged {conv:.4f}, a − converged = {fmt_z((A - conv) / dA)} σ."
              + (f" With b fixed to the d = 3, α = 0.5 value ({b3:.1f}), converged + b/N is "
                 + ", ".join(f"{conv + b3 / r['particles']:.4f} ({fmt_z((r['eta'] - conv - b3 / r['particles']) / r['eta_err'])} σ)"
                             for r in sorted(pts, key=lambda r: r["particles"])) + " at these N." if b3 is not None else "")
              + " " + _finite_n_fit_text(pts, "kappa") + (" " + _finite_n_fit_text(pts, "mu") if a < 1 else ""))
    dist = replica_distribution_text(xrows, rows)
    if dist:
        w(dist)
        w("")
        w("**Reading (several runs of one point).** Where the single-replica estimates are strongly right-skewed "
          "(κ*, μ* at N = 4000 above; η* is not), a run of 16 replicas usually misses the rare large values: its "
          "value comes out low and its jackknife bar too small, and the runs that catch one come out high with a "
          "large bar, hence the positive correlation of value and error bar and χ² above the degrees of freedom. "
          "An inverse-variance weighted mean or fit then leans on the low runs. So several runs at one N are "
          "averaged without weights (error from their scatter, or from their bars if larger) before the 1/N fit. "
          "The skewness falls with the scaled run time of a replica: at equal collisions per replica a replica of "
          "N = 250 runs 16 times as long as one of N = 4000.")
        w("")
    for r in xrows:
        if r["series"] != "long" or (int(r["dim"]), r["alpha"]) not in grid:
            continue
        g = grid[(int(r["dim"]), r["alpha"])]
        ratio = {c: r[c + "_err"] / g[c + "_err"] for c in COEFFS}
        met = [SYM[c] for c in COEFFS if target_met(r, c)]
        w(f"- long, d = {int(r['dim'])}, α = {r['alpha']}: error bars "
          + ", ".join(f"{SYM[c]} {ratio[c]:.2f}" for c in COEFFS)
          + f" times the grid point's (expected ({g['requested_collisions']:.0f}/{r['requested_collisions']:.0f})^(1/2) = "
          f"{(g['requested_collisions'] / r['requested_collisions']) ** 0.5:.2f}); targets met: "
          f"{', '.join(met) if met else 'none'}. "
          f"κ* = {r['kappa']:.4f} ± {r['kappa_err']:.4f} is {r['kappa'] / r['converged']['kappa'] - 1:+.1%} "
          f"({fmt_z((r['kappa'] - r['converged']['kappa']) / r['kappa_err'])} σ) from the converged value; with three "
          f"instead of four 1/e lags {r['window_scan']['3']['kappa']['value']:.4f} ± "
          f"{r['window_scan']['3']['kappa']['err']:.4f} "
          f"({fmt_z((r['window_scan']['3']['kappa']['value'] - r['converged']['kappa']) / r['window_scan']['3']['kappa']['err'])} σ), "
          f"and K = 2 → 3 changes it by {r['basis_check']['3']['kappa'] / r['basis_check']['2']['kappa'] - 1:+.1%}.")
    for r4 in [r for r in xrows if r["series"] == "basis-4"]:
        twin = next((r for r in list(xrows) + list(rows) if r.get("series") in ("long", None)
                     and r["seed"] == r4["seed"] and int(r["dim"]) == int(r4["dim"]) and r["alpha"] == r4["alpha"]), None)
        if twin is not None and twin.get("series") is None:
            continue  # a rerun of a grid point: in the strong-dissipation table below
        bc = r4["basis_check"]
        same = twin is not None and abs(bc["3"]["kappa"] - twin["kappa"]) < 1e-12
        w(f"- basis K = 4, d = {int(r4['dim'])}, α = {r4['alpha']} (the long run's seed"
          + ("; its K = 3 value equals the long run's, so the trajectory is the same and the K dependence "
             "below is free of noise" if same else "") + "): κ* for K = 1, 2, 3, 4 = "
          + ", ".join(f"{bc[k]['kappa']:.4f}" for k in sorted(bc)) + f" (converged {r4['converged']['kappa']:.4f}); "
          f"η* = " + ", ".join(f"{bc[k]['eta']:.4f}" for k in sorted(bc))
          + f" (converged {r4['converged']['eta']:.4f}).")
    strong = _strong_dissipation_text(xrows, rows)
    if strong:
        w("")
        w(strong)
    longs = [r for r in xrows if r["series"] == "long"]
    if longs:
        r4 = next((r for r in xrows if r["series"] == "basis-4" and r["alpha"] == 0.5), None)
        step = (f"the K = 4 rerun of the 2D run (same trajectory) moves κ* by only "
                f"{r4['basis_check']['4']['kappa'] / r4['basis_check']['3']['kappa'] - 1:+.2%}, so the basis "
                "remainder is excluded; " if r4 is not None else "the last basis step is smaller than the deficit; ")
        w("")
        w("**κ* at α = 0.5, all runs at N = 1000.** Weighted mean of κ*/κ*_converged − 1 over the grid point "
          "and the long run: "
          + "; ".join(_kappa_mean_text(d, [grid[(d, 0.5)]] + [r for r in longs if int(r["dim"]) == d])
                      for d in (3, 2) if (d, 0.5) in grid)
          + ". The K = 2 → 3 step moves κ* by " + ", ".join(
              f"{r['basis_check']['3']['kappa'] / r['basis_check']['2']['kappa'] - 1:+.1%} (d = {int(r['dim'])})"
              for r in longs) + "; " + step + "the finite-N shift of a2 moves κ* by about 0.2 % (dsmc.md 6.4).")
    short = [r for r in xrows if r["series"] == "short"]
    if short:
        w("")
        w("**Short runs** (α = 1, d = 3, N = 1000; the `run_too_short` flag of dsmc.md 6.4, against Pekeris–Alterman):")
        w("")
        w("| collisions per particle | replicas | windows per replica | η* | z (PA) | κ* | z (PA) | "
          "jackknife / a-priori error (η*, κ*) | run_too_short |")
        w("|---|---|---|---|---|---|---|---|---|")
        srt = sorted(short, key=lambda r: (r["requested_collisions"], -r["replicas"]))
        zmax = max(max(abs(r["eta"] - PA["eta"]) / r["eta_err"], abs(r["kappa"] - PA["kappa"]) / r["kappa_err"])
                   for r in srt)
        ratios = [x for r in srt for x in (r["error_ratio_eta"], r["error_ratio_kappa"])]
        for r in srt:
            w(f"| {r['requested_collisions']:.0f} | {int(r['replicas'])} | {r['windows_per_replica']:.0f} | "
              f"{r['eta']:.4f} ± {r['eta_err']:.4f} | {fmt_z((r['eta'] - PA['eta']) / r['eta_err'])} | "
              f"{r['kappa']:.4f} ± {r['kappa_err']:.4f} | {fmt_z((r['kappa'] - PA['kappa']) / r['kappa_err'])} | "
              f"{r['error_ratio_eta']:.2f}, {r['error_ratio_kappa']:.2f} | {bool(r['run_too_short'])} |")
        w("")
        w(f"Every short run is flagged (fewer than {dsmc.green_kubo.MIN_WINDOWS_PER_REPLICA:.0f} windows per "
          f"replica). In these runs the values are still within {zmax:.1f} σ of Pekeris–Alterman and the jackknife "
          f"errors agree with the a-priori estimate (ratios {min(ratios):.2f}–{max(ratios):.2f}): with this "
          "analysis a short run gives a large, honest error bar rather than a biased value with a small one, and "
          f"the windows criterion is a conservative margin (the grid runs span "
          f"{min(r['windows_per_replica'] for r in rows) / dsmc.green_kubo.MIN_WINDOWS_PER_REPLICA:.0f} times the "
          "threshold or more), not a measured onset of bias.")
    return "\n".join(L)


def write_section(text, path=DOC):
    with open(path, encoding="utf-8") as fh:
        doc = fh.read()
    if BEGIN in doc:
        head, rest = doc.split(BEGIN, 1)
        tail = rest.split(END, 1)[1] if END in rest else ""
        doc = head + text + tail
    else:
        doc = doc.rstrip("\n") + "\n\n" + text + "\n"
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(doc)


# ----------------------------------------------------------------------------- figures

def make_figure(rows, path=FIG):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    alpha = np.linspace(0.0, 1.0, 101)
    fig, axes = plt.subplots(2, 3, figsize=(12, 6.5), sharex=True)
    colors = {3: "C0", 2: "C3"}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        th = {(d, m): gt.transport(alpha, d) if m == "converged" else gt.transport(alpha, d, method=m)
              for d in (2, 3) for m in ("converged", "first-sonine", "modified-sonine")}
    for j, c in enumerate(COEFFS):
        ax, az = axes[0, j], axes[1, j]
        for d in (3, 2):
            col = colors[d]
            ax.plot(alpha, getattr(th[(d, "converged")], c), color=col, lw=1.2, label=f"converged, d = {d}")
            ax.plot(alpha, getattr(th[(d, "first-sonine")], c), color=col, ls=":", lw=1, label=f"first Sonine, d = {d}")
            ax.plot(alpha, getattr(th[(d, "modified-sonine")], c), color=col, ls="--", lw=1,
                    label=f"modified Sonine, d = {d}")
            rr = [r for r in rows if int(r["dim"]) == d]
            a = np.array([r["alpha"] for r in rr])
            ax.errorbar(a, [r[c] for r in rr], yerr=[r[c + "_err"] for r in rr], fmt="o", ms=3.5, color=col,
                        zorder=5, label=f"DSMC Green–Kubo, d = {d}")
            off = 0.008 if d == 3 else -0.008
            for key, mk in (("converged", "o"), ("first-sonine", "v"), ("modified-sonine", "s")):
                z = [(r[c] - (reference(r, c)[0] if key == "converged" else r[key][c])) / r[c + "_err"] for r in rr]
                az.plot(a + off, np.clip(z, -12, 12), mk, ms=4, color=col, mfc="none" if key != "converged" else col,
                        label=f"{key}, d = {d}")
        az.axhspan(-2, 2, color="0.85", zorder=0)
        az.set_ylim(-12.5, 12.5)
        az.set_xlabel("restitution coefficient α")
        az.set_ylabel(f"(DSMC − theory)/σ, {SYM[c]}")
        ax.set_ylabel(SYM[c])
        ax.grid(alpha=0.3)
        az.grid(alpha=0.3)
    axes[0, 1].set_ylim(0.8, 3.2)
    axes[0, 2].set_ylim(-0.2, 2.8)
    axes[0, 0].legend(fontsize=6.5, ncol=2)
    axes[1, 0].legend(fontsize=6.5, ncol=2, title="theory (clipped at ±12)", title_fontsize=6.5)
    fig.suptitle("Green–Kubo DSMC (N = 1000 × 16 replicas, 3·10⁴–6.7·10⁵ collisions per particle) against the "
                 "converged solver (PA at α = 1, d = 3), first and modified Sonine", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def make_finite_n_figure(nrows, path=FIG_N):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    conv = nrows[0]["converged"]["eta"]
    fig, ax = plt.subplots(figsize=(5, 3.6))
    x = np.array([1.0 / r["particles"] for r in nrows])
    ax.errorbar(x, [r["eta"] for r in nrows], yerr=[r["eta_err"] for r in nrows], fmt="o", color="C0",
                label="DSMC Green–Kubo")
    if len(nrows) >= 3:
        a, da, b, db, _, _ = fit_finite_n(nrows)
        xx = np.linspace(0, x.max() * 1.05, 50)
        ax.plot(xx, a + b * xx, color="C0", lw=1, label=f"fit a + b/N, a = {a:.4f} ± {da:.4f}")
        ax.errorbar([0], [a], yerr=[da], fmt="s", color="C0", mfc="none")
    ax.axhline(conv, color="k", lw=1, label=f"converged {conv:.4f}")
    ax.set_xlabel("1/N")
    ax.set_ylabel("η*  (α = 0.5, d = 3)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--run", action="store_true", help="run the grid points missing from the JSON file")
    p.add_argument("--run-finite-n", action="store_true", help="run the N series points missing from its JSON file")
    p.add_argument("--run-extra", action="store_true", help="run the EXTRA points missing from their JSON file")
    p.add_argument("--workers", type=int, default=None, help="threads (default: all cores)")
    p.add_argument("--from-npz", default=None, help="rebuild the grid JSON from accumulators saved in this directory")
    p.add_argument("--timing", default=None, help="with --from-npz: JSON lines of the original run (wall/CPU times)")
    p.add_argument("--data", default=DATA)
    p.add_argument("--data-finite-n", default=DATA_N)
    p.add_argument("--data-extra", default=DATA_X)
    p.add_argument("--no-render", action="store_true")
    args = p.parse_args(argv)
    if args.from_npz:
        from_npz(args.from_npz, args.data, args.timing)
    if args.run:
        run_grid(args.data, args.workers)
    if args.run_finite_n:
        run_finite_n(args.data_finite_n, args.workers)
    if args.run_extra:
        run_extra(args.data_extra, args.workers)
    if args.no_render:
        return 0
    rows = load(args.data)
    nrows = load(args.data_finite_n) if os.path.exists(args.data_finite_n) else []
    xrows = load(args.data_extra) if os.path.exists(args.data_extra) else []
    order = {pt: i for i, pt in enumerate(GRID)}
    rows.sort(key=lambda r: order[(int(r["dim"]), r["alpha"])])
    write_section(render(rows, nrows, xrows))
    make_figure(rows)
    if nrows:
        make_finite_n_figure(sorted(nrows, key=lambda r: r["particles"]))
    print(f"wrote {DOC}, {FIG}" + (f", {FIG_N}" if nrows else ""), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
