r"""Navier-Stokes transport coefficients without the Sonine expansion (transport stage).

Builds on the HCS solver :mod:`granular_transport.radial` (:math:`\phi = e^{-w}`, w Chebyshev in
:math:`\sigma = \sqrt{1+c^2}-1`) and solves the scaled Chapman-Enskog equations of
:mod:`granular_transport.ce.galerkin` (docs/theory.md, "The scaled equations actually solved")

.. math::
    L^*A + \tfrac{\zeta^*}{2}[\partial_c\cdot(cA) - A] = \mathcal A^*,\quad
    L^*B + \tfrac{\zeta^*}{2}\partial_c\cdot(cB) - \zeta^*A = \mathcal B^*,\quad
    L^*C + \tfrac{\zeta^*}{2}[\partial_c\cdot(cC) + C] = \mathcal C^*,

:math:`L^*X = -\frac{d+2}{4}(R[\cdot;X,\phi] + R[\cdot;\phi,X])`, with

* **trial functions** :math:`A = c\,a(x)\,\phi`, :math:`B = c\,b(x)\,\phi`, :math:`C = D(c)\,e(x)\,\phi`
  (:math:`x = c^2`, :math:`D = cc - x I/d`), a, b, e in the span of the Chebyshev polynomials
  :math:`T_q(2\sigma/\sigma_{max} - 1)`, q < M_t, on :math:`[0, c_{max}]` (the HCS grid), in the
  basis orthonormal for the weight :math:`x^2\phi` on the speed grid (a QR factorisation; the raw
  :math:`T_q` give the same span but a round-off jitter of 1e-7 in kappa*, mu* from one alpha to the next);
* **test functions** :math:`c\,s_p(x)` and :math:`D(c)\,s_p(x)`,
  :math:`s_p = e^{\lambda\sigma}T_p(2\sigma/\sigma_{max} - 1)` (Petrov-Galerkin, ``LAMBDA`` = -2; the
  plain Galerkin choice :math:`\lambda = 0` diverges in the number of coefficients for
  :math:`\kappa^*, \mu^*` at strong dissipation), held constant beyond :math:`c_{max}`;
* **collision integrals** by the radial quadrature of :mod:`granular_transport.radial`
  (Gauss-Legendre speeds, exact angular cuts :math:`g_z > 0`, :math:`\hat\sigma = e_z`), with the
  contracted angular factors (only z-components change, :math:`z_1' = z_1 - \beta g_z`; the
  perpendicular parts average over their relative azimuth):
  vector :math:`c_1'\cdot c_1 = x_1 - \beta g_z z_1`, :math:`\langle c_1'\cdot c_2\rangle = z_1'z_2`;
  tensor :math:`D(c_1'):D(c_1) = (c_1'\cdot c_1)^2 - x_1'x_1/d`,
  :math:`\langle D(c_1'):D(c_2)\rangle = (z_1'z_2)^2 + p_1p_2/(d-1) - x_1'x_2/d`,
  :math:`p_i = x_i - z_i^2` (and the same at :math:`c_1` for the loss terms);
* **weak forms** (integrated by parts so that only :math:`\phi` appears, :math:`s' = ds/dx`):
  A: :math:`\zeta` term :math:`-\zeta^*\int x a\phi\,(xs)'`, source :math:`\int\phi[\frac d2 s + xs' - xs - x^2s']`;
  B: :math:`-\frac{\zeta^*}{2}\int xb\phi(s+2xs') - \zeta^*\int xa\phi s`, source :math:`\int\phi[\frac d2 s + xs' - xs]`;
  C: :math:`-\frac{\zeta^*}{2}\frac{d-1}{d}\int x^2e\phi(s+2xs')`, source :math:`-\frac{d-1}{d}\int\phi x[(d+2)s + 2xs']`;
* **solubility**: the momentum test function (s_0 = 1) is replaced by the constraint
  :math:`\int x a\phi = 0` (A) and :math:`\int x b\phi = 0` (B): zero momentum exactly;
* **fluxes**: :math:`\kappa^* = -\frac{4(d-1)}{d^2(d+2)}\int x^2 a\phi`, :math:`\mu^*` likewise with b,
  :math:`\eta^* = -\frac{2}{d(d+2)}\int x^2 e\phi`.

Error estimate: the larger of |level L - level L - 1| of ``RESOLUTIONS`` (HCS resolution and number
of transport coefficients change together) and |level L - level L with M - 2 HCS coefficients|
(:func:`comparison_specs`: consecutive levels need not change M).

Cost: almost all of it is the kernels (N^2 speed pairs x 2 N_ANG^2 angular points per alpha and
level).  :func:`kernel_sets` computes them for a batch of alpha values at once, sharing the
alpha-independent collision geometry, on a thread pool over the speeds; :func:`prepare` fills the
caches for a batch and :func:`transport_radial_many` (used by ``transport(method="radial")``) solves
batch by batch (docs/beyond_sonine.md, "Angular quadrature and speed").

See docs/beyond_sonine.md, section "Transport", for the method and its measurements.
"""
from dataclasses import dataclass, field
import time

