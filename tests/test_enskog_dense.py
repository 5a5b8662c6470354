"""Dense (Enskog) coefficients beyond first Sonine: the response decomposition, the radial dense
solver and ``transport(alpha, phi=...)``.

References, each test names its own: the exact sympy pair integrals of
``enskog.first_sonine.transfer_integrals`` (an independent route to the same integrals), momentum
conservation (exact), elastic Enskog theory (Chapman & Cowling ch. 16: at alpha = 1 the transfer
sources are proportional to the dilute ones and the collisional fluxes see only the first Sonine
coefficient), the derivation's first-Sonine closed forms (``enskog_closed_form``).
"""
import numpy as np
import pytest
import sympy

import granular_transport as gt
from granular_transport.ce.radial import RESOLUTIONS, transport_system
from granular_transport.collision.radial_quadrature import radial_rule
from granular_transport.collision.radial_transfer import pair_weights, transfer_kernels, transfer_kernels_tests
from granular_transport.enskog.chi import contact_value
from granular_transport.enskog.first_sonine import first_sonine, first_sonine_response, transfer_integrals
from granular_transport.enskog.radial_response import _constants, response_level
from granular_transport.enskog.response import DENSE_QUANTITIES, RESPONSE_NAMES, combine, propagate


def _maxwell_integrals(dim, alpha, a2):
    """The pair integrals of docs/theory.md, Enskog §5 by the speed-grid quadrature, HCS phi_M (1 + a2 S_2)."""
    n, cmax = 48, 9.0
    c, W = radial_rule(n, cmax, dim)
    x, X = c * c, cmax * cmax
    smax = np.sqrt(1 + X) - 1
    # S_1(x) = d/2 + 1 - x with x = s^2 + 2 s, as a Chebyshev series in y = 2 s/smax - 1
    py = np.polynomial.Polynomial([dim / 2 + 1, -2.0, -1.0])(np.polynomial.Polynomial([smax / 2, smax / 2]))
    cS1 = np.polynomial.chebyshev.poly2cheb(py.coef)
    nu = dim / 2 - 1
    S2 = (nu + 1) * (nu + 2) / 2 - (nu + 2) * x + x * x / 2
    h, dh = 1 + a2 * S2, a2 * (-(nu + 2) + x)
    phiM = np.pi ** (-dim / 2) * np.exp(-x)
    f, dphi = W * phiM * h, W * phiM * (dh - h)
    XA = -0.5 * (dim * f + 2 * x * dphi)
    K = transfer_kernels(c, alpha, dim, 3, X)
    Wt = pair_weights(tuple(c), dim)
    KA = np.tensordot(cS1, K[0], (0, 0))
    return {"I_A": f @ KA @ XA, "I_B": f @ KA @ f, "I_C": f @ K[1][0] @ (-2 * dphi),
            "I_P": f @ Wt["P"] @ (W * phiM), "I_q": f @ Wt["q"] @ (W * phiM * (dim / 2 + 1 - x)),
            "J2": f @ Wt["J2"] @ (2 * dphi), "J3": f @ Wt["J3"] @ (2 * dphi),
            "I_T": f @ Wt["G"] @ XA - XA @ Wt["G"] @ f, "I_p": f @ Wt["p"] @ f}


