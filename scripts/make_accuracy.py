"""Regenerate docs/accuracy.md and its figures: convergence, elastic anchors, speed against error.

Writes (all generated, do not edit by hand)::

    docs/accuracy.md
    docs/figures/accuracy_convergence_d3.png, accuracy_convergence_d2.png   change from N-1 to N
    docs/figures/accuracy_hcs_a2.png                                        HCS a2 against K, with DSMC
    docs/figures/accuracy_speed_d3.png, accuracy_speed_d2.png               error against time per alpha
    docs/figures/accuracy_radial_convergence.png                            radial solver against resolution

Contents of the page:

1. convergence tables of eta*, kappa*, mu* for N = 1..12 (K = 6 nonlinear HCS, both weights) and of
   the HCS a2 for K = 2..10 (nonlinear and linear), with statements derived from the sequences;
2. the elastic anchors (alpha = 1) against Chapman-Cowling and Pekeris-Alterman;
3. time per alpha value (warm and cold) against the error from the best available reference, for
   every method (first-sonine, modified-sonine, sonine N = 1..12 with both weights at K = 6);
4. per coefficient, where each method is good to 1 %, 0.1 %, 1e-6 and where nothing converges;
5. the tolerance-driven selection (``transport(..., tol=...)``) on a grid of alpha;
6. the Sonine-free radial solver against its resolution level (``scripts/radial_accuracy.py``):
   eta*, kappa*, mu*, zeta*, a2 at alpha = 0.9, 0.5, 0.3, 0.1, 0, d = 2 and 3, table and figure.

Every sentence with a number in it is generated from the data computed here, so regenerating
keeps the text true.  DSMC values of a2 and zeta* are read from docs/validation.md
(``scripts/make_validation.py``); if that page is missing, a short DSMC run is made instead.

Usage::

    python scripts/make_accuracy.py [--quick] [--out DIR]

``--out DIR`` writes DIR/accuracy.md and DIR/figures/ (default: docs/).  ``--quick`` is a smoke test
(fewer orders and alpha values, small batches, well under a minute); its numbers are not the
published ones.  Full run: about 4 minutes on 2 shared cores.
"""
import argparse
import math
import os
import re
import subprocess
import sys
import time
import warnings

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

import numpy as np  # noqa: E402

import granular_transport as gt  # noqa: E402
from granular_transport.ce.sonine import sonine_galerkin  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import radial_accuracy  # noqa: E402  (section 6, the radial solver)

QTY = ("eta", "kappa", "mu")
ALLQ = ("eta", "kappa", "mu", "zeta", "a2")
SYM = {"eta": "η*", "kappa": "κ*", "mu": "μ*", "zeta": "ζ*", "a2": "a2"}
WLAB = {"maxwellian": "Maxwellian", "hcs": "HCS"}
WSHORT = {"maxwellian": "M", "hcs": "H"}
THRESHOLDS = (1e-2, 1e-3, 1e-6)
THRESH_LABEL = {1e-2: "1 %", 1e-3: "0.1 %", 1e-6: "1e-6"}
PEKERIS_ALTERMAN = {"eta": 1.016034, "kappa": 1.025218}
SECOND_APPROX = {3: {"eta": 1 + 3 / 202, "kappa": 1 + 1 / 44}, 2: {"eta": 1 + 1 / 50, "kappa": 1 + 1 / 38}}
SECOND_APPROX_TXT = {3: {"eta": "1 + 3/202", "kappa": "1 + 1/44"}, 2: {"eta": "1 + 1/50", "kappa": "1 + 1/38"}}


def settings(quick):
    if quick:
        return dict(dims=(3, 2), alphas=(0.9, 0.5), orders=tuple(range(1, 5)), K=6, hcs_orders=tuple(range(2, 6)),
                    ref_order=6, ref_K=(6,), ref_hcs_K=tuple(range(3, 6)), batch=100, repeats=2,
                    cold_orders=(1,), cold_repeats=1, elastic_orders=tuple(range(1, 7)),
                    sel_alphas=(0.9, 1.0), sel_tols=(1e-3,))
    return dict(dims=(3, 2), alphas=(0.9, 0.7, 0.5, 0.3), orders=tuple(range(1, 13)), K=6,
                hcs_orders=tuple(range(2, 11)), ref_order=12, ref_K=(6, 8, 10), ref_hcs_K=tuple(range(4, 11)),
                batch=1000, repeats=3, cold_orders=(1, 8, 12), cold_repeats=3,
                elastic_orders=tuple(range(1, 13)),
                sel_alphas=(0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0), sel_tols=(1e-3, 1e-6))


# ----------------------------------------------------------------------------------------------
# formatting helpers

def fmt_val(x, sig=7):
    if not np.isfinite(x):
        return "nan"
    return f"{x:#.{sig}g}".rstrip(".")


def fmt_e(x, digits=1):
    """Compact scientific notation: 3.2e-05."""
    if x is None or not np.isfinite(x):
        return "—"
    if x == 0:
        return "0"
    return f"{x:.{digits}e}"


def fmt_time(t):
    """Seconds to a readable string with two significant digits."""
    if t < 1e-3:
        return f"{t * 1e6:.2g} µs"
    if t < 1:
        return f"{t * 1e3:.2g} ms"
    return f"{t:.2g} s"


def alpha_list(values):
    values = sorted(set(values), reverse=True)
    return ", ".join(f"{a:g}" for a in values)


def md_table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(out)


# ----------------------------------------------------------------------------------------------
# 1. convergence sequences

def convergence_data(cfg):
    """seq[(dim, weight, q)] -> array (len(orders), len(alphas))."""
    seq = {}
    al = np.array(cfg["alphas"], dtype=float)
    for d in cfg["dims"]:
        for w in ("maxwellian", "hcs"):
            rows = {q: [] for q in QTY}
            for N in cfg["orders"]:
                v, _, _ = sonine_galerkin(al, d, N, cfg["K"], w, True, QTY)
                for q in QTY:
                    rows[q].append(v[q])
            for q in QTY:
                seq[(d, w, q)] = np.array(rows[q])
    return seq


def hcs_sequences(cfg):
    """a2[(dim, nonlinear)] and zeta[(dim, nonlinear)] -> array (len(hcs_orders), len(alphas))."""
    al = np.array(cfg["alphas"], dtype=float)
    a2, zeta = {}, {}
    for d in cfg["dims"]:
        for nl in (True, False):
            rs = [gt.hcs(al, dim=d, order=K, nonlinear=nl, warn=False, method="sonine") for K in cfg["hcs_orders"]]
            a2[(d, nl)] = np.array([np.atleast_1d(r.a2) for r in rs])
            zeta[(d, nl)] = np.array([np.atleast_1d(r.zeta) for r in rs])
    return a2, zeta


