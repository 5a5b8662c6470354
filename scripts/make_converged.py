"""Generate the shipped, certified representation of the converged solution (method ``"converged"``).

For d = 2 and 3 the radial solver (:mod:`granular_transport.ce.radial`,
:mod:`granular_transport.cooling_state.radial`) is run at resolution ``--level`` (default 3) at the
``--nodes`` Chebyshev points of the first kind on [0, 1]; each quantity, divided by the factor that
makes it vanish at alpha = 1 (``FACTORS``), is interpolated there by a Chebyshev series in
t = 2 alpha - 1, and the series is cut where its tail is negligible (``fit``).  The certificate is
the largest deviation of the series from fresh radial solves at the ``CHECK`` alpha values (none of
them a node: dense near 0, near 1 and around the a2 zero crossing near 0.707), stored with the data;
the envelope of the solver's own error estimate over alpha bins is stored too.

Usage::

    python scripts/make_converged.py solve --dim 3        # radial solves -> .converged_work/ (resumable)
    python scripts/make_converged.py fit                  # series + certificate -> the data file
    python scripts/make_converged.py --check              # regenerate everything, compare with the file
                                                          # (about 25 min: one process per dimension)

``solve`` is the expensive part (about 0.6 s per alpha value per dimension at level 3; two
processes, one per dimension, use both cores).  ``fit`` only reads the solves.  ``--check`` solves
everything again into a fresh work directory, fits, and compares the result with the shipped file.
"""
import argparse
import datetime
import json
import os
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, ROOT)

OUT = os.path.join(ROOT, "granular_transport", "data", "converged.json")
WORK = os.path.join(ROOT, ".converged_work")
LEVEL = 3
NODES = 80
SEED = 20261216
#: Check alpha sets: (count, lo, hi), uniform random in [lo, hi] with SEED; alpha = 0 and 1 are added.
CHECK = ((700, 0.0, 1.0), (400, 0.0, 0.03), (400, 0.97, 1.0), (500, 0.66, 0.76))
#: Speed at which the local tail slope A(c) = -d ln phi/dc is reported.
TAIL_C = 5.0
#: Quantity -> the factor it is divided by before the fit (its exact zero at alpha = 1).
FACTORS = {"eta": "1", "kappa": "1", "mu": "1-alpha", "zeta": "1-alpha^2", "a2": "1-alpha",
           "a3": "1-alpha", "tail_slope": "1"}
TRANSPORT = ("eta", "kappa", "mu")
HCS = ("zeta", "a2", "a3", "tail_slope")
#: Number of equal alpha bins of the stored envelope of the solver's error estimate.
BINS = 50
#: The tail of a series is cut where the dropped coefficients sum to at most CUT * max|g| (a third of
#: the 1e-7 relative target; the solver's own round-off noise from one alpha to the next is about
#: 1e-9 relative).  Measured: CUT = 1e-8 gives certificates up to 0.12 of the target at up to degree 57,
#: 3e-8 up to 0.29 at up to degree 44 (d = 3: 20 basis functions for eta, kappa, mu, zeta, a2 instead of
#: 30, which is what the evaluation of 10^6 alpha values costs).
CUT = 3e-8
#: A tighter cut for a2 and a3, whose target is absolute (1e-9 around the zero crossing of a2).
CUT_HCS = 3e-9
#: The accuracy targets: a deviation at most max(TARGET_REL |value|, TARGET_ABS).
TARGET_REL, TARGET_ABS = 1e-7, 1e-9


def factor(name, alpha):
    alpha = np.asarray(alpha, dtype=float)
    return {"1": np.ones_like(alpha), "1-alpha": 1.0 - alpha, "1-alpha^2": 1.0 - alpha * alpha}[name]


def nodes(n=NODES):
    """Chebyshev points of the first kind on [0, 1] (no endpoint), ascending."""
    return np.sort(0.5 * (1.0 + np.cos(np.pi * (np.arange(n) + 0.5) / n)))


