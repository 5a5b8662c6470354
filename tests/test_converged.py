"""The shipped converged representation: its certificate, its regeneration and its use as the default.

References: fresh solves of the radial solver (granular_transport.ce.radial, cooling_state.radial)
at the level of the data file (the representation must reproduce them within the stored
certificate), and the independent level-4 radial solutions of tests/data/radial_reference.json (a
finer discretisation; the reported error must cover the difference).
"""
import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import granular_transport as gt
from granular_transport.symbolic import converged as cv

REPO = Path(__file__).resolve().parent.parent
DATA = json.loads(Path(cv.DATA_FILE).read_text())
#: Reproducibility of a fresh radial solve across machines: the BLAS kernels (chosen by the CPU) change
#: the last bits, and the condition of the radial systems (up to ~6e10) amplifies them to ~1e-9 relative
#: (measured between the recording machine and the CI machine of 2026-12-22).
REPRO_RTOL = 1e-8
#: The fitted tail slope of the speed distribution (far tail, where the distribution is ~1e-11) moves
#: more: up to 1e-4 relative (d = 3) between the same two machines, still below its certified accuracy
#: (max_rel 4.5e-4 in d = 3, 3.4e-3 in d = 2, stored in the data file).
REPRO_RTOL_Q = {"tail_slope": 3e-4}
REFERENCE = json.loads((REPO / "tests" / "data" / "radial_reference.json").read_text())


