"""Hard cases: endpoints, maximal orders, d = 2, vanishing denominators, property tests."""
import warnings

import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from granular_transport import closed_form, hcs, transport
from granular_transport.solvers.sonine import MAX_HCS_ORDER, MAX_ORDER

HARD_ALPHAS = np.array([0.0, 1e-12, 0.5, 1 - 1e-12, 1.0])
METHODS = [dict(method="first-sonine"), dict(method="modified-sonine"), dict(method="sonine"),
           dict(method="sonine", weight="hcs", order=4, hcs_order=4)]
QUANT = ("eta", "kappa", "mu", "zeta", "a2", "eta_err", "kappa_err", "mu_err", "zeta_err", "a2_err")


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("kwargs", METHODS)
def test_endpoints_finite(dim, kwargs):
    r = transport(HARD_ALPHAS, dim=dim, warn=False, **kwargs)
    for q in QUANT:
        assert np.all(np.isfinite(getattr(r, q))), q
    assert r.mu[-1] == 0.0 and r.zeta[-1] == 0.0 and r.a2[-1] == 0.0
    assert abs(r.mu[-2]) < 1e-9 and abs(r.zeta[-2]) < 1e-9   # continuous at 1 - 1e-12
    assert np.allclose(r.eta[:2], r.eta[0], rtol=1e-4)         # continuous at 1e-12 (ill-conditioned where not converged)


@pytest.mark.slow
@pytest.mark.parametrize("dim", [2, 3])
def test_maximal_orders(dim):
    r = transport(HARD_ALPHAS, dim=dim, method="sonine", order=MAX_ORDER, hcs_order=MAX_HCS_ORDER,
                  weight="maxwellian", warn=False)
    for q in QUANT:
        assert np.all(np.isfinite(getattr(r, q))), q
    # alpha = 1: Pekeris & Alterman (1957) for spheres, eta/eta_1 = 1.016034; for disks the
    # Sonine-free radial solver at its finest level (an independent discretisation, value in
    # tests/data/radial_reference.json from scripts/make_radial_reference.py): 1.0219706766 +- 5e-9
    expected = 1.016034 if dim == 3 else 1.0219706766
    assert r.converged[-1] and r.eta[-1] == pytest.approx(expected, abs=1e-6)
    h = hcs(HARD_ALPHAS, dim=dim, order=16, warn=False, method="sonine")
    assert np.all(np.isfinite(h.coefficients)) and np.all(h.coefficients[-1] == 0)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("method", ["first-sonine", "modified-sonine"])
def test_denominators_stay_away_from_zero(dim, method):
    """nu_kappa* - 2 zeta* and 2 nu_kappa* - 3 zeta* (and nu_eta* - zeta*/2) on [0, 1], from the exact forms."""
    alpha = sympy.Symbol("alpha")
    nu_k, nu_e, zeta = (closed_form(q, method, dim) for q in ("nu_kappa", "nu_eta", "zeta"))
    grid = np.linspace(0, 1, 2001)
    for expr in (nu_k - 2 * zeta, 2 * nu_k - 3 * zeta, nu_e - zeta / 2):
        vals = sympy.lambdify(alpha, expr, "numpy")(grid)
        assert np.min(vals) > 0.1          # smallest value is O(1): no pole anywhere in [0, 1]
        # and no real root in [0, 1] of the exact numerator either
        num = sympy.Poly(sympy.numer(sympy.together(expr)), alpha)
        roots = [complex(r) for r in num.nroots()]
        assert not any(abs(r.imag) < 1e-12 and 0 <= r.real <= 1 for r in roots)


ALPHA = st.floats(min_value=0.0, max_value=1.0, allow_nan=False)


@settings(max_examples=40, deadline=None)
@given(alpha=ALPHA, dim=st.sampled_from([2, 3]), method=st.sampled_from(["first-sonine", "modified-sonine"]))
def test_property_finite_and_continuous(alpha, dim, method):
    h = 1e-7
    a2 = min(alpha + h, 1.0)
    r = transport(np.array([alpha, a2]), dim=dim, method=method, warn=False)
    for q in ("eta", "kappa", "mu", "zeta"):
        v = getattr(r, q)
        assert np.all(np.isfinite(v))
        assert abs(v[1] - v[0]) <= 1e-4 * max(1.0, abs(v[0]))    # Lipschitz-continuous, no jumps


@settings(max_examples=25, deadline=None)
@given(alpha=st.floats(min_value=0.55, max_value=1.0), dim=st.sampled_from([2, 3]))
def test_property_sonine_finite(alpha, dim):
    r = transport(alpha, dim=dim, method="sonine", order=6, hcs_order=4, warn=False)
    assert all(np.isfinite(getattr(r, q)) for q in QUANT)


@settings(max_examples=20, deadline=None)
@given(eps=st.floats(min_value=1e-9, max_value=1e-3), dim=st.sampled_from([2, 3]),
       method=st.sampled_from(["first-sonine", "modified-sonine", "sonine"]))
def test_property_elastic_limit(eps, dim, method):
    """mu* -> 0 like (1 - alpha) and eta*, kappa* -> their elastic values."""
    r = transport(np.array([1 - eps, 1 - eps / 2, 1.0]), dim=dim, method=method, warn=False)
    ratio = r.mu[:2] / np.array([eps, eps / 2])
    assert abs(ratio[0] - ratio[1]) <= 10 * eps * abs(ratio[1]) + 1e-6   # mu* = c1 eps + O(eps^2)
    assert abs(r.eta[0] - r.eta[2]) < 10 * eps and abs(r.kappa[0] - r.kappa[2]) < 20 * eps
    assert 0 < r.zeta[0] < 2 * eps


@settings(max_examples=15, deadline=None)
@given(values=st.lists(st.floats(min_value=0.0, max_value=1.0), min_size=1, max_size=12), seed=st.integers(0, 10**6),
       dim=st.sampled_from([2, 3]))
def test_property_batch_independent(values, seed, dim):
    """Results do not depend on batch size or on the order of the alpha values."""
    al = np.array(values)
    perm = np.random.default_rng(seed).permutation(al.size)
    kw = dict(dim=dim, method="sonine", order=5, hcs_order=4, warn=False)
    r = transport(al, **kw)
    rp = transport(al[perm], **kw)
    one = transport(al[:1], **kw)
    for q in ("eta", "kappa", "mu", "zeta", "a2"):
        a, b = getattr(r, q), getattr(rp, q)
        conv = np.abs(a) < 1e3                      # non-converged garbage is ill-conditioned; compare loosely
        assert np.allclose(a[perm][conv], b[conv], rtol=1e-10, atol=1e-13)
        assert np.allclose(np.atleast_1d(getattr(one, q)), a[:1], rtol=1e-9, atol=1e-12)
