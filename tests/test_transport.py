"""Transport coefficients: elastic anchors, published first/modified Sonine, limits, honesty, bad input."""
import warnings

import numpy as np
import pytest

import published as pub
from granular_transport import transport
from granular_transport.ce.galerkin import one_particle_tables_float, trial_expansion
from granular_transport.results import NotConvergedWarning
from granular_transport.ce.sonine import sonine_galerkin

ALL = ("eta", "kappa", "mu")


def elastic_ratios(dim, N):
    one, _, _ = sonine_galerkin(np.array([1.0]), dim, 1, 2, "maxwellian", True, ALL)
    res, _, _ = sonine_galerkin(np.array([1.0]), dim, N, 2, "maxwellian", True, ALL)
    return res["eta"][0] / one["eta"][0], res["kappa"][0] / one["kappa"][0]


def test_elastic_first_sonine_is_one():
    for dim in (2, 3):
        r = transport(1.0, dim=dim, method="first-sonine", warn=False)
        assert (r.eta, r.kappa, r.mu, r.zeta) == (pytest.approx(1.0, abs=1e-14), pytest.approx(1.0, abs=1e-14), 0.0, 0.0)


def test_elastic_second_approximation_chapman_cowling():
    # Chapman & Cowling: eta2/eta1 = 1 + 3/202, kappa2/kappa1 = 1 + 1/44 (spheres); disks 1 + 1/50, 1 + 1/38
    assert elastic_ratios(3, 2) == (pytest.approx(1 + 3 / 202, abs=1e-12), pytest.approx(1 + 1 / 44, abs=1e-12))
    assert elastic_ratios(2, 2) == (pytest.approx(1 + 1 / 50, abs=1e-12), pytest.approx(1 + 1 / 38, abs=1e-12))


def test_elastic_large_order_pekeris_alterman():
    # Pekeris & Alterman, PNAS 43, 998 (1957): eta/eta1 = 1.016034, kappa/kappa1 = 1.025218
    eta_r, kappa_r = elastic_ratios(3, 12)
    assert eta_r == pytest.approx(1.016034, abs=1e-6)
    assert kappa_r == pytest.approx(1.025218, abs=1e-6)
    seq = [elastic_ratios(3, N) for N in range(8, 13)]
    assert abs(seq[-1][0] - seq[-2][0]) < 1e-7 and abs(seq[-1][1] - seq[-2][1]) < 1e-7


