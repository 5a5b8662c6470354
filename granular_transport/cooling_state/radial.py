r"""Homogeneous cooling state without Sonine expansion: a log-density Petrov-Galerkin solver.

The scaled HCS distribution :math:`\phi(c)` (docs/theory.md, "Homogeneous cooling state") satisfies, in the collision-frequency
unit :math:`\nu_0`, the weak form (for every smooth test function :math:`\psi(c^2)`)

.. math::
    \zeta^*\,\langle x\,\psi'(x)\rangle_\phi + \frac{d+2}{4}\,R[\psi;\phi,\phi] = 0,
    \qquad x = c^2,

with :math:`R[\psi;\phi,\phi] = \sqrt{2\pi}\int d^dc_1 d^dc_2\,\phi(c_1)\phi(c_2)\,
\Theta(g_z)\,g_z\,[\psi(c_1'^2) - \psi(c_1^2)]` (the :math:`\hat\sigma = e_z` reduction of
:mod:`granular_transport.collision`, written for the distributions themselves instead of
:math:`P = \phi/\phi_M`), :math:`g_z = z_1 - z_2`, :math:`c_1'^2 = c_1^2 - 2\beta g_z z_1 + \beta^2 g_z^2`,
:math:`\beta = (1+\alpha)/2`.  :math:`\psi = x` gives :math:`\zeta^* = -\frac{d+2}{2d}R[x]`.

**Representation.**  :math:`\phi(c) = \exp(-w(c))` on :math:`[0, c_{max}]` (zero beyond), with

.. math::
    w = \sum_{k<M}\theta_k\,T_k\!\left(2\sigma/\sigma_{max} - 1\right),\qquad
    \sigma(x) = \sqrt{1 + x} - 1 .

:math:`\sigma` is analytic in :math:`x` at 0 (no cusp at c = 0), behaves like :math:`x/2` in the core
and like :math:`c` in the tail; the Maxwellian is exactly :math:`w = \sigma^2 + 2\sigma + {\rm const}`
and the exponential tail :math:`\phi\sim e^{-Ac}` is :math:`w \approx A\sigma`, so both limits are
low-degree polynomials in :math:`\sigma`.  No expansion of :math:`\phi/\phi_M` is used.

**Discretisation.**  Speeds: Gauss-Legendre nodes :math:`c_a` (N of them) on :math:`[0,c_{max}]`.
For every pair :math:`(c_a, c_b)` the angular average over the two independent directions
(:math:`\mu_i = \hat c_i\cdot e_z`, density :math:`\propto(1-\mu^2)^{(d-3)/2}`) is done exactly: the
inner :math:`\mu_2` integral runs over :math:`[-1, \min(1, c_1\mu_1/c_2)]` (the region
:math:`g_z > 0`) and the outer :math:`\mu_1` interval is split at :math:`\pm c_2/c_1`, so each piece
is smooth (d = 3: Gauss-Legendre in :math:`\mu`, exact for polynomial :math:`\psi`, exponentially
convergent for the analytic :math:`\psi` used; d = 2:
Gauss-Legendre in :math:`\theta=\arccos\mu`, outer pieces with a smoothing substitution that removes
the square-root end-point behaviour).  This gives a tensor :math:`T_{iab}` with
:math:`R[\psi_i] = \sum_{ab} f_a f_b T_{iab}`, :math:`f_a = W_a\phi(c_a)` (radial weight included).

**Equations.**  M + 1 unknowns :math:`(\theta_0..\theta_{M-1}, \zeta^*)`, M + 1 equations: the weak
form for the test functions :math:`\psi_i = T_i(2\sigma(x)/\sigma_{max} - 1)`, i = 1..M-1 (the trial
family: Galerkin in :math:`\sigma`; :math:`\psi_0 = 1` is conserved identically), plus
:math:`\langle 1\rangle = 1`, :math:`\langle c^2\rangle = d/2`.  (Legendre polynomials in x as test
functions, ``TEST_KIND = "x"``, do not converge at strong dissipation; see the docs page.)  Solved by damped Newton, continued in :math:`\alpha` from the
Maxwellian at :math:`\alpha = 1`.

**Error estimate.**  The solution at resolution level L is compared with level L - 1
(``RESOLUTIONS``) and with level L at M - 2 coefficients of w (:func:`comparison_resolutions`);
``*_err`` are the larger absolute differences.

See ``docs/beyond_sonine.md`` for the alternatives that were tried and the measurements.
"""
from dataclasses import dataclass, field
from functools import lru_cache
import time

