r"""The public face: input checked once, dispatched to a registered method, one convergence policy.

:func:`transport` and :func:`hcs` validate alpha, dim, the method name and its options (each method
declares them, :mod:`granular_transport.solvers`), call the method's ``solve_transport`` /
``solve_hcs`` on a flat array, judge the returned :class:`~granular_transport.estimate.Estimate`
with :func:`granular_transport.estimate.converged`, warn where a value is not converged, and shape
the result.  ``transport(..., tol=...)`` hands over to :mod:`granular_transport.selection`.

Reduced units (``docs/theory.md``): :math:`\eta^* = \eta/\eta_0`, :math:`\kappa^* = \kappa/\kappa_0`,
:math:`\mu^* = n\mu/(T\kappa_0)`, :math:`\zeta^* = \zeta/\nu_0` with
:math:`\eta_0 = \frac{d+2}{8}\Gamma(d/2)\pi^{-(d-1)/2}\sigma^{1-d}(mT)^{1/2}`,
:math:`\kappa_0 = \frac{d(d+2)}{2(d-1)}\eta_0/m`, :math:`\nu_0 = nT/\eta_0`.
"""
import numpy as np

from granular_transport.version import __version__
from granular_transport.estimate import check_tolerances, converged
from granular_transport.results import (HCS_QUANTITIES, TRANSPORT_QUANTITIES, UNITS, HCSResult, diagnostics_of,
                                        shaped, transport_result, warn_not_converged)
__all__ = ["closed_form", "hcs", "method_options", "methods", "transport"]
from granular_transport.validate import check_alpha, check_bool, check_dim

#: Default method of :func:`transport`.
DEFAULT_METHOD = "converged"
#: Default method of :func:`hcs`.
DEFAULT_HCS_METHOD = "converged"
#: Default convergence thresholds: relative accuracy and absolute floor.
RTOL = 1e-2
ATOL = 1e-4

HCS_UNITS = {
    "a_k": "dimensionless Sonine coefficients of phi/phi_M",
    "zeta": UNITS["zeta"] + ", eta0 = ((d+2)/8) Gamma(d/2) pi^{-(d-1)/2} sigma^{1-d} (m T)^{1/2}",
}


def closed_form(quantity, method="first-sonine", dim=3):
    """Closed form of ``quantity`` as a sympy expression in ``alpha``: exact rational functions for
    ``first-sonine`` and ``modified-sonine``, the certified Chebyshev series for ``converged``.

    See :func:`granular_transport.symbolic.closed_forms.closed_form` for the parameters (loaded on
    first use, with sympy).

    Examples
    --------
    >>> from granular_transport import closed_form
    >>> closed_form("zeta", "first-sonine", dim=3).subs("alpha", 1)
    0
    """
    from granular_transport.symbolic.closed_forms import closed_form as exact

    return exact(quantity, method=method, dim=dim)


def methods(kind=None):
    """Available methods with a one-line description, from the registry.

    Parameters
    ----------
    kind : {None, "transport", "hcs"}
        Only the methods that compute this (default: all).

    Returns
    -------
    dict
        ``{name: one-line description}``.

    Examples
    --------
    >>> from granular_transport import methods
    >>> sorted(methods())
    ['converged', 'first-sonine', 'modified-sonine', 'radial', 'sonine']
    """
    from granular_transport import solvers

    if kind is not None and kind not in ("transport", "hcs"):
        raise ValueError(f"kind must be None, 'transport' or 'hcs'; got {kind!r}")
    return {n: solvers.REGISTRY[n].description for n in solvers.names(kind)}


def method_options(method, kind="transport"):
    """The options a method takes, from its own declaration in the registry.

    Parameters
    ----------
    method : str
        A name from :func:`methods`.
    kind : {"transport", "hcs"}
        The computation whose options are wanted.

    Returns
    -------
    dict
        ``{option name: "name (allowed values; default ...): description"}``.

    Examples
    --------
    >>> from granular_transport import method_options
    >>> list(method_options("radial"))
    ['level']
    """
    from granular_transport import solvers

    m = solvers.get(method, kind)
    return {o.name: o.describe() for o in getattr(m, kind + "_options")}