def classify(x, absolute=False, positive=False):
    """Verdict on a sequence x_1..x_n (n >= 4) from its last four terms.

    Returns (kind, level, growth): kind in {"converged", "settles", "oscillates", "irregular", "diverges",
    "unphysical"}; level is the spread of the last four terms (relative unless ``absolute``); growth is
    the ratio of the last two changes to the two before.  ``positive``: the quantity must be > 0.
    """
    x = np.asarray(x, dtype=float)
    scale = 1.0 if absolute else max(abs(x[-1]), 1e-300)
    tail = x[-4:]
    spread = float(np.max(np.abs(tail - x[-1])) / scale)
    dx = np.diff(x)
    last = np.abs(dx[-2:]).sum()
    before = np.abs(dx[-4:-2]).sum()
    growth = float(last / before) if before > 0 else (0.0 if last == 0 else np.inf)
    signs = np.sign(dx[-5:])
    alternating = len(signs) >= 3 and bool(np.all(signs[1:] * signs[:-1] < 0))
    if not np.all(np.isfinite(x)) or spread > 0.1:
        return ("diverges-oscillating" if alternating else "diverges"), spread, growth
    if positive and np.any(tail <= 0):
        return "unphysical", spread, growth
    if spread < 1e-4 and growth <= 1.2:
        return "converged", spread, growth
    if alternating:
        return "oscillates", spread, growth
    if growth > 1.2:
        return "irregular", spread, growth
    return "settles", spread, growth


def verdict_text(kind, level, growth, absolute=False):
    lv = fmt_e(level, 0)
    unit = "" if absolute else " (relative)"
    if kind == "converged":
        return f"converged, the last four orders agree to {lv}{unit}"
    if kind == "settles":
        return f"settling slowly, the last four orders agree only to {lv}{unit}"
    if kind == "oscillates":
        how = "shrinking slowly" if growth < 0.8 else "not shrinking"
        return f"even/odd oscillation ({how}), the last four orders spread over {lv}{unit}"
    if kind == "irregular":
        return f"irregular in the order at the {lv} level{unit}, changes not shrinking"
    if kind == "unphysical":
        return f"settles on an unphysical negative value (spread {lv}{unit})"
    grow = ", changes growing" if growth > 1.2 else ""
    if kind == "diverges-oscillating":
        return f"no convergence, even/odd oscillation over {lv}{unit}{grow}"
    return f"no convergence, the last four orders spread over {lv}{unit}{grow}"


def convergence_statements(seq, cfg):
    """Markdown bullets: one per (dim, weight, quantity), listing the verdict at each alpha."""
    lines = []
    verdicts = {}
    for d in cfg["dims"]:
        for w in ("maxwellian", "hcs"):
            for q in QTY:
                parts = []
                for j, a in enumerate(cfg["alphas"]):
                    kind, level, growth = classify(seq[(d, w, q)][:, j], positive=q in ("eta", "kappa"))
                    verdicts[(d, w, q, a)] = (kind, level)
                    parts.append(f"α = {a:g}: {verdict_text(kind, level, growth)}")
                lines.append(f"- {SYM[q]}, d = {d}, {WLAB[w]} weight: " + "; ".join(parts) + ".")
    return lines, verdicts


def convergence_tables(seq, cfg):
    out = []
    for d in cfg["dims"]:
        for q in QTY:
            out.append(f"### {SYM[q]}, d = {d}\n")
            header = ["N"] + [f"α = {a:g} {WSHORT[w]}" for a in cfg["alphas"] for w in ("maxwellian", "hcs")]
            rows = []
            for i, N in enumerate(cfg["orders"]):
                row = [str(N)]
                for j, _ in enumerate(cfg["alphas"]):
                    for w in ("maxwellian", "hcs"):
                        row.append(fmt_val(seq[(d, w, q)][i, j]))
                rows.append(row)
            out.append(md_table(header, rows))
            out.append("")
    return "\n".join(out)


def hcs_tables(a2seq, cfg, dsmc):
    out = []
    statements = []
    verdicts = {}
    for d in cfg["dims"]:
        out.append(f"### a2, d = {d}\n")
        header = ["K"] + [f"α = {a:g} {'nl' if nl else 'lin'}" for a in cfg["alphas"] for nl in (True, False)]
        rows = []
        for i, K in enumerate(cfg["hcs_orders"]):
            row = [str(K)]
            for j, _ in enumerate(cfg["alphas"]):
                for nl in (True, False):
                    row.append(f"{a2seq[(d, nl)][i, j]:.7f}")
            rows.append(row)
        drow = ["DSMC"]
        for a in cfg["alphas"]:
            m = dsmc.get((d, a))
            cell = f"{m['a2']:.4f} ± {m['a2_se']:.2g}" if m else "—"
            drow += [cell, ""]
        rows.append(drow)
        out.append(md_table(header, rows))
        out.append("")
        for nl in (True, False):
            parts = []
            for j, a in enumerate(cfg["alphas"]):
                kind, level, growth = classify(a2seq[(d, nl)][:, j], absolute=True)
                verdicts[(d, nl, a)] = (kind, level)
                txt = f"α = {a:g}: {verdict_text(kind, level, growth, absolute=True)}"
                m = dsmc.get((d, a))
                if m:
                    dev = abs(a2seq[(d, nl)][-1, j] - m["a2"]) / m["a2_se"]
                    txt += (f"; K = {cfg['hcs_orders'][-1]} is {dev:.2g} DSMC s.e. from DSMC"
                            + (" (agrees)" if dev <= 2 else " (disagrees)"))
                parts.append(txt)
            statements.append(f"- a2, d = {d}, {'nonlinear' if nl else 'linear'}: " + "; ".join(parts) + ".")
    return "\n".join(out), statements, verdicts


# ----------------------------------------------------------------------------------------------
# DSMC values of a2 and zeta*

