"""Enskog first Sonine: the hand-typed GD99 oracle against published limits, and the engine-built
coefficients against the oracle; the d chi/d phi question settled by momentum conservation."""
import numpy as np
import pytest
import sympy

import published as pub
from granular_transport.api import closed_form
from granular_transport.enskog import gd99_first_sonine as gd
from granular_transport.enskog.chi import contact_value
from granular_transport.enskog.first_sonine import packing_constants, enskog_closed_form, first_sonine, transfer_integrals

ALPHAS = np.linspace(0.0, 1.0, 21)
PHIS = [0.0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5]


# --- the oracle against two independent published sets ---------------------------------------

@pytest.mark.parametrize("phi", PHIS)
def test_oracle_elastic_limit_is_chapman_cowling(phi):
    cv = contact_value("cs", phi, 3)
    for conv in ("mfix", "log"):
        o = gd.gd99(1.0, phi, cv.chi, cv.dchi_dphi, conv)
        assert o["eta"] == pytest.approx(gd.chapman_cowling_eta(phi, cv.chi), rel=1e-14)
        assert o["kappa"] == pytest.approx(gd.chapman_cowling_kappa(phi, cv.chi), rel=1e-14)
        assert o["gamma"] == pytest.approx(gd.chapman_cowling_bulk(phi, cv.chi), rel=1e-14)
        assert o["p"] == pytest.approx(1 + 4 * phi * cv.chi, rel=1e-15)
        assert o["zeta0"] == 0 and o["mu"] == 0


def test_chapman_cowling_two_written_forms_agree():
    # the published GD99 first-Sonine set (Garzó & Dufty 1999, as transcribed in MFIX `GD_99`) quotes the elastic limit expanded in b rho = 4 phi; the oracle uses the squares
    for phi, chi in [(0.1, 1.3), (0.3, 2.5), (0.45, 4.1)]:
        b = 4 * phi
        eta = 1 / chi + 4 / 5 * b + 4 / 25 * (1 + 12 / np.pi) * b**2 * chi
        kap = 1 / chi + 6 / 5 * b + 9 / 25 * (1 + 32 / (9 * np.pi)) * b**2 * chi
        assert gd.chapman_cowling_eta(phi, chi) == pytest.approx(eta, rel=1e-14)
        assert gd.chapman_cowling_kappa(phi, chi) == pytest.approx(kap, rel=1e-14)


def test_oracle_dilute_limit_is_first_sonine():
    # phi -> 0 (chi -> 1): the dilute first-Sonine formulas of BDKS 1998 / GD99 (tests/published.py)
    o = gd.gd99(ALPHAS, 0.0, 1.0, 2.5, "log")
    assert np.allclose(o["eta"], pub.eta(ALPHAS, 3), rtol=1e-13)
    assert np.allclose(o["kappa"], pub.kappa(ALPHAS, 3), rtol=1e-13)
    assert np.allclose(o["mu"], pub.mu(ALPHAS, 3), rtol=1e-12, atol=1e-15)
    assert np.allclose(o["zeta0"], pub.zeta_first(ALPHAS, 3), rtol=1e-13, atol=1e-16)
    assert np.allclose(o["nu_eta"], pub.nu_eta(ALPHAS, 3), rtol=1e-13)
    assert np.allclose(o["nu_kappa"], pub.nu_kappa(ALPHAS, 3), rtol=1e-13)


# --- the transfer integrator against the engine (independent methods) ------------------------

@pytest.mark.parametrize("dim", [2, 3])
def test_gaussian_integrator_reproduces_engine_collision_frequencies(dim):
    # the exact Gaussian pair integrator of first_sonine (frame of the collision direction) and the
    # collision engine (granular_transport.collision) are independent: same zeta*, nu_kappa*, nu_eta*
    T = transfer_integrals(dim)
    al, a2 = sympy.symbols("alpha a2")
    kd = packing_constants(dim)[1]
    d = dim
    zeta = (1 - al**2) * kd * T["I_zeta"] / (2 * d)
    nuk = -kd * T["L_kappa"] / sympy.Rational(d * (d + 2), 4)
    nue = -kd * T["L_eta"] / sympy.Rational((d + 2) * (d - 1), 4)
    a2v = closed_form("a2", dim=dim)
    for name, expr in (("zeta", zeta), ("nu_kappa", nuk), ("nu_eta", nue)):
        assert sympy.simplify(expr.subs(a2, a2v) - closed_form(name, dim=dim)) == 0, name


