"""SI values of the dense-gas (Enskog) coefficients: dimensional() with a DenseTransportResult and with
the material density rho_p and the solid fraction phi instead of m and n.

Hand-computed references (docs/theory.md, Enskog section 1; granular_transport/units.py):

- 3D glass beads, sigma = 1 mm, rho_p = 2500 kg/m^3, phi = 0.3, T = 1e-9 J:
  V_p = pi sigma^3/6 = 5.235987755982989e-10 m^3, m = 1.3089969389957472e-6 kg,
  n = phi/V_p = 5.729577951308232e8 m^-3, n T = 0.5729577951308232 Pa,
  eta0 = (5/(16 sigma^2)) (m T/pi)^(1/2) = (5/16) (rho_p T/(6 sigma))^(1/2) = 6.378879538497860e-3 Pa s,
  kappa0 = (d(d+2)/(2(d-1))) eta0/m = (15/4) eta0/m = 18274.14377891428 m^-1 s^-1,
  nu0 = n T/eta0 = 89.82107150211949 s^-1.
- 2D disks, sigma = 2 mm, rho_p = 5 kg/m^2 (mass per disk area), phi = 0.4, T = 2e-8 J:
  V_p = pi sigma^2/4 = 3.141592653589793e-6 m^2, n = 127323.95447351627 m^-2,
  n T = 2.5464790894703254e-3 N/m, eta0 = (1/(2 sigma)) (m T/pi)^(1/2) = (rho_p T)^(1/2)/4
  = 7.905694150420948e-5 kg/s, kappa0 = (d(d+2)/(2(d-1))) eta0/m = 4 eta0/m = 20.131684841794814 s^-1,
  nu0 = 32.21069574687170 s^-1.
"""
import math
import types

import numpy as np
import pytest

from granular_transport.units import K_B, dimensional, particle_volume

BEADS = dict(sigma=1e-3, rho_p=2500.0, phi=0.3, T=1e-9)
DISKS = dict(sigma=2e-3, rho_p=5.0, phi=0.4, T=2e-8, dim=2)
NT3, ETA0_3, KAPPA0_3, NU0_3 = 0.5729577951308232, 6.378879538497860e-3, 18274.14377891428, 89.82107150211949
NT2, ETA0_2, KAPPA0_2, NU0_2 = 2.5464790894703254e-3, 7.905694150420948e-5, 20.131684841794814, 32.21069574687170
REDUCED = dict(eta=1.3, kappa=1.7, mu=0.4, p=2.5, zeta0=0.6, zeta_U=-0.05, lambda_=0.8, eta_k=0.9, kappa_k=1.1,
               mu_k=0.3)


def _expected(red, nT, eta0, kappa0, nu0, n):
    T = nT / n
    return {"eta": red["eta"] * eta0, "kappa": red["kappa"] * kappa0, "mu": red["mu"] * T * kappa0 / n,
            "p": red["p"] * nT, "zeta0": red["zeta0"] * nu0, "zeta_U": red["zeta_U"], "lambda_": red["lambda_"] * eta0,
            "eta_k": red["eta_k"] * eta0, "kappa_k": red["kappa_k"] * kappa0, "mu_k": red["mu_k"] * T * kappa0 / n}


def test_particle_volume():
    assert particle_volume(1e-3, 3) == pytest.approx(math.pi * 1e-9 / 6, rel=1e-15)
    assert particle_volume(2e-3, 2) == pytest.approx(math.pi * 1e-6, rel=1e-15)


