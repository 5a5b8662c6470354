"""Closed-form expressions as source code: LaTeX, sympy, Python, C and Fortran.

The expressions are the exact ones of the symbolic engine
(:func:`granular_transport.symbolic.closed_forms.closed_form`), functions of the restitution
coefficient alpha in the reduced units of ``docs/theory.md``, and the dense-gas (Enskog) ones of
:func:`granular_transport.symbolic.dense_forms.dense_closed_form`, functions of alpha, phi, chi and
dlnchi_dphi in the units of ``docs/theory.md`` (Enskog) §1.  C and Fortran use sympy's code printers (C99;
Fortran 95 free form), which write exact rational constants as floating-point divisions
(``7.0/16.0``); pi is written as its double value (``3.141592653589793``, ``3.141592653589793d0``),
so the C needs no ``M_PI`` and the Fortran no declaration.  sympy is imported on call only.
"""
import math

#: Quantities that have a closed form (``a3`` only for ``converged``).
QUANTITIES = ("eta", "kappa", "mu", "zeta", "a2", "nu_eta", "nu_kappa", "a3")

#: Methods that have closed forms (``converged``: the certified series, :mod:`granular_transport.io.series_code`).
METHODS = ("converged", "first-sonine", "modified-sonine")

#: Output languages.
FORMATS = ("latex", "sympy", "python", "c", "fortran")

#: Line-comment mark of each output language.
COMMENT_MARKS = {"latex": "%", "sympy": "#", "python": "#", "c": "//", "fortran": "!"}


def code_printer(fmt):
    """sympy's C99 (``fmt="c"``) or Fortran 95 free-form (``"fortran"``) printer, pi as a literal.

    C: no math macros (``sqrt(2)``, not ``M_SQRT2``, which strict C99 lacks); pi is
    ``3.141592653589793`` in C and ``3.141592653589793d0`` in Fortran instead of ``M_PI`` or a
    ``parameter`` line.  Print with ``code_printer(fmt).doprint(expr, assign_to)``.
    """
    from sympy.printing.c import C99CodePrinter
    from sympy.printing.fortran import FCodePrinter

    if fmt == "c":
        class Printer(C99CodePrinter):
            def _print_Pi(self, expr):
                return repr(math.pi)

        return Printer({"math_macros": {}})

    class Printer(FCodePrinter):
        def _print_Pi(self, expr):
            return repr(math.pi) + "d0"

    return Printer({"standard": 95, "source_format": "free"})


def expression_text(expr, fmt, assign=None):
    """The sympy expression ``expr`` written in language ``fmt``.

    Parameters
    ----------
    expr : sympy.Expr
        The expression (in the symbol ``alpha``; dense: also ``phi``, ``chi``, ``dlnchi_dphi``).
    fmt : {"latex", "sympy", "python", "c", "fortran"}
        Output language.
    assign : str, optional
        Write ``assign = expression`` (a complete statement in C and Fortran).

    Returns
    -------
    str
        Without a trailing newline.

    Raises
    ------
    ValueError
        If ``fmt`` is not one of :data:`FORMATS`.
    """
    import sympy

    if fmt == "latex":
        body = sympy.latex(expr)
    elif fmt == "sympy":
        body = sympy.sstr(expr)
    elif fmt == "python":
        body = sympy.pycode(expr, fully_qualified_modules=True)
    elif fmt in ("c", "fortran"):
        return code_printer(fmt).doprint(expr, assign)
    else:
        raise ValueError(f"format must be one of {', '.join(FORMATS)}; got {fmt!r}")
    return f"{assign} = {body}" if assign else body


def closed_form_text(quantity, method="first-sonine", dim=3, fmt="latex", assign=None, comment=True, dense=False):
    """The text that ``granular-transport closed-form`` prints (sympy imported here only).

    Parameters
    ----------
    quantity : str
        One of ``eta, kappa, mu, zeta, a2, nu_eta, nu_kappa`` (``a3`` for ``converged``); with
        ``dense``: one of ``p, zeta0, zeta_U, eta_k, eta, lambda, kappa_k, kappa, mu_k, mu``.
    method : {"converged", "first-sonine", "modified-sonine"}
        Approximation (``converged``: a function of alpha evaluating the certified series; ``assign``
        names the function).  Dense: ``first-sonine`` (an exact expression in alpha, phi, chi,
        dlnchi_dphi) or ``converged`` (functions of those four variables evaluating the certified
        series of the dense response, :mod:`granular_transport.io.dense_code`).
    dim : {2, 3}
        Dimension.
    fmt : {"latex", "sympy", "python", "c", "fortran"}
        Output language.
    assign : str, optional
        Print ``assign = expression`` (a complete statement in C and Fortran).
    comment : bool
        Start with a comment line holding the metadata.
    dense : bool
        The moderately dense gas (Enskog; docs/theory.md (Enskog)) instead of the dilute one.

    Returns
    -------
    str
        Ends with a newline.
    """
    import sympy

    from granular_transport.validate import check_bool
    from granular_transport.version import __version__

    if fmt not in COMMENT_MARKS:
        raise ValueError(f"format must be one of {', '.join(FORMATS)}; got {fmt!r}")
    if check_bool(dense, "dense"):
        from granular_transport.symbolic.dense_forms import DESCRIPTIONS, dense_closed_form

        if method == "converged":
            from granular_transport.io.dense_code import dense_code

            return dense_code(quantity, dim, fmt, comment=comment, name=assign)
        expr = dense_closed_form(quantity, method=method, dim=dim)
        what = (f"{DESCRIPTIONS[quantity]} in alpha, phi, chi and dlnchi_dphi = d ln chi/d phi; dense gas (Enskog), "
                "reduced units of docs/theory.md, Enskog section 1")
    else:
        from granular_transport.symbolic.closed_forms import closed_form

        if method == "converged":
            from granular_transport.io.series_code import series_code

            return series_code(quantity, dim, fmt, comment=comment, name=assign)
        expr = closed_form(quantity, method=method, dim=dim)
        what = f"{quantity}{'' if quantity in ('a2',) else '*'}(alpha), reduced units"
    body = expression_text(expr, fmt, assign=assign)
    lines = []
    if comment:
        lines.append(f"{COMMENT_MARKS[fmt]} {what}, method {method}, dim {dim}; "
                     f"generated by granular_transport {__version__} (sympy {sympy.__version__})")
    lines.append(body)
    return "\n".join(lines) + "\n"
