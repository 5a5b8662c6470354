r"""Exact closed forms produced by the engine (sympy), never typed by hand.

Everything here runs the *exact* paths of :mod:`granular_transport.collision` (sparse polynomial
ring over QQ) and the same Galerkin code as the float solver (:mod:`granular_transport.ce.galerkin`,
with object arrays), then simplifies.

- :func:`hcs_closed_form` -- linear HCS at K = 2 (van Noije & Ernst 1998) and K = 3
  (Brilliantov & Pöschel 2006) as rational functions of alpha; the nonlinear K = 2 cubic;
  zeta* as a polynomial in a_2 .. a_K.
- :func:`closed_form` -- eta*, kappa*, mu*, zeta*, a2, nu_eta*, nu_kappa* of the first-Sonine
  (BDKS 1998) and modified-Sonine (GSM 2007) methods.
"""
from fractions import Fraction
from functools import lru_cache

import numpy as np

from granular_transport.validate import check_choice, check_dim, check_int

CLOSED_FORM_QUANTITIES = ("eta", "kappa", "mu", "zeta", "a2", "nu_eta", "nu_kappa")
CLOSED_FORM_METHODS = ("first-sonine", "modified-sonine", "converged")
#: Quantities of the converged series (:mod:`granular_transport.symbolic.converged`).
CONVERGED_QUANTITIES = ("eta", "kappa", "mu", "zeta", "a2", "a3")


def _sympy():
    import sympy

    return sympy


def _rat(x):
    sympy = _sympy()
    return sympy.Rational(x.numerator, x.denominator) if isinstance(x, Fraction) else x


def _to_sympy_array(arr):
    out = np.empty(arr.shape, dtype=object)
    for idx in np.ndindex(arr.shape):
        out[idx] = _rat(arr[idx])
    return out


@lru_cache(maxsize=None)
def _exact_tables(nmax, kmax, dim):
    from granular_transport.ce.galerkin import one_particle_tables

    return {k: _to_sympy_array(v) for k, v in one_particle_tables(nmax, kmax, dim).items()}


@lru_cache(maxsize=None)
def hcs_equations(dim, order):
    """Exact Galerkin HCS system: (symbols a_2..a_K, equations F_p = 0 for p = 2..K, zeta*(a)).

    Returns sympy objects: a tuple of symbols, a tuple of expressions polynomial in the a_k and
    alpha, and the cooling-rate polynomial.
    """
    sympy = _sympy()
    from granular_transport.collision.moments import collision_moment_exact
    from granular_transport.cooling_state.sonine import hcs_one_particle

    K = order
    a = sympy.symbols(" ".join(f"a{k}" for k in range(2, K + 1)))
    a = (a,) if K == 2 else tuple(a)
    full = [sympy.Integer(1), sympy.Integer(0)] + list(a)
    M = hcs_one_particle(K, dim)[1]
    R = {(p, j, k): collision_moment_exact("scalar", 1, p, j, k, dim)
         for p in range(1, K + 1) for j in range(K + 1) for k in range(K + 1) if j != 1 and k != 1}
    c = sympy.Rational(dim + 2, 4)
    zeta = sympy.expand(sympy.Rational(dim + 2, 2 * dim) * sum(full[j] * full[k] * R[1, j, k]
                                                               for j in range(K + 1) for k in range(K + 1) if j != 1 and k != 1))
    eqs = []
    for p in range(2, K + 1):
        quad = c * sum(full[j] * full[k] * R[p, j, k] for j in range(K + 1) for k in range(K + 1) if j != 1 and k != 1)
        mom = sum(full[j] * _rat(M[p][j]) for j in range(K + 1))
        eqs.append(sympy.expand(quad + zeta * mom))
    return a, tuple(eqs), zeta


def _linear_part(expr, symbols):
    """Terms of total degree <= 1 in ``symbols``."""
    sympy = _sympy()
    poly = sympy.Poly(expr, *symbols)
    return sum((coef * sympy.prod([s**e for s, e in zip(symbols, mon)]) for mon, coef in poly.terms() if sum(mon) <= 1),
               sympy.Integer(0))


def hcs_closed_form(dim=3, order=2, nonlinear=False):
    r"""Exact HCS results from the engine.

    Parameters
    ----------
    dim : {2, 3}
        Dimension.
    order : int
        Sonine order K (2..4 exact; larger orders are possible but slow).
    nonlinear : bool
        False: the linear Galerkin equations solved exactly -> a_k as rational functions of alpha.
        True (K = 2 only): the cubic polynomial in a2 whose physical root is the nonlinear a2.

    Returns
    -------
    dict
        ``"a"``: {k: expression} (linear), ``"cubic"``: polynomial in a2 (nonlinear K=2),
        ``"zeta_polynomial"``: zeta* as polynomial in the a_k symbols and alpha,
        ``"zeta"``: zeta* with the linear a_k substituted (linear only).
    """
    sympy = _sympy()
    dim = check_dim(dim)
    order = check_int(order, "order", 2, 6)
    alpha = sympy.Symbol("alpha")
    a, eqs, zeta = hcs_equations(dim, order)
    out = {"symbols": a, "zeta_polynomial": zeta}
    if nonlinear:
        if order != 2:
            raise ValueError("order must be 2 for the exact nonlinear HCS (the cubic in a2)")
        out["cubic"] = sympy.Poly(eqs[0], a[0]).as_expr()
        return out
    lin = [_linear_part(e, a) for e in eqs]
    sol = sympy.solve(lin, a, dict=True)[0]
    out["a"] = {k + 2: sympy.factor(sympy.cancel(sol[s])) for k, s in enumerate(a)}
    out["zeta"] = sympy.factor(sympy.cancel(zeta.subs(sol)))
    return out