def check_quantities(quantities):
    """The requested quantities as a tuple drawn from eta, kappa, mu, zeta, a2 (default: eta, kappa, mu)."""
    allowed = TRANSPORT_QUANTITIES + HCS_QUANTITIES
    if quantities is None:
        return TRANSPORT_QUANTITIES
    if isinstance(quantities, str):
        quantities = [q.strip() for q in quantities.split(",") if q.strip()]
    try:
        quantities = list(quantities)
    except TypeError:
        raise ValueError(f"quantities must be a sequence of names from {', '.join(allowed)}; got {quantities!r}") \
            from None
    if not quantities:
        raise ValueError(f"quantities must name at least one of {', '.join(allowed)}")
    for q in quantities:
        if not isinstance(q, str) or q not in allowed:
            raise ValueError(f"quantities must be drawn from {', '.join(allowed)}; got {q!r}")
    return tuple(q for q in allowed if q in quantities)


def _warn(est, conv, judged):
    bad_any = np.zeros(est.alpha.shape, dtype=bool)
    for q in judged:
        bad_any |= ~conv[q]
    if not bad_any.any():
        return
    bad = [q for q in judged if not np.all(conv[q])]
    idx = np.flatnonzero(bad_any)[0]
    reason = est.diagnostics["reasons"][idx]
    warn_not_converged(
        f"{est.label}, dim={est.dim}: {', '.join(bad)} not converged for {np.count_nonzero(bad_any)} alpha "
        f"value(s), e.g. alpha={est.alpha[idx]:.6g} (" + ", ".join(
            f"{q}={est.values[q][idx]:.6g} +- {est.errors[q][idx]:.2g}" for q in bad) + ")"
        + (f"; solver check failed: {reason}" if reason else "") + "; see the *_err attributes and diagnostics",
        stacklevel=4)


def _default_scalar(alpha, dim):
    """``transport(alpha, dim)`` for one Python float with every other argument at its default, in
    Python floats (microseconds instead of the array path's tens of microseconds); None where the
    array path must answer (bad input, or a value that is not converged and must warn).  The
    result equals the array path's (``tests/test_registry.py``)."""
    if not (0.0 <= alpha <= 1.0) or dim not in (2, 3):
        return None
    from granular_transport import solvers
    from granular_transport.results import TransportResult
    from granular_transport.solvers.converged import ERROR_ESTIMATE
    from granular_transport.symbolic.converged import representation, version

    m = solvers.REGISTRY[DEFAULT_METHOD]
    vals, errs = representation(dim).evaluate_scalar(alpha, _FAST_NAMES)
    for v, e in zip(vals[:3], errs[:3]):
        if not e <= max(RTOL * abs(v), ATOL) < float("inf"):
            return None
    fixed = m.fixed(dim)
    meta = {"method": m.name, **fixed, "dim": dim, "units": UNITS, "error_estimate": ERROR_ESTIMATE,
            "rtol": RTOL, "atol": ATOL, "package": "granular_transport", "version": __version__}
    v = {q: x + 0.0 for q, x in zip(_FAST_NAMES, vals)}
    e = {q + "_err": x + 0.0 for q, x in zip(_FAST_NAMES, errs)}
    return TransportResult(alpha=alpha + 0.0, **v, **e, converged=True,
                           converged_by={q: True for q in TRANSPORT_QUANTITIES}, method=m.name, dim=dim,
                           order=fixed["level"], hcs_order=None, weight=fixed["weight"], metadata=meta,
                           diagnostics={"data": version(), "reasons": "", "solver_ok": True})


#: Quantities of the scalar default path, in the order of the representation.
_FAST_NAMES = ("eta", "kappa", "mu", "zeta", "a2")