@pytest.mark.parametrize("dim", [2, 3])
def test_grid_transfer_integrals_equal_the_exact_ones(dim):
    # independent route: exact Gaussian moments in sympy (transfer_integrals), linear in a2; the
    # grid integrals at a2 = +-1e-3 give the value and the linear coefficient (the a2^2 terms cancel
    # in the symmetric difference).  Smooth integrands: 1e-12; those with odd powers of |g| along
    # sigma (J2, I_T; the kink at c1 = c2 limits Gauss-Legendre in speed): 1e-6.
    alpha = 0.37
    T = transfer_integrals(dim)
    al, a2s = sympy.symbols("alpha a2")
    i0, ip, im = (_maxwell_integrals(dim, alpha, a) for a in (0.0, 1e-3, -1e-3))
    for k, tol in [("I_A", 1e-12), ("I_B", 1e-12), ("I_C", 1e-12), ("I_q", 1e-12), ("J3", 1e-12), ("I_p", 1e-12),
                   ("J2", 1e-6), ("I_T", 1e-6)]:
        e = T[k if k != "I_q" else "I_q_maxwell"].subs(al, alpha)
        assert i0[k] == pytest.approx(float(e.subs(a2s, 0)), rel=tol, abs=1e-14), k
        if k not in ("I_q", "I_P"):  # these two have the Maxwellian in particle 2 on both routes
            lin = float(sympy.diff(e, a2s))
            assert (ip[k] - im[k]) / 2e-3 == pytest.approx(lin, rel=10 * tol, abs=1e-9), k
    assert i0["I_P"] == pytest.approx(float(T["I_P"].subs({al: alpha, a2s: 0})), rel=1e-12)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("alpha", [0.0, 0.5, 1.0])
def test_dense_sources_carry_no_momentum(dim, alpha):
    # exact: the A and B equations are solvable only if their sources carry no momentum; the
    # transfer part (with the radial HCS) must cancel the pressure part 2^{d-2}(1+alpha) and
    # 2^{d-1}(1+alpha) (docs/theory.md, Enskog §4.4) -- this fixes the normalisation n sigma^d / phi.
    sy = transport_system(alpha, dim, RESOLUTIONS[dim][1])
    disc, f, x = sy.hcs["disc"], sy.f, sy.x
    dphi = -f * disc.slope(sy.hcs["theta"], disc.c) / (2.0 * disc.c)
    XA = -0.5 * (dim * f + 2.0 * x * dphi)
    K = transfer_kernels_tests(disc.c, alpha, dim, {"vector": lambda xx: np.ones((1,) + np.shape(xx))})["vector"][0]
    nsd, _ = _constants(dim)
    pres = 0.5 * dim * f.sum()
    scale = 2 ** (dim - 1) * (1 + alpha) * pres
    assert abs(nsd * f @ K @ XA + 2 ** (dim - 2) * (1 + alpha) * pres) < 1e-6 * scale
    assert abs(nsd * f @ K @ f + 2 ** (dim - 1) * (1 + alpha) * pres) < 1e-12 * scale


@pytest.mark.parametrize("dim", [2, 3])
def test_elastic_limit_ratios_at_any_resolution(dim):
    # Chapman & Cowling ch. 16: at alpha = 1 the transfer source of each equation is the dilute
    # source times a constant, and the collisional flux depends on the first Sonine coefficient
    # only -- so kappa1/kappa0 = tq0/kappa0 = 3 2^{d-1}/(d+2), eta1/eta0 = tp0/eta0 = 2^d/(d+2),
    # whatever the discretisation; and kc, lc are the exact Maxwellian values 2^{2d+2}(d-1)/(pi(d+2)^2),
    # 2^{2d+2}/(pi(d+2)) (docs/theory.md, Enskog §6.3 at alpha = 1, a2 = 0).
    r = response_level(1.0, dim, RESOLUTIONS[dim][1])
    rq, re = 3 * 2 ** (dim - 1) / (dim + 2), 2 ** dim / (dim + 2)
    assert r["kappa1"] / r["kappa0"] == pytest.approx(rq, rel=1e-7)
    assert r["tq0"] / r["kappa0"] == pytest.approx(rq, rel=1e-12)
    assert r["tq1"] / r["kappa1"] == pytest.approx(rq, rel=1e-12)
    assert r["eta1"] / r["eta0"] == pytest.approx(re, rel=1e-7)
    assert r["tp0"] / r["eta0"] == pytest.approx(re, rel=1e-12)
    assert r["kc"] == pytest.approx(2 ** (2 * dim + 2) * (dim - 1) / (np.pi * (dim + 2) ** 2), rel=1e-6)
    assert r["lc"] == pytest.approx(2 ** (2 * dim + 2) / (np.pi * (dim + 2)), rel=1e-6)
    assert r["z10"] == 0.0 and r["z11"] == 0.0 and abs(r["mu0"]) < 1e-6


