"""docs/validation.md, "Transport coefficients by Green-Kubo DSMC" (scripts/make_validation_transport.py).

The rendered tables must be those of the recorded runs (docs/data/validation_transport*.jsonl),
and the comparisons must be recomputed from independent references, not copied: Pekeris &
Alterman, Proc. Natl. Acad. Sci. USA 43, 998 (1957) (eta* = 1.016034, kappa* = 1.025218 at
alpha = 1, d = 3) and the converged solver ``granular_transport.transport`` (the radial method,
an independent numerical route), evaluated here. No DSMC is run.
"""
import json
import math
import os
import re
import subprocess

import numpy as np
import pytest

import granular_transport as gt

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DOC = os.path.join(REPO, "docs", "validation.md")
DATA = os.path.join(REPO, "docs", "data", "validation_transport.jsonl")
DATA_N = os.path.join(REPO, "docs", "data", "validation_transport_finite_n.jsonl")
DATA_X = os.path.join(REPO, "docs", "data", "validation_transport_extra.jsonl")
PA = {"eta": 1.016034, "kappa": 1.025218}
SYM = {"η*": "eta", "κ*": "kappa", "μ*": "mu"}
ALPHAS = (1.0, 0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3, 0.2, 0.1, 0.0)


def _rows(path):
    with open(path, encoding="utf-8") as fh:
        return [json.loads(line) for line in fh if line.strip()]


def _section():
    with open(DOC, encoding="utf-8") as fh:
        doc = fh.read()
    assert "## Transport coefficients by Green–Kubo DSMC" in doc
    return doc.split("<!-- BEGIN transport:", 1)[1].split("<!-- END transport -->", 1)[0]


def _table(section, dim):
    """{(alpha, coefficient): cells} of the d = dim table."""
    part = section.split(f"### d = {dim}\n", 1)[1].strip().split("\n\n", 1)[0]
    out = {}
    for line in part.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) > 10 and cells[1] in SYM:
            out[(float(cells[0]), SYM[cells[1]])] = cells
    return out


def test_grid_complete_and_trusted():
    rows = _rows(DATA)
    assert sorted((int(r["dim"]), r["alpha"]) for r in rows) == sorted((d, a) for d in (2, 3) for a in ALPHAS)
    for r in rows:
        assert r["run_too_short"] == 0.0 and r["diagnostics"]["messages"] == [], (r["dim"], r["alpha"])
        assert r["windows_per_replica"] >= 100
        assert r["particles"] == 1000 and r["replicas"] == 16 and r["basis"] == 3


def test_rendered_table_is_the_recorded_data():
    rows = _rows(DATA)
    section = _section()
    for dim in (3, 2):
        table = _table(section, dim)
        for r in (r for r in rows if int(r["dim"]) == dim):
            for c in ("eta", "kappa", "mu"):
                cells = table[(r["alpha"], c)]
                v, e = (float(x) for x in cells[2].split("±"))
                assert (v, e) == (round(r[c], 4), round(r[c + "_err"], 4)), cells
                # reference recomputed independently of the JSON: PA at alpha = 1, d = 3, else the converged solver
                if r["alpha"] == 1.0 and dim == 3 and c in PA:
                    ref = PA[c]
                    assert "(PA)" in cells[4]
                else:
                    ref = float(getattr(gt.transport(r["alpha"], dim), c))
                assert float(cells[4].split()[0]) == pytest.approx(ref, abs=6e-5)
                assert float(cells[5]) == pytest.approx((r[c] - ref) / r[c + "_err"], abs=0.051)
                # target marks: 1 % (eta*, kappa*), 3 % (mu*)
                if cells[3] != "–":
                    target = 0.03 if c == "mu" else 0.01
                    assert cells[3].endswith("✓") == (r[c + "_err"] / abs(r[c]) <= target), cells


def test_elastic_limit_against_pekeris_alterman():
    """alpha = 1, d = 3: eta*, kappa* within 2 error bars of PA, and the error bars meet the 1 % target."""
    r = next(r for r in _rows(DATA) if int(r["dim"]) == 3 and r["alpha"] == 1.0)
    for c in ("eta", "kappa"):
        assert abs(r[c] - PA[c]) < 2 * r[c + "_err"], (c, r[c], r[c + "_err"])
        assert r[c + "_err"] < 0.01 * r[c]


def test_finite_n_fit_is_the_recorded_data():
    if not os.path.exists(DATA_N):
        pytest.skip("finite-N series not recorded")
    rows = sorted(_rows(DATA_N), key=lambda r: r["particles"])
    assert all(r["alpha"] == 0.5 and int(r["dim"]) == 3 for r in rows)
    tot = {round(r["particles"] * r["requested_collisions"]) for r in rows}
    assert len(tot) == 1                                     # equal total collisions per replica
    n = np.array([r["particles"] for r in rows], float)
    y = np.array([r["eta"] for r in rows])
    e = np.array([r["eta_err"] for r in rows])
    A = np.vstack([np.ones_like(n), 1 / n]).T / e[:, None]
    cov = np.linalg.inv(A.T @ A)
    a = (cov @ A.T @ (y / e))[0]
    m = re.search(r"\*\*a = ([0-9.]+) ± ([0-9.]+)\*\*", _section())
    assert m, "fit result not rendered"
    assert float(m.group(1)) == round(a, 4) and float(m.group(2)) == round(math.sqrt(cov[0, 0]), 4)


