r"""Dense-gas (Enskog) coefficients as sympy expressions in alpha, phi, chi and d ln chi/d phi.

For a CFD code the variables are the restitution coefficient :math:`\alpha`, the solid (packing)
fraction :math:`\phi` and the code's own contact value :math:`\chi(\phi)` with
:math:`D = \partial\ln\chi/\partial\phi`, passed in as two more numbers; the symbols are
``alpha, phi, chi, dlnchi_dphi``.  Units: those of ``docs/theory.md`` (Enskog) §1 (the dilute elastic gas at
the same n and T): p* = p/(nT), zeta0* = zeta0/nu0, zeta_U (zeta = zeta0 + zeta_U div U) [-],
eta* = eta/eta0, lambda* = lambda/eta0 (bulk viscosity), kappa* = kappa/kappa0,
mu* = n mu/(T kappa0), and the kinetic parts eta_k*, kappa_k*, mu_k*.

- :func:`combine_expression` -- the response decomposition of ``docs/theory.md`` (Enskog) §11
  (:func:`granular_transport.enskog.response.combine`) with the response entries, functions of
  alpha alone, left as symbols named like :data:`granular_transport.enskog.response.RESPONSE_NAMES`
  (:data:`ENTRIES`: all of them but a2, which enters only through the others):

  .. math::
      x = \phi\chi,\quad
      \kappa^* = \frac{\kappa_0 + x\kappa_1}{\chi} + \phi(t_{q0} + xt_{q1}) + \phi x k_c,\quad
      \mu^* = \frac{\mu_0 + \phi D\mu_a + x(1+\phi D)\mu_b + x(1+\tfrac12\phi D)\mu_c}{\chi}
      + \phi[t_{B0} + \phi Dt_{Ba} + x(1+\phi D)t_{Bb} + x(1+\tfrac12\phi D)t_{Bc}],

  .. math::
      \eta^* = \frac{\eta_0 + x\eta_1}{\chi} + \phi(t_{p0} + xt_{p1}) + \tfrac{d}{d+2}\lambda^*,\quad
      \lambda^* = \phi x\,l_c,\quad p^* = 1 + 2^{d-2}(1+\alpha)x,\quad \zeta_0^* = \chi\zeta^*,\quad
      \zeta_U = x(z_{10} + z_{11});

- :func:`converged_entry` -- one entry of the shipped converged dense response as a Chebyshev
  series in alpha (the dilute entries zeta, kappa0, mu0, eta0 from
  :mod:`granular_transport.symbolic.converged`, the others from
  :mod:`granular_transport.symbolic.dense_converged`), and :func:`entry_series` its coefficients and
  certificate for the code generators;
- :func:`dense_closed_form` -- a dense coefficient of the ``first-sonine`` method (exact: the
  closed forms of ``docs/theory.md`` (Enskog) §6, :func:`granular_transport.enskog.first_sonine.enskog_closed_form`,
  with the dilute first-Sonine a2, nu_eta*, nu_kappa*, zeta* of
  :func:`granular_transport.symbolic.closed_forms.closed_form` inserted) or of the ``converged``
  method (:func:`combine_expression` with every entry replaced by its series).

sympy is imported inside the functions only.
"""
from functools import lru_cache

#: The dense quantities (the keys of :func:`granular_transport.enskog.response.combine`).
QUANTITIES = ("p", "zeta0", "zeta_U", "eta_k", "eta", "lambda", "kappa_k", "kappa", "mu_k", "mu")
#: Methods with dense closed forms.
METHODS = ("first-sonine", "converged")
#: The variables of every dense expression, in the order of the generated functions' arguments.
VARIABLES = ("alpha", "phi", "chi", "dlnchi_dphi")
#: The response entries that :func:`combine_expression` uses (all of
#: :data:`granular_transport.enskog.response.RESPONSE_NAMES` but ``a2``), in that order.
ENTRIES = ("zeta", "kappa0", "kappa1", "tq0", "tq1", "mu0", "mu_a", "mu_b", "mu_c", "tB0", "tBa", "tBb", "tBc",
           "eta0", "eta1", "tp0", "tp1", "kc", "lc", "z10", "z11")
