r"""Error of an approximation measured against the converged solution.

With the certified converged values :math:`v_c` and their error bound :math:`\epsilon_c`
(:mod:`granular_transport.symbolic.converged`) at every alpha, the error of an approximate value
:math:`v` is bounded by the triangle inequality,

.. math::
    |v - v_{true}| \le |v - v_c| + \epsilon_c,

which is what the Sonine methods report: a measured deviation, not a guess from the next
approximation (the latter was found 2-200x too small at some alpha for the first and modified
Sonine approximations, docs/comparison.md).
"""
import numpy as np

#: How the bound is described in results.
DESCRIPTION = "|value - converged| + error bound of the converged value (certified shipped radial series)"


def measure(est, names):
    """Replace ``est.errors[q]`` for q in ``names`` by the measured bound (module docstring); returns est."""
    from granular_transport.symbolic.converged import evaluate

    ref, ref_err = evaluate(est.alpha, est.dim, names)
    for q in names:
        with np.errstate(invalid="ignore"):
            est.errors[q] = np.abs(est.values[q] - ref[q]) + ref_err[q]
    return est