def test_strong_dissipation_basis_table_is_the_recorded_data():
    """The K = 4 reruns of grid points: the same trajectory (their K = 3 values are the grid's), and the
    rendered deficit, basis steps and remainder recomputed from the JSON and the converged solver."""
    grid = {(int(r["dim"]), r["alpha"], int(r["seed"])): r for r in _rows(DATA)}
    reruns = [r for r in _rows(DATA_X) if r["series"] == "basis-4"
              and (int(r["dim"]), r["alpha"], int(r["seed"])) in grid]
    assert len(reruns) >= 3
    part = _section().split("**Strong dissipation: the basis remainder.**", 1)[1].split("\n\n", 2)[1]
    table = {}
    for line in part.splitlines()[2:]:
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        table[(int(cells[0]), float(cells[1]), SYM[cells[2]])] = cells
    for r4 in reruns:
        g = grid[(int(r4["dim"]), r4["alpha"], int(r4["seed"]))]
        bc = r4["basis_check"]
        assert (r4["a2"], r4["zeta"]) == (g["a2"], g["zeta"])  # the same trajectory
        for c in ("eta", "kappa", "mu"):
            if r4["window_" + c] == g["window_" + c]:       # the same analysis: the grid's K = 3 value
                assert abs(bc["3"][c] - g[c]) <= 1e-12 * abs(g[c]), (r4["dim"], r4["alpha"], c)
            conv = float(getattr(gt.transport(r4["alpha"], int(r4["dim"])), c))
            cells = table[(int(r4["dim"]), r4["alpha"], c)]
            assert [float(x) for x in cells[3].split(",")] == [round(bc[k][c], 4) for k in ("1", "2", "3", "4")]
            assert float(cells[4]) == pytest.approx(conv, abs=6e-5)
            dev, z = re.match(r"([+-][0-9.]+)% \(([+-][0-9.]+) σ\)", cells[5]).groups()
            assert float(dev) == pytest.approx(100 * (bc["3"][c] / conv - 1), abs=0.0051)
            assert float(z) == pytest.approx((bc["3"][c] - conv) / g[c + "_err"], abs=0.051)
            assert float(cells[6].rstrip("%")) == pytest.approx(100 * (bc["4"][c] / bc["3"][c] - 1), abs=0.0051)
            assert float(cells[8]) == pytest.approx((bc["4"][c] - conv) / g[c + "_err"], abs=0.051)


def test_no_link_to_the_removed_draft():
    name = "validation_transport" + "_draft"          # the page merged into docs/validation.md
    out = subprocess.run(["git", "grep", "-n", name], cwd=REPO, capture_output=True, text=True)
    assert out.stdout == "", out.stdout
    assert not os.path.exists(os.path.join(REPO, "docs", name + ".md"))


def test_repeated_runs_and_their_replicas_are_the_recorded_data():
    """The d = 2, alpha = 0.2, N = 4000 runs repeated with several seeds: the rendered unweighted mean of
    kappa* and the skewness of its single-replica estimates are recomputed here from the JSON (numpy
    mean and the third standardised moment), and the averaged 1/N fit reduces to the plain one where
    each N has one run. Catches a text not regenerated after new runs, a weighted mean passed off as
    the unweighted one, and replicas of another point pooled in."""
    runs = [r for r in _rows(DATA_X) if r["series"] == "finite-N" and int(r["dim"]) == 2 and r["alpha"] == 0.2
            and int(r["particles"]) == 4000]
    assert len(runs) >= 4
    x = np.array([r["kappa"] for r in runs])
    reps = np.array([v for r in runs if "replica_values" in r for v in r["replica_values"]["kappa"]])
    assert len(reps) == 16 * sum("replica_values" in r for r in runs) >= 32
    z = (reps - reps.mean()) / reps.std()
    line = next(line for line in _section().splitlines() if line.startswith("- d = 2, α = 0.2, N = 4000,"))
    assert f"κ* mean {x.mean():.4f} ± {x.std(ddof=1) / math.sqrt(len(x)):.4f}" in line, line
    assert f"skewness {np.mean(z ** 3):+.2f}" in line, line
    # the single-replica estimates straddle the run values: their mean is not below the lowest run
    assert reps.mean() > x.min()
    import importlib.util
    spec = importlib.util.spec_from_file_location("mvt", os.path.join(REPO, "scripts", "make_validation_transport.py"))
    mvt = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mvt)
    one_each = [r for r in _rows(DATA_X) if r["series"] == "finite-N" and int(r["dim"]) == 3 and r["alpha"] == 0.1]
    assert len({int(r["particles"]) for r in one_each}) == len(one_each) >= 2
    for c in ("eta", "kappa", "mu"):
        assert np.allclose(mvt.fit_finite_n_averaged(one_each, c), mvt.fit_finite_n(one_each, c), rtol=1e-12, atol=1e-12)
    # four runs at one N: the unweighted mean, with the larger of the two standard errors
    fake = [dict(particles=n, kappa=v, kappa_err=e) for n, v, e in
            ((250, 1.0, 0.01), (1000, 1.1, 0.01), (4000, 1.2, 0.01), (4000, 1.4, 0.05), (4000, 1.3, 0.01), (4000, 1.5, 0.01))]
    merged_mean = np.mean([1.2, 1.4, 1.3, 1.5])
    direct = mvt.fit_finite_n([dict(particles=250, kappa=1.0, kappa_err=0.01), dict(particles=1000, kappa=1.1, kappa_err=0.01),
                               dict(particles=4000, kappa=merged_mean, kappa_err=np.std([1.2, 1.4, 1.3, 1.5], ddof=1) / 2)],
                              "kappa")
    assert np.allclose(mvt.fit_finite_n_averaged(fake, "kappa"), direct, rtol=1e-12)
