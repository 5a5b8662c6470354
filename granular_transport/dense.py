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
import numpy as np

from granular_transport.enskog.response import DENSE_QUANTITIES, combine, propagate

#: Quantities judged for ``converged`` unless ``quantities`` names others.
JUDGED = ("eta", "kappa", "mu")


def check_phi(phi):
    """``phi`` as a float array; ValueError unless every value is finite and >= 0."""
    if isinstance(phi, (str, bytes)) or isinstance(phi, (bool, np.bool_)):
        raise ValueError(f"phi must be a packing fraction >= 0 (below the chi model's limit), got {phi!r}")
    try:
        arr = np.asarray(phi, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"phi must be a packing fraction >= 0 (below the chi model's limit), got {phi!r}") from None
    if arr.size == 0:
        raise ValueError("phi must contain at least one packing fraction, got an empty array")
    bad = ~np.isfinite(arr) | (arr < 0)
    if bad.any():
        raise ValueError(f"phi must be a packing fraction >= 0 (below the chi model's limit), got "
                         f"{arr[bad].ravel()[0]!r}")
    return arr


def contact_values(chi, phi_flat, dim, dlnchi_dphi):
    """chi, d ln chi/d phi at every phi (resolved once per distinct value) and the model's name."""
    from granular_transport.enskog.chi import contact_value

    if chi is None:
        chi = "carnahan-starling" if dim == 3 else "henderson"
    uniq, inv = np.unique(phi_flat, return_inverse=True)
    cvs = [contact_value(chi, float(p), dim, dlnchi_dphi=dlnchi_dphi) for p in uniq]
    model = cvs[0].model if cvs else str(chi)
    return (np.array([c.chi for c in cvs])[inv], np.array([c.dlnchi_dphi for c in cvs])[inv], model)


def _converged_reference(alpha_u, dim):
    from granular_transport import solvers

    est = solvers.REGISTRY["converged"].solve_dense(alpha_u, dim)
    return est.values, est.errors


def dense_transport(alpha, phi, dim, method, chi, dlnchi_dphi, quantities, rtol, atol, warn, options, meta_extra):
    """The :class:`~granular_transport.results.DenseTransportResult` of ``transport(alpha, phi=phi, ...)``.

    Arguments are already validated by :func:`granular_transport.api.transport` except ``phi``,
    ``chi``, ``dlnchi_dphi`` and the method's dense options.
    """
    from granular_transport import solvers
    from granular_transport.results import DenseTransportResult, shaped, warn_not_converged

    phi = check_phi(phi)
    try:
        alpha_b, phi_b = np.broadcast_arrays(alpha, phi)
    except ValueError:
        raise ValueError(f"alpha (shape {np.shape(alpha)}) and phi (shape {np.shape(phi)}) must broadcast "
                         "together") from None
    shape = alpha_b.shape
    a_flat, p_flat = alpha_b.ravel().astype(float), phi_b.ravel().astype(float)
    m = solvers.get(method, "dense")
    opts = solvers.check_options(m, "dense", options)
    chi_v, dln_v, model = contact_values(chi, p_flat, dim, dlnchi_dphi)
    a_u, inv = np.unique(a_flat, return_inverse=True)
    est = m.solve_dense(a_u, dim, **opts)
    r = {k: np.asarray(v)[inv] for k, v in est.values.items()}
    vals = combine(r, p_flat, chi_v, dln_v, a_flat, dim)
    if m.dense_measured:
        cv, ce = _converged_reference(a_u, dim)
        cv = {k: np.asarray(v)[inv] for k, v in cv.items()}
        ce = {k: np.asarray(v)[inv] for k, v in ce.items()}
        ref = combine(cv, p_flat, chi_v, dln_v, a_flat, dim)
        ref_err = propagate(cv, ce, p_flat, chi_v, dln_v, a_flat, dim)
        errs = {q: np.abs(vals[q] - ref[q]) + ref_err[q] for q in DENSE_QUANTITIES}
        a2_err = np.abs(r["a2"] - cv["a2"]) + ce["a2"]
        how = "|value - converged| + error bound of the converged dense value"
    else:
        e = {k: np.asarray(v)[inv] for k, v in est.errors.items()}
        errs = propagate(r, e, p_flat, chi_v, dln_v, a_flat, dim)
        a2_err = e["a2"]
        how = "response errors (" + est.error_estimate + ") propagated linearly"
    judged = JUDGED if quantities is None else tuple(q for q in quantities if q in DENSE_QUANTITIES)
    conv_by = {}
    ok = np.asarray(est.solver_ok)[inv]
    for q in judged:
        with np.errstate(invalid="ignore"):
            conv_by[q] = (np.isfinite(vals[q]) & np.isfinite(errs[q]) & (errs[q] <= np.maximum(rtol * np.abs(vals[q]), atol))
                          & ok)
    all_ok = np.ones(a_flat.size, dtype=bool)
    for q in judged:
        all_ok &= conv_by[q]
    if warn and not all_ok.all():
        i = int(np.flatnonzero(~all_ok)[0])
        bad = [q for q in judged if not conv_by[q].all()]
        warn_not_converged(f"{est.label}, dim={dim}, dense: {', '.join(bad)} not converged for "
                           f"{np.count_nonzero(~all_ok)} (alpha, phi) value(s), e.g. alpha={a_flat[i]:.6g}, "
                           f"phi={p_flat[i]:.6g} (" + ", ".join(f"{q}={vals[q][i]:.6g} +- {errs[q][i]:.2g}" for q in bad)
                           + "); see errors and diagnostics", stacklevel=4)
    meta = {**meta_extra, "method": m.name, **est.fixed, **opts, "dim": dim, "chi": model,
            "error_estimate": how, "rtol": rtol, "atol": atol, "units": "docs/enskog.md section 1"}
    out = {("lambda_" if q == "lambda" else q): shaped(vals[q], shape) for q in DENSE_QUANTITIES}
    return DenseTransportResult(
        alpha=shaped(a_flat, shape), phi=shaped(p_flat, shape), chi=shaped(chi_v, shape),
        dlnchi_dphi=shaped(dln_v, shape), a2=shaped(r["a2"], shape), **out,
        errors={**{q: shaped(errs[q], shape) for q in DENSE_QUANTITIES}, "a2": shaped(a2_err, shape)},
        converged=shaped(all_ok, shape), converged_by={q: shaped(v, shape) for q, v in conv_by.items()},
        method=m.name, dim=dim, chi_model=model, metadata=meta,
        diagnostics={"solver_ok": shaped(ok, shape), **{k: v for k, v in est.diagnostics.items()
                                                          if not isinstance(v, np.ndarray)}})
