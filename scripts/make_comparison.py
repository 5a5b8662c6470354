"""Strong dissipation: first Sonine, modified Sonine, high-order Sonine and the Sonine-free solver.

Writes docs/comparison.md (alpha = 0.5, 0.3, 0.1; d = 2, 3).  Run: python scripts/make_comparison.py
"""
import os
import sys
import time
import warnings

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from granular_transport import __version__, transport  # noqa: E402

ALPHAS = (0.5, 0.3, 0.1)
Q = ("eta", "kappa", "mu")
SYMBOL = {"eta": "η*", "kappa": "κ*", "mu": "μ*"}


#: alpha grid of the first-Sonine overestimate of kappa* (the published statement below names alpha <~ 0.7)
SCAN = (0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3, 0.2, 0.1, 0.0)


def published_section():
    """Published simulation results, as far as their text was available offline, against this project."""
    al = np.array(SCAN)
    out = ["## Published simulations", "",
           "Numerical simulation values of η*, κ*, μ* (Brey & Ruiz-Montero, Phys. Rev. E 70, 051301 (2004); "
           "Brey, Ruiz-Montero, Maynar, García de Soria, J. Phys.: Condens. Matter 17, S2489 (2005); "
           "Montanero, Santos, Garzó, Physica A 376, 75 (2007); Garzó, Santos, Montanero, Physica A 376, 94 "
           "(2007)) could not be read offline: only the abstracts of the two Physica A papers were available "
           "(ar5iv copies of cond-mat/0604078 and cond-mat/0604079), and they hold no tabulated values. "
           "Their published conclusions, quoted, set against this project's converged values (d = 3; the "
           "abstracts do not state the dimension, the simulations cited are of hard spheres):", ""]
    rows = {m: transport(al, dim=3, method=m, warn=False) for m in ("converged", "first-sonine", "modified-sonine")}

    def dev(m, q):
        ref = getattr(rows["converged"], q)
        return (getattr(rows[m], q) - ref) / np.abs(ref)

    kf, km = dev("first-sonine", "kappa"), dev("modified-sonine", "kappa")
    ef, em = dev("first-sonine", "eta"), dev("modified-sonine", "eta")
    mf, mm = dev("first-sonine", "mu"), dev("modified-sonine", "mu")
    out += ["| α | " + " | ".join(f"{a:g}" for a in SCAN) + " |", "|---|" + "---|" * len(SCAN),
            "| κ*: first Sonine vs converged | " + " | ".join(f"{x:+.1%}" for x in kf) + " |",
            "| κ*: modified Sonine vs converged | " + " | ".join(f"{x:+.1%}" for x in km) + " |",
            "| μ*: first Sonine vs converged | " + " | ".join(f"{x:+.1%}" for x in mf) + " |",
            "| μ*: modified Sonine vs converged | " + " | ".join(f"{x:+.1%}" for x in mm) + " |",
            "| η*: first Sonine vs converged | " + " | ".join(f"{x:+.1%}" for x in ef) + " |",
            "| η*: modified Sonine vs converged | " + " | ".join(f"{x:+.1%}" for x in em) + " |", ""]
    low = al <= 0.7 + 1e-12
    first_5 = max((a for a, k in zip(SCAN, kf) if k > 0.05), default=float("nan"))
    high = al >= 0.8 - 1e-12
    out.append("- Montanero, Santos, Garzó (2007), DSMC of the (modified) thermal conductivity, in agreement with "
               "the Green–Kubo data of Brey et al. (2005): *\"the first Sonine approximation dramatically "
               "overestimates the thermal conductivity for high inelasticity (α≲0.7)\"*. Here first Sonine "
               f"is within {np.abs(kf[high]).max():.1%} of the converged κ* for α ≥ 0.8, and overestimates it by "
               f"{kf[al == 0.7][0]:.1%} at α = 0.7 and by up to {kf[low].max():.0%} on α = 0.7 … 0"
               f"{', growing steadily as α decreases' if np.all(np.diff(kf[low]) > 0) else ''} "
               f"({'consistent' if np.all(kf[low] > 0) and kf[low].max() > 0.2 else 'NOT consistent'} with the "
               f"statement; the overestimate first exceeds 5 % at α = {first_5:g} on this grid).")
    closer = int(np.sum((np.abs(km) < np.abs(kf)) & (np.abs(mm) < np.abs(mf)) & low))
    out.append("- Garzó, Santos, Montanero (2007): *\"the modified approximation significantly improves the "
               "estimates for the heat flux transport coefficients at strong dissipation\"*. Here modified Sonine "
               f"is closer than first Sonine for both κ* and μ* at {closer} of the {int(low.sum())} values "
               f"α ≤ 0.7 (largest deviations {np.abs(km[low]).max():.0%} and {np.abs(mm[low]).max():.0%} against "
               f"{np.abs(kf[low]).max():.0%} and {np.abs(mf[low]).max():.0%}).")
    eta_closer = int(np.sum(np.abs(em) <= np.abs(ef)))
    out.append("- The same abstract: *\"the slight discrepancies between simulation and the standard first Sonine "
               "estimates for the shear viscosity [...] are also partially corrected by the modified "
               f"approximation\"*. Here first Sonine is off in η* by at most {np.abs(ef).max():.1%} on α = 0.9 … 0 "
               f"(at most {np.abs(ef[al >= 0.5 - 1e-12]).max():.1%} for α ≥ 0.5), and modified Sonine is at least "
               f"as close at {eta_closer} of the {len(SCAN)} α values.")
    out.append("- These are qualitative checks. A quantitative one against published simulation values needs "
               "those values (tables or digitised figures of the papers above), which are not in this "
               "repository; the project's own DSMC (docs/validation.md) checks the HCS (a2, ζ*), and "
               "docs/dsmc.md describes it.")
    return out


