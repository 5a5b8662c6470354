"""Tests of granular_transport.dsmc (DSMC of the homogeneous cooling state).

Fast tests (a few seconds in total) run by default; the longer statistical checks are marked
``slow`` (run them with ``pytest --runslow``).
"""
import math

import numpy as np
import pytest

import granular_transport as gt
from granular_transport import dsmc


def reference_chain(alpha, n, collisions, burn_in, seed, sample_every=0.5):
    """a2 from a literal one-candidate-at-a-time Bird/Kac chain in 3D (plain Python loop).

    Independent of the vectorised rounds of granular_transport.dsmc: same physics (uniform
    candidate pairs, acceptance |g|/g_max with g_max = 2 max|c|, sigma with weight g.sigma via a
    uniform elastic scattering direction), same rescaling and sampling every 0.5 collisions per
    particle, but every candidate sees the velocities left by the previous one.
    """
    rng = np.random.default_rng(seed)
    v = (rng.standard_normal((n, 3)) * math.sqrt(0.5)).tolist()
    f = 0.5 * (1 + alpha)

    def rescale():
        m = [sum(x[k] for x in v) / n for k in range(3)]
        for x in v:
            for k in range(3):
                x[k] -= m[k]
        c2 = [x[0] * x[0] + x[1] * x[1] + x[2] * x[2] for x in v]
        lam = math.sqrt(1.5 / (sum(c2) / n))
        for x in v:
            for k in range(3):
                x[k] *= lam
        return [c * lam * lam for c in c2]

    c2 = rescale()
    s4, ns, done, per = 0.0, 0, 0.0, sample_every * n / 2
    while done < burn_in + collisions:
        gmax = 2 * math.sqrt(max(c2))
        coll = 0
        while coll < per:
            block = 4096
            cand = zip(rng.integers(0, n, block).tolist(), rng.integers(0, n - 1, block).tolist(),
                       (rng.random(block) * gmax).tolist(), rng.standard_normal((block, 3)).tolist())
            for i, j, u, e in cand:
                j += j >= i
                a, b = v[i], v[j]
                g = [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
                gn = math.sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2])
                if u >= gn:
                    continue
                s = gn / math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
                for k in range(3):
                    h = 0.5 * f * (g[k] - s * e[k])
                    a[k] -= h
                    b[k] += h
                coll += 1
                if coll >= per:
                    break
        done += 2.0 * coll / n
        c2 = rescale()
        if done > burn_in:
            s4 += sum(c * c for c in c2) / n
            ns += 1
    return 4 * (s4 / ns) / 15 - 1


def finite_n_bias(dim, particles):
    """Exact a2 of one particle of an elastic gas at fixed total energy and zero momentum.

    Source: uniform distribution on the sphere of dimension D = d(N-1) (microcanonical
    ensemble); <|x|^4>/<|x|^2>^2 of a d-dimensional projection is (d+2)/d * D/(D+2), so
    a2 = -2/(D+2). Derived in docs/dsmc.md.
    """
    return -2.0 / (dim * (particles - 1) + 2)


# ---------------------------------------------------------------------------- elastic limit
@pytest.mark.parametrize("dim", [2, 3])
def test_elastic_gas_has_maxwellian_moments(dim):
    # Reference: alpha = 1 is the elastic gas, whose equilibrium is Maxwellian: a2 = a3 = 0
    # up to the finite-N bias of the fixed-energy ensemble (finite_n_bias); zeta* = 0 exactly
    # because (1 - alpha^2) = 0.
    r = dsmc.hcs(1.0, dim=dim, particles=4000, collisions=20, seed=11, replicas=8, burn_in=2)
    bias = finite_n_bias(dim, 4000)
    assert abs(r.a2 - bias) < 3.5 * r.a2_err + 1e-4, r
    assert abs(r.a3) < 3.5 * r.a3_err + 1e-4, r
    assert 0 < r.a2_err < 0.005 and 0 < r.a3_err < 0.005
    assert r.zeta == 0.0 and r.zeta_err == 0.0


