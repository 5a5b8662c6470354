r"""The converged dense-gas (Enskog) coefficients as source code: Python, C, Fortran, LaTeX and sympy.

For CFD codes (MFIX, OpenFOAM, ...) each dense coefficient of the default ``converged`` method is
written as a function of ``(alpha, phi, chi, dlnchi_dphi)`` -- restitution coefficient, solid
fraction, the code's own contact value chi(phi) and d ln chi/d phi -- in the reduced units of
``docs/theory.md`` (Enskog) §1.  The function evaluates the certified Chebyshev series of the response entries
it needs (functions of alpha alone, ``docs/theory.md`` (Enskog) §11: the dilute zeta*, kappa0 = kappa*,
mu0 = mu*, eta0 = eta* from the converged series, the others from the dense series) by Clenshaw's
recurrence -- the emitters of :mod:`granular_transport.io.series_code` -- and combines them
(:func:`granular_transport.symbolic.dense_forms.combine_expression`, the formulas of
:func:`granular_transport.enskog.response.combine`), e.g.

.. math::
    \kappa^* = \frac{\kappa_0 + x\kappa_1}{\chi} + \phi(t_{q0} + xt_{q1}) + \phi x k_c,\qquad x = \phi\chi .

Layout per language (``<q>_star_dense_d<dim>``, ``zeta_U_dense_d<dim>``; ``name`` overrides it for
one quantity):

- Python: one function per entry series (``gt_dense_d<dim>_<entry>``) and the quantity functions;
  floats or numpy arrays.
- C99: ``#include <math.h>``, each entry series a ``static`` function inside an include guard
  (``GT_DENSE_D3_KAPPA1``), so that outputs for several quantities can be pasted into one file, and
  ``double name(double alpha, double phi, double chi, double dlnchi_dphi)`` with a loop version
  ``name_n(alpha, phi, chi, dlnchi_dphi, out, n)`` over arrays.
- Fortran: a module (``name_mod``, or ``granular_dense_d<dim>`` for several quantities) with the
  entry series as private ``elemental`` functions and the quantity functions public and
  ``elemental``.
- LaTeX: the combination formula, then each entry's series and coefficient table.
- sympy: :func:`granular_transport.symbolic.dense_forms.dense_closed_form` (``converged``).

The header comment holds both data versions (dilute and dense series), each entry's certificate
(largest deviation from fresh radial solves) and error bound (certificate + solver error), and
says how the library propagates them.  ``tests/test_dense_code.py`` compiles the C and Fortran and
compares with :func:`granular_transport.transport`.
"""
import re

#: Output languages.
FORMATS = ("latex", "sympy", "python", "c", "fortran")
#: LaTeX symbols of the response entries and variables (docs/theory.md, Enskog §11).
LATEX_NAMES = {
    "zeta": r"\zeta^*", "kappa0": r"\kappa_0", "kappa1": r"\kappa_1", "tq0": "t_{q0}", "tq1": "t_{q1}",
    "mu0": r"\mu_0", "mu_a": r"\mu_a", "mu_b": r"\mu_b", "mu_c": r"\mu_c", "tB0": "t_{B0}", "tBa": "t_{Ba}",
    "tBb": "t_{Bb}", "tBc": "t_{Bc}", "eta0": r"\eta_0", "eta1": r"\eta_1", "tp0": "t_{p0}", "tp1": "t_{p1}",
    "kc": "k_c", "lc": "l_c", "z10": "z_{10}", "z11": "z_{11}", "dlnchi_dphi": "D",
}
#: LaTeX symbols of the dense quantities.
LATEX_QUANTITIES = {"p": "p^*", "zeta0": r"\zeta_0^*", "zeta_U": r"\zeta_U", "eta_k": r"\eta_k^*", "eta": r"\eta^*",
                    "lambda": r"\lambda^*", "kappa_k": r"\kappa_k^*", "kappa": r"\kappa^*", "mu_k": r"\mu_k^*",
                    "mu": r"\mu^*"}


def function_name(quantity, dim):
    """Default name of the generated function: ``<quantity>_star_dense_d<dim>`` (``zeta_U_dense_d<dim>``)."""
    return f"{quantity}{'' if quantity == 'zeta_U' else '_star'}_dense_d{dim}"


def _helper(entry, dim):
    return f"gt_dense_d{dim}_{entry}"