def parse_validation(path):
    """{(dim, alpha): {"a2", "a2_se", "zeta", "zeta_se"}} from the tables of docs/validation.md."""
    if not os.path.exists(path):
        return {}
    text = open(path, encoding="utf-8").read()
    out = {}
    for key, head in (("a2", r"### a2, d = (\d)"), ("zeta", r"### ζ\*, d = (\d)")):
        for m in re.finditer(head, text):
            d = int(m.group(1))
            block = text[m.end():].split("\n###", 1)[0]
            for row in re.finditer(r"^\| ([0-9.]+) \| (-?[0-9.]+) ± ([0-9.]+) \|", block, re.M):
                a = round(float(row.group(1)), 6)
                # the page rounds to 4 decimals: the s.e. is at least half a unit of the last digit
                out.setdefault((d, a), {})[key] = float(row.group(2))
                out[(d, a)][key + "_se"] = max(float(row.group(3)), 0.5 * 10.0 ** -len(row.group(3).split(".")[1]))
    return {k: v for k, v in out.items() if len(v) == 4}


def dsmc_values(cfg, quick):
    """DSMC a2, zeta* at the alphas of cfg: docs/validation.md, else a short run (source string too)."""
    table = parse_validation(os.path.join(ROOT, "docs", "validation.md"))
    have = {(d, a): table[(d, round(a, 6))] for d in cfg["dims"] for a in cfg["alphas"] if (d, round(a, 6)) in table}
    if len(have) == len(cfg["dims"]) * len(cfg["alphas"]):
        return have, "docs/validation.md (`scripts/make_validation.py`: N = 20000 × 16 replicas, 60 collisions per particle)"
    from granular_transport import dsmc

    n, c, rep = (2000, 5, 4) if quick else (10000, 30, 8)
    for d in cfg["dims"]:
        for a in cfg["alphas"]:
            if (d, a) in have:
                continue
            r = dsmc.hcs(a, dim=d, particles=n, collisions=c, replicas=rep, seed=1, burn_in=10)
            have[(d, a)] = dict(a2=float(r.a2), a2_se=float(r.a2_err), zeta=float(r.zeta), zeta_se=float(r.zeta_err))
    return have, f"a short DSMC run here (`granular_transport.dsmc.hcs`, N = {n} × {rep} replicas, {c} collisions per particle)"


# ----------------------------------------------------------------------------------------------
# references

def references(cfg, dsmc):
    """ref[(dim, q, alpha)] = dict(value, u, source, ok) for the five quantities."""
    al = np.array(cfg["alphas"], dtype=float)
    ref = {}
    for d in cfg["dims"]:
        cands = {}
        for w in ("maxwellian", "hcs"):
            for K in cfg["ref_K"]:
                cands[(w, K)] = gt.transport(al, dim=d, order=cfg["ref_order"], hcs_order=K, weight=w, warn=False, method="sonine")
        for q in QTY:
            for j, a in enumerate(cfg["alphas"]):
                best = {}
                for (w, K), r in cands.items():
                    v = np.atleast_1d(getattr(r, q))[j]
                    e = np.atleast_1d(getattr(r, q + "_err"))[j]
                    ok = bool(np.atleast_1d(r.converged_by[q])[j]) and np.isfinite(e)
                    if ok and (w not in best or e / abs(v) < best[w][1] / abs(best[w][0])):
                        best[w] = (v, e, K)
                if not best:
                    ref[(d, q, a)] = dict(value=np.nan, u=np.nan, source="no converged reference", ok=False)
                    continue
                w = min(best, key=lambda k: best[k][1] / abs(best[k][0]))
                v, e, K = best[w]
                u = e
                src = f"sonine N={cfg['ref_order']} K={K} {WLAB[w]}"
                other = [k for k in best if k != w]
                if other:
                    disc = abs(best[other[0]][0] - v)
                    if disc > u:
                        u = disc
                        src += f" (u = its distance from the {WLAB[other[0]]}-weight result)"
                ok = u <= 1e-2 * abs(v)
                ref[(d, q, a)] = dict(value=v, u=u, source=src if ok else "no converged reference", ok=ok)
        # HCS: the Sonine sequence where it settles and agrees with DSMC, else DSMC
        hs = {K: gt.hcs(al, dim=d, order=K, nonlinear=True, warn=False, method="sonine") for K in cfg["ref_hcs_K"]}
        for q in ("a2", "zeta"):
            for j, a in enumerate(cfg["alphas"]):
                m = dsmc[(d, a)]
                best = None
                for K, r in hs.items():
                    v = np.atleast_1d(getattr(r, q))[j]
                    e = np.atleast_1d(getattr(r, q + "_err"))[j]
                    scale = 1.0 if q == "a2" else abs(v)
                    conv = bool(np.atleast_1d(r.converged)[j])
                    if conv and np.isfinite(e) and (best is None or e / scale < best[1] / best[3]):
                        best = (v, e, K, scale)
                if best is not None and abs(best[0] - m[q]) <= 2 * m[q + "_se"] + best[1]:
                    v, e, K, _ = best
                    ref[(d, q, a)] = dict(value=v, u=e, ok=True, source=f"Sonine HCS K={K} nonlinear, agrees with "
                                          f"DSMC {m[q]:.4f} ± {m[q + '_se']:.2g}", sonine=True)
                else:
                    why = "Sonine HCS not settled" if best is None else "Sonine HCS disagrees"
                    ref[(d, q, a)] = dict(value=m[q], u=2 * m[q + "_se"], ok=True, sonine=False,
                                          source=f"DSMC ± 2 s.e. ({why})")
    return ref


def rel_error(q, value, r):
    """(error, resolved) of ``value`` against the reference r: relative, absolute for a2."""
    if not r["ok"]:
        return np.nan, False
    scale = 1.0 if q == "a2" else abs(r["value"])
    return abs(value - r["value"]) / scale, True


def ref_unc(q, r):
    scale = 1.0 if q == "a2" else abs(r["value"])
    return r["u"] / scale


# ----------------------------------------------------------------------------------------------
# 3. timing

def method_list(cfg):
    out = [("first-sonine", None, None), ("modified-sonine", None, None)]
    for w in ("maxwellian", "hcs"):
        out += [("sonine", N, w) for N in cfg["orders"]]
    return out


def method_label(m):
    name, N, w = m
    return name if name != "sonine" else f"sonine N={N} {WLAB[w]}"


def call(m, alpha, d, K):
    name, N, w = m
    if name == "sonine":
        return gt.transport(alpha, dim=d, method="sonine", order=N, hcs_order=K, weight=w, warn=False)
    return gt.transport(alpha, dim=d, method=name, warn=False)


def timed(fn, repeats, batch):
    """(result of the first call, median time of ``repeats`` calls / batch)."""
    ts, first = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = fn()
        ts.append(time.perf_counter() - t0)
        first = r if first is None else first
    return first, float(np.median(ts)) / batch