# ---------------------------------------------------------------------------- against Sonine
def test_alpha_08_tells_the_converged_a2_from_first_sonine():
    """alpha = 0.8, d = 3: the DSMC a2 agrees with the converged value and excludes first Sonine.

    References: the converged a2 = -0.0143133 of the radial solver at level 4 (independent method;
    tests/data/radial_reference.json), equal to the nonlinear Sonine K = 6 value to 1e-6; the linear
    first-Sonine a2 of van Noije & Ernst, -0.012577, differs from it by 0.0017.  The run is sized so
    that 3 standard errors (about 0.0009) separate the two; the O(1/N) finite-N bias of a2
    (metadata["finite_n_bias_a2"]) is removed before comparing.
    """
    converged_a2, first_sonine_a2 = -0.014313328, -0.012577204
    r = dsmc.hcs(0.8, dim=3, particles=20000, collisions=60, seed=2, replicas=16)
    a2 = r.a2 - r.metadata["finite_n_bias_a2"]
    assert r.a2_err < 0.0004
    assert abs(a2 - converged_a2) <= 3 * r.a2_err, (a2, r.a2_err)
    assert abs(a2 - first_sonine_a2) > 3 * r.a2_err, (a2, r.a2_err)
    # zeta* depends only weakly on a2: a 3-sigma-plus-0.5% check against the converged value
    assert abs(r.zeta - 0.149584692) <= 3 * r.zeta_err + 0.005 * 0.149584692, r.zeta


def test_zeta_estimators_agree():
    # Two independent estimators of zeta* (pair average of |c1 - c2|^3 on snapshots and the
    # energy dissipated by the accepted collisions) have the same expectation.
    # (The collisional one normalises by the temperature at mid-round, an O(step^2) approximation.)
    r = dsmc.hcs(0.5, dim=2, particles=4000, collisions=20, seed=6, replicas=16)
    err = math.hypot(r.zeta_err, r.zeta_collisional_err)
    assert abs(r.zeta - r.zeta_collisional) < 4 * err + 0.002 * r.zeta, r.as_dict()
    # first Sonine zeta* = ((d+2)/(4d))(1 - alpha^2)(1 + 3 a2/16) (docs/theory.md, "Homogeneous cooling state") with
    # the measured a2: the a3 and higher terms are below 1% at alpha = 0.5
    z1 = 0.5 * (1 - 0.25) * (1 + 3 * r.a2 / 16)
    assert abs(r.zeta - z1) < 0.01 * z1


def test_strong_dissipation_tail_has_van_noije_ernst_slope():
    # Reference: van Noije & Ernst (1998): phi(c) ~ B exp(-A c) with A = tail_slope(zeta*, d);
    # at alpha = 0.1 (3D) the exponential regime is reached for c >~ 2.5 (docs/validation.md,
    # "High-energy tail": fit 3.71 against 3.70 with long runs). Short run: 5% tolerance.
    r = dsmc.hcs(0.1, dim=3, particles=10000, collisions=20, seed=8, replicas=8, burn_in=15)
    c, phi, err = r.speed_centres, r.speed_phi, r.speed_phi_err
    sel = (c >= 2.5) & (c <= 4.5) & (phi > 0)
    slope = -np.polyfit(c[sel], np.log(phi[sel]), 1, w=phi[sel] / err[sel])[0]
    assert slope == pytest.approx(dsmc.tail_slope(r.zeta, 3), rel=0.05)
    # and the tail is overpopulated: phi/phi_M > 100 at c = 4.5
    i = int(np.argmin(np.abs(c - 4.5)))
    assert phi[i] / r.maxwellian_phi()[i] > 100


# ---------------------------------------------------------------------------- formulas
@pytest.mark.parametrize("dim", [2, 3])
def test_zeta_prefactor_maxwellian_limit(dim):
    # Reference: docs/theory.md, "Homogeneous cooling state", zeta* = (d+2)(1-alpha^2)/(4d) at a2 = 0; the Maxwellian
    # <|c1-c2|^3> = 2^(3/2) Gamma((d+3)/2)/Gamma(d/2) (g/sqrt(2) is Maxwellian).
    g3 = 2 ** 1.5 * math.gamma((dim + 3) / 2) / math.gamma(dim / 2)
    assert dsmc.zeta_prefactor(dim) * g3 == pytest.approx((dim + 2) / (4 * dim), rel=1e-14)


