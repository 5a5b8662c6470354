"""Tolerance-driven selection (transport(..., tol=...)): the shipped converged series where they meet
the tolerance, the radial solver at its finest level below that, an honest flag where nothing does."""
import numpy as np
import pytest

import granular_transport.selection as selection
from granular_transport import transport
from granular_transport.results import NotConvergedWarning
from granular_transport.selection import LADDER, label as _label

LABELS = [_label(r) for r in LADDER]


@pytest.fixture
def tried(monkeypatch):
    rungs = []
    real = selection._evaluate

    def spy(rung, alpha, *args):
        rungs.append((_label(rung), alpha.size))
        return real(rung, alpha, *args)

    monkeypatch.setattr(selection, "_evaluate", spy)
    return rungs


def test_ladder_is_series_then_finest_solve():
    assert LABELS == ["converged", "radial level 4"]


@pytest.mark.parametrize("dim", [2, 3])
def test_series_meet_ordinary_tolerances_without_solving(tried, no_warnings, dim):
    al = np.linspace(0.0, 1.0, 41)
    r = transport(al, dim=dim, tol=1e-4)
    assert np.all(r.converged) and set(r.metadata["selection"]) == {"converged"}
    assert tried == [("converged", 41)]
    for q in ("eta", "kappa", "mu"):
        assert np.all(getattr(r, q + "_err") <= 1e-4 * np.maximum(np.abs(getattr(r, q)), 1.0))


def test_tight_tolerance_solves_at_the_finest_level(tried, no_warnings):
    # alpha = 0.05, d = 3: the series carry the level-3 error of kappa* (1.3e-5 relative); level 4 has 1.2e-6
    r = transport(np.array([0.05, 0.95]), dim=3, tol=3e-6, quantities=("kappa",))
    assert list(r.metadata["selection"]) == ["radial level 4", "converged"]
    assert tried == [("converged", 2), ("radial level 4", 1)]
    assert np.all(r.converged) and np.all(r.kappa_err <= 3e-6 * r.kappa)
    ref = transport(0.05, dim=3, method="radial", level=4)
    assert r.kappa[0] == ref.kappa and r.kappa_err[0] == ref.kappa_err


def test_unreachable_tolerance_warns_and_flags():
    with pytest.warns(NotConvergedWarning, match="tol=1e-09 not reached"):
        r = transport(0.05, dim=3, tol=1e-9, quantities=("kappa",))
    assert not r.converged
    assert np.isfinite(r.kappa) and r.kappa_err > 1e-9 * r.kappa
    assert r.metadata["selection"] == "radial level 4"  # the smaller relative error of the two rungs


def test_only_requested_quantities_are_returned():
    r = transport(0.83, dim=2, tol=1e-5, quantities=("eta",))
    assert np.isnan(r.kappa) and np.isnan(r.mu) and np.isfinite(r.eta)
    assert r.converged_by.keys() == {"eta"}


def test_vector_of_alpha_equals_scalar_calls():
    al = np.array([0.99, 0.5, 0.0])
    r = transport(al, dim=3, tol=1e-5, warn=False)
    for i, a in enumerate(al):
        s = transport(float(a), dim=3, tol=1e-5, warn=False)
        assert s.metadata["selection"] == r.metadata["selection"][i]
        assert s.kappa == pytest.approx(r.kappa[i], rel=1e-14)


@pytest.mark.parametrize("tol", [0, -1e-3, 1.5, float("nan"), "1e-3"])
def test_bad_tol(tol):
    with pytest.raises(ValueError, match="tol"):
        transport(0.5, tol=tol)