def timing_data(cfg):
    """values[(d, m, a)] -> dict of the five quantities; warm[(d, m, a)] -> seconds per alpha value.

    One warm-up call per (dim, method) builds the (alpha-independent) tables; then for each alpha
    ``repeats`` timed calls on a batch of copies.
    """
    values, warm = {}, {}
    for d in cfg["dims"]:
        for m in method_list(cfg):
            call(m, np.full(cfg["batch"], cfg["alphas"][0]), d, cfg["K"])
            for a in cfg["alphas"]:
                batch = np.full(cfg["batch"], a)
                r, warm[(d, m, a)] = timed(lambda: call(m, batch, d, cfg["K"]), cfg["repeats"], cfg["batch"])
                values[(d, m, a)] = {q: float(np.asarray(getattr(r, q))[0]) for q in ALLQ}
    return values, warm


def hcs_timing(cfg):
    values, warm = {}, {}
    for d in cfg["dims"]:
        for K in cfg["hcs_orders"]:
            gt.hcs(np.full(cfg["batch"], cfg["alphas"][0]), dim=d, order=K, nonlinear=True, warn=False, method="sonine")
            for a in cfg["alphas"]:
                batch = np.full(cfg["batch"], a)
                r, warm[(d, True, K, a)] = timed(lambda: gt.hcs(batch, dim=d, order=K, nonlinear=True, warn=False, method="sonine"),
                                                 cfg["repeats"], cfg["batch"])
                values[(d, True, K, a)] = {q: float(np.asarray(getattr(r, q))[0]) for q in ("a2", "zeta")}
    return values, warm


COLD_CODE = r"""
import time, warnings
t0 = time.perf_counter()
import granular_transport as gt
t1 = time.perf_counter()
warnings.simplefilter("ignore")
kw = {kw}
gt.transport(0.7, dim={dim}, method={method!r}, warn=False, **kw)
t2 = time.perf_counter()
print(t1 - t0, t2 - t1)
"""


def cold_data(cfg):
    """cold[(d, m)] = (median import time, median first-call time) over fresh interpreters, alpha = 0.7."""
    cold = {}
    env = dict(os.environ)
    env["PYTHONPATH"] = ROOT + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    ms = [("first-sonine", None, None), ("modified-sonine", None, None)]
    ms += [("sonine", N, w) for w in ("maxwellian", "hcs") for N in cfg["cold_orders"]]
    for d in cfg["dims"]:
        for m in ms:
            kw = {} if m[0] != "sonine" else {"order": m[1], "hcs_order": cfg["K"], "weight": m[2]}
            code = COLD_CODE.format(kw=repr(kw), dim=d, method=m[0])
            imp, first = [], []
            for _ in range(cfg["cold_repeats"]):
                out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                                     check=True, cwd=ROOT).stdout.split()
                imp.append(float(out[0]))
                first.append(float(out[1]))
            cold[(d, m)] = (float(np.median(imp)), float(np.median(first)))
    return cold


# ----------------------------------------------------------------------------------------------
# 4. good-to statements

def err_cell(q, value, r):
    if not r["ok"]:
        return "n/r"
    e, _ = rel_error(q, value, r)
    u = ref_unc(q, r)
    if e <= u:
        return f"≤{fmt_e(u, 0)}"
    return fmt_e(e)


def good_to(q, value, r, t):
    """True / False / None (undecidable: no reference or reference too uncertain)."""
    if not r["ok"]:
        return None
    e, _ = rel_error(q, value, r)
    u = ref_unc(q, r)
    if e + u <= t:
        return True
    if e - u > t:
        return False
    return None


def families(cfg):
    fam = [("first-sonine", [("first-sonine", None, None)]), ("modified-sonine", [("modified-sonine", None, None)])]
    for w in ("maxwellian", "hcs"):
        fam.append((f"sonine ({WLAB[w]} weight, K = {cfg['K']})", [("sonine", N, w) for N in cfg["orders"]]))
    return fam


def family_summary(q, fam_methods, cfg, values, warm, ref, t):
    """For each (d, alpha): ('yes', from_N, time) / ('no',) / ('undecided',)."""
    res = {}
    for d in cfg["dims"]:
        for a in cfg["alphas"]:
            r = ref[(d, q, a)]
            flags = [good_to(q, values[(d, m, a)][q], r, t) for m in fam_methods]
            if all(f is None for f in flags):
                res[(d, a)] = ("undecided",)
                continue
            # smallest index from which every member is good (non-monotone sequences are not credited early)
            start = None
            for i in range(len(flags) - 1, -1, -1):
                if flags[i] is True:
                    start = i
                else:
                    break
            if start is None:
                res[(d, a)] = ("no",) if any(f is False for f in flags) else ("undecided",)
            else:
                m = fam_methods[start]
                res[(d, a)] = ("yes", m[1], warm[(d, m, a)])
    return res


def tlab(q, t):
    return f"{t:.0e}".replace("e-0", "e-") if q == "a2" else THRESH_LABEL[t]