import numpy as np
from numpy.polynomial import chebyshev as _cheb

from granular_transport.collision.radial_quadrature import (TEST_KIND, Store, collision_tensor, radial_rule,
                                                         test_drift)
from granular_transport.validate import check_alpha, check_dim

#: Resolution ladder (N radial nodes, M coefficients of w, c_max).  Level L is reported, L - 1 gives the
#: error estimate.
RESOLUTIONS = {
    2: {0: (32, 6, 8.0), 1: (40, 8, 8.0), 2: (48, 10, 9.0), 3: (64, 10, 9.0), 4: (80, 12, 9.0)},
    3: {0: (32, 6, 8.0), 1: (40, 8, 8.0), 2: (48, 10, 9.0), 3: (64, 10, 9.0), 4: (80, 12, 9.0)},
}
DEFAULT_LEVEL = 2


#: alpha step of the continuation from the Maxwellian at alpha = 1.
ALPHA_STEP = 0.1
#: A continuation step whose Newton solve ends above this residual is halved (at most MAX_HALVINGS
#: times): measured at level 4, d = 2, the step 0.9 -> 0.8094 diverges while two half steps converge.
RETRY_RESIDUAL = 1e-10
MAX_HALVINGS = 6


def scalar_alpha(alpha):
    """One restitution coefficient, checked by the project's shared validator."""
    a = check_alpha(alpha)
    if a.shape != ():
        raise ValueError(f"alpha must be a single value in [0, 1] for the radial solver, got shape {a.shape}")
    return float(a)


#: Collision tensors T(alpha) by (alpha, dim, N, M, cmax), computed one at a time by
#: :class:`_Discretisation` or many at once by :func:`granular_transport.ce.radial.prepare`.
TENSORS = Store(256)


def tensor_key(alpha, dim, n, m, cmax):
    """Canonical key of :data:`TENSORS`."""
    return (float(alpha), int(dim), int(n), int(m), float(cmax))


