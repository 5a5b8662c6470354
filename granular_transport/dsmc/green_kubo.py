r"""Navier-Stokes transport coefficients of the dilute granular gas by Green-Kubo in the DSMC HCS.

The Chapman-Enskog equations of ``docs/theory.md`` ("The scaled equations actually solved") are
:math:`(\Lambda - \lambda_X)X = S_X` with :math:`\Lambda X = L^*X + \frac{\zeta^*}{2}\partial_c\cdot(cX)`,
:math:`\lambda_C = -\zeta^*/2`, :math:`\lambda_A = +\zeta^*/2`, and for B the coupling
:math:`\Lambda B = S_B + \zeta^* A`. Their solutions are time integrals,
:math:`X = \int_0^\infty ds\, e^{\lambda_X s} e^{-\Lambda s} S_X`, and :math:`e^{-\Lambda s}` is
the relaxation of a small perturbation of the one-particle distribution in the rescaled
(stationary) homogeneous cooling state, which the DSMC simulates. With the normalised
correlation functions :math:`C_X(s) = \langle\psi_X, e^{-\Lambda s}S_X\rangle`
(:math:`\psi_C = D`, :math:`\psi_{A,B} = c^2c`):

.. math::
    \eta^* = -\tfrac{2}{(d-1)(d+2)}\int_0^\infty ds\,e^{-\zeta^*s/2}C_C(s),\qquad
    \kappa^* = -P\int_0^\infty ds\,e^{\zeta^*s/2}C_A(s),

    \mu^* = -P\int_0^\infty ds\,\big[C_B(s) + 2(e^{\zeta^*s/2}-1)C_A(s)\big],\qquad P = \tfrac{4(d-1)}{d^2(d+2)} .

:math:`C_X(s)` is measured as the correlation of the total flux :math:`\Psi(t+s)=\sum_n\psi(c_n)`
with a time-origin variable :math:`\sum_k b_k X_k(t)`, :math:`X_k = \sum_n \chi_k(c_n)` in a small
basis (tensor :math:`D c^{2k}`, vector :math:`c\,c^{2k}`), whose coefficients :math:`b_k` make the
initial perturbation it represents equal to :math:`S_X` in every basis moment, using the
*measured total* equal-time covariances (self and pair parts). This removes the order-one effect
of the collision-generated pair correlations of the finite rescaled gas (``docs/theory.md``,
"Green-Kubo formulas for the cooling state", derives it). The targets
:math:`\langle\theta_p, S_X\rangle` are one-particle moments by integration by parts.

Requires numba (extra ``fast``): the collision loop is :func:`granular_transport.dsmc.gk_kernels.gk_replicas`.

References
----------
J. W. Dufty, A. Baskaran and J. J. Brey, Phys. Rev. E 77, 031310 (2008) (linear response and
Green-Kubo expressions for granular fluids);
J. J. Brey, M. J. Ruiz-Montero, P. Maynar and M. I. García de Soria, J. Phys.: Condens. Matter
17, S2489 (2005) (Green-Kubo relations and velocity correlations in the dilute HCS);
C. L. Pekeris and Z. Alterman, Proc. Natl. Acad. Sci. USA 43, 998 (1957) (elastic values).
"""
import math
import time

import numpy as np

from granular_transport import validate as _validate
from granular_transport.dsmc.homogeneous import (check_alpha_scalar, check_range, check_seed, check_workers,
                                                 numba_available)
from granular_transport.results import warn_not_converged

__all__ = ["transport", "GreenKuboResult", "first_sonine_rates", "MIN_WINDOWS_PER_REPLICA", "MIN_ERROR_RATIO"]

#: Fewest integration windows (of the longest-window coefficient) one replica must span for its
#: error bar to be trusted (``diagnostics["windows_per_replica"]``; docs/dsmc.md 6.4).
MIN_WINDOWS_PER_REPLICA = 100.0
#: Smallest accepted ratio of the jackknife error to the a-priori Gaussian estimate
#: (``diagnostics["error_ratio"]``): a smaller jackknife error is not a measurement of the noise.
MIN_ERROR_RATIO = 0.3