def check_alphas():
    rng = np.random.default_rng(SEED)
    parts = [np.array([0.0, 1.0])] + [rng.uniform(lo, hi, k) for k, lo, hi in CHECK]
    return np.sort(np.concatenate(parts))


def solve_chunk(alphas, dim, level, t0=None):
    """Radial solves at ``alphas`` (list of float): dict of lists (values, errors, theta, residual)."""
    from granular_transport.ce.radial import transport_radial_many
    from granular_transport.cooling_state.radial import hcs_radial

    t0 = time.perf_counter() if t0 is None else t0
    tr = transport_radial_many(alphas, dim, resolution=level)
    rows = {k: [] for k in ("alpha", "theta", "residual", "seconds")}
    for a, r in zip(alphas, tr):
        h = hcs_radial(a, dim=dim, resolution=level, tail_c=TAIL_C, n_grid=2)
        rows["alpha"].append(a)
        for q in TRANSPORT:
            rows.setdefault(q, []).append(getattr(r, q))
            rows.setdefault(q + "_err", []).append(getattr(r, q + "_err"))
        for q in HCS:
            rows.setdefault(q, []).append(getattr(h, q))
            rows.setdefault(q + "_err", []).append(getattr(h, q + "_err"))
        rows["theta"].append(h.metadata["_theta"])
        rows["residual"].append(max(r.metadata["hcs_residual"], h.metadata["max_residual"]))
        rows["seconds"].append(time.perf_counter() - t0)
    return rows


def solve_fresh(alphas, dim, level):
    """Fresh radial solves (for the tests): dict quantity -> array."""
    return {k: np.asarray(v, dtype=float) for k, v in solve_chunk([float(a) for a in alphas], dim, level).items()}


def solve(alphas, dim, level, path, chunk=16):
    """Radial solves at ``alphas``, appended chunk by chunk to the npz ``path`` (resumable)."""
    done = dict(np.load(path)) if os.path.exists(path) else {}
    have = set(done.get("alpha", np.array([])).tolist())
    todo = [float(a) for a in alphas if float(a) not in have]
    t0 = time.perf_counter()
    for i in range(0, len(todo), chunk):
        rows = solve_chunk(todo[i:i + chunk], dim, level, t0)
        for k, v in rows.items():
            v = np.asarray(v, dtype=float)
            done[k] = np.concatenate([done[k], v]) if k in done else v
        np.savez(path + ".tmp.npz", **done)
        os.replace(path + ".tmp.npz", path)
        print(f"d={dim}: {len(done['alpha'])} solved, {time.perf_counter() - t0:.0f} s", flush=True)
    return {k: np.asarray(v) for k, v in done.items()}

def series(alpha_nodes, g, cut):
    """Chebyshev interpolant of g at the nodes in t = 2 alpha - 1, cut after the smallest degree whose
    dropped coefficients sum to at most ``cut`` * max|g| (a bound on the truncation change)."""
    from numpy.polynomial import chebyshev as C

    c = C.chebfit(2.0 * alpha_nodes - 1.0, g, len(alpha_nodes) - 1)
    tail = np.concatenate([np.cumsum(np.abs(c[::-1]))[::-1][1:], [0.0]])
    deg = int(np.argmax(tail <= cut * np.abs(g).max()))
    return c[:deg + 1]


def cut_for(quantity, cut=CUT):
    """The cut of the series of ``quantity`` (a2, a3: CUT_HCS)."""
    return min(cut, CUT_HCS) if quantity in ("a2", "a3") else cut


def evaluate(entry, alpha):
    """Value of one fitted quantity (the data file's form): offset + factor(alpha) * series(2 alpha - 1)."""
    from numpy.polynomial import chebyshev as C

    alpha = np.asarray(alpha, dtype=float)
    return entry["offset"] + factor(entry["factor"], alpha) * C.chebval(2.0 * alpha - 1.0, np.array(entry["coef"]))


def bin_max(alpha, v, bins=BINS):
    idx = np.minimum((np.asarray(alpha) * bins).astype(int), bins - 1)
    out = np.zeros(bins)
    np.maximum.at(out, idx, v)
    return out