import numpy as np

from granular_transport.collision.radial_kernels import (kernel_sets, transport_kernels, weighted_tests,
                                                      weighted_tests_drift)
from granular_transport.collision.radial_quadrature import Store, radial_rule, test_values
from granular_transport.cooling_state.radial import (ALPHA_STEP, SOLVED, TENSORS, comparison_resolutions,
                                                     clear_caches as hcs_clear_caches,
                                                     continuation_path, scalar_alpha, solve_level, tensor_key)
from granular_transport.cooling_state.radial import RESOLUTIONS as HCS_RESOLUTIONS
from granular_transport.validate import check_dim

#: Transport resolution ladder: level -> (HCS resolution (N, M, cmax), number of transport coefficients).
RESOLUTIONS = {dim: {L: (HCS_RESOLUTIONS[dim][L], mt) for L, mt in zip(range(5), (8, 10, 12, 14, 16))}
               for dim in (2, 3)}
DEFAULT_LEVEL = 2
#: Exponent of the test weight exp(LAMBDA * sigma).  LAMBDA = 0 (plain Galerkin) diverges in M_t for
#: kappa*, mu* at strong dissipation (d = 2, alpha = 0: kappa* = 1.9428, 1.9432, 1.9448, 1.9530, 2.006,
#: 2.40 for M_t = 8..18); LAMBDA = -2 converges to 1e-7 (docs/beyond_sonine.md, "Transport").
LAMBDA = -2.0


#: Transport kernels by (alpha, dim, N, cmax, M_t, lam), bounded (about 1 MB each at level 2).
KERNELS = Store(64)

#: Solved results by (alpha, dim, level, rtol, atol): a solve is deterministic, so a repeated request
#: (e.g. the tolerance selection at several tolerances, or a table after a plot) is not solved again.
RESULTS = Store(4096)

#: alpha values per batch of :func:`transport_radial_many` (bounds the memory of the kernels).
BATCH = 16


def _kernel_key(alpha, dim, n, cmax, ntest, lam):
    return (float(alpha), int(dim), int(n), float(cmax), int(ntest), float(lam))


def _kernels(alpha, dim, n, cmax, ntest, lam=0.0):
    key = _kernel_key(alpha, dim, n, cmax, ntest, lam)
    K = KERNELS.get(key)
    if K is None:
        K = transport_kernels(radial_rule(n, cmax, dim)[0], alpha, dim, ntest, cmax ** 2, lam=lam)
        KERNELS.put(key, K)
    return K


def clear_caches():
    """Forget the transport kernels and every cached HCS state, tensor and discretisation."""
    KERNELS.clear()
    RESULTS.clear()
    hcs_clear_caches()


def prepare(alphas, dim, levels=(DEFAULT_LEVEL - 1, DEFAULT_LEVEL), lam=None, hcs_only=False):
    """Compute, in one batched pass per resolution, every kernel that solving at ``alphas`` needs.

    Fills :data:`radial.TENSORS` (HCS tensors at the alphas and at the continuation-path points not
    yet solved) and :data:`KERNELS` (transport kernels at the alphas).  Results do not change: the
    solvers find the kernels they would otherwise compute one at a time.

    Parameters
    ----------
    alphas : sequence of float
        Restitution coefficients.
    dim : {2, 3}
        Dimension.
    levels : sequence of int
        Resolution levels of :data:`RESOLUTIONS`.
    lam : float, optional
        Transport test-weight exponent (default :data:`LAMBDA`).
    hcs_only : bool
        Only the HCS tensors (for :func:`granular_transport.hcs` with ``method="radial"``).
    """
    lam = LAMBDA if lam is None else float(lam)
    for level in levels:
        (n, m, cmax), mt = RESOLUTIONS[dim][level]
        need_k = [] if hcs_only else [a for a in alphas if _kernel_key(a, dim, n, cmax, mt, lam) not in KERNELS]
        solved = SOLVED.get((dim, (int(n), int(m), float(cmax)), float(ALPHA_STEP)), {})
        need_t = [p for a in alphas for p in continuation_path(float(a))
                  if p not in solved and tensor_key(p, dim, n, m, cmax) not in TENSORS]
        if not need_k and not need_t:
            continue
        T, K = kernel_sets(radial_rule(n, cmax, dim)[0], dim, cmax ** 2, need_t, m, need_k, mt, lam)
        for a, arr in T.items():
            TENSORS.put(tensor_key(a, dim, n, m, cmax), arr)
        for a, arr in K.items():
            KERNELS.put(_kernel_key(a, dim, n, cmax, mt, lam), arr)


