"""Dense-gas (Enskog) closed forms and code for CFD codes: sympy, Python, C, Fortran, LaTeX, the CLI.

References:

- first-sonine: ``transport(alpha, dim, phi=..., method="first-sonine")`` (its own evaluation of the
  response of docs/theory.md, Enskog section 11), and at alpha = 1 the first Enskog approximation of
  docs/theory.md, Enskog section 8 (Chapman & Cowling for spheres, Gass for disks), exactly;
- converged: ``transport(alpha, dim, phi=...)`` (the shipped dense series combined by
  granular_transport.enskog.response.combine); the generated C and Fortran are compiled with the
  system compilers (skipped when absent), as in tests/test_series_code.py.

Agreement is measured relative to max(|value|, 1e-2 max over alpha of |value|): the coefficients are
sums of terms of either sign that cross zero (e.g. the kinetic kappa_k* at phi = 0.5), where only an
absolute accuracy relative to the terms' size is meaningful.
"""
import ctypes
import io
import math
import shutil
import subprocess
import sys

import numpy as np
import pytest
import sympy

import granular_transport as gt
from granular_transport.enskog.response import DENSE_QUANTITIES, RESPONSE_NAMES, combine
from granular_transport.io.cli import main as cli_main
from granular_transport.io.dense_code import dense_code, function_name
from granular_transport.symbolic.dense_forms import ENTRIES, QUANTITIES, VARIABLES, combine_expression, entries

SYMS = sympy.symbols(VARIABLES)
ALPHA_FS = np.concatenate([np.linspace(0.0, 1.0, 101), [1e-9, 0.70710678, 1 - 1e-9]])
CHI = {3: "carnahan-starling", 2: "henderson"}
#: (alpha, phi) points of the converged comparisons.
ALPHA_C = np.array([0.0, 1e-9, 0.1, 0.25, 0.5, 0.70710678, 0.9, 0.99, 1.0])
PHI_C = np.array([0.05, 0.3, 0.5])
RES = "lambda_"


def attr(q):
    return RES if q == "lambda" else q


def close(got, want):
    want = np.asarray(want, dtype=float)
    scale = np.maximum(np.abs(want), 1e-2 * np.max(np.abs(want)))
    scale = np.where(scale > 0, scale, 1.0)
    return float(np.max(np.abs(np.asarray(got, dtype=float) - want) / scale))


def run(argv):
    out, err = io.StringIO(), io.StringIO()
    return cli_main(argv, stdout=out, stderr=err), out.getvalue(), err.getvalue()


def test_names_match_the_response_module():
    assert QUANTITIES == DENSE_QUANTITIES
    assert set(ENTRIES) | {"a2"} == set(RESPONSE_NAMES)
    assert [k for k in RESPONSE_NAMES if k != "a2"] == list(ENTRIES)


@pytest.mark.parametrize("dim", [2, 3])
def test_combine_expression_is_combine(dim):
    """The symbolic transcription equals response.combine for random entries and states."""
    rng = np.random.default_rng(7)
    r = {k: rng.normal(size=5) for k in RESPONSE_NAMES}
    alpha, phi = rng.uniform(0, 1, 5), rng.uniform(0, 0.6, 5)
    chi, D = rng.uniform(1, 9, 5), rng.uniform(1, 12, 5)
    ref = combine(r, phi, chi, D, alpha, dim)
    for q in QUANTITIES:
        e = combine_expression(q, dim)
        names = entries(q, dim)
        f = sympy.lambdify(list(SYMS) + [sympy.Symbol(k) for k in names], e, "numpy")
        got = f(alpha, phi, chi, D, *[r[k] for k in names]) * np.ones(5)
        np.testing.assert_allclose(got, ref[q], rtol=1e-13, atol=1e-13, err_msg=q)