def fit_dim(nd, ck, one, cut):
    """Series, certificate and error envelope of every quantity for one dimension."""
    out = {}
    a_n, a_c = nd["alpha"], ck["alpha"]
    for q, fac in FACTORS.items():
        # the solver's own value at alpha = 1 (its discretisation error; round-off below 1e-13 is dropped, so
        # that zeta* is exactly 0 at alpha = 1)
        off = 0.0 if fac == "1" or abs(one[q]) < 1e-13 else float(one[q])
        g = (nd[q] - off) / factor(fac, a_n)
        entry = {"factor": fac, "offset": off, "coef": series(a_n, g, cut_for(q, cut)).tolist()}
        dev = np.abs(evaluate(entry, a_c) - ck[q])
        scale = np.abs(ck[q])
        rel = np.where(scale > 0, dev / np.where(scale > 0, scale, 1.0), np.inf)
        small = scale < 1e-6  # near a zero the relative deviation means nothing: report absolute
        i = int(np.argmax(np.where(small, 0.0, rel)))
        j = int(np.argmax(dev))
        entry["certificate"] = {
            "max_abs": float(dev.max()), "alpha_of_max_abs": float(a_c[j]),
            "max_rel": float(rel[~small].max()), "alpha_of_max_rel": float(a_c[i]),
            "max_abs_where_small": float(dev[small].max()) if small.any() else 0.0,
            "max_target_ratio": float(np.max(dev / np.maximum(TARGET_REL * scale, TARGET_ABS))),
            "bins_abs": bin_max(a_c, dev).tolist(),
        }
        env = np.concatenate([nd[q + "_err"], ck[q + "_err"]])
        entry["solver_err_bins"] = bin_max(np.concatenate([a_n, a_c]), env).tolist()
        entry["node_values"] = nd[q].tolist()
        out[q] = entry
    return out


def fit_distribution(nd, ck, cmax):
    """Interpolants of the coefficients theta_q(alpha) of w = -ln phi, and their certificate.

    Interpolation is linear, so w(alpha, c) of the interpolated theta is the interpolant of
    alpha -> w(alpha, c) at every speed c: smooth where phi matters (c <= 5) and noisy only in the far
    tail, where the solver leaves w poorly determined (phi below 1e-20); the certificate says how much.
    """
    from numpy.polynomial import chebyshev as C

    from granular_transport.cooling_state.radial import log_density

    t = 2.0 * nd["alpha"] - 1.0
    coef = np.array([C.chebfit(t, nd["theta"][:, q], len(t) - 1) for q in range(nd["theta"].shape[1])])
    theta_c = np.array([C.chebval(2.0 * ck["alpha"] - 1.0, coef[q]) for q in range(coef.shape[0])]).T
    out = {"coef": coef.tolist(), "cmax": float(cmax), "certificate": {}}
    for lo, hi in ((0.0, 2.0), (2.0, 3.0), (3.0, 4.0), (4.0, 5.0), (5.0, 7.0), (7.0, float(cmax))):
        c = np.linspace(lo, hi, 101)
        dw = np.abs(log_density(theta_c, c, cmax) - log_density(ck["theta"], c, cmax))
        out["certificate"][f"max_abs_w_c{lo:g}_{hi:g}"] = float(dw.max())
    return out


def load_work(work, dim):
    p_nodes, p_check = work_paths(work, dim)
    nd, ck = dict(np.load(p_nodes)), dict(np.load(p_check))
    o = np.argsort(nd["alpha"]); nd = {k: v[o] for k, v in nd.items()}
    o = np.argsort(ck["alpha"]); ck = {k: v[o] for k, v in ck.items()}
    return nd, ck


