r"""Tolerance-driven selection: per alpha, the cheapest method and resolution whose error meets ``tol``.

``transport(alpha, tol=..., quantities=...)`` walks a ladder of approximations in increasing cost,
per alpha value, and keeps the first that the library's convergence policy
(:func:`granular_transport.estimate.converged`, with ``rtol = atol = tol``) accepts for every
requested quantity:

1. ``converged``: the shipped, certified series of the radial solution (closed-form speed; error =
   certificate + the radial solver's own estimate, :mod:`granular_transport.solvers.converged`),
   which meets every tolerance above about 1e-5 relative at every alpha;
2. ``radial`` level 4, solved from scratch (about 1 s per alpha value), for the tolerances below the
   error of the shipped series.

No Sonine approximation is on the ladder: the converged series costs no more than a closed form
and is more accurate than every Sonine order at every alpha.  The promise: every quantity flagged
converged is within ``tol`` (relative, with ``tol`` as the absolute floor) of the converged
solution; ``tests/test_tolerance_promise.py`` checks it on 200 alpha values, d = 2 and 3, against the
radial solver at its finest level.  Where no rung meets ``tol`` the rung with the smallest relative
error estimate is returned, flagged not converged, with a
:class:`~granular_transport.results.NotConvergedWarning`.
"""
import numpy as np

from granular_transport.version import __version__

LADDER = [("converged", {}), ("radial", {"level": 4})]


def label(rung):
    """Short name of a ladder rung, as reported in ``metadata["selection"]``."""
    method, opts = rung
    if method == "radial":
        return f"radial level {opts['level']}"
    return method


def _evaluate(rung, alpha, dim, want):
    """The Estimate of one rung at ``alpha`` (flat)."""
    from granular_transport import solvers

    method, opts = rung
    return solvers.REGISTRY[method].solve_transport(alpha, dim, want, **opts)


def select(alpha_arr, dim, tol, want, warn=True):
    """Per-alpha cheapest rung of :data:`LADDER` meeting ``tol``; returns a TransportResult.

    Parameters
    ----------
    alpha_arr : numpy.ndarray
        Checked restitution coefficients (any shape).
    dim : int
        Dimension.
    tol : float
        Requested relative accuracy (also the absolute floor), 0 < tol < 1.
    want : tuple of str
        Quantities (checked) among eta, kappa, mu, zeta, a2.
    warn : bool
        Warn where the tolerance is not met.
    """
    from granular_transport.estimate import Estimate, converged, no_reasons
    from granular_transport.results import UNITS, transport_result, warn_not_converged
    from granular_transport.validate import check_positive_float

    tol = check_positive_float(tol, "tol")
    if tol >= 1:
        raise ValueError(f"tol must be a relative accuracy in (0, 1), got {tol!r}")
    shape = alpha_arr.shape
    flat = alpha_arr.ravel()
    n = flat.size
    names = tuple(q for q in ("eta", "kappa", "mu") if q in want) + ("zeta", "a2")
    values = {q: np.full(n, np.nan) for q in names}
    errors = {q: np.full(n, np.inf) for q in names}
    reasons = no_reasons(n)
    solver_ok = np.zeros(n, dtype=bool)
    best = np.full(n, np.inf)
    chosen = np.empty(n, dtype=object)
    done = np.zeros(n, dtype=bool)
    for rung in LADDER:
        todo = np.flatnonzero(~done)
        if todo.size == 0:
            break
        est = _evaluate(rung, flat[todo], dim, want)
        conv = converged(est, want, tol, tol)
        ok = np.ones(todo.size, dtype=bool)
        rel = np.zeros(todo.size)
        for q in want:
            ok &= conv[q]
            rel = np.maximum(rel, est.errors[q] / np.maximum(np.abs(est.values[q]), 1.0))
        rel = np.where(np.isfinite(rel) & est.solver_ok, rel, np.inf)
        better = ok | (rel < best[todo])
        idx = todo[better]
        for q in names:
            values[q][idx] = est.values[q][better]
            errors[q][idx] = est.errors[q][better]
        reasons[idx] = est.diagnostics["reasons"][better]
        solver_ok[idx] = est.solver_ok[better]
        best[idx] = rel[better]
        chosen[idx] = label(rung)
        done[todo[ok]] = True
    if warn and not np.all(done):
        bad = np.flatnonzero(~done)
        i = bad[np.argmax(best[bad])]
        warn_not_converged(
            f"tol={tol:g} not reached for {bad.size} alpha value(s) (dim={dim}); e.g. alpha={flat[i]:.6g}: best "
            f"available is {chosen[i]} with relative error estimate {best[i]:.2g}; values returned are that best "
            f"estimate", stacklevel=4)
    est = Estimate(alpha=flat, dim=dim, method="auto", label=f"tol={tol:g}", values=values, errors=errors,
                   solver_ok=solver_ok, diagnostics={"reasons": reasons, "rung": chosen},
                   error_estimate="that of the chosen rung")
    meta = {"method": "auto", "tol": tol, "quantities": list(want), "dim": dim, "units": UNITS,
            "selection": chosen.reshape(shape) if shape else chosen[0],
            "ladder": [label(r) for r in LADDER], "package": "granular_transport", "version": __version__}
    conv = {q: done for q in want}
    return transport_result(est, shape, want, conv, want, meta)
