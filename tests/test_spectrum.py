"""Kinetic spectrum at k = 0 (granular_transport.hydro.spectrum): each reference value names its source."""
from math import erf, exp, gamma, pi, sqrt

import numpy as np
import pytest

from granular_transport.collision.radial_quadrature import radial_rule
from granular_transport.hydro.spectrum import (collision_frequency, continuum_edge_maxwellian, radial_level_spec,
                                               radial_matrices, sonine_hcs, sonine_matrices, spectrum)


# ------------------------------------------------------------------ alpha = 1: conservation laws
@pytest.mark.parametrize("dim", [2, 3])
def test_elastic_conserved_modes_are_zero(dim):
    """Source: mass, momentum and energy conservation (exact): at alpha = 1, zeta* = 0 and the scalar
    sector has the double eigenvalue 0 (density, energy), the vector sector the eigenvalue 0 (momentum)."""
    s = spectrum(1.0, dim, "scalar", level=2)
    v = spectrum(1.0, dim, "vector", level=2)
    assert s.zeta == 0.0
    # density and momentum: conserved test rows, exact to rounding; energy: the test x is not in the
    # weighted test space, so it is zero to the discretisation accuracy (measured 1.7e-9 in 2D)
    h = np.sort(np.abs(s.hydrodynamic))
    assert h[0] < 1e-12 and h[1] < 1e-7
    np.testing.assert_allclose(v.hydrodynamic, [0.0], atol=1e-12)
    # the tensor sector has no conserved quantity: nothing below 0.5
    t = spectrum(1.0, dim, "tensor", level=2)
    assert t.eigenvalues[0].real > 0.5


