"""What the public functions return: result containers and the convergence warning.

:class:`TransportResult` (``transport``) and :class:`HCSResult` (``hcs``) are built by
:mod:`granular_transport.api` from a method's :class:`~granular_transport.estimate.Estimate`; every
method returns the same shape of result, whatever it computes internally.
"""
import warnings
from dataclasses import dataclass, field

import numpy as np


class NotConvergedWarning(UserWarning):
    """Emitted when a result has not met the requested accuracy (or a solver check failed).

    The affected values are still returned, together with their error estimate, a ``converged``
    flag that is False and the reason in ``diagnostics``.
    """


def warn_not_converged(message, stacklevel=3):
    """Emit a :class:`NotConvergedWarning` with ``message``."""
    warnings.warn(message, NotConvergedWarning, stacklevel=stacklevel)


def shaped(x, shape):
    """``x`` (flat) reshaped to ``shape``; a Python scalar for ``shape == ()``; no negative zeros."""
    x = np.asarray(x)
    if x.dtype.kind == "f":
        x = np.add(x, 0.0, out=x) if x.flags.writeable else x + 0.0
    return x.reshape(()).item() if shape == () else x.reshape(shape)


UNITS = {
    "eta": "eta* = eta/eta0, eta0 = ((d+2)/8) Gamma(d/2) pi^{-(d-1)/2} sigma^{1-d} (m T)^{1/2}",
    "kappa": "kappa* = kappa/kappa0, kappa0 = d(d+2)/(2(d-1)) eta0/m",
    "mu": "mu* = n mu/(T kappa0)",
    "zeta": "zeta* = zeta/nu0, nu0 = n T/eta0",
    "a2": "dimensionless fourth-cumulant Sonine coefficient of the HCS",
}
TRANSPORT_QUANTITIES = ("eta", "kappa", "mu")
HCS_QUANTITIES = ("zeta", "a2")


@dataclass
class TransportResult:
    """Reduced Navier-Stokes transport coefficients with error estimates.

    Attributes
    ----------
    alpha : float or numpy.ndarray
        Restitution coefficient(s) [-].
    eta, kappa, mu, zeta, a2 : float or numpy.ndarray
        eta*, kappa*, mu*, zeta* and the HCS a2 [-] (reduced units of ``docs/theory.md``);
        NaN for a transport coefficient that was not requested.
    eta_err, kappa_err, mu_err, zeta_err, a2_err : float or numpy.ndarray
        Error estimates [-] (absolute; how each method estimates them: ``metadata["error_estimate"]``).
    converged : bool or numpy.ndarray
        All requested quantities converged (:func:`granular_transport.estimate.converged`).
    converged_by : dict
        Per-quantity convergence flags.
    method, dim, order, hcs_order, weight
        What was computed (``order`` is the Sonine order N, or the resolution level of ``radial``).
    metadata : dict
        Method, options, units, error-estimate description, the rung chosen by ``tol=``, version.
    diagnostics : dict
        Solver checks (arrays shaped like alpha where per-alpha): e.g. ``hcs_newton_ok``,
        ``hcs_residual``, ``condition``, ``hcs_positive``, ``reasons`` (why a value is not converged).
    """

    alpha: object
    eta: object
    kappa: object
    mu: object
    zeta: object
    a2: object
    eta_err: object
    kappa_err: object
    mu_err: object
    zeta_err: object
    a2_err: object
    converged: object
    converged_by: dict
    method: str
    dim: int
    order: object
    hcs_order: object
    weight: object
    metadata: dict = field(default_factory=dict)
    diagnostics: dict = field(default_factory=dict)

    def as_dict(self):
        """Flat mapping of column name to value."""
        keys = ("alpha", "a2", "zeta", "eta", "kappa", "mu", "eta_err", "kappa_err", "mu_err", "zeta_err",
                "a2_err", "converged")
        return {k: getattr(self, k) for k in keys}


