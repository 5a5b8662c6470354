"""Record the outputs of representative public API calls and CLI commands of granular_transport.

The recording (``tests/data/behaviour.json``) pins the behaviour of the package so that a
reorganisation of its modules can be shown to leave every output unchanged
(``tests/test_behaviour_kept.py`` recomputes every case and compares to 1e-12 relative).

Only the public interface is used: ``import granular_transport as gt`` with ``gt.transport``,
``gt.hcs``, ``gt.table``, ``gt.closed_form``, ``gt.methods``, ``gt.dimensional``, ``gt.dsmc.hcs``,
and the command line through its ``granular-transport`` console entry point (or, where that entry
point is not installed, ``python -m granular_transport`` in a subprocess).

Usage::

    python scripts/record_behaviour.py --write tests/data/behaviour.json
    python scripts/record_behaviour.py --write tests/data/behaviour.json --only ID1,ID2   # add cases

Cases added after the first recording were recorded the same way, on the code before the
reorganisation (commit 8884af8, ``--only``), so that they too pin the old behaviour.

Every value in the recording is a regression value: the package's own output at the commit that
wrote it.  The independent checks of those values live in the rest of the test suite.

JSON encoding: floats are written by ``repr`` (exact round trip); NaN and infinities as the strings
"nan", "inf", "-inf"; numpy arrays as nested lists; a text output (CLI stdout/stderr, table
exports, closed forms) as ``{"__text__": "..."}`` so that the comparison parses it into tokens.
"""
import argparse
import io
import json
import math
import subprocess
import sys
import time
import warnings

import numpy as np

SCHEMA = 1


class Text(str):
    """A text output: compared token by token (numbers to a relative tolerance)."""