def paragraphs(cfg, values, warm, ref, hvalues, hwarm):
    out = []
    for q in ALLQ:
        kind = "absolute" if q == "a2" else "relative"
        lines = [f"**{SYM[q]}** ({kind} error against the reference of section 3)."]
        no_ref = [(d, a) for d in cfg["dims"] for a in cfg["alphas"] if not ref[(d, q, a)]["ok"]]
        fams = families(cfg)
        if q in ("a2", "zeta"):
            fams = fams[:1] + fams[1:2] + [(f"sonine (K = {cfg['K']} nonlinear HCS, any N and weight)",
                                            [("sonine", cfg["orders"][0], "maxwellian")])]
        for fname, members in fams:
            bits = []
            for t in THRESHOLDS:
                s = family_summary(q, members, cfg, values, warm, ref, t)
                yes = [(d, a, v) for (d, a), v in s.items() if v[0] == "yes"]
                und = [(d, a) for (d, a), v in s.items() if v[0] == "undecided" and ref[(d, q, a)]["ok"]]
                if yes:
                    by_d = []
                    for d in cfg["dims"]:
                        items = [(a, v) for dd, a, v in yes if dd == d]
                        if not items:
                            continue
                        if members[0][0] == "sonine" and len(members) > 1:
                            txt = ", ".join(f"{a:g} (N ≥ {v[1]}, {fmt_time(v[2])})" for a, v in
                                            sorted(items, reverse=True))
                        else:
                            txt = ", ".join(f"{a:g}" for a, _ in sorted(items, reverse=True))
                        by_d.append(f"d = {d}: α = {txt}")
                    bit = f"within {tlab(q, t)} at " + "; ".join(by_d)
                else:
                    bit = f"within {tlab(q, t)} nowhere in the grid"
                if und:
                    bit += (" (not decidable, reference too uncertain, at "
                            + ", ".join(f"d = {d} α = {a:g}" for d, a in und) + ")")
                bits.append(bit)
            lines.append(f"*{fname}*: " + "; ".join(bits) + ".")
        if q in ("a2", "zeta"):
            bits = []
            for t in THRESHOLDS:
                found = []
                for d in cfg["dims"]:
                    for a in cfg["alphas"]:
                        r = ref[(d, q, a)]
                        for K in cfg["hcs_orders"]:
                            if good_to(q, hvalues[(d, True, K, a)][q], r, t) and all(
                                    good_to(q, hvalues[(d, True, KK, a)][q], r, t) for KK in cfg["hcs_orders"] if KK > K):
                                found.append(f"d = {d} α = {a:g} (K ≥ {K}, {fmt_time(hwarm[(d, True, K, a)])})")
                                break
                bits.append(f"within {tlab(q, t)} at " + ", ".join(found) if found
                            else f"within {tlab(q, t)} nowhere in the grid")
            lines.append("*hcs() alone, nonlinear K-ladder*: " + "; ".join(bits) + ".")
        if no_ref:
            lines.append("No converged reference (nothing available converges) at "
                         + ", ".join(f"d = {d} α = {a:g}" for d, a in no_ref) + ".")
        else:
            lines.append("A reference exists at every (d, α) of the grid.")
        if q in ("a2", "zeta"):
            dref = [(d, a) for d in cfg["dims"] for a in cfg["alphas"] if not ref[(d, q, a)].get("sonine", True)]
            if dref:
                lines.append("The reference is DSMC (the Sonine HCS does not reproduce it) at "
                             + ", ".join(f"d = {d} α = {a:g}" for d, a in dref)
                             + "; there the thresholds below the DSMC resolution cannot be decided.")
        out.append(" ".join(lines))
    return out


# ----------------------------------------------------------------------------------------------
# 5. selection

def selection_data(cfg):
    al = np.array(cfg["sel_alphas"], dtype=float)
    out = {}
    for d in cfg["dims"]:
        for tol in cfg["sel_tols"]:
            t0 = time.perf_counter()
            r = gt.transport(al, dim=d, tol=tol, warn=False)
            dt = time.perf_counter() - t0
            rel = np.max([np.abs(getattr(r, q + "_err")) / np.maximum(np.abs(getattr(r, q)), 1.0) for q in QTY], axis=0)
            out[(d, tol)] = (np.atleast_1d(r.metadata["selection"]), np.atleast_1d(r.converged), rel, dt)
    return out


# ----------------------------------------------------------------------------------------------
# figures

def figures(cfg, seq, a2seq, dsmc, values, warm, ref, hvalues, hwarm, figdir):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(figdir, exist_ok=True)
    colors = dict(zip(cfg["alphas"], plt.cm.viridis(np.linspace(0.0, 0.85, len(cfg["alphas"])))))
    names = []
    for d in cfg["dims"]:
        fig, axes = plt.subplots(1, 3, figsize=(13, 4), sharey=True)
        for ax, q in zip(axes, QTY):
            for w, ls in (("maxwellian", "-"), ("hcs", "--")):
                x = seq[(d, w, q)]
                ch = np.abs(np.diff(x, axis=0)) / np.maximum(np.abs(x[1:]), 1e-300)
                for j, a in enumerate(cfg["alphas"]):
                    ax.semilogy(cfg["orders"][1:], np.maximum(ch[:, j], 1e-16), ls, marker="o", ms=3,
                                color=colors[a], label=f"α={a:g} {WLAB[w]}")
            ax.set_title(f"{SYM[q]}, d = {d}")
            ax.set_xlabel("N")
            ax.grid(alpha=0.3)
        axes[0].set_ylabel("|x_N − x_{N−1}| / |x_N|")
        axes[-1].legend(fontsize=7, ncol=2)
        fig.suptitle(f"Change from order N−1 to N (K = {cfg['K']} nonlinear HCS); solid Maxwellian, dashed HCS weight")
        fig.tight_layout()
        name = f"accuracy_convergence_d{d}.png"
        fig.savefig(os.path.join(figdir, name), dpi=110)
        plt.close(fig)
        names.append(name)

    fig, axes = plt.subplots(1, len(cfg["dims"]), figsize=(11, 4))
    for ax, d in zip(np.atleast_1d(axes), cfg["dims"]):
        for j, a in enumerate(cfg["alphas"]):
            for nl, ls in ((True, "-"), (False, ":")):
                ax.plot(cfg["hcs_orders"], a2seq[(d, nl)][:, j], ls, marker="o", ms=3, color=colors[a],
                        label=f"α={a:g} {'nl' if nl else 'lin'}")
            m = dsmc[(d, a)]
            ax.axhspan(m["a2"] - 2 * m["a2_se"], m["a2"] + 2 * m["a2_se"], color=colors[a], alpha=0.2)
        allv = np.concatenate([a2seq[(d, True)].ravel(), [dsmc[(d, a)]["a2"] for a in cfg["alphas"]]])
        lo, hi = np.percentile(allv, [5, 95])
        pad = 0.3 * (hi - lo)
        ax.set_ylim(lo - pad, hi + pad)
        ax.set_title(f"HCS a2, d = {d} (bands: DSMC ± 2 s.e.)")
        ax.set_xlabel("Sonine order K")
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].set_ylabel("a2")
    np.atleast_1d(axes)[-1].legend(fontsize=7, ncol=2)
    fig.tight_layout()
    name = "accuracy_hcs_a2.png"
    fig.savefig(os.path.join(figdir, name), dpi=110)
    plt.close(fig)
    names.append(name)

    for d in cfg["dims"]:
        fig, axes = plt.subplots(1, 5, figsize=(20, 4.2))
        for ax, q in zip(axes, ALLQ):
            for a in cfg["alphas"]:
                r = ref[(d, q, a)]
                if not r["ok"]:
                    continue
                floor = max(ref_unc(q, r), 1e-16)
                for w, mk in (("maxwellian", "o"), ("hcs", "s")):
                    ms = [("sonine", N, w) for N in cfg["orders"]]
                    t = [warm[(d, m, a)] for m in ms]
                    e = [max(rel_error(q, values[(d, m, a)][q], r)[0], floor) for m in ms]
                    ax.loglog(t, e, "-" if w == "maxwellian" else "--", marker=mk, ms=3, color=colors[a],
                              label=f"α={a:g} sonine {WLAB[w]}" if q == "eta" else None)
                for mname, mk in (("first-sonine", "^"), ("modified-sonine", "v")):
                    m = (mname, None, None)
                    ax.loglog(warm[(d, m, a)], max(rel_error(q, values[(d, m, a)][q], r)[0], floor), mk, ms=8,
                              mfc="none", color=colors[a], label=f"α={a:g} {mname}" if q == "eta" else None)
                if q in ("a2", "zeta"):
                    t = [hwarm[(d, True, K, a)] for K in cfg["hcs_orders"]]
                    e = [max(rel_error(q, hvalues[(d, True, K, a)][q], r)[0], floor) for K in cfg["hcs_orders"]]
                    ax.loglog(t, e, ":", marker="x", ms=4, color=colors[a])
                ax.axhline(floor, color=colors[a], lw=0.5, alpha=0.5)
            ax.set_title(f"{SYM[q]}, d = {d}" + (" (abs. error)" if q == "a2" else " (rel. error)"))
            ax.set_xlabel("warm time per α value [s]")
            ax.grid(alpha=0.3, which="both")
        axes[0].set_ylabel("error against the reference")
        axes[0].legend(fontsize=6, ncol=2)
        fig.suptitle(f"Error against time (median of repeats, shared 2-core machine); thin lines: reference "
                     f"uncertainty; ζ*, a2 panels: dotted x = hcs() K-ladder")
        fig.tight_layout()
        name = f"accuracy_speed_d{d}.png"
        fig.savefig(os.path.join(figdir, name), dpi=100)
        plt.close(fig)
        names.append(name)
    return names