class _Discretisation:
    """Everything that depends on (alpha, dim, N, M, cmax) but not on the unknowns."""

    def __init__(self, alpha, dim, n, m, cmax):
        self.alpha, self.dim, self.n, self.m, self.cmax = alpha, dim, n, m, cmax
        self.c, self.w = radial_rule(n, cmax, dim)
        self.x = self.c ** 2
        self.X = cmax ** 2
        key = tensor_key(alpha, dim, n, m, cmax)
        self.T = TENSORS.get(key)
        if self.T is None:  # the tests are nested: a tensor with more of them contains this one
            wider = (TENSORS.get(tensor_key(alpha, dim, n, m + j, cmax)) for j in range(1, 9))
            self.T = next((T[:m] for T in wider if T is not None), None)
        if self.T is None:
            self.T = collision_tensor(self.c, alpha, dim, m, self.X)
            TENSORS.put(key, self.T)
        self.Ts = self.T + self.T.transpose(0, 2, 1)
        self.D = test_drift(self.x, m, self.X)
        self.smax = np.sqrt(1.0 + cmax ** 2) - 1.0
        self.B = _cheb.chebvander(2.0 * self.sigma(self.x) / self.smax - 1.0, m - 1)

    @staticmethod
    def sigma(x):
        return np.sqrt(1.0 + x) - 1.0

    def w_of_c(self, theta, c):
        """w(c) = -ln phi(c) from the coefficients."""
        return log_density(theta, c, self.cmax)

    def slope(self, theta, c):
        """Local tail slope A(c) = -d ln phi / dc."""
        c = np.asarray(c, dtype=float)
        s = self.sigma(c * c)
        dw_ds = _cheb.chebval(2.0 * s / self.smax - 1.0, _cheb.chebder(theta)) * 2.0 / self.smax
        return dw_ds * c / np.sqrt(1.0 + c * c)

    def maxwellian_theta(self):
        return np.linalg.lstsq(self.B, self.x + 0.5 * self.dim * np.log(np.pi), rcond=None)[0]

    def residual(self, theta, zeta, jac=True):
        k = (self.dim + 2) / 4.0
        with np.errstate(over="ignore", invalid="ignore"):
            f = self.w * np.exp(-self.B @ theta)
        if not np.all(np.isfinite(f)):
            return np.full(self.m + 1, np.inf), None
        F = np.concatenate([k * np.einsum("a,iab,b->i", f, self.T[1:], f) + zeta * (self.D[1:] @ f),
                            [f.sum() - 1.0, f @ self.x - 0.5 * self.dim]])
        if not jac:
            return F, None
        m = self.m
        Jf = np.empty((m + 1, self.n))
        Jf[:m - 1] = k * np.einsum("iab,b->ia", self.Ts[1:], f) + zeta * self.D[1:]
        Jf[m - 1] = 1.0
        Jf[m] = self.x
        J = np.zeros((m + 1, m + 1))
        J[:, :m] = Jf @ (-f[:, None] * self.B)
        J[:m - 1, m] = self.D[1:] @ f
        return F, J

    def newton(self, theta, zeta, maxit=60, tol=1e-13):
        """Damped Newton with backtracking on the residual norm; returns (theta, zeta, |F|, iterations)."""
        F, J = self.residual(theta, zeta)
        norm = np.linalg.norm(F)
        it = 0
        for it in range(1, maxit + 1):
            try:
                dx = np.linalg.solve(J, F)
            except np.linalg.LinAlgError:
                dx = np.linalg.lstsq(J, F, rcond=None)[0]
            lam = 1.0
            while True:
                th_new, z_new = theta - lam * dx[:-1], zeta - lam * dx[-1]
                F_new, _ = self.residual(th_new, z_new, jac=False)
                with np.errstate(over="ignore", invalid="ignore"):
                    n_new = np.linalg.norm(F_new)
                if np.isfinite(n_new) and (n_new < norm or lam < 1e-3):
                    break
                lam *= 0.5
            theta, zeta = th_new, z_new
            F, J = self.residual(theta, zeta)
            norm = np.linalg.norm(F)
            if norm < tol or np.max(np.abs(lam * dx)) < 1e-15:
                break
        return theta, zeta, norm, it

    def moments(self, theta):
        f = self.w * np.exp(-self.B @ theta)
        d = self.dim
        m4, m6 = f @ self.x ** 2, f @ self.x ** 3
        a2 = 4.0 * m4 / (d * (d + 2)) - 1.0
        a3 = 1.0 + 3.0 * a2 - 8.0 * m6 / (d * (d + 2) * (d + 4))
        return a2, a3


def log_density(theta, c, cmax):
    r"""w(c) = -ln phi(c) = sum_q theta_q T_q(2 sigma/sigma_max - 1), :math:`\sigma = \sqrt{1+c^2} - 1`.

    ``theta`` shape (M,) (result shaped like c) or (n, M) (one row per alpha; result (n, c.size)); speeds ``c`` in
    [0, cmax], the grid of the discretisation.
    """
    c = np.asarray(c, dtype=float)
    smax = np.sqrt(1.0 + cmax * cmax) - 1.0
    y = 2.0 * (np.sqrt(1.0 + c * c) - 1.0) / smax - 1.0
    theta = np.asarray(theta, dtype=float)
    if theta.ndim == 1:
        return _cheb.chebval(y, theta)
    return theta @ _cheb.chebvander(y.ravel(), theta.shape[1] - 1).T


class LogDensity:
    """phi(c) = exp(-w(c)) of :func:`log_density` for every row of ``theta`` (n, M): a callable c -> (n, c.size).

    ``cmax``: the largest speed of the discretisation, beyond which phi is not defined.
    """

    def __init__(self, theta, cmax):
        self.theta = np.atleast_2d(np.asarray(theta, dtype=float))
        self.cmax = float(cmax)

    def __call__(self, c):
        return np.exp(-log_density(self.theta, np.asarray(c, dtype=float).ravel(), self.cmax))


