r"""The dense response (:mod:`granular_transport.enskog.response`) from the Sonine Galerkin solver at any order.

The dense version of ``transport(alpha, dim, method="sonine", order=N, hcs_order=K, weight=w)``.  At
fixed alpha the kinetic Enskog equations are the dilute ones (operator and cooling rate times chi),
with sources that are the dilute ones plus terms linear in :math:`x = \phi\chi` (docs/theory.md, Enskog §4).
Here they are projected on the Sonine test functions of the dilute Galerkin code and solved with its
matrices (:func:`granular_transport.ce.sonine.sonine_systems`: trial functions :math:`w\,c\,S_q^{(d/2)}`,
q = 1..N, and :math:`w\,D\,S_q^{(d/2+1)}`, q = 0..N-1, tests the same polynomials without w,
:math:`w = \phi_M` or the HCS :math:`\phi` of Sonine order K), per unit :math:`\phi\chi`:

* A: :math:`S_{A,p} = \frac{n\sigma^d}{\phi}\int\!\!\int\Theta(\hat\sigma\cdot g)(\hat\sigma\cdot g)\,\phi(c_1)X_A(c_2)\,\hat\sigma\cdot\Delta(cS_p)
  + 2^{d-2}(1+\alpha)\int\phi\,(\tfrac d2S_p + xS_p')`, :math:`X_A = -\tfrac12\partial_c\cdot(c\phi)`;
* B: the same with :math:`X_A\to\phi` and :math:`2^{d-2}\to2^{d-1}`; it enters times :math:`1 + \tfrac12\phi D`,
  and the couplings :math:`\zeta^*\,\mathrm{Gram}\,x_{A0}` (times :math:`\phi D`) and
  :math:`\zeta^*\,\mathrm{Gram}\,x_{A1}` (times :math:`x(1 + \phi D)`);
* C: :math:`S_{C,p} = \frac{n\sigma^d}{\phi}\int\!\!\int\Theta(\hat\sigma\cdot g)(\hat\sigma\cdot g)\phi(c_1)(-\partial_{c_i}\phi(c_2))\hat\sigma_j\Delta(D_{ij}S_p)`.

These are the definitions of :mod:`granular_transport.enskog.radial_response` with the test factors
:math:`s_p \to S_p` and in the normalisation of the Galerkin sources (:math:`\int c\,S_p\cdot\mathcal A^*`;
``tests/test_enskog_sonine.py`` reproduces the dilute Galerkin source vectors from the same
quadrature).  The pair integrals are sums over a radial speed grid
(:func:`granular_transport.collision.radial_quadrature.radial_rule`, :data:`GRID`) with the kernels of
:func:`granular_transport.collision.radial_transfer.transfer_kernels_tests` evaluated with the Sonine
polynomials themselves, and :math:`\phi = \phi_M[1 + \sum_{k=2}^K a_kS_k^{(d/2-1)}]` (the Sonine HCS,
nonlinear, as ``transport`` uses it) on that grid.

The collisional fluxes are the pair functionals of the radial response with particle 1 the HCS and
particle 2 the trial function on the grid,
:math:`t_q[A] = -\frac{4(d-1)}{d^2(d+2)}(1+\alpha)\frac{n\sigma^d}{\phi}\int\!\!\int\Theta(\hat\sigma\cdot g)^2(\hat\sigma\cdot G)\phi(c_1)\hat\sigma\cdot A(c_2)`,
:math:`t_p[C] = -\frac{1+\alpha}{(d+2)(d-1)}\frac{n\sigma^d}{\phi}\int\!\!\int\Theta(\hat\sigma\cdot g)^2\phi(c_1)\hat\sigma\cdot C(c_2)\cdot\hat\sigma`;
``kc``, ``lc``, ``z10`` are the HCS-only integrals :math:`I_T, J_2, J_3` of docs/theory.md, Enskog §5 with the
Sonine HCS.

**Scalar (div U) sector** (``z11``, the kinetic part of :math:`\zeta_U`; docs/theory.md, Enskog §7 with N
trial functions instead of one).  :math:`E = \sum_{k=2}^{N+1}e_k\,w\,\tilde S_k` with
:math:`\tilde S_k = S_k^{(d/2-1)}` (Maxwellian weight; zero mass and energy by orthogonality) or
:math:`\tilde S_k = S_k - \lambda_{k0} - \lambda_{k1}S_1` with :math:`\int\phi\tilde S_k = \int x\phi\tilde S_k = 0`
(HCS weight), projected on :math:`S_p`, p = 2..N+1:

.. math::
    \langle S_p|L^*E\rangle + \tfrac{\zeta^*}{2}\langle S_p|\partial_c\cdot(cE) + E\rangle
    = \Big[\tfrac{2^{d-1}(1+\alpha)}{d} + z_{10} + z_{11}\Big]\int\phi\,xS_p'
    + \frac{n\sigma^d}{d\,\phi}\int\!\!\int\Theta(\hat\sigma\cdot g)(\hat\sigma\cdot g)\phi(c_1)(-\hat\sigma\cdot\partial_c\phi(c_2))\Delta S_p,

:math:`L^*E = -\frac{d+2}{4}(R[\cdot;E,\phi] + R[\cdot;\phi,E])` from the scalar collision tables
(:func:`granular_transport.collision.moments.collision_moments`), and the self-consistent
:math:`z_{11} = \frac{d+2}{2d}(R[S_1;E,\phi] + R[S_1;\phi,E]) = -\frac2d\langle S_1|L^*E\rangle` (the
linearised cooling rate of E) kept as an unknown, exactly as in
:func:`granular_transport.enskog.first_sonine.enskog_closed_form`.  The tests p = 0, 1 are not
used: p = 0 is an identity, and p = 1 (energy) holds for the solution up to quadrature error (it is
the energy balance that defines :math:`\zeta_U`; :func:`scalar_sector` returns its residual).  E
carries no kinetic or collisional pressure (zero energy, and :math:`\int\phi(c_1)(\hat\sigma\cdot g)^2`
is of degree 1 in :math:`x_2`), so the bulk viscosity stays the HCS term ``lc``.

Cost: the transfer kernels, :math:`N_c^2` speed pairs per alpha (about 0.6 s per alpha at
:math:`N_c = 64` on 2 idle cores, cached per alpha; a lower order reuses them); the collision tables
are cached per (N, K); everything else is small.
"""
from functools import lru_cache