def _script():
    spec = importlib.util.spec_from_file_location("make_converged", REPO / "scripts" / "make_converged.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_certificate_meets_the_targets():
    """<= 1e-7 relative for eta*, kappa*, zeta*, mu*; <= 1e-9 absolute where mu*, zeta* vanish (alpha -> 1)
    and for a2 (which crosses zero near alpha = 0.7), over >= 2000 check values per dimension."""
    for dim in ("2", "3"):
        d = DATA["dims"][dim]
        assert len(d["check_alpha"]) >= 2000
        assert not set(d["check_alpha"]) & set(d["node_alpha"])
        a = np.array(d["check_alpha"])
        assert np.sum(a < 0.03) >= 300 and np.sum(a > 0.97) >= 300 and np.sum(abs(a - 0.707) < 0.04) >= 300
        # deviation <= max(1e-7 |value|, 1e-9) at every check value
        for q in ("eta", "kappa", "zeta", "mu", "a2"):
            assert d["quantities"][q]["certificate"]["max_target_ratio"] <= 1.0, (dim, q)
        for q in ("eta", "kappa"):  # no zero anywhere: plainly relative
            assert d["quantities"][q]["certificate"]["max_rel"] <= 1e-7, (dim, q)
        assert d["quantities"]["a2"]["certificate"]["max_abs"] <= 1e-9, dim


def test_parameters_are_the_scripts():
    mod = _script()
    p = DATA["parameters"]
    assert p["level"] == mod.LEVEL >= 3 and p["nodes"] == mod.NODES and p["seed"] == mod.SEED
    assert p["cut"] == mod.CUT and p["cut_hcs"] == mod.CUT_HCS
    for dim in ("2", "3"):
        np.testing.assert_array_equal(DATA["dims"][dim]["node_alpha"], mod.nodes(p["nodes"]))
        np.testing.assert_array_equal(DATA["dims"][dim]["check_alpha"], mod.check_alphas())
    assert DATA["generated_by"] == "scripts/make_converged.py"


def test_series_are_the_fit_of_the_stored_node_values():
    """Regenerate the coefficients from the stored solves at the nodes: the same numbers."""
    mod = _script()
    for dim in ("2", "3"):
        d = DATA["dims"][dim]
        a = np.array(d["node_alpha"])
        for q, e in d["quantities"].items():
            g = (np.array(e["node_values"]) - e["offset"]) / mod.factor(e["factor"], a)
            # the same least-squares fit; its last bits depend on the BLAS kernels of the CPU
            np.testing.assert_allclose(mod.series(a, g, mod.cut_for(q, DATA["parameters"]["cut"])), e["coef"],
                                       rtol=1e-12, atol=1e-14, err_msg=(dim, q))


@pytest.mark.slow
def test_fresh_solves_at_some_nodes_equal_the_stored_ones():
    """A part of the regeneration: the radial solver still gives the stored node values."""
    mod = _script()
    rng = np.random.default_rng(1)
    for dim in (2, 3):
        d = DATA["dims"][str(dim)]
        idx = np.sort(rng.choice(len(d["node_alpha"]), 3, replace=False))
        fresh = mod.solve_fresh([d["node_alpha"][i] for i in idx], dim, DATA["parameters"]["level"])
        for q, e in d["quantities"].items():
            np.testing.assert_allclose(fresh[q], np.array(e["node_values"])[idx], rtol=REPRO_RTOL_Q.get(q, REPRO_RTOL), atol=1e-13,
                                       err_msg=(dim, q))


@pytest.mark.slow
def test_certificate_on_a_random_subset_of_its_check_values():
    """Every run: at least 50 of the check values (30 per dimension), fresh radial solves, the series
    within the stored certificate of each value's alpha bin."""
    seed = int(os.environ.get("GT_CERTIFICATE_SEED", np.random.SeedSequence().entropy % 2**32))
    print(f"certificate subset seed {seed} (GT_CERTIFICATE_SEED={seed} to repeat)")
    mod = _script()
    rng = np.random.default_rng(seed)
    for dim in (2, 3):
        d = DATA["dims"][str(dim)]
        alpha = np.sort(rng.choice(d["check_alpha"], 30, replace=False))
        fresh = mod.solve_fresh(alpha.tolist(), dim, DATA["parameters"]["level"])
        rep = cv.representation(dim)
        bins = np.minimum((alpha * rep.bins).astype(int), rep.bins - 1)
        vals, _ = cv.evaluate(alpha, dim)
        for q in cv.QUANTITIES:
            cert = np.array(d["quantities"][q]["certificate"]["bins_abs"])[bins]
            dev = np.abs(vals[q] - fresh[q])
            # the certificate was measured against solves on another machine: allow their reproducibility
            assert np.all(dev <= cert * (1 + 1e-6) + REPRO_RTOL_Q.get(q, REPRO_RTOL) * np.abs(fresh[q]) + 1e-14), \
                (dim, q, seed, alpha[np.argmax(dev - cert)])


@pytest.mark.parametrize("dim", [2, 3])
def test_reported_error_covers_the_finer_level(dim):
    """Independent check of the error bound: the level-4 radial solutions (a finer discretisation,
    tests/data/radial_reference.json) lie within value +- err of the default method."""
    ref = REFERENCE["values"][str(dim)]
    alpha = np.array(ref["alpha"])
    r = gt.transport(alpha, dim=dim)
    for q in ("eta", "kappa", "mu", "zeta", "a2"):
        diff = np.abs(getattr(r, q) - np.array(ref[q]))
        # the level-4 value carries its own (smaller) error estimate
        assert np.all(diff <= getattr(r, q + "_err") + np.array(ref[q + "_err"])), (q, alpha[np.argmax(diff)])
    assert np.all(r.converged)


def test_default_is_converged_everywhere_and_cheap():
    """The README's first table: every alpha converged, positive kappa* and eta*, no warning."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for dim in (2, 3):
            r = gt.transport(np.linspace(0.0, 1.0, 101), dim=dim)
            assert np.all(r.converged) and r.method == "converged"
            assert np.all(r.eta > 1.0) and np.all(r.kappa > 1.0) and np.all(r.mu >= -1e-7)
            h = gt.hcs(np.linspace(0.0, 1.0, 101), dim=dim)
            assert np.all(h.converged) and h.method == "converged"
    # the exact zeros at alpha = 1 up to the solver's own discretisation error (in its error bound)
    r = gt.transport(1.0)
    assert r.zeta == 0.0 and abs(r.mu) <= r.mu_err and abs(r.a2) <= r.a2_err


def test_scalar_call_equals_the_array_path():
    for dim in (2, 3):
        for a in (0.0, 0.123, 0.5, 0.70710678, 1.0):
            one, arr = gt.transport(a, dim=dim), gt.transport(np.array([a, 0.5]), dim=dim)
            for q in ("eta", "kappa", "mu", "zeta", "a2"):
                assert getattr(one, q) == pytest.approx(getattr(arr, q)[0], rel=1e-15, abs=1e-17), (a, q)
                assert getattr(one, q + "_err") == getattr(arr, q + "_err")[0]
            assert one.converged and one.metadata == {**arr.metadata}
            assert one.diagnostics["data"] == arr.diagnostics["data"]


def test_distribution_matches_a_fresh_radial_solution():
    """phi(c) of the default method against the radial solver at the data's level (its own theta)."""
    alpha = np.array([0.05, 0.5, 0.95])
    c = np.linspace(0.0, 5.0, 26)
    got = gt.hcs(alpha).phi(c)
    want = gt.hcs(alpha, method="radial", level=DATA["parameters"]["level"]).phi(c)
    # the stored certificate of w = -ln phi: below 1e-6 for c <= 3, 1e-2 for c <= 5 (phi(5) ~ 1e-11 near alpha = 1)
    for dim_cert in (DATA["dims"]["3"]["distribution"]["certificate"],):
        assert dim_cert["max_abs_w_c0_2"] < 1e-6 and dim_cert["max_abs_w_c2_3"] < 1e-6
        assert dim_cert["max_abs_w_c4_5"] < 1e-2
    near = c <= 3.0
    np.testing.assert_allclose(got[:, near], want[:, near], rtol=1e-6)
    np.testing.assert_allclose(got, want, rtol=1e-2)
    # normalisation and temperature of phi (d = 3): int phi d^3c = 1, int c^2 phi d^3c = 3/2
    cc = np.linspace(0.0, 9.0, 4001)
    phi = gt.hcs(0.3).phi(cc)
    w = 4 * np.pi * cc ** 2 * phi
    assert np.trapezoid(w, cc) == pytest.approx(1.0, abs=1e-6)
    assert np.trapezoid(w * cc ** 2, cc) == pytest.approx(1.5, abs=1e-6)
    with pytest.raises(ValueError, match="c must be a speed"):
        gt.hcs(0.3).phi(9.5)


def _with_data_file(monkeypatch, tmp_path, text):
    path = tmp_path / "converged.json"
    if text is not None:
        path.write_text(text)
    monkeypatch.setattr(cv, "DATA_FILE", str(path))
    cv.data.cache_clear()
    cv.representation.cache_clear()
    return path


@pytest.mark.parametrize("text,match", [(None, "missing"), ('{"format": 1, "dims": {"2"', "truncated"),
                                        ('{"format": 99, "dims": {}}', "format 99")])
def test_bad_data_file_is_a_clear_error(monkeypatch, tmp_path, text, match):
    path = _with_data_file(monkeypatch, tmp_path, text)
    try:
        with pytest.raises(cv.ConvergedDataError, match=match) as info:
            gt.transport(np.array([0.5]))
        assert str(path) in str(info.value) and "scripts/make_converged.py" in str(info.value)
    finally:
        cv.data.cache_clear()
        cv.representation.cache_clear()


def test_default_call_imports_neither_sympy_nor_scipy():
    code = ("import sys, granular_transport as gt; gt.transport(0.3); gt.transport([0.1, 0.2], dim=2); "
            "gt.hcs(0.4).phi(1.0); print('sympy' in sys.modules, 'scipy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["False", "False"]