def tail_amplitude(distribution, slope, c):
    """B of phi ~ B exp(-A c) at speed c, from phi(c) and the local slope A there (per alpha)."""
    return distribution(np.array([float(c)]))[:, 0] * np.exp(np.asarray(slope) * c)


@lru_cache(maxsize=64)
def _discretisation(alpha, dim, n, m, cmax):
    return _Discretisation(alpha, dim, n, m, cmax)


#: Solved states {(dim, resolution): {alpha: (theta, zeta)}}: later calls continue from the nearest
#: solved alpha on the path (results do not depend on the call order: each path point is solved to
#: machine precision from its predecessor).
SOLVED = {}


def clear_caches():
    """Forget every solved state, collision tensor and discretisation (for timing and memory studies)."""
    SOLVED.clear()
    TENSORS.clear()
    _discretisation.cache_clear()


def continuation_path(alpha, step=ALPHA_STEP):
    """Continuation path 1 > ... > alpha on the grid 1 - j*step (alpha itself last)."""
    k = int(np.ceil((1.0 - alpha) / step - 1e-9))
    pts = [round(1.0 - j * step, 12) for j in range(1, k)]
    return [p for p in pts if p > alpha] + [float(alpha)]


def solve_level(alpha, dim, resolution, step=ALPHA_STEP):
    """Solve the HCS at one resolution (N, M, cmax) by continuation in alpha from the Maxwellian.

    Parameters
    ----------
    alpha : float
        Restitution coefficient in [0, 1].
    dim : {2, 3}
        Dimension.
    resolution : tuple
        (N radial nodes, M coefficients of w, cmax).
    step : float
        Continuation step in alpha.

    Returns
    -------
    dict
        a2, a3, zeta, theta, residual (2-norm of the discrete equations), iterations (Newton steps
        on the path), the discretisation object ``disc``.
    """
    n, m, cmax = resolution
    key = (dim, (int(n), int(m), float(cmax)), float(step))
    cache = SOLVED.setdefault(key, {})
    theta = zeta = None
    total_it = 0
    res = 0.0
    prev = None

    def advance(a, theta, zeta, depth):
        """Newton at ``a`` from the solution (theta, zeta) at ``prev``; halves the step where it fails."""
        disc = _discretisation(float(a), dim, int(n), int(m), float(cmax))
        new_theta, new_zeta, new_res, it = disc.newton(theta, zeta)
        if (new_res < RETRY_RESIDUAL and np.isfinite(new_zeta)) or prev is None or depth >= MAX_HALVINGS:
            return new_theta, new_zeta, new_res, it
        mid = 0.5 * (prev_alpha[0] + a)
        t_mid, z_mid, r_mid, it_mid = advance(mid, theta, zeta, depth + 1)
        prev_alpha[0] = mid
        t_new, z_new, r_new, it_new = advance(a, t_mid, z_mid, depth + 1)
        return t_new, z_new, r_new, it + it_mid + it_new

    prev_alpha = [None]
    for a in continuation_path(float(alpha), step):
        if a in cache:
            theta, zeta, res = cache[a]
            prev = prev_alpha[0] = a
            continue
        if theta is None:
            disc = _discretisation(float(a), dim, int(n), int(m), float(cmax))
            theta = disc.maxwellian_theta()
            zeta = (dim + 2) / (4.0 * dim) * (1.0 - a * a)
        theta, zeta, res, it = advance(a, theta, zeta, 0)
        total_it += it
        cache[a] = (theta, zeta, res)
        prev = prev_alpha[0] = a
    disc = _discretisation(float(alpha), dim, int(n), int(m), float(cmax))
    a2, a3 = disc.moments(theta)
    return {"a2": a2, "a3": a3, "zeta": zeta, "theta": theta, "residual": res,
            "iterations": total_it, "disc": disc}


