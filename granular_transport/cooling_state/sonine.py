r"""The homogeneous cooling state (HCS) at any Sonine order.

The scaled HCS distribution (``docs/theory.md``, "Homogeneous cooling state") is
:math:`\phi(c) = \phi_M(c)\,[1 + \sum_{k=2}^K a_k S_k^{(d/2-1)}(c^2)]` and satisfies, in the
collision-frequency unit :math:`\nu_0` (``docs/theory.md``),

.. math::
    \frac{\zeta^*}{2}\,\partial_c\cdot(c\,\phi) = J^*[\phi,\phi].

Galerkin projection on :math:`S_p`, p = 2..K, gives K-1 equations quadratic in the a_k

.. math::
    \frac{d+2}{4}\sum_{j,k} a_j a_k R_{pjk}(\alpha)
      + \zeta^*(a)\sum_j a_j\,\langle x S_p'(x) S_j(x)\rangle_M = 0,\qquad
    \zeta^*(a) = \frac{d+2}{2d}\sum_{j,k} a_j a_k R_{1jk}(\alpha),

(a_0 = 1, a_1 = 0, :math:`R_{pjk}` from :func:`granular_transport.collision.collision_moments`).
``nonlinear=True`` keeps every product; ``nonlinear=False`` drops all products of the a_k in the
Galerkin equations (van Noije & Ernst 1998 for K = 2; Brilliantov & Pöschel 2006 for K = 3).
The cooling rate is always the full quadratic form :math:`\zeta^*(a)` evaluated on the returned
coefficients (the cooling rate of that distribution).

The nonlinear system is solved by Newton's method along the homotopy
:math:`F_\lambda = F_{\rm lin} + \lambda F_{\rm quad}`, :math:`\lambda: 0\to 1`, which follows the
branch that is continuous with the linear solution and hence with a = 0 at alpha = 1.

The HCS method built on this solver, with its error estimate and checks (Newton status,
positivity, independently solved lower orders), is :mod:`granular_transport.solvers.sonine`.
"""
from functools import lru_cache

import numpy as np

from granular_transport.basis.sonine import maxwellian_expectation, poly_deriv, poly_mul, poly_shift, sonine


@lru_cache(maxsize=None)
def hcs_one_particle(order, dim):
    """Exact M[p, j] = <x S_p'(x) S_j(x)>_M for p, j = 0..order, as floats and Fractions."""
    exact = [[maxwellian_expectation(poly_mul(poly_shift(poly_deriv(sonine(p, "scalar", dim))), sonine(j, "scalar", dim)), dim)
              for j in range(order + 1)] for p in range(order + 1)]
    return np.array([[float(v) for v in row] for row in exact]), exact


@lru_cache(maxsize=None)
def hcs_tables(order, dim):
    from granular_transport.collision.moments import collision_moments

    return collision_moments("scalar", 1, order, order, order, dim)


def coefficient_vector(a_free, order):
    """Full vector (a_0 .. a_K) from the free coefficients (a_2 .. a_K) along the last axis."""
    shape = a_free.shape[:-1]
    full = np.zeros(shape + (order + 1,))
    full[..., 0] = 1.0
    full[..., 2:] = a_free
    return full



@lru_cache(maxsize=None)
def reduced_tables(order, dim):
    """Tables restricted to the free indices j, k in {0, 2..K}, symmetrised in (j, k).

    Returns (AlphaPoly Q[p', j', k'] with p' = 1..K (row 0 is the energy row used for zeta*),
    M[p, j'] float one-particle matrix for p = 2..K).
    """
    from granular_transport.basis.alphapoly import AlphaPoly

    R = hcs_tables(order, dim)
    keep = [0] + list(range(2, order + 1))
    c = R.coefficients[:, 1:, :, :][:, :, keep, :][:, :, :, keep]
    sym = 0.5 * (c + np.swapaxes(c, 2, 3))
    M = hcs_one_particle(order, dim)[0][2:, keep]
    return AlphaPoly(sym), M