import numpy as np

from granular_transport.basis.sonine import laguerre_index, norm, poly_mul, sonine, sonine_values, to_sonine_basis
from granular_transport.collision.radial_quadrature import Store, radial_rule
from granular_transport.collision.radial_transfer import pair_weights, transfer_kernels_tests
from granular_transport.cooling_state.sonine import hcs_one_particle, sonine_distribution, solve
from granular_transport.enskog.response import RESPONSE_NAMES
from granular_transport.validate import check_dim

#: Default speed grid (number of Gauss-Legendre nodes, c_max) of the pair integrals.
GRID = (64, 9.0)

#: Transfer kernels by (alpha, dim, N_c, c_max) -> (order, kernels): a higher order is sliced.
KERNELS = Store(32)

WEIGHTS = ("maxwellian", "hcs")


@lru_cache(maxsize=None)
def constants(dim):
    r""":math:`n\sigma^d/\phi` and :math:`\kappa_d = n\sigma^{d-1}v_0/\nu_0` (docs/theory.md, Enskog §1) as floats."""
    from granular_transport.enskog.first_sonine import packing_constants

    return tuple(float(v) for v in packing_constants(dim))


def nu_of(family, dim):
    """Laguerre index of a Sonine family as a float."""
    return float(laguerre_index(family, dim))


def drift_values(pmax, nu, x):
    r""":math:`x\,S_p^{(\nu)\prime}(x)`, p = 0..pmax, shape (pmax + 1, len(x)), from :math:`S_p' = -S_{p-1}^{(\nu+1)}`."""
    out = np.zeros((pmax + 1, len(x)))
    if pmax >= 1:
        out[1:] = -x * sonine_values(pmax - 1, nu + 1.0, x)
    return out