def comparison_resolutions(resolution, previous):
    """The resolutions the error estimate of ``resolution`` (N, M, cmax) compares with.

    ``previous`` (level L - 1) and the same (N, cmax) with M - 2 coefficients of w.  The second is
    needed because consecutive levels need not change M (L2 -> L3 changes only N): measured at
    d = 3, alpha = 0, |L3 - L2| = 8e-8 relative while L3 differs from L4 (M = 12) by 3.4e-6.  Its
    collision tensor is a slice of the one at M (nested tests), so it costs only a Newton solve.
    """
    n, m, cmax = resolution
    return [tuple(previous), (int(n), int(m) - 2, float(cmax))]


def tail_slope_vne(zeta, dim):
    r"""Asymptotic tail slope A of van Noije & Ernst in nu0 units: sqrt(2)(d+2)Gamma(d/2)/(4 Gamma((d+1)/2) zeta*)."""
    from scipy.special import gamma

    return np.sqrt(2.0) * (dim + 2) * gamma(dim / 2.0) / (4.0 * gamma((dim + 1) / 2.0) * zeta)


@dataclass
class RadialHCSResult:
    """Homogeneous cooling state from the log-density radial solver (:func:`hcs_radial`).

    Attributes
    ----------
    alpha : float
        Restitution coefficient [-].
    dim : int
        Dimension.
    a2, a3 : float
        Sonine coefficients from the moments: a2 = 4<c^4>/(d(d+2)) - 1,
        <c^6> = d(d+2)(d+4)(1 + 3 a2 - a3)/8 [-].
    zeta : float
        Reduced cooling rate zeta* = zeta/nu0 [-].
    a2_err, a3_err, zeta_err : float
        Resolution error estimates: the larger of |value(level) - value(level - 1)| and
        |value(level) - value(level with M - 2)| (:func:`comparison_resolutions`).
    tail_slope : float
        Local slope A(c) = -d ln phi/dc at ``tail_c`` [-].
    tail_slope_err : float
        Its largest change to the comparison resolutions (as for a2_err).
    tail_c : float
        Speed at which ``tail_slope`` is evaluated.
    tail_slope_vne : float
        Asymptotic van Noije-Ernst slope from ``zeta`` (for comparison; reached only as c -> oo).
    c, phi : numpy.ndarray
        The distribution phi(c) (d-dimensional density, normalised to 1) on a grid of speeds.
    resolution : tuple
        (N, M, cmax) of the reported level.
    level : int
        Resolution level (``RESOLUTIONS``).
    converged : bool
        a2_err and zeta_err below ``rtol`` relative (floor ``atol``) and the Newton residuals small.
    residual : float
        Residual norm of the discrete equations at the reported level.
    metadata : dict
        Method, timings, per-level values.
    """

    alpha: float
    dim: int
    a2: float
    a3: float
    zeta: float
    a2_err: float
    a3_err: float
    zeta_err: float
    tail_slope: float
    tail_slope_err: float
    tail_c: float
    tail_slope_vne: float
    c: np.ndarray
    phi: np.ndarray
    resolution: tuple
    level: int
    converged: bool
    residual: float
    metadata: dict = field(default_factory=dict)

    def phi_of(self, c):
        """phi at arbitrary speeds c <= cmax (exp of the fitted w)."""
        disc = self.metadata["_disc"]
        c = np.asarray(c, dtype=float)
        return np.where(c <= disc.cmax, np.exp(-disc.w_of_c(self.metadata["_theta"], c)), 0.0)

    def as_dict(self):
        """Flat mapping: alpha, a2, a3, zeta, their errors, tail slope, converged."""
        return {k: getattr(self, k) for k in ("alpha", "a2", "a3", "zeta", "a2_err", "a3_err", "zeta_err",
                                              "tail_slope", "tail_slope_err", "converged")}