class GreenKuboResult:
    r"""Outcome of :func:`transport`.

    Attributes
    ----------
    alpha, dim : float, int
        Restitution coefficient [-] and dimension [-].
    eta, eta_err, kappa, kappa_err, mu, mu_err : float
        :math:`\eta^*, \kappa^*, \mu^*` [-] (``docs/theory.md`` reduced units) and their
        jackknife standard errors over the independent replicas [-].
    eta_naive, kappa_naive, mu_naive : float
        The same with the time-origin variable built from one-particle (self) equal-time
        moments only, i.e. ignoring the pair correlations of the finite gas (for comparison).
    a2, a2_err, zeta, zeta_err : float
        HCS Sonine coefficient :math:`a_2` [-] and reduced cooling rate :math:`\zeta^*` [-]
        (from the energy lost per unit scaled time) of the same runs.
    window : dict
        Integration window [1/nu0] per coefficient (keys ``eta``, ``kappa``, ``mu``).
    tail : dict
        Per coefficient: fitted decay rate ``rate`` [nu0] of the integrand on the second half of
        the window, the analytic tail added beyond the window ``tail`` [-] and its fraction
        ``tail_fraction`` [-].
    basis_check : dict
        ``{k: {"eta", "kappa", "mu"}}`` from the same run with only the first k time-origin
        basis functions, k = 1..basis (convergence of the moment matching).
    decaying : dict
        Per coefficient: False where the integrand (times its exponential factor) stops decaying
        inside the measured range (fitted rate <= 0, or the integrand at the window end is
        above 10% of its largest value); the value is then unreliable. mu* inherits kappa*'s flag.
    times : numpy.ndarray
        Lags s [1/nu0] of the integrands (up to the longer sector's longest lag).
    integrand : dict
        Integrands of eta*, kappa*, mu* on ``times`` (already multiplied by their exponential
        factor and normalisation, so that each coefficient is their integral; NaN beyond the
        sector's own longest lag, ``metadata["max_lag_eta"]`` or ``["max_lag_kappa"]``), and ``A``, ``B``:
        :math:`-P C_A`, :math:`-P C_B`; mu* is computed as
        :math:`2\kappa^* + \int(-PC_B) - 2\int(-PC_A)` (same value, better-behaved tails).
    particles, replicas : int
        Particles per replica and number of replicas.
    collisions : float
        Mean collisions per particle per replica after burn-in.
    accumulators : dict
        Raw per-replica sums of the run (correlations, equal-time matrices, moments, counters),
        enough to redo the analysis with another window or basis.
    metadata : dict
        Seed, basis size, time step, timing, collision counts.
    diagnostics : dict
        Trust in the error bars (``docs/dsmc.md`` 6.4): ``windows_per_replica`` (scaled run time of
        one replica over the longest integration window), ``lags_per_replica`` (over ``max_lag``),
        ``expected_err`` (a-priori Gaussian estimate of the eta*, kappa* errors from the measured
        integrand, its decay rate, window, number of flux components and total run time),
        ``error_ratio`` (jackknife error over that estimate), ``not_decaying`` (coefficients whose
        integrand times its exponential factor stops decaying inside the measured range),
        ``run_too_short`` and ``messages`` (the reasons; also emitted as a
        :class:`~granular_transport.results.NotConvergedWarning`).
    run_too_short : bool
        True when a replica spans fewer than :data:`MIN_WINDOWS_PER_REPLICA` integration windows,
        or a jackknife error is below :data:`MIN_ERROR_RATIO` times its a-priori estimate, or a
        value is not finite: the error bars (and possibly the values) are not to be trusted.
    """

    def __init__(self, **kw):
        for key, value in kw.items():
            setattr(self, key, value)

    @classmethod
    def from_accumulators(cls, accumulators, alpha, dim, particles, *, basis=None, window=None,
                          window_factor=4.0, metadata=None):
        """Redo the analysis of a run from its ``accumulators`` (e.g. saved to disk).

        ``basis`` (<= the run's) and ``window`` [1/nu0] as in :func:`transport`; ``window_factor``:
        the default windows in units of the lag at which each integrand falls below 1/e (4). The
        values are identical to the run's own result when these are left at the run's settings.
        """
        return _analyse(float(alpha), int(dim), int(particles), accumulators, basis=basis, window=window,
                        window_factor=window_factor, metadata=metadata, stacklevel=3)

    def reanalyse(self, *, basis=None, window=None, window_factor=4.0):
        """The same run analysed with another basis size (<= the run's), window [1/nu0] or window factor."""
        return _analyse(self.alpha, self.dim, self.particles, self.accumulators, basis=basis, window=window,
                        window_factor=window_factor, metadata=self.metadata, stacklevel=3)

    def as_dict(self):
        """Flat ``{column: float}`` of the scalar results."""
        keys = ("alpha", "dim", "eta", "eta_err", "kappa", "kappa_err", "mu", "mu_err", "eta_naive",
                "kappa_naive", "mu_naive", "a2", "a2_err", "zeta", "zeta_err", "particles", "replicas",
                "collisions")
        out = {k: float(getattr(self, k)) for k in keys}
        for k in ("eta", "kappa", "mu"):
            out[f"window_{k}"] = float(self.window[k])
            out[f"tail_fraction_{k}"] = float(self.tail[k]["tail_fraction"])
            out[f"decaying_{k}"] = float(self.decaying[k])
        out["run_too_short"] = float(self.run_too_short)
        out["windows_per_replica"] = float(self.diagnostics["windows_per_replica"])
        for k in ("eta", "kappa"):
            out[f"expected_err_{k}"] = float(self.diagnostics["expected_err"][k])
            out[f"error_ratio_{k}"] = float(self.diagnostics["error_ratio"][k])
        return out

    def __repr__(self):
        return (f"GreenKuboResult(alpha={self.alpha}, dim={self.dim}, eta={self.eta:.4f}+-{self.eta_err:.4f}, "
                f"kappa={self.kappa:.4f}+-{self.kappa_err:.4f}, mu={self.mu:.4f}+-{self.mu_err:.4f}, "
                f"a2={self.a2:.4f}, zeta={self.zeta:.4f})")