def hcs_on_grid(a_full, dim, grid=GRID):
    r"""The Sonine HCS on the speed nodes.

    Parameters
    ----------
    a_full : numpy.ndarray
        (n, K + 1) HCS coefficients (a_0 = 1, a_1 = 0).
    dim : {2, 3}
    grid : tuple
        (number of nodes, c_max).

    Returns
    -------
    c, x : numpy.ndarray
        Speeds and x = c^2 (N_c,).
    f, dphi : numpy.ndarray
        (n, N_c): :math:`W_a\phi(c_a)` and :math:`W_a\,d\phi/dx` (radial weights W of ``radial_rule``),
        :math:`d\phi/dx = \phi_M\sum_k a_k(S_k' - S_k)`.
    """
    c, W = radial_rule(int(grid[0]), float(grid[1]), dim)
    x = c * c
    K = a_full.shape[-1] - 1
    nu = nu_of("scalar", dim)
    phi = sonine_distribution(a_full, dim, c)
    slope = a_full[:, 1:] @ (-sonine_values(K - 1, nu + 1.0, x))  # sum_k a_k S_k'(x)
    dphi = np.pi ** (-dim / 2.0) * np.exp(-x) * slope - phi
    return c, x, W * phi, W * dphi


@lru_cache(maxsize=None)
def gauss_rules(n, dim):
    r"""Gauss rules of :func:`hcs_integrals`: (G, w) for :math:`e^{-2G^2}`, (v, w) for :math:`v^{-1/2}e^{-v}` and
    :math:`e^{-v}` on :math:`[0, \infty)`, (u, w) for the Gamma((d-1)/2) density of :math:`|c_\perp|^2`."""
    from math import gamma

    from scipy.special import roots_genlaguerre

    xh, wh = np.polynomial.hermite.hermgauss(n)
    ve, we = roots_genlaguerre(n, -0.5)
    vo, wo = np.polynomial.laguerre.laggauss(n)
    u, wu = roots_genlaguerre(n, 0.5 * (dim - 3))
    return (xh / np.sqrt(2.0), wh / np.sqrt(2.0)), (ve, we), (vo, wo), (u, wu / gamma(0.5 * (dim - 1)))


def hcs_integrals(a_full, dim):
    r"""The HCS-only pair integrals :math:`I_T, J_2, J_3` of docs/theory.md, Enskog §5 for the Sonine HCS, exactly.

    With :math:`\hat\sigma = e_z`, :math:`z_{1,2} = G \pm g/2`, :math:`h = \phi/\phi_M = \sum_k a_kS_k`,
    :math:`X = -\tfrac12[dh + 2x(h' - h)]` (:math:`X_A/\phi_M`) and :math:`\partial_z\phi/\phi_M = 2z(h' - h)`,

    .. math::
        I = \frac{|S^{d-1}|}{\pi}\int dG\int_0^\infty dg\,e^{-2G^2 - g^2/2}\,
        \mathbb E_{u_1,u_2}[Q],\qquad Q_T = g^2G(h_1X_2 - X_1h_2),\quad Q_{J_2} = g^2h_1\partial_z\phi_2/\phi_M,\quad
        Q_{J_3} = g^3h_1\partial_z\phi_2/\phi_M,

    :math:`x_i = u_i + z_i^2`, :math:`u_i = |c_{i\perp}|^2\sim\Gamma(\tfrac{d-1}2)`.  Every factor is a
    polynomial, so Gauss rules are exact: Hermite in G, and in g the even and odd parts of the
    integrand, :math:`\int_0^\infty e^{-g^2/2}P_e\,dg = \int_0^\infty e^{-v}v^{-1/2}P_e(\sqrt{2v})\,dv/\sqrt2` and
    :math:`\int_0^\infty e^{-g^2/2}P_o\,dg = \int_0^\infty e^{-v}P_o(\sqrt{2v})/\sqrt{2v}\,dv`.  (The speed-grid
    pair weights converge only algebraically for these odd-degree integrands: at 64 nodes errors of
    3e-8 (d = 3) up to 1e-5 (d = 2, alpha = 0.3).)

    Returns
    -------
    dict of numpy.ndarray
        ``"I_T"``, ``"J2"``, ``"J3"``, each (n,) for ``a_full`` (n, K + 1).
    """
    from granular_transport.collision.radial_transfer import sphere_area

    K = a_full.shape[-1] - 1
    nu = nu_of("scalar", dim)
    (G, wG), (ve, we), (vo, wo), (u, wu) = gauss_rules(2 * K + 6, dim)

    def marginals(z):
        """E_u of h, X and h' - h at speed components z (any shape): each (n,) + z.shape."""
        x = u + (z * z)[..., None]
        S = sonine_values(K, nu, x)  # (k,) + z.shape + (u,)
        dS = -sonine_values(K - 1, nu + 1.0, x)
        h = np.einsum("nk,k...u,u->n...", a_full, S, wu)
        dh = np.einsum("nk,k...u,u->n...", a_full[:, 1:], dS, wu)
        xh = np.einsum("nk,k...u,u->n...", a_full, S * x, wu)
        xdh = np.einsum("nk,k...u,u->n...", a_full[:, 1:], dS * x, wu)
        return h, -0.5 * (dim * h + 2.0 * (xdh - xh)), dh - h

    def integrals(g):
        """The three integrands at (G, +-g) summed over G: dict of (n, 2, len(g)) (axis 1: +g, -g)."""
        gs = np.stack([g, -g])[None, :, :]  # (1, 2, m)
        z1 = G[:, None, None] + 0.5 * gs
        z2 = G[:, None, None] - 0.5 * gs
        h1, X1, _ = marginals(z1)
        h2, X2, e2 = marginals(z2)
        d2 = 2.0 * z2 * e2
        Gg = G[:, None, None]
        q = {"I_T": gs * gs * Gg * (h1 * X2 - X1 * h2), "J2": gs * gs * h1 * d2, "J3": gs ** 3 * h1 * d2}
        return {k: np.einsum("ng...,g->n...", v, wG) for k, v in q.items()}

    ge, go = np.sqrt(2.0 * ve), np.sqrt(2.0 * vo)
    even, odd = integrals(ge), integrals(go)
    pref = sphere_area(dim) / np.pi
    return {k: pref * ((even[k][:, 0] + even[k][:, 1]) @ we / (2.0 * np.sqrt(2.0))
                       + ((odd[k][:, 0] - odd[k][:, 1]) / (2.0 * go)) @ wo) for k in even}