@dataclass
class TransportSystem:
    """The discretised A, B, C equations at one alpha and resolution (:func:`transport_system`).

    Attributes
    ----------
    hcs : dict
        The HCS solution of :func:`radial.solve_level` (``disc``, ``theta``, ``zeta``, ``a2``, ...).
    f : numpy.ndarray
        W_a phi(c_a) on the speed nodes (radial weights included).
    x : numpy.ndarray
        c_a^2.
    S, XS : numpy.ndarray
        Test factors s_p(x_a) and x s_p'(x_a), shape (M_t, N).
    Bq : numpy.ndarray
        Trial radial factors on the nodes, shape (N, M_t) (orthonormal in the weight f x^2).
    MA, MB, MC : numpy.ndarray
        Matrices of the A, B (first row: the zero-momentum constraint) and C equations.
    zeta : float
        zeta* of the HCS.
    """

    hcs: dict
    f: np.ndarray
    x: np.ndarray
    S: np.ndarray
    XS: np.ndarray
    Bq: np.ndarray
    MA: np.ndarray
    MB: np.ndarray
    MC: np.ndarray
    zeta: float

    def solve_vector(self, matrix, rhs):
        """Coefficients of the vector-sector solution with right-hand side ``rhs`` (row 0: momentum, set to 0)."""
        r = np.array(rhs, dtype=float)
        r[0] = 0.0
        return np.linalg.solve(matrix, r)

    def a_source(self, u):
        """Right-hand side of the B equation from a vector solution c u(x) phi: int x s_p u phi."""
        return (self.S * (self.f * self.x)) @ (self.Bq @ u)

    def vector_flux(self, u):
        """kappa*-type flux -4(d-1)/(d^2(d+2)) int x^2 u phi of the vector solution c u(x) phi."""
        d = self.hcs["disc"].dim
        return -4.0 * (d - 1) / (d * d * (d + 2)) * (self.f * self.x * self.x) @ (self.Bq @ u)

    def tensor_flux(self, u):
        """eta*-type flux -2/(d(d+2)) int x^2 u phi of the tensor solution D(c) u(x) phi."""
        d = self.hcs["disc"].dim
        return -2.0 / (d * (d + 2)) * (self.f * self.x * self.x) @ (self.Bq @ u)


def transport_system(alpha, dim, level_spec, lam=None):
    """Assemble the A, B, C equations at one resolution ((N, M, cmax), M_t) (module docstring)."""
    lam = LAMBDA if lam is None else float(lam)
    hcs_res, mt = level_spec
    n, m, cmax = hcs_res
    h = solve_level(alpha, dim, hcs_res)
    disc, theta, zeta = h["disc"], h["theta"], float(h["zeta"])
    d = dim
    x = disc.x
    f = disc.w * np.exp(-disc.B @ theta)
    X = disc.X
    S = weighted_tests(x, mt, X, lam).T  # (p, a)
    XS = weighted_tests_drift(x, mt, X, lam)  # x s'(x), (p, a)
    # Trial basis: the Chebyshev factors orthonormalised in the weight f x^2 (the weight of the
    # fluxes).  Same span, so the same solution in exact arithmetic; with the raw T_q the round-off
    # of the vector-sector solve made kappa*, mu* jitter by 1e-7 relative from one alpha to the next.
    Bq = test_values(x, mt, X)
    Bq = np.linalg.solve(np.linalg.qr(np.sqrt(np.abs(f) * x * x)[:, None] * Bq, mode="r").T, Bq.T).T
    K = _kernels(float(alpha), d, int(n), float(cmax), int(mt), float(lam))
    k = (d + 2) / 4.0
    fB = f[:, None] * Bq
    Lv = -k * (np.einsum("aq,pab,b->pq", fB, K[0], f) + np.einsum("a,pab,bq->pq", f, K[1], fB))
    Lt = -k * (np.einsum("aq,pab,b->pq", fB, K[2], f) + np.einsum("a,pab,bq->pq", f, K[3], fB))
    ZA = -zeta * ((S + XS) * (f * x)) @ Bq
    ZB = -0.5 * zeta * ((S + 2.0 * XS) * (f * x)) @ Bq
    ZC = -0.5 * zeta * (d - 1) / d * ((S + 2.0 * XS) * (f * x * x)) @ Bq
    cons = (f * x) @ Bq  # momentum constraint row
    MA = Lv + ZA
    MA[0] = cons
    MB = Lv + ZB
    MB[0] = cons
    return TransportSystem(hcs=h, f=f, x=x, S=S, XS=XS, Bq=Bq, MA=MA, MB=MB, MC=Lt + ZC, zeta=zeta)