def main(out=os.path.join(ROOT, "docs", "comparison.md")):
    warnings.simplefilter("ignore")
    t0 = time.time()
    lines = ["# Strong dissipation: which approximation to trust", "",
             f"Generated by `python scripts/make_comparison.py` (granular_transport {__version__}). "
             "Reference: the default method `converged`, the certified series of the Sonine-free radial solver "
             "(docs/beyond_sonine.md, docs/accuracy.md section 7), converged at every alpha (its error bound is "
             "shown). `sonine` is N = 8, K = 6, Maxwellian weight (the `sonine` default), with its error measured "
             "against the converged value.", ""]
    verdicts = []
    for dim in (3, 2):
        rows = {}
        for a in ALPHAS:
            ref = transport(a, dim=dim)
            rows[a] = {"converged": ref,
                       "first-sonine": transport(a, dim=dim, method="first-sonine", warn=False),
                       "modified-sonine": transport(a, dim=dim, method="modified-sonine", warn=False),
                       "sonine N=8 K=6": transport(a, dim=dim, method="sonine", warn=False)}
        lines += [f"## d = {dim}", "", "| α | quantity | converged (± error) | first Sonine | modified Sonine | "
                  "Sonine N=8, K=6 (± estimate) |", "|---|---|---|---|---|---|"]
        for a in ALPHAS:
            r = rows[a]
            for q in Q:
                ref = getattr(r["converged"], q)

                def rel(m):
                    return (getattr(r[m], q) - ref) / abs(ref)

                s = r["sonine N=8 K=6"]
                lines.append(f"| {a} | {SYMBOL[q]} | {ref:.5f} (± {getattr(r['converged'], q + '_err'):.1e}) | "
                             f"{getattr(r['first-sonine'], q):.4f} ({rel('first-sonine'):+.1%}) | "
                             f"{getattr(r['modified-sonine'], q):.4f} ({rel('modified-sonine'):+.1%}) | "
                             f"{getattr(s, q):.4g} ± {getattr(s, q + '_err'):.1g} ({rel('sonine N=8 K=6'):+.1%}) |")
                verdicts.append((dim, a, q, abs(rel("first-sonine")), abs(rel("modified-sonine"))))
        lines.append("")
    lines += ["## Verdict", ""]
    for q in Q:
        mod_better = [v for v in verdicts if v[2] == q and v[4] < v[3]]
        worst_mod = max(v[4] for v in verdicts if v[2] == q)
        worst_first = max(v[3] for v in verdicts if v[2] == q)
        lines.append(f"- {SYMBOL[q]}: the modified Sonine approximation is closer to the converged value in "
                     f"{len(mod_better)} of {sum(1 for v in verdicts if v[2] == q)} cases (largest deviation "
                     f"{worst_mod:.0%}, against {worst_first:.0%} for first Sonine).")
    lines += ["- The high-order Sonine result (N = 8, K = 6) is flagged not converged at these alpha values (its "
              "measured error is of the order of the value or larger at alpha <= 0.3); the default `converged` "
              "is the answer at every alpha.", ""]
    lines += published_section()
    lines += ["", f"Runtime {time.time() - t0:.0f} s."]
    with open(out, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
