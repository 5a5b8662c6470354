"""Property test (fuzz) of the Python API: random alpha, dims, methods, options, tolerances, bad values.

Every call either returns a well-formed result or raises a ValueError whose message names the
offending parameter; nothing else (no other exception, no NaN/inf in a converged value, no converged
value that depends on the batch beyond the last bits).  The radial solver is left out (seconds per call); its interface is
covered by tests/test_registry.py.
"""
import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import granular_transport as gt
from granular_transport.results import NotConvergedWarning

GOOD_ALPHA = st.floats(0.0, 1.0, allow_nan=False)
BAD_ALPHA = st.sampled_from([-0.1, 1.0000001, math.nan, math.inf, "0.5", True, None, [], 0.5j])
ALPHA = st.one_of(GOOD_ALPHA, st.lists(GOOD_ALPHA, min_size=1, max_size=6).map(np.array), BAD_ALPHA)
DIM = st.one_of(st.sampled_from([2, 3]), st.sampled_from([1, 4, 2.5, "3", None]))
METHOD = st.sampled_from([None, "sonine", "first-sonine", "modified-sonine", "Sonine", "", 3])
ORDER = st.one_of(st.none(), st.integers(-1, 18), st.sampled_from([2.0, 2.5, "4", True]))
TOL = st.one_of(st.none(), st.sampled_from([1e-2, 3e-3, 0.0, -1e-3, 1.5, math.nan, "1e-3"]))
RTOL = st.one_of(st.just(1e-2), st.sampled_from([1e-4, 0.3, 0.0, -1.0, math.nan, math.inf, "0.01", 1j]))
QUANT = st.one_of(st.none(), st.sampled_from([("eta",), ("kappa", "mu"), "eta,mu", ("zeta",), ("a2", "eta"),
                                              (), ("nu",), 5]))
NAMES = ("alpha", "dim", "method", "order", "hcs_order", "weight", "tol", "rtol", "atol", "quantities", "warn",
         "option")


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)
@given(alpha=ALPHA, dim=DIM, method=METHOD, order=ORDER, hcs_order=ORDER, weight=st.sampled_from([None, "hcs",
       "maxwellian", "flat"]), tol=TOL, rtol=RTOL, atol=RTOL, quantities=QUANT,
       warn=st.sampled_from([True, False, None]))
def test_transport_fuzz(alpha, dim, method, order, hcs_order, weight, tol, rtol, atol, quantities, warn):
    kwargs = dict(dim=dim, method=method, order=order, hcs_order=hcs_order, weight=weight, tol=tol,
                  rtol=rtol, atol=atol, quantities=quantities, warn=warn)
    if tol is not None:  # keep the tolerance walk on the cheap rungs (no radial solves)
        kwargs.update(method=None, order=None, hcs_order=None, weight=None)
        if isinstance(alpha, float):
            alpha = 0.85 + 0.15 * alpha
        elif isinstance(alpha, np.ndarray):
            alpha = 0.85 + 0.15 * alpha
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.simplefilter("ignore", NotConvergedWarning)
        try:
            r = gt.transport(alpha, **kwargs)
        except ValueError as exc:
            assert any(name in str(exc) for name in NAMES), str(exc)
            return
    shape = np.shape(r.alpha)
    assert shape == np.shape(np.asarray(alpha, dtype=float))
    for q in r.converged_by:
        v, e, c = (np.asarray(x) for x in (getattr(r, q), getattr(r, q + "_err"), r.converged_by[q]))
        assert c.dtype == bool and c.shape == shape
        assert np.all(np.isfinite(v[c])) and np.all(e[c] >= 0)
    if shape:  # a vectorised call gives the scalar calls' values
        for i in range(min(3, shape[0])):
            one = gt.transport(float(r.alpha[i]), **{**kwargs, "warn": False})
            assert bool(np.asarray(r.converged)[i]) == bool(one.converged)
            for q in ("eta", "kappa", "mu", "zeta", "a2"):
                a, b = getattr(r, q)[i], getattr(one, q)
                if math.isnan(a) or math.isnan(b):
                    assert math.isnan(a) and math.isnan(b), q
                elif q not in r.converged_by or np.asarray(r.converged_by[q])[i]:
                    # to the last bits: numpy's einsum may sum in another order for another batch
                    # size (bit-for-bit equality of the ill-conditioned case of the issue is
                    # tests/test_registry.py::test_vectorised_call_equals_scalar_loop)
                    assert a == pytest.approx(b, rel=1e-10, abs=1e-14), q


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)
@given(alpha=ALPHA, dim=DIM, order=ORDER, nonlinear=st.sampled_from([True, False, None, 1]),
       method=st.sampled_from([None, "sonine", "first-sonine", "hcs"]), rtol=RTOL)