def sonine_tests(family, dim, pmax):
    """Callable x -> S_p(x) of ``family``, p = 0..pmax (test factors for ``transfer_kernels_tests``)."""
    nu = nu_of(family, dim)
    return lambda x: sonine_values(pmax, nu, x)


def kernels(alpha, dim, order, grid=GRID):
    """Transfer kernels (dict vector / tensor / scalar) with the Sonine tests p = 0..N, 0..N-1, 0..N+1."""
    key = (float(alpha), int(dim), int(grid[0]), float(grid[1]))
    known = KERNELS.get(key)
    if known is None or known[0] < order:
        c = radial_rule(int(grid[0]), float(grid[1]), dim)[0]
        tests = {"vector": sonine_tests("vector", dim, order), "tensor": sonine_tests("tensor", dim, order - 1),
                 "scalar": sonine_tests("scalar", dim, order + 1)}
        known = (order, transfer_kernels_tests(c, float(alpha), dim, tests))
        KERNELS.put(key, known)
    K = known[1]
    return {"vector": K["vector"][:order + 1], "tensor": K["tensor"][:order], "scalar": K["scalar"][:order + 2]}


def transfer_sources(alpha, dim, order, a_full, grid=GRID):
    r"""Transfer sources per unit :math:`\phi\chi` projected on the Sonine test functions (module docstring).

    Parameters
    ----------
    alpha : numpy.ndarray
        (n,) restitution coefficients.
    dim : {2, 3}
    order : int
        N.
    a_full : numpy.ndarray
        (n, K + 1) HCS coefficients.
    grid : tuple
        Speed grid (nodes, c_max).

    Returns
    -------
    dict of numpy.ndarray
        ``SA``, ``SB`` (n, N + 1): tests :math:`c\,S_p^{(d/2)}`, p = 0..N, pressure terms included
        (p = 0 is the momentum moment, zero by solubility); ``SC`` (n, N): tests
        :math:`D\,S_p^{(d/2+1)}`, p = 0..N-1; ``SE`` (n, N + 2): the scalar transfer term, tests
        :math:`S_p^{(d/2-1)}`, p = 0..N+1.
    """
    d = dim
    nsd = constants(d)[0]
    _, x, f, dphi = hcs_on_grid(a_full, d, grid)
    nu = nu_of("vector", d)
    pres_test = 0.5 * d * sonine_values(order, nu, x) + drift_values(order, nu, x)  # d/2 S_p + x S_p'
    out = {k: [] for k in ("SA", "SB", "SC", "SE")}
    for i, a in enumerate(alpha):
        K = kernels(a, d, order, grid)
        fi, gi = f[i], -2.0 * dphi[i]  # -d_c phi = c (-2 phi')
        XA = -0.5 * (d * fi + 2.0 * x * dphi[i])
        pres = pres_test @ fi
        ap = 1.0 + a
        out["SA"].append(nsd * np.einsum("a,pab,b->p", fi, K["vector"], XA) + 2.0 ** (d - 2) * ap * pres)
        out["SB"].append(nsd * np.einsum("a,pab,b->p", fi, K["vector"], fi) + 2.0 ** (d - 1) * ap * pres)
        out["SC"].append(nsd * np.einsum("a,pab,b->p", fi, K["tensor"], gi))
        out["SE"].append(nsd / d * np.einsum("a,pab,b->p", fi, K["scalar"], gi))
    return {k: np.array(v) for k, v in out.items()}


