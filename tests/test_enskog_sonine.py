"""The dense response of the Sonine Galerkin method (granular_transport.enskog.sonine_response).

References: the first-Sonine dense set derived in docs/theory.md (Enskog) (enskog.first_sonine: the closed
forms, linear in a2); elastic Enskog theory (Chapman & Cowling, The Mathematical Theory of
Non-uniform Gases, 3rd ed. 1970, ch. 16: the transfer source is proportional to the dilute source
and the collisional fluxes see only the first Sonine coefficient); the Sonine-free radial response
(enskog.radial_response); the dilute ``sonine`` method (api.transport); momentum conservation.
"""
import numpy as np
import pytest
import sympy

from granular_transport.api import transport
from granular_transport.ce.sonine import sonine_systems
from granular_transport.collision.radial_quadrature import radial_rule
from granular_transport.collision.radial_transfer import pair_weights
from granular_transport.cooling_state.sonine import solve
from granular_transport.enskog import sonine_response as sr
from granular_transport.enskog.chi import contact_value
from granular_transport.enskog.first_sonine import (first_sonine, first_sonine_response, response_closed_form,
                                                    transfer_integrals)
from granular_transport.enskog.response import DENSE_QUANTITIES, RESPONSE_NAMES, combine
from granular_transport.basis.sonine import sonine_values

DIMS = [2, 3]
#: The dilute entries (equal to the dilute ``sonine`` method).
DILUTE = ("kappa0", "mu0", "eta0")


def state(alpha, dim, K):
    a_full, zeta, ok = solve(np.atleast_1d(np.asarray(alpha, dtype=float)), K, dim, True)
    assert ok.all()
    return a_full, zeta


# The tests share the transfer kernels (cached per alpha, sliced for a lower order): they are
# ordered so that the highest order at each alpha comes first.

# --- check 2: elastic Enskog theory at any order -----------------------------------------------

@pytest.mark.parametrize("dim", DIMS)
@pytest.mark.parametrize("weight", ["maxwellian", "hcs"])
def test_elastic_ratios_at_any_order(dim, weight):
    # Chapman & Cowling ch. 16: kappa1/kappa0 = tq0/kappa0 = 3 2^(d-1)/(d+2) (12/5 in 3D),
    # eta1/eta0 = tp0/eta0 = 2^d/(d+2) (8/5), and no mu, no zeta_U at alpha = 1
    cq, ce = 3 * 2 ** (dim - 1) / (dim + 2), 2**dim / (dim + 2)
    for N in (6, 2):  # the higher order first: the lower one slices its kernels
        r = {k: float(v) for k, v in sr.response_sonine(1.0, dim, order=N, hcs_order=4, weight=weight).items()}
        for k, ratio in (("kappa1", cq), ("tq0", cq), ("tq1", cq * cq)):
            assert r[k] / r["kappa0"] == pytest.approx(ratio, rel=1e-11), (N, k)
        for k, ratio in (("eta1", ce), ("tp0", ce), ("tp1", ce * ce)):
            assert r[k] / r["eta0"] == pytest.approx(ratio, rel=1e-11), (N, k)
        for k in ("mu0", "mu_a", "mu_b", "mu_c", "tB0", "tBa", "tBb", "tBc", "zeta", "a2", "z10", "z11"):
            assert abs(r[k]) < 1e-11, (N, k)


# --- check 1: N = 1 against the first-Sonine closed forms (docs/theory.md, Enskog §5-7) --------------

@pytest.mark.parametrize("dim", DIMS)
def test_elastic_first_order_equals_first_sonine_closed_form(dim):
    # alpha = 1 (a2 = 0): nothing is linearised, so N = 1, K = 2 is the first-Sonine set exactly
    r = sr.response_sonine(1.0, dim, order=1, hcs_order=2)
    ref = first_sonine_response(np.array([1.0]), dim)
    for k in RESPONSE_NAMES:
        assert float(r[k]) == pytest.approx(float(ref[k][0]), abs=1e-10), k
    for phi in (0.1, 0.3):
        cv = contact_value("carnahan-starling" if dim == 3 else "henderson", phi, dim)
        got = combine(r, phi, cv.chi, cv.dlnchi_dphi, 1.0, dim)
        want = first_sonine(1.0, phi, dim)
        for q in DENSE_QUANTITIES:
            assert float(got[q]) == pytest.approx(float(want[q]), rel=1e-10, abs=1e-12), (phi, q)


# --- check 3: convergence toward the radial response ------------------------------------------

def differences(alpha, dim, level, orders):
    from granular_transport.enskog.radial_response import response_radial

    ref, err = response_radial(alpha, dim, level=level)
    out = {}
    for N, K in orders:
        r = sr.response_sonine(alpha, dim, order=N, hcs_order=K)
        out[(N, K)] = {k: float(r[k]) - ref[k] for k in RESPONSE_NAMES}
    return ref, err, out