def test_hcs_fuzz(alpha, dim, order, nonlinear, method, rtol):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.simplefilter("ignore", NotConvergedWarning)
        try:
            r = gt.hcs(alpha, dim=dim, order=order, nonlinear=nonlinear, method=method, rtol=rtol)
        except ValueError as exc:
            assert any(name in str(exc) for name in NAMES + ("nonlinear",)), str(exc)
            return
    c = np.asarray(r.converged)
    assert c.dtype == bool
    for q in ("a2", "zeta"):
        v = np.asarray(getattr(r, q))
        assert np.all(np.isfinite(v[c]))
    assert np.all(np.asarray(r.diagnostics["solver_ok"])[c])  # a failed check is never converged


@pytest.mark.parametrize("name", ["rtol", "atol"])
@pytest.mark.parametrize("value", [math.nan, -1e-3, 0.0, math.inf, "0.01", 1j, 2.0])
def test_tolerances_validated(name, value):
    with pytest.raises(ValueError, match=name):
        gt.transport(0.5, method="first-sonine", **{name: value})


GOOD_PHI = st.floats(0.0, 0.6, allow_nan=False)
PHI = st.one_of(GOOD_PHI, st.lists(GOOD_PHI, min_size=1, max_size=4).map(np.array),
                st.sampled_from([-0.01, 0.9999, 1.0, math.nan, math.inf, "0.2", True, [], None]))
CHI = st.sampled_from([None, "carnahan-starling", "henderson", "torquato", "lun-savage", "ma-ahmadi", "bogus", 2.5,
                       -1.0, math.nan, lambda p: 1.0 + 2.5 * p, lambda p: -1.0])
DENSE_METHOD = st.sampled_from([None, "first-sonine", "modified-sonine", "converged", "sonine", "radial"])


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)
@given(alpha=ALPHA, phi=PHI, dim=DIM, chi=CHI, dln=st.sampled_from([None, 3.0, math.nan]), method=DENSE_METHOD)
def test_dense_transport_fuzz(alpha, phi, dim, chi, dln, method):
    # the dense gas: a well-formed result (finite values and non-negative finite errors where
    # converged, shapes broadcast) or a ValueError naming the parameter; nothing else
    if method in ("sonine", "radial"):  # cheap settings only (no long solves in a fuzz)
        opts = {"order": 1, "hcs_order": 2} if method == "sonine" else {"level": 1}
        alpha = 0.9 if not isinstance(alpha, (float, np.ndarray)) or np.size(alpha) != 1 else alpha
    else:
        opts = {}
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.simplefilter("ignore", NotConvergedWarning)
        try:
            r = gt.transport(alpha, dim=dim, phi=phi, chi=chi, dlnchi_dphi=dln, method=method, **opts)
        except ValueError as exc:
            msg = str(exc)
            assert any(n in msg for n in ("alpha", "phi", "chi", "dim", "method", "dlnchi_dphi", "broadcast",
                                          "level", "order")), msg
            return
    shape = np.broadcast_shapes(np.shape(alpha), np.shape(phi))
    for q in ("p", "zeta0", "zeta_U", "eta", "lambda_", "kappa", "mu"):
        v = np.asarray(getattr(r, q))
        assert v.shape == shape, q
        e = np.asarray(r.errors[q.rstrip("_")])
        ok = np.asarray(r.converged)
        assert np.all(np.isfinite(v[ok])) and np.all(e[ok] >= 0), q