# --------------------------------------------------------------------------------------------
# task 1: exact first-Sonine dense closed forms
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("phi", [0.05, 0.3, 0.5])
def test_first_sonine_closed_forms_equal_transport(dim, phi):
    r = gt.transport(ALPHA_FS, dim, phi=phi, chi=CHI[dim], method="first-sonine", warn=False)
    for q in QUANTITIES:
        e = gt.closed_form(q, method="first-sonine", dim=dim, dense=True)
        assert e.free_symbols <= set(SYMS), (q, e.free_symbols)
        f = sympy.lambdify(SYMS, e, "numpy")
        got = f(ALPHA_FS, phi, r.chi, r.dlnchi_dphi) * np.ones_like(ALPHA_FS)
        assert close(got, getattr(r, attr(q))) < 1e-13, (q, close(got, getattr(r, attr(q))))


def test_first_sonine_structure_and_elastic_limit():
    """zeta_U, lambda* are phi chi, phi^2 chi times functions of alpha; alpha = 1 is docs/theory.md, Enskog section 8."""
    alpha, phi, chi, D = SYMS
    cf = {(q, d): gt.closed_form(q, dim=d, dense=True) for q in QUANTITIES for d in (2, 3)}
    for d in (2, 3):
        assert (cf["zeta_U", d] / (phi * chi)).free_symbols == {alpha}
        assert (cf["lambda", d] / (phi ** 2 * chi)).free_symbols == {alpha}
        assert D not in cf["kappa", d].free_symbols and D in cf["mu", d].free_symbols
    pi = sympy.pi
    elastic = {
        ("p", 3): 1 + 4 * phi * chi, ("lambda", 3): 256 / (5 * pi) * phi ** 2 * chi,
        ("eta", 3): (1 + sympy.Rational(8, 5) * phi * chi) ** 2 / chi + 768 / (25 * pi) * phi ** 2 * chi,
        ("kappa", 3): (1 + sympy.Rational(12, 5) * phi * chi) ** 2 / chi + 512 / (25 * pi) * phi ** 2 * chi,
        ("p", 2): 1 + 2 * phi * chi, ("lambda", 2): 16 / pi * phi ** 2 * chi,
        ("eta", 2): (1 + phi * chi) ** 2 / chi + 8 / pi * phi ** 2 * chi,
        ("kappa", 2): (1 + sympy.Rational(3, 2) * phi * chi) ** 2 / chi + 4 / pi * phi ** 2 * chi,
    }
    for (q, d), want in elastic.items():
        assert sympy.simplify(cf[q, d].subs(alpha, 1) - want) == 0, (q, d)
    for d in (2, 3):
        for q in ("zeta0", "zeta_U", "mu", "mu_k"):
            assert sympy.simplify(cf[q, d].subs(alpha, 1)) == 0, (q, d)


def test_closed_form_dense_bad_input():
    with pytest.raises(ValueError, match="quantity"):
        gt.closed_form("zeta", dense=True)
    with pytest.raises(ValueError, match=r"method \(dense gas\) must be one of 'first-sonine', 'converged'"):
        gt.closed_form("eta", method="modified-sonine", dense=True)
    with pytest.raises(ValueError, match="dense must be True or False"):
        gt.closed_form("eta", dense="yes")
    with pytest.raises(ValueError, match="dim"):
        gt.closed_form("eta", dim=4, dense=True)


# --------------------------------------------------------------------------------------------
# task 2: the converged dense response as code
# --------------------------------------------------------------------------------------------
def library(dim):
    """transport(..., phi=...) (converged) on the grid ALPHA_C x PHI_C, flattened."""
    r = gt.transport(ALPHA_C[:, None], dim, phi=PHI_C[None, :], chi=CHI[dim], warn=False)
    pts = {k: np.ravel(getattr(r, k)) for k in ("alpha", "phi", "chi", "dlnchi_dphi")}
    return pts, {q: np.ravel(getattr(r, attr(q))) for q in QUANTITIES}


@pytest.mark.parametrize("dim", [2, 3])
def test_python_code_matches_library(dim):
    ns = {}
    exec(dense_code(QUANTITIES, dim, "python"), ns)
    pts, want = library(dim)
    args = [pts[k] for k in ("alpha", "phi", "chi", "dlnchi_dphi")]
    for q in QUANTITIES:
        f = ns[function_name(q, dim)]
        assert close(f(*args) * np.ones_like(args[0]), want[q]) < 1e-13, q
        scalar = np.array([f(*(float(a[i]) for a in args)) for i in range(args[0].size)])
        assert close(scalar, want[q]) < 1e-13, q


