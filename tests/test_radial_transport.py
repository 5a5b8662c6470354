"""Tests of the Sonine-free transport solver (granular_transport.ce.radial)."""
import numpy as np
import pytest
from numpy.polynomial import chebyshev as cheb

from granular_transport.ce.radial import RESOLUTIONS, solve_transport_level, transport_radial
from granular_transport.collision.radial_kernels import transport_kernels
from granular_transport.collision.radial_quadrature import radial_rule

# Pekeris & Alterman (1957), hard spheres: eta/eta_1, kappa/kappa_1 (eta_1 = kappa_1 = 1 here).
PEKERIS = {"eta": 1.016034, "kappa": 1.025218}
# Regression values of the package's other discretisation: transport(alpha, dim, method="sonine",
# order=16, hcs_order=16, weight="maxwellian"), the highest orders the library allows; its own error
# estimates are <= 7e-8 absolute (d = 2, alpha = 0.8) and <= 1e-9 elsewhere.  Recomputed by
# test_sonine_reference_values; the Sonine path itself is checked against the published first-Sonine
# formulas and Pekeris-Alterman at alpha = 1, so the comparison below is two independent
# discretisations (Sonine Galerkin vs the radial grid) agreeing.
SONINE = {
    (3, 0.9): (1.0527214114, 1.0950507680, 0.1209102627),
    (3, 0.8): (1.0918211509, 1.1933986225, 0.2718470590),
    (2, 0.9): (1.0408213306, 1.0640962483, 0.1751469557),
    (2, 0.8): (1.0590287684, 1.1379606338, 0.3743865235),
}


def _maxwellian_projection(dim, alpha, n=40, cmax=8.0, ntest=6):
    """<psi_p, L(X_q)> for the Maxwellian with S_1 (vector) and 1 (tensor) trial/test factors."""
    c, w = radial_rule(n, cmax, dim)
    x = c * c
    f = w * np.pi ** (-dim / 2) * np.exp(-x)
    X = cmax ** 2
    K = transport_kernels(c, alpha, dim, ntest, X)
    smax = np.sqrt(1 + X) - 1
    s1 = (dim + 2) / 2 - x  # S_1 = (d+2)/2 - x, x = sigma^2 + 2 sigma: degree 2 in sigma
    sig = np.sqrt(1 + x) - 1
    coef = cheb.chebfit(2 * sig / smax - 1, s1, 2)
    k = (dim + 2) / 4
    Kv = np.einsum("i,kiab->kab", coef, K[:2, :3])
    nu_k = -k * ((f * s1) @ Kv[0] @ f + f @ Kv[1] @ (f * s1)) / ((f * x * s1 * s1).sum())
    nu_e = -k * (f @ K[2, 0] @ f + f @ K[3, 0] @ f) / ((1 - 1 / dim) * (f * x * x).sum())
    mom = -k * (f * s1) @ K[0, 0] @ f - k * f @ K[1, 0] @ (f * s1)
    return nu_k, nu_e, mom


@pytest.mark.parametrize("dim", [2, 3])
def test_kernels_reproduce_first_sonine_frequencies(dim):
    """Vector/tensor angular factors: nu_kappa*, nu_eta* of the first Sonine formulas (a2 = 0)."""
    for alpha in (1.0, 0.5, 0.0):
        nu_k, nu_e, mom = _maxwellian_projection(dim, alpha)
        d = dim
        assert nu_e == pytest.approx(3 / (4 * d) * (1 - alpha + 2 * d / 3) * (1 + alpha), rel=1e-6)
        assert nu_k == pytest.approx((1 + alpha) / d * ((d - 1) / 2 + 3 * (d + 8) * (1 - alpha) / 16), rel=1e-6)
        assert abs(mom) < 1e-6  # momentum conservation of L


def test_elastic_limit_pekeris_alterman():
    r = transport_radial(1.0, dim=3, resolution=1)
    assert r.eta == pytest.approx(PEKERIS["eta"], abs=1e-6)
    assert r.kappa == pytest.approx(PEKERIS["kappa"], abs=1e-6)
    assert abs(r.mu) < 1e-6 and r.converged