# --- the engine-built prototype against the oracle ---------------------------------------------

@pytest.mark.parametrize("phi", PHIS)
def test_prototype_reproduces_oracle_log_convention(phi):
    r = first_sonine(ALPHAS, phi, 3, chi="carnahan-starling")
    cv = contact_value("cs", phi, 3)
    o = gd.gd99(ALPHAS, phi, cv.chi, cv.dchi_dphi, "log")
    for ours, theirs in [("p", "p"), ("zeta0", "zeta0"), ("zeta10", "zeta_U10"), ("eta_k", "eta_k"), ("eta", "eta"),
                         ("lambda", "gamma"), ("kappa_k", "kappa_k"), ("kappa", "kappa"), ("mu_k", "mu_k"), ("mu", "mu")]:
        assert np.allclose(r[ours], o[theirs], rtol=1e-12, atol=1e-13), ours


@pytest.mark.parametrize("model", ["torquato", "ma-ahmadi", "lun-savage"])
def test_prototype_reproduces_oracle_other_chi(model):
    phi = 0.55
    r = first_sonine(ALPHAS, phi, 3, chi=model)
    cv = contact_value(model, phi, 3)
    o = gd.gd99(ALPHAS, phi, cv.chi, cv.dchi_dphi, "log")
    for q in ("eta", "kappa", "mu"):
        assert np.allclose(r[q], o[q], rtol=1e-12), q


def test_mfix_convention_differs_from_the_derivation():
    # MFIX's D = dchi/dphi changes mu* by far more than any truncation effect at moderate density
    cv = contact_value("cs", 0.3, 3)
    log = gd.gd99(0.5, 0.3, cv.chi, cv.dchi_dphi, "log")["mu"]
    mfix = gd.gd99(0.5, 0.3, cv.chi, cv.dchi_dphi, "mfix")["mu"]
    assert mfix / log - 1 > 0.5
    # and they coincide where chi' = chi' / chi cannot matter: phi = 0
    assert gd.gd99(0.5, 0.0, 1.0, 2.5, "mfix")["mu"] == gd.gd99(0.5, 0.0, 1.0, 2.5, "log")["mu"]


@pytest.mark.parametrize("phi", [0.0, 0.1, 0.3, 0.5])
def test_prototype_2d_elastic_limit_is_gass(phi):
    r = first_sonine(1.0, phi, 2, chi="henderson")
    chi = r["chi"]
    assert r["eta"] == pytest.approx(gd.gass_eta(phi, chi), rel=1e-13)
    assert r["kappa"] == pytest.approx(gd.gass_kappa(phi, chi), rel=1e-13)
    assert r["p"] == pytest.approx(1 + 2 * phi * chi, rel=1e-15)
    assert r["mu"] == pytest.approx(0, abs=1e-15)


@pytest.mark.parametrize("dim", [2, 3])
def test_prototype_dilute_limit_is_published_first_sonine(dim):
    r = first_sonine(ALPHAS, 0.0, dim)
    for q in ("eta", "kappa", "mu"):
        assert np.allclose(r[q], getattr(pub, q)(ALPHAS, dim), rtol=1e-12, atol=1e-15), q
    assert np.allclose(r["zeta0"], pub.zeta_first(ALPHAS, dim), rtol=1e-12, atol=1e-16)
    assert np.all(r["lambda"] == 0) and np.all(r["zeta_U"] == 0) and np.all(r["zeta10"] == 0)


# --- the d chi/d phi question -------------------------------------------------------------------