GRID = np.concatenate([np.linspace(0, 0.99, 67), [0.999, 1 - 1e-9]])


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("method,modified", [("first-sonine", False), ("modified-sonine", True)])
def test_named_methods_equal_published(dim, method, modified):
    r = transport(GRID, dim=dim, method=method, warn=False)
    for name, ours in (("eta", r.eta), ("kappa", r.kappa), ("mu", r.mu)):
        ref = getattr(pub, name)(GRID, dim, modified)
        assert np.allclose(ours, ref, rtol=1e-12, atol=1e-13), name
    assert np.allclose(r.zeta, pub.zeta_first(GRID, dim), rtol=1e-12, atol=1e-14)
    assert np.allclose(r.a2, pub.a2_vne(GRID, dim), rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("dim", [2, 3])
def test_sonine_n1_linear_k2_vs_first_sonine(dim):
    """sonine(N=1, K=2 linear, Maxwellian) differs from first-sonine only through the a2^2 term of zeta*:
    with zeta* replaced by its linear part they coincide; and zeta_sonine - zeta_first = c a2^2 with
    c = (d+2)/(2d) R[1;2,2] from the engine."""
    from granular_transport.collision.moments import collision_moments
    from granular_transport.ce.galerkin import transport_galerkin
    from granular_transport.cooling_state.sonine import solve

    al = np.linspace(0, 1, 21)
    first = transport(al, dim=dim, method="first-sonine", warn=False)
    son = transport(al, dim=dim, method="sonine", order=1, hcs_order=2, weight="maxwellian", hcs_nonlinear=False,
                    warn=False)
    c = (dim + 2) / (2 * dim) * collision_moments("scalar", 1, 2, 2, 2, dim)(al)[:, 1, 2, 2]
    assert np.allclose(son.zeta - first.zeta, c * first.a2**2, rtol=1e-12, atol=1e-15)
    assert np.allclose(son.a2, first.a2, rtol=1e-13, atol=1e-16)
    a_full, _, _ = solve(al, 2, dim, False)
    tabs = [collision_moments(f, s, p, 1, 2, dim)(al) for f, s, p in
            (("vector", 1, 1), ("vector", 2, 1), ("tensor", 1, 0), ("tensor", 2, 0))]
    res = transport_galerkin(1, a_full, first.zeta, dim, "maxwellian", *tabs, one_particle_tables_float(1, 2, dim))
    for q in ALL:
        assert np.allclose(res[q], getattr(first, q), rtol=1e-12, atol=1e-14)
    assert not np.allclose(son.kappa, first.kappa)  # the a2^2 term is really there


@pytest.mark.parametrize("dim", [2, 3])
def test_hcs_weight_trial_functions_carry_no_momentum(dim):
    from granular_transport.cooling_state.sonine import solve

    al = np.linspace(0.0, 1.0, 11)
    a_full, _, _ = solve(al, 4, dim, True)
    tab = one_particle_tables_float(10, 4, dim)
    E = trial_expansion("vector", 6, a_full, "hcs", tab, 10)
    # momentum of phi_M c sum_r E_qr S_r^{(d/2)} is E_q0 <c^2>_M: only r = 0 carries momentum
    assert np.abs(E[..., 0]).max() == 0.0
    # and the uncorrected f0 c S_q do carry momentum (the correction is not vacuous)
    E0 = np.einsum("nk,kqr->nqr", a_full, tab["Cvec"][:5])
    assert np.abs(E0[:, 1:7, 0]).max() > 1e-3


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("kwargs", [{"method": "first-sonine"}, {"method": "modified-sonine"},
                                    {"method": "sonine"}, {"method": "sonine", "weight": "hcs", "order": 3},
                                    {"method": "sonine", "order": 12, "hcs_order": 6}])
def test_limits_and_no_nan(dim, kwargs):
    r1 = transport(1.0, dim=dim, warn=False, **kwargs)
    assert r1.mu == 0.0 and r1.zeta == 0.0
    near = transport(1 - 1e-12, dim=dim, warn=False, **kwargs)
    for q in ("eta", "kappa", "mu", "zeta"):
        assert np.isfinite(getattr(near, q))
        assert getattr(near, q) == pytest.approx(getattr(r1, q), abs=1e-9)
    r0 = transport(0.0, dim=dim, warn=False, **kwargs)
    assert all(np.isfinite(getattr(r0, q)) for q in ("eta", "kappa", "mu", "zeta", "a2"))
    fine = transport(np.linspace(0, 1, 1001), dim=dim, warn=False, **kwargs)
    for q in ("eta", "kappa", "mu", "zeta", "a2", "eta_err", "kappa_err", "mu_err"):
        assert np.all(np.isfinite(getattr(fine, q))), q


def test_mu_vanishes_like_one_minus_alpha():
    eps = np.array([1e-3, 1e-4, 1e-5])
    for method in ("first-sonine", "modified-sonine", "sonine"):
        mu = transport(1 - eps, method=method, warn=False).mu
        ratio = mu / eps
        assert np.all(np.abs(np.diff(ratio)) < 1e-2 * np.abs(ratio[:-1])), method


@pytest.mark.parametrize("dim", [2, 3])
def test_oscillating_kappa_is_flagged(dim):
    # docs/accuracy.md: with Maxwellian weight the kappa*, mu* sequences oscillate at strong dissipation
    with pytest.warns(NotConvergedWarning, match="kappa"):
        r = transport(0.3, dim=dim, method="sonine", order=6, weight="maxwellian")
    assert not r.converged and not r.converged_by["kappa"]
    assert r.kappa_err > 0.05 * abs(r.kappa)


def test_converged_case_has_small_error_and_no_warning(no_warnings):
    r = transport(0.9, dim=3, method="sonine", order=8, hcs_order=6)
    assert r.converged
    assert r.eta_err < 1e-5 and r.kappa_err < 1e-4 and r.mu_err < 1e-4


@pytest.mark.parametrize("method,kw", [("first-sonine", {}), ("modified-sonine", {}),
                                       ("sonine", {"order": 5, "hcs_order": 4, "weight": "hcs"})])
def test_error_is_measured_against_the_converged_solution(method, kw):
    """*_err = |value - converged| + the converged error bound (triangle inequality)."""
    alpha = np.array([0.0, 0.3, 0.7, 0.99])
    ref = transport(alpha, dim=3)
    r = transport(alpha, dim=3, method=method, warn=False, **kw)
    for q in ("eta", "kappa", "mu", "zeta", "a2"):
        expected = np.abs(getattr(r, q) - getattr(ref, q)) + getattr(ref, q + "_err")
        np.testing.assert_allclose(getattr(r, q + "_err"), expected, rtol=1e-12, err_msg=q)

@pytest.mark.slow
def test_weights_agree_where_converged():
    # two different Galerkin weights are independent routes to the same number where both converge
    kw = dict(dim=3, method="sonine", order=12, hcs_order=8, warn=False)
    m = transport(0.9, weight="maxwellian", **kw)
    h = transport(0.9, weight="hcs", **kw)
    for q in ALL:
        assert getattr(m, q) == pytest.approx(getattr(h, q), rel=2e-6)


def test_vectorised_equals_scalar_loop():
    al = np.array([[0.1, 0.45], [0.77, 1.0]])
    r = transport(al, dim=2, order=4, weight="hcs", warn=False, method="sonine")
    for idx in np.ndindex(al.shape):
        s = transport(float(al[idx]), dim=2, order=4, weight="hcs", warn=False, method="sonine")
        assert isinstance(s.eta, float) and isinstance(s.converged, bool)
        # equal up to rounding amplified by the conditioning (kappa* ~ 1e3 is a non-converged value here)
        for q in ("eta", "kappa", "mu", "zeta", "a2", "kappa_err"):
            assert getattr(s, q) == pytest.approx(getattr(r, q)[idx], rel=1e-9, abs=1e-15)


def test_only_zeta_requested():
    for method in ("first-sonine", "modified-sonine", "sonine"):
        r = transport(0.6, method=method, quantities=["zeta"], warn=False)
        assert np.isfinite(r.zeta) and np.isnan(r.eta) and np.isnan(r.kappa)


def test_quantities_subset():
    r = transport(0.5, quantities=("eta",), warn=False)
    assert np.isfinite(r.eta) and np.isnan(r.kappa) and np.isnan(r.mu)
    assert set(r.converged_by) == {"eta"}


@pytest.mark.parametrize("kwargs,match", [
    ({"method": "chapman"}, "method"), ({"order": 0}, "order"), ({"order": 17}, "order"), ({"order": "3"}, "order"),
    ({"hcs_order": 1}, "hcs_order"), ({"hcs_order": 40}, "hcs_order"), ({"weight": "uniform"}, "weight"),
    ({"method": "first-sonine", "order": 2}, "order"), ({"method": "modified-sonine", "weight": "hcs"}, "weight"),
    ({"hcs_nonlinear": 1}, "hcs_nonlinear"), ({"dim": 1}, "dim"), ({"quantities": ["viscosity"]}, "quantities"),
    ({"quantities": []}, "quantities"),
])
def test_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        transport(0.5, **kwargs)


@pytest.mark.parametrize("alpha", [-1e-9, 1.0000001, float("nan"), "x", None])
def test_bad_alpha(alpha):
    with pytest.raises(ValueError, match="alpha"):
        transport(alpha)


def test_radial_method_agrees_where_sonine_converges():
    # two independent discretisations (Sonine Galerkin, radial solver) where the Sonine sequence converges
    r = transport(0.9, dim=3, method="radial")
    s = transport(0.9, dim=3, method="sonine", order=12, hcs_order=10, weight="maxwellian", warn=False)
    assert r.converged and r.metadata["method"] == "radial"
    for q in ("eta", "kappa", "mu"):
        assert getattr(r, q) == pytest.approx(getattr(s, q), rel=1e-6), q


def test_radial_method_converges_at_strong_dissipation(no_warnings):
    r = transport(0.3, dim=3, method="radial", quantities=("kappa",))
    assert r.converged and r.kappa_err < 1e-4 * r.kappa
    with pytest.warns(NotConvergedWarning):
        assert not transport(0.3, dim=3, method="sonine", weight="maxwellian").converged


@pytest.mark.parametrize("kwargs,match", [({"weight": "hcs"}, "weight"), ({"hcs_order": 4}, "hcs_order"),
                                          ({"order": 7}, "order")])
def test_radial_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        transport(0.5, method="radial", **kwargs)
