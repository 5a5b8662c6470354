r"""Method ``"modified-sonine"``: Garzó, Santos & Montanero, Physica A 376, 94 (2007).

The first-Sonine structure with the collision frequencies :math:`\nu_\eta^*, \nu_\kappa^*` of
HCS-weighted trial functions, linearised in a2; exact closed forms from the engine
(:mod:`granular_transport.symbolic.shipped`).  Dense gas: the Garzó-Tenneti-Subramaniam-Hrenya (2012)
form (:mod:`granular_transport.enskog.modified_sonine`).  Error: measured against the converged solution, as
for ``first-sonine`` (:mod:`granular_transport.solvers.measured`).
"""
from granular_transport.estimate import Estimate
from granular_transport.solvers.first_sonine import FirstSonine
from granular_transport.solvers.measured import DESCRIPTION


class ModifiedSonine(FirstSonine):
    name = "modified-sonine"
    description = ("Garzo-Santos-Montanero (2007) modified Sonine approximation: N = 1 with "
                   "HCS-weighted collision frequencies, linear in a2")
    fixed = {"order": 1, "hcs_order": 2, "weight": "hcs", "hcs_nonlinear": False}

    def solve_dense(self, alpha, dim):
        from granular_transport.enskog.modified_sonine import modified_sonine_response

        return Estimate(alpha=alpha, dim=dim, method=self.name, label=self.name,
                        values=modified_sonine_response(alpha, dim), errors={}, fixed=dict(self.fixed),
                        error_estimate=DESCRIPTION)
