"""Dense modified Sonine (GTSH 2012 without gas): the engine-built response against the MFIX and
sedFoam transcriptions (tests/gtsh_oracle.py), its dilute and elastic limits, and the trial functions."""
import numpy as np
import pytest
import sympy

import gtsh_oracle as go
import published as pub
from granular_transport.api import closed_form, transport
from granular_transport.enskog import gd99_first_sonine as gd
from granular_transport.enskog.chi import contact_value
from granular_transport.enskog.first_sonine import enskog_closed_form, first_sonine, transfer_integrals
from granular_transport.enskog.modified_sonine import (hcs_trial_integrals, modified_sonine_response,
                                                       response_closed_form)
from granular_transport.enskog.response import DENSE_QUANTITIES, RESPONSE_NAMES, combine

ALPHAS = np.linspace(0.0, 1.0, 41)
PHIS = [0.0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5]
AL, A2 = sympy.symbols("alpha a2")


def dense(phi, dim, alpha=ALPHAS, chi="carnahan-starling"):
    cv = contact_value(chi, phi, dim)
    return combine(modified_sonine_response(alpha, dim), phi, cv.chi, cv.dlnchi_dphi, alpha, dim), cv


# --- 1. the MFIX GT_PDE_GTSH transcription -----------------------------------------------------

@pytest.mark.parametrize("phi", PHIS)
def test_reproduces_mfix_gtsh(phi):
    c, cv = dense(phi, 3)
    o = go.mfix_gtsh(ALPHAS, phi, cv.chi, cv.dchi_dphi)
    for q in ("p", "zeta0", "eta", "lambda", "kappa", "mu", "eta_k", "kappa_k", "mu_k"):
        np.testing.assert_allclose(c[q], o[q], rtol=1e-10, atol=1e-14, err_msg=q)


def test_a2_and_frequencies_are_mfix_gtsh():
    r = modified_sonine_response(ALPHAS, 3)
    o = go.mfix_gtsh(ALPHAS, 0.0, 1.0, 0.0)
    np.testing.assert_allclose(r["a2"], o["a2"], rtol=1e-13, atol=1e-16)
    np.testing.assert_allclose(r["zeta"], o["zeta0"], rtol=1e-13, atol=1e-16)
    for q in ("nu_eta", "nu_kappa"):
        nu = sympy.lambdify(AL, closed_form(q, method="modified-sonine", dim=3))(ALPHAS)
        np.testing.assert_allclose(nu, o[q], rtol=1e-13, err_msg=q)