#: What each quantity is, in the units of docs/theory.md, Enskog §1.
DESCRIPTIONS = {
    "p": "pressure p* = p/(n T)",
    "zeta0": "cooling rate zeta0* = zeta0/nu0",
    "zeta_U": "first-order cooling-rate coefficient zeta_U (zeta = zeta0 + zeta_U div U), dimensionless",
    "eta_k": "kinetic part of the shear viscosity, eta_k* = eta_k/eta0",
    "eta": "shear viscosity eta* = eta/eta0",
    "lambda": "bulk viscosity lambda* = lambda/eta0",
    "kappa_k": "kinetic part of the thermal conductivity, kappa_k* = kappa_k/kappa0",
    "kappa": "thermal conductivity kappa* = kappa/kappa0",
    "mu_k": "kinetic part of the density-gradient heat coefficient, mu_k* = n mu_k/(T kappa0)",
    "mu": "density-gradient heat coefficient mu* = n mu/(T kappa0)",
}


def _check(quantity, dim):
    from granular_transport.validate import check_choice, check_dim

    return check_choice(quantity, "quantity", QUANTITIES), check_dim(dim)


def combine_expression(quantity, dim=3):
    r"""A dense coefficient in terms of the response entries (module docstring; docs/theory.md, Enskog §11).

    Parameters
    ----------
    quantity : {"p", "zeta0", "zeta_U", "eta_k", "eta", "lambda", "kappa_k", "kappa", "mu_k", "mu"}
        Dense quantity (units of docs/theory.md, Enskog §1).
    dim : {2, 3}
        Dimension.

    Returns
    -------
    sympy.Expr
        In the symbols ``alpha, phi, chi, dlnchi_dphi`` and the entry symbols of :data:`ENTRIES`
        (``zeta`` is the dilute zeta*).
    """
    import sympy

    quantity, dim = _check(quantity, dim)
    alpha, phi, chi, D = sympy.symbols(VARIABLES)
    r = {k: sympy.Symbol(k) for k in ENTRIES}
    x, pD, half = phi * chi, phi * D, sympy.Rational(1, 2)
    lam = phi * x * r["lc"]
    eta_k = (r["eta0"] + x * r["eta1"]) / chi
    kappa_k = (r["kappa0"] + x * r["kappa1"]) / chi
    mu_k = (r["mu0"] + pD * r["mu_a"] + x * (1 + pD) * r["mu_b"] + x * (1 + half * pD) * r["mu_c"]) / chi
    forms = {
        "p": 1 + 2 ** (dim - 2) * (1 + alpha) * x,
        "zeta0": chi * r["zeta"],
        "zeta_U": x * (r["z10"] + r["z11"]),
        "eta_k": eta_k,
        "eta": eta_k + phi * (r["tp0"] + x * r["tp1"]) + sympy.Rational(dim, dim + 2) * lam,
        "lambda": lam,
        "kappa_k": kappa_k,
        "kappa": kappa_k + phi * (r["tq0"] + x * r["tq1"]) + phi * x * r["kc"],
        "mu_k": mu_k,
        "mu": mu_k + phi * (r["tB0"] + pD * r["tBa"] + x * (1 + pD) * r["tBb"] + x * (1 + half * pD) * r["tBc"]),
    }
    return forms[quantity]


def entries(quantity, dim=3):
    """The names of the response entries that ``quantity`` needs (a tuple in :data:`ENTRIES` order)."""
    used = {s.name for s in combine_expression(quantity, dim).free_symbols}
    return tuple(k for k in ENTRIES if k in used)


def entry_series(entry, dim=3):
    """One entry of the shipped converged dense response: its series and its certified error.

    Parameters
    ----------
    entry : str
        One of :data:`ENTRIES`.
    dim : {2, 3}
        Dimension.

    Returns
    -------
    dict
        ``coef`` (list of float: the Chebyshev coefficients in t = 2 alpha - 1), ``factor`` and
        ``offset`` (the entry is offset + f(alpha) sum_k coef[k] T_k(t), f = 1, 1 - alpha or
        1 - alpha^2), ``certificate`` (largest deviation from fresh radial solves, absolute),
        ``error`` (largest error bound the library uses for it over [0, 1]: certificate + the radial
        solver's own error estimate, per alpha bin), ``source`` (a few words on where it comes from).

    Raises
    ------
    granular_transport.symbolic.dense_converged.DenseDataError
        If the dense data file is missing, unreadable or lacks the entry.
    """
    import numpy as np

    from granular_transport.symbolic import converged, dense_converged
    from granular_transport.validate import check_choice, check_dim

    entry = check_choice(entry, "entry", ENTRIES)
    dim = check_dim(dim)
    if entry in dense_converged.DILUTE:
        q = dense_converged.DILUTE[entry]
        rep = converged.representation(dim)
        j = converged.QUANTITIES.index(q)
        return {"coef": [float(c) for c in rep.C[:rep.degree[q] + 1, j]], "factor": rep.factor[j],
                "offset": float(rep.offset[j]), "certificate": float(rep.certificate[q]["max_abs"]),
                "error": float(rep.err_bins[:, j].max()), "source": f"dilute converged {q}"}
    ent = dense_converged.data()["dims"][str(dim)].get(entry)
    if ent is None:
        raise dense_converged.DenseDataError(f"{dense_converged.DATA_FILE}: d = {dim} lacks the entry {entry}; "
                                             f"regenerate it with `{dense_converged.REGENERATE}`")
    return {"coef": [float(c) for c in ent["coef"]], "factor": "1", "offset": 0.0,
            "certificate": float(ent["certificate"]["max_abs"]),
            "error": float(np.max(np.add(ent["certificate"]["bins_abs"], ent["solver_err_bins"]))),
            "source": "dense converged series"}