@pytest.mark.parametrize("dim", [2, 3])
def test_first_sonine_response_reproduces_the_direct_closed_forms(dim):
    # two assemblies of the same derivation: enskog_closed_form (each coefficient directly) and
    # the response split by powers of phi chi and phi D (response_closed_form) + combine()
    a = np.linspace(0.0, 1.0, 11)
    r = first_sonine_response(a, dim)
    for phi in (0.05, 0.3, 0.45):
        ref = first_sonine(a, phi, dim)
        cv = contact_value("carnahan-starling" if dim == 3 else "henderson", phi, dim)
        c = combine(r, phi, cv.chi, cv.dlnchi_dphi, a, dim)
        for q in DENSE_QUANTITIES:
            np.testing.assert_allclose(c[q], ref[q], rtol=1e-13, atol=1e-15, err_msg=q)


def test_propagate_is_the_linear_error_bound():
    # combine is linear in every response entry: the bound must equal |d q/d entry| err summed, which
    # a finite difference of combine checks (and it must not be zero where the entry matters)
    rng = np.random.default_rng(1)
    r = {k: rng.normal() for k in RESPONSE_NAMES}
    err = {k: 1e-3 * abs(rng.normal()) for k in RESPONSE_NAMES}
    args = (0.3, 2.1, 3.4, 0.6, 3)
    b = propagate(r, err, *args)
    base = combine(r, *args)
    want = {q: 0.0 for q in DENSE_QUANTITIES}
    for k in RESPONSE_NAMES:
        v = combine(dict(r, **{k: r[k] + err[k]}), *args)
        for q in DENSE_QUANTITIES:
            want[q] += abs(v[q] - base[q])
    for q in DENSE_QUANTITIES:
        assert b[q] == pytest.approx(want[q], rel=1e-9), q


@pytest.mark.parametrize("method,opts", [("first-sonine", {}), ("modified-sonine", {}), ("converged", {}),
                                         ("radial", {"level": 1}), ("sonine", {"order": 2, "hcs_order": 3})])
def test_phi_zero_is_the_dilute_method(method, opts):
    a = np.array([0.0, 0.35, 0.8, 1.0])
    dil = gt.transport(a, dim=3, method=method, warn=False, **opts)
    den = gt.transport(a, dim=3, phi=0.0, method=method, warn=False, **opts)
    for q in ("eta", "kappa", "mu"):
        np.testing.assert_allclose(getattr(den, q), getattr(dil, q), rtol=1e-14, atol=1e-15, err_msg=q)
    np.testing.assert_allclose(den.zeta0, dil.zeta, rtol=1e-14, atol=1e-15)
    assert np.all(den.p == 1.0) and np.all(den.lambda_ == 0.0) and np.all(den.zeta_U == 0.0)


