"""Generate granular_transport/data/named_methods.json from the exact engine.  Do not edit the JSON.

For the first-Sonine and modified-Sonine methods (d = 2, 3) it stores, for eta*, kappa*, mu*,
zeta*, a2, the numerator and denominator of the exact rational function of alpha as Chebyshev
coefficients in t = 2 alpha - 1, exact ("p/q" strings).

Run:  python scripts/make_named_method_data.py            (under a minute: exact sympy engine)
      python scripts/make_named_method_data.py --check    (regenerate and compare, no write)
"""
import argparse
import json
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

import sympy  # noqa: E402

from granular_transport.symbolic.closed_forms import closed_form  # noqa: E402

OUT = os.path.join(ROOT, "granular_transport", "data", "named_methods.json")
QUANTITIES = ("eta", "kappa", "mu", "zeta", "a2")
ALPHA = sympy.Symbol("alpha")
T = sympy.Symbol("t")


def chebyshev_coefficients(poly_expr):
    """Exact Chebyshev coefficients (in t = 2 alpha - 1) of a polynomial in alpha, as 'p/q' strings."""
    p = sympy.Poly(sympy.expand(poly_expr.subs(ALPHA, (1 + T) / 2)), T)
    deg = p.degree()
    coeffs = [sympy.Integer(0)] * (deg + 1)
    rem = p
    for n in range(deg, -1, -1):
        cheb = sympy.Poly(sympy.chebyshevt(n, T), T)
        c = rem.coeff_monomial(T**n) / cheb.coeff_monomial(T**n)
        coeffs[n] = c
        rem = rem - cheb * c
    assert rem.is_zero
    return [str(sympy.Rational(c)) for c in coeffs]


def rational_entry(expr):
    num, den = sympy.fraction(sympy.cancel(sympy.together(expr)))
    return {"numerator": chebyshev_coefficients(num), "denominator": chebyshev_coefficients(den)}


def generate(methods=("first-sonine", "modified-sonine"), dims=(2, 3)):
    data = {"generated_by": "scripts/make_named_method_data.py", "variable": "t = 2 alpha - 1 (Chebyshev T_n)",
            "methods": {}}
    for method in methods:
        for dim in dims:
            entry = {q: rational_entry(closed_form(q, method, dim)) for q in QUANTITIES}
            data["methods"].setdefault(method, {})[str(dim)] = entry
    return data


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--check", action="store_true", help="regenerate and compare with the shipped file")
    ap.add_argument("--methods", default="first-sonine,modified-sonine",
                    help="comma list of methods to regenerate (with --check: compare only these)")
    args = ap.parse_args(argv)
    methods = tuple(m for m in args.methods.split(",") if m)
    data = generate(methods)
    if args.check:
        with open(OUT) as fh:
            shipped = json.load(fh)
        fresh = {m: data["methods"][m] for m in methods}
        if {m: shipped["methods"].get(m) for m in methods} != fresh or \
                {k: v for k, v in shipped.items() if k != "methods"} != {k: v for k, v in data.items() if k != "methods"}:
            sys.exit("named_methods.json differs from a fresh generation")
        print("named_methods.json is up to date for", ", ".join(methods))
        return
    if set(methods) != {"first-sonine", "modified-sonine"}:
        sys.exit("write mode regenerates every method; use --check for a subset")
    os.makedirs(os.path.dirname(OUT), exist_ok=True)
    with open(OUT, "w") as fh:
        json.dump(data, fh, indent=1, sort_keys=True)
        fh.write("\n")
    print("wrote", OUT)


if __name__ == "__main__":
    main()