@dataclass
class HCSResult:
    """Homogeneous cooling state.

    Attributes
    ----------
    alpha : float or numpy.ndarray
        Restitution coefficient(s) [-].
    a2, a3 : float or numpy.ndarray
        Sonine coefficients a_2, a_3 [-] (a3 = 0 where the Sonine order K < 3; from the moments
        <c^4>, <c^6> for ``method="radial"``).
    coefficients : numpy.ndarray
        a_2 .. a_K along the last axis [-] ((a2, a3) for ``radial``).
    zeta : float or numpy.ndarray
        Reduced cooling rate zeta* = zeta/nu0 [-].
    a2_err, a3_err, zeta_err : float or numpy.ndarray
        Error estimates (``metadata["error_estimate"]``).
    coefficients_err : numpy.ndarray
        The same for every entry of ``coefficients``.
    converged : bool or numpy.ndarray
        a2 and zeta* converged and every solver check passed (``diagnostics``).
    dim, order, nonlinear, method
        What was computed (``order`` is the Sonine order K, or the resolution level of ``radial``).
    metadata : dict
        Method, options, units, error-estimate description, version.
    diagnostics : dict
        Solver checks: ``newton_ok``, ``residual``, ``positive`` (phi >= 0 on the checked speeds),
        ``reasons``; for ``converged`` and ``radial`` also ``tail_slope`` (the local slope
        A = -d ln phi/dc at c = 5), ``tail_slope_err`` and ``tail_amplitude`` (B with
        phi(c) ~ B exp(-A c) near c = 5).
    distribution : callable
        What :meth:`phi` evaluates (not shown in the repr).

    Methods
    -------
    phi(c)
        The velocity distribution at speeds c.
    """

    alpha: object
    a2: object
    a3: object
    coefficients: np.ndarray
    zeta: object
    a2_err: object
    a3_err: object
    zeta_err: object
    coefficients_err: np.ndarray
    converged: object
    dim: int
    order: int
    nonlinear: bool
    method: str = "sonine"
    metadata: dict = field(default_factory=dict)
    diagnostics: dict = field(default_factory=dict)
    distribution: object = field(default=None, repr=False, compare=False)

    def phi(self, c):
        r"""The reduced velocity distribution :math:`\phi(c)` of the HCS at speeds ``c``.

        :math:`f(v) = n v_0^{-d}\phi(c)`, :math:`c = v/v_0`, :math:`v_0 = (2T/m)^{1/2}`, normalised to
        :math:`\int\phi\,d^dc = 1` (the Maxwellian is :math:`\pi^{-d/2}e^{-c^2}`).  ``converged`` and
        ``radial``: :math:`e^{-w(c)}` of the radial solution, defined for 0 <= c <= c_max (9, where phi is
        below 1e-20 at every alpha); ``sonine``: the truncated Sonine expansion.

        Parameters
        ----------
        c : float or array_like
            Reduced speeds [-], >= 0 (and <= c_max for ``converged`` and ``radial``).

        Returns
        -------
        float or numpy.ndarray
            Shape ``np.shape(alpha) + np.shape(c)``.
        """
        from granular_transport.validate import check_speeds

        if self.distribution is None:
            raise ValueError(f"method {self.method!r} gives no distribution phi(c)")
        c = check_speeds(c, getattr(self.distribution, "cmax", np.inf))
        out = self.distribution(c.ravel()).reshape(np.shape(self.alpha) + c.shape)
        return out.item() if out.shape == () else out

    def as_dict(self):
        """Flat mapping of column name to value (a2, a3, zeta and their errors, converged)."""
        return {"alpha": self.alpha, "a2": self.a2, "a3": self.a3, "zeta": self.zeta,
                "a2_err": self.a2_err, "a3_err": self.a3_err, "zeta_err": self.zeta_err,
                "converged": self.converged}


def diagnostics_of(est, shape):
    """Diagnostics of an Estimate shaped like alpha, plus ``solver_ok``."""
    out = {}
    for k, v in est.diagnostics.items():
        if isinstance(v, np.ndarray) and v.shape[:1] == est.alpha.shape and v.ndim == 1:
            out[k] = shaped(v, shape) if v.dtype != object else (v.reshape(shape) if shape else v[0])
        else:
            out[k] = v
    out["solver_ok"] = shaped(est.solver_ok, shape)
    return out