@pytest.mark.parametrize("dim", [2, 3])
def test_tail_slope_is_loss_frequency_over_cooling(dim):
    # Reference: van Noije & Ernst (1998), A = 2 beta1/zeta with the loss frequency of a fast
    # particle n sigma^(d-1) v0 c pi^((d-1)/2)/Gamma((d+1)/2), expressed in nu0 of docs/theory.md ("Reduced units")
    # section 5: nu0 = n sigma^(d-1) v0 8 pi^((d-1)/2)/(sqrt(2)(d+2)Gamma(d/2)).
    nu0 = 8 * math.pi ** ((dim - 1) / 2) / (math.sqrt(2) * (dim + 2) * math.gamma(dim / 2))
    beta1 = math.pi ** ((dim - 1) / 2) / math.gamma((dim + 1) / 2)
    zeta = 0.3
    assert dsmc.tail_slope(zeta, dim) == pytest.approx(2 * beta1 / nu0 / zeta, rel=1e-14)
    if dim == 3:
        # 3D at first Sonine order, a2 = 0: A = 3.7599.../(1 - alpha^2)
        assert dsmc.tail_slope(5 / 12, 3) == pytest.approx(3 * math.sqrt(2 * math.pi) / 2, rel=1e-14)


# ---------------------------------------------------------------------------- reproducibility
def test_seed_reproduces_and_different_seeds_differ():
    kw = dict(dim=3, particles=500, collisions=3, replicas=2, burn_in=1)
    a = dsmc.hcs(0.7, seed=123, **kw)
    b = dsmc.hcs(0.7, seed=123, **kw)
    c = dsmc.hcs(0.7, seed=124, **kw)
    for name in ("replica_a2", "replica_a3", "replica_zeta", "speed_phi"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert a.a2 == b.a2 and a.zeta == b.zeta and a.metadata["seed"] == 123
    assert a.a2 != c.a2


def test_seed_none_is_recorded_and_replays():
    kw = dict(dim=2, particles=300, collisions=2, replicas=2, burn_in=0.5)
    a = dsmc.hcs(0.6, seed=None, **kw)
    b = dsmc.hcs(0.6, seed=a.metadata["seed"], **kw)
    assert a.a2 == b.a2 and a.a3 == b.a3
    assert int(a.as_dict()["seed"]) == a.metadata["seed"]  # exact through the float column


# ---------------------------------------------------------------------------- result object
def test_result_interface_and_speed_distribution():
    seen = []
    r = dsmc.hcs(0.3, dim=3, particles=3000, collisions=6, seed=2, replicas=4, progress=seen.append)
    assert seen[0] == 0.0 and seen[-1] == 1.0
    assert all(0.0 <= x <= 1.0 for x in seen) and seen == sorted(seen)
    d = r.as_dict()
    for key in ("alpha", "dim", "a2", "a2_err", "a3", "a3_err", "zeta", "zeta_err",
                "particles", "collisions", "replicas", "seed", "wall_time"):
        assert isinstance(d[key], float), key
    assert d["alpha"] == 0.3 and d["dim"] == 3.0 and d["particles"] == 3000.0
    assert r.metadata["method"] == "dsmc" and r.metadata["scheme"] == "sequential"
    assert r.metadata["clipped_collisions"] == 0
    assert r.collisions >= 6
    # normalisation: sum of phi(c) times the shell volume is the fraction inside speed_max
    e = r.speed_edges
    shell = 2 * math.pi ** 1.5 / math.gamma(1.5) / 3 * (e[1:] ** 3 - e[:-1] ** 3)
    assert np.sum(r.speed_phi * shell) == pytest.approx(1.0, abs=1e-4)
    assert r.speed_phi.shape == r.speed_phi_err.shape == r.speed_centres.shape
    assert r.maxwellian_phi()[0] == pytest.approx(math.pi ** -1.5, rel=1e-3)
    assert "a2=" in repr(r)


def test_simultaneous_scheme_runs():
    r = dsmc.hcs(0.8, dim=2, particles=2000, collisions=4, seed=3, replicas=2, scheme="simultaneous",
                 step=0.05, burn_in=1)
    assert r.metadata["scheme"] == "simultaneous"
    assert 0.03 < r.metadata["realized_step"] < 0.07
    assert np.isfinite(r.a2)


# ---------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("kwargs, name", [
    (dict(alpha=1.5), "alpha"),
    (dict(alpha=-0.1), "alpha"),
    (dict(alpha="0.5"), "alpha"),
    (dict(alpha=[0.5, 0.6]), "alpha"),
    (dict(dim=4), "dim"),
    (dict(particles=10), "particles"),
    (dict(particles=100.5), "particles"),
    (dict(collisions=0), "collisions"),
    (dict(collisions=-3), "collisions"),
    (dict(collisions=float("nan")), "collisions"),
    (dict(replicas=1), "replicas"),
    (dict(seed=-1), "seed"),
    (dict(seed=1.5), "seed"),
    (dict(step=0.0), "step"),
    (dict(step=0.9), "step"),
    (dict(burn_in=-1), "burn_in"),
    (dict(scheme="euler"), "scheme"),
    (dict(sample_every=0), "sample_every"),
    (dict(progress="yes"), "progress"),
    (dict(particles=10 ** 7, replicas=100), "particles"),
])
def test_bad_input_names_parameter(kwargs, name):
    args = dict(alpha=0.5, dim=3, particles=200, collisions=1, seed=0, replicas=2)
    args.update(kwargs)
    alpha = args.pop("alpha")
    with pytest.raises(ValueError, match=name):
        dsmc.hcs(alpha, **args)