def first_sonine_rates(alpha, dim):
    r"""A-priori decay rates [nu0] of the three integrands at first Sonine order (to size the lags).

    Parameters
    ----------
    alpha : float
        Restitution coefficient [-].
    dim : {2, 3}
        Dimension [-].

    Returns
    -------
    dict
        ``eta``: :math:`\nu_\eta^* - \zeta^*/2`; ``kappa`` and ``mu``:
        :math:`\nu_\kappa^* - 2\zeta^*` (first Sonine formulas of ``docs/theory.md`` with the
        van Noije-Ernst :math:`a_2`).
    """
    a, d = float(alpha), int(dim)
    a2 = 16 * (1 - a) * (1 - 2 * a * a) / (9 + 24 * d - a * (41 - 8 * d) + 30 * a * a * (1 - a))
    zeta = (d + 2) / (4 * d) * (1 - a * a) * (1 + 3 * a2 / 16)
    nu_eta = 3 / (4 * d) * (1 - a + 2 * d / 3) * (1 + a) * (1 - a2 / 32)
    nu_kap = (1 + a) / d * ((d - 1) / 2 + 3 * (d + 8) * (1 - a) / 16 + (4 + 5 * d - 3 * (4 - d) * a) / 512 * a2)
    return {"eta": nu_eta - zeta / 2, "kappa": nu_kap - 2 * zeta, "mu": nu_kap - 2 * zeta}