def transport_result(est, shape, want, conv, judged, meta):
    """A :class:`TransportResult` from a judged estimate (also used by the tolerance selection)."""
    n = est.alpha.size
    nan = np.full(n, np.nan)
    all_ok = np.ones(n, dtype=bool)
    for q in judged:
        all_ok &= conv[q]
    opts = {**est.fixed, **est.options}
    return TransportResult(
        alpha=shaped(est.alpha, shape),
        **{q: shaped(est.values.get(q, nan) if q in want or q in HCS_QUANTITIES else nan, shape)
           for q in TRANSPORT_QUANTITIES + HCS_QUANTITIES},
        **{q + "_err": shaped(est.errors.get(q, nan) if q in want or q in HCS_QUANTITIES else nan, shape)
           for q in TRANSPORT_QUANTITIES + HCS_QUANTITIES},
        converged=shaped(all_ok, shape), converged_by={q: shaped(conv[q], shape) for q in judged},
        method=est.method, dim=est.dim, order=opts.get("order", opts.get("level")), hcs_order=opts.get("hcs_order"),
        weight=opts.get("weight"), metadata=meta, diagnostics=diagnostics_of(est, shape))


#: The dense-gas quantities of :class:`DenseTransportResult`, as attribute names (``lambda_``: the
#: bulk viscosity; ``lambda`` is a Python keyword) in the order of :meth:`DenseTransportResult.as_dict`.
DENSE_FIELDS = ("p", "zeta0", "zeta_U", "eta", "eta_k", "lambda_", "kappa", "kappa_k", "mu", "mu_k")


@dataclass
class DenseTransportResult:
    """Navier-Stokes coefficients of a moderately dense granular gas (Enskog theory), with errors.

    Reduced units of ``docs/theory.md`` (Enskog) §1: those of the dilute elastic gas at the same n and T.

    Attributes
    ----------
    alpha, phi : float or numpy.ndarray
        Restitution coefficient [-] and packing fraction [-] (broadcast together).
    chi, dlnchi_dphi : float or numpy.ndarray
        Contact value of the pair distribution and d ln chi / d phi [-] used.
    p : float or numpy.ndarray
        Pressure p/(nT) [-].
    zeta0, zeta_U : float or numpy.ndarray
        Cooling rate zeta0/nu0 and its first-order coefficient (zeta = zeta0 + zeta_U div U) [-].
    eta, eta_k : float or numpy.ndarray
        Shear viscosity eta/eta0 and its kinetic part [-].
    lambda_ : float or numpy.ndarray
        Bulk viscosity lambda/eta0 [-] (P = p I - eta(grad U + grad U^T - (2/d) div U I) - lambda div U I).
    kappa, kappa_k : float or numpy.ndarray
        Thermal conductivity kappa/kappa0 and its kinetic part [-].
    mu, mu_k : float or numpy.ndarray
        Density-gradient heat-flux coefficient n mu/(T kappa0) and its kinetic part [-].
    a2 : float or numpy.ndarray
        HCS a2 [-] (independent of phi).
    errors : dict
        Quantity name (``"lambda"`` for the bulk viscosity) -> absolute error bound, shaped like the values.
    converged : bool or numpy.ndarray
        eta, kappa, mu (or the requested quantities) within ``rtol``/``atol``.
    converged_by : dict
        Per judged quantity.
    method, dim, chi_model
        What was computed.
    metadata, diagnostics : dict
    """

    alpha: object
    phi: object
    chi: object
    dlnchi_dphi: object
    p: object
    zeta0: object
    zeta_U: object
    eta: object
    eta_k: object
    lambda_: object
    kappa: object
    kappa_k: object
    mu: object
    mu_k: object
    a2: object
    errors: dict
    converged: object
    converged_by: dict
    method: str
    dim: int
    chi_model: str
    metadata: dict = field(default_factory=dict)
    diagnostics: dict = field(default_factory=dict)

    def as_dict(self):
        """Flat mapping of column name to value: alpha, phi, chi, the quantities, their errors, converged."""
        out = {"alpha": self.alpha, "phi": self.phi, "chi": self.chi, "dlnchi_dphi": self.dlnchi_dphi, "a2": self.a2}
        for f in DENSE_FIELDS:
            out[f.rstrip("_")] = getattr(self, f)
        for f in DENSE_FIELDS:
            out[f.rstrip("_") + "_err"] = self.errors[f.rstrip("_")]
        out["converged"] = self.converged
        return out