@pytest.mark.parametrize("dim,alpha", sorted(SONINE))
def test_agrees_with_converged_sonine(dim, alpha):
    """Where the Sonine sequences converge (alpha >= 0.8), agreement to 1e-6 (level 3; the
    default level 2 is within 2e-6, the largest gap being mu* at d = 2, alpha = 0.9)."""
    r = transport_radial(alpha, dim=dim, resolution=3)
    for q, ref in zip(("eta", "kappa", "mu"), SONINE[(dim, alpha)]):
        assert getattr(r, q) == pytest.approx(ref, rel=1e-6), q
    assert r.converged
    r2 = transport_radial(alpha, dim=dim)
    for q, ref in zip(("eta", "kappa", "mu"), SONINE[(dim, alpha)]):
        assert getattr(r2, q) == pytest.approx(ref, rel=2e-6), q


@pytest.mark.slow
def test_sonine_reference_values():
    """The SONINE table above is what the library's highest-order Sonine solve gives."""
    from granular_transport import transport

    for (dim, alpha), ref in SONINE.items():
        r = transport(alpha, dim=dim, order=16, hcs_order=16, method="sonine")
        assert (r.eta, r.kappa, r.mu) == pytest.approx(ref, rel=1e-9)
        # the estimate (geometric tails in N and K) stays below the 1e-6 agreement tested above
        assert max(r.eta_err, r.kappa_err, r.mu_err) < 1e-6


def test_zero_momentum_and_interface():
    lvl = solve_transport_level(0.5, 3, RESOLUTIONS[3][1])
    assert abs(lvl["momentum_A"]) < 1e-12 and abs(lvl["momentum_B"]) < 1e-12
    r = transport_radial(0.5, dim=3, resolution=1)
    for k in ("eta", "kappa", "mu", "zeta", "a2", "eta_err", "kappa_err", "mu_err", "zeta_err", "a2_err"):
        assert np.isfinite(getattr(r, k))
    with pytest.raises(ValueError):
        transport_radial(1.5)
    with pytest.raises(ValueError):
        transport_radial(0.5, dim=4)


def test_alpha_zero_fast():
    """d = 3, alpha = 0 at level 1: within 3e-5 of the finest level, and the error estimate (level 0 and
    M - 2 comparisons) bounds that actual error without exceeding 5e-4.

    Reference: regression values of the radial solver at level 3 (docs/beyond_sonine.md table),
    confirmed independently by the Green-Kubo DSMC measurement at alpha = 0 (docs/validation.md) and
    within 4e-6 of level 4 (tests/data/radial_reference.json)."""
    r = transport_radial(0.0, dim=3, resolution=1)
    for q, ref in (("eta", 1.760610101), ("kappa", 2.793196848), ("mu", 2.429256264)):
        value, err = getattr(r, q), getattr(r, q + "_err")
        assert value == pytest.approx(ref, rel=3e-5), q
        assert abs(value - ref) <= err < 5e-4 * ref, q


@pytest.mark.slow
@pytest.mark.parametrize("dim", [2, 3])
def test_error_estimate_bounds_finest_level(dim):
    """Levels 2 and 3 at alpha = 0 and 0.3: the reported *_err covers the distance to level 4.

    Level 3 differs from level 2 only in N and M_t; without the M - 2 comparison its estimate was 8e-8
    relative for kappa* at d = 3, alpha = 0, against an actual 1.9e-6 (docs/beyond_sonine.md)."""
    for alpha in (0.0, 0.3):
        ref = solve_transport_level(alpha, dim, RESOLUTIONS[dim][4])
        for level in (2, 3):
            r = transport_radial(alpha, dim=dim, resolution=level)
            for q in ("eta", "kappa", "mu", "zeta"):
                assert abs(getattr(r, q) - ref[q]) <= getattr(r, q + "_err"), (alpha, level, q)


def test_plain_galerkin_diverges_weighted_converges():
    """The exp(-2 sigma) test weight is what makes kappa* converge in M_t at strong dissipation."""
    hres = RESOLUTIONS[2][0][0]
    k = {(lam, mt): solve_transport_level(0.0, 2, (hres, mt), lam=lam)["kappa"]
         for lam in (0.0, -2.0) for mt in (12, 16)}
    assert abs(k[(-2.0, 16)] - k[(-2.0, 12)]) < 1e-5 * k[(-2.0, 16)]
    assert abs(k[(0.0, 16)] - k[(0.0, 12)]) > 1e-2 * k[(0.0, 16)]