def build(args, work):
    from granular_transport import __version__

    data = {"format": 1, "generated_by": "scripts/make_converged.py",
            "command": "python scripts/make_converged.py solve && python scripts/make_converged.py fit",
            "package_version": __version__, "date": datetime.date.today().isoformat(),
            "parameters": {"level": args.level, "nodes": args.nodes, "seed": SEED, "check": CHECK,
                           "tail_c": TAIL_C, "bins": BINS, "cut": CUT, "cut_hcs": CUT_HCS, "factors": FACTORS,
                           "target_rel": TARGET_REL, "target_abs": TARGET_ABS},
            "dims": {}}
    seconds = 0.0
    for dim in (2, 3):
        nd, ck = load_work(work, dim)
        one = {k: v[-1] for k, v in ck.items()}
        assert one["alpha"] == 1.0, "the check set must contain alpha = 1"
        from granular_transport.cooling_state.radial import RESOLUTIONS

        cmax = RESOLUTIONS[dim][args.level][2]
        data["dims"][str(dim)] = {"node_alpha": nd["alpha"].tolist(), "check_alpha": ck["alpha"].tolist(),
                                  "quantities": fit_dim(nd, ck, one, CUT),
                                  "distribution": fit_distribution(nd, ck, cmax),
                                  "max_solver_residual": float(max(nd["residual"].max(), ck["residual"].max()))}
        seconds += nd["seconds"][-1] + ck["seconds"][-1]
    data["solve_seconds"] = float(seconds)
    return data


DOC = os.path.join(ROOT, "docs", "accuracy.md")
FIGURE = os.path.join(ROOT, "docs", "figures", "converged_certificate.png")
BEGIN = "<!-- BEGIN converged certificate: written by scripts/make_converged.py fit; do not edit -->"
END = "<!-- END converged certificate -->"
CHECK_BEGIN = "<!-- BEGIN last --check run -->"
CHECK_END = "<!-- END last --check run -->"