def test_sympy_form_matches_library():
    """Evaluated in 30-digit arithmetic (mpmath), as the dilute series' docstring advises."""
    import mpmath

    pts, want = library(3)
    picks = [0, 13, 22, 26]
    for q in ("mu", "eta", "zeta_U"):
        e = gt.closed_form(q, method="converged", dim=3, dense=True)
        assert e.free_symbols <= set(SYMS)
        f = sympy.lambdify(SYMS, e, "mpmath")
        with mpmath.workdps(30):
            got = [float(f(*(mpmath.mpf(float(pts[k][i])) for k in ("alpha", "phi", "chi", "dlnchi_dphi"))))
                   for i in picks]
        assert close(got, want[q][picks]) < 1e-13, q


@pytest.mark.skipif(shutil.which("gcc") is None, reason="no C compiler (gcc)")
def test_c_code_compiles_and_matches(tmp_path):
    # both dimensions in one file, plus a separately generated function sharing helpers (include guards)
    src = "\n\n".join([dense_code(QUANTITIES, 2, "c"), dense_code(QUANTITIES, 3, "c"),
                       dense_code("mu", 3, "c", name="mu_again_d3")])
    (tmp_path / "dense.c").write_text(src)
    lib = tmp_path / "libdense.so"
    subprocess.run(["gcc", "-std=c99", "-O2", "-Wall", "-Werror", "-shared", "-fPIC", "-o", str(lib),
                    str(tmp_path / "dense.c"), "-lm"], check=True, capture_output=True, text=True)
    so = ctypes.CDLL(str(lib))
    for dim in (2, 3):
        pts, want = library(dim)
        args = [np.ascontiguousarray(pts[k]) for k in ("alpha", "phi", "chi", "dlnchi_dphi")]
        names = [(q, function_name(q, dim)) for q in QUANTITIES] + ([("mu", "mu_again_d3")] if dim == 3 else [])
        for q, name in names:
            fn = getattr(so, name)
            fn.restype, fn.argtypes = ctypes.c_double, [ctypes.c_double] * 4
            got = np.array([fn(*(float(a[i]) for a in args)) for i in range(args[0].size)])
            assert close(got, want[q]) < 1e-13, (dim, q)
            vec = getattr(so, name + "_n")
            out = np.empty_like(got)
            vec(*(a.ctypes.data_as(ctypes.c_void_p) for a in args), out.ctypes.data_as(ctypes.c_void_p),
                ctypes.c_long(out.size))
            np.testing.assert_array_equal(out, got)


def _fortran_literals(values):
    lits = [repr(float(v)).replace("e", "d") if "e" in repr(float(v)) else f"{float(v)!r}d0" for v in values]
    return ", &\n        ".join(", ".join(lits[i:i + 3]) for i in range(0, len(lits), 3))


@pytest.mark.skipif(shutil.which("gfortran") is None, reason="no Fortran compiler (gfortran)")
def test_fortran_code_compiles_and_matches(tmp_path):
    mods = [dense_code(QUANTITIES, d, "fortran") for d in (2, 3)]
    prog = ["program check", "    use granular_dense_d2", "    use granular_dense_d3", "    implicit none",
            "    integer, parameter :: dp = kind(1.0d0)"]
    data = {d: library(d) for d in (2, 3)}
    for d in (2, 3):
        pts = data[d][0]
        n = pts["alpha"].size
        for k in ("alpha", "phi", "chi", "dlnchi_dphi"):
            prog.append(f"    real(dp) :: {k}{d}({n}) = [ &\n        {_fortran_literals(pts[k])} ]")
    for d in (2, 3):
        prog += [f"    write (*, '(*(es25.17))') {function_name(q, d)}(alpha{d}, phi{d}, chi{d}, dlnchi_dphi{d})"
                 for q in QUANTITIES]
    prog.append("end program check")
    (tmp_path / "dense.f90").write_text("\n\n".join(mods) + "\n\n" + "\n".join(prog) + "\n")
    subprocess.run(["gfortran", "-O2", "-Wall", "-o", str(tmp_path / "check"), str(tmp_path / "dense.f90")],
                   check=True, capture_output=True, text=True, cwd=tmp_path)
    lines = subprocess.run([str(tmp_path / "check")], check=True, capture_output=True, text=True).stdout.split("\n")
    cases = [(d, q) for d in (2, 3) for q in QUANTITIES]
    for (d, q), line in zip(cases, lines):
        got = np.array([float(x) for x in line.split()])
        assert close(got, data[d][1][q]) < 1e-13, (d, q)