def hcs_radial(alpha, dim=3, resolution=DEFAULT_LEVEL, rtol=1e-4, atol=1e-7, tail_c=5.0, n_grid=200):
    r"""Homogeneous cooling state without the Sonine expansion (log-density Petrov-Galerkin).

    Parameters
    ----------
    alpha : float
        Restitution coefficient in [0, 1].
    dim : {2, 3}
        Spatial dimension.
    resolution : int or tuple
        Level of ``RESOLUTIONS`` (1..3; the error estimate compares with level - 1), or an explicit
        pair of tuples ((N, M, cmax), (N', M', cmax')): reported and comparison resolution.
    rtol, atol : float
        Thresholds for ``converged`` on a2_err and zeta_err (relative, with absolute floor).
    tail_c : float
        Speed at which the local tail slope is reported.
    n_grid : int
        Number of points of the returned phi grid on [0, cmax].

    Returns
    -------
    RadialHCSResult

    Notes
    -----
    Cost (2 cores): level 2 at alpha = 0 from a fresh process about 2 s (the continuation path from
    alpha = 1 in steps of 0.1 is solved at levels 1 and 2); solved path points are cached and reused,
    so a further alpha costs about 0.2 s.  Many alpha values: ``hcs(alpha, method="radial")``
    computes the collision tensors of each batch together.

    References
    ----------
    T. P. C. van Noije and M. H. Ernst, Granular Matter 1, 57 (1998) (tail slope).

    Examples
    --------
    >>> r = hcs_radial(0.9, dim=3, resolution=1)
    >>> abs(r.a2 - (-0.0157944)) < 2e-6
    True
    """
    alpha = scalar_alpha(alpha)
    dim = check_dim(dim)
    if isinstance(resolution, (int, np.integer)):
        level = int(resolution)
        if level not in RESOLUTIONS[dim] or level - 1 not in RESOLUTIONS[dim]:
            raise ValueError(f"resolution level must be in 1..{max(RESOLUTIONS[dim])}, got {level}")
        res_hi, res_lo = RESOLUTIONS[dim][level], RESOLUTIONS[dim][level - 1]
    else:
        level = -1
        res_hi, res_lo = tuple(resolution[0]), tuple(resolution[1])
    t0 = time.perf_counter()
    hi = solve_level(alpha, dim, res_hi)
    t1 = time.perf_counter()
    others = [solve_level(alpha, dim, r) for r in
              (comparison_resolutions(res_hi, res_lo) if level >= 0 else [res_lo])]
    t2 = time.perf_counter()
    lo = others[0]
    disc = hi["disc"]
    slope = float(disc.slope(hi["theta"], tail_c))
    slope_lo = float(lo["disc"].slope(lo["theta"], tail_c))
    slope_err = max(abs(slope - float(o["disc"].slope(o["theta"], tail_c))) for o in others)
    errs = {k: max(abs(hi[k] - o[k]) for o in others) for k in ("a2", "a3", "zeta")}
    small_res = max(hi["residual"], *(o["residual"] for o in others)) < 1e-10
    converged = bool(small_res and errs["a2"] <= max(rtol * abs(hi["a2"]), atol)
                     and errs["zeta"] <= max(rtol * abs(hi["zeta"]), atol))
    cg = np.linspace(0.0, disc.cmax, n_grid)
    phi = np.exp(-disc.w_of_c(hi["theta"], cg))
    meta = {"method": "radial log-density Petrov-Galerkin", "test_functions": TEST_KIND,
            "resolution_lo": res_lo, "time_hi_s": t1 - t0, "time_comparison_s": t2 - t1,
            "error_estimate": "max |value - value at the comparison resolutions| "
                              + str(comparison_resolutions(res_hi, res_lo) if level >= 0 else [res_lo]),
            "lo": {k: lo[k] for k in ("a2", "a3", "zeta")}, "tail_slope_lo": slope_lo,
            "newton_iterations": hi["iterations"], "_disc": disc, "_theta": hi["theta"],
            "max_residual": max(hi["residual"], *(o["residual"] for o in others))}
    return RadialHCSResult(
        alpha=alpha, dim=dim, a2=float(hi["a2"]), a3=float(hi["a3"]), zeta=float(hi["zeta"]),
        a2_err=float(errs["a2"]), a3_err=float(errs["a3"]), zeta_err=float(errs["zeta"]),
        tail_slope=slope, tail_slope_err=slope_err, tail_c=float(tail_c),
        tail_slope_vne=float(tail_slope_vne(hi["zeta"], dim)) if hi["zeta"] > 0 else np.inf,
        c=cg, phi=phi, resolution=res_hi, level=level, converged=converged,
        residual=float(hi["residual"]), metadata=meta)
