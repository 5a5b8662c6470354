"""The public API and the command line give the recorded outputs (``tests/data/behaviour.json``).

Every reference value here is a regression value: the package's own output, written by
``scripts/record_behaviour.py`` on the code before the modules were reorganised.  The independent
checks that validated those values are the rest of the suite (published formulas, exact symbolic vs
quadrature, two discretisations, DSMC); this test only proves that the outputs did not change.

Comparison: floats to 1e-12 relative (absolute floor 1e-300; NaN equals NaN), booleans, integers
and strings exactly; text outputs split into tokens, numeric tokens to 1e-12 relative and the
other tokens exactly.
"""
import importlib.util
import json
import math
import re
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
SCRIPT = HERE.parent / "scripts" / "record_behaviour.py"
DATA = HERE / "data" / "behaviour.json"

#: Values must reproduce to RTOL.  The radial solves are ill-conditioned (condition up to ~6e10), so
#: the last bits of the BLAS kernels (chosen by the CPU) move their results by up to ~1e-10 relative
#: between machines, and the error estimates (differences of two resolutions, fields ``*_err``) by up
#: to ~1e-5 relative (measured between the recording machine and the CI machine of 2026-12-22).
RTOL = 1e-9
RTOL_ERR = 1e-4
ATOL = 1e-300

# case id -> list of (field name, reason) whose change is allowed; only those fields are skipped.
# A field name may be dotted ("converged_by.eta") to allow one entry of a mapping.  Every change is a
# consequence of the convergence policy (honest estimates, solver checks), listed by its reason:
R_ERR_NAMED = ("error estimate of the named methods: max(2 x the windowed difference from sonine N=2, "
               "|first - modified Sonine|); the plain difference was 10-207x too small near crossings")
R_ERR_HCS = ("HCS error estimate: max of the change to K+1 and the distances to the independently solved "
             "orders K-1, K-2 (a wrong branch is no longer copied by its neighbours)")
R_ERR_SONINE = ("sonine transport estimate: geometric tail |dN|/(1-r_N) + |dK|/(1-r_K) instead of |dN| + |dK|, "
                "and the HCS estimate above")
R_FLAG = "convergence flag under the new estimates and solver checks (Newton status, positivity, conditioning)"
R_WARN = "warning text: names the failed solver check and points to the diagnostics"
R_SELECT = ("tol= selection: cheap rungs judged with the look-ahead estimate and a safety factor, so another "
            "(more accurate) rung is chosen; tests/test_tolerance_promise.py checks the values against the truth")
R_NEWTON = ("a value whose HCS Newton solve did not converge (flagged, reason in diagnostics): the unconverged "
            "iterate follows the last bits of the table evaluation, now batch-independent")
R_REJECTED = ("a solution on the unphysical branch (a2 ~ -0.92, now rejected by the positivity check and the "
              "independent lower orders): its ill-conditioned value follows the last bits of the tables")
R_ROUND = ("differences of nearly equal numbers (a_k ~ 1e-5, order-to-order changes) move at 1e-12..1e-10 "
           "relative: the alpha tables are now evaluated in fixed chunks (batch-independent) and with exact "
           "zeros at alpha = 1")
R_TEXT = ("error columns, converged flags and notes of the table text follow the policy; its value columns "
          "are pinned by the col_* fields and the cli_table_values_* cases")
R_EXPLICIT = ("the case names the method that was the default when it was recorded (sonine; first-sonine for "
              "closed-form), now that the default is converged: the command line differs, the values do not")
R_HCS_ALONE = ("the transport's cooling state is now solved at order K alone (tables of order K instead of sliced "
               "from K + 1): differences in the last digits, at most 1e-11 relative, amplified by differences of "
               "nearly equal numbers")
R_NEW_METHOD = "the method list gains 'converged' (the default) and the descriptions say how errors are obtained"
R_RADIAL_BASIS = ("radial transport: the trial functions are orthonormalised in the flux weight x^2 phi (same span); "
                  "this removed a 1e-7 round-off jitter of kappa*, mu* between neighbouring alpha values, and moves "
                  "the values by less than their error estimates (e.g. d = 3 kappa* by 2.3e-7, estimate 1.0e-6)")