def test_converges_toward_radial_response_3d_alpha_09():
    # the dense entries follow the dilute Sonine error (within 10 times the largest dilute error at
    # the default N = 8, K = 6); at (N, K) = (12, 10) they meet the radial level-2 value.  The full
    # table: test_convergence_table_toward_radial_response (--runslow -s)
    ref, err, diff = differences(0.9, 3, 2, [(12, 10), (4, 6), (8, 6)])
    worst = {o: max(abs(v) for k, v in d.items()) for o, d in diff.items()}
    assert worst[(4, 6)] > worst[(8, 6)] > worst[(12, 10)]
    dilute = max(abs(diff[(8, 6)][k]) for k in DILUTE)
    for k in RESPONSE_NAMES:
        assert abs(diff[(8, 6)][k]) <= 10 * dilute + 3 * err[k], k
        assert abs(diff[(12, 10)][k]) <= 1e-6 * max(1.0, abs(ref[k])) + 3 * err[k], k
    assert abs(diff[(8, 6)]["z11"]) < 1e-6 and abs(diff[(8, 6)]["lc"]) < 1e-6 * ref["lc"]


# --- normalisation, solubility and consistency ------------------------------------------------

@pytest.mark.parametrize("dim", DIMS)
def test_grid_quadrature_reproduces_the_galerkin_dilute_sources(dim):
    # the transfer sources use the Galerkin normalisation int c S_p . source: the same quadrature
    # and test factors reproduce the dilute source vectors of ce.galerkin (exact Sonine moments)
    al = np.array([0.5, 0.9])
    N = 6
    a_full, zeta = state(al, dim, 6)
    sy = sonine_systems(al, dim, N, 6, "maxwellian", state=(a_full, zeta))
    _, x, f, _ = sr.hcs_on_grid(a_full, dim, sr.GRID)
    nv, nt = sr.nu_of("vector", dim), sr.nu_of("tensor", dim)
    S, XS = sonine_values(N, nv, x)[1:], sr.drift_values(N, nv, x)[1:]
    SA = (0.5 * dim * S + XS - x * S - x * XS) @ f.T
    SB = (0.5 * dim * S + XS - x * S) @ f.T
    St, XSt = sonine_values(N - 1, nt, x), sr.drift_values(N - 1, nt, x)
    SC = -(dim - 1) / dim * (((dim + 2) * St + 2.0 * XSt) @ (f * x).T)
    assert np.allclose(SA.T, sy["vector"]["bA"], rtol=0, atol=1e-12)
    assert np.allclose(SB.T, sy["vector"]["bB"], rtol=0, atol=1e-12)
    assert np.allclose(SC.T, sy["tensor"]["bC"], rtol=0, atol=1e-12)


@pytest.mark.parametrize("dim", DIMS)
def test_transfer_sources_carry_no_momentum(dim):
    # solubility (docs/theory.md, Enskog §4.4): the momentum moment (test c, p = 0) of each total source,
    # transfer plus pressure term, vanishes for the Sonine HCS; the transfer part alone does not
    al = np.array([0.5, 0.9])
    a_full, _ = state(al, dim, 6)
    src = sr.transfer_sources(al, dim, 4, a_full)
    assert np.all(np.abs(src["SA"][:, 0]) < 1e-12) and np.all(np.abs(src["SB"][:, 0]) < 1e-12)
    pressure_B = 2.0 ** (dim - 1) * (1 + al) * dim / 2  # 2^(d-1)(1+alpha) int phi d/2
    assert np.allclose(src["SB"][:, 0] - pressure_B, -pressure_B, rtol=1e-12)
    assert np.all(np.abs(src["SE"][:, 0]) < 1e-14)  # mass: Delta S_0 = 0


@pytest.mark.parametrize("dim", DIMS)
@pytest.mark.parametrize("weight", ["maxwellian", "hcs"])
def test_dilute_entries_are_the_dilute_sonine_method(dim, weight):
    al = np.array([0.5, 0.9])
    r = sr.response_sonine(al, dim, order=4, hcs_order=6, weight=weight)
    t = transport(al, dim=dim, method="sonine", order=4, hcs_order=6, weight=weight, warn=False)
    for k, v in (("kappa0", t.kappa), ("mu0", t.mu), ("eta0", t.eta), ("zeta", t.zeta), ("a2", t.a2)):
        assert np.allclose(r[k], np.asarray(v), rtol=1e-12, atol=1e-14), k


@pytest.mark.parametrize("dim", DIMS)
@pytest.mark.parametrize("weight", ["maxwellian", "hcs"])
def test_scalar_sector_is_energy_consistent(dim, weight):
    # the unused p = 1 (energy) projection of the E equation holds for the solution: it is the
    # energy balance that defines zeta_U; and E gives no collisional pressure (no bulk viscosity
    # beyond the HCS term lc) because it carries no mass and no energy
    al = np.array([0.5, 0.9])
    N, K = 4, 6
    a_full, zeta = state(al, dim, K)
    src = sr.transfer_sources(al, dim, N, a_full)
    z10 = sr.response_from_state(al, dim, N, a_full, zeta, weight)["z10"]
    out = sr.scalar_sector(al, dim, N, a_full, zeta, weight, src["SE"], z10)
    assert np.all(np.abs(out["energy_residual"]) < 1e-12)
    rmax = N + 1 + (K if weight == "hcs" else 0)
    E = sr.scalar_trials(a_full, N, weight, rmax, dim)
    c, W = radial_rule(*sr.GRID, dim)
    e_grid = np.einsum("nq,nqr,rb->nb", out["e"], E, sonine_values(rmax, sr.nu_of("scalar", dim), c * c))
    e_grid *= W * np.pi ** (-dim / 2) * np.exp(-c * c)
    f = sr.hcs_on_grid(a_full, dim)[2]
    pressure = np.einsum("na,ab,nb->n", f, pair_weights(tuple(c), dim)["p"], e_grid)
    assert np.all(np.abs(pressure) < 1e-12)
    assert np.all(np.abs(e_grid @ np.ones_like(c)) < 1e-12) and np.all(np.abs(e_grid @ (c * c)) < 1e-12)