def transport(alpha, dim=3, method=None, tol=None, quantities=None, rtol=RTOL, atol=ATOL, warn=True, **options):
    r"""Reduced Navier-Stokes transport coefficients of a dilute granular gas.

    Parameters
    ----------
    alpha : float or array_like
        Restitution coefficient(s) [-] in [0, 1]; any shape (scalars give Python floats).
    dim : {2, 3}
        Spatial dimension (disks or spheres).
    method : str, optional
        A name from :func:`methods`: ``"converged"`` (default: the Sonine-free radial solution,
        converged at every alpha, shipped as certified series; closed-form speed),
        ``"first-sonine"`` (Brey, Dufty, Kim & Santos 1998), ``"modified-sonine"`` (Garzó, Santos &
        Montanero 2007), ``"sonine"`` (Galerkin, any order) or ``"radial"`` (the radial solver run from
        scratch, any resolution level, ~0.5 s per alpha value).  The errors of the Sonine methods are
        measured against the converged solution.
    tol : float, optional
        Requested accuracy in (0, 1) (relative, ``tol`` also the absolute floor): the shipped converged
        series where they meet it, else the radial solver at its finest level
        (:mod:`granular_transport.selection`).  Not combined with ``method`` or method options.
    quantities : sequence of str, optional
        Quantities to compute and judge: from "eta", "kappa", "mu" (the others are NaN) and "zeta",
        "a2" (always returned; judged in ``converged`` only when named).  Default: eta, kappa, mu.
    rtol, atol : float
        Convergence thresholds in (0, 1): an error estimate must be below max(rtol |value|, atol).
    warn : bool
        Emit :class:`~granular_transport.results.NotConvergedWarning` where not converged.
    **options
        Options of the method (:func:`method_options`): ``sonine``: ``order`` (N, 1..16, default 8),
        ``hcs_order`` (K, 2..16, default 6), ``weight`` ("maxwellian" or "hcs"), ``hcs_nonlinear``
        (default True); ``radial``: ``level`` (1..4, default 2); the named methods have none.  An
        option the method does not have is an error.

    Returns
    -------
    TransportResult

    Examples
    --------
    >>> from granular_transport import transport
    >>> r = transport(0.5, dim=3)                       # converged at every alpha, certified
    >>> print(f"eta* = {r.eta:.6f}", r.eta_err < 1e-6, r.converged)
    eta* = 1.242868 True True
    >>> r = transport(1.0, dim=3, method="first-sonine")
    >>> r.eta, r.kappa, r.mu
    (1.0, 1.0, 0.0)
    """
    if (type(alpha) is float and method is None and tol is None and quantities is None and not options
            and rtol is RTOL and atol is ATOL and type(warn) is bool and type(dim) is int):
        fast = _default_scalar(alpha, dim)
        if fast is not None:
            return fast
    from granular_transport import solvers

    alpha_arr = check_alpha(alpha)
    dim = check_dim(dim)
    want = check_quantities(quantities)
    rtol, atol = check_tolerances(rtol, atol)
    warn = check_bool(warn, "warn")
    if tol is not None:
        given = [k for k, v in options.items() if v is not None]
        if method is not None or given:
            raise ValueError("tol chooses the method and its resolution: pass either tol= or method= (with its "
                             f"options), not both (got method={method!r}, options {given})")
        from granular_transport.selection import select

        return select(alpha_arr, dim, tol, want, warn=warn)
    m = solvers.get(DEFAULT_METHOD if method is None else method, "transport")
    opts = solvers.check_options(m, "transport", options)
    shape = alpha_arr.shape
    flat = alpha_arr.ravel()
    est = m.solve_transport(flat, dim, want, **opts)
    judged = tuple(q for q in want)
    conv = converged(est, judged, rtol, atol)
    if warn:
        _warn(est, conv, judged)
    meta = {"method": m.name, **est.fixed, **opts, "dim": dim, "units": UNITS, "error_estimate": est.error_estimate,
            "rtol": rtol, "atol": atol, "package": "granular_transport", "version": __version__}
    return transport_result(est, shape, want, conv, judged, meta)