def test_radial_elastic_dense_is_chapman_cowling_with_the_converged_kinetic_part():
    # Chapman & Cowling ch. 16 (d = 3): kappa = (1/chi) kappa0 (1 + 12/5 phi chi)^2 + 512/(25 pi) phi^2 chi
    # and eta = (1/chi) eta0 (1 + 8/5 phi chi)^2 + 768/(25 pi) phi^2 chi, with kappa0, eta0 the dilute
    # values at the same order; the radial kappa0, eta0 are the converged Pekeris-Alterman values
    phi = np.array([0.1, 0.3, 0.45])
    r = gt.transport(1.0, dim=3, phi=phi, method="radial", level=1)
    dil = gt.transport(1.0, dim=3, method="radial", level=1)
    chi = r.chi
    np.testing.assert_allclose(r.kappa, dil.kappa / chi * (1 + 2.4 * phi * chi) ** 2 + 512 / (25 * np.pi) * phi**2 * chi,
                               rtol=2e-7)
    np.testing.assert_allclose(r.eta, dil.eta / chi * (1 + 1.6 * phi * chi) ** 2 + 768 / (25 * np.pi) * phi**2 * chi,
                               rtol=2e-7)
    np.testing.assert_allclose(r.lambda_, 256 / (5 * np.pi) * phi**2 * chi, rtol=1e-6)
    np.testing.assert_allclose(r.p, 1 + 4 * phi * chi, rtol=1e-15)


def test_alpha_phi_grid_broadcasts_and_solves_each_alpha_once(monkeypatch):
    from granular_transport.solvers.first_sonine import FirstSonine

    seen = []
    orig = FirstSonine.solve_dense

    def spy(self, alpha, dim):
        seen.append(alpha.copy())
        return orig(self, alpha, dim)

    monkeypatch.setattr(FirstSonine, "solve_dense", spy)
    a = np.linspace(0, 1, 5)
    phi = np.linspace(0, 0.4, 3)[:, None]
    r = gt.transport(a, dim=3, phi=phi, method="first-sonine", warn=False)
    assert r.eta.shape == (3, 5) and r.phi.shape == (3, 5)
    assert len(seen) == 1 and seen[0].size == 5
    for i, p in enumerate(phi[:, 0]):
        np.testing.assert_allclose(r.eta[i], first_sonine(a, p, 3)["eta"], rtol=1e-13)


@pytest.mark.parametrize("kwargs,match", [
    ({"phi": -0.1}, "phi must be a packing fraction"),
    ({"phi": float("nan")}, "phi must be a packing fraction"),
    ({"phi": "0.2"}, "phi must be a packing fraction"),
    ({"phi": 0.7, "chi": "torquato"}, "phi"),   # beyond random close packing, 0.64
    ({"phi": 1.0}, "phi"),                       # the Carnahan-Starling pole
    ({"phi": 0.2, "chi": -1.0, "dlnchi_dphi": 1.0}, "chi"),
    ({"phi": 0.2, "chi": 2.0}, "dlnchi_dphi"),
    ({"phi": 0.2, "chi": "henderson"}, "dim=2"),
    ({"chi": "carnahan-starling"}, "pass phi="),
    ({"phi": [0.1, 0.2, 0.3], "alpha": [0.1, 0.2]}, "broadcast"),
    ({"phi": 0.2, "method": "sonine", "hcs_nonlinear": False}, "hcs_nonlinear is not an option"),
    ({"phi": 0.2, "method": "radial", "level": 9}, "level"),
    ({"phi": 0.2, "order": 4}, "order is not an option"),
])
def test_bad_dense_input_is_a_clear_error(kwargs, match):
    kwargs = dict(kwargs)
    alpha = kwargs.pop("alpha", 0.5)
    with pytest.raises(ValueError, match=match):
        gt.transport(alpha, dim=3, warn=False, **kwargs)


def test_first_sonine_dense_is_the_published_gd99_set():
    # Garzo & Dufty 1999 as transcribed in MFIX GT_PDE_GD (enskog.gd99_first_sonine, typed by hand),
    # with the logarithmic derivative the derivation settles (docs/theory.md, Enskog §4.4)
    from granular_transport.enskog import gd99_first_sonine as gd

    a = np.linspace(0.0, 1.0, 21)
    for phi in (0.1, 0.3, 0.5):
        r = gt.transport(a, dim=3, phi=phi, method="first-sonine", warn=False)
        cv = contact_value("carnahan-starling", phi, 3)
        o = gd.gd99(a, phi, cv.chi, cv.dchi_dphi, "log")
        for q, k in (("eta", "eta"), ("kappa", "kappa"), ("mu", "mu"), ("p", "p"), ("zeta0", "zeta0"),
                     ("lambda_", "gamma")):
            np.testing.assert_allclose(getattr(r, q), o[k], rtol=1e-12, atol=1e-14, err_msg=q)