@lru_cache(maxsize=None)
def scalar_products(kmax, qmax, rmax, dim):
    """C[k, q, r]: S_k S_q = sum_r C[k, q, r] S_r in the scalar family (floats, exact re-expansion)."""
    nu = laguerre_index("scalar", dim)
    out = np.zeros((kmax + 1, qmax + 1, rmax + 1))
    for k in range(kmax + 1):
        for q in range(qmax + 1):
            coef = to_sonine_basis(poly_mul(sonine(k, "scalar", dim), sonine(q, "scalar", dim)), nu)
            out[k, q, :len(coef)] = [float(v) for v in coef[:rmax + 1]]
    return out


@lru_cache(maxsize=None)
def scalar_tables(pmax, rmax, kmax, dim):
    """Slot-summed scalar collision tables R[S_p; phi_M S_r, phi_M S_k] + R[S_p; phi_M S_k, phi_M S_r] (AlphaPoly)."""
    from granular_transport.basis.alphapoly import AlphaPoly
    from granular_transport.collision.moments import collision_moments

    return AlphaPoly(collision_moments("scalar", 1, pmax, rmax, kmax, dim).coefficients
                     + collision_moments("scalar", 2, pmax, rmax, kmax, dim).coefficients)


def scalar_trials(a_full, order, weight, rmax, dim):
    r"""E[..., q, r]: the scalar trial functions :math:`w\tilde S_q`, q = 2..N+1, in the basis :math:`\phi_M S_r`, r = 0..rmax."""
    n = a_full.shape[0]
    rows = np.arange(2, order + 2)
    if weight == "maxwellian":
        E = np.zeros((n, order, rmax + 1))
        E[:, np.arange(order), rows] = 1.0
        return E
    K = a_full.shape[-1] - 1
    E0 = np.einsum("nk,kqr->nqr", a_full, scalar_products(K, order + 1, rmax, dim))  # phi S_q
    # subtract lam_0 phi S_0 + lam_1 phi S_1 so that the r = 0, 1 components (mass, energy) vanish
    lam = np.linalg.solve(np.swapaxes(E0[:, :2, :2], 1, 2)[:, None], E0[:, rows, :2][..., None])[..., 0]
    return E0[:, rows] - np.einsum("nqj,njr->nqr", lam, E0[:, :2])


def scalar_sector(alpha, dim, order, a_full, zeta, weight, SE, z10):
    r"""The scalar (div U) sector per unit :math:`\phi\chi` (module docstring): z11 with N trial functions.

    Parameters
    ----------
    alpha : numpy.ndarray
        (n,).
    dim, order, weight
        As in :func:`response_sonine`.
    a_full, zeta : numpy.ndarray
        HCS coefficients (n, K + 1) and zeta* (n,).
    SE : numpy.ndarray
        (n, N + 2) scalar transfer source of :func:`transfer_sources`.
    z10 : numpy.ndarray
        (n,) transfer part of zeta_U per unit phi chi.

    Returns
    -------
    dict
        ``e`` (n, N) trial coefficients, ``z11`` (n,), ``energy_residual`` (n,): the p = 1 (energy)
        projection of the E equation, LHS - RHS (zero for an energy-consistent solution).
    """
    d = dim
    K = a_full.shape[-1] - 1
    rmax = order + 1 + (K if weight == "hcs" else 0)
    R = scalar_tables(order + 1, rmax, K, d)(alpha)  # (n, p, r, k)
    Ls = -(d + 2) / 4.0 * np.einsum("nprk,nk->npr", R, a_full)
    Mx = hcs_one_particle(max(rmax, K), d)[0][:order + 2]  # <x S_p' S_r>_M, (p, r)
    Ns = np.array([float(norm("scalar", p, d)) for p in range(order + 2)])
    Z = -Mx[:, :rmax + 1].copy()
    Z[:, :order + 2] += 0.5 * np.diag(Ns)  # 1/2 <S_p | d_c.(c phi_M S_r) + phi_M S_r>
    E = scalar_trials(a_full, order, weight, rmax, d)
    Et = np.swapaxes(E, 1, 2)
    Lop = (Ls + zeta[:, None, None] * Z) @ Et  # (n, p = 0..N+1, q)
    feed = -2.0 / d * Lop[:, 1]  # z11 = feed . e  (the zeta term of row 1 vanishes on zero-energy E)
    src = a_full @ Mx[:, :K + 1].T  # int phi x S_p'
    c0 = 2.0 ** (d - 1) * (1.0 + alpha) / d + z10
    p = slice(2, order + 2)
    M = Lop[:, p] - src[:, p, None] * feed[:, None, :]
    rhs = c0[:, None] * src[:, p] + SE[:, p]
    e = np.linalg.solve(M, rhs[..., None])[..., 0]
    z11 = np.einsum("nq,nq->n", feed, e)
    residual = np.einsum("nq,nq->n", Lop[:, 1], e) - (c0 + z11) * src[:, 1] - SE[:, 1]
    return {"e": e, "z11": z11, "energy_residual": residual}