@pytest.mark.parametrize("dim", [2, 3])
def test_sonine_elastic_conserved_modes_are_zero(dim):
    """Source: conservation laws, in the independent Sonine discretisation (exact collision moments)."""
    s = spectrum(1.0, dim, "scalar", method="sonine", order=12)
    v = spectrum(1.0, dim, "vector", method="sonine", order=12)
    np.testing.assert_allclose(s.hydrodynamic, [0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(v.hydrodynamic, [0.0], atol=1e-12)


# ------------------------------------------------------------------ alpha = 1: two discretisations
@pytest.mark.slow
@pytest.mark.parametrize("dim, sector, tol", [(3, "scalar", 3e-6), (3, "vector", 3e-6),
                                              (2, "scalar", 5e-6), (2, "vector", 3e-6)])
def test_elastic_discrete_eigenvalue_radial_vs_sonine(dim, sector, tol):
    """Source: two independent discretisations of the elastic hard-sphere/disk operator, the radial
    Petrov-Galerkin (speed quadrature, level 3) and the Maxwellian Sonine Galerkin at N = 24 (exact-degree
    collision moments).  The slowest kinetic eigenvalue (3D: 0.593287 scalar, 0.614329 vector; 2D: 0.435626,
    0.453263) agrees to < 3e-6, except in the 2D scalar sector, where the Sonine sequence converges most
    slowly: N = 20, 22, 24 give 0.4356345, 0.4356301, 0.4356279 (numpy 2.4.6, scipy 1.17.1), still 2e-6
    per step, and radial levels 3 and 4 give 0.4356243 and 0.4356258; the two truncation errors add up
    to the measured 3.6e-6, hence its bar of 5e-6."""
    r = spectrum(1.0, dim, sector, level=3)
    s = spectrum(1.0, dim, sector, method="sonine", order=24)
    assert r.discrete[0] < r.nu0 and s.discrete[0] < s.nu0
    assert abs(r.discrete[0] - s.discrete[0]) < tol


def test_elastic_discrete_eigenvalue_radial_vs_sonine_fast():
    """Source: as the test above, cheaper: radial level 2 against Sonine N = 16 in 3D.  The Sonine N = 16
    values are above the converged ones by 1.6e-5 (scalar) and 6e-6 (vector) (Ritz values decrease with N,
    docs/spectrum.md table), so the tolerance is 3e-5."""
    for sector in ("scalar", "vector"):
        r = spectrum(1.0, 3, sector, level=2)
        s = spectrum(1.0, 3, sector, method="sonine", order=16)
        assert 0.0 < s.discrete[0] - r.discrete[0] < 3e-5


@pytest.mark.slow
def test_elastic_tensor_eigenvalue_variational_bound():
    """Source: Rayleigh-Ritz.  At alpha = 1 the Sonine Galerkin is a Ritz method for the symmetric operator in
    L^2(1/phi_M), so its eigenvalues decrease with N towards the true one from above; the radial value
    (a different trial space) must lie below every Sonine value and close to the N = 24 one.  Both are below
    nu(0) = 5/(4 sqrt 2) = 0.8839: the shear sector has a discrete eigenvalue for hard spheres."""
    r = spectrum(1.0, 3, "tensor", level=3)
    ev = [sonine_matrices(1.0, 3, "tensor", n) for n in (16, 20, 24)]
    from granular_transport.hydro.spectrum import generalized_eigenvalues

    lows = [generalized_eigenvalues(L, M)[0][0].real for L, M, _ in ev]
    assert lows[0] > lows[1] > lows[2]
    assert r.discrete[0] < lows[2] < r.discrete[0] + 2e-3
    assert lows[2] < continuum_edge_maxwellian(3)


# ------------------------------------------------------------------ nu(0) and nu(c)
@pytest.mark.parametrize("dim, value", [(3, 5.0 / (4.0 * sqrt(2.0))), (2, 1.0 / sqrt(2.0))])
def test_continuum_edge_elastic_closed_form(dim, value):
    """Source: closed form nu(0) = n sigma^{d-1} B_d <|v|>, B_d = pi^{(d-1)/2}/Gamma((d+1)/2), divided by
    nu0 = nT/eta0 (docs/theory.md) gives (d+2)/(4 sqrt 2) (derived in docs/spectrum.md).  Computed here by
    radial quadrature over the radial HCS at alpha = 1 (the Maxwellian)."""
    r = spectrum(1.0, dim, "tensor", level=2)
    assert continuum_edge_maxwellian(dim) == pytest.approx(value, rel=1e-15)
    assert r.nu0 == pytest.approx(value, rel=1e-7)


def test_collision_frequency_maxwellian_closed_form_3d():
    """Source: closed form of the Maxwellian mean relative speed in 3D,
    <|c - c2|>_M = exp(-c^2)/sqrt(pi) + (c + 1/(2c)) erf(c) (Chapman & Cowling), times C_3 = 5/(4 sqrt 2)/<c>_M."""
    c, w = radial_rule(80, 9.0, 3)
    phi = np.exp(-c ** 2) / pi ** 1.5
    cs = np.array([0.3, 1.0, 2.0])
    nu = collision_frequency(c, phi, w, cs, 3)
    mean_c = 2.0 / sqrt(pi)
    ref = [5.0 / (4.0 * sqrt(2.0) * mean_c) * (exp(-x * x) / sqrt(pi) + (x + 0.5 / x) * erf(x)) for x in cs]
    # the direction average of |c - c2| has a square-root kink where c2 = c (64 Gauss nodes): 1.2e-7 measured
    np.testing.assert_allclose(nu, ref, rtol=5e-7)
    # nu grows with c: nu(0) is the bottom of the loss-frequency range
    assert np.all(np.diff(nu) > 0) and nu[0] > continuum_edge_maxwellian(3)


# ------------------------------------------------------------------ alpha < 1: hydrodynamic modes
@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("alpha", [0.0, 0.5])
def test_hydrodynamic_eigenvalues_inelastic(dim, alpha):
    """Source: analytic derivation (docs/spectrum.md): in scaled variables the density mode has eigenvalue 0,
    the temperature mode zeta*/2 (scalar), the momentum mode -zeta*/2 (vector), zeta* the HCS cooling rate of
    the same discretisation (radial HCS solver).  0 and -zeta*/2 are exact by construction (conserved test
    rows); zeta*/2 is a genuine check of the scalar operator (measured error <= 2e-6 relative)."""
    s = spectrum(alpha, dim, "scalar", level=2)
    v = spectrum(alpha, dim, "vector", level=2)
    z = s.zeta
    assert z > 0.1
    assert abs(s.hydrodynamic[0]) < 1e-10
    assert s.hydrodynamic[1] == pytest.approx(0.5 * z, rel=2e-5)
    assert v.hydrodynamic[0] == pytest.approx(-0.5 * z, rel=1e-10)


@pytest.mark.parametrize("dim", [2, 3])
def test_tensor_sector_has_no_conserved_mode(dim):
    """Source: derivation (no conserved traceless-tensor moment): at alpha = 0 no tensor eigenvalue lies
    within 0.1 of 0 or +-zeta*/2."""
    t = spectrum(0.0, dim, "tensor", level=2)
    z = t.zeta
    for target in (0.0, 0.5 * z, -0.5 * z):
        assert np.min(np.abs(t.eigenvalues - target)) > 0.1


@pytest.mark.parametrize("alpha", [0.9, 0.5])
def test_sonine_first_order_tensor_and_vector(alpha):
    """Source: first Sonine frequencies (Brey, Dufty, Kim & Santos 1998; Garzo & Dufty 1999; docs/theory.md):
    nu_eta* = 3/(4d)(1 - alpha + 2d/3)(1 + alpha)(1 - a2/32), nu_kappa* = (1+alpha)/d[(d-1)/2 +
    3(d+8)(1-alpha)/16 + (4 + 5d - 3(4-d)alpha) a2/512].  Projected on D phi_M the drift gives -zeta*
    (derived in docs/spectrum.md), on c S_1 phi_M -3 zeta*/2, so the one-polynomial rates are nu_eta* - zeta*
    (shear) and nu_kappa* - 3 zeta*/2 (heat flux), with a2, zeta* of the K = 2 Sonine HCS."""
    d = 3
    a_full, zeta = sonine_hcs(alpha, d, 2)
    a2 = a_full[2]
    nu_eta = 3.0 / (4 * d) * (1 - alpha + 2 * d / 3) * (1 + alpha) * (1 - a2 / 32)
    nu_kappa = (1 + alpha) / d * ((d - 1) / 2 + 3 * (d + 8) * (1 - alpha) / 16 + (4 + 5 * d - 3 * (4 - d) * alpha) * a2 / 512)
    L, M, _ = sonine_matrices(alpha, d, "tensor", 1, hcs_order=2)
    assert L[0, 0] / M[0, 0] == pytest.approx(nu_eta - zeta, rel=1e-12)
    L, M, _ = sonine_matrices(alpha, d, "vector", 2, hcs_order=2)
    from granular_transport.hydro.spectrum import generalized_eigenvalues

    ev = np.sort(generalized_eigenvalues(L, M)[0].real)
    np.testing.assert_allclose(ev, [-0.5 * zeta, nu_kappa - 1.5 * zeta], rtol=1e-12)


@pytest.mark.parametrize("dim", [2, 3])
def test_inelastic_radial_vs_sonine_weak_dissipation(dim):
    """Source: two discretisations at alpha = 0.8, where the Maxwellian Sonine Galerkin (N = 20, K = 6) still
    converges: the slowest scalar and vector kinetic eigenvalues agree with the radial ones (level 2) to 1e-5
    (measured <= 7e-6), and zeta*/2 of the two HCS solvers to 1e-6."""
    for sector in ("scalar", "vector"):
        r = spectrum(0.8, dim, sector, level=2)
        s = spectrum(0.8, dim, sector, method="sonine", order=20)
        assert abs(r.discrete[0] - s.discrete[0]) < 1e-5
        assert abs(r.zeta - s.zeta) < 1e-6


def test_discrete_eigenvalue_converges_strong_dissipation():
    """Regression values (radial level 3, d = 3, alpha = 0), validated by their convergence over levels 1..4
    (docs/spectrum.md tables: 0.369401 tensor, 0.553936 vector, 0.81982 scalar, each changing by < 2e-6
    from level 2 to 3) and the exact hydrodynamic eigenvalues of the same matrices."""
    t = spectrum(0.0, 3, "tensor", level=3)
    v = spectrum(0.0, 3, "vector", level=3)
    assert t.discrete[0] == pytest.approx(0.369401, abs=5e-6)
    assert v.discrete[0] == pytest.approx(0.553936, abs=5e-6)
    assert t.discrete_err[0] < 1e-6 and v.discrete_err[0] < 1e-6
    assert t.slowest_kinetic == t.discrete[0] and not t.slowest_is_continuum
    assert t.ratio_to_cooling == pytest.approx(t.discrete[0] / (0.5 * t.zeta))
    assert t.ratio_to_zeta == pytest.approx(t.discrete[0] / t.zeta)
    assert t.converged and t.discrete_imag[0] == 0.0
    # the smooth-perturbation edge nu0 + d zeta*/2 lies above nu0 (section 4 of docs/spectrum.md)
    assert t.slowest_kinetic_smooth == t.slowest_kinetic


def test_continuum_fallback_when_no_discrete_eigenvalue():
    """Source: definition of the result.  In 2D at alpha = 0.5 the scalar sector has no kinetic eigenvalue
    below nu(0) (docs/spectrum.md tables, all levels 1..4): the slowest kinetic rate is the continuum edge,
    and the converged eigenvalue 0.78719 between nu(0) and nu(0) + d zeta*/2 is reported as embedded."""
    r = spectrum(0.5, 2, "scalar", level=2)
    assert r.slowest_is_continuum and len(r.discrete) == 0
    assert r.slowest_kinetic == r.nu0
    assert np.any(np.abs(r.embedded - 0.78719) < 1e-4)
    assert r.nu0 < r.slowest_kinetic_smooth < r.nu0 + 0.5 * 2 * r.zeta


def test_radial_mass_matrix_and_momentum_row():
    """Source: definitions.  The vector mass matrix row 0 is <c, c T_q phi> and the operator row 0 is exactly
    -zeta*/2 times it (momentum conservation of L*, drift divergence)."""
    L, M, info = radial_matrices(0.3, 3, "vector", radial_level_spec(3, 1))
    np.testing.assert_allclose(L[0], -0.5 * info["zeta"] * M[0], rtol=1e-14, atol=0)
    np.testing.assert_allclose(M[0], (info["f"] * info["x"]) @ info["basis"], rtol=1e-14)


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize("kwargs, name", [
    ({"sector": "shear"}, "sector"), ({"method": "dsmc"}, "method"), ({"level": 0}, "level"),
    ({"level": 5}, "level"), ({"method": "sonine", "order": 3}, "order"),
    ({"method": "sonine", "order": 25}, "order"), ({"alpha": -0.1}, "alpha"), ({"alpha": 1.5}, "alpha"),
    ({"dim": 4}, "dim"), ({"n_eigen": 0}, "n_eigen"), ({"method": "sonine", "hcs_order": 1}, "hcs_order"),
])
def test_bad_input(kwargs, name):
    """Source: the project's input rules (ValueError naming the parameter and its range)."""
    args = {"alpha": 0.5, "dim": 3}
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        spectrum(**args)


def test_module_import_is_cheap():
    """Source: project rule (no scipy/sympy at import time of a new module)."""
    import subprocess
    import sys

    code = ("import sys; import granular_transport.hydro.spectrum; "
            "print(any(m.split('.')[0] in ('scipy', 'sympy') for m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


# ------------------------------------------------------------------ command line
def _cli(argv):
    import io

    from granular_transport.io import cli

    out, err = io.StringIO(), io.StringIO()
    status = cli.main(argv, stdout=out, stderr=err)
    return status, out.getvalue(), err.getvalue()


def test_cli_spectrum_table_equals_the_api():
    """`granular-transport spectrum` rows are the spectrum() results of each (alpha, sector)."""
    import csv
    import io

    status, out, err = _cli(["spectrum", "--alpha", "0.5,0.9", "--dim", "2", "--sector", "vector,tensor",
                             "--level", "2", "--format", "csv", "--digits", "17"])
    assert status == 0, err
    rows = list(csv.DictReader(line for line in io.StringIO(out) if not line.startswith("#")))
    assert [float(r["alpha"]) for r in rows] == [0.5, 0.9]
    for r in rows:
        ref = {s: spectrum(float(r["alpha"]), dim=2, sector=s, level=2) for s in ("vector", "tensor")}
        for s in ref:
            assert float(r[f"{s}_rate"]) == pytest.approx(ref[s].slowest_kinetic, rel=1e-15)
            assert (r[f"{s}_is_continuum"] == "True") == ref[s].slowest_is_continuum
        slowest = min(x.slowest_kinetic for x in ref.values())
        assert float(r["slowest"]) == pytest.approx(slowest, rel=1e-15)
        assert float(r["ratio_to_zeta"]) == pytest.approx(slowest / ref["vector"].zeta, rel=1e-14)
        assert float(r["ratio_to_cooling"]) == pytest.approx(2 * slowest / ref["vector"].zeta, rel=1e-14)
        assert float(r["nu0"]) == pytest.approx(ref["tensor"].nu0, rel=1e-15)


@pytest.mark.parametrize("argv, match", [
    (["spectrum", "--sector", "scalr"], "unknown sector 'scalr'"),
    (["spectrum", "--method", "sonine", "--level", "2"], "--level is an option of --method radial"),
    (["spectrum", "--order", "8"], "--order is an option of --method sonine"),
    (["spectrum", "--level", "7"], "--level"),
    (["spectrum", "--alpha", "1.5"], "alpha"),
])
def test_cli_spectrum_bad_input_exits_2(argv, match):
    status, out, err = _cli(argv)
    assert status == 2 and out == ""
    assert match in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err
