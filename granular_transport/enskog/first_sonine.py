r"""Dense (Enskog) first-Sonine transport coefficients from the project's own engine.

Prototype. The derivation is in ``docs/theory.md`` (Enskog); this module carries it out:

- the *kinetic* integral equations of the Enskog gas at fixed ``alpha`` are the dilute ones with
  the linearised collision operator and the cooling rate multiplied by the contact value
  ``chi``; their collision frequencies nu_eta*, nu_kappa*, the cooling rate zeta* and the HCS
  coefficient a2 are therefore taken from the dilute first-Sonine solution of the engine
  (:func:`granular_transport.api.transport` with ``method="first-sonine"``);
- the *sources* gain collisional-transfer terms, and the fluxes gain collisional-transfer parts.
  Both are moments of Gaussian-weighted polynomials over the pair velocities and the collision
  direction; :func:`transfer_integrals` evaluates them exactly (sympy, rational numbers times
  powers of pi) in d = 2 and d = 3 with the first-Sonine trial functions and the HCS to linear
  order in a2;
- :func:`enskog_closed_form` assembles the d-dimensional first-Sonine expressions of
  ``docs/theory.md`` (Enskog) in sympy; :func:`first_sonine` evaluates them numerically.

The hand-typed published 3D set (Garzó & Dufty 1999 as transcribed in MFIX) lives in
:mod:`granular_transport.enskog.gd99_first_sonine` and is used by the tests as an independent
check; nothing here is typed from it.

sympy is imported inside the functions only.
"""
from functools import lru_cache

import numpy as np

#: Quantities returned by :func:`first_sonine` and :func:`enskog_closed_form`.
ENSKOG_QUANTITIES = ("p", "zeta0", "zeta10", "zeta11", "zeta_U", "eta_k", "eta", "lambda", "kappa_k", "kappa", "mu_k", "mu")


def _check_dim(dim):
    from granular_transport.validate import check_dim

    return check_dim(dim)


@lru_cache(maxsize=None)
def gauss_tools(dim):
    """Polynomial ring QQ[x1_k, x2_k, G, g, alpha, a2] for the pair integrals (see :func:`pair_integral`)."""
    from sympy.polys.domains import QQ
    from sympy.polys.rings import ring

    names = [f"x1_{k}" for k in range(dim - 1)] + [f"x2_{k}" for k in range(dim - 1)] + ["G", "g", "alpha", "a2"]
    R, *gens = ring(",".join(names), QQ)
    perp1 = tuple(gens[: dim - 1])
    perp2 = tuple(gens[dim - 1: 2 * (dim - 1)])
    G, g, alpha, a2 = gens[2 * (dim - 1):]
    return R, alpha, a2, perp1, perp2, G, g


def _double_factorial(n):
    out = 1
    while n > 1:
        out *= n
        n -= 2
    return out