def test_header_latex_and_names():
    text = dense_code("mu", 3, "c")
    head = [ln for ln in text.splitlines() if ln.startswith("//")]
    assert any("scripts/make_converged.py" in ln for ln in head)
    assert any("scripts/make_dense_converged.py" in ln for ln in head)
    for e in entries("mu", 3):
        assert any(ln.startswith(f"//   {e}: ") and "certificate" in ln and "error bound" in ln for ln in head), e
    assert "double mu_star_dense_d3(double alpha, double phi, double chi, double dlnchi_dphi)" in text
    tex = dense_code(["eta", "mu"], 2, "latex")
    assert tex.count(r"\begin{equation}") == 2 + len(set(entries("eta", 2)) | set(entries("mu", 2)))
    assert r"\mu^*(\alpha, \phi) = " in tex and r"D = \partial\ln\chi/\partial\phi" in tex
    assert r"\begin{tabular}{rr}" in tex and "t_{Bc}" in tex
    assert function_name("zeta_U", 2) == "zeta_U_dense_d2" and function_name("lambda", 3) == "lambda_star_dense_d3"
    assert "module zeta_U_dense_d3_mod" in dense_code("zeta_U", 3, "fortran", comment=False)
    with pytest.raises(ValueError, match="name names the function of one quantity"):
        dense_code(["eta", "mu"], 3, "c", name="f")
    with pytest.raises(ValueError, match="quantity must be one of"):
        dense_code("zeta", 3, "c")


# --------------------------------------------------------------------------------------------
# task 3: the command line
# --------------------------------------------------------------------------------------------
def test_cli_first_sonine_python_equals_sympy():
    status, out, err = run(["closed-form", "mu", "--dense", "--method", "first-sonine", "--format", "python"])
    assert status == 0, err
    head, code = out.splitlines()
    assert head.startswith("# ") and "dense gas" in head and "first-sonine" in head
    e = gt.closed_form("mu", dim=3, dense=True)
    for state in ((0.3, 0.2, 1.9, 3.1), (0.9, 0.5, 6.0, 6.4)):
        got = eval(code, {"math": math, **dict(zip(VARIABLES, state))})
        assert got == pytest.approx(float(e.subs(dict(zip(SYMS, state)))), rel=1e-12)