@pytest.mark.parametrize("dim", DIMS)
def test_hcs_integrals_exact_against_first_sonine(dim):
    # I_T, J2, J3 by Gauss rules against the exact (sympy) first-Sonine integrals, value and a2 slope
    T = {k: v for k, v in transfer_integrals(dim).items() if k in ("I_T", "J2", "J3")}
    a2 = sympy.Symbol("a2")
    eps = 1e-3
    h = sr.hcs_integrals(np.array([[1.0, 0.0, eps], [1.0, 0.0, -eps], [1.0, 0.0, 0.0]]), dim)
    for k, e in T.items():
        assert h[k][2] == pytest.approx(float(e.subs(a2, 0)), abs=1e-12)
        assert (h[k][0] - h[k][1]) / (2 * eps) == pytest.approx(float(e.coeff(a2, 1)), abs=1e-9)


# --- check 1 (continued): away from alpha = 1 the difference is O(a2^2) ----------------------

@pytest.mark.parametrize("dim", DIMS)
def test_first_order_differs_from_closed_form_only_at_order_a2_squared(dim):
    # the closed forms linearise the transfer integrals in a2; the Galerkin does not.  With the same
    # a2, zeta* and dilute frequencies the two differ only in kc, lc (the HCS integrals I_T, J2 have
    # a2^2 terms), by exactly c a2^2: halving a2 divides the difference by 4.
    exprs = response_closed_form(dim)
    closed = {k: sympy.lambdify(sympy.symbols("alpha a2 nu_eta_dil nu_kappa_dil zeta_dil"), e, "numpy")
              for k, e in exprs.items()}
    for alpha in (0.5, 0.9):
        al = np.array([alpha])
        a_full, zeta = state(alpha, dim, 2)
        scaled = {}
        for t in (1.0, 0.5):
            af = a_full.copy()
            af[:, 2] *= t
            r = sr.response_from_state(al, dim, 1, af, zeta)
            a2, z = af[0, 2], zeta[0]
            nu_kappa = (dim - 1) / dim * (1 + 2 * a2) / r["kappa0"][0] + 2 * z
            nu_eta = 1 / r["eta0"][0] + z / 2
            diff = {k: r[k][0] - float(f(alpha, a2, nu_eta, nu_kappa, z)) for k, f in closed.items()}
            for k, v in diff.items():
                if k not in ("kc", "lc"):
                    assert abs(v) < 1e-10, (alpha, t, k, v)
            scaled[t] = {k: diff[k] / a2**2 for k in ("kc", "lc")}
            assert all(abs(diff[k]) > 1e-6 for k in ("kc", "lc"))  # a visible a2^2 term
        for k in ("kc", "lc"):
            assert scaled[0.5][k] == pytest.approx(scaled[1.0][k], rel=1e-6), (alpha, k)


# --- check 3, the full table (slow) -----------------------------------------------------------

@pytest.mark.slow
@pytest.mark.parametrize("dim", DIMS)
@pytest.mark.parametrize("alpha", [0.8, 0.9, 1.0])
def test_convergence_table_toward_radial_response(dim, alpha):
    orders = [(1, 6), (2, 6), (4, 6), (8, 6), (12, 6), (8, 10), (12, 10)]
    ref, err, diff = differences(alpha, dim, 3, orders)
    keys = ("kappa0", "kappa1", "mu0", "mu_c", "tBc", "eta0", "eta1", "kc", "lc", "z11")
    print(f"\nd={dim} alpha={alpha}: sonine - radial (level 3); radial error " +
          " ".join(f"{k}={err[k]:.1e}" for k in keys))
    for o in orders:
        print(f"N={o[0]:2d} K={o[1]:2d} " + " ".join(f"{k}={diff[o][k]:+.1e}" for k in keys))
    dilute = max(abs(diff[(8, 6)][k]) for k in DILUTE)
    for k in RESPONSE_NAMES:
        assert abs(diff[(8, 6)][k]) <= 10 * dilute + 3 * err[k] + 2e-6, k
        assert abs(diff[(12, 10)][k]) <= 3e-6 * max(1.0, abs(ref[k])) + 3 * err[k], k
    for o in ((8, 6), (12, 10)):
        assert abs(diff[o]["z11"]) < 1e-6 and abs(diff[o]["lc"]) < 1e-6 * ref["lc"], o