def _diagnostics(alpha, d, R, run_tau, max_lag, full, errors, windows, tails, decaying, rates):
    """Whether the error bars of a run can be trusted (see GreenKuboResult.diagnostics)."""
    zeta = float(full["zeta"])
    omega = (d + 2) / 4.0
    longest = max(windows["eta"], windows["kappa"])
    n_win = run_tau / longest
    expected, ratio = {}, {}
    # Gaussian estimate (a priori: first-Sonine rates, exact C(0)): the noise of a measured correlation C(s) at any lag has variance
    # ~ C(0)^2 tau_c / (n R T) (n independent flux components, total time R T), correlated over tau_c,
    # so the integral of w(s) C(s) over the window W has variance ~ 2 tau_c^2 C(0)^2 int_0^W w^2 ds / (n R T).
    for c, sign, ncomp in (("eta", -1.0, (d - 1) * (d + 2) / 2.0), ("kappa", 1.0, float(d))):
        y0 = float(full["integrand"][c][0])      # exact by construction of the time-origin variable
        bare = rates[c] + sign * 0.5 * zeta       # a-priori (first Sonine) decay rate of C itself
        if not bare > 0:
            bare = 4.0 / windows[c]               # the 1/e lag of the default window
        W = windows[c]
        w2 = W if zeta == 0 else (math.exp(sign * zeta * W) - 1.0) / (sign * zeta)
        expected[c] = abs(y0) / bare * math.sqrt(2.0 * w2 / (ncomp * R * run_tau))
        ratio[c] = errors[c] / expected[c] if expected[c] > 0 else float("nan")
    not_decaying = [c for c in ("eta", "kappa", "mu") if not decaying[c]]
    messages = []
    if n_win < MIN_WINDOWS_PER_REPLICA:
        need = MIN_WINDOWS_PER_REPLICA * longest * omega
        messages.append(f"run too short: one replica spans {n_win:.0f} integration windows of {longest:.1f}/nu0 "
                        f"(at least {MIN_WINDOWS_PER_REPLICA:.0f} needed, i.e. collisions >= {need:.0f} "
                        "per particle); the jackknife error bars are not reliable")
    for c in ("eta", "kappa"):
        if np.isfinite(ratio[c]) and ratio[c] < MIN_ERROR_RATIO:
            messages.append(f"the {c}* jackknife error {errors[c]:.2g} is {ratio[c]:.2f} times its a-priori estimate "
                            f"{expected[c]:.2g}: the error bar is not a measurement of the noise")
    finite = all(np.isfinite(full[c]) and np.isfinite(errors[c]) for c in ("eta", "kappa", "mu"))
    if not finite:
        messages.append("a coefficient or its error is not finite (lags without time origins: run shorter than max_lag)")
    too_short = bool(messages)
    if not_decaying:
        messages.append("the integrand (times its exponential factor) of " + ", ".join(f"{c}*" for c in not_decaying)
                        + " stops decaying inside the measured range; that value is unreliable")
    return {"windows_per_replica": float(n_win), "lags_per_replica": float(run_tau / max_lag),
            "expected_err": expected, "error_ratio": ratio, "not_decaying": not_decaying,
            "run_too_short": too_short, "messages": messages,
            "thresholds": {"windows_per_replica": MIN_WINDOWS_PER_REPLICA, "error_ratio": MIN_ERROR_RATIO}}


