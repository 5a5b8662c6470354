r"""The dense response (:mod:`granular_transport.enskog.response`) from the Sonine-free radial solver.

At one resolution of :data:`granular_transport.ce.radial.RESOLUTIONS` the dilute A, B, C systems of
:func:`granular_transport.ce.radial.transport_system` are solved again with the transfer sources of
docs/theory.md (Enskog) ("Any order: the response decomposition"), in the weak form of
:mod:`granular_transport.collision.radial_transfer`, per unit :math:`\phi\chi`:

* A: :math:`S_A = \frac{n\sigma^d}{\phi}\int\!\!\int\Theta(\hat\sigma\cdot g)(\hat\sigma\cdot g)\,\phi(c_1)X_A(c_2)\,\hat\sigma\cdot\Delta(cs_p)
  + 2^{d-2}(1+\alpha)\int\phi\,(\tfrac d2s_p + xs_p')`, :math:`X_A = -\tfrac12\partial_c\cdot(c\phi)`;
* B: the same with :math:`X = \phi` and :math:`2^{d-1}(1+\alpha)` (it enters times :math:`1 + \tfrac12\phi D`),
  and the couplings :math:`\zeta^*A_0` (times :math:`\phi D`) and :math:`\zeta^*A_1` (times :math:`x(1+\phi D)`);
* C: :math:`\frac{n\sigma^d}{\phi}\int\!\!\int\Theta(\hat\sigma\cdot g)(\hat\sigma\cdot g)\phi(c_1)(-\partial_{c_i}\phi(c_2))\hat\sigma_j\Delta(D_{ij}s_p)`;

the collisional fluxes are the pair functionals :math:`t_q[A] = P_q(1+\alpha)\frac{n\sigma^d}{\phi}\int\!\!\int\Theta(\hat\sigma\cdot g)^2(\hat\sigma\cdot G)\phi(c_1)\hat\sigma\cdot A(c_2)`
(:math:`P_q = -4(d-1)/(d^2(d+2))`), :math:`t_p[C] = -\frac{(1+\alpha)}{(d+2)(d-1)}\frac{n\sigma^d}{\phi}\int\!\!\int\Theta(\hat\sigma\cdot g)^2\phi(c_1)\hat\sigma\cdot C(c_2)\cdot\hat\sigma`,
and the HCS-only integrals :math:`I_T, J_2, J_3` of docs/theory.md, Enskog §5 with the radial HCS.

The scalar (div U) sector gives the kinetic part ``z11`` of :math:`\zeta_U`: with
:math:`E = \phi\,e_1`, :math:`e_1 = u(x)\phi(c)` (u in the span of the trial factors),

.. math::
    L^*e_1 + \tfrac{\zeta^*}{2}[\partial_c\cdot(ce_1) + e_1] = \Big[\tfrac{2^{d-1}(1+\alpha)}{d} + z_{10} + z_{11}\Big]X_A
    + \frac{n\sigma^d}{d\,\phi}\int\!\!\int\Theta(\hat\sigma\cdot g)(\hat\sigma\cdot g)\phi(c_1)(-\hat\sigma\cdot\partial_c\phi(c_2))\Delta s_p,
    \qquad z_{11} = \frac{(1-\alpha^2)\kappa_d}{d}\int\!\!\int\Theta(\hat\sigma\cdot g)(\hat\sigma\cdot g)^3\phi(c_1)e_1(c_2),

solved with z11 as an unknown; the test functions :math:`s_0, s_1` are replaced by the solubility
conditions :math:`\int e_1 = \int x e_1 = 0` (f1 carries no mass and no energy).

Error estimate: as for the dilute radial solver (:func:`granular_transport.ce.radial.comparison_specs`),
the larger change of each response entry to level - 1 and to level with M - 2 HCS coefficients.
"""
import numpy as np

from granular_transport.ce.radial import RESOLUTIONS, LAMBDA, comparison_specs, transport_system
from granular_transport.collision.radial_quadrature import Store, radial_rule
from granular_transport.collision.radial_transfer import pair_weights, transfer_kernels
from granular_transport.enskog.response import RESPONSE_NAMES

#: Transfer kernels by (alpha, dim, N, cmax, M_t, lam).
KERNELS = Store(32)


def _constants(dim):
    """n sigma^d / phi and kappa_d = n sigma^{d-1} v0 / nu0 (docs/theory.md, Enskog §1), floats."""
    from math import gamma, pi, sqrt

    return 2 ** (dim - 1) * dim * gamma(dim / 2) / pi ** (dim / 2), (dim + 2) * gamma(dim / 2) / (4 * sqrt(2) * pi ** ((dim - 1) / 2))


def _kernels(alpha, dim, c, cmax, mt, lam):
    key = (float(alpha), int(dim), len(c), float(cmax), int(mt), float(lam))
    K = KERNELS.get(key)
    if K is None:
        K = transfer_kernels(c, alpha, dim, mt, cmax * cmax, lam)
        KERNELS.put(key, K)
    return K


def J3_of(f, Wt, dphi):
    """J_3 of docs/theory.md, Enskog §5 (cooling rate of the grad U part of the HCS) for the HCS f on the grid."""
    return f @ Wt["J3"] @ (2.0 * dphi)


