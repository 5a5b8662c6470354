"""The certified converged series exported as code: Python, C, Fortran, sympy, LaTeX.

Reference: the library's own evaluation of the same series (granular_transport.symbolic.converged),
which the certificate ties to fresh radial solves (tests/test_converged.py).  The generated C and
Fortran are compiled with the system compilers and must agree with it to 1e-13 relative.
"""
import ctypes
import shutil
import subprocess

import numpy as np
import pytest

import granular_transport as gt
from granular_transport.io.cli import main as cli_main
from granular_transport.io.series_code import QUANTITIES, series_code
from granular_transport.symbolic.converged import evaluate

ALPHA = np.concatenate([[0.0, 1.0, 0.70710678], np.linspace(0.0, 1.0, 97)[1:-1], [1e-9, 1 - 1e-9]])
CASES = [(q, d) for d in (2, 3) for q in QUANTITIES]


def library(q, d, alpha=ALPHA):
    return evaluate(np.asarray(alpha, dtype=float), d, (q,))[0][q]


def close(got, want):
    scale = np.maximum(np.abs(want), 1e-3 * np.max(np.abs(want)))
    return np.max(np.abs(got - want) / scale)


@pytest.mark.parametrize("q,d", CASES)
def test_python_code_matches_library_on_floats_and_arrays(q, d):
    ns = {}
    exec(series_code(q, d, "python"), ns)
    f = ns[f"{q}_star_d{d}" if q not in ("a2", "a3") else f"{q}_d{d}"]
    assert close(f(ALPHA), library(q, d)) < 1e-13
    assert close(np.array([f(float(a)) for a in ALPHA]), library(q, d)) < 1e-13


@pytest.mark.parametrize("q,d", [("eta", 3), ("mu", 2), ("zeta", 3)])
def test_sympy_expression_matches_library(q, d):
    import sympy

    expr = gt.closed_form(q, method="converged", dim=d)
    got = np.array([float(expr.evalf(30, subs={sympy.Symbol("alpha"): a})) for a in ALPHA[::7]])
    assert close(got, library(q, d, ALPHA[::7])) < 1e-13


@pytest.mark.skipif(shutil.which("gcc") is None, reason="no C compiler (gcc)")
def test_c_code_compiles_and_matches(tmp_path):
    src = "\n\n".join(series_code(q, d, "c") for q, d in CASES)
    (tmp_path / "series.c").write_text(src)
    lib = tmp_path / "libseries.so"
    subprocess.run(["gcc", "-std=c99", "-O2", "-Wall", "-Werror", "-shared", "-fPIC", "-o", str(lib),
                    str(tmp_path / "series.c")], check=True, capture_output=True, text=True)
    so = ctypes.CDLL(str(lib))
    for q, d in CASES:
        name = f"{q}_star_d{d}" if q not in ("a2", "a3") else f"{q}_d{d}"
        fn = getattr(so, name)
        fn.restype, fn.argtypes = ctypes.c_double, [ctypes.c_double]
        got = np.array([fn(float(a)) for a in ALPHA])
        assert close(got, library(q, d)) < 1e-13, (q, d)
        vec = getattr(so, name + "_n")
        out = np.empty_like(ALPHA)
        vec(ALPHA.ctypes.data_as(ctypes.c_void_p), out.ctypes.data_as(ctypes.c_void_p), ctypes.c_long(ALPHA.size))
        np.testing.assert_array_equal(out, got)


@pytest.mark.skipif(shutil.which("gfortran") is None, reason="no Fortran compiler (gfortran)")
def test_fortran_code_compiles_and_matches(tmp_path):
    funcs = "\n\n".join(series_code(q, d, "fortran") for q, d in CASES)
    names = [f"{q}_star_d{d}" if q not in ("a2", "a3") else f"{q}_d{d}" for q, d in CASES]
    lits = [f"{a!r}d0" if "e" not in repr(a) else repr(a).replace("e", "d") for a in ALPHA.tolist()]
    alphas = ", &\n        ".join(", ".join(lits[i:i + 4]) for i in range(0, len(lits), 4))
    prog = ["program check", "    implicit none", "    integer, parameter :: dp = kind(1.0d0)",
            f"    real(dp) :: a({ALPHA.size}) = [ &\n        {alphas} ]"]
    prog += ["    interface"] + [f"        elemental function {n}(alpha) result(v)\n"
                                   f"            integer, parameter :: dp = kind(1.0d0)\n"
                                   f"            real(dp), intent(in) :: alpha\n            real(dp) :: v\n"
                                   f"        end function {n}" for n in names] + ["    end interface"]
    prog += [f"    write (*, '(*(es25.17))') {n}(a)" for n in names] + ["end program check"]
    (tmp_path / "series.f90").write_text(funcs + "\n\n" + "\n".join(prog) + "\n")
    subprocess.run(["gfortran", "-O2", "-Wall", "-o", str(tmp_path / "check"), str(tmp_path / "series.f90")],
                   check=True, capture_output=True, text=True, cwd=tmp_path)
    out = subprocess.run([str(tmp_path / "check")], check=True, capture_output=True, text=True).stdout.split("\n")
    for (q, d), line in zip(CASES, out):
        got = np.array([float(x) for x in line.split()])
        assert close(got, library(q, d)) < 1e-13, (q, d)


def test_header_carries_certificate_and_data_version():
    text = series_code("kappa", 3, "c")
    head = [ln for ln in text.splitlines() if ln.startswith("//")]
    assert any("Certificate" in ln for ln in head) and any("scripts/make_converged.py" in ln for ln in head)
    assert any("error bound" in ln for ln in head)


def test_latex_has_the_coefficient_table():
    text = series_code("mu", 2, "latex")
    assert r"\begin{tabular}{rr}" in text and r"(1-\alpha)" in text
    rows = [ln for ln in text.splitlines() if ln.endswith(r"\\") and "&" in ln and "$k$" not in ln]
    from granular_transport.symbolic.converged import representation
    assert len(rows) == representation(2).degree["mu"] + 1


def test_cli_closed_form_default_is_the_converged_series(capsys):
    assert cli_main(["closed-form", "eta", "--format", "python", "--assign", "eta_of"]) == 0
    out = capsys.readouterr().out
    ns = {}
    exec(out, ns)
    assert abs(ns["eta_of"](0.5) - gt.transport(0.5).eta) < 1e-14
    assert cli_main(["closed-form", "nu_eta"]) == 2
    assert "quantity must be one of" in capsys.readouterr().err