# --- the shipped converged dense series -------------------------------------------------------

def test_dense_data_certificates_are_small_and_stored():
    # the certificate (largest deviation of the series from fresh radial solves at check alphas)
    # must be far below the solver's own error: 1e-7 of each entry's scale
    from granular_transport.symbolic.dense_converged import data

    raw = data()
    assert raw["generated_by"] == "scripts/make_dense_converged.py" and raw["parameters"]["level"] == 3
    for dim in ("2", "3"):
        for k, e in raw["dims"][dim].items():
            c = e["certificate"]
            assert c["max_abs"] <= 1e-7 * c["scale"], (dim, k)
            assert len(c["bins_abs"]) == len(e["solver_err_bins"]) == raw["parameters"]["bins"]


@pytest.mark.slow
@pytest.mark.parametrize("dim", [2, 3])
def test_dense_series_equal_fresh_radial_solves(dim):
    # regenerates a part of the data (scripts/make_dense_converged.py): fresh level-3 radial dense
    # responses at alphas that are neither nodes nor check points, against the series within the
    # error the library reports for them
    from granular_transport.enskog.radial_response import response_radial
    from granular_transport.symbolic.dense_converged import response

    alphas = np.array([0.013, 0.41, 0.777, 0.991])
    vals, errs = response(alphas, dim)
    for i, a in enumerate(alphas):
        v, _ = response_radial(float(a), dim, 3)
        for k in RESPONSE_NAMES:
            assert abs(vals[k][i] - v[k]) <= max(errs[k][i], 1e-12), (k, a)


def test_converged_dense_errors_bound_the_first_sonine_deviation():
    # the measured errors of first Sonine are |fs - converged| + converged bound: they must cover
    # the deviation from an independent solve (radial, level 2) -- the promise behind the error bars
    a = np.array([0.1, 0.5, 0.9])
    fs = gt.transport(a, dim=3, phi=0.3, method="first-sonine", warn=False)
    rad = gt.transport(a, dim=3, phi=0.3, method="radial", level=2)
    # the elementwise path (pairs of alpha and phi, no grid) gives the same errors as the grid path
    phis = np.array([0.3, 0.35, 0.4])
    pair = gt.transport(a, dim=3, phi=phis, method="first-sonine", warn=False)
    grid = gt.transport(a[None, :], dim=3, phi=phis[:, None], method="first-sonine", warn=False)
    for q in ("p", "eta", "kappa", "mu", "zeta_U"):
        np.testing.assert_allclose(pair.errors[q], np.diag(grid.errors[q]), rtol=1e-12, atol=1e-15, err_msg=q)
        np.testing.assert_allclose(getattr(pair, q), np.diag(getattr(grid, q)), rtol=1e-13, atol=1e-15, err_msg=q)
    for q in ("eta", "kappa", "mu"):
        assert np.all(np.abs(getattr(fs, q) - getattr(rad, q)) <= fs.errors[q] + rad.errors[q]), q
    assert np.all(fs.errors["p"] == 0.0) and np.all(rad.errors["p"] == 0.0)  # p* is exact in every method
    conv = gt.transport(a, dim=3, phi=0.3)
    for q in ("eta", "kappa", "mu", "lambda", "zeta_U"):
        att = "lambda_" if q == "lambda" else q
        assert np.all(np.abs(getattr(conv, att) - getattr(rad, att)) <= conv.errors[q] + rad.errors[q]), q


