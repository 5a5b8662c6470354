r"""Method ``"first-sonine"``: Brey, Dufty, Kim & Santos, Phys. Rev. E 58, 4638 (1998).

One Sonine polynomial with Maxwellian weight, the linear a2 of van Noije & Ernst and :math:`\zeta^*`
linear in a2, in the d-dimensional form of Garzó & Dufty (1999); evaluated from the exact rational
closed forms the engine generates (:mod:`granular_transport.symbolic.shipped`).

Error: measured, :math:`|v - v_c| + \epsilon_c` against the certified converged solution
(:mod:`granular_transport.solvers.measured`).
"""
from granular_transport.estimate import Estimate
from granular_transport.solvers.base import Method
from granular_transport.solvers.measured import DESCRIPTION, measure


class FirstSonine(Method):
    name = "first-sonine"
    description = ("Brey-Dufty-Kim-Santos (1998) first Sonine approximation: N = 1, Maxwellian weight, "
                   "linear a2 (van Noije-Ernst), zeta* linear in a2")
    transport_options = ()
    dense_options = ()
    dense_measured = True
    #: N = 1, the linear K = 2 HCS and the weight of the trial functions, reported in the result.
    fixed = {"order": 1, "hcs_order": 2, "weight": "maxwellian", "hcs_nonlinear": False}

    def solve_transport(self, alpha, dim, quantities):
        from granular_transport.symbolic.shipped import evaluate

        names = tuple(q for q in ("eta", "kappa", "mu") if q in quantities) + ("zeta", "a2")
        vals = evaluate(alpha, self.name, dim, names)
        est = Estimate(alpha=alpha, dim=dim, method=self.name, label=self.name, values=vals,
                       errors={}, fixed=dict(self.fixed), error_estimate=DESCRIPTION)
        return measure(est, names)

    def solve_dense(self, alpha, dim):
        from granular_transport.enskog.first_sonine import first_sonine_response

        return Estimate(alpha=alpha, dim=dim, method=self.name, label=self.name,
                        values=first_sonine_response(alpha, dim), errors={}, fixed=dict(self.fixed),
                        error_estimate=DESCRIPTION)
