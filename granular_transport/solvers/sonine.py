r"""Method ``"sonine"``: Galerkin projection on Sonine polynomials at any order.

HCS (``solve_hcs``): the Sonine expansion of order K (:mod:`granular_transport.cooling_state.sonine`).
Transport (``solve_transport``): N Sonine polynomials per family with Maxwellian or HCS weight on the
HCS of order K (:mod:`granular_transport.ce.sonine`).

Error estimates
---------------
eta*, kappa*, mu*, zeta*, a2 and a3: measured, :math:`|v - v_c| + \epsilon_c` against the certified
converged solution (:mod:`granular_transport.solvers.measured`).  HCS coefficients a4 and higher
(which the converged solution does not provide): the change to order K + 1.  On the unphysical
branch that the homotopy reaches at strong dissipation and K >= 15 (a2 ~ -0.92) that change is
small, but the measured a2 error is of order 1 and the positivity check fails: never converged.

Solver checks (they reach ``converged``, the warning and the diagnostics)
-------------------------------------------------------------------------
- Newton status of the HCS at order K (and K + 1 for ``solve_hcs``; residual below 1e-11);
- positivity: :math:`\phi/\phi_M = 1 + \sum_k a_k S_k(c^2) \ge 0` for :math:`c \le 3`
  (:data:`granular_transport.cooling_state.sonine.POSITIVITY_C`);
- transport: condition number of the equilibrated Galerkin matrices below
  :data:`granular_transport.estimate.COND_MAX`.
"""
import numpy as np

from granular_transport.estimate import COND_MAX, Estimate
from granular_transport.solvers.base import Method, Option
from granular_transport.solvers.measured import DESCRIPTION, measure

MAX_ORDER = 16
MAX_HCS_ORDER = 16
DEFAULT_ORDER = 8
DEFAULT_HCS_ORDER = 6
WEIGHTS = ("maxwellian", "hcs")

#: alpha values per block: bounds the memory of the evaluated tables (about (N+1)(N+K+2)(K+2)
#: doubles per alpha value per family for transport, (K+2)^3 for the HCS) without costing speed.
BLOCK = 8192


def in_blocks(solve, flat, block=BLOCK):
    """Apply ``solve`` (flat alpha array -> Estimate) to blocks of ``flat`` and join the estimates."""
    if flat.size <= block:
        return solve(flat)
    parts = [solve(flat[i:i + block]) for i in range(0, flat.size, block)]
    first = parts[0]

    def join(key):
        return {k: np.concatenate([getattr(p, key)[k] for p in parts]) for k in getattr(first, key)}

    diag = {}
    for k, v in first.diagnostics.items():
        if isinstance(v, np.ndarray) and v.shape[:1] == first.alpha.shape:
            diag[k] = np.concatenate([p.diagnostics[k] for p in parts])
        else:
            diag[k] = v
    dist = None
    if first.distribution is not None:
        def dist(c):
            return np.concatenate([p.distribution(c) for p in parts], axis=0)
    return Estimate(alpha=flat, dim=first.dim, method=first.method, label=first.label, values=join("values"),
                    errors=join("errors"), ok=join("ok"), solver_ok=np.concatenate([p.solver_ok for p in parts]),
                    diagnostics=diag, options=first.options, error_estimate=first.error_estimate,
                    distribution=dist)


def single_as_pair(solve, flat):
    """``solve(flat)``, with a single alpha value solved as a batch of two equal values.

    numpy's einsum takes another summation path for a batch of one, and the result would differ
    from the same alpha inside an array in the last bits, which the ill-conditioned high-order
    systems amplify (tested: a vectorised call equals the scalar calls bit for bit).
    """
    if flat.size == 1:
        return solve(np.repeat(flat, 2)).take(np.array([0]))
    return solve(flat)


def hcs_state(flat, dim, order, nonlinear):
    """HCS at order K and K + 1 (continued from K), the change of a_4..a_K, and the checks: dict of arrays."""
    from granular_transport.cooling_state.sonine import positive, solve_sequence

    sols = solve_sequence(flat, order, dim, nonlinear)
    a_full, zeta, ok, residual = sols[order]
    a_next, zeta_next, ok_next = sols[order + 1]
    coeffs = a_full[:, 2:]
    return {"a_full": a_full, "zeta": zeta, "coeffs_err": np.abs(a_next[:, 2:order + 1] - coeffs),
            "newton_ok": ok & ok_next, "residual": residual, "positive": positive(a_full, dim)}


def distribution(a_full, dim):
    """phi(c) = pi^(-d/2) exp(-c^2) [1 + sum_k a_k S_k(c^2)] for each row of ``a_full``: a callable."""
    from granular_transport.cooling_state.sonine import sonine_distribution

    return lambda c: sonine_distribution(a_full, dim, c)


def flag_hcs(est, st, order):
    """Apply the HCS checks of ``st`` (:func:`hcs_state`) to the estimate ``est``."""
    est.flag(~st["newton_ok"], f"HCS Newton (order {order} or {order + 1}) did not converge")
    est.flag(~st["positive"], f"HCS distribution of order {order} is negative for some c <= 3")
    est.diagnostics["hcs_newton_ok"] = st["newton_ok"]
    est.diagnostics["hcs_residual"] = st["residual"]
    est.diagnostics["hcs_positive"] = st["positive"]