def trial_on_grid(coef, E, family, dim, grid=GRID):
    r"""Radial factor :math:`W_b\,\phi_M(c_b)\sum_r(xE)_rS_r(x_b)` of a Galerkin solution on the speed nodes, (n, N_c)."""
    c, W = radial_rule(int(grid[0]), float(grid[1]), dim)
    x = c * c
    S = sonine_values(E.shape[-1] - 1, nu_of(family, dim), x)  # (r, b)
    return np.einsum("nq,nqr,rb->nb", coef, E, S) * (W * np.pi ** (-dim / 2.0) * np.exp(-x))


def solve_batch(M, b):
    """np.linalg.solve over the leading (alpha) axis of M (n, m, m) and b (n, m)."""
    return np.linalg.solve(M, b[..., None])[..., 0]


def response_from_state(alpha, dim, order, a_full, zeta, weight="maxwellian", grid=GRID):
    r"""The dense Sonine response for a given HCS state (a_full, zeta); see :func:`response_sonine`.

    Parameters
    ----------
    alpha : numpy.ndarray
        (n,) restitution coefficients.
    dim, order, weight, grid
        As in :func:`response_sonine`.
    a_full : numpy.ndarray
        (n, K + 1) HCS Sonine coefficients (a_0 = 1, a_1 = 0) used everywhere (Galerkin matrices and
        trial weight, sources, transfer integrals).
    zeta : numpy.ndarray
        (n,) zeta* in the equations.

    Returns
    -------
    dict
        :data:`RESPONSE_NAMES` -> (n,) arrays.
    """
    from granular_transport.ce.sonine import sonine_systems

    d = dim
    nsd, kd = constants(d)
    K = a_full.shape[-1] - 1
    sy = sonine_systems(alpha, d, order, K, weight, state=(a_full, zeta))
    V, T = sy["vector"], sy["tensor"]
    src = transfer_sources(alpha, d, order, a_full, grid)
    SA, SB = src["SA"][:, 1:], src["SB"][:, 1:]
    z = zeta[:, None]

    def coupling(u):
        return z * np.einsum("npq,nq->np", V["Gram"], u)

    tA0 = solve_batch(V["MA"], V["bA"])
    tA1 = solve_batch(V["MA"], SA)
    tBa = solve_batch(V["MB"], coupling(tA0))
    tB0 = solve_batch(V["MB"], V["bB"] + coupling(tA0))
    tBb = solve_batch(V["MB"], coupling(tA1))
    tBc = solve_batch(V["MB"], SB)
    tC0 = solve_batch(T["MC"], T["bC"])
    tC1 = solve_batch(T["MC"], src["SC"])

    def vflux(u):
        return V["pref"] * np.einsum("nq,nq->n", u, V["flux"])

    def tflux(u):
        return T["pref"] * np.einsum("nq,nq->n", u, T["flux"])

    f = hcs_on_grid(a_full, d, grid)[2]
    Wt = pair_weights(tuple(radial_rule(int(grid[0]), float(grid[1]), d)[0]), d)
    ap = 1.0 + alpha
    wq = f @ Wt["q"]
    wp = f @ Wt["P"]

    def tq(u):
        return -4.0 * (d - 1) / (d * d * (d + 2)) * ap * nsd * np.einsum(
            "nb,nb->n", wq, trial_on_grid(u, V["E"], "vector", d, grid))

    def tp(u):
        return -ap * nsd / ((d + 2) * (d - 1)) * np.einsum("nb,nb->n", wp, trial_on_grid(u, T["E"], "tensor", d, grid))

    hi = hcs_integrals(a_full, d)
    z10 = -(1.0 - alpha * alpha) * nsd * hi["J3"] / (2.0 * d * d)
    scalar = scalar_sector(alpha, d, order, a_full, zeta, weight, src["SE"], z10)
    out = {
        "zeta": zeta, "a2": a_full[:, 2],
        "kappa0": vflux(tA0), "kappa1": vflux(tA1), "tq0": tq(tA0), "tq1": tq(tA1),
        "mu0": vflux(tB0), "mu_a": vflux(tBa), "mu_b": vflux(tBb), "mu_c": vflux(tBc),
        "tB0": tq(tB0), "tBa": tq(tBa), "tBb": tq(tBb), "tBc": tq(tBc),
        "eta0": tflux(tC0), "eta1": tflux(tC1), "tp0": tp(tC0), "tp1": tp(tC1),
        "kc": -ap * (d - 1) * nsd * nsd * hi["I_T"] / (d * d * (d + 2) * kd),
        "lc": ap * nsd * nsd * hi["J2"] / (2.0 * d * d * kd),
        "z10": z10, "z11": scalar["z11"],
    }
    return {k: np.asarray(out[k], dtype=float) for k in RESPONSE_NAMES}


