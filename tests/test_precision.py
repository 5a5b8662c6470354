"""The mpmath twin of the engine: exact against sympy, and float64 digits lost measured against it."""
import numpy as np
import pytest
import sympy

mpmath = pytest.importorskip("mpmath")

from granular_transport.collision.moments import collision_moment_exact, collision_moments  # noqa: E402
from granular_transport.symbolic.precision import collision_moments_mp, hcs_mp, mp_rules, transport_mp  # noqa: E402


def test_mp_rules_reproduce_moments():
    (G, wG), (v, wv), (u1, wu1), _ = mp_rules(8, 8, 8, 2, 3, 40)
    with mpmath.workdps(40):
        assert abs(sum(wG) - 1) < mpmath.mpf(10) ** -38
        assert abs(sum(w * x**2 for x, w in zip(G, wG)) - mpmath.mpf(1) / 4) < mpmath.mpf(10) ** -38  # N(0, 1/4)
        assert abs(sum(w * x**3 for x, w in zip(v, wv)) - 6) < mpmath.mpf(10) ** -36                  # Exp(1): 3!
        assert abs(sum(w * x for x, w in zip(u1, wu1)) - 1) < mpmath.mpf(10) ** -38                   # Gamma(1): 1


@pytest.mark.parametrize("family,slot", [("scalar", 1), ("vector", 2), ("tensor", 1), ("tensor", 2)])
def test_mp_engine_equals_exact_to_35_digits(family, slot):
    alpha = sympy.Rational(7, 10)
    m = collision_moments_mp(family, slot, 2, 2, 2, 3, ["0.7"], dps=45)[0]
    with mpmath.workdps(45):
        for idx in np.ndindex(m.shape):
            exact = collision_moment_exact(family, slot, *idx, 3).subs("alpha", alpha)
            ref = mpmath.mpf(sympy.Rational(exact).p) / sympy.Rational(exact).q
            assert abs(m[idx] - ref) <= mpmath.mpf(10) ** -35 * max(1, abs(ref)), idx


def test_float_tables_lose_few_digits_at_high_order():
    f = collision_moments("vector", 1, 8, 10, 4, 3)(np.array([0.6]))[0]
    m = collision_moments_mp("vector", 1, 8, 10, 4, 3, ["0.6"], dps=40)[0]
    scale = max(abs(float(x)) for x in m.flat)
    err = max(abs(float(m[idx]) - f[idx]) for idx in np.ndindex(f.shape))
    assert err / scale < 1e-13


def test_hcs_float_vs_mp():
    from granular_transport import hcs

    r = hcs(0.8, dim=3, order=8, warn=False, method="sonine")
    a, zeta = hcs_mp("0.8", 3, 8, dps=40, start=r.coefficients)
    assert abs(float(a[2]) - r.a2) < 1e-14 and abs(float(zeta) - r.zeta) < 1e-14


@pytest.mark.slow
def test_transport_float_vs_mp_order_8():
    from granular_transport.ce.sonine import sonine_galerkin

    f, _, _ = sonine_galerkin(np.array([0.7]), 3, 8, 4, "maxwellian", True, ("eta", "kappa", "mu"))
    m = transport_mp("0.7", 3, 8, 4, "maxwellian", dps=40)
    for q in ("eta", "kappa", "mu"):
        assert abs(float(m[q]) - f[q][0]) <= 1e-12 * abs(float(m[q])), q