def test_zeta_U_differs_from_mfix_in_zeta11_only():
    # zeta10 (transfer) agrees; zeta11: where a2 = 0 (alpha = 1/sqrt 2) every a2 choice drops out
    # and MFIX's rho_11 is 5/32 of the engine's (its prefactor 25/1024 = (5/32)^2 against 5/32);
    # the engine's zeta11 at a2 = 0 is the one checked against MFIX's GHD routine (test_enskog_oracle)
    r = modified_sonine_response(ALPHAS, 3)
    o = go.mfix_gtsh(ALPHAS, 1.0, 1.0, 0.0)  # per unit phi chi
    np.testing.assert_allclose(r["z10"], o["zeta10"], rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(o["zeta_U"], o["zeta10"] + o["zeta11"], rtol=1e-15)
    a = np.array([1 / np.sqrt(2)])
    r0, o0 = modified_sonine_response(a, 3), go.mfix_gtsh(a, 1.0, 1.0, 0.0)
    assert abs(r0["a2"][0]) < 1e-15
    fs = first_sonine(a, 1e-9, 3, chi=1.0, dlnchi_dphi=0.0)
    assert r0["z11"][0] == pytest.approx((fs["zeta_U"][0] - fs["zeta10"][0]) / 1e-9, rel=1e-6)
    assert r0["z11"][0] / o0["zeta11"][0] == pytest.approx(32 / 5, rel=1e-12)


# --- 1b. the sedFoam Garzo2012 transcription: every difference accounted for -------------------

def test_sedfoam_a2_numerator_is_seven_halves():
    e = np.linspace(0.0, 0.99, 34)
    # mu4_0 = 7/2 + e^2 instead of 9/2 + e^2: the numerator of a2 is larger by exactly 1
    denom = 3 / 32 * (69 + 10 * e**2) + 2 / (1 - e) - 5 * 19 / 16
    np.testing.assert_allclose(go.sedfoam_a2(e) - go.mfix_a2(e), 1 / denom, rtol=1e-13)
    np.testing.assert_allclose(go.mfix_a2(e), pub.a2_vne(e, 3), rtol=1e-13, atol=1e-16)
    assert go.sedfoam_a2(0.0) == pytest.approx(16 / 27, rel=1e-14)  # against van Noije-Ernst 16/81


@pytest.mark.parametrize("phi,chi", [(0.1, 1.3), (0.3, 2.4), (0.5, 5.0)])
def test_sedfoam_differences_are_the_documented_defects(phi, chi):
    # with the engine's a2 inserted, sedFoam differs from GTSH only by (a) nu_eta*: (1 + 7 a2/16) on
    # the (1-e)^2 term alone (operator precedence), (b) lambda without (1 - a2/16), (c) kappa: the
    # transfer term of kappa_k without phi chi, (d) bulk conductivity: C++ 7/16 == 0
    e = np.linspace(0.0, 0.99, 34)
    r = modified_sonine_response(e, 3)
    a2, zeta = r["a2"], r["zeta"]
    c = combine(r, phi, chi, 3.0, e, 3)
    s = go.sedfoam_garzo2012(e, phi, chi, a2=a2)
    nu = {q: sympy.lambdify(AL, closed_form(q, method="modified-sonine", dim=3))(e) for q in ("nu_eta", "nu_kappa")}
    dC = nu["nu_eta"] - zeta / 2
    eta_k_sed = c["eta_k"] * dC / (dC - 7 * a2 / 16)
    np.testing.assert_allclose(s["eta"], c["eta"] + (eta_k_sed - c["eta_k"]) * (1 + 4 / 5 * (1 + e) * phi * chi),
                               rtol=1e-12)
    np.testing.assert_allclose(s["lambda"] * (1 - a2 / 16), c["lambda"], rtol=1e-12)
    dA = nu["nu_kappa"] - 2 * zeta
    no_phichi = 2 / 5 * (1 + e)**2 * (2 * e - 1 + a2 * (1 + e)) * (1 - phi * chi) / (chi * dA)
    lost_bulk = 256 / (25 * np.pi) * phi**2 * chi * (1 + e) * 7 / 16 * a2
    np.testing.assert_allclose(s["kappa"], c["kappa"] + no_phichi * (1 + 6 / 5 * (1 + e) * phi * chi) - lost_bulk,
                               rtol=1e-12)


# --- 2. dilute limit ------------------------------------------------------------------------------

@pytest.mark.parametrize("dim", [2, 3])
def test_dilute_limit_is_the_package_modified_sonine_exactly(dim):
    R = response_closed_form(dim)
    for mine, q in (("kappa0", "kappa"), ("mu0", "mu"), ("eta0", "eta"), ("zeta", "zeta"), ("a2", "a2")):
        assert sympy.cancel(R[mine] - closed_form(q, method="modified-sonine", dim=dim)) == 0, q


@pytest.mark.parametrize("dim", [2, 3])
def test_dilute_limit_numerically(dim):
    c = combine(modified_sonine_response(ALPHAS, dim), 0.0, 1.0, 2.5, ALPHAS, dim)
    t = transport(ALPHAS, dim=dim, method="modified-sonine", warn=False)
    for q in ("eta", "kappa", "mu"):
        np.testing.assert_allclose(c[q], getattr(t, q), rtol=1e-13, atol=1e-15, err_msg=q)
    np.testing.assert_allclose(c["zeta0"], t.zeta, rtol=1e-13, atol=1e-16)
    assert np.all(c["p"] == 1) and np.all(c["lambda"] == 0) and np.all(c["zeta_U"] == 0)


# --- 3. elastic limit -----------------------------------------------------------------------------

@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("phi", [0.0, 0.1, 0.3, 0.5])
def test_elastic_limit_is_enskog_first_sonine(dim, phi):
    c, cv = dense(phi, dim, alpha=np.array([1.0]), chi="carnahan-starling" if dim == 3 else "henderson")
    ref = first_sonine(np.array([1.0]), phi, dim)
    for q in DENSE_QUANTITIES:
        np.testing.assert_allclose(c[q], ref[q], rtol=1e-13, atol=1e-15, err_msg=q)
    eta, kappa = (gd.chapman_cowling_eta, gd.chapman_cowling_kappa) if dim == 3 else (gd.gass_eta, gd.gass_kappa)
    assert c["eta"][0] == pytest.approx(eta(phi, cv.chi), rel=1e-13)
    assert c["kappa"][0] == pytest.approx(kappa(phi, cv.chi), rel=1e-13)
    assert c["mu"][0] == 0 and c["zeta0"][0] == 0 and c["zeta_U"][0] == 0


# --- structure: first-Sonine dense formulas with the modified frequencies, apart from zeta11 ----

@pytest.mark.parametrize("dim", [2, 3])
def test_same_as_first_sonine_formulas_with_modified_frequencies(dim):
    E = enskog_closed_form(dim)
    args = sympy.symbols("alpha a2 phi chi dchi nu_eta_dil nu_kappa_dil zeta_dil")
    dil = {q: sympy.lambdify(AL, closed_form(q, method="modified-sonine", dim=dim))(ALPHAS)
           for q in ("a2", "nu_eta", "nu_kappa", "zeta")}
    r = modified_sonine_response(ALPHAS, dim)
    for phi, chi, dchi in [(0.1, 1.4, 3.0), (0.3, 2.5, 9.0), (0.5, 5.0, 40.0)]:
        c = combine(r, phi, chi, dchi / chi, ALPHAS, dim)
        for q in ("p", "zeta0", "zeta10", "eta_k", "eta", "lambda", "kappa_k", "kappa", "mu_k", "mu"):
            ref = sympy.lambdify(args, E[q])(ALPHAS, dil["a2"], phi, chi, dchi, dil["nu_eta"], dil["nu_kappa"],
                                             dil["zeta"]) * np.ones_like(ALPHAS)
            mine = phi * chi * r["z10"] if q == "zeta10" else c[q]
            np.testing.assert_allclose(mine, ref, rtol=1e-12, atol=1e-14, err_msg=q)


@pytest.mark.parametrize("dim", [2, 3])
def test_modified_frequencies_are_gsm(dim):
    for q in ("nu_eta", "nu_kappa"):
        nu = sympy.lambdify(AL, closed_form(q, method="modified-sonine", dim=dim))(ALPHAS)
        np.testing.assert_allclose(nu, getattr(pub, q)(ALPHAS, dim, modified=True), rtol=1e-13, err_msg=q)


@pytest.mark.parametrize("dim", [2, 3])
def test_zeta11_stays_small_and_vanishes_at_the_limits(dim):
    r = modified_sonine_response(np.linspace(0.0, 1.0, 201), dim)
    assert np.max(np.abs(r["z11"])) < 0.03
    R = response_closed_form(dim)
    assert R["z11"].subs(AL, 1) == 0
    assert sympy.limit(R["z11"] / (1 - AL), AL, 1) == 0  # a double zero at alpha = 1, as zeta0 * a2


# --- the HCS-weighted trial functions -------------------------------------------------------------

@pytest.mark.parametrize("dim", [2, 3])
def test_trial_functions_carry_no_conserved_moments(dim):
    H = hcs_trial_integrals(dim)
    assert H["mass_E"] == 0 and H["energy_E"] == 0 and H["momentum_A"] == 0
    assert H["lambda1"] == -sympy.Rational(dim + 2, 2) * A2


@pytest.mark.parametrize("dim", [2, 3])
def test_trial_integrals_at_a2_zero_are_the_first_sonine_ones(dim):
    H, T = hcs_trial_integrals(dim), transfer_integrals(dim)
    z = {A2: 0}
    assert sympy.simplify(H["Q_A"].subs(z) - T["I_q_maxwell"]) == 0
    assert sympy.simplify(H["P_C"].subs(z) - T["I_P"].subs(z)) == 0
    assert sympy.simplify(H["L_E"].subs(z) - T["L_E"].subs(z)) == 0
    assert sympy.simplify(H["J_E"].subs(z) - T["J_E"].subs(z)) == 0


@pytest.mark.parametrize("dim", [2, 3])
def test_collisional_transfer_factors_do_not_depend_on_a2(dim):
    # the ratio collisional/kinetic flux of the zero-momentum HCS trial function is exactly the
    # Maxwellian one: GTSH's a2-free factors 1 + (6/5)(1+alpha) phi chi and 1 + (4/5)(1+alpha) phi chi
    H = hcs_trial_integrals(dim)
    for num, den in (("Q_A", "K_A"), ("P_C", "K_C")):
        ratio = sympy.cancel(H[num] / H[den])
        assert not ratio.has(A2), num
    assert H["J_PE"] == 0  # the scalar part gives no collisional pressure: lambda is the HCS term alone


# --- interface --------------------------------------------------------------------------------

def test_shapes_and_errors():
    r = modified_sonine_response(0.5, 3)
    assert set(r) == set(RESPONSE_NAMES) and all(isinstance(v, np.ndarray) and v.shape == () for v in r.values())
    r = modified_sonine_response(np.full((2, 3), 0.7), 2)
    assert all(v.shape == (2, 3) for v in r.values())
    with pytest.raises(ValueError):
        modified_sonine_response(1.5, 3)
    with pytest.raises(ValueError):
        modified_sonine_response(0.5, 4)
