r"""``transport(alpha, phi=...)``: the dense-gas (Enskog) coefficients for any method, any phi.

Each method provides the dense *response* at the distinct alpha values requested
(:meth:`granular_transport.solvers.base.Method.solve_dense`); :func:`granular_transport.enskog.response.combine`
turns it into the coefficients at every (alpha, phi) pair, with chi and d ln chi/d phi from
:func:`granular_transport.enskog.chi.contact_value` at the distinct phi values.  An (alpha, phi) grid
therefore costs the alpha solves only.

Errors: for the converged and radial methods the response errors propagated linearly
(:func:`~granular_transport.enskog.response.propagate`); for the Sonine approximations
(``dense_measured``) the deviation from the converged dense coefficients plus their error bound, as
in the dilute gas (:mod:`granular_transport.solvers.measured`).
"""
from functools import lru_cache

import numpy as np

from granular_transport.enskog.response import (DENSE_QUANTITIES, combine_grid, entries, error_entries, phi_factors,
                                                sum_of_products)

#: Quantities judged for ``converged`` unless ``quantities`` names others.
JUDGED = ("eta", "kappa", "mu")


def check_phi(phi):
    """``phi`` as a float array; ValueError unless every value is finite and >= 0."""
    if isinstance(phi, (str, bytes)) or isinstance(phi, (bool, np.bool_)):
        raise ValueError(f"phi must be a packing fraction >= 0 (below the chi model's limit), got {phi!r}")
    try:
        arr = np.array(phi, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"phi must be a packing fraction >= 0 (below the chi model's limit), got {phi!r}") from None
    if arr.size == 0:
        raise ValueError("phi must contain at least one packing fraction, got an empty array")
    bad = ~np.isfinite(arr) | (arr < 0)
    if bad.any():
        raise ValueError(f"phi must be a packing fraction >= 0 (below the chi model's limit), got "
                         f"{arr[bad].ravel()[0]!r}")
    return arr


def contact_values(chi, phi_u, dim, dlnchi_dphi):
    """chi and d ln chi/d phi at the distinct packing fractions ``phi_u`` (1-D), and the model's name."""
    from granular_transport.enskog.chi import contact_value

    if chi is None:
        chi = "carnahan-starling" if dim == 3 else "henderson"
    cvs = [_cached_contact_value(chi, float(p), dim) if isinstance(chi, str) else
           contact_value(chi, float(p), dim, dlnchi_dphi=dlnchi_dphi) for p in phi_u]
    return np.array([c.chi for c in cvs]), np.array([c.dlnchi_dphi for c in cvs]), cvs[0].model


@lru_cache(maxsize=4096)
def _cached_contact_value(chi, phi, dim):
    """contact_value of a model name (deterministic, so cached; errors are not cached)."""
    from granular_transport.enskog.chi import contact_value

    return contact_value(chi, phi, dim)


def _unique(x):
    """Distinct values of ``x`` (sorted) and the index of each element among them, shaped like ``x``
    (values already strictly increasing: no sort)."""
    flat = x.ravel()
    if flat.size < 2 or np.all(flat[1:] > flat[:-1]):
        return flat, np.arange(flat.size).reshape(x.shape)
    u, inv = np.unique(flat, return_inverse=True)
    return u, inv.reshape(x.shape)


def _expander(inv_p, inv_a, shape):
    """A function: an array on the (distinct phi) x (distinct alpha) grid -> its values at every
    (phi, alpha) of the broadcast shape (whole rows and columns in the outer layout phi (m, 1) x
    alpha (1, n), nothing copied when the values are distinct and sorted)."""
    if inv_p.ndim == 2 and inv_p.shape[1] == 1 and inv_a.ndim == 2 and inv_a.shape[0] == 1:
        rows, cols = inv_p.ravel(), inv_a.ravel()
        same_rows = np.array_equal(rows, np.arange(rows.size))
        same_cols = np.array_equal(cols, np.arange(cols.size))

        def expand(g):
            g = g if same_rows else g[rows]
            return g if same_cols else g[:, cols]
        return expand
    ip, ia = np.broadcast_to(inv_p, shape), np.broadcast_to(inv_a, shape)
    return lambda g: g[ip, ia]


def _converged_reference(alpha_u, dim):
    from granular_transport import solvers

    est = solvers.REGISTRY["converged"].solve_dense(alpha_u, dim)
    return est.values, est.errors


