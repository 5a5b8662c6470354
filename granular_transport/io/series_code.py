r"""The certified converged series as source code: Python, C, Fortran, LaTeX and sympy.

Each quantity of the shipped representation (:mod:`granular_transport.symbolic.converged`) is

.. math::
    q(\alpha) = q_1 + f_q(\alpha) \sum_{k=0}^{n} c_k T_k(2\alpha - 1),

written out as a function of alpha with its coefficients (17 significant digits, so the doubles
round-trip exactly) and evaluated by Clenshaw's recurrence; no dependencies.  The header comment
holds the data version, the certificate (largest deviation of the series from fresh radial solves)
and the largest error bound the library reports for the quantity (certificate + the radial solver's
own error estimate).  The generated C and Fortran are compiled and compared with the library in
``tests/test_series_code.py``.  The emitters :func:`python_series`, :func:`c_series`,
:func:`fortran_series` and :func:`latex_series` take any coefficient list; the dense-gas code of
:mod:`granular_transport.io.dense_code` uses them for its response entries.
"""

#: Quantities of the converged series that can be exported.
QUANTITIES = ("eta", "kappa", "mu", "zeta", "a2", "a3")
#: Output languages.
FORMATS = ("latex", "sympy", "python", "c", "fortran")
COMMENT = {"latex": "%", "sympy": "#", "python": "#", "c": "//", "fortran": "!"}
#: LaTeX symbol of each quantity.
LATEX_SYMBOLS = {"eta": r"\eta^*", "kappa": r"\kappa^*", "mu": r"\mu^*", "zeta": r"\zeta^*", "a2": "a_2",
                 "a3": "a_3"}


def _series(quantity, dim):
    from granular_transport.symbolic.converged import QUANTITIES as ALL
    from granular_transport.symbolic.converged import representation
    from granular_transport.validate import check_choice, check_dim

    quantity = check_choice(quantity, "quantity", QUANTITIES)
    dim = check_dim(dim)
    rep = representation(dim)
    j = ALL.index(quantity)
    coef = [float(c) for c in rep.C[:rep.degree[quantity] + 1, j]]
    return quantity, dim, rep, coef, rep.factor[j], float(rep.offset[j])


def header(quantity, dim):
    """Comment text (without the comment marks): what, units, data version, certified error."""
    from granular_transport.symbolic.converged import version
    from granular_transport.version import __version__

    quantity, dim, rep, coef, _, _ = _series(quantity, dim)
    cert = rep.certificate[quantity]
    err = float(rep.err_bins[:, rep.columns((quantity,))[0]].max())
    star = "" if quantity in ("a2", "a3") else "*"
    return [f"{quantity}{star}(alpha), 0 <= alpha <= 1, d = {dim}, reduced units (granular_transport docs/theory.md):",
            f"the converged (radial) solution as a Chebyshev series of degree {len(coef) - 1} in 2 alpha - 1.",
            f"Certificate: max deviation from fresh radial solves {cert['max_abs']:.2e} absolute, "
            f"{cert['max_rel']:.2e} relative;",
            f"error bound (certificate + solver error) at most {err:.2e} absolute over [0, 1] "
            "(per alpha bin in the library).",
            f"Data: {version()}; granular_transport {__version__}."]


def _name(quantity, dim, name=None):
    if name:
        return name
    return f"{quantity}_star_d{dim}" if quantity not in ("a2", "a3") else f"{quantity}_d{dim}"


def _factor_text(kind):
    if kind == "1":
        return None
    return {"1-alpha": "(1.0 - alpha)", "1-alpha^2": "(1.0 - alpha*alpha)"}[kind]


def python_series(name, coef, kind="1", offset=0.0, doc=None):
    r"""A Python function ``name(alpha)`` = ``offset + f(alpha) sum_k coef[k] T_k(2 alpha - 1)`` (Clenshaw).

    Parameters
    ----------
    name : str
        Function name.
    coef : sequence of float
        Chebyshev coefficients :math:`c_0 .. c_n` (written with ``repr``: the doubles round-trip).
    kind : {"1", "1-alpha", "1-alpha^2"}
        The factor :math:`f(\alpha)`.
    offset : float
        The constant :math:`q_1` added (omitted when 0).
    doc : str, optional
        Docstring of the function.

    Returns
    -------
    str
        The ``def`` block (no trailing newline); it works on floats and on numpy arrays.
    """
    lines = [f"def {name}(alpha):"]
    if doc:
        lines.append(f'    """{doc}"""')
    lines += ["    c = (" + ", ".join(repr(x) for x in coef) + ",)",
              "    t2 = 4.0 * alpha - 2.0",
              "    b1 = 0.0 * alpha",
              "    b2 = 0.0 * alpha",
              "    for ck in c[:0:-1]:",
              "        b1, b2 = ck + t2 * b1 - b2, b1",
              "    s = c[0] + 0.5 * t2 * b1 - b2"]
    f = _factor_text(kind)
    expr = "s" if f is None else f"{f} * s"
    lines.append(f"    return {repr(offset) + ' + ' if offset else ''}{expr}")
    return "\n".join(lines)


def python_code(quantity, dim, name=None):
    quantity, dim, rep, coef, kind, off = _series(quantity, dim)
    return python_series(_name(quantity, dim, name), coef, kind, off,
                         doc=f"{quantity}(alpha) for d = {dim}: works on floats and on numpy arrays (Clenshaw).")


