r"""Galerkin projection of the three Chapman--Enskog integral equations (docs/theory.md, "Navier–Stokes transport coefficients").

In the reduced units of ``docs/theory.md`` (velocities :math:`c = V/v_0`, rates in :math:`\nu_0`)
the first-order distribution :math:`f^{(1)} = A\cdot\nabla\ln T + B\cdot\nabla\ln n + C_{ij}\nabla_j U_i`
obeys (derivation in ``docs/theory.md``)

.. math::
    L^*A + \tfrac{\zeta^*}{2}\left[\partial_c\cdot(cA) - A\right] &= \mathcal A^*
      = \tfrac12 c\,\partial_c\cdot(c\phi) - \tfrac12\partial_c\phi,\\
    L^*B + \tfrac{\zeta^*}{2}\partial_c\cdot(cB) - \zeta^* A &= \mathcal B^* = -c\phi - \tfrac12\partial_c\phi,\\
    L^*C + \tfrac{\zeta^*}{2}\left[\partial_c\cdot(cC) + C\right] &= \mathcal C^*
      = \partial_{c_i}(c_j\phi) - \tfrac1d\delta_{ij}\partial_c\cdot(c\phi),

with :math:`L^*X = -\frac{d+2}{4}\,(R[\cdot;X,\phi] + R[\cdot;\phi,X])` linearised about the HCS
:math:`\phi`; the :math:`\zeta^*` terms are the exact images of :math:`-\zeta T\partial_T` (A, B and C
scale as :math:`T^{-d/2}`, :math:`T^{-d/2}`, :math:`T^{-(d+1)/2}`) and of :math:`\partial_t^{(0)}` acting on
the gradients.  The coefficients are

.. math::
    \kappa^* = -\frac{4(d-1)}{d^2(d+2)}\int c^2\,c\cdot A\,dc,\quad
    \mu^* = -\frac{4(d-1)}{d^2(d+2)}\int c^2\,c\cdot B\,dc,\quad
    \eta^* = -\frac{2}{(d-1)(d+2)}\int D:C\,dc.

Trial functions are :math:`w\,c\,S_q^{(d/2)}` (q = 1..N) and :math:`w\,D\,S_q^{(d/2+1)}`
(q = 0..N-1) with weight :math:`w = \phi_M` ("maxwellian") or :math:`w = \phi` ("hcs"); test
functions the same polynomials without weight.  Products :math:`S_k^{(d/2-1)}S_q` are re-expanded
exactly in the family, so every matrix is a contraction of the Maxwellian collision tables of
:mod:`granular_transport.collision` with exact one-particle moments.

**Solubility with the HCS weight.**  :math:`\phi\,c\,S_q` carries momentum
:math:`\propto\langle c^2 S_q\rangle_\phi = O(a_k)`.  The HCS-weighted trial functions are therefore
:math:`\phi\,c\,(S_q - \lambda_q)` with :math:`\lambda_q = \langle c^2S_q\rangle_\phi/\langle c^2\rangle_\phi`:
still "HCS times a polynomial", and of exactly zero momentum (``tests/test_transport.py`` checks it).

All routines accept float arrays batched over alpha (leading axis) or object arrays of sympy
expressions (batch of one), so the closed forms come out of the same code.
"""
from fractions import Fraction
from functools import lru_cache

import numpy as np

from granular_transport.basis.sonine import (laguerre_index, norm, poly_deriv, poly_mul, poly_shift, sonine,
                                       to_sonine_basis)


def _lin(*terms):
    """Linear combination of coefficient lists: _lin((c1, poly1), (c2, poly2), ...)."""
    n = max(len(p) for _, p in terms)
    out = [Fraction(0)] * n
    for c, p in terms:
        for i, v in enumerate(p):
            out[i] += c * v
    return out