def solve_transport_level(alpha, dim, level_spec, lam=None):
    """Solve for A, B, C at one resolution ((N, M, cmax), M_t); returns a dict of values and coefficients."""
    sy = transport_system(alpha, dim, level_spec, lam)
    d, f, x, S, XS, zeta = dim, sy.f, sy.x, sy.S, sy.XS, sy.zeta
    SA = (0.5 * d * S + XS - x * S - x * XS) @ f
    SB = (0.5 * d * S + XS - x * S) @ f
    SC = -(d - 1) / d * (((d + 2) * S + 2.0 * XS) @ (f * x))
    tA = sy.solve_vector(sy.MA, SA)
    tB = sy.solve_vector(sy.MB, SB + zeta * sy.a_source(tA))
    tC = np.linalg.solve(sy.MC, SC)
    h = sy.hcs
    cons = sy.MA[0]
    out = {"kappa": sy.vector_flux(tA), "mu": sy.vector_flux(tB), "eta": sy.tensor_flux(tC),
           "zeta": zeta, "a2": float(h["a2"]), "hcs_residual": float(h["residual"]),
           "momentum_A": float(cons @ tA), "momentum_B": float(cons @ tB),
           "cond": max(np.linalg.cond(sy.MA), np.linalg.cond(sy.MB), np.linalg.cond(sy.MC)),
           "coef": (tA, tB, tC), "disc": h["disc"]}
    return out


@dataclass
class RadialTransportResult:
    """Transport coefficients from :func:`transport_radial` (single alpha).

    Attributes
    ----------
    alpha : float
    dim : int
    eta, kappa, mu : float
        eta* = eta/eta0, kappa* = kappa/kappa0, mu* = n mu/(T kappa0) [-].
    zeta, a2 : float
        HCS cooling rate zeta* and a2 (from :func:`granular_transport.radial.solve_level`).
    eta_err, kappa_err, mu_err, zeta_err, a2_err : float
        The larger of |value(level) - value(level - 1)| and |value(level) - value(level, M - 2)|
        (:func:`comparison_specs`).
    converged : bool
        All *_err below rtol relative (floor atol) and the HCS residual small.
    level : int
    resolution : tuple
        ((N, M, cmax), M_t) of the reported level.
    metadata : dict
    """

    alpha: float
    dim: int
    eta: float
    kappa: float
    mu: float
    zeta: float
    a2: float
    eta_err: float
    kappa_err: float
    mu_err: float
    zeta_err: float
    a2_err: float
    converged: bool
    level: int
    resolution: tuple
    metadata: dict = field(default_factory=dict)

    def as_dict(self):
        """Flat mapping of the scalar attributes."""
        return {k: getattr(self, k) for k in ("alpha", "eta", "kappa", "mu", "zeta", "a2", "eta_err",
                                              "kappa_err", "mu_err", "zeta_err", "a2_err", "converged")}


def _check_level(resolution, dim):
    """The resolution level (default :data:`DEFAULT_LEVEL`); it and level - 1 must be in RESOLUTIONS."""
    level = DEFAULT_LEVEL if resolution is None else int(resolution)
    if level not in RESOLUTIONS[dim] or level - 1 not in RESOLUTIONS[dim]:
        raise ValueError(f"resolution level must be in 1..{max(RESOLUTIONS[dim])}, got {level}")
    return level


def comparison_specs(dim, level):
    """Resolutions ((N, M, cmax), M_t) the error estimate of ``level`` compares with: level - 1, and
    level with M - 2 coefficients of the HCS w (:func:`radial.comparison_resolutions`; same kernels)."""
    (hcs_res, mt), prev = RESOLUTIONS[dim][level], RESOLUTIONS[dim][level - 1]
    return [prev, (comparison_resolutions(hcs_res, prev[0])[1], mt)]


