"""Tests of the compiled DSMC backend and of the Green-Kubo transport coefficients (dsmc.transport).

The numba backend and dsmc.transport need the optional extra ``fast`` (numba); the tests that
exercise them skip when numba is absent, the others run with numpy alone.

Reference values:
- Pekeris & Alterman, Proc. Natl. Acad. Sci. USA 43, 998 (1957): hard-sphere eta/eta_1 = 1.016034,
  kappa/kappa_1 = 1.025218 (docs/theory.md, "Elastic limit"); eta* = kappa* = 1 is the first Sonine
  value, so these ratios are the exact elastic eta*, kappa*.
- alpha = 0.5, d = 3: kappa* converged (granular_transport.transport(method="radial"), validated in
  docs/validation.md against the Sonine sequences) and first Sonine (closed form of Brey, Dufty,
  Kim & Santos 1998, docs/theory.md); they differ by 19 %.
"""
import os
import subprocess
import sys
import warnings

import numpy as np
import pytest

import granular_transport as gt
from granular_transport import dsmc
from granular_transport.dsmc import homogeneous

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

ETA_PA, KAPPA_PA = 1.016034, 1.025218


def test_import_does_not_load_numba():
    code = ("import sys, granular_transport, granular_transport.dsmc; "
            "from granular_transport.dsmc import green_kubo, homogeneous; "
            "assert 'numba' not in sys.modules, 'numba imported at module load'")
    env = dict(os.environ, PYTHONPATH=REPO)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert proc.returncode == 0, proc.stderr


@pytest.mark.parametrize("kw, word", [
    ({"backend": "fortran"}, "backend"),
    ({"backend": None}, "backend"),
    ({"workers": 0}, "workers"),
    ({"workers": 2.5}, "workers"),
    ({"particles": 10}, "particles"),
    ({"replicas": 1}, "replicas"),
    ({"collisions": 0}, "collisions"),
    ({"seed": -1}, "seed"),
    ({"seed": 1.5}, "seed"),
])
def test_hcs_bad_input(kw, word):
    args = dict(alpha=0.5, dim=3, particles=200, collisions=1, replicas=2, seed=1)
    args.update(kw)
    with pytest.raises(ValueError, match=word):
        dsmc.hcs(**args)


def test_numba_backend_missing_is_a_clear_error(monkeypatch):
    monkeypatch.setattr(homogeneous, "numba_available", lambda: False)
    with pytest.raises(ValueError, match="numba"):
        dsmc.hcs(0.5, particles=200, collisions=1, replicas=2, seed=1, backend="numba")
    # "auto" falls back to numpy
    r = dsmc.hcs(0.5, particles=200, collisions=1, replicas=2, seed=1, backend="auto")
    assert r.metadata["backend"] == "numpy"


def test_numba_rejects_simultaneous_scheme():
    pytest.importorskip("numba")
    with pytest.raises(ValueError, match="scheme"):
        dsmc.hcs(0.5, particles=200, collisions=1, replicas=2, seed=1, backend="numba", scheme="simultaneous")


def test_numba_seed_reproducible_and_independent_of_workers():
    pytest.importorskip("numba")
    kw = dict(alpha=0.3, dim=3, particles=500, collisions=4, replicas=4, seed=11, backend="numba")
    a = dsmc.hcs(workers=1, **kw)
    b = dsmc.hcs(workers=2, **kw)
    c = dsmc.hcs(workers=1, **dict(kw, seed=12))
    assert np.array_equal(a.replica_a2, b.replica_a2)
    assert np.array_equal(a.speed_phi, b.speed_phi)
    assert a.zeta == b.zeta
    assert not np.array_equal(a.replica_a2, c.replica_a2)