@lru_cache(maxsize=None)
def one_particle_tables(nmax, kmax, dim):
    """Exact one-particle moments (Fractions in object arrays) for vector/tensor degree <= nmax.

    Keys: ``Cvec[k,q,r]``, ``Cten[k,q,r]`` (re-expansion S_k^{(d/2-1)} S_q = sum_r C S_r in the family),
    ``GA, GB, Gvec`` (vector: <x (x S_p)' S_r>, <x (S_p + 2x S_p') S_r>, <x S_p S_r>),
    ``GC, Gten`` (tensor: (d-1)/d <x^2 (S_p + 2x S_p') S_r>, (d-1)/d <x^2 S_p S_r>),
    ``SA, SB, SC`` (sources projected on test p with phi_M S_k), ``Kvec, Kten`` (flux functionals).
    All <.> are Maxwellian averages over d^d c of functions of x = c^2.  Every entry is obtained by
    expanding a polynomial exactly in the orthogonal family (:func:`~granular_transport.basis.sonine.to_sonine_basis`)
    and using orthogonality, so no integral is evaluated term by term.
    """
    d = dim
    nu_s, nu_v, nu_t = (laguerre_index(f, d) for f in ("scalar", "vector", "tensor"))
    Sv = [sonine(q, "vector", d) for q in range(nmax + 1)]
    St = [sonine(q, "tensor", d) for q in range(nmax + 1)]
    Ss = [sonine(k, "scalar", d) for k in range(kmax + 1)]
    Nv = [norm("vector", r, d) for r in range(nmax + kmax + 3)]
    Nt = [norm("tensor", r, d) for r in range(nmax + kmax + 3)]
    Ns = [norm("scalar", k, d) for k in range(kmax + 1)]
    tf = Fraction(d - 1, d)
    n = nmax + 1

    def proj(poly, nu, norms, size):
        """<w F Psi_r> for r < size, i.e. coefficient_r * norm_r (zero beyond the degree)."""
        c = to_sonine_basis(poly, nu)
        return [c[r] * norms[r] if r < len(c) else Fraction(0) for r in range(size)]

    t = {name: np.empty((n, n), dtype=object) for name in ("GA", "GB", "Gvec", "GC", "Gten")}
    for name in ("SA", "SB", "SC"):
        t[name] = np.empty((n, kmax + 1), dtype=object)
    t["Cvec"] = np.empty((kmax + 1, n, n), dtype=object)
    t["Cten"] = np.empty((kmax + 1, n, n), dtype=object)
    t["Kvec"] = np.empty((n,), dtype=object)
    t["Kten"] = np.empty((n,), dtype=object)
    for p in range(n):
        xSp_d = poly_deriv(poly_shift(Sv[p]))                        # (x S_p)'
        Fb = _lin((1, Sv[p]), (2, poly_shift(poly_deriv(Sv[p]))))    # S_p + 2 x S_p'
        Ft = _lin((1, St[p]), (2, poly_shift(poly_deriv(St[p]))))
        div_v = _lin((d, Sv[p]), (2, poly_shift(poly_deriv(Sv[p]))))  # d S_p + 2x S_p'
        src_c = _lin((d + 2, St[p]), (2, poly_shift(poly_deriv(St[p]))))
        t["GA"][p] = proj(xSp_d, nu_v, Nv, n)
        t["GB"][p] = proj(Fb, nu_v, Nv, n)
        t["Gvec"][p] = [Nv[p] if r == p else Fraction(0) for r in range(n)]
        t["GC"][p] = proj(Ft, nu_t, Nt, n)
        t["Gten"][p] = [Nt[p] if r == p else Fraction(0) for r in range(n)]
        t["SA"][p] = proj(_lin((-1, poly_shift(xSp_d)), (Fraction(1, 2), div_v)), nu_s, Ns, kmax + 1)
        t["SB"][p] = proj(_lin((-1, poly_shift(Sv[p])), (Fraction(1, 2), div_v)), nu_s, Ns, kmax + 1)
        t["SC"][p] = [-tf * v for v in proj(poly_shift(src_c), nu_s, Ns, kmax + 1)]
    t["Kvec"][:] = proj([Fraction(0), Fraction(1)], nu_v, Nv, n)      # <x . x S_p>
    t["Kten"][:] = proj([Fraction(1)], nu_t, Nt, n)                   # (d-1)/d <x^2 S_p>
    for k in range(kmax + 1):
        for q in range(n):
            cv = to_sonine_basis(poly_mul(Ss[k], Sv[q]), nu_v)
            ct = to_sonine_basis(poly_mul(Ss[k], St[q]), nu_t)
            t["Cvec"][k, q] = [cv[r] if r < len(cv) else Fraction(0) for r in range(n)]
            t["Cten"][k, q] = [ct[r] if r < len(ct) else Fraction(0) for r in range(n)]
    return t


@lru_cache(maxsize=None)
def one_particle_tables_float(nmax, kmax, dim):
    """:func:`one_particle_tables` converted to float64 arrays."""
    return {k: v.astype(float) for k, v in one_particle_tables(nmax, kmax, dim).items()}