# ----------------------------------------------------------------------------------------------
# page

def elastic_section(cfg):
    lines = []
    one = {}
    rows = []
    vals = {}
    for d in cfg["dims"]:
        for N in cfg["elastic_orders"]:
            v, _, _ = sonine_galerkin(np.array([1.0]), d, N, cfg["K"], "maxwellian", True, QTY)
            vals[(d, N)] = {q: float(v[q][0]) for q in QTY}
        one[d] = vals[(d, 1)]
    for N in cfg["elastic_orders"]:
        row = [str(N)]
        for d in cfg["dims"]:
            row += [f"{vals[(d, N)]['eta'] / one[d]['eta']:.8f}", f"{vals[(d, N)]['kappa'] / one[d]['kappa']:.8f}"]
        rows.append(row)
    header = ["N"] + [f"d = {d} {s}" for d in cfg["dims"] for s in ("η_N/η_1", "κ_N/κ_1")]
    lines.append(md_table(header, rows))
    lines.append("")
    Nmax = cfg["elastic_orders"][-1]
    for d in cfg["dims"]:
        for q in ("eta", "kappa"):
            r2 = vals[(d, 2)][q] / one[d][q]
            lines.append(f"- d = {d}, {SYM[q]}: N = 2 gives {r2:.10f}; Chapman–Cowling {SECOND_APPROX_TXT[d][q]} = "
                         f"{SECOND_APPROX[d][q]:.10f} (difference {fmt_e(abs(r2 - SECOND_APPROX[d][q]))}).")
    if 3 in cfg["dims"]:
        for q in ("eta", "kappa"):
            rN = vals[(3, Nmax)][q] / one[3][q]
            ch = abs(vals[(3, Nmax)][q] - vals[(3, Nmax - 1)][q]) / abs(vals[(3, Nmax)][q])
            lines.append(f"- d = 3, {SYM[q]}: N = {Nmax} gives {rN:.8f}; Pekeris–Alterman {PEKERIS_ALTERMAN[q]} "
                         f"(6 decimals); difference {fmt_e(abs(rN - PEKERIS_ALTERMAN[q]))}, change from N = {Nmax - 1} "
                         f"{fmt_e(ch)} (relative).")
    mu = max(abs(vals[(d, N)]["mu"]) for d in cfg["dims"] for N in cfg["elastic_orders"])
    lines.append(f"- μ* = 0 at α = 1 at every order (largest |μ*| in the table {fmt_e(mu)}); ζ* = a2 = 0 exactly.")
    return "\n".join(lines), vals