def response_level(alpha, dim, level_spec):
    """Every entry of :data:`RESPONSE_NAMES` at one resolution ((N, M, cmax), M_t) (module docstring)."""
    sy = transport_system(alpha, dim, level_spec)
    disc = sy.hcs["disc"]
    d, f, x, S, XS, zeta = dim, sy.f, sy.x, sy.S, sy.XS, sy.zeta
    (n, m, cmax), mt = level_spec
    nsd, kd = _constants(d)
    # phi'(x) W on the nodes: d phi/dx = -phi (dw/dc) / (2c)
    dphi = -f * disc.slope(sy.hcs["theta"], disc.c) / (2.0 * disc.c)
    XA = -0.5 * (d * f + 2.0 * x * dphi)
    K = _kernels(alpha, d, disc.c, cmax, mt, LAMBDA)
    Wt = pair_weights(tuple(disc.c), d)
    pres = (0.5 * d * S + XS) @ f  # int phi (d/2 s + x s')
    ap = 1.0 + alpha
    SA_dil = (0.5 * d * S + XS - x * S - x * XS) @ f
    SB_dil = (0.5 * d * S + XS - x * S) @ f
    SC_dil = -(d - 1) / d * (((d + 2) * S + 2.0 * XS) @ (f * x))
    SA = nsd * np.einsum("a,pab,b->p", f, K[0], XA) + 2.0 ** (d - 2) * ap * pres
    SB = nsd * np.einsum("a,pab,b->p", f, K[0], f) + 2.0 ** (d - 1) * ap * pres
    SC = nsd * np.einsum("a,pab,b->p", f, K[1], -2.0 * dphi)
    tA0 = sy.solve_vector(sy.MA, SA_dil)
    tA1 = sy.solve_vector(sy.MA, SA)
    tBa = sy.solve_vector(sy.MB, zeta * sy.a_source(tA0))
    tB0 = sy.solve_vector(sy.MB, SB_dil + zeta * sy.a_source(tA0))
    tBb = sy.solve_vector(sy.MB, zeta * sy.a_source(tA1))
    tBc = sy.solve_vector(sy.MB, SB)
    tC0 = np.linalg.solve(sy.MC, SC_dil)
    tC1 = np.linalg.solve(sy.MC, SC)
    pq = -4.0 * (d - 1) / (d * d * (d + 2)) * ap * nsd
    pp = -ap * nsd / ((d + 2) * (d - 1))
    wq = f @ Wt["q"]
    wp = f @ Wt["P"]

    def tq(u):
        return pq * wq @ (f * (sy.Bq @ u))

    def tp(u):
        return pp * wp @ (f * (sy.Bq @ u))

    # scalar sector: unknowns (u, z11)
    z10 = -(1.0 - alpha * alpha) * nsd * J3_of(f, Wt, dphi) / (2.0 * d * d)
    fB = f[:, None] * sy.Bq
    OE = -kd * (np.einsum("aq,pab,b->pq", fB, K[3], f) + np.einsum("a,pab,bq->pq", f, K[3], fB))
    OE += 0.5 * zeta * ((S - 2.0 * XS) * f) @ sy.Bq
    xa = XS @ f
    ktr = nsd / d * np.einsum("a,pab,b->p", f, K[2], -2.0 * dphi)
    mt_ = sy.Bq.shape[1]
    M = np.zeros((mt_ + 1, mt_ + 1))
    rhs = np.zeros(mt_ + 1)
    M[2:mt_, :mt_] = OE[2:]
    M[2:mt_, mt_] = -xa[2:]
    rhs[2:mt_] = (2.0 ** (d - 1) * ap / d + z10) * xa[2:] + ktr[2:]
    M[0, :mt_] = f @ sy.Bq
    M[1, :mt_] = (f * x) @ sy.Bq
    M[mt_, :mt_] = -(1.0 - alpha * alpha) * kd / d * (f @ Wt["z"]) @ fB
    M[mt_, mt_] = 1.0
    sol = np.linalg.solve(M, rhs)
    z11 = sol[mt_]
    I_T = f @ Wt["G"] @ XA - XA @ Wt["G"] @ f
    J2 = f @ Wt["J2"] @ (2.0 * dphi)
    out = {
        "zeta": zeta, "a2": float(sy.hcs["a2"]),
        "kappa0": sy.vector_flux(tA0), "kappa1": sy.vector_flux(tA1), "tq0": tq(tA0), "tq1": tq(tA1),
        "mu0": sy.vector_flux(tB0), "mu_a": sy.vector_flux(tBa), "mu_b": sy.vector_flux(tBb),
        "mu_c": sy.vector_flux(tBc), "tB0": tq(tB0), "tBa": tq(tBa), "tBb": tq(tBb), "tBc": tq(tBc),
        "eta0": sy.tensor_flux(tC0), "eta1": sy.tensor_flux(tC1), "tp0": tp(tC0), "tp1": tp(tC1),
        "kc": -ap * (d - 1) * nsd * nsd * I_T / (d * d * (d + 2) * kd),
        "lc": ap * nsd * nsd * J2 / (2.0 * d * d * kd),
        "z10": z10, "z11": z11,
    }
    return {k: float(out[k]) for k in RESPONSE_NAMES}


def response_radial(alpha, dim=3, level=2):
    """The dense response at ``alpha`` from the radial solver at resolution ``level``, with errors.

    Returns
    -------
    values, errors : dict
        :data:`RESPONSE_NAMES` -> float; errors: the larger change to the comparison resolutions
        (module docstring).
    """
    hi = response_level(alpha, dim, RESOLUTIONS[dim][level])
    others = [response_level(alpha, dim, spec) for spec in comparison_specs(dim, level)]
    err = {k: max(abs(hi[k] - o[k]) for o in others) for k in RESPONSE_NAMES}
    return hi, err