def trial_expansion(family, order, a_full, weight, tables, nmax):
    """Coefficients E[..., q, r] of the trial functions in the Maxwellian family basis phi_M Psi_r.

    ``family`` "vector": q = 1..order (rows), "tensor": q = 0..order-1.  ``r`` runs over 0..nmax.
    """
    K = a_full.shape[-1] - 1
    if family == "vector":
        rows = np.arange(1, order + 1)
        C = tables["Cvec"]
    else:
        rows = np.arange(0, order)
        C = tables["Cten"]
    if weight == "maxwellian":
        eye = np.zeros((order, nmax + 1), dtype=a_full.dtype)
        eye[np.arange(order), rows] = 1
        return np.broadcast_to(eye, a_full.shape[:-1] + eye.shape)
    Cs = C[:K + 1, :nmax + 1, :nmax + 1]
    E0 = (a_full @ Cs.reshape(K + 1, -1)).reshape(a_full.shape[:-1] + Cs.shape[1:])  # f0 Psi_q in phi_M Psi_r
    E = E0[..., rows, :]
    if family == "vector":
        lam = E0[..., rows, 0] / E0[..., 0:1, 0]
        E = E - lam[..., :, None] * E0[..., 0:1, :]
    return E


def solve_linear(M, b):
    """Batched solve that also handles object (sympy) arrays."""
    if M.dtype == object:
        import mpmath

        out = np.empty(b.shape, dtype=object)
        for idx in np.ndindex(M.shape[:-2]):
            if isinstance(M[idx].flat[0], mpmath.mpf):  # arbitrary precision (granular_transport.symbolic.precision)
                sol = mpmath.lu_solve(mpmath.matrix(M[idx].tolist()), mpmath.matrix(b[idx].tolist()))
                out[idx] = np.array([sol[i] for i in range(len(b[idx]))], dtype=object)
            else:  # exact sympy (closed forms)
                import sympy

                sol = sympy.Matrix(M[idx]).LUsolve(sympy.Matrix(b[idx]))
                out[idx] = np.array(list(sol), dtype=object)
        return out
    return np.linalg.solve(M, b[..., None])[..., 0]


def equilibrated_condition(M):
    r"""1-norm condition numbers of the row- then column-equilibrated float matrices M, batch (..., n, n).

    Equilibration removes the scale differences between Sonine orders (which do not cost accuracy in
    a solve with partial pivoting), so what remains measures the digits the solve really loses.
    :math:`\|A\|_1\|A^{-1}\|_1` is within a factor n of the 2-norm condition number and costs half
    an SVD; a singular matrix gives inf.
    """
    A = np.array(M, dtype=float)
    r = np.sqrt(np.sum(A * A, axis=-1, keepdims=True))
    A /= np.where(r > 0, r, 1.0)
    c = np.sqrt(np.sum(A * A, axis=-2, keepdims=True))
    A /= np.where(c > 0, c, 1.0)
    try:
        inv = np.linalg.inv(A)
    except np.linalg.LinAlgError:  # a singular matrix in the batch: the SVD form gives inf there
        return np.linalg.cond(A, 1)
    return np.abs(A).sum(axis=-2).max(axis=-1) * np.abs(inv).sum(axis=-2).max(axis=-1)