# ------------------------------------------------------------------------------------------
# encoding
# ------------------------------------------------------------------------------------------
def encode(value):
    """JSON-ready form of ``value`` (floats exact, NaN/inf as strings, arrays as lists)."""
    if isinstance(value, Text):
        return {"__text__": str(value)}
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        x = float(value)
        if math.isnan(x):
            return "nan"
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        return x
    if isinstance(value, np.ndarray):
        return encode(value.tolist())
    if isinstance(value, dict):
        return {str(k): encode(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [encode(v) for v in value]
    if value is None or isinstance(value, str):
        return value
    raise TypeError(f"cannot encode {type(value).__name__}: {value!r}")


# ------------------------------------------------------------------------------------------
# helpers that read the public results
# ------------------------------------------------------------------------------------------
TRANSPORT_FIELDS = ("alpha", "eta", "kappa", "mu", "zeta", "a2", "eta_err", "kappa_err", "mu_err", "zeta_err",
                    "a2_err", "converged", "converged_by", "method", "dim", "order", "hcs_order", "weight")
HCS_FIELDS = ("alpha", "a2", "a3", "coefficients", "zeta", "a2_err", "a3_err", "zeta_err", "coefficients_err",
              "converged", "dim", "order", "nonlinear", "method")


def _caught(fn):
    """Run ``fn()`` recording the warnings it emits: (value, [category: message, ...])."""
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        value = fn()
    return value, [f"{w.category.__name__}: {w.message}" for w in got]


def _result_fields(result, names):
    out = {name: getattr(result, name) for name in names}
    meta = getattr(result, "metadata", {}) or {}
    if "selection" in meta:
        out["selection"] = meta["selection"]
    return out


def _transport(alpha, **kwargs):
    def run():
        import granular_transport as gt

        res, warned = _caught(lambda: gt.transport(alpha, **kwargs))
        out = _result_fields(res, TRANSPORT_FIELDS)
        out["warnings"] = warned
        return out
    return run


def _hcs(alpha, **kwargs):
    def run():
        import granular_transport as gt

        res, warned = _caught(lambda: gt.hcs(alpha, **kwargs))
        out = _result_fields(res, HCS_FIELDS)
        out["warnings"] = warned
        return out
    return run


def _table(alpha, exports=("csv",), **kwargs):
    def run():
        import granular_transport as gt

        t, warned = _caught(lambda: gt.table(alpha, **kwargs))
        out = {"columns": list(t.columns), "shape": list(t.shape), "len": len(t)}
        if "selection" in t.metadata:
            out["selection"] = t.metadata["selection"]
        for c in t.columns:
            out["col_" + c] = np.asarray(t.column(c))
        for fmt in exports:
            out["to_" + fmt] = Text(getattr(t, "to_" + fmt)())
        out["warnings"] = warned
        return out
    return run


def _convergence_values(alpha, quantity, **kwargs):
    """The value columns of the convergence table (alpha, order, value, change between orders)."""
    def run():
        import importlib

        try:  # the layout before the reorganisation
            mod = importlib.import_module("granular_transport.table")
        except ImportError:
            mod = importlib.import_module("granular_transport.io.table")
        t, warned = _caught(lambda: mod.convergence(alpha, quantity, **kwargs))
        return {c: np.asarray(t.column(c)) for c in t.columns if not c.endswith("_err")}
    return run


def _closed_form(quantity, method, dim):
    def run():
        import granular_transport as gt

        expr = gt.closed_form(quantity, method=method, dim=dim)
        values = {}
        for a in ("0", "1/2", "9/10", "1"):
            import sympy

            v = expr.subs("alpha", sympy.Rational(a))
            values[a] = float(v) if v.is_finite else str(v)
        return {"expr": Text(str(expr)), "values": values}
    return run


def _methods():
    import granular_transport as gt

    return {"methods": gt.methods()}


def _dsmc(alpha, **kwargs):
    def run():
        import granular_transport as gt

        import inspect

        extra = {}
        if "backend" in inspect.signature(gt.dsmc.hcs).parameters:
            extra["backend"] = "numpy"  # the numpy kernel is the one recorded (numba has its own stream)
        res = gt.dsmc.hcs(alpha, **kwargs, **extra)
        out = {k: getattr(res, k) for k in ("alpha", "dim", "a2", "a2_err", "a3", "a3_err", "zeta", "zeta_err",
                                            "zeta_collisional", "zeta_collisional_err", "particles", "collisions",
                                            "replicas", "speed_edges", "speed_phi", "speed_phi_err", "replica_a2",
                                            "replica_a3", "replica_zeta")}
        for k in ("seed", "step", "burn_in", "total_collisions", "finite_n_bias_a2"):
            out["meta_" + k] = res.metadata.get(k)
        return out
    return run


def _dimensional():
    import granular_transport as gt

    r = gt.transport([0.5, 0.9], method="first-sonine", warn=False)
    d1 = gt.dimensional(r, sigma=1e-3, m=2e-6, n=1e8, T=1e-9)
    d2 = gt.dimensional(eta=1.0, kappa=1.0, mu=0.1, zeta=0.2, sigma=3.6e-10, m=6.63e-26, n=2.7e25, T=273.15,
                        temperature_in_kelvin=True)
    d3 = gt.dimensional(eta=[1.1, 1.2], zeta=0.3, sigma=1e-3, m=1e-6, n=1e6, T=1e-8, dim=2)
    out = {}
    for name, d in (("from_result", d1), ("kelvin", d2), ("dim2", d3)):
        out[name] = d.as_dict()
        out[name + "_units"] = d.units
        out[name + "_repr"] = Text(repr(d))
    return out


# ------------------------------------------------------------------------------------------
# command line
# ------------------------------------------------------------------------------------------
def cli_main():
    """The console entry point ``granular-transport`` (a callable main(argv, stdout, stderr)) or None."""
    import os
    from importlib.metadata import entry_points

    if os.environ.get("GT_RECORD_SUBPROCESS"):  # e.g. recording an older checkout through PYTHONPATH
        return None
    try:
        eps = entry_points(group="console_scripts", name="granular-transport")
    except TypeError:  # Python < 3.10
        eps = [e for e in entry_points().get("console_scripts", []) if e.name == "granular-transport"]
    eps = list(eps)
    try:
        return eps[0].load() if eps else None
    except ImportError:  # installed entry point of another version of the package: use a subprocess
        return None


# lines of the CLI output that change from run to run (timing), removed before recording
VOLATILE = ("wall_time", "collisions_per_second")


def _strip_volatile(text):
    return "\n".join(line for line in text.split("\n") if not any(v in line for v in VOLATILE))


def run_cli(argv):
    """(exit code, stdout, stderr) of the command line with ``argv``."""
    main = cli_main()
    if main is not None:
        out, err = io.StringIO(), io.StringIO()
        code = main(list(argv), stdout=out, stderr=err)
        return code, out.getvalue(), err.getvalue()
    proc = subprocess.run([sys.executable, "-m", "granular_transport", *argv], capture_output=True, text=True)
    return proc.returncode, proc.stdout, proc.stderr


def _cli(*argv, volatile=False):
    def run():
        code, out, err = run_cli(argv)
        if volatile:
            out, err = _strip_volatile(out), _strip_volatile(err)
        return {"argv": list(argv), "exit_code": code, "stdout": Text(out), "stderr": Text(err)}
    return run


# ------------------------------------------------------------------------------------------
# the cases: (stable id, callable returning a dict of fields)
# ------------------------------------------------------------------------------------------
A3 = [0.3, 0.6, 0.9]
A_GRID = [0.0, 0.25, 0.5, 0.75, 1.0]

VALUES = "alpha,a2,zeta,eta,kappa,mu"

#: The cases.  Those that relied on the default method when they were recorded (then "sonine"; the
#: closed-form command's then "first-sonine") name it explicitly, which gives the recorded values.
CASES = [
    # transport: named methods
    ("transport_first_sonine_d3_scalar", _transport(0.8, dim=3, method="first-sonine")),
    ("transport_first_sonine_d2_array", _transport(A_GRID, dim=2, method="first-sonine")),
    ("transport_modified_sonine_d3_array", _transport(A_GRID, dim=3, method="modified-sonine")),
    ("transport_modified_sonine_d2_scalar", _transport(0.5, dim=2, method="modified-sonine")),
    # transport: sonine, both weights, several orders
    ("transport_sonine_default_d3_array", _transport(A3, dim=3, method="sonine")),
    ("transport_sonine_default_d2_scalar", _transport(0.7, dim=2, method="sonine")),
    ("transport_sonine_N1_K2_maxwellian_d3", _transport(A3, dim=3, method="sonine", order=1, hcs_order=2)),
    ("transport_sonine_N3_K4_hcs_d3", _transport(A3, dim=3, method="sonine", order=3, hcs_order=4, weight="hcs")),
    ("transport_sonine_N5_K3_hcs_d2", _transport(A3, dim=2, method="sonine", order=5, hcs_order=3, weight="hcs")),
    ("transport_sonine_N4_K2_linear_d3", _transport(A3, dim=3, method="sonine", order=4, hcs_order=2,
                                                    hcs_nonlinear=False)),
    ("transport_sonine_N6_K5_hcs_linear_d2", _transport(A3, dim=2, method="sonine", order=6, hcs_order=5,
                                                        weight="hcs", hcs_nonlinear=False)),
    ("transport_sonine_N10_K8_maxwellian_2d_array", _transport([[0.7, 0.8], [0.9, 1.0]], dim=3, order=10,
                                                               hcs_order=8, method="sonine")),
    # quantities subsets
    ("transport_sonine_quantities_eta", _transport(A3, dim=3, quantities=["eta"], method="sonine")),
    ("transport_sonine_quantities_kappa_mu_d2", _transport(A3, dim=2, quantities="kappa,mu", method="sonine")),
    ("transport_first_sonine_quantities_mu", _transport(0.6, method="first-sonine", quantities=["mu"])),
    # radial (slow: few alpha values)
    ("transport_radial_d3_scalar", _transport(0.5, dim=3, method="radial")),
    ("transport_radial_d2_level1_array", _transport([0.2, 0.8], dim=2, method="radial", level=1)),
    # tol-driven selection
    ("transport_tol_1e-3_d3", _transport([0.2, 0.6, 0.95], dim=3, tol=1e-3)),
    ("transport_tol_1e-5_d2", _transport([0.5, 0.9], dim=2, tol=1e-5)),
    ("transport_tol_1e-2_scalar_eta", _transport(0.4, dim=3, tol=1e-2, quantities=["eta"])),
    # hcs
    ("hcs_order2_linear_d3", _hcs(A_GRID, dim=3, order=2, nonlinear=False, method="sonine")),
    ("hcs_order2_d3_scalar", _hcs(0.9, dim=3, order=2, method="sonine")),
    ("hcs_order3_d2", _hcs(A_GRID, dim=2, order=3, method="sonine")),
    ("hcs_order6_d3", _hcs(A_GRID, dim=3, order=6, method="sonine")),
    ("hcs_order10_linear_d2", _hcs(A3, dim=2, order=10, nonlinear=False, method="sonine")),
    ("hcs_order16_d3", _hcs(A3, dim=3, order=16, method="sonine")),
    ("hcs_radial_d3_scalar", _hcs(0.5, dim=3, method="radial")),
    # table (API)
    ("table_default_d3", _table([0.5, 0.9], method="sonine", exports=("text", "csv", "latex", "json", "markdown"))),
    ("table_first_sonine_columns_d2", _table(A_GRID, dim=2, method="first-sonine", columns="alpha,a2,zeta,eta,mu",
                                             exports=("csv", "json"))),
    ("table_hcs_only_columns", _table(A3, columns=["alpha", "a2", "a3", "zeta", "hcs_converged"], hcs_order=4,
                                      method="sonine", exports=("csv", "text"))),
    ("table_sonine_tol", _table([0.3, 0.8], tol=1e-3, exports=("csv",))),
    # closed forms (API)
    ("closed_form_eta_first_sonine_d3", _closed_form("eta", "first-sonine", 3)),
    ("closed_form_kappa_modified_sonine_d2", _closed_form("kappa", "modified-sonine", 2)),
    ("closed_form_a2_first_sonine_d2", _closed_form("a2", "first-sonine", 2)),
    # methods, dimensional, dsmc (API)
    ("methods", _methods),
    ("dimensional", _dimensional),
    ("dsmc_hcs_d3_seeded", _dsmc(0.8, dim=3, particles=500, collisions=5.0, seed=12345, replicas=2)),
    ("dsmc_hcs_d2_seeded", _dsmc(0.6, dim=2, particles=400, collisions=4.0, seed=7, replicas=3, burn_in=2.0)),
    # command line: table in every format
    ("cli_table_text", _cli("table", "--alpha", "0.5,0.9", "--method", "sonine")),
    ("cli_table_csv_comments", _cli("table", "--alpha", "0:1:0.25", "--dim", "2", "--format", "csv",
                                    "--comments", "--method", "sonine")),
    ("cli_table_latex_first_sonine", _cli("table", "--alpha", "0.3,0.7", "--method", "first-sonine",
                                          "--format", "latex")),
    ("cli_table_json_modified", _cli("table", "--alpha", "0.4,0.8", "--method", "modified-sonine",
                                     "--format", "json")),
    ("cli_table_markdown_sonine_opts", _cli("table", "--alpha", "0.6,0.9", "--order", "4", "--hcs-order", "3",
                                            "--method", "sonine",
                                            "--weight", "hcs", "--hcs-linear", "--format", "markdown",
                                            "--digits", "8")),
    ("cli_table_csv_columns_quantities", _cli("table", "--alpha", "0.5", "--quantities", "eta", "--method", "sonine",
                                              "--columns", "alpha,eta,eta_err,converged", "--format", "csv")),
    ("cli_table_csv_tol", _cli("table", "--alpha", "0.3,0.9", "--tol", "1e-3", "--format", "csv")),
    # the value columns of the tables above (their error columns and flags follow the convergence policy)
    ("cli_table_values_sonine_d3", _cli("table", "--alpha", "0.5,0.9", "--columns", VALUES, "--format", "csv",
                                        "--method", "sonine")),
    ("cli_table_values_sonine_d2_grid", _cli("table", "--alpha", "0.5:1:0.25", "--dim", "2", "--columns", VALUES,
                                             "--format", "csv", "--method", "sonine")),
    ("cli_table_values_first_sonine", _cli("table", "--alpha", "0.3,0.7", "--method", "first-sonine",
                                           "--columns", VALUES, "--format", "csv")),
    ("cli_table_values_modified_sonine", _cli("table", "--alpha", "0.4,0.8", "--method", "modified-sonine",
                                              "--columns", VALUES, "--format", "csv")),
    ("cli_table_values_sonine_opts", _cli("table", "--alpha", "0.6,0.9", "--order", "4", "--hcs-order", "3", "--method", "sonine",
                                          "--weight", "hcs", "--hcs-linear", "--columns", VALUES, "--format", "csv",
                                          "--digits", "8")),
    ("convergence_values_eta", _convergence_values([0.5, 0.9], "eta")),
    ("convergence_values_a2_d2", _convergence_values([0.7], "a2", dim=2, orders=[2, 3, 4, 5, 6])),
    ("convergence_values_kappa_hcs", _convergence_values([0.8], "kappa", orders=[1, 2, 3, 4], weight="hcs",
                                                         hcs_order=3)),
    # command line: closed-form in every format
    ("cli_closed_form_latex_eta", _cli("closed-form", "eta", "--format", "latex", "--method", "first-sonine")),
    ("cli_closed_form_sympy_kappa_modified_d2", _cli("closed-form", "kappa", "--method", "modified-sonine",
                                                     "--dim", "2", "--format", "sympy")),
    ("cli_closed_form_python_mu", _cli("closed-form", "mu", "--format", "python", "--assign", "mu_star",
                                       "--method", "first-sonine")),
    ("cli_closed_form_c_zeta_modified", _cli("closed-form", "zeta", "--method", "modified-sonine",
                                             "--format", "c")),
    ("cli_closed_form_fortran_a2_d2_bare", _cli("closed-form", "a2", "--dim", "2", "--format", "fortran",
                                                "--bare", "--method", "first-sonine")),
    # command line: convergence, methods, dsmc, errors
    ("cli_convergence_eta", _cli("convergence", "eta", "--alpha", "0.5,0.9")),
    ("cli_convergence_a2_d2_orders", _cli("convergence", "a2", "--alpha", "0.7", "--dim", "2", "--orders", "2:6",
                                          "--format", "csv")),
    ("cli_convergence_kappa_hcs_weight", _cli("convergence", "kappa", "--alpha", "0.8", "--orders", "1,2,3,4",
                                              "--weight", "hcs", "--hcs-order", "3", "--format", "json")),
    ("cli_methods", _cli("methods")),
    ("cli_dsmc_text", _cli("dsmc", "--alpha", "0.8", "--particles", "500", "--collisions", "5", "--seed", "1",
                           "--replicas", "2", volatile=True)),
    ("cli_error_bad_alpha", _cli("table", "--alpha", "1.5")),
    ("cli_error_bad_order", _cli("table", "--alpha", "0.5", "--order", "40", "--method", "sonine")),
]


def evaluate(case_id):
    """Fields of case ``case_id``, JSON-encoded."""
    fn = dict(CASES)[case_id]
    return encode(fn())


def record(verbose=True):
    """{"schema", "package_version", "cases": {id: fields}} for every case (times on stderr if verbose)."""
    import granular_transport as gt

    ids = [cid for cid, _ in CASES]
    if len(set(ids)) != len(ids):
        raise ValueError("case ids must be unique")
    cases = {}
    t_all = time.perf_counter()
    for cid, fn in CASES:
        t0 = time.perf_counter()
        cases[cid] = encode(fn())
        if verbose:
            print(f"{time.perf_counter() - t0:7.2f} s  {cid}", file=sys.stderr)
    if verbose:
        print(f"{time.perf_counter() - t_all:7.2f} s  total, {len(cases)} cases", file=sys.stderr)
    return {"schema": SCHEMA, "package_version": gt.__version__, "cases": cases}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--write", metavar="FILE", required=True, help="JSON file to write")
    parser.add_argument("--only", metavar="IDS", help="comma list of case ids: record these and merge them "
                        "into the existing FILE (the others are kept as they are)")
    args = parser.parse_args(argv)
    if args.only:
        wanted = args.only.split(",")
        with open(args.write, encoding="utf-8") as fh:
            data = json.load(fh)
        for cid in wanted:
            data["cases"][cid] = evaluate(cid)
        order = [cid for cid, _ in CASES]
        data["cases"] = {cid: data["cases"][cid] for cid in order if cid in data["cases"]}
    else:
        data = record()
    with open(args.write, "w", encoding="utf-8") as fh:
        json.dump(data, fh, indent=1, sort_keys=False, allow_nan=False)
        fh.write("\n")
    print(f"wrote {len(data['cases'])} cases to {args.write}", file=sys.stderr)


if __name__ == "__main__":
    main()