def figure(work, data, path=FIGURE):
    """Deviation of the series from the fresh solves at every check value, and the solver's own estimate."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    for ax, dim in zip(axes, (2, 3)):
        nd, ck = load_work(work, dim)
        qs = data["dims"][str(dim)]["quantities"]
        for q, colour in zip(("eta", "kappa", "mu", "zeta", "a2", "a3"), plt.cm.tab10.colors):
            dev = np.abs(evaluate(qs[q], ck["alpha"]) - ck[q])
            scale = np.maximum(np.abs(ck[q]), 1e-3 * np.abs(ck[q]).max())
            ax.semilogy(ck["alpha"], np.maximum(dev / scale, 1e-17), ".", ms=2, color=colour, label=q)
            ax.semilogy(ck["alpha"], ck[q + "_err"] / scale, "-", lw=0.6, color=colour, alpha=0.5)
        ax.axhline(1e-7, color="k", ls="--", lw=0.8)
        ax.set_xlabel("alpha")
        ax.set_title(f"d = {dim}")
    axes[0].set_ylabel("relative deviation (|value| floored at 1e-3 of its maximum)")
    axes[0].legend(ncol=3, fontsize=8, markerscale=4)
    fig.suptitle("dots: |series - fresh radial solve| / |value| at the check values; lines: the solver's own error "
                 "estimate; dashed: the 1e-7 target", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def markdown(data):
    """The certificate block of docs/accuracy.md."""
    p = data["parameters"]
    n_check = {d: len(data["dims"][d]["check_alpha"]) for d in ("2", "3")}
    L = [BEGIN, "", "## 7. The converged default: certificate of the shipped series", "",
         f"The default method `converged` evaluates Chebyshev series in 2α − 1 fitted to the radial solver at level "
         f"{p['level']} at {p['nodes']} Chebyshev points of the first kind (`scripts/make_converged.py`, data "
         f"`granular_transport/data/converged.json`, generated {data['date']}, {data['solve_seconds'] / 60:.0f} min of "
         f"solves). Each series is cut after the degree where the dropped coefficients sum to at most "
         f"{p['cut']:g} of the quantity's largest value. The certificate is the largest deviation from fresh radial "
         f"solves at {n_check['2']} (d = 2) and {n_check['3']} (d = 3) check values of α that are not nodes: 700 "
         "uniform in [0, 1], 400 in [0, 0.03], 400 in [0.97, 1], 500 in [0.66, 0.76] (around the a2 zero crossing) "
         f"and α = 0, 1 (seed {p['seed']}). The error the library reports at α is the largest deviation in α's bin "
         f"(of {p['bins']}) plus the largest error estimate of the radial solver in the bin; "
         "`tests/test_converged.py` checks that it covers the level-4 solutions of `tests/data/radial_reference.json` "
         "and re-solves a random subset of the check values in every CI run.", "",
         "| d | quantity | degree | max deviation / max(1e-7 abs(value), 1e-9) | max relative deviation | at α | max absolute deviation | largest reported error |",
         "|---|---|---|---|---|---|---|---|"]
    for dim in ("2", "3"):
        for q, e in data["dims"][dim]["quantities"].items():
            c = e["certificate"]
            err = max(a + b for a, b in zip(c["bins_abs"], e["solver_err_bins"]))
            L.append(f"| {dim} | {q} | {len(e['coef']) - 1} | {c['max_target_ratio']:.2f} | {c['max_rel']:.1e} | "
                     f"{c['alpha_of_max_rel']:.4f} | {c['max_abs']:.1e} | {err:.1e} |")
    L += ["", "Targets: 1e-7 relative for η\\*, κ\\*, ζ\\*, μ\\* and 1e-9 absolute where μ\\*, ζ\\* vanish (α → 1) and "
          "for a2 near its zero. The tail slope (local −d ln φ/dc at c = 5) is determined by the solver only to its "
          "own resolution error (up to 0.4 in d = 2 near α = 0.8): its series follows the solver to the deviation "
          "shown, and its reported error includes that estimate.", "",
          "The distribution φ(c) = exp(−w(c)) of `hcs(alpha).phi(c)` interpolates the coefficients of w at the same "
          "nodes (no cut); largest |Δw| (= the relative error of φ) against the fresh solves, by range of c: " + "; ".join(
              f"d = {d}: " + ", ".join(f"{k.replace('max_abs_w_c', 'c in [').replace('_', ', ')}] {v:.1e}"
                                       for k, v in data["dims"][d]["distribution"]["certificate"].items())
              for d in ("2", "3")) + ". The largest values are near α ≈ 0.95–0.97, where φ(5) ~ 1e-11; beyond "
          "c = 5 (φ < 1e-7 at every α) the solver itself leaves w determined only to its resolution.", "",
          "![deviation of the series from fresh solves](figures/converged_certificate.png)", "", CHECK_BEGIN,
          "No `--check` run recorded yet.", CHECK_END, "", END]
    return "\n".join(L)


def write_block(text, begin, end, doc=DOC):
    """Replace the block from ``begin`` to ``end`` in ``doc`` (appended if absent)."""
    with open(doc, encoding="utf-8") as fh:
        page = fh.read()
    if begin in page and end in page:
        page = page[:page.index(begin)] + text + page[page.index(end) + len(end):]
    else:
        page = page.rstrip("\n") + "\n\n" + text + "\n"
    with open(doc, "w", encoding="utf-8") as fh:
        fh.write(page)


def cmd_fit(args):
    data = build(args, args.work)
    tmp = args.out + ".tmp"
    with open(tmp, "w") as fh:
        json.dump(data, fh, indent=None, separators=(",", ":"))
        fh.write("\n")
    os.replace(tmp, args.out)
    report(data)
    if args.out == OUT:
        figure(args.work, data)
        with open(DOC, encoding="utf-8") as fh:
            page = fh.read()
        old = page[page.index(CHECK_BEGIN):page.index(CHECK_END) + len(CHECK_END)] if CHECK_BEGIN in page else None
        block = markdown(data)
        if old:
            block = block[:block.index(CHECK_BEGIN)] + old + block[block.index(CHECK_END) + len(CHECK_END):]
        write_block(block, BEGIN, END)


def report(data):
    for dim, dd in data["dims"].items():
        print(f"d={dim} w = -ln phi: " + ", ".join(f"{k} {v:.1e}" for k, v in dd["distribution"]["certificate"].items()))
        for q, e in dd["quantities"].items():
            c = e["certificate"]
            print(f"d={dim} {q:10s} degree {len(e['coef']) - 1:2d}  target ratio {c['max_target_ratio']:.2f}  "
                  f"max rel {c['max_rel']:.2e} (alpha {c['alpha_of_max_rel']:.4f})"
                  f"  max abs {c['max_abs']:.2e}  abs where |value|<1e-6 {c['max_abs_where_small']:.2e}"
                  f"  solver err max {max(e['solver_err_bins']):.1e}")


def cmd_check(args):
    """Solve everything again in a fresh work directory, fit, and compare with the shipped file."""
    import tempfile

    t0 = time.perf_counter()
    work = tempfile.mkdtemp(prefix="converged_check_")
    ns = argparse.Namespace(level=LEVEL, nodes=NODES, work=work, dim=[2, 3], nodes_only=False)
    # one process per dimension, one thread each: both cores, and the solves are independent
    env = dict(os.environ, GRANULAR_TRANSPORT_THREADS="1")
    procs = [subprocess.Popen([sys.executable, os.path.abspath(__file__), "solve", "--dim", str(d), "--work", work,
                               "--level", str(LEVEL), "--nodes", str(NODES)], env=env) for d in (2, 3)]
    if any(p.wait() for p in procs):
        print("--check: a solve failed")
        return 1
    new = build(ns, work)
    with open(OUT) as fh:
        old = json.load(fh)
    worst = 0.0
    for dim in ("2", "3"):
        for q, e in old["dims"][dim]["quantities"].items():
            a = np.array(old["dims"][dim]["check_alpha"])
            diff = np.abs(evaluate(e, a) - evaluate(new["dims"][dim]["quantities"][q], a))
            worst = max(worst, float(diff.max() / max(np.abs(evaluate(e, a)).max(), 1e-300)))
    ok = worst < 1e-9
    line = (f"--check: largest change of a shipped series at the check points {worst:.2e} (relative to the "
            f"quantity's largest value); {'OK' if ok else 'FAILED'}; {time.perf_counter() - t0:.0f} s")
    print(line)
    report(new)
    write_block("\n".join([CHECK_BEGIN, f"Last `python scripts/make_converged.py --check` run: "
                                        f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC, "
                                        f"{time.perf_counter() - t0:.0f} s: every node and check value solved again "
                                        f"and the series refitted; {line[len('--check: '):]}.", CHECK_END]),
                CHECK_BEGIN, CHECK_END)
    return 0 if ok else 1


def work_paths(work, dim):
    return os.path.join(work, f"nodes_d{dim}.npz"), os.path.join(work, f"check_d{dim}.npz")


def cmd_solve(args):
    os.makedirs(args.work, exist_ok=True)
    for dim in args.dim:
        p_nodes, p_check = work_paths(args.work, dim)
        solve(nodes(args.nodes), dim, args.level, p_nodes)
        if not args.nodes_only:
            solve(check_alphas(), dim, args.level, p_check)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--check", action="store_true", help="regenerate everything and compare with the shipped file")
    sub = p.add_subparsers(dest="cmd")
    s = sub.add_parser("solve", help="radial solves at the nodes and check points")
    s.add_argument("--dim", type=int, nargs="+", default=[2, 3], choices=[2, 3])
    s.add_argument("--nodes-only", action="store_true")
    f = sub.add_parser("fit", help="fit the series and compute the certificate from the solves")
    for q in (s, f):
        q.add_argument("--level", type=int, default=LEVEL)
        q.add_argument("--nodes", type=int, default=NODES)
        q.add_argument("--work", default=WORK)
    f.add_argument("--out", default=OUT)
    args = p.parse_args(argv)
    if args.check:
        return cmd_check(args)
    if args.cmd == "solve":
        return cmd_solve(args)
    if args.cmd == "fit":
        return cmd_fit(args)
    p.print_help()
    return 2


if __name__ == "__main__":
    sys.exit(main())
