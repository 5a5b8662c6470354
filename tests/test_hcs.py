"""Homogeneous cooling state: published closed forms, exact elastic limit, nonlinear branch, convergence honesty."""
import subprocess
import sys
import warnings

import numpy as np
import pytest
import sympy

from granular_transport import hcs
from granular_transport.symbolic.closed_forms import hcs_closed_form
from granular_transport.results import NotConvergedWarning

ALPHA = sympy.Symbol("alpha")


def vne_a2(alpha, d):
    """van Noije & Ernst, Granular Matter 1, 57 (1998), as in docs/theory.md, "Homogeneous cooling state" (typed independently here)."""
    return 16 * (1 - alpha) * (1 - 2 * alpha**2) / (9 + 24 * d - alpha * (41 - 8 * d) + 30 * alpha**2 * (1 - alpha))


@pytest.mark.parametrize("dim", [2, 3])
def test_linear_k2_is_van_noije_ernst_symbolically(dim):
    res = hcs_closed_form(dim, 2, nonlinear=False)
    assert sympy.simplify(res["a"][2] - vne_a2(ALPHA, dim)) == 0


@pytest.mark.parametrize("dim", [2, 3])
def test_linear_k2_float(dim):
    al = np.linspace(0, 1, 101)
    assert np.allclose(hcs(al, dim=dim, order=2, nonlinear=False, warn=False, method="sonine").a2, vne_a2(al, dim), rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("dim", [2, 3])
def test_zeta_polynomial_first_order(dim):
    # docs/theory.md, "Homogeneous cooling state"; BDKS 1998: zeta* = (d+2)/(4d) (1 - alpha^2) (1 + 3 a2/16) to first order in a2
    res = hcs_closed_form(dim, 3, nonlinear=False)
    a2, a3 = res["symbols"]
    zeta = res["zeta_polynomial"]
    first = sympy.Rational(dim + 2, 4 * dim) * (1 - ALPHA**2) * (1 + sympy.Rational(3, 16) * a2)
    lin = zeta.subs(a3, 0).series(a2, 0, 2).removeO()
    assert sympy.expand(lin - first) == 0
    # every term carries the factor (1 - alpha^2): no cooling in the elastic limit
    assert sympy.expand(zeta.subs(ALPHA, 1)) == 0


def test_linear_k3_brilliantov_poschel_2006_denominator():
    # Brilliantov & Pöschel, EPL 74, 424 (2006): the 3D a2, a3 share a denominator that begins
    # 214357 - 172458 alpha + ... (docs/theory.md, "Homogeneous cooling state"); the engine produces the whole rational function.
    res = hcs_closed_form(3, 3, nonlinear=False)
    for k in (2, 3):
        num, den = sympy.fraction(sympy.cancel(res["a"][k]))
        den = sympy.Poly(den, ALPHA)
        c0 = den.coeff_monomial(1)
        assert den.coeff_monomial(ALPHA) / c0 == sympy.Rational(-172458, 214357)
        assert abs(c0) == 214357 or (c0 / 214357).is_integer
        # a_k vanish at alpha = 1 (elastic gas is Maxwellian)
        assert sympy.simplify(res["a"][k].subs(ALPHA, 1)) == 0


@pytest.mark.parametrize("dim", [2, 3])
def test_linear_k3_float_equals_exact(dim):
    res = hcs_closed_form(dim, 3, nonlinear=False)
    al = np.linspace(0, 1, 41)
    r = hcs(al, dim=dim, order=3, nonlinear=False, warn=False, method="sonine")
    for k, col in ((2, r.a2), (3, r.a3)):
        exact = sympy.lambdify(ALPHA, res["a"][k], "numpy")(al)
        assert np.allclose(col, exact, rtol=1e-12, atol=1e-14)
    zeta = sympy.lambdify(ALPHA, sympy.cancel(res["zeta"]), "numpy")(al)
    assert np.allclose(r.zeta, zeta, rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("nonlinear", [True, False])
@pytest.mark.parametrize("order", [2, 3, 6, 10])
def test_elastic_limit_exact(dim, nonlinear, order):
    r = hcs(1.0, dim=dim, order=order, nonlinear=nonlinear, method="sonine")
    assert np.all(r.coefficients == 0.0)
    assert r.zeta == 0.0 and r.a2 == 0.0 and r.converged


def test_elastic_limit_exact_symbolic():
    for dim in (2, 3):
        for k, expr in hcs_closed_form(dim, 3)["a"].items():
            assert expr.subs(ALPHA, 1) == 0


@pytest.mark.parametrize("dim", [2, 3])
def test_nonlinear_cubic_three_roots_and_physical_branch(dim):
    # Brilliantov & Pöschel, Phys. Rev. E 61, 5573 (2000): the K = 2 nonlinear equation is a cubic in a2
    # with three roots; the physical one is continuous with a2 = 0 at alpha = 1.
    cubic = hcs_closed_form(dim, 2, nonlinear=True)["cubic"]
    (a2s,) = hcs_closed_form(dim, 2, nonlinear=True)["symbols"]
    grid = np.linspace(0.0, 0.999, 60)
    solver = hcs(grid, dim=dim, order=2, nonlinear=True, warn=False, method="sonine").a2
    prev = 0.0
    for al, a2 in zip(grid[::-1], solver[::-1]):
        coeffs = [float(c) for c in sympy.Poly(cubic.subs(ALPHA, al), a2s).all_coeffs()]
        roots = np.roots(coeffs)
        assert len(roots) == 3
        real = np.sort(roots[np.abs(roots.imag) < 1e-9].real)
        assert len(real) == 3, (al, roots)
        assert np.min(np.abs(real - a2)) < 1e-10            # the solver returns a root
        # ... the one reached by following the branch from alpha = 1 (closest to the previous value)
        assert np.argmin(np.abs(real - a2)) == np.argmin(np.abs(real - prev))
        prev = a2
    # the other two roots are far from 0 (unphysical, |a2| = O(1) or larger)
    coeffs = [float(c) for c in sympy.Poly(cubic.subs(ALPHA, 0.9), a2s).all_coeffs()]
    others = sorted(np.roots(coeffs).real, key=abs)[1:]
    assert all(abs(x) > 1 for x in others)


@pytest.mark.parametrize("dim", [2, 3])
def test_convergence_at_alpha_09(dim):
    seq = [hcs(0.9, dim=dim, order=K, warn=False, method="sonine").a2 for K in range(2, 9)]
    diffs = np.abs(np.diff(seq))
    assert np.all(diffs[2:] < diffs[:-2])        # differences shrink (every second one: even/odd)
    assert diffs[-1] < 1e-5
    assert hcs(0.9, dim=dim, order=8, method="sonine").converged


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("alpha", [0.0, 0.1, 0.3])
def test_not_converged_is_flagged(dim, alpha):
    for K in (4, 6, 8):
        with pytest.warns(NotConvergedWarning):
            r = hcs(alpha, dim=dim, order=K, method="sonine")
        assert not r.converged
        assert np.isfinite(r.a2_err) and r.a2_err > 0


def test_error_is_measured_against_the_converged_solution():
    """a2, a3, zeta*: |value - converged| + the converged error bound; a4..aK: the change to order K + 1
    (the converged solution has no a4)."""
    alpha = np.array([0.2, 0.8, 0.95])
    ref = hcs(alpha, dim=3)
    r = {K: hcs(alpha, dim=3, order=K, warn=False, method="sonine") for K in (2, 3, 4, 5)}
    for q in ("a2", "a3", "zeta"):
        expected = np.abs(getattr(r[4], q) - getattr(ref, q)) + getattr(ref, q + "_err")
        np.testing.assert_allclose(getattr(r[4], q + "_err"), expected, rtol=1e-12)
    np.testing.assert_allclose(r[4].coefficients_err[:, :2], np.stack([r[4].a2_err, r[4].a3_err], -1), rtol=0)
    expected = np.abs(r[5].coefficients[:, 2] - r[4].coefficients[:, 2])
    np.testing.assert_allclose(r[4].coefficients_err[:, 2], expected, rtol=1e-9)
    # the first-Sonine a2 at alpha = 0.2 is off by about 0.03 (docs/comparison.md): measured, not guessed
    assert r[2].a2_err[0] > 0.01


def test_broadcasting_and_scalars():
    al = np.array([[0.2, 0.5], [0.8, 1.0]])
    r = hcs(al, dim=2, order=4, warn=False, method="sonine")
    assert r.a2.shape == (2, 2) and r.coefficients.shape == (2, 2, 3) and r.converged.shape == (2, 2)
    for idx in np.ndindex(al.shape):
        s = hcs(float(al[idx]), dim=2, order=4, warn=False, method="sonine")
        assert isinstance(s.a2, float) and isinstance(s.zeta, float)
        assert s.a2 == pytest.approx(r.a2[idx], rel=1e-13, abs=1e-16)
        assert s.zeta == pytest.approx(r.zeta[idx], rel=1e-13, abs=1e-16)
    assert hcs(0.5, order=2, warn=False, method="sonine").a3 == 0.0


def test_order_10_float_supported():
    r = hcs(np.linspace(0.6, 1, 5), dim=3, order=10, warn=False, method="sonine")
    assert np.all(np.isfinite(r.coefficients))


@pytest.mark.parametrize("kwargs,match", [
    ({"alpha": -0.1}, "alpha"), ({"alpha": 1.5}, "alpha"), ({"alpha": float("nan")}, "alpha"),
    ({"alpha": "0.5"}, "alpha"), ({"alpha": [0.5, 2]}, "alpha"), ({"alpha": 0.5, "dim": 4}, "dim"),
    ({"alpha": 0.5, "dim": "3"}, "dim"), ({"alpha": 0.5, "order": 1}, "order"), ({"alpha": 0.5, "order": 17}, "order"),
    ({"alpha": 0.5, "order": 2.5}, "order"), ({"alpha": 0.5, "nonlinear": "yes"}, "nonlinear"),
    ({"alpha": 0.5, "method": "dsmc"}, "method"),
])
def test_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        hcs(**kwargs)


def test_import_does_not_import_sympy():
    code = "import sys, granular_transport; r = granular_transport.hcs(0.5, method='sonine', order=4, warn=False); " \
           "print('sympy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == "False"


def test_radial_method_matches_converged_sonine():
    # two independent discretisations (Sonine Galerkin, radial log-density solver) where Sonine converges
    for dim in (2, 3):
        s = hcs(0.9, dim=dim, order=12, warn=False, method="sonine")
        r = hcs(0.9, dim=dim, method="radial")
        assert r.converged and r.method == "radial"
        assert r.a2 == pytest.approx(s.a2, rel=2e-5) and r.zeta == pytest.approx(s.zeta, rel=1e-7)


@pytest.mark.slow
def test_radial_method_converges_where_sonine_fails():
    r = hcs(np.array([0.1, 0.0]), dim=3, method="radial")
    assert np.all(r.converged) and np.all(r.a2_err < 1e-5)
    with pytest.warns(NotConvergedWarning):
        assert not hcs(0.1, dim=3, order=8, method="sonine").converged
