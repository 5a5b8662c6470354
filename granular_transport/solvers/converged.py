r"""Method ``"converged"`` (the default): the radial solution, shipped as certified series in alpha.

Values of the Sonine-free radial solver (method ``"radial"``) at the resolution level of the data
file, evaluated from Chebyshev series in :math:`2\alpha - 1`
(:mod:`granular_transport.symbolic.converged`) at the cost of a closed form.  The error returned is
the certificate of the series in the alpha bin (its largest deviation from fresh radial solves
there) plus the largest error estimate of the radial solver in the bin (``docs/accuracy.md``,
"The converged default").  For another resolution, or the solver's diagnostics at a given alpha,
use ``method="radial"``.
"""
from granular_transport.estimate import Estimate
from granular_transport.solvers.base import Method

ERROR_ESTIMATE = ("certificate of the shipped series in the alpha bin (largest deviation from fresh radial "
                  "solves) + the radial solver's largest error estimate in the bin")


class Converged(Method):
    name = "converged"
    description = ("the converged radial solution (hcs and transport) shipped as certified Chebyshev series in "
                   "alpha: closed-form speed, error = certificate + solver error; the default")
    hcs_options = ()
    transport_options = ()
    dense_options = ()

    def fixed(self, dim):
        """What the shipped series fix: the radial level, the HCS weight of its trial functions."""
        from granular_transport.symbolic.converged import representation

        return {"level": representation(dim).level, "weight": "hcs", "hcs_nonlinear": True}

    def _estimate(self, alpha, dim, names, label):
        from granular_transport.symbolic.converged import evaluate, version

        vals, errs = evaluate(alpha, dim, names)
        return Estimate(alpha=alpha, dim=dim, method=self.name, label=label, values=vals, errors=errs,
                        fixed=self.fixed(dim), diagnostics={"data": version()}, error_estimate=ERROR_ESTIMATE)

    def solve_transport(self, alpha, dim, quantities):
        names = tuple(q for q in ("eta", "kappa", "mu") if q in quantities) + ("zeta", "a2")
        return self._estimate(alpha, dim, names, "converged (shipped radial series)")

    def solve_hcs(self, alpha, dim):
        from granular_transport.cooling_state.radial import tail_amplitude
        from granular_transport.symbolic.converged import representation

        rep = representation(dim)
        est = self._estimate(alpha, dim, ("a2", "a3", "zeta", "tail_slope"), "converged (shipped radial series)")
        est.distribution = rep.distribution(alpha)
        slope = est.values.pop("tail_slope")
        est.diagnostics.update({"tail_slope": slope, "tail_slope_err": est.errors.pop("tail_slope"),
                                "tail_amplitude": tail_amplitude(est.distribution, slope, rep.tail_c)})
        return est

    def solve_dense(self, alpha, dim):
        from granular_transport.symbolic.dense_converged import response, version

        vals, errs = response(alpha, dim)
        return Estimate(alpha=alpha, dim=dim, method=self.name, label="converged (shipped radial dense series)",
                        values=vals, errors=errs, fixed=self.fixed(dim), diagnostics={"data": version()},
                        error_estimate=ERROR_ESTIMATE)