def test_bad_input_message_states_range():
    with pytest.raises(ValueError, match=r"particles must be an integer in \[100, 10000000\]"):
        dsmc.hcs(0.5, particles=5)
    with pytest.raises(ValueError, match=r"collisions must be a real number in \(0, 1e\+06\]"):
        dsmc.hcs(0.5, collisions=0)


# ---------------------------------------------------------------------------- slow checks
@pytest.mark.slow
@pytest.mark.parametrize("dim", [2, 3])
def test_sequential_rounds_have_no_step_error(dim):
    # The sequential scheme reproduces one-by-one processing exactly, so a2 must not depend on
    # the round size; compare the smallest and largest rounds at alpha = 0.3.
    kw = dict(dim=dim, particles=20000, collisions=60, replicas=8)
    small = dsmc.hcs(0.3, step=0.005, seed=21, backend="numpy", **kw)
    large = dsmc.hcs(0.3, step=0.05, seed=22, backend="numpy", **kw)
    err = math.hypot(small.a2_err, large.a2_err)
    assert abs(small.a2 - large.a2) < 3.5 * err


@pytest.mark.slow
def test_simultaneous_scheme_step_error_is_linear():
    # The naive scheme (conflicts dropped) is an explicit step: a2 drifts with the step; its
    # linear extrapolation to step -> 0 agrees with the exact sequential scheme.
    kw = dict(dim=3, particles=20000, collisions=60, replicas=8)
    exact = dsmc.hcs(0.3, seed=31, backend="numpy", **kw)
    steps, vals, errs = [], [], []
    for k, s in enumerate((0.03, 0.06, 0.12)):
        r = dsmc.hcs(0.3, scheme="simultaneous", step=s, seed=40 + k, **kw)
        steps.append(r.metadata["realized_step"])
        vals.append(r.a2)
        errs.append(r.a2_err)
    coef = np.polyfit(steps, vals, 1, w=1 / np.asarray(errs))
    assert abs(coef[1] - exact.a2) < 4 * (max(errs) + exact.a2_err)
    assert abs(vals[-1] - exact.a2) > 3 * math.hypot(errs[-1], exact.a2_err)


@pytest.fixture(scope="module")
def literal_chain_a2():
    """a2 of six literal one-by-one chains (reference_chain), N = 200, alpha = 0.3, d = 3.

    About 25 s of pure Python, computed once for both backends below.
    """
    return np.array([reference_chain(0.3, 200, 400, 5, seed=s) for s in range(6)])


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["numpy", "numba"])
def test_rounds_equal_literal_one_by_one_chain(backend, literal_chain_a2):
    # Reference: reference_chain above (independent plain-Python implementation of the chain).
    # Same N = 200 (so the same finite-N bias), alpha = 0.3, d = 3. Both backends: the numpy
    # rounds and the compiled loop.
    if backend == "numba":
        pytest.importorskip("numba")
    ref = literal_chain_a2
    r = dsmc.hcs(0.3, dim=3, particles=200, collisions=800, replicas=64, burn_in=5, seed=99, backend=backend)
    ref_err = ref.std(ddof=1) / math.sqrt(ref.size)
    assert abs(r.a2 - ref.mean()) < 3.5 * math.hypot(ref_err, r.a2_err), (r.a2, r.a2_err, ref.mean(), ref_err)


@pytest.mark.slow
def test_elastic_finite_n_bias_is_resolved():
    # With only 100 particles the fixed-energy bias a2 = -2/(3*99+2) = -0.00669 is resolved.
    r = dsmc.hcs(1.0, dim=3, particles=100, collisions=400, seed=7, replicas=64, burn_in=5)
    assert abs(r.a2 - finite_n_bias(3, 100)) < 3.5 * r.a2_err
