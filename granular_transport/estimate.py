r"""The one result type every method returns, and the one convergence policy applied to it.

A method (:mod:`granular_transport.solvers`) returns an :class:`Estimate` for a flat array of alpha
values: values, absolute error estimates, the method's own per-quantity objections (e.g. a Sonine
sequence that is not settling) and solver diagnostics (Newton status and residual, condition
numbers, positivity and branch checks of the HCS).  :func:`converged` turns it into flags, the same
way for every method:

.. math::
    \text{converged}_q = \text{finite}(v_q)\ \wedge\ \epsilon_q \le t_q
    \ \wedge\ (\text{ok}_q \vee \epsilon_q \le t_q/10)\ \wedge\ \text{solver\_ok},
    \qquad t_q = \max(r\,|v_q|, a),

with ``rtol`` = r and ``atol`` = a, :math:`\epsilon_q` the error estimate, ``ok`` the method's
per-quantity objection (e.g. an order sequence that is not settling; lifted where the estimate is
already ten times below the accepted error) and ``solver_ok`` every solver check.  A value whose check failed is never
converged, whatever its error estimate says.
"""
from dataclasses import dataclass, field

import numpy as np

#: Largest condition number (1-norm, equilibrated) of a Galerkin matrix accepted before a solve is flagged:
#: float64 keeps about 16 - log10(cond) digits of the solution, so 1e10 leaves >= 6 digits, enough
#: for every tolerance the library offers (the default rtol is 1e-2).
COND_MAX = 1e10


@dataclass
class Estimate:
    """Values with error estimates for a flat array of alpha values (the method interface's result).

    Attributes
    ----------
    alpha : numpy.ndarray
        Restitution coefficients, shape (n,).
    dim : int
        Dimension.
    method : str
        Registry name of the method.
    label : str
        Human-readable description including the resolution used (for warnings).
    values, errors : dict of str -> numpy.ndarray
        Quantity -> value and absolute error estimate, each shape (n,).
    ok : dict of str -> numpy.ndarray
        Quantity -> the method's own flag (True: no objection beyond the error estimate).
    solver_ok : numpy.ndarray
        Every solver check passed, shape (n,) bool.
    diagnostics : dict
        Solver details: per-alpha arrays (shape (n,)) and scalars, plus ``reasons`` (n,) object array
        of strings explaining failed checks ("" where none failed).
    options : dict
        The options the method ran with (after defaults).
    fixed : dict
        What the method fixes without options, reported in the result (e.g. the Sonine order N = 1,
        K = 2 and the weight of the named approximations).
    error_estimate : str
        How ``errors`` were obtained.
    distribution : callable or None
        HCS methods: ``distribution(c)`` gives the reduced velocity distribution phi at the speeds
        ``c`` (1-D array) for every alpha, shape (n, c.size); None where the method has none.
    """

    alpha: np.ndarray
    dim: int
    method: str
    label: str
    values: dict
    errors: dict
    ok: dict = field(default_factory=dict)
    solver_ok: np.ndarray = None
    diagnostics: dict = field(default_factory=dict)
    options: dict = field(default_factory=dict)
    fixed: dict = field(default_factory=dict)
    error_estimate: str = ""
    distribution: object = None

    def __post_init__(self):
        n = self.alpha.shape[0]
        if self.solver_ok is None:
            self.solver_ok = np.ones(n, dtype=bool)
        if "reasons" not in self.diagnostics:
            self.diagnostics["reasons"] = no_reasons(n)

    def flag(self, mask, reason):
        """Mark the alpha values where ``mask`` is True as failing a solver check, with ``reason``."""
        mask = np.asarray(mask, dtype=bool)
        self.solver_ok = self.solver_ok & ~mask
        reasons = self.diagnostics["reasons"]
        for i in np.flatnonzero(mask):
            reasons[i] = reason if not reasons[i] else reasons[i] + "; " + reason

    def take(self, index):
        """The estimate restricted to the alpha values ``index`` (integer array)."""
        def cut(v):
            return v[index] if isinstance(v, np.ndarray) and v.shape[:1] == self.alpha.shape else v

        return Estimate(alpha=self.alpha[index], dim=self.dim, method=self.method, label=self.label,
                        values={k: v[index] for k, v in self.values.items()},
                        errors={k: v[index] for k, v in self.errors.items()},
                        ok={k: v[index] for k, v in self.ok.items()}, solver_ok=self.solver_ok[index],
                        diagnostics={k: cut(v) for k, v in self.diagnostics.items()},
                        options=dict(self.options), fixed=dict(self.fixed), error_estimate=self.error_estimate,
                        distribution=None if self.distribution is None else _Restricted(self.distribution, index))


class _Restricted:
    """A distribution callable restricted to some of its alpha rows (keeps ``cmax``)."""

    def __init__(self, distribution, index):
        self.distribution, self.index = distribution, index
        self.cmax = getattr(distribution, "cmax", np.inf)

    def __call__(self, c):
        return self.distribution(c)[self.index]


def no_reasons(n):
    """An object array of n empty strings (``empty`` + ``fill``: three times faster than ``np.full``)."""
    reasons = np.empty(n, dtype=object)
    reasons.fill("")
    return reasons


def threshold(value, rtol, atol):
    """The accepted error max(rtol |value|, atol) (inf or NaN where the value is not finite)."""
    t = np.abs(value)
    t *= rtol
    return np.maximum(t, atol, out=t)


def converged(est, quantities, rtol, atol):
    """Per-quantity convergence flags of ``est`` under the library's single policy (module docstring).

    Parameters
    ----------
    est : Estimate
    quantities : sequence of str
        Quantities to judge (keys of ``est.values``).
    rtol, atol : float
        Relative accuracy and absolute floor.

    Returns
    -------
    dict of str -> numpy.ndarray of bool
    """
    out = {}
    for q in quantities:
        v, e = est.values[q], est.errors[q]
        t = threshold(v, rtol, atol)
        flag = e <= t  # False where e or v is NaN, and where e is inf unless t is
        flag &= t < np.inf  # v finite (then e <= t also means e finite)
        flag &= est.solver_ok
        if q in est.ok:
            flag &= est.ok[q] | (e <= 0.1 * t)
        out[q] = flag
    return out


def check_tolerances(rtol, atol):
    """Validate ``rtol`` in (0, 1) and ``atol`` in (0, 1): ValueError naming the parameter otherwise."""
    from granular_transport.validate import check_positive_float

    rtol = check_positive_float(rtol, "rtol")
    atol = check_positive_float(atol, "atol")
    if rtol >= 1:
        raise ValueError(f"rtol must be a relative accuracy in (0, 1), got {rtol!r}")
    if atol >= 1:
        raise ValueError(f"atol must be an absolute accuracy in (0, 1), got {atol!r}")
    return rtol, atol