def build_page(cfg, quick, data, runtime, radial_md=""):
    (seq, a2seq, dsmc, dsmc_src, ref, values, warm, hvalues, hwarm, cold, sel, figs, conv_lines,
     hcs_tab, hcs_lines, elastic_md) = data
    est = {m: gt.transport(0.9, dim=3, method=m, warn=False).metadata.get("error_estimate", "?")
           for m in ("sonine", "first-sonine", "modified-sonine")}
    try:
        load = " Load average at the end of the run {:.1f} (1 min), {:.1f} (5 min).".format(*os.getloadavg()[:2])
    except OSError:
        load = ""
    P = []
    P.append("# Accuracy: convergence, elastic anchors, speed against error\n")
    P.append(f"*Generated by `scripts/make_accuracy.py`{' --quick (smoke test: NOT the published numbers)' if quick else ''}; "
             f"do not edit by hand. Script run time {runtime / 60:.1f} min on this machine "
             f"(2 cores shared with other work: all timings are medians of repeats and noisy at the tens-of-% level)."
             f"{load}*\n")
    P.append(f"Package version {gt.__version__}. Method names, orders and weights as in `granular_transport.transport` "
             f"(N polynomials per family, HCS Sonine order K, weight \"maxwellian\" or \"hcs\"). Throughout, the "
             f"transport solves use **K = {cfg['K']} with the nonlinear HCS** (the default), also for the speed "
             f"measurements (K fixed, not K = N//2+2).\n")

    P.append("## Contents\n\n1. Convergence in the order N (and of the HCS in K)\n2. Elastic anchors\n"
             "3. Speed against error\n4. Where each method is good to 1 %, 0.1 %, 1e-6\n"
             "5. Tolerance-driven selection\n6. Beyond Sonine: the radial solver against resolution\n")

    # --- 1
    P.append("## 1. Convergence in the order N\n")
    P.append(f"Values of the `sonine` method, `sonine_galerkin(alpha, dim, N, K={cfg['K']}, weight, hcs_nonlinear=True)`, "
             f"N = {cfg['orders'][0]}..{cfg['orders'][-1]}. Column \"α = 0.9 M\": Maxwellian weight, \"H\": HCS weight. "
             "Verdicts are taken from the last four orders: *converged* = they agree to better than 1e-4 and the "
             "changes are not growing; *even/odd oscillation* = successive changes alternate in sign without "
             "shrinking; *diverges* = spread above 10 % with growing changes; *irregular* = not settling without "
             "a clean alternation.\n")
    P.append(f"![change from N-1 to N, d = 3](figures/accuracy_convergence_d3.png)\n" if 3 in cfg["dims"] else "")
    P.append(f"![change from N-1 to N, d = 2](figures/accuracy_convergence_d2.png)\n" if 2 in cfg["dims"] else "")
    P.append("### Where it converges\n")
    P.extend(conv_lines)
    P.append("")
    P.append(convergence_tables(seq, cfg))
    P.append("### HCS a2 against the Sonine order K\n")
    P.append(f"`hcs(alpha, dim, order=K, nonlinear=..., method='sonine')`, K = {cfg['hcs_orders'][0]}..{cfg['hcs_orders'][-1]}; "
             f"\"nl\" nonlinear, \"lin\" linearised equations. DSMC row from {dsmc_src}. Verdicts as above, on the "
             "absolute spread of a2 (a2 is itself a relative correction, and crosses zero near α = 0.7).\n")
    P.append("![a2 against K](figures/accuracy_hcs_a2.png)\n")
    P.extend(hcs_lines)
    P.append("")
    P.append(hcs_tab)

    # --- 2
    P.append("## 2. Elastic anchors (α = 1)\n")
    P.append("Ratios to the first Sonine value (η_1 = κ_1 = 1 at α = 1), Maxwellian weight (at α = 1 the two weights "
             "coincide). References: Chapman & Cowling (second approximation), Pekeris & Alterman (1957, exact "
             "numerical solution for hard spheres, quoted to 6 decimals).\n")
    P.append(elastic_md)
    P.append("")

    # --- 3
    P.append("## 3. Speed against error\n")
    P.append(f"**Timing.** *Warm*: one warm-up call, then the public call `transport(np.full({cfg['batch']}, alpha), "
             f"dim, method, ...)` on {cfg['batch']} copies of the α value, median of {cfg['repeats']} repeats divided by "
             f"{cfg['batch']}: seconds per α value. The public call includes the error estimate (`sonine`: "
             f"{est['sonine']}, which needs the solves at N+1, N−1 and K+1 and the HCS at K and K+1; first-sonine: "
             f"{est['first-sonine']}; modified-sonine: {est['modified-sonine']}). *Cold*: the first call `transport(0.7, ...)` in a fresh interpreter (including the construction "
             f"of the collision tables, which does not depend on α), median of {cfg['cold_repeats']} fresh processes, "
             f"for N in {{{', '.join(map(str, cfg['cold_orders']))}}} only; the import of the package is listed separately. "
             "The machine has 2 cores shared with other developers: timings are medians and still noisy "
             "(differences below a factor ~1.5 are not significant).\n")
    P.append(f"**Reference.** η*, κ*, μ*: the `sonine` result at N = {cfg['ref_order']} with K in "
             f"{{{', '.join(map(str, cfg['ref_K']))}}} and either weight whose error estimate (public `*_err`) is the "
             "smallest among those flagged converged; its uncertainty u is that estimate, or the distance to the best "
             "converged result of the other weight if larger. Where nothing is flagged converged, or u exceeds 1 % of the "
             "value: *no converged reference* (\"n/r\"). ζ*, a2: the nonlinear Sonine HCS at the K "
             f"(in {cfg['ref_hcs_K'][0]}..{cfg['ref_hcs_K'][-1]}) with the smallest converged K-change, where it agrees with "
             "DSMC within 2 s.e.; otherwise the DSMC value with u = 2 s.e. Errors are relative (absolute for a2); an "
             f"error at or below u is shown as \"≤u\". The rows near N = {cfg['ref_order']} belong to the same family as "
             "the reference, so their small errors are a consistency check, not an independent one.\n")
    hcs_fail = [(d, a) for d in cfg["dims"] for a in cfg["alphas"] if not ref[(d, "a2", a)].get("sonine", True)]
    if hcs_fail:
        P.append("Caveat: at " + ", ".join(f"d = {d} α = {a:g}" for d, a in hcs_fail) + " the Sonine HCS a2 disagrees "
                 "with DSMC, so a converged η*, κ*, μ* there is converged *within the Sonine framework* (built on a "
                 "Sonine HCS) and may still differ from the true Chapman–Enskog value.\n")
    P.append("![error against time, d = 3](figures/accuracy_speed_d3.png)\n" if 3 in cfg["dims"] else "")
    P.append("![error against time, d = 2](figures/accuracy_speed_d2.png)\n" if 2 in cfg["dims"] else "")
    P.append("### Cold first call\n")
    rows = []
    for m in sorted({m for (_, m) in cold}, key=lambda m: (m[0] != "first-sonine", m[0] != "modified-sonine",
                                                           m[2] != "maxwellian", m[1] or 0)):
        row = [method_label(m)] + [fmt_time(cold[(d, m)][1]) for d in cfg["dims"]]
        rows.append(row)
    imp = np.median([v[0] for v in cold.values()])
    P.append(md_table(["method"] + [f"first call d = {d}" for d in cfg["dims"]], rows))
    P.append(f"\nImport of `granular_transport` (median over all fresh processes): {fmt_time(imp)}.\n")
    for d in cfg["dims"]:
        for a in cfg["alphas"]:
            P.append(f"### d = {d}, α = {a:g}\n")
            rl = []
            for q in ALLQ:
                r = ref[(d, q, a)]
                if r["ok"]:
                    rl.append(f"{SYM[q]} = {fmt_val(r['value'], 8)} ± {fmt_e(r['u'])} ({r['source']})")
                else:
                    rl.append(f"{SYM[q]}: no converged reference")
            P.append("Reference: " + "; ".join(rl) + ".\n")
            rows = []
            for m in method_list(cfg):
                row = [method_label(m), fmt_time(warm[(d, m, a)])]
                row += [err_cell(q, values[(d, m, a)][q], ref[(d, q, a)]) for q in ALLQ]
                rows.append(row)
            P.append(md_table(["method", "warm / α"] + [f"err {SYM[q]}" for q in ALLQ], rows))
            P.append("")
            rows = []
            for nl in (True,):
                for K in cfg["hcs_orders"]:
                    rows.append([f"hcs K={K} {'nl' if nl else 'lin'}", fmt_time(hwarm[(d, nl, K, a)])]
                                + [err_cell(q, hvalues[(d, nl, K, a)][q], ref[(d, q, a)]) for q in ("zeta", "a2")])
            P.append("<details><summary>HCS alone: hcs(alpha, dim, order=K, nonlinear=True, method='sonine') time and error</summary>\n")
            P.append(md_table(["hcs", "warm / α", f"err {SYM['zeta']}", f"err {SYM['a2']}"], rows))
            P.append("\n</details>\n")

    # --- 4
    P.append("## 4. Where each method is good to 1 %, 0.1 %, 1e-6\n")
    P.append("Derived from the tables of section 3: a method is *within t* at (d, α) when its error plus the reference "
             "uncertainty is at most t; for the `sonine` families \"N ≥ n\" means every order from n to "
             f"{cfg['orders'][-1]} is within t (a single lucky order is not credited), followed by the warm time per α "
             f"value at N = n. ζ* and a2 of the `sonine` method depend only on K (= {cfg['K']} here), not on N or the "
             "weight. Only the grid α ∈ {" + ", ".join(f"{a:g}" for a in cfg["alphas"]) + "} is assessed.\n")
    for p in paragraphs(cfg, values, warm, ref, hvalues, hwarm):
        P.append(p + "\n")

    # --- 5
    P.append("## 5. Tolerance-driven selection\n")
    P.append("`transport(alpha, dim, tol=tol)` (all three of η*, κ*, μ*) walks the ladder of "
             "`granular_transport.selection` per α: the shipped converged series (section 7) where they meet `tol`, "
             "else the radial solver at level 4, else, flagged not converged, the rung with the smaller relative "
             "error estimate. Chosen rung (`r.metadata[\"selection\"]`), ✓ converged / ✗ not, and the largest "
             "relative error estimate of the three.\n")
    header = ["α"] + [f"d = {d}, tol = {tol:g}" for d in cfg["dims"] for tol in cfg["sel_tols"]]
    rows = []
    for i, a in enumerate(cfg["sel_alphas"]):
        row = [f"{a:g}"]
        for d in cfg["dims"]:
            for tol in cfg["sel_tols"]:
                ch, cv, rel, _ = sel[(d, tol)]
                row.append(f"{ch[i]} {'✓' if cv[i] else '✗'} ({fmt_e(rel[i])})")
        rows.append(row)
    P.append(md_table(header, rows))
    P.append("")
    for d in cfg["dims"]:
        for tol in cfg["sel_tols"]:
            ch, cv, rel, dt = sel[(d, tol)]
            ok = [a for a, c in zip(cfg["sel_alphas"], cv) if c]
            bad = [a for a, c in zip(cfg["sel_alphas"], cv) if not c]
            P.append(f"- d = {d}, tol = {tol:g}: met at α = {alpha_list(ok) if ok else 'none'}"
                     + (f"; not met at α = {alpha_list(bad)} (best available returned, flagged)" if bad else "")
                     + f". Wall time of the call for the whole grid {fmt_time(dt)}.")
    P.append("")
    P.append("The wall times are indicative only (the grid runs alongside other work): the series cost "
             "microseconds, a level-4 solve about a second per α value.")
    P.append("")

    # --- 6
    P.append(radial_md)
    return "\n".join(P) + "\n"


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="smoke test: small grid, under a minute")
    p.add_argument("--out", default=os.path.join(ROOT, "docs"), help="output directory (accuracy.md, figures/)")
    args = p.parse_args(argv)
    warnings.simplefilter("ignore")  # NotConvergedWarning: the page reports convergence itself
    t_start = time.perf_counter()
    cfg = settings(args.quick)

    def stage(msg):
        print(f"[{time.perf_counter() - t_start:6.1f} s] {msg}", file=sys.stderr, flush=True)

    stage("cold first calls (fresh interpreters)")
    cold = cold_data(cfg)
    stage("warm timings: transport")
    values, warm = timing_data(cfg)
    stage("warm timings: hcs")
    hvalues, hwarm = hcs_timing(cfg)
    # untimed work from here on: the selection grid runs in a forked process alongside the rest
    stage("tolerance-driven selection (child process) + convergence, anchors, references")
    import multiprocessing

    pool = multiprocessing.get_context("fork").Pool(1)
    sel_job = pool.apply_async(selection_data, (cfg,))
    seq = convergence_data(cfg)
    a2seq, _ = hcs_sequences(cfg)
    dsmc, dsmc_src = dsmc_values(cfg, args.quick)
    conv_lines, _ = convergence_statements(seq, cfg)
    hcs_tab, hcs_lines, _ = hcs_tables(a2seq, cfg, dsmc)
    elastic_md, _ = elastic_section(cfg)
    ref = references(cfg, dsmc)
    stage("radial solver against resolution")
    rcfg = radial_accuracy.settings(args.quick)
    rvalues, rtimes = radial_accuracy.convergence_data(rcfg)
    stage("waiting for the selection grid")
    sel = sel_job.get()
    pool.close()
    pool.join()
    stage("figures")
    figdir = os.path.join(args.out, "figures")
    figs = figures(cfg, seq, a2seq, dsmc, values, warm, ref, hvalues, hwarm, figdir)
    radial_accuracy.figure(rcfg, rvalues, os.path.join(figdir, "accuracy_radial_convergence.png"))
    figs.append("accuracy_radial_convergence.png")
    runtime = time.perf_counter() - t_start
    page = build_page(cfg, args.quick, (seq, a2seq, dsmc, dsmc_src, ref, values, warm, hvalues, hwarm, cold, sel, figs,
                                        conv_lines, hcs_tab, hcs_lines, elastic_md), runtime,
                      radial_accuracy.section_md(rcfg, rvalues, rtimes))
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "accuracy.md")
    begin, end = "<!-- BEGIN converged certificate", "<!-- END converged certificate -->"
    if os.path.exists(path):  # keep the section that scripts/make_converged.py writes
        with open(path, encoding="utf-8") as fh:
            old = fh.read()
        if begin in old and end in old:
            page = page.rstrip("\n") + "\n\n" + old[old.index(begin):old.index(end) + len(end)] + "\n"
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(page)
    stage(f"wrote {os.path.join(args.out, 'accuracy.md')} and {len(figs)} figures in {figdir}")


if __name__ == "__main__":
    main()