def response_sonine(alpha, dim=3, order=8, hcs_order=6, weight="maxwellian", grid=GRID):
    r"""The dense (Enskog) response of the Sonine Galerkin method at any order (module docstring).

    Parameters
    ----------
    alpha : float or array_like
        Restitution coefficient(s) in [0, 1] (scalar or 1-D).
    dim : {2, 3}
        Dimension.
    order : int
        Number N of Sonine polynomials per family (as ``transport(..., method="sonine", order=N)``).
    hcs_order : int
        Sonine order K of the (nonlinear) HCS.
    weight : {"maxwellian", "hcs"}
        Weight of the trial functions.
    grid : tuple
        (nodes, c_max) of the speed grid of the pair integrals (default :data:`GRID`).

    Returns
    -------
    dict
        :data:`granular_transport.enskog.response.RESPONSE_NAMES` -> numpy arrays of the shape of
        ``alpha`` (per unit phi chi, phi^2 chi as in :func:`granular_transport.enskog.response.combine`).
        The dilute entries (``kappa0``, ``mu0``, ``eta0``, ``zeta``, ``a2``) are those of
        ``transport(alpha, dim, method="sonine", order=N, hcs_order=K, weight=weight)``.

    Notes
    -----
    No solver checks are made here (HCS Newton status, positivity, condition numbers, measured
    errors): they are those of the dilute method at the same (N, K, weight), and where the dilute
    Sonine solution is poor (e.g. N >= 8 with K = 6 at strong dissipation) the dense entries are
    as poor.

    Examples
    --------
    >>> r = response_sonine(1.0, dim=3, order=2, hcs_order=2)
    >>> round(float(r["kappa1"] / r["kappa0"]), 10), round(float(r["eta1"] / r["eta0"]), 10)
    (2.4, 1.6)
    """
    dim = check_dim(dim)
    if weight not in WEIGHTS:
        raise ValueError(f"weight must be one of {WEIGHTS}, got {weight!r}")
    if int(order) != order or order < 1 or int(hcs_order) != hcs_order or hcs_order < 2:
        raise ValueError(f"order must be an integer >= 1 and hcs_order >= 2, got {order}, {hcs_order}")
    a = np.asarray(alpha, dtype=float)
    if a.ndim > 1 or np.any((a < 0) | (a > 1)) or not np.all(np.isfinite(a)):
        raise ValueError("alpha must be a scalar or a 1-D array of values in [0, 1]")
    flat = np.atleast_1d(a)
    a_full, zeta, _ = solve(flat, int(hcs_order), dim, True)
    out = response_from_state(flat, dim, int(order), a_full, zeta, weight, grid)
    return {k: v.reshape(a.shape) for k, v in out.items()}
