"""One method interface: the registry drives methods(), the CLI choices and the docs; options are
validated once, from the method's own declaration; bad input reaches a clear error."""
import importlib.util
import os
import warnings

import numpy as np
import pytest

import granular_transport as gt
from granular_transport import solvers
from granular_transport.estimate import Estimate, converged
from granular_transport.io import cli
from granular_transport.io import table as table_module

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _script(name):
    spec = importlib.util.spec_from_file_location(name, os.path.join(REPO, "scripts", name + ".py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_methods_cli_and_table_follow_the_registry():
    assert list(gt.methods()) == list(solvers.REGISTRY)
    assert tuple(cli.METHODS) == solvers.names("transport") == tuple(table_module.METHODS)
    assert set(gt.methods("hcs")) == {"converged", "sonine", "radial"}


def test_api_page_lists_the_registry():
    assert _script("make_api_methods").main(["--check"]) == 0, "run python scripts/make_api_methods.py"


def test_every_method_declares_valid_options():
    for name, m in solvers.REGISTRY.items():
        assert m.description and m.provides("transport")
        for kind in ("hcs", "transport"):
            for o in getattr(m, kind + "_options") or ():
                assert o.check(None) == o.default        # the default passes its own check
                assert o.describe().startswith(o.name)


@pytest.mark.parametrize("kwargs, message", [
    (dict(method="radial", order=2), "order is not an option of method 'radial'"),
    (dict(method="radial", hcs_nonlinear=False), "hcs_nonlinear is not an option of method 'radial'"),
    (dict(method="first-sonine", order=1), "order is not an option of method 'first-sonine'"),
    (dict(method="sonine", level=2), "level is not an option of method 'sonine'"),
    (dict(method="sonine", order=17), "order must be an integer in [1, 16]"),
    (dict(method="sonine", weight="flat"), "weight must be one of"),
    (dict(method="nope"), "method must be one of"),
    (dict(method="first-sonine", tol=1e-3), "tol chooses the method"),
    (dict(tol=1e-3, order=4), "tol chooses the method"),
    (dict(rtol=float("nan")), "rtol must be a positive finite number"),
    (dict(rtol=-0.1), "rtol must be a positive finite number"),
    (dict(rtol="0.01"), "rtol must be a positive finite number"),
    (dict(rtol=1j), "rtol must be a positive finite number"),
    (dict(atol=float("inf")), "atol must be a positive finite number"),
    (dict(rtol=2.0), "rtol must be a relative accuracy in (0, 1)"),
    (dict(warn=None), "warn must be True or False"),
    (dict(quantities=5), "quantities must be a sequence of names"),
    (dict(quantities=["viscosity"]), "quantities must be drawn from"),
    (dict(quantities=[]), "quantities must name at least one"),
])
def test_bad_transport_arguments(kwargs, message):
    with pytest.raises(ValueError, match=None) as exc:
        gt.transport(0.5, **kwargs)
    assert message in str(exc.value)


@pytest.mark.parametrize("alpha", [True, np.array([True, False]), "0.5", np.nan, 1.5, -0.1, [], 0.5 + 0j])
def test_bad_alpha(alpha):
    with pytest.raises(ValueError, match="alpha"):
        gt.transport(alpha, method="first-sonine")


def test_hcs_options_are_its_own():
    with pytest.raises(ValueError, match="nonlinear is not an option of method 'radial'"):
        gt.hcs(0.5, method="radial", nonlinear=False)
    with pytest.raises(ValueError, match="method must be one of 'converged', 'sonine', 'radial' for hcs"):
        gt.hcs(0.5, method="first-sonine")
    with pytest.raises(ValueError, match="atol must be"):
        gt.hcs(0.5, atol=0.0)


def test_unrequested_quantities_are_nan_and_zeta_can_be_judged():
    r = gt.transport(0.6, method="first-sonine", quantities=["eta"], warn=False)
    assert np.isfinite(r.eta) and np.isnan(r.kappa) and np.isnan(r.mu) and np.isnan(r.kappa_err)
    assert set(r.converged_by) == {"eta"}
    r = gt.transport(0.9, quantities=["zeta"], warn=False)   # only the HCS is solved and judged
    assert np.isnan(r.eta) and np.isfinite(r.zeta) and set(r.converged_by) == {"zeta"}


def test_policy_is_applied_once_and_lifts_objections_only_far_below_the_threshold():
    a = np.array([0.5, 0.5, 0.5, 0.5])
    est = Estimate(alpha=a, dim=3, method="x", label="x", values={"eta": np.ones(4)},
                   errors={"eta": np.array([1e-3, 1e-3, 2e-2, 1e-3])},
                   ok={"eta": np.array([True, False, True, True])})
    est.flag(np.array([False, False, False, True]), "Newton failed")
    c = converged(est, ["eta"], 1e-2, 1e-4)["eta"]
    # ok; objection lifted (1e-3 <= 0.1 * 1e-2); error above threshold; solver check failed
    assert c.tolist() == [True, True, False, False]
    c = converged(est, ["eta"], 5e-3, 1e-4)["eta"]
    assert c.tolist() == [True, False, False, False]          # 1e-3 > 0.1 * 5e-3: objection stands
    assert est.diagnostics["reasons"].tolist() == ["", "", "", "Newton failed"]


def test_vectorised_call_equals_scalar_loop():
    """Results do not depend on the batch (the issue reproducer: N = 16, K = 12, HCS weight)."""
    alphas = [0.5843867474625, 0.9]
    kw = dict(dim=3, method="sonine", order=16, hcs_order=12, weight="hcs", warn=False)
    vec = gt.transport(np.array(alphas), **kw)
    for i, a in enumerate(alphas):
        one = gt.transport(a, **kw)
        for q in ("eta", "kappa", "mu", "zeta", "a2", "eta_err", "kappa_err", "mu_err"):
            assert getattr(vec, q)[i] == getattr(one, q), (a, q)
        assert bool(vec.converged[i]) == bool(one.converged)


def test_hcs_works_in_blocks():
    """Many alpha values at order 16 are solved in blocks (memory bounded), equal to one block."""
    import tracemalloc

    from granular_transport.solvers import sonine

    alpha = np.linspace(0.5, 1.0, 3000)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        tracemalloc.start()
        r = gt.hcs(alpha, order=16, method="sonine")
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        one = gt.hcs(alpha[:7], order=16, method="sonine")
    # unblocked, the order-17 tables alone take 3000 * 18^4 * 8 bytes = 2.5 GB
    assert peak < 1.5e9, peak
    assert sonine.BLOCK // 8 < alpha.size
    np.testing.assert_array_equal(r.a2[:7], one.a2)
