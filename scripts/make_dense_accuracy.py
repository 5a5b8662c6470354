"""Write the dense-gas section of docs/accuracy.md: how far the Sonine approximations are from the
converged dense (Enskog) coefficients over (alpha, phi), and a figure.

Usage: ``python scripts/make_dense_accuracy.py [--check]`` (``--check``: exit 1 if the page block
differs from a fresh computation).  Every number is computed by the library at run time (about 2 s):
``transport(alpha, phi=phi, method=m)`` against the converged default, Carnahan-Starling (d = 3)
and Henderson (d = 2) contact values.
"""
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, ROOT)

DOC = os.path.join(ROOT, "docs", "accuracy.md")
FIGURE = os.path.join(ROOT, "docs", "figures", "dense_first_sonine_deviation.png")
BEGIN = "<!-- BEGIN dense accuracy: written by scripts/make_dense_accuracy.py; do not edit -->"
END = "<!-- END dense accuracy -->"
ALPHAS = (0.0, 0.2, 0.4, 0.6, 0.8, 0.9, 1.0)
PHIS = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5)
METHODS = ("first-sonine", "modified-sonine")
QUANTITIES = ("eta", "kappa", "mu")


def deviations(dim, method, q):
    """Relative deviation (method / converged - 1) on the PHIS x ALPHAS grid, and the converged values."""
    import granular_transport as gt

    a = np.array(ALPHAS)[None, :]
    p = np.array(PHIS)[:, None]
    conv = gt.transport(a, dim=dim, phi=p)
    approx = gt.transport(a, dim=dim, phi=p, method=method, warn=False)
    c, v = getattr(conv, q), getattr(approx, q)
    with np.errstate(invalid="ignore", divide="ignore"):
        rel = np.where(np.abs(c) > 1e-6, v / c - 1.0, 0.0)  # mu* = 0 at alpha = 1 (converged: within 1e-6)
    return rel, conv


def block():
    lines = [BEGIN, "", "## 8. The dense gas: Sonine approximations against the converged Enskog coefficients", "",
             "`python scripts/make_dense_accuracy.py`: relative deviation (approximation / converged − 1, in %) of "
             "`transport(alpha, phi=phi, method=...)` from the converged default, d = 3 with Carnahan–Starling "
             "χ and d = 2 with Henderson χ (the logarithmic derivative ∂ln χ/∂φ, docs/theory.md, Enskog §4.4).  "
             "`first-sonine` is the Garzó–Dufty (1999) set that MFIX `GD_99` implements; `modified-sonine` "
             "is Garzó–Tenneti–Subramaniam–Hrenya (2012).  At α = 1, where μ* = 0 (the converged value is 0 within its bound, 1e-6), the entry is 0.  The converged values "
             "carry error bounds of at most 1e-4 relative (`DenseTransportResult.errors`).", ""]
    for dim in (3, 2):
        for method in METHODS:
            for q in QUANTITIES:
                rel, _ = deviations(dim, method, q)
                lines += [f"**d = {dim}, {method}, {q}\\*** (rows φ, columns α):", "",
                          "| φ \\ α | " + " | ".join(f"{a:g}" for a in ALPHAS) + " |",
                          "|---|" + "---|" * len(ALPHAS)]
                for i, p in enumerate(PHIS):
                    lines.append(f"| {p:g} | " + " | ".join(f"{100 * r:+.1f}" for r in rel[i]) + " |")
                lines.append("")
    lines += ["![first Sonine against converged, dense gas](figures/dense_first_sonine_deviation.png)", "", END]
    return "\n".join(lines)


def figure(path=FIGURE):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import granular_transport as gt

    alpha = np.linspace(0, 1, 101)
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.5))
    for ax, q in zip(axes, QUANTITIES):
        for p in (0.1, 0.3, 0.5):
            c = getattr(gt.transport(alpha, dim=3, phi=p), q)
            f = getattr(gt.transport(alpha, dim=3, phi=p, method="first-sonine", warn=False), q)
            ax.plot(alpha, np.where(np.abs(c) > 1e-6, f / np.where(np.abs(c) > 1e-6, c, 1) - 1, 0) * 100, label=f"φ = {p}")
        ax.axhline(0, color="k", lw=0.5)
        ax.set_xlabel("α")
        ax.set_title(f"{q}*: first Sonine vs converged [%], d = 3")
    axes[0].legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def render(text, new):
    if BEGIN in text and END in text:
        return text[:text.index(BEGIN)] + new + text[text.index(END) + len(END):]
    return text.rstrip("\n") + "\n\n" + new + "\n"


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    with open(DOC, encoding="utf-8") as fh:
        text = fh.read()
    new = render(text, block())
    if "--check" in argv:
        return 0 if new == text else 1
    with open(DOC, "w", encoding="utf-8") as fh:
        fh.write(new)
    figure()
    return 0


if __name__ == "__main__":
    sys.exit(main())