def test_dense_accuracy_block_is_current():
    # docs/accuracy.md section 8 is written by scripts/make_dense_accuracy.py from a fresh
    # computation; --check recomputes it and compares
    import importlib.util
    import os

    path = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scripts", "make_dense_accuracy.py")
    spec = importlib.util.spec_from_file_location("make_dense_accuracy", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert mod.main(["--check"]) == 0, "run python scripts/make_dense_accuracy.py"


# --- tables and the command line ---------------------------------------------------------------

@pytest.mark.filterwarnings("ignore::granular_transport.results.NotConvergedWarning")  # first Sonine at rtol 1e-2
def test_dense_table_layouts_and_formats():
    import json

    from granular_transport.io.dense_table import dense_table

    t = dense_table([0.5, 0.9], [0.1, 0.3], dim=3, method="first-sonine")
    assert len(t) == 4 and list(t.column("phi")) == [0.1, 0.1, 0.3, 0.3] and list(t.column("alpha")) == [0.5, 0.9] * 2
    r = gt.transport(np.array([0.5, 0.9])[None, :], dim=3, phi=np.array([0.1, 0.3])[:, None], method="first-sonine",
                     warn=False)
    np.testing.assert_array_equal(t.column("kappa"), r.kappa.ravel())
    js = json.loads(t.to_json())
    assert js["metadata"]["chi"] == "carnahan-starling" and js["metadata"]["method"] == "first-sonine"
    assert "lambda" in t.to_csv().splitlines()[0] and "\\begin{tabular}" in t.to_latex()
    assert t.to_markdown().count("\n|") >= 5
    m = dense_table([0.5, 0.9], [0.1, 0.3], dim=3, method="first-sonine", layout="matrix", quantity="mu")
    assert m.columns == ("alpha", "phi=0.1", "phi=0.3")
    np.testing.assert_array_equal(m.column("phi=0.3"), r.mu[1])
    with pytest.raises(ValueError, match="quantity"):
        dense_table(0.5, 0.1, layout="matrix", quantity="nonsense")
    with pytest.raises(ValueError, match="columns"):
        dense_table(0.5, 0.1, columns="alpha,bogus")


def test_cli_dense_table_and_bad_input(tmp_path):
    import io

    from granular_transport.io import cli

    def run(argv):
        out, err = io.StringIO(), io.StringIO()
        return cli.main(argv, stdout=out, stderr=err), out.getvalue(), err.getvalue()

    status, out, err = run(["table", "--alpha", "0.5,0.9", "--phi", "0,0.3", "--method", "first-sonine",
                            "--format", "csv"])
    assert status == 0, err
    rows = out.strip().splitlines()
    assert rows[0].startswith("alpha,phi,chi,p,zeta0,zeta_U,eta,lambda,kappa,mu") and len(rows) == 5
    want = gt.transport(0.9, dim=3, phi=0.3, method="first-sonine", warn=False).kappa
    assert float(rows[4].split(",")[8]) == want
    status, out, err = run(["table", "--alpha", "0.5", "--phi", "0.2", "--layout", "matrix", "--quantity", "eta"])
    assert status == 0 and "phi=0.2" in out
    target = tmp_path / "t.csv"
    for argv, match in [(["--phi", "-0.1"], "phi must lie in"), (["--phi", "0.7", "--chi", "torquato"], "phi"),
                        (["--chi", "cs"], "needs --phi"), (["--phi", "0.2", "--chi", "-2"], "chi"),
                        (["--phi", "0.2", "--chi", "2.0"], "dlnchi_dphi"), (["--layout", "matrix"], "needs --phi"),
                        (["--phi", "0.2", "--hcs-linear"], "not available with --phi"),
                        (["--phi", "0.2", "--method", "first-sonine", "--level", "2"], "level")]:
        status, out, err = run(["table", "--alpha", "0.5", "-o", str(target)] + argv)
        assert status == 2 and len(err.strip().splitlines()) == 1 and match in err, (argv, err)
        assert "Traceback" not in err and not target.exists()