def transport_radial(alpha, dim=3, resolution=None, rtol=1e-4, atol=1e-6):
    r"""eta*, kappa*, mu* from the Sonine-free radial discretisation (module docstring).

    Parameters
    ----------
    alpha : float
        Restitution coefficient in [0, 1] (scalar).
    dim : {2, 3}
        Dimension.
    resolution : int, optional
        Level 1..4 of ``RESOLUTIONS`` (default ``DEFAULT_LEVEL``); the error estimate compares with
        level - 1.
    rtol, atol : float
        Convergence thresholds (relative, absolute floor) on all *_err.

    Returns
    -------
    RadialTransportResult

    Notes
    -----
    Cost (2 cores, default level): about 2.5 s at alpha = 0 from a fresh process (HCS continuation
    path included), about 0.4 s for a further alpha; for many alpha values use
    :func:`transport_radial_many` (what ``transport(alpha, method="radial")`` calls), about 0.25 s
    per alpha value in a 21-point table (``docs/performance.md``).

    Examples
    --------
    >>> r = transport_radial(1.0, dim=3, resolution=1)
    >>> abs(r.eta - 1.016034) < 1e-5 and abs(r.kappa - 1.025218) < 1e-5
    True
    """
    alpha = scalar_alpha(alpha)
    dim = check_dim(dim)
    level = _check_level(resolution, dim)
    key = (alpha, dim, level, float(rtol), float(atol))
    known = RESULTS.get(key)
    if known is not None:
        return known
    t0 = time.perf_counter()
    hi = solve_transport_level(alpha, dim, RESOLUTIONS[dim][level])
    t1 = time.perf_counter()
    specs = comparison_specs(dim, level)
    others = [solve_transport_level(alpha, dim, spec) for spec in specs]
    t2 = time.perf_counter()
    lo = others[0]
    q = ("eta", "kappa", "mu", "zeta", "a2")
    errs = {k: max(abs(float(hi[k]) - float(o[k])) for o in others) for k in q}
    vals = {k: float(hi[k]) for k in q}
    finite = all(np.isfinite(vals[k]) and np.isfinite(errs[k]) for k in q)
    converged = bool(finite and max(hi["hcs_residual"], *(o["hcs_residual"] for o in others)) < 1e-10
                     and all(errs[k] <= max(rtol * abs(vals[k]), atol) for k in q))
    meta = {"method": "radial (Sonine-free Chebyshev-in-sigma Galerkin)", "time_hi_s": t1 - t0,
            "time_comparison_s": t2 - t1, "lo": {k: float(lo[k]) for k in q},
            "comparison": [{k: float(o[k]) for k in q} for o in others],
            "error_estimate": f"max |value - value at {specs}|",
            "resolution_lo": RESOLUTIONS[dim][level - 1], "condition": hi["cond"],
            "hcs_residual": max(hi["hcs_residual"], *(o["hcs_residual"] for o in others)),
            "momentum_A": hi["momentum_A"], "momentum_B": hi["momentum_B"], "test_weight_lambda": LAMBDA}
    result = RadialTransportResult(alpha=alpha, dim=dim, **vals, **{k + "_err": errs[k] for k in q},
                                   converged=converged, level=level, resolution=RESOLUTIONS[dim][level],
                                   metadata=meta)
    RESULTS.put(key, result)
    return result


def transport_radial_many(alphas, dim=3, resolution=None, rtol=1e-4, atol=1e-6):
    """:func:`transport_radial` at many alpha values, with the kernels of each batch computed together.

    Parameters
    ----------
    alphas : sequence of float
        Restitution coefficients in [0, 1].
    dim, resolution, rtol, atol
        As in :func:`transport_radial`.

    Returns
    -------
    list of RadialTransportResult
        Identical to ``[transport_radial(a, ...) for a in alphas]``; batches of :data:`BATCH` alpha
        values share the collision geometry (:func:`kernel_sets`), which makes a table several
        times cheaper than one alpha at a time.
    """
    dim = check_dim(dim)
    level = _check_level(resolution, dim)
    alphas = [scalar_alpha(a) for a in np.atleast_1d(np.asarray(alphas, dtype=object)).ravel()]
    out = []
    for i in range(0, len(alphas), BATCH):
        chunk = alphas[i:i + BATCH]
        new = [a for a in chunk if (a, dim, level, float(rtol), float(atol)) not in RESULTS]
        if new:
            prepare(new, dim, levels=(level - 1, level))
        out += [transport_radial(a, dim, level, rtol, atol) for a in chunk]
    return out