class Sonine(Method):
    name = "sonine"
    description = ("Galerkin solution with N Sonine polynomials (order=), HCS of Sonine order K (hcs_order=, "
                   "nonlinear by default) and Maxwellian or HCS weight (weight=); errors measured against the "
                   "converged solution")
    hcs_options = (
        Option("order", "int", 2, "Sonine order K of the HCS expansion (a_2..a_K)", lo=2, hi=MAX_HCS_ORDER),
        Option("nonlinear", "bool", True, "keep every product a_j a_k (False: linearised in the a_k)"),
    )
    transport_options = (
        Option("order", "int", DEFAULT_ORDER, "number N of Sonine polynomials per family", lo=1, hi=MAX_ORDER),
        Option("hcs_order", "int", DEFAULT_HCS_ORDER, "Sonine order K of the HCS", lo=2, hi=MAX_HCS_ORDER),
        Option("weight", "choice", "maxwellian", "weight of the trial functions", choices=WEIGHTS),
        Option("hcs_nonlinear", "bool", True, "nonlinear (True) or linearised HCS equations"),
    )

    def solve_hcs(self, alpha, dim, order, nonlinear):
        return in_blocks(lambda part: self._hcs_block(part, dim, order, nonlinear), alpha, block=max(64, BLOCK // 8))

    def _hcs_block(self, flat, dim, order, nonlinear):
        if flat.size == 1:
            return single_as_pair(lambda two: self._hcs_block(two, dim, order, nonlinear), flat)
        st = hcs_state(flat, dim, order, nonlinear)
        coeffs = st["a_full"][:, 2:]
        values = {"a2": coeffs[:, 0], "a3": coeffs[:, 1] if order >= 3 else np.zeros(flat.size), "zeta": st["zeta"]}
        errors = {}  # a2, a3, zeta: measured below
        est = Estimate(alpha=flat, dim=dim, method=self.name,
                       label=f"HCS Sonine expansion (order={order}, nonlinear={nonlinear})",
                       values=values, errors=errors, options={"order": order, "nonlinear": nonlinear},
                       error_estimate=(f"a2, a3, zeta: {DESCRIPTION}; a4 and higher: |change from order "
                                       f"{order} to {order + 1}|"))
        measure(est, ("a2", "a3", "zeta"))
        est.distribution = distribution(st["a_full"], dim)
        coeffs_err = st["coeffs_err"].copy()
        coeffs_err[:, 0] = est.errors["a2"]
        if order >= 3:
            coeffs_err[:, 1] = est.errors["a3"]
        est.diagnostics.update({"coefficients": coeffs, "coefficients_err": coeffs_err})
        flag_hcs(est, st, order)
        return est

    #: Dense gas: the same N, K and weight (the HCS is nonlinear).
    dense_options = transport_options[:3]
    dense_measured = True

    def solve_dense(self, alpha, dim, order, hcs_order, weight):
        from granular_transport.enskog.sonine_response import response_sonine

        return Estimate(alpha=alpha, dim=dim, method=self.name,
                        label=f"sonine dense response (N={order}, K={hcs_order}, weight={weight})",
                        values=response_sonine(alpha, dim, order, hcs_order, weight), errors={},
                        options={"order": order, "hcs_order": hcs_order, "weight": weight},
                        error_estimate="|value - converged| + error bound of the converged dense value")

    def solve_transport(self, alpha, dim, quantities, order, hcs_order, weight, hcs_nonlinear):
        return in_blocks(lambda part: self.transport_block(part, dim, quantities, order, hcs_order, weight,
                                                           hcs_nonlinear), alpha)

    def transport_block(self, flat, dim, quantities, order, hcs_order, weight, hcs_nonlinear):
        """Solve at (N, K) for a flat alpha array; errors measured against the converged solution."""
        from granular_transport.ce.sonine import sonine_galerkin
        from granular_transport.cooling_state.sonine import positive, solve

        if flat.size == 1:
            return single_as_pair(lambda two: self.transport_block(two, dim, quantities, order, hcs_order, weight,
                                                                   hcs_nonlinear), flat)
        want = tuple(q for q in ("eta", "kappa", "mu") if q in quantities)
        a_full, zeta, newton_ok, residual = solve(flat, hcs_order, dim, hcs_nonlinear, residual=True)
        values, cond = {}, np.zeros(flat.size)
        if want:
            vals, _, _ = sonine_galerkin(flat, dim, order, hcs_order, weight, hcs_nonlinear, want, (a_full, zeta),
                                         condition=True)
            cond = vals.pop("_cond")
            values.update(vals)
        values["a2"], values["zeta"] = a_full[:, 2], zeta
        names = want + ("zeta", "a2")
        est = Estimate(alpha=flat, dim=dim, method=self.name,
                       label=f"sonine (N={order}, K={hcs_order}, weight={weight}, hcs_nonlinear={hcs_nonlinear})",
                       values=values, errors={},
                       options={"order": order, "hcs_order": hcs_order, "weight": weight,
                                "hcs_nonlinear": hcs_nonlinear},
                       diagnostics={"condition": cond}, error_estimate=DESCRIPTION)
        measure(est, names)
        pos = positive(a_full, dim)
        est.flag(~newton_ok, f"HCS Newton (order {hcs_order}) did not converge")
        est.flag(~pos, f"HCS distribution of order {hcs_order} is negative for some c <= 3")
        est.diagnostics.update({"hcs_newton_ok": newton_ok, "hcs_residual": residual, "hcs_positive": pos})
        est.flag(cond > COND_MAX, f"Galerkin matrix condition number above {COND_MAX:.0e}")
        return est