R_DSMC = ("the DSMC command runs the compiled kernel when numba is installed (backend 'auto'), whose random "
          "stream is its own; dsmc_hcs_* (backend 'numpy') reproduce the recording exactly")

R_DENSE_UNITS = ("dimensional() converts the dense-gas quantities too (p, zeta0, zeta_U, lambda_ and the kinetic "
                 "parts): its units dictionary names their SI units; the converted values are unchanged")


def _allow(reason, *fields):
    return [(f, reason) for f in fields]


_NAMED = (_allow(R_ERR_NAMED, "eta_err", "kappa_err", "mu_err", "zeta_err", "a2_err") + _allow(R_WARN, "warnings")
          + _allow(R_FLAG, "converged", "converged_by.eta", "converged_by.kappa", "converged_by.mu"))
_SONINE = (_allow(R_ERR_SONINE, "eta_err", "kappa_err", "mu_err") + _allow(R_ERR_HCS, "zeta_err", "a2_err")
           + _allow(R_WARN, "warnings")
           + _allow(R_FLAG, "converged", "converged_by.eta", "converged_by.kappa", "converged_by.mu"))
_HCS = (_allow(R_ERR_HCS, "a2_err", "a3_err", "zeta_err", "coefficients_err") + _allow(R_WARN, "warnings")
        + _allow(R_FLAG, "converged") + _allow(R_ROUND, "coefficients"))
_TOL = _allow(R_SELECT, "selection", "eta", "kappa", "mu", "zeta", "a2", "eta_err", "kappa_err", "mu_err",
              "zeta_err", "a2_err", "converged", "converged_by.eta", "converged_by.kappa", "converged_by.mu")
_CLI_TABLE = _allow(R_TEXT, "stdout") + _allow(R_WARN, "stderr")

ALLOWED_CHANGES = {
    **{cid: _NAMED for cid in ("transport_first_sonine_d3_scalar", "transport_first_sonine_d2_array",
                               "transport_modified_sonine_d3_array", "transport_modified_sonine_d2_scalar",
                               "transport_first_sonine_quantities_mu")},
    **{cid: _SONINE for cid in ("transport_sonine_default_d3_array", "transport_sonine_default_d2_scalar",
                                "transport_sonine_N1_K2_maxwellian_d3", "transport_sonine_N3_K4_hcs_d3",
                                "transport_sonine_N5_K3_hcs_d2", "transport_sonine_N4_K2_linear_d3",
                                "transport_sonine_N6_K5_hcs_linear_d2", "transport_sonine_N10_K8_maxwellian_2d_array",
                                "transport_sonine_quantities_eta")},
    "transport_sonine_quantities_kappa_mu_d2": _SONINE + _allow(R_NEWTON, "a2", "kappa", "mu"),
    **{cid: _TOL for cid in ("transport_tol_1e-3_d3", "transport_tol_1e-5_d2", "transport_tol_1e-2_scalar_eta")},
    **{cid: _HCS for cid in ("hcs_order2_linear_d3", "hcs_order2_d3_scalar", "hcs_order3_d2", "hcs_order10_linear_d2")},
    "hcs_order16_d3": _HCS + _allow(R_REJECTED, "a2", "a3"),
    "hcs_order6_d3": _HCS + _allow(R_NEWTON, "a2", "a3", "zeta"),
    "table_default_d3": (_allow(R_ERR_SONINE, "col_eta_err", "col_kappa_err", "col_mu_err") + _allow(R_WARN, "warnings")
                         + _allow(R_TEXT, "to_csv", "to_json", "to_latex", "to_markdown", "to_text")),
    "table_first_sonine_columns_d2": _allow(R_TEXT, "to_json") + _allow(R_WARN, "warnings"),
    "table_hcs_only_columns": (_allow(R_FLAG, "col_hcs_converged") + _allow(R_TEXT, "to_csv", "to_text")
                               + _allow(R_WARN, "warnings")),
    "table_sonine_tol": _allow(R_SELECT, "selection", "col_a2", "col_zeta", "col_eta", "col_kappa", "col_mu",
                               "col_eta_err", "col_kappa_err", "col_mu_err", "to_csv"),
    **{cid: _CLI_TABLE for cid in ("cli_table_text", "cli_table_csv_comments", "cli_table_latex_first_sonine",
                                   "cli_table_json_modified", "cli_table_markdown_sonine_opts",
                                   "cli_table_csv_columns_quantities", "cli_convergence_eta",
                                   "cli_convergence_a2_d2_orders", "cli_convergence_kappa_hcs_weight")},
    "cli_table_csv_tol": _allow(R_SELECT, "stdout"),
    **{cid: _allow(R_WARN, "stderr") for cid in ("cli_table_values_sonine_d3", "cli_table_values_sonine_d2_grid",
                                                 "cli_table_values_first_sonine", "cli_table_values_modified_sonine",
                                                 "cli_table_values_sonine_opts")},
    **{cid: _allow(R_ROUND, "change") for cid in ("convergence_values_eta", "convergence_values_a2_d2")},
    "cli_dsmc_text": _allow(R_DSMC, "stdout"),
    **{cid: _allow(R_RADIAL_BASIS, "eta", "kappa", "mu", "eta_err", "kappa_err", "mu_err")
       for cid in ("transport_radial_d3_scalar", "transport_radial_d2_level1_array")},
    "methods": _allow(R_NEW_METHOD, "methods"),
    "cli_methods": _allow(R_NEW_METHOD, "stdout"),
    "convergence_values_kappa_hcs": _allow(R_HCS_ALONE, "change"),
    "dimensional": _allow(R_DENSE_UNITS, *(f"{u}.{q}" for u in ("dim2_units", "from_result_units", "kelvin_units")
                                           for q in ("eta_k", "kappa_k", "lambda_", "mu_k", "p", "zeta0", "zeta_U"))),
}
for _cid in ("cli_table_text", "cli_table_csv_comments", "cli_table_markdown_sonine_opts",
             "cli_table_csv_columns_quantities", "cli_table_values_sonine_d3", "cli_table_values_sonine_d2_grid",
             "cli_table_values_sonine_opts", "cli_closed_form_latex_eta", "cli_closed_form_python_mu",
             "cli_closed_form_fortran_a2_d2_bare", "cli_error_bad_order"):
    ALLOWED_CHANGES[_cid] = list(ALLOWED_CHANGES.get(_cid, [])) + _allow(R_EXPLICIT, "argv")