def test_glass_beads_3d_by_hand():
    r = dimensional(**BEADS, **REDUCED)
    assert r.eta0 == pytest.approx(ETA0_3, rel=1e-14)
    assert r.kappa0 == pytest.approx(KAPPA0_3, rel=1e-14)
    assert r.nu0 == pytest.approx(NU0_3, rel=1e-14)
    assert r.metadata["n"] == pytest.approx(5.729577951308232e8, rel=1e-14)
    assert r.metadata["m"] == pytest.approx(1.3089969389957472e-6, rel=1e-14)
    for key, want in _expected(REDUCED, NT3, ETA0_3, KAPPA0_3, NU0_3, 5.729577951308232e8).items():
        assert getattr(r, key) == pytest.approx(want, rel=1e-14), key
    assert r.p == pytest.approx(2.5 * 0.5729577951308232, rel=1e-14)  # Pa
    assert r.zeta_U == -0.05
    u = r.units
    assert (u["p"], u["lambda_"], u["zeta0"], u["zeta_U"], u["eta_k"], u["kappa_k"], u["mu_k"]) == \
        ("Pa", "Pa s", "s^-1", "-", "Pa s", "m^-1 s^-1", "J m^2 s^-1")
    assert r.metadata["phi"] == 0.3 and r.metadata["rho_p"] == 2500.0


def test_disks_2d_by_hand():
    r = dimensional(**DISKS, **REDUCED)
    assert r.eta0 == pytest.approx(ETA0_2, rel=1e-14)
    assert r.eta0 == pytest.approx(math.sqrt(5.0 * 2e-8) / 4, rel=1e-14)
    assert r.kappa0 == pytest.approx(KAPPA0_2, rel=1e-14)
    assert r.nu0 == pytest.approx(NU0_2, rel=1e-13)
    for key, want in _expected(REDUCED, NT2, ETA0_2, KAPPA0_2, NU0_2, 127323.95447351627).items():
        assert getattr(r, key) == pytest.approx(want, rel=1e-13), key
    assert r.units["p"] == "N m^-1" and r.units["lambda_"] == "kg s^-1" and r.units["kappa_k"] == "s^-1"


def test_rho_p_and_phi_equal_m_and_n():
    vol = math.pi * 1e-9 / 6
    a = dimensional(**BEADS, **REDUCED)
    b = dimensional(sigma=1e-3, m=2500.0 * vol, n=0.3 / vol, T=1e-9, **REDUCED)
    for key in REDUCED:
        assert getattr(a, key) == pytest.approx(getattr(b, key), rel=1e-14), key
    mixed = dimensional(sigma=1e-3, m=2500.0 * vol, phi=0.3, T=1e-9, eta=1.0)  # m from m, n from phi
    assert mixed.eta == pytest.approx(a.eta / 1.3, rel=1e-14) and mixed.nu0 == pytest.approx(a.nu0, rel=1e-14)


def test_kelvin_pressure():
    T_K = 1e-9 / K_B
    r = dimensional(p=2.0, lambda_=1.0, sigma=1e-3, rho_p=2500.0, phi=0.3, T=T_K, temperature_in_kelvin=True)
    assert r.p == pytest.approx(2.0 * NT3, rel=1e-14)
    assert r.lambda_ == pytest.approx(ETA0_3, rel=1e-14)


def test_dense_result_phi_and_every_quantity():
    """phi comes from the result; each SI value is the reduced one times its scale."""
    from granular_transport import transport

    res = transport(np.array([[0.5], [0.9]]), 3, phi=np.array([0.1, 0.2, 0.3]))
    r = dimensional(res, sigma=1e-3, rho_p=2500.0, T=1e-9)
    vol = math.pi * 1e-9 / 6
    n = res.phi / vol
    T = 1e-9
    m = 2500.0 * vol
    eta0 = 5 / (16 * 1e-6) * math.sqrt(m * T / math.pi)
    kappa0 = 15 / 4 * eta0 / m
    nu0 = n * T / eta0
    np.testing.assert_allclose(r.p, res.p * n * T, rtol=1e-14)
    np.testing.assert_allclose(r.zeta0, res.zeta0 * nu0, rtol=1e-14)
    np.testing.assert_allclose(r.lambda_, res.lambda_ * eta0, rtol=1e-14)
    np.testing.assert_allclose(r.eta, res.eta * eta0, rtol=1e-14)
    np.testing.assert_allclose(r.eta_k, res.eta_k * eta0, rtol=1e-14)
    np.testing.assert_allclose(r.kappa, res.kappa * kappa0, rtol=1e-14)
    np.testing.assert_allclose(r.kappa_k, res.kappa_k * kappa0, rtol=1e-14)
    np.testing.assert_allclose(r.mu, res.mu * T * kappa0 / n, rtol=1e-14)
    np.testing.assert_allclose(r.mu_k, res.mu_k * T * kappa0 / n, rtol=1e-14)
    np.testing.assert_array_equal(r.zeta_U, res.zeta_U)
    assert r.zeta is None and r.p.shape == (2, 3)
    np.testing.assert_array_equal(r.metadata["phi"], res.phi)
    assert r.metadata["source"]["method"] == "converged"
    # the same phi given explicitly, and an n consistent with it, are accepted
    again = dimensional(res, sigma=1e-3, rho_p=2500.0, T=1e-9, phi=res.phi)
    np.testing.assert_array_equal(again.p, r.p)
    by_n = dimensional(res, sigma=1e-3, rho_p=2500.0, T=1e-9, n=n)
    np.testing.assert_allclose(by_n.p, r.p, rtol=1e-14)
    # explicit values win over the result's
    assert dimensional(res, sigma=1e-3, rho_p=2500.0, T=1e-9, p=1.0).p == pytest.approx(n * T)