def galerkin_systems(order, a_full, zeta, dim, weight, V, T, tables):
    r"""The Galerkin matrices, dilute sources and flux functionals that :func:`transport_galerkin` solves.

    With trial coefficients x (trial functions :math:`\sum_q x_q\sum_r E_{qr}\phi_M\Psi_r`) the
    projections on the test polynomials p of the scaled equations (module docstring) read
    :math:`M_A x_A = b_A`, :math:`M_B x_B = b_B + \zeta^*\,\mathrm{Gram}\,x_A`, :math:`M_C x_C = b_C`, and
    :math:`\kappa^* = \mathrm{pref}\,x_A\cdot\mathrm{flux}` (likewise :math:`\mu^*`, :math:`\eta^*`).

    Parameters
    ----------
    order, a_full, zeta, dim, weight, tables
        As in :func:`transport_galerkin`.
    V, T : arrays (..., p, r, k) or None
        Slot-summed vector and tensor collision tables (None: that family is not built).

    Returns
    -------
    dict
        ``"vector"`` (if V is given): ``E`` (..., N, nmax+1), ``MA``, ``MB``, ``Gram`` (..., N, N),
        ``bA``, ``bB`` (..., N; ``bB`` without the coupling to A), ``flux`` (..., N), ``pref``;
        ``"tensor"`` (if T is given): ``E``, ``MC``, ``bC``, ``flux``, ``pref``.  Test polynomials
        p = 1..N (vector) and 0..N-1 (tensor).
    """
    K = a_full.shape[-1] - 1
    d = dim
    cL = -(d + 2) * Fraction(1, 4) if a_full.dtype == object else -(d + 2) / 4.0
    half = Fraction(1, 2) if a_full.dtype == object else 0.5
    z = zeta[..., None, None]
    out = {}
    if V is not None:
        nmax = V.shape[-2] - 1
        E = trial_expansion("vector", order, a_full, weight, tables, nmax)
        p = slice(1, order + 1)
        Lfull = cL * np.matmul(V[..., p, :, :K + 1], a_full[..., None, :, None])[..., 0]
        GA = tables["GA"][p, :nmax + 1]
        GB = tables["GB"][p, :nmax + 1]
        Gv = tables["Gvec"][p, :nmax + 1]
        Et = np.swapaxes(E, -1, -2)
        out["vector"] = {
            "E": E, "MA": (Lfull - z * GA) @ Et, "MB": (Lfull - half * z * GB) @ Et, "Gram": Gv @ Et,
            "bA": np.einsum("pk,...k->...p", tables["SA"][p, :K + 1], a_full),
            "bB": np.einsum("pk,...k->...p", tables["SB"][p, :K + 1], a_full),
            "flux": np.einsum("...qr,r->...q", E, tables["Kvec"][:nmax + 1]),
            "pref": -4 * (d - 1) * (Fraction(1, d * d * (d + 2)) if a_full.dtype == object else 1.0 / (d * d * (d + 2)))}
    if T is not None:
        nmax = T.shape[-2] - 1
        E = trial_expansion("tensor", order, a_full, weight, tables, nmax)
        p = slice(0, order)
        Lfull = cL * np.matmul(T[..., p, :, :K + 1], a_full[..., None, :, None])[..., 0]
        GC = tables["GC"][p, :nmax + 1]
        out["tensor"] = {
            "E": E, "MC": (Lfull - half * z * GC) @ np.swapaxes(E, -1, -2),
            "bC": np.einsum("pk,...k->...p", tables["SC"][p, :K + 1], a_full),
            "flux": np.einsum("...qr,r->...q", E, tables["Kten"][:nmax + 1]),
            "pref": -2 * (Fraction(1, (d - 1) * (d + 2)) if a_full.dtype == object else 1.0 / ((d - 1) * (d + 2)))}
    return out


def transport_galerkin(order, a_full, zeta, dim, weight, V1, V2, T1, T2, tables, want=("eta", "kappa", "mu"),
                       condition=False):
    """Solve the Galerkin systems; returns a dict with any of eta, kappa, mu (batched like zeta).

    Parameters
    ----------
    order : int
        Number N of trial/test polynomials per family.
    a_full : array (..., K+1)
        HCS Sonine coefficients a_0 = 1, a_1 = 0, a_2..a_K.
    zeta : array (...)
        Reduced cooling rate used in the equations.
    V1, V2, T1, T2 : arrays (..., p, r, k)
        Collision tables (vector slot 1/2, tensor slot 1/2) evaluated at alpha (V2 or T2 may be
        None when V1 or T1 already holds the sum of the two slots), with
        r up to ``nmax = order + K`` (HCS weight) or ``order`` (Maxwellian weight).
    tables : dict
        One-particle tables of matching size (float or exact).
    condition : bool
        Also return ``out["_cond"]``, the largest :func:`equilibrated_condition` of the matrices solved.
    """
    vec = "kappa" in want or "mu" in want
    V = None if not vec else (V1 if V2 is None else V1 + V2)
    T = None if "eta" not in want else (T1 if T2 is None else T1 + T2)
    sy = galerkin_systems(order, a_full, zeta, dim, weight, V, T, tables)
    out = {}
    conds = []
    if vec:
        s = sy["vector"]
        xA = solve_linear(s["MA"], s["bA"])
        if condition:
            conds.append(equilibrated_condition(s["MA"]))
        out["kappa"] = s["pref"] * np.einsum("...q,...q->...", xA, s["flux"])
        if "mu" in want:
            bB = s["bB"] + zeta[..., None] * np.einsum("...pq,...q->...p", s["Gram"], xA)
            xB = solve_linear(s["MB"], bB)
            if condition:
                conds.append(equilibrated_condition(s["MB"]))
            out["mu"] = s["pref"] * np.einsum("...q,...q->...", xB, s["flux"])
        out["_xA"] = xA
    if T is not None:
        s = sy["tensor"]
        xC = solve_linear(s["MC"], s["bC"])
        if condition:
            conds.append(equilibrated_condition(s["MC"]))
        out["eta"] = s["pref"] * np.einsum("...q,...q->...", xC, s["flux"])
    if condition:
        out["_cond"] = np.max(conds, axis=0) if conds else np.zeros(np.shape(zeta))
    return out