def dense_transport(alpha, phi, dim, method, chi, dlnchi_dphi, quantities, rtol, atol, warn, options, meta_extra):
    """The :class:`~granular_transport.results.DenseTransportResult` of ``transport(alpha, phi=phi, ...)``.

    Arguments are already validated by :func:`granular_transport.api.transport` except ``phi``,
    ``chi``, ``dlnchi_dphi`` and the method's dense options.  The response is computed at the
    distinct alpha values and the contact values at the distinct phi values; :func:`combine`
    broadcasts them (nothing of the full (alpha, phi) shape is built before it).
    """
    from granular_transport import solvers
    from granular_transport.results import DenseTransportResult, shaped, warn_not_converged

    phi = check_phi(phi)
    alpha = np.asarray(alpha, dtype=float)
    try:
        shape = np.broadcast_shapes(alpha.shape, phi.shape)
    except ValueError:
        raise ValueError(f"alpha (shape {alpha.shape}) and phi (shape {phi.shape}) must broadcast together") from None
    m = solvers.get(method, "dense")
    opts = solvers.check_options(m, "dense", options)
    p_u, inv_p = _unique(phi)
    cu, du, model = contact_values(chi, p_u, dim, dlnchi_dphi)
    chi_v, dln_v = cu[inv_p], du[inv_p]
    a_u, inv = _unique(alpha)
    est = m.solve_dense(a_u, dim, **opts)
    grid = p_u.size * a_u.size <= int(np.prod(shape, dtype=np.int64))
    if grid:  # every distinct (phi, alpha) pair once, by matrix products (response.combine_grid)
        fac = phi_factors(p_u, cu, du)
        expand = _expander(inv_p, inv, shape)

        def evaluate(resp, err=None, difference=False):
            R = entries(resp, a_u, dim, difference) if err is None else error_entries(err, a_u)
            return {q: expand(g) for q, g in combine_grid(R, fac, dim, bound=err is not None).items()}
    else:
        fac = phi_factors(phi, chi_v, dln_v)

        def evaluate(resp, err=None, difference=False):
            if err is None:
                return sum_of_products(entries({k: np.asarray(v)[inv] for k, v in resp.items()}, alpha, dim,
                                               difference), fac, dim)
            return sum_of_products(error_entries({k: np.asarray(v)[inv] for k, v in err.items()}, alpha), fac, dim,
                                   bound=True)
    a2 = np.asarray(est.values["a2"])[inv]
    vals = evaluate(est.values)
    if m.dense_measured:
        cv, ce = _converged_reference(a_u, dim)
        # every quantity is linear in the response: value - converged = combine(response - converged)
        errs = evaluate({k: np.asarray(est.values[k]) - np.asarray(cv[k]) for k in cv}, difference=True)
        for q, bound in evaluate(cv, ce).items():
            e = np.abs(errs[q], out=errs[q]) if isinstance(errs[q], np.ndarray) and errs[q].flags.writeable \
                else np.abs(errs[q])
            e += bound
            errs[q] = e
        a2_err = (np.abs(np.asarray(est.values["a2"]) - cv["a2"]) + ce["a2"])[inv]
        how = "|value - converged| + error bound of the converged dense value"
    else:
        errs = evaluate(est.values, est.errors)
        a2_err = np.asarray(est.errors["a2"])[inv]
        how = "response errors (" + est.error_estimate + ") propagated linearly"
    r = {"a2": a2}

    def full(x):
        return x if x.shape == shape else np.broadcast_to(x, shape).copy()

    judged = JUDGED if quantities is None else tuple(q for q in quantities if q in DENSE_QUANTITIES)
    ok = full(np.asarray(est.solver_ok)[inv])
    conv_by = {}
    with np.errstate(invalid="ignore"):
        for q in judged:
            v, e = full(vals[q]), full(errs[q])
            conv_by[q] = np.isfinite(v) & np.isfinite(e) & (e <= np.maximum(rtol * np.abs(v), atol)) & ok
    all_ok = np.ones(shape, dtype=bool)
    for q in judged:
        all_ok &= conv_by[q]
    if warn and not all_ok.all():
        i = np.unravel_index(int(np.flatnonzero(~all_ok.ravel())[0]), shape)
        bad = [q for q in judged if not conv_by[q].all()]
        warn_not_converged(f"{est.label}, dim={dim}, dense: {', '.join(bad)} not converged for "
                           f"{np.count_nonzero(~all_ok)} (alpha, phi) value(s), e.g. alpha={full(alpha)[i]:.6g}, "
                           f"phi={full(phi)[i]:.6g} (" + ", ".join(f"{q}={full(vals[q])[i]:.6g} +- {full(errs[q])[i]:.2g}"
                                                                   for q in bad)
                           + "); see errors and diagnostics", stacklevel=4)
    meta = {**meta_extra, "method": m.name, **est.fixed, **opts, "dim": dim, "chi": model,
            "error_estimate": how, "rtol": rtol, "atol": atol, "units": "docs/theory.md, Enskog section 1"}
    out = {("lambda_" if q == "lambda" else q): shaped(full(vals[q]), shape) for q in DENSE_QUANTITIES}
    return DenseTransportResult(
        alpha=shaped(full(alpha), shape), phi=shaped(full(phi), shape), chi=shaped(full(chi_v), shape),
        dlnchi_dphi=shaped(full(dln_v), shape), a2=shaped(full(r["a2"]), shape), **out,
        errors={**{q: shaped(full(errs[q]), shape) for q in DENSE_QUANTITIES}, "a2": shaped(full(a2_err), shape)},
        converged=shaped(all_ok, shape), converged_by={q: shaped(v, shape) for q, v in conv_by.items()},
        method=m.name, dim=dim, chi_model=model, metadata=meta,
        diagnostics={"solver_ok": shaped(ok, shape), **{k: v for k, v in est.diagnostics.items()
                                                          if not isinstance(v, np.ndarray)}})