@pytest.mark.slow
@pytest.mark.parametrize("dim", [2, 3])
def test_strong_dissipation_converges(dim):
    """Default level at alpha = 0.3, 0.1, 0: converged (rtol 1e-4), finite, positive."""
    for alpha in (0.3, 0.1, 0.0):
        r = transport_radial(alpha, dim=dim)
        assert r.converged, r.as_dict()
        assert max(r.eta_err / r.eta, r.kappa_err / r.kappa, r.mu_err / r.mu) < 5e-5
        assert r.eta > 0 and r.kappa > 0 and r.mu > 0


@pytest.mark.slow
@pytest.mark.parametrize("dim", [2, 3])
def test_continuous_in_alpha(dim):
    """Smooth on the alpha grid 0, 0.05, .., 1: second differences small against the values."""
    al = np.linspace(0.0, 1.0, 21)
    vals = np.array([[getattr(transport_radial(a, dim=dim, resolution=1), q) for q in ("eta", "kappa", "mu")]
                     for a in al])
    assert np.all(np.isfinite(vals))
    d2 = np.abs(vals[2:] - 2 * vals[1:-1] + vals[:-2])
    assert np.max(d2) < 0.05


def _clear_radial_caches():
    from granular_transport.ce import radial as radial_transport

    radial_transport.clear_caches()


def test_batched_kernels_equal_one_at_a_time():
    """kernel_sets (geometry shared by several alpha values and by T and K) = the single-alpha kernels."""
    from granular_transport.collision.radial_quadrature import collision_tensor
    from granular_transport.collision.radial_kernels import kernel_sets

    dim, n, cmax, m, mt = 3, 20, 8.0, 5, 6
    c, _ = radial_rule(n, cmax, dim)
    T, K = kernel_sets(c, dim, cmax ** 2, (0.2, 0.7), m, (0.7, 0.0), mt, lam=-2.0)
    assert sorted(T) == [0.2, 0.7] and sorted(K) == [0.0, 0.7]
    for a in (0.2, 0.7):
        np.testing.assert_allclose(T[a], collision_tensor(c, a, dim, m, cmax ** 2), rtol=0, atol=1e-14)
    for a in (0.0, 0.7):
        np.testing.assert_allclose(K[a], transport_kernels(c, a, dim, mt, cmax ** 2, lam=-2.0), rtol=0, atol=1e-13)


def test_thread_count_does_not_change_kernels(monkeypatch):
    c, _ = radial_rule(16, 8.0, 2)
    out = []
    for threads in ("1", "3"):
        monkeypatch.setenv("GRANULAR_TRANSPORT_THREADS", threads)
        out.append(transport_kernels(c, 0.4, 2, 6, 64.0, lam=-2.0))
    assert np.array_equal(out[0], out[1])


def test_many_equals_one_at_a_time():
    """transport_radial_many gives what separate transport_radial calls give (from empty caches)."""
    from granular_transport.ce.radial import transport_radial_many

    alphas = (0.75, 0.35)
    _clear_radial_caches()
    many = transport_radial_many(alphas, dim=2, resolution=1)
    _clear_radial_caches()
    single = [transport_radial(a, dim=2, resolution=1) for a in alphas]
    for r, s in zip(many, single):
        for q in ("eta", "kappa", "mu", "zeta", "a2", "eta_err", "kappa_err", "mu_err"):
            assert getattr(r, q) == pytest.approx(getattr(s, q), rel=1e-12, abs=1e-15), q
    with pytest.raises(ValueError, match="alpha"):
        transport_radial_many([0.5, 1.2], dim=3)
    with pytest.raises(ValueError, match="resolution"):
        transport_radial_many([0.5], dim=3, resolution=9)


def test_angular_quadrature_converged(monkeypatch):
    """N_ANG: 24 -> 40 angular nodes per piece moves level-1 results by < 1e-7 relative (d = 2, 3; alpha = 0.3)."""
    from granular_transport.collision import radial_kernels, radial_quadrature

    vals = {}
    for n_ang in (radial_quadrature.N_ANG, 40):
        monkeypatch.setattr(radial_quadrature, "N_ANG", n_ang)
        monkeypatch.setattr(radial_kernels, "N_ANG", n_ang)
        _clear_radial_caches()
        for dim in (2, 3):
            r = solve_transport_level(0.3, dim, RESOLUTIONS[dim][1])
            vals[(n_ang, dim)] = np.array([r[q] for q in ("eta", "kappa", "mu", "zeta", "a2")])
    _clear_radial_caches()
    for dim in (2, 3):
        ref = vals[(40, dim)]
        assert np.max(np.abs(vals[(radial_quadrature.N_ANG, dim)] - ref) / np.abs(ref)) < 1e-7