def _first_order_exact(dim):
    """a_full (object) with the exact linear a2 and zeta* linear in a2, both in alpha."""
    sympy = _sympy()
    res = hcs_closed_form(dim, 2, nonlinear=False)
    a2 = res["a"][2]
    (s,) = res["symbols"]
    zeta_lin = _linear_part(res["zeta_polynomial"], (s,)).subs(s, a2)
    a_full = np.array([[sympy.Integer(1), sympy.Integer(0), a2]], dtype=object)
    return a_full, np.array([zeta_lin], dtype=object), a2


@lru_cache(maxsize=None)
def _closed_forms(method, dim):
    sympy = _sympy()
    from granular_transport.ce.sonine import first_sonine_structure, modified_frequencies

    a_full, zeta, a2 = _first_order_exact(dim)
    tab = _exact_tables(1, 2, dim)
    res = first_sonine_structure(None, dim, method, a_full, zeta, tab, ("eta", "kappa", "mu"), exact=True)
    if method == "modified-sonine":
        nu_eta, nu_kappa = modified_frequencies(None, dim, a_full, exact=True)
        nu_eta, nu_kappa = nu_eta[0], nu_kappa[0]
    else:
        from granular_transport.collision.moments import collision_moment_exact as cm

        cL = -sympy.Rational(dim + 2, 4)
        Gv, Gt = tab["Gvec"][1, 1], tab["Gten"][0, 0]
        nu_kappa = cL * sum(a_full[0, k] * (cm("vector", 1, 1, 1, k, dim) + cm("vector", 2, 1, 1, k, dim))
                            for k in (0, 2)) / Gv
        nu_eta = cL * sum(a_full[0, k] * (cm("tensor", 1, 0, 0, k, dim) + cm("tensor", 2, 0, 0, k, dim))
                          for k in (0, 2)) / Gt
    forms = {"eta": res["eta"][0], "kappa": res["kappa"][0], "mu": res["mu"][0], "zeta": zeta[0], "a2": a2,
             "nu_eta": nu_eta, "nu_kappa": nu_kappa}
    return {k: sympy.factor(sympy.cancel(sympy.together(v))) for k, v in forms.items()}


def closed_form(quantity, method="first-sonine", dim=3):
    r"""Exact closed form of a first- or modified-Sonine quantity as a sympy expression in ``alpha``.

    Parameters
    ----------
    quantity : {"eta", "kappa", "mu", "zeta", "a2", "nu_eta", "nu_kappa", "a3"}
        Reduced quantity (units of docs/theory.md); ``converged``: eta, kappa, mu, zeta, a2, a3.
    method : {"first-sonine", "modified-sonine", "converged"}
        Brey-Dufty-Kim-Santos (1998), Garzó-Santos-Montanero (2007), or the certified Chebyshev
        series of the converged solution (Float coefficients; :mod:`granular_transport.symbolic.converged`).
    dim : {2, 3}
        Dimension.

    Returns
    -------
    sympy.Expr
        Rational function of the symbol ``alpha`` with exact integer coefficients, generated by
        the exact collision engine and the Galerkin code, then factored; for ``converged`` a
        polynomial in ``alpha`` with Float coefficients.

    Examples
    --------
    >>> from granular_transport import closed_form
    >>> closed_form("zeta", "first-sonine", dim=3).subs("alpha", 1)
    0
    """
    method = check_choice(method, "method", CLOSED_FORM_METHODS)
    dim = check_dim(dim)
    if method == "converged":
        from granular_transport.symbolic.converged import sympy_expression

        return sympy_expression(check_choice(quantity, "quantity", CONVERGED_QUANTITIES), dim)
    quantity = check_choice(quantity, "quantity", CLOSED_FORM_QUANTITIES)
    return _closed_forms(method, dim)[quantity]


def sonine_linear_closed_form(dim, weight, order=2, hcs_order=3):
    r"""Exact eta*, kappa*, mu*, zeta*, a2 of the ``sonine`` Galerkin method with the *linear* HCS.

    With the linear HCS every ingredient is rational in alpha, so the whole N-polynomial solution is
    an exact rational function.  The named methods use N = 2, K = 3 (linear, Brilliantov-Pöschel
    HCS) with their own weight as the reference for their error estimate.

    Returns
    -------
    dict
        quantity -> sympy rational function of ``alpha``.
    """
    sympy = _sympy()
    from granular_transport.collision.moments import collision_moments_exact
    from granular_transport.ce.galerkin import transport_galerkin

    dim = check_dim(dim)
    res = hcs_closed_form(dim, hcs_order, nonlinear=False)
    a = [sympy.Integer(1), sympy.Integer(0)] + [res["a"][k] for k in range(2, hcs_order + 1)]
    a_full = np.array([a], dtype=object)
    zeta = np.array([res["zeta"]], dtype=object)
    nmax = order + (hcs_order if weight == "hcs" else 0)
    tab = _exact_tables(nmax, hcs_order, dim)
    V1, V2, T1, T2 = (collision_moments_exact(f, s, p, nmax, hcs_order, dim)[None]
                      for f, s, p in (("vector", 1, order), ("vector", 2, order), ("tensor", 1, order - 1),
                                      ("tensor", 2, order - 1)))
    out = transport_galerkin(order, a_full, zeta, dim, weight, V1, V2, T1, T2, tab)
    forms = {q: out[q][0] for q in ("eta", "kappa", "mu")}
    forms["zeta"], forms["a2"] = res["zeta"], res["a"][2]
    return {q: sympy.factor(sympy.cancel(sympy.together(v))) for q, v in forms.items()}