def _integrate(y, dt, window, fixed=None):
    """Integral of y (grid k*dt) over [0, window] (Simpson) plus an exponential tail.

    The tail A exp(-r s) is fitted (least squares on log y) over the second half of the window;
    returns (value, info dict). ``fixed`` = (rate, amplitude) reuses a fit (jackknife).
    """
    nw = int(round(window / dt))
    nw = max(2, min(nw, y.size - 1))
    if nw % 2:
        nw -= 1
    seg = y[: nw + 1]
    simpson = dt / 3.0 * (seg[0] + seg[-1] + 4.0 * seg[1:-1:2].sum() + 2.0 * seg[2:-1:2].sum())
    if fixed is None:
        lo = nw // 2
        s = np.arange(lo, nw + 1) * dt
        yy = y[lo: nw + 1]
        ok = yy > 0
        rate, decaying = float("nan"), False
        if ok.sum() >= 3:
            slope, icpt = np.polyfit(s[ok], np.log(yy[ok]), 1)
            rate = -float(slope)
            decaying = bool(rate > 0 and abs(y[nw]) < 0.1 * np.abs(seg).max())
    else:
        rate, decaying = fixed
    # amplitude of the tail at the window end from the local mean of the data (less noisy than one point)
    k0 = max(0, nw - max(2, nw // 10))
    ym = float(np.mean(y[k0: nw + 1]))
    sm = 0.5 * (k0 + nw) * dt
    if decaying and rate > 0:
        tail = ym * math.exp(-rate * (nw * dt - sm)) / rate
    else:
        tail = 0.0
    value = simpson + tail
    info = {"window": nw * dt, "rate": rate, "tail": tail,
            "tail_fraction": tail / value if value != 0 else float("nan")}
    return value, info, (rate, decaying)


def _coefficients(S, d, N, K, dt, windows=None, fits=None, window_factor=4.0):
    """eta*, kappa*, mu* (and naive versions) from pooled accumulators S (sums over replicas).

    Only the first K basis functions are used (K may be smaller than the run's basis).
    """
    ns = S["info"][0]
    cnt = S["cnt"]
    L = cnt.size
    Lt, Lv = S["ctens"].shape[-1], S["cvec"].shape[-1]     # each sector's lags (<= L)
    Ct = S["ctens"][:K] / (cnt[None, :Lt] * N)
    Cv = S["cvec"][:K] / (cnt[None, :Lv] * N)
    Mt = S["mtens"][:K, :K] / (ns * N)
    Mv = S["mvec"][:K, :K] / (ns * N)
    mom = S["scal"] / ns                       # mom[m] = <c^(2(m+1))>
    run_tau = S["run_tau"]
    zeta = S["info"][4] / run_tau

    def c2(m):                                 # <c^(2m)>, m >= 0
        return 1.0 if m == 0 else mom[m - 1]

    # targets <theta_p, S_X> (integration by parts, one-particle moments)
    tC = np.array([-c2(p + 1) * (d - 1) * (d + 2 + 2 * p) / d for p in range(K)])
    pv = np.arange(1, K + 1)
    tA = np.array([-(p + 1) * c2(p + 1) + 0.5 * (d + 2 * p) * c2(p) for p in pv])
    tB = np.array([-c2(p + 1) + 0.5 * (d + 2 * p) * c2(p) for p in pv])
    # self (one-particle) parts of the equal-time matrices
    Mt_self = np.array([[(1 - 1 / d) * c2(p + k + 2) for k in range(K)] for p in range(K)])
    # vector: momentum is exactly zero, so only the part of c c^(2k) orthogonal to c enters a total
    Mv_self = np.array([[c2(p + k + 1) - c2(p + 1) * c2(k + 1) / c2(1) for k in pv] for p in pv])
    s = np.arange(L) * dt
    st, sv = s[:Lt], s[:Lv]
    P = 4.0 * (d - 1) / (d * d * (d + 2))
    out = {"zeta": zeta, "a2": 4.0 * mom[1] / (d * (d + 2)) - 1.0, "times": s}
    integrands = {}
    for label, mt, mv in (("", Mt, Mv), ("_naive", Mt_self, Mv_self)):
        bC = np.linalg.solve(mt, tC)
        bA = np.linalg.solve(mv, tA)
        bB = np.linalg.solve(mv, tB)
        CC = bC @ Ct
        CA = bA @ Cv
        CB = bB @ Cv
        ie = -2.0 / ((d - 1) * (d + 2)) * np.exp(-0.5 * zeta * st) * CC
        ik = -P * np.exp(0.5 * zeta * sv) * CA
        im = -P * (CB + 2.0 * (np.exp(0.5 * zeta * sv) - 1.0) * CA)
        integrands[label] = {"eta": ie, "kappa": ik, "mu": im, "A": -P * CA, "B": -P * CB}
    if windows is None:
        windows = {}
        for key in ("eta", "kappa"):
            y = integrands[""][key]
            below = np.flatnonzero(y < y[0] / math.e)
            se = below[0] * dt if below.size else (y.size - 1) * dt
            windows[key] = min(window_factor * se, (y.size - 1) * dt)
        windows["mu"] = windows["kappa"]
    infos, new_fits = {}, {}
    for label in ("", "_naive"):
        for key in ("eta", "kappa"):
            fx = None if fits is None else fits[key + label]
            val, info, fit = _integrate(integrands[label][key], dt, windows[key], fx)
            out[key + label] = val
            if label == "":
                infos[key] = info
            new_fits[key + label] = fit
        # mu* = 2 kappa* - P int C_A... written as 2 kappa* + int(-P C_B) - 2 int(-P C_A):
        # the mu integrand itself starts near zero and peaks late, so it is integrated through its
        # parts; C_A and C_B (same vector sector) decay at the kappa rate + zeta*/2 at long lags,
        # which fixes their tails (C_B is small near alpha = 1/sqrt2, where a2 = 0, and can't be fitted)
        rk, dk = new_fits["kappa" + label]
        fixed = (rk + 0.5 * zeta, dk)
        vA, iA, _ = _integrate(integrands[label]["A"], dt, windows["kappa"], fixed)
        vB, iB, _ = _integrate(integrands[label]["B"], dt, windows["kappa"], fixed)
        out["mu" + label] = 2.0 * out["kappa" + label] + vB - 2.0 * vA
        new_fits["mu" + label] = fixed
        if label == "":
            tail = 2.0 * infos["kappa"]["tail"] + iB["tail"] - 2.0 * iA["tail"]
            mu = out["mu"]
            infos["mu"] = {"window": windows["kappa"], "rate": rk, "tail": tail,
                           "tail_fraction": tail / mu if mu != 0 else float("nan")}
    out["windows"] = windows
    out["infos"] = infos
    out["fits"] = new_fits
    # on the common lags `times`; NaN beyond a sector's own longest lag
    out["integrand"] = {k: np.concatenate([y, np.full(L - y.size, np.nan)]) for k, y in integrands[""].items()}
    return out


def transport(alpha, dim=3, particles=2000, collisions=10000.0, replicas=8, seed=None, *, basis=2,
              dt=0.2, max_lag=None, window=None, burn_in=20.0, workers=None, progress=None):
    r"""eta*, kappa*, mu* of the dilute granular gas by Green-Kubo in the DSMC homogeneous cooling state.

    Parameters
    ----------
    alpha : float
        Normal restitution coefficient [-], :math:`0 \le \alpha \le 1`.
    dim : {2, 3}
        Spatial dimension [-].
    particles : int
        Particles per replica, 100 to 10**6. The Green-Kubo noise does not decrease with N (the
        correlations are per particle); N only controls the O(1/N) finite-size bias (the
        order-one pair-correlation effect is removed, see Notes).
    collisions : float
        Mean collisions per particle per replica after burn-in, 10 to 10**8; converted to scaled
        time with the Maxwellian collision frequency :math:`(d+2)/4` per :math:`1/\nu_0`.
    replicas : int
        Independent replicas, 2 to 4096 (error bars: jackknife over replicas).
    seed : int or None
        Seed (non-negative int); equal seeds give identical results whatever ``workers`` is.
        None draws one and records it in ``metadata["seed"]``.
    basis : int, keyword-only
        Size K of the basis of time-origin variables (1 to 4; default 2). K = 1 is the plain
        total-flux correlation normalised to the exact equal-time value.
    dt : float, keyword-only
        Sampling interval of the fluxes [1/nu0], 0.01 to 1 (default 0.2; Simpson rule: the analysis of
        the exact, noise-free eta* integrand sampled at 0.2 recovers its integral to 5e-4,
        ``tests/test_green_kubo_formula.py``).
    max_lag : float or None, keyword-only
        Longest lag [1/nu0] of the correlations; default per sector, 12 / (its first-Sonine decay
        rate), at most 400: eta's (tensor) correlations, which decay faster, are kept to shorter lags
        than kappa's and mu's (vector).  A given value applies to both.
    window : float or None, keyword-only
        Integration window [1/nu0] for all three coefficients; default (None): four times the
        lag at which each integrand falls below 1/e of its initial value (mu uses kappa's);
        beyond it an exponential fitted on the second half of the window is integrated
        analytically (the exponential factor e^{zeta s/2} of kappa and mu amplifies the noise
        at long lags, so a short window with a fitted tail beats a long one).
    burn_in : float, keyword-only
        Collisions per particle discarded first (>= 0, default 20).
    workers : int or None, keyword-only
        Threads over the replicas (None: all cores); results do not depend on it.
    progress : callable or None, keyword-only
        Called as ``progress(fraction)`` at the start and after each batch of replicas (one replica
        per thread); the results do not depend on it.

    Returns
    -------
    GreenKuboResult
        Coefficients with jackknife errors, the naive (uncorrected) values, a2, zeta*, windows,
        tails and decay flags.

    Raises
    ------
    ValueError
        Argument outside its range, or numba not installed.

    Notes
    -----
    ``docs/theory.md`` ("Green-Kubo formulas for the cooling state") derives the formulas in the
    module docstring from the Chapman-Enskog equations of the package and explains why
    the time-origin variable is fitted to the source with the total (not one-particle) equal-time
    covariances: the dissipative collisions leave pair velocity correlations of order 1/N per
    pair, i.e. order one summed over partners, which change the perturbation that a total-flux
    correlation represents. At :math:`\alpha = 1` the values are to be compared with
    Pekeris & Alterman (1957): :math:`\eta^* = 1.016034`, :math:`\kappa^* = 1.025218`.

    Examples
    --------
    >>> r = transport(1.0, dim=3, particles=1000, collisions=2000, replicas=4, seed=1)  # doctest: +SKIP
    >>> r.eta, r.eta_err                                                                # doctest: +SKIP
    """
    alpha = check_alpha_scalar(alpha)
    d = _validate.check_dim(dim)
    N = _validate.check_int(particles, "particles", 100, 10 ** 6)
    R = _validate.check_int(replicas, "replicas", 2, 4096)
    collisions = check_range(collisions, "collisions", 10.0, 1e8, lo_open=False)
    K = _validate.check_int(basis, "basis", 1, 4)
    dt = check_range(dt, "dt", 0.01, 1.0, lo_open=False)
    if max_lag is not None:
        max_lag = check_range(max_lag, "max_lag", 10 * dt, 400.0, lo_open=False)
    if window is not None:
        window = check_range(window, "window", 2 * dt, 400.0, lo_open=False)
    burn_in = check_range(burn_in, "burn_in", 0.0, 1e6, lo_open=False)
    workers = check_workers(workers)
    if progress is not None and not callable(progress):
        raise ValueError(f"progress must be a callable taking a fraction in [0, 1], or None; got {progress!r}")
    seed = check_seed(seed)
    if not numba_available():
        raise ValueError("dsmc.transport needs numba for its collision loop "
                         "(pip install 'granular_transport[fast]')")
    from granular_transport.dsmc.gk_kernels import gk_replicas
    from granular_transport.dsmc.kernels import replica_streams, set_workers

    rates = first_sonine_rates(alpha, d)
    # longest lag of each sector: the tensor (eta) correlations decay faster than the vector ones
    # (kappa, mu), and the lag products are the costliest part of the sampling
    if max_lag is None:
        lag_t = min(400.0, 12.0 / max(rates["eta"], 0.03))
        lag_v = min(400.0, 12.0 / max(min(rates["kappa"], rates["mu"]), 0.03))
    else:
        lag_t = lag_v = max_lag
    if window is not None:
        lag_t, lag_v = max(lag_t, window), max(lag_v, window)
    Lt, Lv = int(round(lag_t / dt)) + 1, int(round(lag_v / dt)) + 1
    L = max(Lt, Lv)
    omega = (d + 2) / 4.0
    run_tau = collisions / omega
    burn_tau = burn_in / omega

    t0 = time.perf_counter()
    c0 = time.process_time()
    rng = np.random.default_rng(seed)
    v = rng.standard_normal((R, N, d)) * math.sqrt(0.5)
    st = replica_streams(seed, R)
    cnt = np.zeros((R, L))
    ctens = np.zeros((R, K, Lt))
    cvec = np.zeros((R, K, Lv))
    mtens = np.zeros((R, K, K))
    mvec = np.zeros((R, K, K))
    scal = np.zeros((R, 2 * K + 1))
    info = np.zeros((R, 6))
    old = set_workers(workers)
    try:
        # with a progress callback the replicas run in batches of one per thread (independent
        # streams: the same numbers as one call), and progress is reported after each batch
        import numba
        batch = R if progress is None else max(1, numba.get_num_threads())
        if progress is not None:
            progress(0.0)
        for b in range(0, R, batch):
            e = min(R, b + batch)
            gk_replicas(v[b:e], st[b:e], alpha, K, burn_tau, run_tau, dt, 1.0, cnt[b:e], ctens[b:e], cvec[b:e],
                        mtens[b:e], mvec[b:e], scal[b:e], info[b:e])
            if progress is not None:
                progress(e / R)
    finally:
        set_workers(old)
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0

    from granular_transport.version import __version__
    metadata = {"method": "dsmc-green-kubo", "seed": seed, "basis": K, "dt": dt, "max_lag": (L - 1) * dt,
                "max_lag_eta": (Lt - 1) * dt, "max_lag_kappa": (Lv - 1) * dt,
                "burn_in": burn_in, "run_tau": run_tau, "wall_time": wall, "cpu_time": cpu,
                "workers": workers, "total_collisions": float(info[:, 1].sum()),
                "collisions_per_second": float(info[:, 1].sum() * (1 + burn_tau / run_tau)) / wall,
                "collisions_per_cpu_second": float(info[:, 1].sum() * (1 + burn_tau / run_tau)) / cpu,
                "totals_deviation": float(info[:, 5].max()),
                "samples_per_replica": float(info[0, 0]), "first_sonine_rates": rates,
                "error_bars": "jackknife over independent replicas", "version": __version__,
                "units": "eta* = eta/eta0, kappa* = kappa/kappa0, mu* = n mu/(T kappa0); lags in 1/nu0"}
    accumulators = {"cnt": cnt, "ctens": ctens, "cvec": cvec, "mtens": mtens, "mvec": mvec, "scal": scal,
                    "info": info, "run_tau": run_tau, "dt": dt}
    return _analyse(alpha, d, N, accumulators, window=window, metadata=metadata, stacklevel=3)


def _analyse(alpha, d, N, acc, basis=None, window=None, window_factor=4.0, metadata=None, stacklevel=3):
    """GreenKuboResult from the per-replica accumulators of a run (see :func:`transport`)."""
    cnt, ctens, cvec, mtens, mvec, scal, info = (np.asarray(acc[k]) for k in
                                                  ("cnt", "ctens", "cvec", "mtens", "mvec", "scal", "info"))
    run_tau, dt = float(acc["run_tau"]), float(acc["dt"])
    R, K = ctens.shape[0], ctens.shape[1] if basis is None else int(basis)
    L = cnt.shape[1]
    metadata = dict(metadata or {})
    metadata.update(basis=K, dt=dt, max_lag=(L - 1) * dt, run_tau=run_tau)
    rates = metadata.get("first_sonine_rates") or first_sonine_rates(alpha, d)

    def pooled(mask):
        S = {k: a[mask].sum(axis=0) for k, a in (("cnt", cnt), ("ctens", ctens), ("cvec", cvec),
                                                 ("mtens", mtens), ("mvec", mvec), ("scal", scal),
                                                 ("info", info))}
        S["run_tau"] = run_tau * int(mask.sum())
        return S

    with np.errstate(invalid="ignore", divide="ignore"):   # lags no time origin reached (runs shorter than max_lag)
        full = _coefficients(pooled(np.ones(R, bool)), d, N, K, dt,
                             None if window is None else {"eta": window, "kappa": window, "mu": window},
                             window_factor=float(window_factor))
        jack = {k: [] for k in ("eta", "kappa", "mu", "a2", "zeta", "eta_naive", "kappa_naive", "mu_naive")}
        for r in range(R):
            mask = np.ones(R, bool)
            mask[r] = False
            j = _coefficients(pooled(mask), d, N, K, dt, full["windows"], full["fits"])
            for k in jack:
                jack[k].append(j[k])
        # the same run with the smaller bases 1..K-1 (the K x K problem contains them): convergence check
        basis_check = {}
        for k in range(1, K + 1):
            sub = full if k == K else _coefficients(pooled(np.ones(R, bool)), d, N, k, dt, full["windows"])
            basis_check[k] = {c: float(sub[c]) for c in ("eta", "kappa", "mu")}

    def jk_err(k):
        x = np.asarray(jack[k])
        return float(math.sqrt((R - 1) / R * ((x - x.mean()) ** 2).sum()))

    tails = {k: {"rate": full["infos"][k]["rate"], "tail": full["infos"][k]["tail"],
                 "tail_fraction": full["infos"][k]["tail_fraction"]} for k in ("eta", "kappa", "mu")}
    decaying = {k: bool(full["fits"][k][1]) for k in ("eta", "kappa", "mu")}   # mu: kappa's
    total_coll = float(info[:, 1].sum())
    errors = {k: jk_err(k) for k in jack}
    windows = {k: float(full["infos"][k]["window"]) for k in ("eta", "kappa", "mu")}
    diagnostics = _diagnostics(alpha, d, R, run_tau, (L - 1) * dt, full, errors, windows, tails, decaying, rates)
    if diagnostics["messages"]:
        warn_not_converged(f"dsmc.transport(alpha={alpha}, dim={d}): " + "; ".join(diagnostics["messages"]),
                           stacklevel=stacklevel + 1)
    return GreenKuboResult(
        alpha=alpha, dim=d, eta=full["eta"], eta_err=errors["eta"], kappa=full["kappa"], kappa_err=errors["kappa"],
        mu=full["mu"], mu_err=errors["mu"], eta_naive=full["eta_naive"], kappa_naive=full["kappa_naive"],
        mu_naive=full["mu_naive"], a2=full["a2"], a2_err=errors["a2"], zeta=full["zeta"], zeta_err=errors["zeta"],
        window=windows, tail=tails, decaying=decaying,
        times=full["times"], integrand=full["integrand"], basis_check=basis_check, particles=N, replicas=R,
        accumulators=dict(acc), collisions=2.0 * total_coll / (N * R), metadata=metadata,
        diagnostics=diagnostics, run_too_short=bool(diagnostics["run_too_short"]))