def pair_integral(dim, poly):
    r"""Exact value of :math:`\int dc_1 dc_2 \int d\hat\sigma\,\Theta(\hat\sigma\cdot g)\,\phi_M(c_1)\phi_M(c_2)\,P`.

    ``poly`` is a ring element P in the perpendicular components ``x1_k, x2_k`` of c1, c2, in
    ``G = (z1 + z2)/2`` and ``g = z1 - z2`` (the components along the collision direction, fixed
    to the last axis: the contracted integrand is rotation invariant, so the integral over the
    directions is |S^{d-1}| times the value at one direction), and in ``alpha, a2``. Theta
    restricts g > 0. Weights: each perpendicular component exp(-x^2)/sqrt(pi); (G, g):
    exp(-2 G^2 - g^2/2)/pi. Moments: <x^p> = (p-1)!!/2^(p/2); int exp(-2G^2) G^p dG =
    sqrt(pi/2) (p-1)!!/2^p; int_0^oo exp(-g^2/2) g^p dg = 2^((p-1)/2) ((p-1)/2)! (p odd) or
    sqrt(pi/2) (p-1)!! (p even).

    Returns a sympy expression in the symbols ``alpha``, ``a2``.
    """
    import sympy
    from fractions import Fraction

    n_perp = 2 * (dim - 1)
    odd, even = {}, {}
    for monom, coeff in poly.terms():
        pw_perp, pG, pg, pa, pb = monom[:n_perp], monom[n_perp], monom[n_perp + 1], monom[-2], monom[-1]
        if any(p % 2 for p in pw_perp) or pG % 2:
            continue
        val = Fraction(1)
        for p in pw_perp:
            val *= Fraction(_double_factorial(p - 1), 2 ** (p // 2))
        val *= Fraction(_double_factorial(pG - 1), 2**pG)  # times sqrt(pi/2)
        if pg % 2:
            val *= Fraction(2 ** ((pg - 1) // 2) * sympy.factorial((pg - 1) // 2))
            target = odd  # total factor sqrt(pi/2)
        else:
            val *= _double_factorial(pg - 1)
            target = even  # total factor pi/2
        key = (pa, pb)
        target[key] = target.get(key, Fraction(0)) + val * Fraction(int(coeff.numerator), int(coeff.denominator))
    alpha, a2 = sympy.symbols("alpha a2")

    def assemble(dct):
        return sum((sympy.Rational(v.numerator, v.denominator) * alpha**i * a2**j for (i, j), v in dct.items()),
                   sympy.Integer(0))

    sphere = 2 * sympy.pi ** sympy.Rational(dim, 2) / sympy.gamma(sympy.Rational(dim, 2))
    total = assemble(odd) * sympy.sqrt(sympy.pi / 2) + assemble(even) * sympy.pi / 2
    return sympy.expand(sphere * total / sympy.pi)


def linear_in_a2(expr, a2):
    """``expr`` truncated to first order in the symbol ``a2`` (the linear HCS of first Sonine)."""
    import sympy

    expr = sympy.expand(expr)
    return sympy.expand(expr.coeff(a2, 0) + a2 * expr.coeff(a2, 1))


@lru_cache(maxsize=None)
def transfer_integrals(dim):
    r"""Exact pair integrals that carry the collisional transfer (d = 2 or 3).

    All are linear in a2 (the HCS is phi_M [1 + a2 S_2(c^2)]); notation of ``docs/theory.md`` (Enskog) §5:

    - ``I_A``: source of the A (grad ln T) equation projected on c S_1(c^2), X = -1/2 d_c.(c phi);
    - ``I_B``: the same with X = phi (grad ln n);
    - ``I_C``: source of the C (grad U) equation, fully contracted with D_ij(c);
    - ``I_q``: collisional heat flux of a first-Sonine A or B (phi in particle 1, phi_M c S_1 in 2);
    - ``I_P``: collisional pressure tensor of a first-Sonine C;
    - ``I_T``: collisional heat flux of the grad T part of the HCS;
    - ``J2``: collisional pressure of the grad U part of the HCS (bulk viscosity);
    - ``J3``: cooling rate of the grad U part of the HCS (zeta_U);
    - ``I_p``: the zeroth-order collisional pressure, int Theta (sigma.g)^2 phi phi;
    - ``I_E``, ``L_E``, ``J_E``, ``J_PE``: the scalar (div U) part of f1 with the trial function
      phi_M S_2 -- transfer source, linearised collision integral, cooling rate, pressure;
    - ``I_zeta``, ``L_kappa``, ``L_eta``: dilute zeta*, nu_kappa*, nu_eta* (checks of the
      integrator against the engine); ``M_A``, ``M_B``: momentum moments of the transfer sources.

    Returns
    -------
    dict of sympy.Expr
        Expressions in the symbols ``alpha`` and ``a2`` (exact rationals and powers of pi).
    """
    dim = _check_dim(dim)
    import sympy
    from sympy.polys.domains import QQ

    R, alpha, a2, perp1, perp2, G, g = gauss_tools(dim)
    half = QQ(1, 2)
    d = R(dim)
    z1, z2 = G + g * half, G - g * half
    c1 = list(perp1) + [z1]
    c2 = list(perp2) + [z2]
    x1 = sum(c * c for c in c1)
    x2 = sum(c * c for c in c2)
    # post-collision velocity of particle 1 (sigma-hat = last axis, g.sigma = g > 0)
    c1p = list(perp1) + [z1 - (1 + alpha) * half * g]
    x1p = sum(c * c for c in c1p)

    def s2(x):  # S_2^{(d/2-1)}(x), normalised with S_k(0) = binom(k + nu, k)
        nu = QQ(dim, 2) - 1
        return (nu + 1) * (nu + 2) * half - (nu + 2) * x + x**2 * half

    def ds2(x):
        nu = QQ(dim, 2) - 1
        return -(nu + 2) + x

    def s1v(x):  # S_1^{(d/2)}(x)
        return QQ(dim, 2) + 1 - x

    def h(x):  # phi / phi_M
        return 1 + a2 * s2(x)

    def dh(x):
        return a2 * ds2(x)

    # X_A / phi_M = -1/2 d_c.(c phi) / phi_M = -1/2 [d h + 2 x (h' - h)]
    XA2 = -half * (d * h(x2) + 2 * x2 * (dh(x2) - h(x2)))
    # grad_c phi / phi_M = 2 c (h' - h)
    grad2 = [2 * c * (dh(x2) - h(x2)) for c in c2]
    sz = g  # sigma-hat . g (sigma-hat along the last axis)

    a2_sym = sympy.Symbol("a2")

    def integral(e):
        return linear_in_a2(pair_integral(dim, e), a2_sym)

    out = {}
    # heat-flux-type projection psi_i(c) = c_i S_1(c^2), contracted with sigma-hat_i
    dpsi = c1p[-1] * s1v(x1p) - c1[-1] * s1v(x1)
    out["I_A"] = integral(sz * h(x1) * XA2 * dpsi)
    out["I_B"] = integral(sz * h(x1) * h(x2) * dpsi)

    # viscosity: sum_ij sigma_j (-d_i phi(c2)) [D_ij(c1') - D_ij(c1)], sigma = last axis -> j = last
    def Dz(c, x, i):
        return c[i] * c[-1] - (x * QQ(1, dim) if i == dim - 1 else 0)

    dD = sum((-grad2[i]) * (Dz(c1p, x1p, i) - Dz(c1, x1, i)) for i in range(dim))
    out["I_C"] = integral(sz * h(x1) * dD)
    Gz = G
    out["I_q"] = integral(sz**2 * Gz * h(x1) * c2[-1] * s1v(x2))
    out["I_q_maxwell"] = integral(sz**2 * Gz * c2[-1] * s1v(x2))
    out["I_P"] = integral(sz**2 * h(x1) * (c2[-1] ** 2 - x2 * QQ(1, dim)))
    XA1 = -half * (d * h(x1) + 2 * x1 * (dh(x1) - h(x1)))
    out["I_T"] = integral(sz**2 * Gz * (h(x1) * XA2 - XA1 * h(x2)))
    out["J2"] = integral(sz**2 * h(x1) * grad2[-1])
    out["J3"] = integral(sz**3 * h(x1) * grad2[-1])
    out["I_p"] = integral(sz**2 * h(x1) * h(x2))
    # checks of the integrator against the engine (dilute quantities of docs/theory.md)
    out["I_zeta"] = integral(sz**3 * h(x1) * h(x2))

    def vec_s1(c, x):
        return [ci * s1v(x) for ci in c]

    p1p, p1, p2 = vec_s1(c1p, x1p), vec_s1(c1, x1), vec_s1(c2, x2)
    out["L_kappa"] = integral(sz * sum((p1p[i] - p1[i]) * (h(x1) * p2[i] + p1[i] * h(x2)) for i in range(dim)))

    def dten(c, x):
        return [[c[i] * c[j] - (x * QQ(1, dim) if i == j else 0) for j in range(dim)] for i in range(dim)]

    D1p, D1, D2 = dten(c1p, x1p), dten(c1, x1), dten(c2, x2)
    out["L_eta"] = integral(sz * sum((D1p[i][j] - D1[i][j]) * (h(x1) * D2[i][j] + D1[i][j] * h(x2))
                                     for i in range(dim) for j in range(dim)))
    # scalar (div U) part of f1, trial phi_M S_2: transfer source, collision integral, its
    # contribution to the cooling rate (zeta11) and to the collisional pressure (bulk viscosity)
    dS2 = s2(x1p) - s2(x1)
    out["I_E"] = integral(sz * h(x1) * (-grad2[-1]) * dS2)
    out["L_E"] = integral(sz * dS2 * (h(x1) * s2(x2) + s2(x1) * h(x2)))
    out["J_E"] = integral(sz**3 * h(x1) * s2(x2))
    out["J_PE"] = integral(sz**2 * h(x1) * s2(x2))
    # solubility checks: momentum moment of the transfer sources (psi = c along sigma-hat)
    dmom = c1p[-1] - c1[-1]
    out["M_A"] = integral(sz * h(x1) * XA2 * dmom)
    out["M_B"] = integral(sz * h(x1) * h(x2) * dmom)
    return out


def packing_constants(dim):
    r"""Exact constants of ``docs/theory.md`` (Enskog) §1.

    Parameters
    ----------
    dim : {2, 3}
        Dimension.

    Returns
    -------
    tuple of sympy.Expr
        :math:`n\sigma^d/\phi = 2^{d-1} d\,\Gamma(d/2)/\pi^{d/2}` [-] and
        :math:`\kappa_d = n\sigma^{d-1}v_0/\nu_0 = (d+2)\Gamma(d/2)/(4\sqrt2\,\pi^{(d-1)/2})` [-].
    """
    import sympy

    d = sympy.Integer(dim)
    n_sigma_d = 2 ** (d - 1) * d * sympy.gamma(d / 2) / sympy.pi ** (d / 2)
    kappa_d = (d + 2) * sympy.gamma(d / 2) / (4 * sympy.sqrt(2) * sympy.pi ** ((d - 1) / 2))
    return n_sigma_d, kappa_d


@lru_cache(maxsize=None)
def enskog_closed_form(dim=3):
    r"""d-dimensional first-Sonine Enskog coefficients as sympy expressions (docs/theory.md, Enskog §6).

    Parameters
    ----------
    dim : {2, 3}
        Dimension.

    Returns
    -------
    dict of sympy.Expr
        Keys :data:`ENSKOG_QUANTITIES` plus ``"nu_eta"``, ``"nu_kappa"``; expressions in the
        symbols ``alpha, a2, phi, chi, dchi`` (dchi = d chi / d phi) and the dilute first-Sonine
        symbols ``nu_eta_dil, nu_kappa_dil, zeta_dil`` (units of docs/theory.md).
    """
    import sympy

    dim = _check_dim(dim)
    T = transfer_integrals(dim)
    alpha, a2 = sympy.symbols("alpha a2")
    phi, chi, dchi = sympy.symbols("phi chi dchi")
    nu_eta_dil, nu_kappa_dil, zeta_dil = sympy.symbols("nu_eta_dil nu_kappa_dil zeta_dil")
    d = sympy.Integer(dim)
    nsd, kd = packing_constants(dim)
    ns = nsd * phi  # n sigma^d
    D = dchi / chi  # d ln chi / d phi: docs/theory.md, Enskog section 4

    def lin(e):
        return linear_in_a2(sympy.expand(e), a2)

    p = sympy.simplify(1 + ns * chi * (1 + alpha) * T["I_p"] / (2 * d))
    zeta0 = chi * zeta_dil
    nu_eta = chi * nu_eta_dil
    nu_kappa = chi * nu_kappa_dil
    # kinetic sources
    N_A = 1 + 2 * a2 + lin(4 / (d * (d + 2)) * ns * chi * T["I_A"])
    N_B = a2 + (1 + phi * D / 2) * lin(4 / (d * (d + 2)) * ns * chi * T["I_B"])
    N_C = 1 - 2 * ns * chi * T["I_C"] / ((d + 2) * (d - 1))
    N_C = lin(N_C)
    eta_k = N_C / (nu_eta - zeta0 / 2)
    kappa_k = (d - 1) / d * N_A / (nu_kappa - 2 * zeta0)
    mu_k = ((d - 1) / d * N_B + (1 + phi * D) * zeta0 * kappa_k) / (nu_kappa - sympy.Rational(3, 2) * zeta0)
    # collisional-transfer factors
    c_q = sympy.simplify(-4 * (1 + alpha) * ns * chi * T["I_q_maxwell"] / (d * (d + 2)))
    c_eta = sympy.simplify(2 * (1 + alpha) * ns * chi * T["I_P"].subs(a2, 0) / ((d + 2) * (d - 1)))
    lam = lin((1 + alpha) * chi * ns**2 * T["J2"] / (2 * d**2 * kd))
    kappa_c2 = lin(-(1 + alpha) * (d - 1) * chi * ns**2 * T["I_T"] / (d**2 * (d + 2) * kd))
    zeta10 = lin(-(1 - alpha**2) * ns * chi * T["J3"] / (2 * d**2))
    # scalar part E* = e phi_M S_2 of f1 (docs/theory.md, Enskog section 7): e [chi nu_E <S2^2> + zeta0 P_zeta]
    #   = [(2/d)(p* - 1) + zeta_U] <S2 | T d_T f0> + n sigma^d chi I_E / d,  zeta11 = (1-alpha^2) chi kappa_d e J_E / d
    x = sympy.Symbol("x", positive=True)
    nu_s = d / 2 - 1
    S2x = (nu_s + 1) * (nu_s + 2) / 2 - (nu_s + 2) * x + x**2 / 2

    def mom(f):  # Maxwellian average of f(x = c^2)
        return sympy.integrate(x ** (d / 2 - 1) * sympy.exp(-x) * f, (x, 0, sympy.oo)) / sympy.gamma(d / 2)

    S2sq = mom(S2x**2)
    P_zeta = (-mom(2 * x * sympy.diff(S2x, x) * S2x) + S2sq) / 2
    lhs_E = -kd * chi * T["L_E"] + zeta0 * P_zeta
    src_T = d * (d + 2) * a2 / 4  # <S2 | T d_T f0> with the HCS phi
    feed = (1 - alpha**2) * chi * kd * T["J_E"] / d  # zeta11 = feed * e
    e = ((2 / d * (p - 1) + zeta10) * src_T + ns * chi * T["I_E"] / d) / (lhs_E - feed * src_T)
    zeta11 = feed * e
    return {
        "p": p, "zeta0": zeta0, "zeta10": sympy.simplify(zeta10), "zeta11": zeta11, "zeta_U": zeta10 + zeta11,
        "e_scalar": e, "nu_eta": nu_eta, "nu_kappa": nu_kappa,
        "N_A": sympy.simplify(N_A), "N_B": N_B, "N_C": sympy.simplify(N_C), "c_q": c_q, "c_eta": c_eta,
        "eta_k": eta_k, "eta": eta_k * (1 + c_eta) + d / (d + 2) * lam, "lambda": sympy.simplify(lam),
        "kappa_k": kappa_k, "kappa": kappa_k * (1 + c_q) + sympy.simplify(kappa_c2),
        "mu_k": mu_k, "mu": mu_k * (1 + c_q),
    }


@lru_cache(maxsize=None)
def _numeric(dim):
    import sympy

    E = enskog_closed_form(dim)
    args = sympy.symbols("alpha a2 phi chi dchi nu_eta_dil nu_kappa_dil zeta_dil")
    return {k: sympy.lambdify(args, E[k], "numpy") for k in ENSKOG_QUANTITIES}


def _dilute_first_sonine(alpha, dim):
    """a2, zeta*, nu_eta*, nu_kappa* of the dilute first-Sonine closed forms at ``alpha`` (arrays).

    From the shipped closed forms (:func:`granular_transport.symbolic.shipped.evaluate`, the values of
    ``transport(alpha, method="first-sonine")``), with nu_eta* = 1/eta* + zeta*/2 and
    nu_kappa* = ((d-1)/d)(1 + 2 a2)/kappa* + 2 zeta*.
    """
    from granular_transport.symbolic.shipped import evaluate

    alpha = np.asarray(alpha, dtype=float)
    v = evaluate(alpha.ravel(), "first-sonine", dim, ("eta", "kappa", "zeta", "a2"))
    a2, zeta = v["a2"].reshape(alpha.shape), v["zeta"].reshape(alpha.shape)
    nu_eta = 1 / v["eta"].reshape(alpha.shape) + zeta / 2
    nu_kappa = (dim - 1) / dim * (1 + 2 * a2) / v["kappa"].reshape(alpha.shape) + 2 * zeta
    return a2, zeta, nu_eta, nu_kappa


def first_sonine(alpha, phi, dim=3, chi=None, dlnchi_dphi=None):
    r"""Enskog first-Sonine coefficients from the dilute engine plus the collisional transfer.

    Parameters
    ----------
    alpha : float or array_like
        Restitution coefficient [-], 0 <= alpha <= 1.
    phi : float
        Packing fraction [-] (d = 3: pi n sigma^3/6; d = 2: pi n sigma^2/4).
    dim : {2, 3}
        Dimension.
    chi : str, float or callable, optional
        Contact value, resolved by :func:`granular_transport.enskog.chi.contact_value`; default
        ``"carnahan-starling"`` (d = 3) or ``"henderson"`` (d = 2).
    dlnchi_dphi : float, optional
        Required with a float ``chi``.

    Returns
    -------
    dict
        ``p`` (p/(nT)), ``zeta0`` (zeta0/nu0), ``zeta_U`` = ``zeta10`` + ``zeta11`` (zeta =
        zeta0 + zeta_U div U; transfer part and kinetic part, the latter from the scalar part of
        f1 with the trial function phi_M S_2), ``eta_k``, ``eta`` (eta/eta0), ``lambda`` (bulk
        viscosity/eta0), ``kappa_k``, ``kappa`` (kappa/kappa0), ``mu_k``, ``mu``
        (n mu/(T kappa0)), all [-]; plus ``a2``, ``chi``, ``dlnchi_dphi``.

    Notes
    -----
    The kinetic equations at fixed alpha are the dilute ones with L and zeta scaled by chi, so
    nu_eta*, nu_kappa*, zeta* and a2 are the dilute first-Sonine values (:func:`_dilute_first_sonine`). The transfer terms are the exact integrals
    of :func:`transfer_integrals` (linear in a2).
    """
    from granular_transport.enskog.chi import contact_value

    dim = _check_dim(dim)
    if chi is None:
        chi = "carnahan-starling" if dim == 3 else "henderson"
    cv = contact_value(chi, phi, dim, dlnchi_dphi=dlnchi_dphi)
    a2, zeta, nu_eta, nu_kappa = _dilute_first_sonine(alpha, dim)
    funcs = _numeric(dim)
    alpha_arr = np.asarray(alpha, dtype=float)
    out = {k: f(alpha_arr, a2, float(phi), cv.chi, cv.dchi_dphi, nu_eta, nu_kappa, zeta) * np.ones_like(alpha_arr)
           for k, f in funcs.items()}
    out.update(a2=a2, chi=cv.chi, dlnchi_dphi=cv.dlnchi_dphi)
    return out


@lru_cache(maxsize=None)
def response_closed_form(dim=3):
    r"""The first-Sonine dense response (:mod:`granular_transport.enskog.response`) as sympy expressions.

    The same derivation as :func:`enskog_closed_form`, split by the powers of phi*chi and phi D
    (docs/theory.md (Enskog), "Any order: the response decomposition"): with the dilute first-Sonine
    :math:`\nu_\eta^*, \nu_\kappa^*, \zeta^*` and :math:`\Delta_A = \nu_\kappa^* - 2\zeta^*`,
    :math:`\Delta_B = \nu_\kappa^* - \tfrac32\zeta^*`, :math:`\Delta_C = \nu_\eta^* - \tfrac12\zeta^*`:
    :math:`\kappa_0 = \frac{d-1}{d}(1+2a_2)/\Delta_A`, :math:`\kappa_1 = \frac{d-1}{d}\frac{4}{d(d+2)}\frac{n\sigma^d}{\phi}I_A/\Delta_A`,
    :math:`\mu_0 = [\frac{d-1}{d}a_2 + \zeta^*\kappa_0]/\Delta_B`, :math:`\mu_a = \zeta^*\kappa_0/\Delta_B`,
    :math:`\mu_b = \zeta^*\kappa_1/\Delta_B`, :math:`\mu_c = \frac{d-1}{d}\frac{4}{d(d+2)}\frac{n\sigma^d}{\phi}I_B/\Delta_B`,
    :math:`\eta_0 = 1/\Delta_C`, :math:`\eta_1 = -\frac{2}{(d+2)(d-1)}\frac{n\sigma^d}{\phi}I_C/\Delta_C`;
    the collisional fluxes are the first-Sonine factors ``c_q``, ``c_eta`` (per unit phi*chi) times
    the kinetic pieces, and ``kc``, ``lc``, ``z10``, ``z11`` the HCS terms per unit phi^2 chi or phi chi.

    Returns
    -------
    dict of sympy.Expr
        :data:`granular_transport.enskog.response.RESPONSE_NAMES` (except ``zeta``, ``a2``) in the
        symbols ``alpha, a2, nu_eta_dil, nu_kappa_dil, zeta_dil``.
    """
    import sympy

    dim = _check_dim(dim)
    E = enskog_closed_form(dim)
    T = transfer_integrals(dim)
    alpha, a2, phi, chi, dchi = sympy.symbols("alpha a2 phi chi dchi")
    nu_eta, nu_kappa, zeta = sympy.symbols("nu_eta_dil nu_kappa_dil zeta_dil")
    d = sympy.Integer(dim)
    nsd, _ = packing_constants(dim)

    def lin(e):
        return linear_in_a2(sympy.expand(e), a2)

    dA, dB, dC = nu_kappa - 2 * zeta, nu_kappa - sympy.Rational(3, 2) * zeta, nu_eta - zeta / 2
    kappa0 = (d - 1) / d * (1 + 2 * a2) / dA
    kappa1 = (d - 1) / d * lin(4 / (d * (d + 2)) * nsd * T["I_A"]) / dA
    eta0 = 1 / dC
    eta1 = lin(-2 * nsd * T["I_C"] / ((d + 2) * (d - 1))) / dC
    mu = {"mu0": ((d - 1) / d * a2 + zeta * kappa0) / dB, "mu_a": zeta * kappa0 / dB, "mu_b": zeta * kappa1 / dB,
          "mu_c": (d - 1) / d * lin(4 / (d * (d + 2)) * nsd * T["I_B"]) / dB}
    unit = {phi: 1, chi: 1}
    cq = sympy.simplify(E["c_q"].subs(unit))
    ceta = sympy.simplify(E["c_eta"].subs(unit))
    out = {"kappa0": kappa0, "kappa1": kappa1, "tq0": cq * kappa0, "tq1": cq * kappa1,
           "eta0": eta0, "eta1": eta1, "tp0": ceta * eta0, "tp1": ceta * eta1, **mu,
           "tB0": cq * mu["mu0"], "tBa": cq * mu["mu_a"], "tBb": cq * mu["mu_b"], "tBc": cq * mu["mu_c"],
           "kc": sympy.simplify((E["kappa"] - E["kappa_k"] * (1 + E["c_q"])).subs(unit)),
           "lc": sympy.simplify(E["lambda"].subs(unit)),
           "z10": sympy.simplify(E["zeta10"].subs(unit))}
    # zeta11 = phi chi z11 with z11 independent of phi, chi (docs/theory.md, Enskog section 7)
    z11 = sympy.simplify(E["zeta11"].subs({dchi: 0}) / (phi * chi))
    if z11.has(phi) or z11.has(chi):  # pragma: no cover - a derivation error
        raise AssertionError("zeta11 / (phi chi) depends on phi or chi")
    out["z11"] = z11
    return out


@lru_cache(maxsize=None)
def _response_numeric(dim):
    import sympy

    E = response_closed_form(dim)
    args = sympy.symbols("alpha a2 nu_eta_dil nu_kappa_dil zeta_dil")
    return {k: sympy.lambdify(args, e, "numpy") for k, e in E.items()}


def first_sonine_response(alpha, dim=3):
    """The first-Sonine dense response at ``alpha`` (numpy arrays; :func:`response_closed_form`).

    The dilute pieces nu_eta*, nu_kappa*, zeta*, a2 come from the package's dilute first-Sonine
    method, as in :func:`first_sonine`.
    """
    dim = _check_dim(dim)
    alpha = np.asarray(alpha, dtype=float)
    a2, zeta, nu_eta, nu_kappa = _dilute_first_sonine(alpha, dim)
    out = {k: f(alpha, a2, nu_eta, nu_kappa, zeta) * np.ones_like(alpha) for k, f in _response_numeric(dim).items()}
    out.update(zeta=zeta * np.ones_like(alpha), a2=a2 * np.ones_like(alpha))
    return out