@pytest.mark.parametrize("model", ["carnahan-starling", "torquato", "ma-ahmadi"])
@pytest.mark.parametrize("phi", [0.2, 0.45, 0.58])
def test_momentum_conservation_requires_log_derivative(model, phi):
    """Solubility: the grad ln n source must carry no momentum (docs/theory.md, Enskog section 4).

    Kinetic part: (d/2)(p* - 1 + phi dp*/dphi), with dp*/dphi by a central finite difference of
    the engine's p*(phi) (an independent step); transfer part: n sigma^d chi (1 + phi D/2) M_B.
    Zero with D = d ln chi/d phi; O(1) with MFIX's D = d chi/d phi.
    """
    dim = 3
    E = enskog_closed_form(dim)
    al, ph, ch = sympy.symbols("alpha phi chi")
    p_of = sympy.lambdify((al, ph, ch), E["p"])
    MB = sympy.lambdify(al, transfer_integrals(dim)["M_B"])
    nsd = float(packing_constants(dim)[0])
    for alpha in (0.0, 0.6, 1.0):
        def pstar(x):
            return p_of(alpha, x, contact_value(model, x, dim).chi)

        h = 1e-6
        dp = (pstar(phi + h) - pstar(phi - h)) / (2 * h)
        kinetic = dim / 2 * (pstar(phi) - 1 + phi * dp)
        cv = contact_value(model, phi, dim)
        base = nsd * phi * cv.chi * MB(alpha)
        log_residual = kinetic + base * (1 + phi * cv.dlnchi_dphi / 2)
        mfix_residual = kinetic + base * (1 + phi * cv.dchi_dphi / 2)
        assert abs(log_residual) < 1e-7 * kinetic
        assert abs(mfix_residual) > 0.1 * kinetic


def test_cooling_coupling_is_the_log_derivative_of_zeta0():
    # d ln zeta0 / d ln n at fixed T, zeta0 = zeta0* nu0 with nu0 ~ n: finite difference in phi
    for model, phi in [("carnahan-starling", 0.3), ("torquato", 0.55)]:
        def lnz(x):
            return np.log(x * first_sonine(0.5, x, 3, chi=model)["zeta0"])

        h = 1e-6
        fd = (lnz(phi + h) - lnz(phi - h)) / (2 * h) * phi
        cv = contact_value(model, phi, 3)
        assert fd == pytest.approx(1 + phi * cv.dlnchi_dphi, rel=1e-7)
        assert abs(fd - (1 + phi * cv.dchi_dphi)) > 0.5


@pytest.mark.parametrize("phi,chi", [(0.1, 1.4), (0.3, 2.0), (0.5, 5.0)])
def test_zeta_U_at_a2_zero_matches_ghd_monodisperse_limit(phi, chi):
    # zeta10 (transfer) and zeta11 (scalar part of f1, trial phi_M S_2) against MFIX's GHD routine
    E = enskog_closed_form(3)
    al, a2, ph, ch, zd = sympy.symbols("alpha a2 phi chi zeta_dil")
    sub = {a2: 0, zd: sympy.Rational(5, 12) * (1 - al**2)}
    z10 = sympy.lambdify((al, ph, ch), E["zeta10"].subs(sub))
    z11 = sympy.lambdify((al, ph, ch), E["zeta11"].subs(sub))
    for alpha in (0.0, 0.3, 0.6, 0.9, 1.0):
        ref10, ref11 = gd.ghd07_zeta_U_monodisperse(alpha, phi, chi)
        assert z10(alpha, phi, chi) == pytest.approx(ref10, rel=1e-13, abs=1e-16)
        assert z11(alpha, phi, chi) == pytest.approx(ref11, rel=1e-12, abs=1e-16)


def test_scalar_part_gives_no_collisional_pressure():
    # the div U part of f1 (phi_M S_2) does not enter the bulk viscosity at this order
    for dim in (2, 3):
        assert transfer_integrals(dim)["J_PE"] == 0
