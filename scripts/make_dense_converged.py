"""Generate the shipped, certified dense (Enskog) response of the converged solution.

The dense coefficients at any packing fraction follow from a few functions of alpha
(:mod:`granular_transport.enskog.response`).  The dilute ones (zeta, a2, kappa0 = kappa*,
mu0 = mu*, eta0 = eta*) are the shipped converged series (``scripts/make_converged.py``); this
script ships the others (``ENTRIES``): for d = 2 and 3 the radial dense response
(:func:`granular_transport.enskog.radial_response.response_radial`) at resolution ``--level``
(default 3) at the Chebyshev points of ``make_converged.nodes``, interpolated by a Chebyshev series
in t = 2 alpha - 1 cut where its tail is below ``CUT`` of its largest value.  The certificate is
the largest deviation of the series from fresh solves at ``CHECK`` alpha values that are not nodes
(dense near 0 and 1), stored with the data together with the envelope of the solver's own error
estimate over alpha bins.

Usage::

    python scripts/make_dense_converged.py solve --dim 3     # -> .dense_work/ (resumable)
    python scripts/make_dense_converged.py fit               # series + certificate -> the data file
    python scripts/make_dense_converged.py --check           # regenerate all, compare with the file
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
sys.path.insert(0, HERE)

from make_converged import bin_max, nodes, series  # noqa: E402  (same folder)

OUT = os.path.join(ROOT, "granular_transport", "data", "dense_converged.json")
WORK = os.path.join(ROOT, ".dense_work")
LEVEL = 3
NODES = 64
SEED = 20261217
#: Check alpha sets: (count, lo, hi), uniform random with SEED; alpha = 0 and 1 are added.
CHECK = ((150, 0.0, 1.0), (40, 0.0, 0.03), (40, 0.97, 1.0))
#: The response entries shipped here (the dilute ones come from the converged series).
ENTRIES = ("kappa1", "tq0", "tq1", "mu_a", "mu_b", "mu_c", "tB0", "tBa", "tBb", "tBc", "eta1", "tp0", "tp1",
           "kc", "lc", "z10", "z11")
CUT = 1e-8
BINS = 50


def check_alphas():
    rng = np.random.default_rng(SEED)
    parts = [np.array([0.0, 1.0])] + [rng.uniform(lo, hi, k) for k, lo, hi in CHECK]
    return np.sort(np.concatenate(parts))


def solve(alphas, dim, level, path, chunk=8):
    """Radial dense responses at ``alphas``, appended chunk by chunk to the npz ``path`` (resumable)."""
    from granular_transport.ce.radial import comparison_specs, prepare
    from granular_transport.enskog.radial_response import response_radial

    done = dict(np.load(path)) if os.path.exists(path) else {}
    have = set(done.get("alpha", np.array([])).tolist())
    todo = [float(a) for a in alphas if float(a) not in have]
    t0 = time.perf_counter()
    for i in range(0, len(todo), chunk):
        part = todo[i:i + chunk]
        prepare(part, dim, levels=(level - 1, level))
        rows = {"alpha": []}
        for a in part:
            v, e = response_radial(a, dim, level)
            rows["alpha"].append(a)
            for k in ENTRIES:
                rows.setdefault(k, []).append(v[k])
                rows.setdefault(k + "_err", []).append(e[k])
        for k, v in rows.items():
            v = np.asarray(v, dtype=float)
            done[k] = np.concatenate([done[k], v]) if k in done else v
        np.savez(path + ".tmp.npz", **done)
        os.replace(path + ".tmp.npz", path)
        print(f"d={dim}: {len(done['alpha'])} solved, {time.perf_counter() - t0:.0f} s", flush=True)
    return {k: np.asarray(v) for k, v in done.items()}


def work_paths(work, dim):
    return os.path.join(work, f"nodes_d{dim}.npz"), os.path.join(work, f"check_d{dim}.npz")


def load(work, dim):
    out = []
    for path in work_paths(work, dim):
        z = dict(np.load(path))
        order = np.argsort(z["alpha"])
        out.append({k: v[order] for k, v in z.items()})
    return out


def evaluate(entry, alpha):
    from numpy.polynomial import chebyshev as C

    return C.chebval(2.0 * np.asarray(alpha, dtype=float) - 1.0, np.array(entry["coef"]))


def build(work, level):
    dims = {}
    for dim in (2, 3):
        nd, ck = load(work, dim)
        ent = {}
        for k in ENTRIES:
            entry = {"coef": series(nd["alpha"], nd[k], CUT).tolist()}
            dev = np.abs(evaluate(entry, ck["alpha"]) - ck[k])
            entry["certificate"] = {"max_abs": float(dev.max()), "alpha_of_max_abs": float(ck["alpha"][int(np.argmax(dev))]),
                                    "scale": float(np.abs(nd[k]).max()), "bins_abs": bin_max(ck["alpha"], dev, BINS).tolist()}
            env = np.concatenate([nd[k + "_err"], ck[k + "_err"]])
            entry["solver_err_bins"] = bin_max(np.concatenate([nd["alpha"], ck["alpha"]]), env, BINS).tolist()
            ent[k] = entry
        dims[str(dim)] = ent
    from granular_transport.version import __version__

    return {"format": 1, "generated_by": "scripts/make_dense_converged.py", "date": datetime.date.today().isoformat(),
            "package_version": __version__, "parameters": {"level": level, "nodes": NODES, "check_seed": SEED,
                                                            "check": CHECK, "cut": CUT, "bins": BINS},
            "entries": list(ENTRIES), "dims": dims}


def cmd_solve(args):
    a_nodes, a_check = nodes(NODES), check_alphas()
    os.makedirs(args.work, exist_ok=True)
    pn, pc = work_paths(args.work, args.dim)
    solve(a_nodes, args.dim, args.level, pn)
    solve(a_check, args.dim, args.level, pc)
    return 0


def cmd_fit(args, out=OUT):
    data = build(args.work, args.level)
    with open(out + ".tmp", "w", encoding="utf-8") as fh:
        json.dump(data, fh, indent=1)
    os.replace(out + ".tmp", out)
    for dim in ("2", "3"):
        for k, e in data["dims"][dim].items():
            c = e["certificate"]
            print(f"d={dim} {k:7s} degree {len(e['coef']) - 1:3d}  certificate {c['max_abs']:.2e} (scale {c['scale']:.3g})"
                  f"  solver <= {max(e['solver_err_bins']):.2e}")
    return 0


def cmd_check(args):
    work = os.path.join(args.work, "check")
    procs = [subprocess.Popen([sys.executable, __file__, "solve", "--dim", str(d), "--level", str(args.level),
                               "--work", work]) for d in (2, 3)]
    if any(p.wait() for p in procs):
        print("solve failed", file=sys.stderr)
        return 1
    new = build(work, args.level)
    with open(OUT, encoding="utf-8") as fh:
        old = json.load(fh)
    worst = max(float(np.max(np.abs(np.subtract(new["dims"][d][k]["coef"], old["dims"][d][k]["coef"]))))
                if len(new["dims"][d][k]["coef"]) == len(old["dims"][d][k]["coef"]) else float("inf")
                for d in ("2", "3") for k in ENTRIES)
    print(f"largest change of a coefficient: {worst:.2e}")
    return 0 if worst < 1e-12 else 1


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--check", action="store_true", help="regenerate everything and compare with the data file")
    p.add_argument("--level", type=int, default=LEVEL)
    p.add_argument("--work", default=WORK)
    sub = p.add_subparsers(dest="cmd")
    s = sub.add_parser("solve")
    s.add_argument("--dim", type=int, choices=(2, 3), required=True)
    s.add_argument("--level", type=int, default=LEVEL)
    s.add_argument("--work", default=WORK)
    sub.add_parser("fit")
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