def test_dilute_result_needs_n_or_phi():
    res = types.SimpleNamespace(eta=1.1, kappa=1.3, mu=0.2, zeta=0.3, dim=3, metadata={})
    with pytest.raises(ValueError, match=r"^n \(number density"):
        dimensional(res, sigma=1e-3, rho_p=2500.0, T=1e-9)
    r = dimensional(res, sigma=1e-3, rho_p=2500.0, T=1e-9, phi=0.3)
    assert r.eta == pytest.approx(1.1 * ETA0_3, rel=1e-14) and r.p is None


@pytest.mark.parametrize("kwargs, message", [
    (dict(sigma=1e-3, m=1e-6, rho_p=2500.0, phi=0.3, T=1e-9), r"^rho_p and m both"),
    (dict(sigma=1e-3, phi=0.3, T=1e-9), r"^m \(particle mass"),
    (dict(sigma=1e-3, rho_p=2500.0, n=1e8, phi=0.3, T=1e-9), r"^phi and n both"),
    (dict(sigma=1e-3, rho_p=2500.0, T=1e-9), r"^n \(number density"),
    (dict(sigma=1e-3, rho_p=-1.0, phi=0.3, T=1e-9), r"^rho_p must be a positive"),
    (dict(sigma=1e-3, rho_p="glass", phi=0.3, T=1e-9), r"^rho_p must be a positive"),
    (dict(sigma=1e-3, rho_p=2500.0, phi=0.0, T=1e-9), r"^phi must be a positive"),
    (dict(sigma=1e-3, rho_p=2500.0, phi=1.2, T=1e-9), r"^phi must be a solid fraction in \(0, 1\)"),
    (dict(sigma=1e-3, rho_p=2500.0, phi=float("nan"), T=1e-9), r"^phi must be a positive"),
    (dict(sigma=1e-3, rho_p=2500.0, phi=0.3, T=1e-9, lambda_=float("nan")), r"^lambda_ must be the reduced value"),
    (dict(sigma=1e-3, rho_p=2500.0, phi=0.3, T=1e-9, p="2"), r"^p must be the reduced value p\*"),
])
def test_bad_inputs_name_the_parameter(kwargs, message):
    with pytest.raises(ValueError, match=message):
        dimensional(**kwargs, eta=1.0)


def test_conflicts_with_the_dense_result():
    res = types.SimpleNamespace(p=1.5, eta=1.2, phi=np.array([0.1, 0.2]), dim=3, metadata={})
    with pytest.raises(ValueError, match=r"^phi=0\.3 differs from the phi of the dense result"):
        dimensional(res, sigma=1e-3, rho_p=2500.0, T=1e-9, phi=0.3)
    with pytest.raises(ValueError, match=r"^n conflicts with the dense result"):
        dimensional(res, sigma=1e-3, rho_p=2500.0, T=1e-9, n=1e8)
    zero = types.SimpleNamespace(p=1.0, phi=0.0, dim=3, metadata={})
    with pytest.raises(ValueError, match=r"^phi of the dense result must be a positive"):
        dimensional(zero, sigma=1e-3, rho_p=2500.0, T=1e-9)