_CHAIN_RUN = """
import json, sys, warnings
import numpy as np
from granular_transport import dsmc
warnings.simplefilter("ignore")
out = {}
for d in (2, 3):
    r = dsmc.transport(0.7, d, particles=100, collisions=150, replicas=2, seed=5, basis=2, workers=1)
    acc = {k: np.asarray(v).tolist() for k, v in r.accumulators.items()}
    h = dsmc.hcs(0.7, dim=d, particles=100, collisions=30, burn_in=2, seed=5, replicas=2, backend="numba", workers=1)
    out[d] = dict(gk=acc, a2=np.asarray(h.replica_a2).tolist(), phi=np.asarray(h.speed_phi).tolist(), zeta=h.zeta)
json.dump(out, sys.stdout)
"""


def _chain_run(cache_dir, interpreted=False):
    env = dict(os.environ, PYTHONPATH=REPO, NUMBA_CACHE_DIR=str(cache_dir))
    if interpreted:
        env["NUMBA_DISABLE_JIT"] = "1"
    proc = subprocess.run([sys.executable, "-c", _CHAIN_RUN], capture_output=True, text=True, env=env, timeout=600)
    assert proc.returncode == 0, proc.stderr
    import json
    return json.loads(proc.stdout)


@pytest.mark.slow
def test_compiled_chains_do_not_depend_on_how_they_were_compiled(tmp_path):
    """The same seed gives the same Green-Kubo run bit for bit (and the same HCS values to rounding)
    whether the kernels were just compiled or loaded from numba's cache, and the collision chain is
    the one the same code gives run by the Python interpreter (NUMBA_DISABLE_JIT): the arithmetic
    that feeds the chain (collisions, energy, time step, centring, rescaling) is in a fixed order,
    with no fused multiply-adds or reassociated sums, whose rounding depends on what the compiler
    inlines where.  Before this was so, a 2D Green-Kubo run gave another chain (other collision and
    candidate counts) when its kernel came from the cache.  A different chain moves a2 by about
    1e-2 here, so the HCS tolerances (1e-13 against the cache, 1e-12 against the interpreter) tell
    chains apart."""
    pytest.importorskip("numba")
    fresh = _chain_run(tmp_path)
    assert any(tmp_path.rglob("*.nbi")), "the first run should have written numba's cache"
    cached = _chain_run(tmp_path)
    for d in ("2", "3"):
        assert fresh[d]["gk"] == cached[d]["gk"]
        # the HCS power sums are measurements, summed by vectorised (reassociated) reductions
        for key in ("a2", "phi", "zeta"):
            np.testing.assert_allclose(fresh[d][key], cached[d][key], rtol=1e-13, atol=1e-15)
    literal = _chain_run(tmp_path / "unused", interpreted=True)
    for d in ("2", "3"):
        # Green-Kubo chain: samples, collisions, candidates and final time, bit for bit
        assert np.array_equal(np.asarray(literal[d]["gk"]["info"])[:, :4], np.asarray(fresh[d]["gk"]["info"])[:, :4])
        for key in ("cnt", "ctens", "cvec", "mtens", "mvec", "scal"):
            np.testing.assert_allclose(literal[d]["gk"][key], fresh[d]["gk"][key], rtol=1e-9, atol=1e-9)
        # HCS chain: the per-replica a2 from the same collisions
        np.testing.assert_allclose(literal[d]["a2"], fresh[d]["a2"], rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(literal[d]["phi"], fresh[d]["phi"], rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("dim", [3, 2])
def test_backends_give_the_same_statistics(dim):
    """Same chain, different random numbers: a2 and zeta* agree within 3 combined standard errors.

    alpha = 0.3, where a2 is about 0.1 (3D) and 0.15 (2D) so a missing or wrong collision rule would
    show; the bar (about 0.004 in a2 in 3D, 0.0065 in 2D, 0.002 in zeta*) is far below the a2 itself
    and below the 0.015 error of the explicit ("simultaneous") scheme at step 0.08 measured in
    docs/dsmc.md section 3; the error bars themselves scatter by about 20 % (16 replicas).
    """
    pytest.importorskip("numba")
    kw = dict(alpha=0.3, dim=dim, particles=2000, collisions=120, replicas=16, seed=5)
    a = dsmc.hcs(backend="numpy", **kw)
    b = dsmc.hcs(backend="numba", **kw)
    assert b.metadata["backend"] == "numba"
    bar_a2 = 3 * np.hypot(a.a2_err, b.a2_err)
    bar_z = 3 * np.hypot(a.zeta_err, b.zeta_err)
    assert bar_a2 < 0.009 and bar_z < 0.004
    assert abs(a.a2 - b.a2) < bar_a2, (a.a2, b.a2, bar_a2)
    assert abs(a.zeta - b.zeta) < bar_z, (a.zeta, b.zeta, bar_z)
    assert abs(b.zeta_collisional - b.zeta) < 3 * np.hypot(b.zeta_err, b.zeta_collisional_err)


# ----------------------------------------------------------------------------- Green-Kubo


@pytest.mark.parametrize("kw, word", [
    ({"particles": 50}, "particles"),
    ({"replicas": 1}, "replicas"),
    ({"collisions": 1}, "collisions"),
    ({"seed": "a"}, "seed"),
    ({"basis": 0}, "basis"),
    ({"dt": 0}, "dt"),
    ({"workers": -1}, "workers"),
    ({"dim": 4}, "dim"),
    ({"alpha": 1.5}, "alpha"),
])
def test_green_kubo_bad_input(kw, word):
    args = dict(alpha=0.5, dim=3, particles=200, collisions=100, replicas=2, seed=1)
    args.update(kw)
    with pytest.raises(ValueError, match=word):
        dsmc.transport(**args)


def test_green_kubo_needs_numba(monkeypatch):
    from granular_transport.dsmc import green_kubo
    monkeypatch.setattr(green_kubo, "numba_available", lambda: False)
    with pytest.raises(ValueError, match="numba"):
        dsmc.transport(1.0, particles=200, collisions=100, replicas=2, seed=1)


def test_green_kubo_elastic_limit_and_seed():
    """alpha = 1, d = 3: eta*, kappa* within 3 error bars of Pekeris-Alterman, mu* = 0 (small run).

    The bar (3 x about 2.5 %) is loose; it still excludes a wrong normalisation of the
    integrand (the first Sonine e^{-s} would not be affected, but a missing factor 2 in the
    tensor contraction, or the wrong exponential factor, changes eta* by far more).
    """
    pytest.importorskip("numba")
    kw = dict(alpha=1.0, dim=3, particles=500, collisions=4000, replicas=4, seed=3)
    r = dsmc.transport(workers=2, **kw)
    assert r.eta_err < 0.04 and r.kappa_err < 0.05
    assert abs(r.eta - ETA_PA) < 3 * r.eta_err, (r.eta, r.eta_err)
    assert abs(r.kappa - KAPPA_PA) < 3 * r.kappa_err, (r.kappa, r.kappa_err)
    # elastic: mu* = 0 up to the O(1/N) a2 of the fixed-energy gas
    assert abs(r.mu) < 3 * r.mu_err + 0.005
    assert r.decaying["eta"] and r.decaying["kappa"]
    again = dsmc.transport(workers=1, **kw)
    assert (again.eta, again.kappa, again.mu) == (r.eta, r.kappa, r.mu)
    other = dsmc.transport(workers=1, **dict(kw, seed=4))
    assert other.eta != r.eta


@pytest.mark.slow
def test_green_kubo_kappa_tells_converged_from_first_sonine():
    """alpha = 0.5, d = 3: GK kappa* agrees with the converged value, not with first Sonine.

    converged kappa* = 1.6088 (method="radial"), first Sonine 1.9114: 19 % apart; the run gives
    an error bar of about 1.5 %, so the test tells them apart at > 5 error bars (about 12).
    About 1.6e8 collisions: 40 s on two idle cores.
    """
    pytest.importorskip("numba")
    conv = gt.transport(0.5, 3, method="radial")
    with pytest.warns(Warning):
        fs = gt.transport(0.5, 3, method="first-sonine")
    r = dsmc.transport(0.5, 3, particles=1000, collisions=40000, replicas=8, seed=21, dt=0.2)
    assert r.kappa_err < 0.025 * r.kappa
    assert abs(r.kappa - conv.kappa) < 3 * r.kappa_err, (r.kappa, r.kappa_err, conv.kappa)
    assert abs(r.kappa - fs.kappa) > 5 * r.kappa_err
    assert abs(r.eta - conv.eta) < 3 * r.eta_err + 0.005, (r.eta, r.eta_err, conv.eta)


def test_green_kubo_flags_a_run_too_short():
    """alpha = 1, d = 3: 300 collisions per particle is flagged as too short, 3000 is not.

    With 300 collisions per particle a replica spans 240/nu0, i.e. 38 integration windows of the
    kappa* integrand (6.4/nu0), below the 100 required (dsmc.md 6.4); the flag, the diagnostics
    entry and the NotConvergedWarning must say so. Ten times the run (375 windows) passes, and its
    jackknife error agrees with the a-priori Gaussian estimate within a factor 2. The re-analysis
    of the saved accumulators reproduces the run's own numbers exactly.
    """
    pytest.importorskip("numba")
    from granular_transport.dsmc.green_kubo import MIN_WINDOWS_PER_REPLICA
    kw = dict(alpha=1.0, dim=3, basis=3, dt=0.2, seed=5, workers=1)
    with pytest.warns(gt.NotConvergedWarning, match="run too short"):
        short = dsmc.transport(particles=1000, replicas=16, collisions=300, **kw)
    assert short.run_too_short and short.diagnostics["run_too_short"]
    assert short.diagnostics["windows_per_replica"] < MIN_WINDOWS_PER_REPLICA
    assert short.as_dict()["run_too_short"] == 1.0
    assert short.diagnostics["not_decaying"] == [c for c in ("eta", "kappa", "mu") if not short.decaying[c]]
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error", gt.NotConvergedWarning)
        ok = dsmc.transport(particles=500, replicas=8, collisions=3000, **kw)
    assert not ok.run_too_short and ok.diagnostics["messages"] == []
    assert ok.diagnostics["windows_per_replica"] > MIN_WINDOWS_PER_REPLICA
    for c in ("eta", "kappa"):
        assert 0.5 < ok.diagnostics["error_ratio"][c] < 2.0, ok.diagnostics
    again = dsmc.GreenKuboResult.from_accumulators(ok.accumulators, 1.0, 3, 500)
    assert (again.eta, again.eta_err, again.kappa, again.mu_err) == (ok.eta, ok.eta_err, ok.kappa, ok.mu_err)
    assert ok.reanalyse(basis=2).eta == ok.basis_check[2]["eta"]


@pytest.mark.parametrize("K", [1, 2, 3, 4])
@pytest.mark.parametrize("dim", [2, 3])
def test_green_kubo_totals_are_the_basis_sums(dim, K):
    """The kernel's totals of all particles equal the basis sums computed here with numpy.

    Columns: tensor D(c) c^{2m} (m = 0..K-1; components xx, yy, [zz], xy, [xz, yz]), then vector
    c c^{2m} (m = 1..K), as documented in gk_kernels.py; D(c) = cc - c^2 I/d.  Catches a wrong power,
    component, sign or column order in the batched fold that keeps them up to date, for every basis
    size the kernel compiles separately (K = 1..4).
    """
    pytest.importorskip("numba")
    from granular_transport.dsmc import gk_kernels
    n = 257
    v = np.random.default_rng(dim).standard_normal((n, dim))
    tot = np.zeros(K * (3 if dim == 2 else 6) + K * dim)
    gk_kernels._recompute(v, K, tot, np.zeros((3, n)))
    x = (v ** 2).sum(axis=1)
    D = v[:, :, None] * v[:, None, :] - np.eye(dim)[None] * x[:, None, None] / dim
    comps = [(0, 0), (1, 1), (0, 1)] if dim == 2 else [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)]
    want = [(D[:, a, b] * x ** m).sum() for m in range(K) for a, b in comps]
    want += [(v[:, a] * x ** m).sum() for m in range(1, K + 1) for a in range(dim)]
    assert np.allclose(tot, want, rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("alpha,dim", [(0.5, 3), (0.0, 3), (0.0, 2)])
def test_green_kubo_totals_stay_exact_over_cooling_cycles(alpha, dim):
    """The totals kept up to date collision by collision equal a recomputation at the end of the run.

    ``metadata["totals_deviation"]`` is the kernel's own end-of-run check (largest deviation relative
    to 1 + the column).  Over 1600/nu0 of cooling and renormalisation cycles it stays at rounding
    level; rescaling the totals instead of recomputing them at a renormalisation (which also rescales
    the rounding errors of the hotter past) drives it above 1e-4 within 30/nu0 at alpha = 0.5.
    """
    pytest.importorskip("numba")
    r = dsmc.transport(alpha, dim, particles=300, collisions=2000, replicas=2, seed=8, workers=1)
    assert r.metadata["totals_deviation"] < 1e-10, r.metadata["totals_deviation"]


def test_green_kubo_progress_reports_batches_without_changing_the_numbers():
    """With a progress callback the replicas run in batches (one per thread): the fractions rise to 1
    in one step per batch, and the numbers are those of the single call."""
    pytest.importorskip("numba")
    kw = dict(alpha=0.7, dim=2, particles=200, collisions=300, replicas=5, seed=12, workers=2)
    seen = []
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gt.NotConvergedWarning)   # a short run: only the mechanics matter here
        a = dsmc.transport(progress=seen.append, **kw)
        b = dsmc.transport(**kw)
    assert seen == [0.0, 0.4, 0.8, 1.0]
    assert (a.eta, a.kappa, a.mu, a.zeta) == (b.eta, b.kappa, b.mu, b.zeta)


def test_kernel_reductions_against_numpy():
    """The vectorised one-pass reductions of the kernels against numpy on random input.

    top2 (the speed bounds: a q2 below the true second speed would clip collisions), with ties;
    the HCS speed histogram (a bin shifted by one, speeds beyond the range counted, a lane of the
    interleaved counts lost); _moments (the one-particle moments of the Green-Kubo normalisation, added to what ``out``
    holds); squares and center (fixed-order partial sums: remainders of 0 and 1 to 3 particles).
    """
    pytest.importorskip("numba")
    from granular_transport.dsmc import gk_kernels, kernels
    rng = np.random.default_rng(11)
    for t in range(400):
        n = int(rng.integers(2, 40))
        c = rng.integers(0, 5, n).astype(float) if t % 2 else rng.random(n)
        top = np.sort(c)[::-1]
        assert kernels.top2(c) == (top[0], top[1]), c
    for n in (1000, 1003):           # long enough for the vectorised passes, with and without a remainder
        c = rng.random(n) ** 4
        for ties in ((), (3,), (5, 998)):
            c[list(ties)] = 2.0
            top = np.sort(c)[::-1]
            assert kernels.top2(c) == (top[0], top[1]), (n, ties)
    # the HCS speed histogram: bins [b dc, (b + 1) dc) of c = |v|/v0, speeds beyond the last bin not counted
    for n in (5, 8, 403):
        c2 = rng.random(n) * 9.0
        c2[0] = 11.0                # c = 2.71, beyond the last bin edge 2.4
        hist = np.full(12, 2.0)
        kernels._speed_histogram(c2.copy(), 1.5, 0.2, hist, np.empty(n, np.int32), np.empty((4, 13), np.int64))
        want = np.histogram(np.sqrt(c2 / 1.5), bins=np.arange(13) * 0.2)[0]
        assert np.array_equal(hist, 2.0 + want), (hist - 2.0, want)
        assert want.sum() < n       # some speeds lie beyond the last bin
    c2 = rng.random(501) * 3.0
    for M in (3, 7, 9):
        out = np.full(M, 0.25)
        gk_kernels._moments(c2, 1.5, out)
        np.testing.assert_allclose(out, [0.25 + np.mean((c2 / 1.5) ** (m + 1)) for m in range(M)], rtol=1e-13)
    # sizes with and without a remainder to the four partial sums
    for dim, n in ((2, 301), (3, 301), (2, 8), (3, 7)):
        v = rng.standard_normal((n, dim)) + 0.3
        w = v.copy()
        kernels.center(w)
        np.testing.assert_allclose(w, v - v.mean(axis=0), rtol=0, atol=1e-14)
        sq = np.empty(n)
        t1 = kernels.squares(w, sq)
        x = (w ** 2).sum(axis=1)
        np.testing.assert_allclose(sq, x, rtol=1e-15)
        np.testing.assert_allclose(t1, x.sum(), rtol=1e-13)


@pytest.mark.parametrize("K", [1, 3])
@pytest.mark.parametrize("block", [2, 3, 6])
def test_lag_products_against_numpy(block, K):
    """The correlation update of one sample of one sector against numpy on random input: output
    row k gets sum_c a[q] ring[q, u:u + top] over the ``block`` components q = k block + c, and
    nothing beyond the lag ``top``.  Catches a component summed into the wrong row, a wrong block
    offset, lag shift or lag range."""
    pytest.importorskip("numba")
    from granular_transport.dsmc import gk_kernels
    rng = np.random.default_rng(10 * block + K)
    L, u, top = 23, 7, 13
    ring, a = rng.standard_normal((K * block, 2 * L)), rng.standard_normal(K * block)
    prod0 = rng.standard_normal((K, L))
    prod = prod0.copy()
    gk_kernels._lag_products(prod, ring, a, block, u, top)
    want = prod0.copy()
    for k in range(K):
        want[k, :top] += sum(a[c] * ring[c, u:u + top] for c in range(k * block, (k + 1) * block))
    np.testing.assert_allclose(prod, want, rtol=1e-13, atol=1e-13)
    assert np.array_equal(prod[:, top:], prod0[:, top:])


def test_green_kubo_sector_lags_change_nothing_but_the_cost():
    """eta*'s correlations are kept to 12/(its first-Sonine rate), shorter than kappa*'s and mu*'s.

    The same run (same seed, hence the same chain) with both sectors kept to the longer lag gives
    the same coefficients and error bars to rounding: the tensor lags dropped are beyond every
    window the analysis uses (including the window scan up to eight 1/e lags, checked here too).
    """
    pytest.importorskip("numba")
    kw = dict(particles=300, collisions=3000, replicas=2, seed=21, workers=1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        short = dsmc.transport(0.3, 3, **kw)
        full = dsmc.transport(0.3, 3, max_lag=short.metadata["max_lag"], **kw)
    assert short.metadata["max_lag_eta"] < 0.6 * short.metadata["max_lag_kappa"]
    assert short.accumulators["ctens"].shape[-1] < full.accumulators["ctens"].shape[-1]
    for c in ("eta", "kappa", "mu"):
        assert getattr(short, c) == pytest.approx(getattr(full, c), rel=1e-12, abs=1e-14)
        assert getattr(short, c + "_err") == pytest.approx(getattr(full, c + "_err"), rel=1e-9, abs=1e-14)
    n_eta = short.accumulators["ctens"].shape[-1]
    assert np.isnan(short.integrand["eta"][n_eta:]).all() and np.isfinite(short.integrand["eta"][:n_eta]).all()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        wide_s, wide_f = short.reanalyse(window_factor=8.0), full.reanalyse(window_factor=8.0)
    assert wide_s.window["eta"] == wide_f.window["eta"] < short.metadata["max_lag_eta"]
    assert wide_s.eta == pytest.approx(wide_f.eta, rel=1e-12)