def converged_entry(entry, dim=3):
    """One entry of the converged dense response as a sympy expression in ``alpha``
    (:func:`entry_series` written by :func:`granular_transport.symbolic.converged.chebyshev_expression`)."""
    from granular_transport.symbolic.converged import chebyshev_expression

    s = entry_series(entry, dim)
    return chebyshev_expression(s["coef"], s["factor"], s["offset"])


@lru_cache(maxsize=None)
def _first_sonine(quantity, dim):
    import sympy

    from granular_transport.enskog.first_sonine import enskog_closed_form
    from granular_transport.symbolic.closed_forms import closed_form

    E = enskog_closed_form(dim)
    phi, chi, dchi = sympy.symbols("phi chi dchi")
    dilute = {sympy.Symbol("a2"): "a2", sympy.Symbol("nu_eta_dil"): "nu_eta",
              sympy.Symbol("nu_kappa_dil"): "nu_kappa", sympy.Symbol("zeta_dil"): "zeta"}
    expr = E[quantity].subs(dchi, chi * sympy.Symbol("dlnchi_dphi"))
    expr = expr.xreplace({s: closed_form(q, method="first-sonine", dim=dim) for s, q in dilute.items()})
    # zeta_U and lambda* are phi chi and phi^2 chi times a function of alpha (docs/theory.md (Enskog) sections 6, 7):
    # written as one factored rational function of alpha (which also cancels the sqrt(2 pi) pairs of zeta_U)
    power = {"zeta_U": phi * chi, "lambda": phi ** 2 * chi}.get(quantity)
    if power is not None:
        expr = power * sympy.factor(sympy.cancel(expr / power))
    return expr


def dense_closed_form(quantity, method="first-sonine", dim=3):
    r"""A dense-gas (Enskog) coefficient as a sympy expression in ``alpha, phi, chi, dlnchi_dphi``.

    Parameters
    ----------
    quantity : {"p", "zeta0", "zeta_U", "eta_k", "eta", "lambda", "kappa_k", "kappa", "mu_k", "mu"}
        Dense quantity, reduced as in docs/theory.md, Enskog §1 (:data:`DESCRIPTIONS`).
    method : {"first-sonine", "converged"}
        ``first-sonine``: the exact closed form of docs/theory.md, Enskog §6 (rational in alpha, phi, chi and
        dlnchi_dphi, with pi in lambda* and kappa*), the dilute a2, nu_eta*, nu_kappa*, zeta* being
        the package's own first-Sonine closed forms; ``converged``: :func:`combine_expression` with
        each response entry replaced by its certified Chebyshev series (Float coefficients,
        unevaluated ``chebyshevt``; evaluate in 30 digits, e.g. ``sympy.lambdify(symbols, expr,
        "mpmath")`` under ``mpmath.workdps(30)``: 15-digit floats lose digits to cancellation at
        high degree).  :mod:`granular_transport.io.dense_code` writes the same as Python, C or
        Fortran functions.
    dim : {2, 3}
        Dimension.

    Returns
    -------
    sympy.Expr
        ``phi`` is the solid fraction (d = 3: pi n sigma^3/6, d = 2: pi n sigma^2/4), ``chi`` the
        contact value at phi and ``dlnchi_dphi`` = d ln chi/d phi, for any chi model.
    """
    import sympy

    from granular_transport.validate import check_choice

    quantity, dim = _check(quantity, dim)
    method = check_choice(method, "method (dense gas)", METHODS)
    if method == "first-sonine":
        return _first_sonine(quantity, dim)
    return combine_expression(quantity, dim).xreplace({sympy.Symbol(k): converged_entry(k, dim)
                                                       for k in entries(quantity, dim)})
