r"""Method ``"radial"``: the Sonine-free solver, converged at every alpha.

HCS: :math:`\phi = e^{-w}` with w a Chebyshev series in :math:`\sigma = \sqrt{1+c^2} - 1`
(:mod:`granular_transport.cooling_state.radial`); transport: Chebyshev-in-sigma Petrov-Galerkin for
A, B, C on that HCS (:mod:`granular_transport.ce.radial`).  Option ``level`` (1..4) selects the
resolution (:data:`granular_transport.ce.radial.RESOLUTIONS`).

Error estimate: the larger of |level L - level L-1| and |level L - level L with M - 2 HCS
coefficients|.  Solver check: the Newton residual of every HCS solve involved below
:data:`RESIDUAL_MAX`.  The raw 2-norm condition numbers of the transport matrices are reported in
``diagnostics["condition"]`` (they are large, 1e13-1e17, because the Chebyshev trial functions are
multiplied by :math:`\phi`, which spans 30 decades on the grid; the accuracy is established by the
resolution study instead, ``docs/accuracy.md``).
"""
import numpy as np

from granular_transport.estimate import Estimate
from granular_transport.solvers.base import Method, Option

#: Largest accepted 2-norm residual of the discrete HCS equations.
RESIDUAL_MAX = 1e-10
DEFAULT_LEVEL = 2
_LEVEL = Option("level", "int", DEFAULT_LEVEL, "resolution level (higher: finer and slower)", lo=1, hi=4)


class Radial(Method):
    name = "radial"
    description = ("Sonine-free solver (hcs and transport): HCS phi = exp(-w) with its exponential tail, "
                   "Chebyshev-in-sigma Galerkin for A, B, C; converges at every alpha; error from a resolution study")
    hcs_options = (_LEVEL,)
    transport_options = (_LEVEL,)
    dense_options = (_LEVEL,)

    def solve_hcs(self, alpha, dim, level):
        from granular_transport.ce.radial import BATCH, prepare
        from granular_transport.cooling_state.radial import LogDensity, hcs_radial, tail_amplitude

        rs = []
        for i in range(0, alpha.size, BATCH):
            chunk = [float(a) for a in alpha[i:i + BATCH]]
            prepare(chunk, dim, levels=(level - 1, level), hcs_only=True)
            rs += [hcs_radial(a, dim=dim, resolution=level) for a in chunk]

        def get(key):
            return np.array([getattr(r, key) for r in rs], dtype=float)

        values = {q: get(q) for q in ("a2", "a3", "zeta")}
        errors = {q: get(q + "_err") for q in ("a2", "a3", "zeta")}
        residual = np.array([r.metadata["max_residual"] for r in rs])
        dist = LogDensity(np.array([r.metadata["_theta"] for r in rs]), rs[0].resolution[2])
        slope = get("tail_slope")
        est = Estimate(alpha=alpha, dim=dim, method=self.name, label=f"radial HCS solver (level {level})",
                       values=values, errors=errors, options={"level": level}, distribution=dist,
                       diagnostics={"residual": residual, "resolution": rs[0].resolution,
                                    "tail_slope": slope, "tail_slope_err": get("tail_slope_err"),
                                    "tail_amplitude": tail_amplitude(dist, slope, rs[0].tail_c)},
                       error_estimate=f"max(|level {level} - level {level - 1}|, |level {level} - level {level} "
                                      "with M-2 coefficients of w|)")
        est.flag(~(residual < RESIDUAL_MAX), f"HCS Newton residual above {RESIDUAL_MAX:g}")
        return est

    def solve_transport(self, alpha, dim, quantities, level):
        from granular_transport.ce.radial import transport_radial_many

        res = transport_radial_many(alpha, dim, resolution=level)

        def get(key):
            return np.array([getattr(r, key) for r in res], dtype=float)

        names = tuple(q for q in ("eta", "kappa", "mu") if q in quantities) + ("zeta", "a2")
        residual = np.array([r.metadata["hcs_residual"] for r in res])
        est = Estimate(alpha=alpha, dim=dim, method=self.name, label=f"radial (level {level})",
                       values={q: get(q) for q in names}, errors={q: get(q + "_err") for q in names},
                       options={"level": level}, fixed={"weight": "hcs", "hcs_nonlinear": True},
                       diagnostics={"hcs_residual": residual,
                                    "condition": np.array([r.metadata["condition"] for r in res]),
                                    "resolution": res[0].resolution},
                       error_estimate="max(|level L - level L-1|, |level L - level L with M-2 HCS coefficients|)")
        est.flag(~(residual < RESIDUAL_MAX), f"HCS Newton residual above {RESIDUAL_MAX:g}")
        return est

    def solve_dense(self, alpha, dim, level):
        from granular_transport.ce.radial import BATCH, prepare
        from granular_transport.enskog.radial_response import response_radial
        from granular_transport.enskog.response import RESPONSE_NAMES

        rows = []
        for i in range(0, alpha.size, BATCH):
            chunk = [float(a) for a in alpha[i:i + BATCH]]
            prepare(chunk, dim, levels=(level - 1, level))
            rows += [response_radial(a, dim, level) for a in chunk]
        return Estimate(alpha=alpha, dim=dim, method=self.name, label=f"radial dense response (level {level})",
                        values={k: np.array([v[k] for v, _ in rows]) for k in RESPONSE_NAMES},
                        errors={k: np.array([e[k] for _, e in rows]) for k in RESPONSE_NAMES},
                        options={"level": level}, fixed={"weight": "hcs", "hcs_nonlinear": True},
                        error_estimate="max(|level L - level L-1|, |level L - level L with M-2 HCS coefficients|)")