def solve(alpha, order, dim, nonlinear, start=None, Q=None, residual=False):
    """Solve the HCS Galerkin equations for a flat array of alpha; returns (a_full, zeta, ok).

    ``start`` (optional, shape (n, K-1)): a nearby solution (e.g. of the neighbouring order) from
    which plain Newton is run instead of the homotopy from the linear solution.  ``Q`` (optional):
    the reduced tables of this order already evaluated at ``alpha`` (e.g. sliced from a higher order).

    Unknowns are x = (a_2..a_K); with b = (1, x) the equations read
    F_p = c b.Q_p.b + zeta(b) (M b)_p = 0, zeta(b) = cz b.Q_1.b, c = (d+2)/4, cz = (d+2)/(2d).
    """
    tables, M = reduced_tables(order, dim)
    if Q is None:
        Q = tables(alpha)  # (n, 1 + (K-1), J, J), J = K
    c = (dim + 2) / 4.0
    cz = (dim + 2) / (2.0 * dim)
    Qz, Qp = Q[:, 0], Q[:, 1:]
    zeta0 = cz * Qz[:, 0, 0]
    # linearised system: F_p = c Qp[p,0,0] + x_k [2 c Qp[p,0,k] + zeta0 M[p,k]] (M[p,0] = 0 for p >= 2)
    A_lin = 2.0 * c * Qp[:, :, 0, 1:] + zeta0[:, None, None] * M[None, :, 1:]
    b_lin = -c * Qp[:, :, 0, 0]
    x = np.linalg.solve(A_lin, b_lin[..., None])[..., 0]
    ok = np.ones(alpha.shape[0], dtype=bool)
    if nonlinear:
        lin_const = -b_lin
        Qflat = Q.reshape(Q.shape[0], -1, Q.shape[-1])

        def newton_step(x, lam, need_step=True):
            b = np.concatenate([np.ones((x.shape[0], 1)), x], axis=1)
            Qb = np.matmul(Qflat, b[:, :, None]).reshape(Q.shape[:3])  # (n, 1+P, J): (Q b)_j
            bQb = np.einsum("npj,nj->np", Qb, b)
            zeta = cz * bQb[:, 0]
            Mb = np.einsum("nj,pj->np", b, M)  # (n, P); einsum: the same arithmetic for any batch
            full = c * bQb[:, 1:] + zeta[:, None] * Mb
            if lam == 1.0:
                F = full
                if not need_step:
                    return F, None
            else:
                lin = lin_const + np.einsum("npk,nk->np", A_lin, x)
                F = lin + lam * (full - lin)
            dfull = (2.0 * c * Qb[:, 1:, 1:] + (2.0 * cz * Qb[:, 0, None, 1:]) * Mb[:, :, None]
                     + zeta[:, None, None] * M[None, :, 1:])
            Jac = dfull if lam == 1.0 else A_lin + lam * (dfull - A_lin)
            return F, np.linalg.solve(Jac, F[..., None])[..., 0]

        # a fixed number of Newton steps per homotopy stage keeps every alpha's result independent
        # of the other alpha values in the batch (no batch-wide stopping test)
        stages = ((0.25, 2), (0.5, 2), (0.75, 2), (1.0, 6))
        if start is not None:
            x = np.array(start, dtype=float)
            stages = ((1.0, 5),)
        for lam, steps in stages:
            for _ in range(steps):
                x = x - newton_step(x, lam)[1]
        F, _ = newton_step(x, 1.0, need_step=False)
        ok = np.all(np.abs(F) <= 1e-11 * (1.0 + np.abs(x)), axis=-1) & np.all(np.isfinite(x), axis=-1)
        res = np.max(np.abs(F) / (1.0 + np.abs(x)), axis=-1)
    else:
        res = np.zeros(alpha.shape[0])
    a_full = coefficient_vector(x, order)
    b = np.concatenate([np.ones((x.shape[0], 1)), x], axis=1)
    zeta = cz * np.einsum("nj,njk,nk->n", b, Qz, b)
    return (a_full, zeta, ok, res) if residual else (a_full, zeta, ok)


#: Speeds c (in units of the thermal speed) on which the truncated distribution must be positive:
#: phi/phi_M = 1 + sum_k a_k S_k(c^2) >= 0 for 0 <= c <= POSITIVITY_C (beyond c = 3 lies 4e-4 of the
#: Maxwellian's particles in d = 3, 1e-4 in d = 2, where a truncated expansion may legitimately dip).
POSITIVITY_C = 3.0


def positive(a_full, dim, c_max=POSITIVITY_C, n=61):
    """True where 1 + sum_{k>=2} a_k S_k^{(d/2-1)}(c^2) >= 0 on ``n`` speeds in [0, c_max]; shape a_full.shape[:-1]."""
    from granular_transport.basis.sonine import sonine_values

    K = a_full.shape[-1] - 1
    S = sonine_values(K, dim / 2.0 - 1.0, np.linspace(0.0, c_max, n) ** 2)  # (K+1, n)
    return np.all(a_full @ S >= 0.0, axis=-1)


def sonine_distribution(a_full, dim, c):
    r"""The truncated Sonine HCS :math:`\phi(c) = \pi^{-d/2}e^{-c^2}[1 + \sum_{k=2}^K a_k S_k^{(d/2-1)}(c^2)]`.

    ``a_full`` (n, K + 1) with a_0 = 1, a_1 = 0; speeds ``c`` a 1-D array; returns (n, c.size).
    """
    from granular_transport.basis.sonine import sonine_values

    c = np.asarray(c, dtype=float)
    K = a_full.shape[-1] - 1
    S = sonine_values(K, dim / 2.0 - 1.0, c * c)  # (K+1, c.size)
    return (a_full @ S) * (np.pi ** (-dim / 2.0) * np.exp(-c * c))


def solve_sequence(alpha_flat, order, dim, nonlinear):
    """Solve the HCS at ``order`` K and at K + 1 (Newton from the order-K solution, padded with zero:
    the same branch).  Returns {K: (a_full, zeta, ok, residual), K + 1: (a_full, zeta, ok)}."""
    # the order K+1 tables contain those of order K (leading blocks): evaluate once, slice
    Q_next = reduced_tables(order + 1, dim)[0](alpha_flat)
    out = {order: solve(alpha_flat, order, dim, nonlinear, Q=Q_next[:, :order, :order, :order], residual=True)}
    x = out[order][0][:, 2:]
    out[order + 1] = solve(alpha_flat, order + 1, dim, nonlinear, Q=Q_next,
                           start=np.concatenate([x, np.zeros((x.shape[0], 1))], axis=1) if nonlinear else None)
    return out