def hcs(alpha, dim=3, method=None, rtol=RTOL, atol=ATOL, warn=True, **options):
    r"""Homogeneous cooling state of smooth inelastic hard spheres (d = 3) or disks (d = 2).

    Parameters
    ----------
    alpha : float or array_like
        Restitution coefficient(s) [-], in [0, 1]. Any shape; scalars give Python floats.
    dim : {2, 3}
        Spatial dimension.
    method : {"converged", "sonine", "radial"}, optional
        "converged" (default): the radial solution below, shipped as certified series (a2, a3 from the
        moments; ``diagnostics["tail_slope"]``; :meth:`HCSResult.phi`). "sonine": the Sonine expansion of order K,
        :math:`\phi = \phi_M[1 + \sum_{k=2}^K a_k S_k(c^2)]`, Galerkin equations solved by homotopy
        Newton (:mod:`granular_transport.cooling_state.sonine`). "radial": the Sonine-free solver
        :math:`\phi = e^{-w}` (converges at every alpha; a2 and a3 from the moments <c^4>, <c^6>;
        ``coefficients`` holds (a2, a3); about 0.2 s per alpha value).
    rtol, atol : float
        Convergence thresholds in (0, 1) on the a2 and zeta* error estimates.
    warn : bool
        Emit :class:`~granular_transport.results.NotConvergedWarning` where not converged.
    **options
        ``sonine``: ``order`` (K, 2..16, default 2), ``nonlinear`` (default True: every product
        a_j a_k kept; False: linearised); ``radial``: ``level`` (1..4, default 2).

    Returns
    -------
    HCSResult

    Notes
    -----
    ``converged`` is False, whatever the error estimate, where a solver check fails: Newton did not
    converge, the truncated distribution is negative for some c <= 3, or (order >= 3) the solution
    disagrees with the independently solved lower orders (``diagnostics["reasons"]``).

    References
    ----------
    T. P. C. van Noije and M. H. Ernst, Granular Matter 1, 57 (1998), doi:10.1007/s100350050009.
    N. V. Brilliantov and T. Pöschel, Europhys. Lett. 74, 424 (2006), doi:10.1209/epl/i2005-10555-6.

    Examples
    --------
    >>> from granular_transport import hcs
    >>> print(f"{hcs(0.9, dim=3, order=2, nonlinear=False, method='sonine').a2:.6f}")  # van Noije-Ernst: -0.992/68.13
    -0.014560
    """
    from granular_transport import solvers

    alpha_arr = check_alpha(alpha)
    dim = check_dim(dim)
    rtol, atol = check_tolerances(rtol, atol)
    warn = check_bool(warn, "warn")
    m = solvers.get(DEFAULT_HCS_METHOD if method is None else method, "hcs")
    opts = solvers.check_options(m, "hcs", options)
    shape = alpha_arr.shape
    flat = alpha_arr.ravel()
    est = m.solve_hcs(flat, dim, **opts)
    judged = ("a2", "zeta")
    conv = converged(est, judged, rtol, atol)
    ok = conv["a2"] & conv["zeta"]
    if warn:
        _warn(est, conv, judged)
    if "coefficients" in est.diagnostics:
        coeffs, coeffs_err = est.diagnostics.pop("coefficients"), est.diagnostics.pop("coefficients_err")
    else:
        coeffs = np.stack([est.values["a2"], est.values["a3"]], -1)
        coeffs_err = np.stack([est.errors["a2"], est.errors["a3"]], -1)
    meta = {"method": m.name, **opts, "dim": dim, "units": HCS_UNITS, "error_estimate": est.error_estimate,
            "rtol": rtol, "atol": atol, "package": "granular_transport", "version": __version__}
    if m.name == "radial":
        meta["a_k"] = "a2, a3 defined by the moments <c^4>, <c^6> (docs/theory.md)"
    return HCSResult(
        alpha=shaped(flat, shape), a2=shaped(est.values["a2"], shape), a3=shaped(est.values["a3"], shape),
        coefficients=coeffs.reshape(shape + coeffs.shape[-1:]), zeta=shaped(est.values["zeta"], shape),
        a2_err=shaped(est.errors["a2"], shape), a3_err=shaped(est.errors["a3"], shape),
        zeta_err=shaped(est.errors["zeta"], shape), coefficients_err=coeffs_err.reshape(shape + coeffs.shape[-1:]),
        converged=shaped(ok, shape), dim=dim, order=opts.get("order", opts.get("level")),
        nonlinear=opts.get("nonlinear", True), method=m.name, metadata=meta, diagnostics=diagnostics_of(est, shape),
        distribution=est.distribution)