@pytest.mark.skipif(shutil.which("gcc") is None, reason="no C compiler (gcc)")
def test_cli_first_sonine_c_and_fortran_compile(tmp_path):
    """The exact forms with pi (lambda*, kappa*) compile as strict C99 and Fortran and give the sympy value."""
    state = (0.6, 0.35, 3.2, 4.4)
    funcs, calls = [], []
    for q in ("lambda", "kappa", "zeta_U", "mu"):
        status, out, err = run(["closed-form", q, "--dense", "--method", "first-sonine", "--format", "c",
                                "--assign", "r", "--dim", "2"])
        assert status == 0, err
        funcs.append(f"static double f_{q}(double alpha, double phi, double chi, double dlnchi_dphi) "
                     f"{{ double r;\n{out}\nreturn r; }}\n")
        calls.append(f'printf("%.17g\\n", f_{q}({", ".join(map(repr, state))}));')
    src = ("#include <math.h>\n#include <stdio.h>\n" + "".join(funcs) + "int main(void) {\n" + "\n".join(calls)
           + "\nreturn 0; }\n")
    (tmp_path / "f.c").write_text(src)
    subprocess.run(["gcc", "-std=c99", "-Wall", "-Werror", "-o", str(tmp_path / "f"), str(tmp_path / "f.c"), "-lm"],
                   check=True, capture_output=True, text=True)
    got = subprocess.run([str(tmp_path / "f")], check=True, capture_output=True, text=True).stdout.split()
    for q, g in zip(("lambda", "kappa", "zeta_U", "mu"), got):
        want = float(gt.closed_form(q, dim=2, dense=True).subs(dict(zip(SYMS, state))))
        assert float(g) == pytest.approx(want, rel=1e-13), q
    if shutil.which("gfortran") is None:
        return
    status, out, _ = run(["closed-form", "lambda", "--dense", "--method", "first-sonine", "--format", "fortran",
                          "--assign", "r", "--bare"])
    decl = "real(8) :: alpha, phi, chi, dlnchi_dphi, r"
    src = (f"program t\nimplicit none\n{decl}\nalpha = 0.6d0\nphi = 0.35d0\nchi = 3.2d0\ndlnchi_dphi = 4.4d0\n"
           + out + "print '(ES25.17)', r\nend program t\n")
    (tmp_path / "t.f90").write_text(src)
    subprocess.run(["gfortran", "-o", str(tmp_path / "t"), str(tmp_path / "t.f90")], check=True, capture_output=True)
    got = float(subprocess.run([str(tmp_path / "t")], capture_output=True, text=True, check=True).stdout)
    assert got == pytest.approx(float(gt.closed_form("lambda", dim=3, dense=True).subs(dict(zip(SYMS, state)))),
                                rel=1e-13)


def test_cli_converged_default_python(tmp_path):
    status, out, err = run(["closed-form", "eta", "--dense", "--format", "python", "--assign", "eta_of", "--dim", "2"])
    assert status == 0, err
    ns = {}
    exec(out, ns)
    r = gt.transport(0.5, 2, phi=0.3)
    assert ns["eta_of"](0.5, 0.3, r.chi, r.dlnchi_dphi) == pytest.approx(r.eta, rel=1e-13)
    target = tmp_path / "kappa.f90"
    status, out, _ = run(["closed-form", "kappa", "--dense", "--format", "fortran", "-o", str(target)])
    assert status == 0 and out == "" and "module kappa_star_dense_d3_mod" in target.read_text()
    status, out, _ = run(["closed-form", "p", "--dense", "--format", "sympy", "--bare"])
    assert status == 0 and sympy.expand(sympy.sympify(out) - gt.closed_form("p", dim=3, dense=True)) == 0


@pytest.mark.parametrize("argv, message", [
    (["closed-form", "p"], "QUANTITY p is a dense-gas quantity: add --dense"),
    (["closed-form", "lambda", "--method", "first-sonine"], "add --dense"),
    (["closed-form", "zeta", "--dense"], "QUANTITY zeta is not a dense-gas quantity"),
    (["closed-form", "nu_eta", "--dense", "--method", "first-sonine"], "not a dense-gas quantity"),
    (["closed-form", "mu", "--dense", "--method", "modified-sonine"], "modified-sonine has no dense"),
    (["closed-form", "mu", "--dense", "--format", "c", "--assign", "1x"], "name must be an ASCII identifier"),
    (["closed-form", "viscosity", "--dense"], "invalid choice: 'viscosity'"),
    (["closed-form", "mu", "--dense", "--dim", "4"], "invalid choice: 4"),
    (["closed-form", "mu", "--dense", "--format", "rust"], "invalid choice: 'rust'"),
])
def test_cli_bad_input(argv, message):
    status, out, err = run(argv)
    assert status == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("granular-transport") and "error:" in err, err
    assert message in err, err


def test_import_stays_light():
    code = ("import sys, granular_transport, granular_transport.io.cli, granular_transport.io.dense_code, "
            "granular_transport.symbolic.dense_forms; print('sympy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout
    assert out.strip() == "False"
