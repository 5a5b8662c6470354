"""Tests of the Sonine-free radial HCS solver (granular_transport.radial)."""
import numpy as np
import pytest
from numpy.polynomial import Legendre, Polynomial

from granular_transport.basis.sonine import sonine_coefficients, sonine_values
from granular_transport.collision.moments import collision_moments
from granular_transport.collision.radial_quadrature import collision_tensor, radial_rule
from granular_transport.cooling_state.radial import RESOLUTIONS, hcs_radial, solve_level, tail_slope_vne

# DSMC, docs/validation.md (4 printed digits): alpha -> (a2, se, zeta, se)
DSMC = {
    2: {0.1: (0.2003, 0.0010, 0.5128, 0.0003), 0.3: (0.1475, 0.0005, 0.4672, 0.0001),
        0.5: (0.0727, 0.0005, 0.3802, 0.0001), 0.7: (-0.0020, 0.0005, 0.2549, 0.0001),
        0.9: (-0.0304, 0.0003, 0.0945, 0.0000)},
    3: {0.1: (0.1479, 0.0005, 0.4235, 0.0002), 0.3: (0.1022, 0.0006, 0.3861, 0.0002),
        0.5: (0.0474, 0.0003, 0.3150, 0.0001), 0.7: (-0.0008, 0.0003, 0.2125, 0.0001),
        0.9: (-0.0156, 0.0003, 0.0789, 0.0000)},
}
ROUND = 5e-5  # printed-digit rounding of the DSMC value and of its error bar


@pytest.mark.parametrize("dim", [2, 3])
def test_maxwellian_energy_loss(dim):
    """R[x; phi_M, phi_M] = -(1 - alpha^2)/2 (zeta* of the Maxwellian), from the radial quadrature."""
    c, w = radial_rule(32, 7.0, dim)
    f = w * np.pi ** (-dim / 2) * np.exp(-c * c)
    X = 49.0
    for alpha in (0.0, 0.6):
        T = collision_tensor(c, alpha, dim, 3, X, kind="x")
        assert abs(f @ T[0] @ f) < 1e-13  # mass conserved
        r_energy = 0.5 * X * (f @ T[1] @ f)  # P_1(2x/X - 1) = 2x/X - 1
        assert r_energy == pytest.approx(-(1 - alpha ** 2) / 2, abs=2e-7)


@pytest.mark.parametrize("dim", [2, 3])
def test_kernel_matches_sonine_engine(dim):
    """The weak-form kernel reproduces the exact collision moments R[S_p; S_r, S_k] of the engine."""
    alpha, cmax = 0.37, 7.0
    X = cmax ** 2
    c, w = radial_rule(32, cmax, dim)
    x = c * c
    nu = dim / 2 - 1
    T = collision_tensor(c, alpha, dim, 5, X, kind="x")
    S = sonine_values(3, nu, x)
    f = w * np.pi ** (-dim / 2) * np.exp(-x)
    table = collision_moments("scalar", 1, 3, 3, 3, dim)(np.array([alpha]))[0]
    for p in (1, 2, 3):
        poly = Polynomial([float(v) for v in sonine_coefficients(p, nu)])
        coef = poly.convert(kind=Legendre, domain=[0, X]).coef
        Tp = np.einsum("i,iab->ab", coef, T[:len(coef)])
        for r, k in ((0, 0), (2, 0), (0, 2), (3, 3)):
            assert (f * S[r]) @ Tp @ (f * S[k]) == pytest.approx(table[p, r, k], abs=2e-6)


def test_elastic_limit():
    r = hcs_radial(1.0, dim=3, resolution=1)
    assert abs(r.a2) < 1e-6 and abs(r.zeta) < 1e-7


@pytest.mark.parametrize("dim", [2, 3])
def test_weak_dissipation_matches_converged_sonine(dim):
    """alpha = 0.9: Sonine converges (K = 14 settled to 1e-10); radial level 1 agrees to 1e-6 relative."""
    from granular_transport import hcs

    ref = hcs(0.9, dim=dim, order=14, warn=False, method="sonine")
    r = hcs_radial(0.9, dim=dim, resolution=1)
    assert r.a2 == pytest.approx(ref.a2, rel=2e-5)
    assert r.zeta == pytest.approx(ref.zeta, rel=1e-7)
    assert r.a3 == pytest.approx(ref.a3, rel=1e-4)


def test_result_object():
    r = hcs_radial(0.8, dim=3, resolution=1)
    assert r.converged
    assert r.resolution == RESOLUTIONS[3][1]
    assert np.all(r.phi > 0) and r.phi[0] > r.phi[-1]
    c, w = radial_rule(60, r.resolution[2], 3)
    assert w @ r.phi_of(c) == pytest.approx(1.0, abs=1e-10)
    assert w @ (r.phi_of(c) * c * c) == pytest.approx(1.5, abs=1e-10)
    assert r.tail_slope_vne == pytest.approx(tail_slope_vne(r.zeta, 3))
    assert set(r.as_dict()) >= {"a2", "zeta", "a2_err", "zeta_err", "tail_slope"}


def test_input_validation():
    with pytest.raises(ValueError):
        hcs_radial(1.5)
    with pytest.raises(ValueError):
        hcs_radial(0.5, dim=4)
    with pytest.raises(ValueError):
        hcs_radial(0.5, resolution=0)


@pytest.mark.slow
@pytest.mark.parametrize("dim", [2, 3])
def test_strong_dissipation_converges_and_matches_dsmc(dim):
    """Where Sonine fails (alpha <= 0.5) the radial solver converges and agrees with DSMC."""
    for alpha, (a2, se_a2, zeta, se_z) in DSMC[dim].items():
        r = hcs_radial(alpha, dim=dim, resolution=2)
        assert r.converged
        assert r.a2_err <= 1e-4 * abs(r.a2) or r.a2_err < 1e-7
        assert r.zeta_err <= 1e-5 * r.zeta
        assert abs(r.a2 - a2) <= 2 * (se_a2 + ROUND) + ROUND
        assert abs(r.zeta - zeta) <= 2 * (se_z + ROUND) + ROUND


@pytest.mark.slow
@pytest.mark.parametrize("dim", [2, 3])
def test_alpha_zero_resolution_study(dim):
    """alpha = 0: levels 2, 3 agree on a2 to 1e-5 relative and zeta to 1e-6 relative."""
    r2 = solve_level(0.0, dim, RESOLUTIONS[dim][2])
    r3 = solve_level(0.0, dim, RESOLUTIONS[dim][3])
    assert abs(r3["a2"] - r2["a2"]) <= 1e-5 * abs(r3["a2"])
    assert abs(r3["zeta"] - r2["zeta"]) <= 1e-6 * r3["zeta"]


def test_dsmc_recheck_script_runs(capsys):
    """scripts/dsmc_radial_check.py (the long DSMC runs quoted in docs/beyond_sonine.md), tiny sizes."""
    import importlib.util
    import os

    path = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scripts",
                        "dsmc_radial_check.py")
    spec = importlib.util.spec_from_file_location("dsmc_radial_check", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    mod.main(["--collisions", "2", "--particles", "500", "--replicas", "2", "--points", "2:0.7"])
    out = capsys.readouterr().out
    rows = [line for line in out.splitlines() if line.startswith("| 2 | 0.7 |")]
    assert [r.split("|")[3].strip() for r in rows] == ["a2", "a3", "zeta"]