def c_series(name, coef, kind="1", offset=0.0, static=False):
    """A C99 function ``double name(double alpha)``: the series of :func:`python_series` by Clenshaw.

    ``static`` gives it internal linkage (a helper private to its file).  Returns the function text
    without a trailing newline.
    """
    n = len(coef)
    f = _factor_text(kind)
    expr = "s" if f is None else f"{f} * s"
    body = "\n".join(f"        {x!r}," for x in coef)
    return "\n".join([
        f"{'static ' if static else ''}double {name}(double alpha)",
        "{",
        f"    static const double c[{n}] = {{",
        body,
        "    };",
        "    const double t2 = 4.0 * alpha - 2.0;",
        "    double b1 = 0.0, b2 = 0.0, b0;",
        f"    for (int k = {n - 1}; k >= 1; --k) {{",
        "        b0 = c[k] + t2 * b1 - b2;",
        "        b2 = b1;",
        "        b1 = b0;",
        "    }",
        "    const double s = c[0] + 0.5 * t2 * b1 - b2;",
        f"    return {repr(offset) + ' + ' if offset else ''}{expr};",
        "}"])


def c_code(quantity, dim, name=None):
    quantity, dim, rep, coef, kind, off = _series(quantity, dim)
    name = _name(quantity, dim, name)
    return "\n".join([
        c_series(name, coef, kind, off),
        "",
        f"/* {name} at n values: out[i] = {name}(alpha[i]) (a loop the compiler can vectorise). */",
        f"void {name}_n(const double *alpha, double *out, long n)",
        "{",
        f"    for (long i = 0; i < n; ++i) out[i] = {name}(alpha[i]);",
        "}"])


def fortran_literal(x):
    """A Fortran double-precision literal with 17 significant digits (``1.2500000000000000d-1``)."""
    m, e = f"{x:.16e}".split("e")
    return f"{m}d{int(e)}"


def fortran_series(name, coef, kind="1", offset=0.0):
    """A Fortran ``elemental function name(alpha) result(v)``: the series of :func:`python_series`."""
    n = len(coef)
    data = ", &\n".join("        " + ", ".join(fortran_literal(x) for x in coef[i:i + 3]) for i in range(0, n, 3))
    f = {"1": None, "1-alpha": "(1.0d0 - alpha)", "1-alpha^2": "(1.0d0 - alpha*alpha)"}[kind]
    expr = "s" if f is None else f"{f} * s"
    return "\n".join([
        f"elemental function {name}(alpha) result(v)",
        "    implicit none",
        "    integer, parameter :: dp = kind(1.0d0)",
        "    real(dp), intent(in) :: alpha",
        "    real(dp) :: v",
        f"    real(dp), parameter :: c(0:{n - 1}) = [ &",
        data + " ]",
        "    real(dp) :: t2, b0, b1, b2, s",
        "    integer :: k",
        "    t2 = 4.0d0 * alpha - 2.0d0",
        "    b1 = 0.0d0",
        "    b2 = 0.0d0",
        f"    do k = {n - 1}, 1, -1",
        "        b0 = c(k) + t2 * b1 - b2",
        "        b2 = b1",
        "        b1 = b0",
        "    end do",
        "    s = c(0) + 0.5d0 * t2 * b1 - b2",
        f"    v = {(fortran_literal(offset) + ' + ') if offset else ''}{expr}",
        f"end function {name}"])


def fortran_code(quantity, dim, name=None):
    quantity, dim, rep, coef, kind, off = _series(quantity, dim)
    return fortran_series(_name(quantity, dim, name), coef, kind, off)


def latex_series(symbol, coef, kind="1", offset=0.0):
    """LaTeX: ``symbol(alpha) = offset + f(alpha) sum_k c_k T_k(2 alpha - 1)`` and the table of the c_k."""
    fac = {"1": "", "1-alpha": r"(1-\alpha)", "1-alpha^2": r"(1-\alpha^2)"}[kind]
    lead = (f"{offset:.17g} + " if offset else "")
    rows = "\n".join(f"{k} & ${x:.17g}$ \\\\" for k, x in enumerate(coef))
    return "\n".join([
        r"\begin{equation}",
        f"{symbol}(\\alpha) = {lead}{fac}\\sum_{{k=0}}^{{{len(coef) - 1}}} c_k\\,T_k(2\\alpha - 1)",
        r"\end{equation}",
        r"\begin{tabular}{rr}",
        r"\toprule",
        r"$k$ & $c_k$ \\",
        r"\midrule",
        rows,
        r"\bottomrule",
        r"\end{tabular}"])


def latex_code(quantity, dim):
    quantity, dim, rep, coef, kind, off = _series(quantity, dim)
    return latex_series(LATEX_SYMBOLS[quantity], coef, kind, off)


def series_code(quantity, dim=3, fmt="python", comment=True, name=None):
    """The converged series of ``quantity`` in language ``fmt`` (text ending with a newline).

    Parameters
    ----------
    quantity : {"eta", "kappa", "mu", "zeta", "a2", "a3"}
    dim : {2, 3}
    fmt : {"latex", "sympy", "python", "c", "fortran"}
    comment : bool
        Start with the header comment (data version, certificate, error bound).
    name : str, optional
        Name of the generated function (Python, C, Fortran); default ``<quantity>_star_d<dim>``.
    """
    from granular_transport.validate import check_choice

    fmt = check_choice(fmt, "format", FORMATS)
    if fmt == "sympy":
        import sympy

        from granular_transport.symbolic.converged import sympy_expression

        body = sympy.sstr(sympy_expression(quantity, dim))
    else:
        body = (latex_code(quantity, dim) if fmt == "latex" else
                {"python": python_code, "c": c_code, "fortran": fortran_code}[fmt](quantity, dim, name))
    lines = [f"{COMMENT[fmt]} {h}" for h in header(quantity, dim)] if comment else []
    return "\n".join(lines + [body]) + "\n"