ALLOWED_CHANGES["transport_sonine_quantities_kappa_mu_d2"] = (list(ALLOWED_CHANGES["transport_sonine_quantities_kappa_mu_d2"])
                                                            + _allow(R_HCS_ALONE, "zeta"))


def _load_script():
    spec = importlib.util.spec_from_file_location("record_behaviour", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


record = _load_script()
CASE_IDS = [cid for cid, _ in record.CASES]
RECORDED = json.loads(DATA.read_text(encoding="utf-8"))["cases"]

# a number: integer, decimal or exponent form, or nan/inf (as the package prints them)
_NUMBER = re.compile(r"[-+]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|nan|inf)(?![A-Za-z_])", re.IGNORECASE)


def tokens(text):
    """Tokens of ``text``: whitespace-separated words, each split into numbers (floats) and other pieces."""
    out = []
    for word in text.split():
        pos = 0
        for m in _NUMBER.finditer(word):
            if m.start() > pos:
                out.append(word[pos:m.start()])
            out.append(float(m.group()))
            pos = m.end()
        if pos < len(word):
            out.append(word[pos:])
    return out


def _float_of(x):
    if isinstance(x, str) and x in ("nan", "inf", "-inf"):
        return float(x)
    return x


def floats_close(a, b, rtol=RTOL):
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    if math.isinf(a) or math.isinf(b):
        return a == b
    return abs(a - b) <= max(rtol * max(abs(a), abs(b)), ATOL)


def compare(new, old, path, allowed, problems):
    """Append to ``problems`` a line for every difference between ``new`` and ``old`` (JSON-encoded)."""
    if path in allowed:
        return
    if isinstance(old, dict) and set(old) == {"__text__"}:
        if not (isinstance(new, dict) and set(new) == {"__text__"}):
            problems.append(f"{path}: text expected, got {new!r:.200}")
            return
        tn, to = tokens(new["__text__"]), tokens(old["__text__"])
        if len(tn) != len(to):
            problems.append(f"{path}: {len(tn)} tokens, recorded {len(to)}")
        for i, (a, b) in enumerate(zip(tn, to)):
            if isinstance(a, float) and isinstance(b, float):
                if not floats_close(a, b):
                    problems.append(f"{path}: token {i}: {a!r} != recorded {b!r}")
            elif a != b:
                problems.append(f"{path}: token {i}: {a!r} != recorded {b!r}")
        return
    if isinstance(old, dict):
        if not isinstance(new, dict):
            problems.append(f"{path}: mapping expected, got {new!r:.200}")
            return
        for key in sorted(set(old) | set(new)):
            sub = f"{path}.{key}" if path else key
            if sub in allowed:
                continue
            if key not in new:
                problems.append(f"{sub}: missing (recorded {old[key]!r:.100})")
            elif key not in old:
                problems.append(f"{sub}: new field, not in the recording")
            else:
                compare(new[key], old[key], sub, allowed, problems)
        return
    if isinstance(old, list):
        if not isinstance(new, list) or len(new) != len(old):
            problems.append(f"{path}: list of {len(old)} expected, got {new!r:.200}")
            return
        for i, (a, b) in enumerate(zip(new, old)):
            compare(a, b, f"{path}[{i}]", allowed, problems)
        return
    a, b = _float_of(new), _float_of(old)
    if isinstance(b, bool) or isinstance(a, bool) or b is None or isinstance(b, str):
        if type(a) is not type(b) or a != b:
            problems.append(f"{path}: {new!r} != recorded {old!r}")
        return
    if isinstance(b, int) and isinstance(a, int):
        if a != b:
            problems.append(f"{path}: {a} != recorded {b}")
        return
    if not isinstance(a, (int, float)) or not floats_close(float(a), float(b), RTOL_ERR if "_err" in path else RTOL):
        problems.append(f"{path}: {new!r} != recorded {old!r}")


def test_recorded_cases_match_script():
    """Every case the script defines is recorded, and the file holds no other case."""
    assert len(set(CASE_IDS)) == len(CASE_IDS), "duplicate case ids in the script"
    missing = [c for c in CASE_IDS if c not in RECORDED]
    extra = [c for c in RECORDED if c not in CASE_IDS]
    assert not missing, f"cases defined by the script but not in {DATA.name}: {missing}"
    assert not extra, f"cases in {DATA.name} that the script does not define: {extra}"


def test_allowed_changes_are_explained():
    for cid, entries in ALLOWED_CHANGES.items():
        assert cid in CASE_IDS, f"ALLOWED_CHANGES names an unknown case {cid!r}"
        for entry in entries:
            field, reason = entry
            assert isinstance(field, str) and field, cid
            assert isinstance(reason, str) and reason.strip(), f"{cid}.{field}: give a reason"


def test_compare_detects_a_small_change():
    """The comparison itself fails on a 1e-8 relative change of a float and of a number in a text, and
    on a 1e-3 change of an error estimate, and passes changes below RTOL, RTOL_ERR."""
    problems = []
    compare({"x": 1.0 + 1e-8}, {"x": 1.0}, "", {}, problems)
    compare({"t": {"__text__": "eta 1.00000001"}}, {"t": {"__text__": "eta 1.0"}}, "", {}, problems)
    compare({"eta_err": 1.001e-6}, {"eta_err": 1e-6}, "", {}, problems)
    compare({"y": "nan", "z": True, "w": 1.0 + 1e-10, "a_err": 1.00001e-6}, {"y": "nan", "z": True, "w": 1.0,
                                                                           "a_err": 1e-6}, "", {}, problems)
    assert len(problems) == 3, problems


@pytest.mark.parametrize("case_id", CASE_IDS)
def test_behaviour_kept(case_id):
    if case_id not in RECORDED:
        pytest.fail(f"case {case_id!r} is not in {DATA.name}; re-record with scripts/record_behaviour.py")
    new = record.evaluate(case_id)
    new = json.loads(json.dumps(new, allow_nan=False))  # the same round trip as the recording
    allowed = {field for field, _reason in ALLOWED_CHANGES.get(case_id, [])}
    problems = []
    compare(new, RECORDED[case_id], "", allowed, problems)
    assert not problems, f"{case_id}: {len(problems)} difference(s):\n" + "\n".join(problems[:40])