def _check(quantities, dim, fmt, name):
    from granular_transport.symbolic.dense_forms import QUANTITIES
    from granular_transport.validate import check_choice, check_dim

    try:
        qs = (quantities,) if isinstance(quantities, str) else tuple(quantities)
    except TypeError:
        raise ValueError(f"quantities must be a name or a sequence of names from {', '.join(QUANTITIES)}; "
                         f"got {quantities!r}") from None
    if not qs:
        raise ValueError(f"quantities must name at least one of {', '.join(QUANTITIES)}")
    qs = tuple(dict.fromkeys(check_choice(q, "quantity", QUANTITIES) for q in qs))
    dim = check_dim(dim)
    fmt = check_choice(fmt, "format", FORMATS)
    if name is not None and len(qs) != 1:
        raise ValueError(f"name names the function of one quantity; got {len(qs)} quantities")
    if name is not None and not (isinstance(name, str) and re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", name)):
        raise ValueError(f"name must be an ASCII identifier starting with a letter (valid in Python, C and "
                         f"Fortran), got {name!r}")
    return qs, dim, fmt


def _entries(quantities, dim):
    from granular_transport.symbolic.dense_forms import ENTRIES, entries

    used = {e for q in quantities for e in entries(q, dim)}
    return tuple(e for e in ENTRIES if e in used)


def header(quantities, dim, names=None):
    """Comment lines (without the comment marks): what, variables, units, data versions, certificates.

    ``names``: the generated function of each quantity, listed with it (code formats).
    """
    from granular_transport.symbolic import converged, dense_converged
    from granular_transport.symbolic.dense_forms import DESCRIPTIONS, entry_series
    from granular_transport.version import __version__

    qs, dim, _ = _check(quantities, dim, "c", None)
    shape = "spheres, phi = pi n sigma^3/6" if dim == 3 else "disks, phi = pi n sigma^2/4"
    lines = [DESCRIPTIONS[q] + (f": {n}" if n else "") for q, n in zip(qs, names or [None] * len(qs))]
    lines += [f"Dense granular gas (Enskog), d = {dim} ({shape}), reduced units of granular_transport docs/theory.md (Enskog) "
              "section 1 (eta0, kappa0, nu0 of the dilute elastic gas at the same n, T).",
              "Arguments: alpha (restitution coefficient, 0 <= alpha <= 1), phi (solid fraction), chi (contact value "
              "chi(phi) of your code), dlnchi_dphi (d ln chi/d phi).",
              "Method: the converged (radial) dense response (docs/theory.md, Enskog section 11), Chebyshev series in "
              "2 alpha - 1 of these entries of alpha alone, combined exactly for any phi, chi, dlnchi_dphi:"]
    for e in _entries(qs, dim):
        s = entry_series(e, dim)
        lines.append(f"  {e}: {s['source']}, degree {len(s['coef']) - 1}; certificate {s['certificate']:.2e}, "
                     f"error bound <= {s['error']:.2e} (absolute, over [0, 1])")
    lines += ["Certificate: max deviation of the series from fresh radial solves; error bound: certificate + the "
              "radial solver's own error estimate; the library propagates the bounds of the entries linearly to the "
              "coefficients (transport(alpha, dim, phi=...).errors).",
              f"Data: dilute {converged.version()}; dense {dense_converged.version()}; "
              f"granular_transport {__version__}."]
    return lines


def _series_args(entry, dim):
    from granular_transport.symbolic.dense_forms import entry_series

    s = entry_series(entry, dim)
    return _helper(entry, dim), s["coef"], s["factor"], s["offset"]


def _python(qs, dim, name):
    import sympy

    from granular_transport.io.series_code import python_series
    from granular_transport.symbolic.dense_forms import DESCRIPTIONS, combine_expression, entries

    blocks = [python_series(*_series_args(e, dim), doc=f"Response entry {e}(alpha), d = {dim} (Chebyshev series).")
              for e in _entries(qs, dim)]
    for q in qs:
        lines = [f"def {name or function_name(q, dim)}(alpha, phi, chi, dlnchi_dphi):",
                 f'    """{DESCRIPTIONS[q]}, dense gas, d = {dim}; floats or numpy arrays."""']
        lines += [f"    {e} = {_helper(e, dim)}(alpha)" for e in entries(q, dim)]
        lines.append(f"    return {sympy.pycode(combine_expression(q, dim))}")
        blocks.append("\n".join(lines))
    return "\n\n\n".join(blocks)


def _c(qs, dim, name):
    import sympy

    from granular_transport.io.series_code import c_series
    from granular_transport.symbolic.dense_forms import DESCRIPTIONS, combine_expression, entries

    blocks = ["#include <math.h>"]
    for e in _entries(qs, dim):
        guard = _helper(e, dim).upper()
        blocks.append(f"#ifndef {guard}\n#define {guard}\n{c_series(*_series_args(e, dim), static=True)}\n#endif")
    args = "double alpha, double phi, double chi, double dlnchi_dphi"
    for q in qs:
        fname = name or function_name(q, dim)
        lines = [f"/* {DESCRIPTIONS[q]}, dense gas, d = {dim}. */", f"double {fname}({args})", "{"]
        lines += [f"    const double {e} = {_helper(e, dim)}(alpha);" for e in entries(q, dim)]
        lines += [f"    return {sympy.ccode(combine_expression(q, dim), standard='c99')};", "}", "",
                  f"/* {fname} at n points: out[i] = {fname}(alpha[i], phi[i], chi[i], dlnchi_dphi[i]). */",
                  f"void {fname}_n(const double *alpha, const double *phi, const double *chi, "
                  "const double *dlnchi_dphi, double *out, long n)",
                  "{",
                  f"    for (long i = 0; i < n; ++i) out[i] = {fname}(alpha[i], phi[i], chi[i], dlnchi_dphi[i]);",
                  "}"]
        blocks.append("\n".join(lines))
    return "\n\n".join(blocks)


def _indent(text, by="    "):
    return "\n".join(by + ln if ln else ln for ln in text.splitlines())


def _fortran(qs, dim, name):
    import sympy

    from granular_transport.io.series_code import fortran_series
    from granular_transport.symbolic.dense_forms import DESCRIPTIONS, combine_expression, entries

    names = [name or function_name(q, dim) for q in qs]
    module = f"{names[0]}_mod" if len(qs) == 1 else f"granular_dense_d{dim}"
    body = [fortran_series(*_series_args(e, dim)) for e in _entries(qs, dim)]
    for q, fname in zip(qs, names):
        used = entries(q, dim)
        lines = [f"! {DESCRIPTIONS[q]}, dense gas, d = {dim}",
                 f"elemental function {fname}(alpha, phi, chi, dlnchi_dphi) result(v)",
                 "    implicit none",
                 "    integer, parameter :: dp = kind(1.0d0)",
                 "    real(dp), intent(in) :: alpha, phi, chi, dlnchi_dphi",
                 "    real(dp) :: v"]
        if used:
            lines.append("    real(dp) :: " + ", ".join(used))
        lines += [f"    {e} = {_helper(e, dim)}(alpha)" for e in used]
        lines += [_indent(sympy.fcode(combine_expression(q, dim), assign_to="v", standard=95, source_format="free")),
                  f"end function {fname}"]
        body.append("\n".join(lines))
    return "\n".join([f"module {module}", "    implicit none", "    private"] + [f"    public :: {n}" for n in names]
                     + ["contains", "\n\n".join(_indent(b) for b in body), f"end module {module}"])


def _latex(qs, dim):
    import sympy

    from granular_transport.io.series_code import latex_series
    from granular_transport.symbolic.dense_forms import combine_expression

    names = {sympy.Symbol(k): v for k, v in LATEX_NAMES.items()}
    exprs = [combine_expression(q, dim) for q in qs]
    out = []
    for q, e in zip(qs, exprs):
        out += [r"\begin{equation}", f"{LATEX_QUANTITIES[q]}(\\alpha, \\phi) = {sympy.latex(e, symbol_names=names)}",
                r"\end{equation}"]
    uses_d = any(sympy.Symbol("dlnchi_dphi") in e.free_symbols for e in exprs)
    out.append((r"with $D = \partial\ln\chi/\partial\phi$ and " if uses_d else "with ")
               + r"the response entries (functions of $\alpha$ alone; granular\_transport docs/theory.md (Enskog), section 11):")
    out += [latex_series(LATEX_NAMES[e], *_series_args(e, dim)[1:]) for e in _entries(qs, dim)]
    return "\n".join(out)


def dense_code(quantities, dim=3, fmt="c", comment=True, name=None):
    r"""The converged dense coefficient(s) as functions of (alpha, phi, chi, dlnchi_dphi) in language ``fmt``.

    Parameters
    ----------
    quantities : str or sequence of str
        From ``p, zeta0, zeta_U, eta_k, eta, lambda, kappa_k, kappa, mu_k, mu`` (docs/theory.md, Enskog §1:
        p* = p/(nT), zeta0* = zeta0/nu0, zeta_U [-], eta* = eta/eta0, lambda* = lambda/eta0,
        kappa* = kappa/kappa0, mu* = n mu/(T kappa0)).  Several quantities share one copy of the
        entry series (and, in Fortran, one module).
    dim : {2, 3}
        Dimension (d = 3 spheres, phi = pi n sigma^3/6; d = 2 disks, phi = pi n sigma^2/4).
    fmt : {"latex", "sympy", "python", "c", "fortran"}
        Output language (module docstring); ``sympy``: ``sympy.sstr`` of
        :func:`granular_transport.symbolic.dense_forms.dense_closed_form`, one line per quantity.
    comment : bool
        Start with the header comment (data versions, certificates, error bounds).
    name : str, optional
        Name of the function (Python, C, Fortran) when there is one quantity; default
        :func:`function_name`.

    Returns
    -------
    str
        Ends with a newline.

    Raises
    ------
    ValueError
        For an unknown quantity, dimension or format, or a ``name`` that is not an identifier or is
        given with several quantities.
    granular_transport.symbolic.dense_converged.DenseDataError
        If the shipped dense data file is missing or malformed.
    """
    from granular_transport.io.series_code import COMMENT

    qs, dim, fmt = _check(quantities, dim, fmt, name)
    if fmt == "sympy":
        import sympy

        from granular_transport.symbolic.dense_forms import dense_closed_form

        body = "\n".join(sympy.sstr(dense_closed_form(q, "converged", dim)) for q in qs)
    elif fmt == "latex":
        body = _latex(qs, dim)
    else:
        body = {"python": _python, "c": _c, "fortran": _fortran}[fmt](qs, dim, name)
    names = None if fmt in ("sympy", "latex") else [name or function_name(q, dim) for q in qs]
    lines = [f"{COMMENT[fmt]} {h}" for h in header(qs, dim, names)] if comment else []
    return "\n".join(lines + [body]) + "\n"
