"""Tests of granular_transport.io.table: column selection, broadcasting, metadata and exports.

The formatting and export tests use small fake solver results (the numbers are arbitrary
functions of alpha); the integration tests at the end call the real hcs() and transport().
"""
import csv
import io
import json
import math
import os
import shutil
import subprocess
import sys
import types
import warnings

import numpy as np
import pytest

import importlib

import granular_transport
from granular_transport.io.table import Table, table

# the module (``from granular_transport import table`` is the function of the same name)
table_mod = importlib.import_module("granular_transport.io.table")
formats_mod = importlib.import_module("granular_transport.io.formats")

PKG_DIR = os.path.dirname(granular_transport.__file__)
HAVE_HCS = os.path.exists(os.path.join(PKG_DIR, "cooling_state", "sonine.py"))
HAVE_TRANSPORT = os.path.exists(os.path.join(PKG_DIR, "ce", "sonine.py"))
needs_hcs = pytest.mark.skipif(not HAVE_HCS, reason="granular_transport/cooling_state/sonine.py not written yet")
needs_transport = pytest.mark.skipif(not HAVE_TRANSPORT, reason="granular_transport/ce/sonine.py not written yet")


# --------------------------------------------------------------------------------------------
# fake solvers: values are simple closed functions of alpha so that the tests can recompute them
# --------------------------------------------------------------------------------------------
def _shape_like(alpha, value):
    arr = np.asarray(value, dtype=float)
    return arr.item() if np.ndim(alpha) == 0 else arr


class FakeSolvers:
    def __init__(self):
        self.calls = []

    def hcs(self, alpha, dim=3, order=2, nonlinear=True, method="sonine"):
        self.calls.append(("hcs", np.array(alpha, copy=True), dict(dim=dim, order=order, nonlinear=nonlinear)))
        a = np.asarray(alpha, dtype=float)
        coeffs = np.stack([(k + 1) * 0.01 * (1 - a) for k in range(order - 1)], axis=-1)
        return types.SimpleNamespace(
            alpha=_shape_like(alpha, a), a2=_shape_like(alpha, coeffs[..., 0]),
            coefficients=coeffs, coefficients_err=coeffs * 1e-3,
            zeta=_shape_like(alpha, (1 - a ** 2) * 5 / 12), a2_err=_shape_like(alpha, 1e-4 * (1 - a)),
            zeta_err=_shape_like(alpha, 1e-5 * (1 - a)), converged=_shape_like(alpha, a > 0.5) if np.ndim(a) else bool(a > 0.5),
            metadata={"method": "sonine", "order": order, "nonlinear": nonlinear, "dim": dim,
                      "units": "fake", "version": granular_transport.__version__},
        )

    def transport(self, alpha, dim=3, method="sonine", **kw):
        self.calls.append(("transport", np.array(alpha, copy=True), dict(dim=dim, method=method, **kw)))
        a = np.asarray(alpha, dtype=float)
        err = 0.0 if method != "sonine" else 1e-3
        conv = a > 0.2
        return types.SimpleNamespace(
            alpha=_shape_like(alpha, a), eta=_shape_like(alpha, 1 + a / 3), kappa=_shape_like(alpha, 1 + a / 7),
            mu=_shape_like(alpha, (1 - a) / 11), zeta=_shape_like(alpha, (1 - a ** 2) * 5 / 12),
            a2=_shape_like(alpha, 0.02 * (1 - a)), eta_err=_shape_like(alpha, err * a),
            kappa_err=_shape_like(alpha, err * a), mu_err=_shape_like(alpha, np.nan + 0 * a),
            zeta_err=_shape_like(alpha, 0 * a), converged=conv.item() if conv.ndim == 0 else conv,
            metadata={"method": method, "order": kw.get("order", 4), "hcs_order": kw.get("hcs_order", 3),
                      "weight": kw.get("weight", "maxwellian"), "dim": dim, "units": "fake",
                      "version": granular_transport.__version__},
        )


@pytest.fixture
def fake(monkeypatch):
    f = FakeSolvers()
    monkeypatch.setattr(table_mod, "_call_hcs", f.hcs)
    monkeypatch.setattr(table_mod, "_call_transport", f.transport)
    return f


# --------------------------------------------------------------------------------------------
# columns and solver selection
# --------------------------------------------------------------------------------------------
def test_default_columns_sonine_include_errors(fake):
    t = table([0.5, 0.9])
    assert t.columns == ("alpha", "a2", "zeta", "eta", "kappa", "mu", "eta_err", "kappa_err", "mu_err")


@pytest.mark.parametrize("method", ["first-sonine", "modified-sonine"])
def test_default_columns_closed_methods(fake, method):
    assert table(0.5, method=method).columns == ("alpha", "a2", "zeta", "eta", "kappa", "mu")


def test_hcs_only_table_does_not_run_transport(fake):
    t = table([0.3, 0.6], columns="alpha,a2,a3,zeta", hcs_order=3, method="sonine")
    assert [c[0] for c in fake.calls] == ["hcs"]
    np.testing.assert_allclose(t["a3"], 0.02 * (1 - np.array([0.3, 0.6])))
    assert t.metadata["solvers"] == ["hcs"]
    assert t.metadata["hcs_order"] == 3


def test_transport_only_table_does_not_run_hcs(fake):
    table([0.3, 0.6], columns="alpha,a2,zeta,eta")
    assert [c[0] for c in fake.calls] == ["transport"]


def test_a3_with_transport_runs_both(fake):
    t = table([0.3, 0.6], columns="alpha,a2,a3,eta", hcs_order=3, method="sonine")
    assert sorted(c[0] for c in fake.calls) == ["hcs", "transport"]
    np.testing.assert_allclose(t["a2"], 0.02 * (1 - np.array([0.3, 0.6])))  # from transport
    assert "hcs" in t.metadata


def test_quantities_derived_from_columns(fake):
    table(0.5, columns="alpha,eta,eta_err")
    assert fake.calls[0][2]["quantities"] == ("eta",)
    fake.calls.clear()
    table(0.5)
    assert "quantities" not in fake.calls[0][2]


def test_quantities_passed_and_checked(fake):
    table(0.5, columns="alpha,kappa,mu", quantities="kappa,mu", tol=1e-6, order=5, hcs_order=4,
          weight="maxwellian")
    kw = fake.calls[0][2]
    assert kw["quantities"] == ("kappa", "mu") and kw["tol"] == 1e-6
    assert kw["order"] == 5 and kw["hcs_order"] == 4 and kw["weight"] == "maxwellian"
    with pytest.raises(ValueError, match="eta"):
        table(0.5, columns="alpha,eta", quantities="kappa")
    with pytest.raises(ValueError, match="quantities"):
        table(0.5, quantities="viscosity")


@pytest.mark.parametrize("columns, match", [
    ("alpha,foo", "unknown column 'foo'"),
    ("alpha,eta,eta", "twice"),
    ("", "at least one"),
    ("a1", "unknown column"),
])
def test_bad_columns(fake, columns, match):
    with pytest.raises(ValueError, match=match):
        table(0.5, columns=columns)
    assert fake.calls == []


def test_ak_beyond_hcs_order(fake):
    with pytest.raises(ValueError, match="a5 needs an HCS order of at least 5"):
        table(0.5, columns="alpha,a5", hcs_order=3, method="sonine")


@pytest.mark.parametrize("kwargs", [dict(alpha=1.5), dict(alpha=-0.1), dict(alpha="x"), dict(dim=4),
                                    dict(method="exact"), dict(hcs_nonlinear=1), dict(progress=3)])
def test_bad_arguments(fake, kwargs):
    args = dict(alpha=0.5)
    args.update(kwargs)
    with pytest.raises(ValueError):
        table(args.pop("alpha"), **args)


# --------------------------------------------------------------------------------------------
# broadcasting, progress
# --------------------------------------------------------------------------------------------
def test_scalar_gives_python_floats(fake):
    t = table(0.5)
    for c in t.columns:
        assert type(t[c]) is float, c
    assert len(t) == 1
    d = t.as_dict()
    assert d["eta"] == pytest.approx(1 + 0.5 / 3)


def test_shape_preserved_and_rows_in_c_order(fake):
    alpha = np.array([[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]])
    t = table(alpha)
    assert t.shape == (2, 3) and len(t) == 6
    assert t["eta"].shape == (2, 3)
    np.testing.assert_allclose(t["eta"], 1 + alpha / 3)
    rows = list(t.rows())
    assert [r["alpha"] for r in rows] == alpha.ravel().tolist()


def test_progress_blocks_equal_one_call(fake):
    alpha = np.linspace(0, 1, 37)
    whole = table(alpha)
    calls = []
    parts = table(alpha, progress=lambda done, total: calls.append((done, total)))
    for c in whole.columns:
        np.testing.assert_array_equal(whole[c], parts[c])
    assert calls[0] == (0, 37) and calls[-1] == (37, 37)
    assert all(b[0] >= a[0] for a, b in zip(calls, calls[1:]))


# --------------------------------------------------------------------------------------------
# metadata and exports
# --------------------------------------------------------------------------------------------
def test_metadata_complete(fake):
    t = table([0.5, 0.7], order=6, hcs_order=4, weight="maxwellian", method="sonine")
    m = t.metadata
    for key in ("method", "order", "hcs_order", "weight", "dim", "units", "version", "columns"):
        assert key in m, key
    assert m["version"] == granular_transport.__version__
    assert m["order"] == 6 and m["hcs_order"] == 4 and m["dim"] == 3
    assert "eta*=eta/eta0" in m["units"]


def test_csv_header_rows_and_exact_values(fake):
    alpha = np.round(np.linspace(0, 1, 11), 12)
    t = table(alpha)
    text = t.to_csv()
    rows = list(csv.reader(io.StringIO(text)))
    assert rows[0] == list(t.columns)
    assert len(rows) == 12
    for i, row in enumerate(rows[1:]):
        for c, cell in zip(t.columns, row):
            want = t.column(c)[i]
            got = float(cell)
            assert (math.isnan(want) and math.isnan(got)) or got == want, (c, i)


def test_csv_digits_and_metadata_comments(fake):
    t = table([1 / 3])
    text = t.to_csv(digits=3)
    assert text.splitlines()[1].startswith("0.333,")
    commented = t.to_csv(metadata=True)
    assert commented.startswith("# ")
    lines = [ln for ln in commented.splitlines() if not ln.startswith("#")]
    assert lines[0] == ",".join(t.columns)
    with pytest.raises(ValueError, match="digits"):
        t.to_csv(digits=0)


def test_json_has_metadata_and_columns(fake):
    t = table([0.2, 0.4])
    doc = json.loads(t.to_json())
    assert doc["metadata"]["method"] == "converged" and doc["metadata"]["dim"] == 3
    assert doc["shape"] == [2]
    assert list(doc["columns"]) == list(t.columns)
    assert doc["columns"]["eta"] == t["eta"].tolist()
    assert doc["columns"]["mu_err"] == [None, None]  # NaN -> null (strict JSON)


def test_markdown_structure(fake):
    t = table([0.2, 0.4], method="first-sonine")
    lines = t.to_markdown(digits=4).splitlines()
    assert lines[0].startswith("<!--") and "method: first-sonine" in lines[0]
    assert lines[1] == "| alpha | a2 | zeta | eta | kappa | mu |"
    assert set(lines[2]) <= set("|-:")
    assert len(lines) == 5 and lines[3].startswith("| 0.2 | ")


def test_text_is_aligned_with_metadata(fake):
    t = table([0.2, 0.4])
    text = t.to_text()
    assert "# method: converged" in text
    body = [ln for ln in text.splitlines() if not ln.startswith("#")]
    assert len({len(ln) for ln in body}) == 1
    assert repr(t) == text


def test_latex_structure(fake):
    t = table([0.2, 1e-7 + 0.4])
    tex = t.to_latex(digits=4, caption="My caption", label="tab:x")
    assert "\\begin{table}" in tex and "\\end{table}" in tex
    assert "\\begin{tabular}{" + "r" * len(t.columns) + "}" in tex
    for rule in ("\\toprule", "\\midrule", "\\bottomrule"):
        assert tex.count(rule) == 1
    assert "\\caption{My caption}" in tex and "\\label{tab:x}" in tex
    header = r"$\alpha$ & $a_{2}$ & $\zeta^*$ & $\eta^*$ & $\kappa^*$ & $\mu^*$ & $\Delta\eta^*$"
    assert header in tex
    meta = [ln for ln in tex.splitlines() if ln.startswith("% metadata:")]
    assert len(meta) == 1 and "method: converged" in meta[0] and "version: " in meta[0]
    assert "---" in tex  # NaN mu_err
    body = tex.split("\\midrule")[1].split("\\bottomrule")[0].strip().splitlines()
    assert len(body) == 2 and all(ln.count("&") == len(t.columns) - 1 for ln in body)


def test_latex_exponent_format():
    t = Table(["alpha", "a2"], {"alpha": np.array([0.5]), "a2": np.array([-1.5e-7])}, {"dim": 3})
    assert r"$-1.5\times10^{-7}$" in t.to_latex()


LATEX = shutil.which("pdflatex") or shutil.which("latex")


@pytest.mark.skipif(LATEX is None, reason="no LaTeX engine installed (apt-get install texlive-latex-base texlive-latex-recommended)")
def test_latex_compiles(fake, tmp_path):
    t = table([0.1, 0.5, 1.0], columns="alpha,a2,a3,zeta,eta,kappa,mu,eta_err,mu_err,converged", hcs_order=3,
              method="sonine")
    doc = ("\\documentclass{article}\n\\usepackage{booktabs}\n\\begin{document}\n"
           + t.to_latex() + "\nTable~\\ref{tab:granular-transport}.\n\\end{document}\n")
    (tmp_path / "t.tex").write_text(doc)
    for _ in range(2):  # the second pass resolves the \\label of the table
        proc = subprocess.run([LATEX, "-interaction=nonstopmode", "-halt-on-error", "t.tex"], cwd=tmp_path,
                              capture_output=True, text=True, timeout=120)
        assert proc.returncode == 0, proc.stdout[-3000:]
    log = (tmp_path / "t.log").read_text(errors="replace")
    # wide tables may overflow the page (a typesetting matter); markup errors may not
    for problem in ("Undefined control sequence", "Missing $", "Misplaced", "undefined references",
                    "Reference `tab:granular-transport' on page"):
        assert problem not in log, problem
    assert "! " not in log


def test_to_pandas_without_pandas(fake, monkeypatch):
    t = table([0.2, 0.4])
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError, match="pip install pandas"):
        t.to_pandas()


def test_to_pandas_with_pandas(fake):
    pd = pytest.importorskip("pandas")
    t = table([0.2, 0.4])
    df = t.to_pandas()
    assert isinstance(df, pd.DataFrame) and list(df.columns) == list(t.columns)
    assert df.attrs["metadata"]["method"] == "sonine"
    np.testing.assert_array_equal(df["eta"].to_numpy(), t["eta"])


def test_pandas_is_not_imported_by_table(fake):
    code = ("import sys, granular_transport as gt; from granular_transport import table; "
            "print('pandas' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=os.path.dirname(os.path.dirname(table_mod.__file__)))
    assert out.stdout.strip() == "False", out.stderr


def test_export_to_path_and_format_dispatch(fake, tmp_path):
    t = table([0.2, 0.4])
    for fmt in Table.FORMATS:
        path = tmp_path / f"t.{fmt}"
        text = getattr(t, Table.FORMATS[fmt])(path=path)
        assert path.read_text() == text == t.format(fmt)
    with pytest.raises(ValueError, match="format"):
        t.format("xml")


def test_write_atomic_failure_keeps_old_file(tmp_path, monkeypatch):
    path = tmp_path / "out.csv"
    path.write_text("old\n")

    def boom(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(OSError):
        formats_mod.write_atomic(path, "new\n")
    assert path.read_text() == "old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.csv"]


def test_top_level_names_stay_functions_after_submodule_import():
    code = ("import granular_transport as gt, granular_transport.io.table, granular_transport.io.cli; "
            "import granular_transport.units; "
            "print(callable(gt.table) and not hasattr(gt.table, '__file__'), "
            "callable(gt.dimensional))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=os.path.dirname(os.path.dirname(table_mod.__file__)))
    assert out.stdout.split() == ["True", "True"], out.stdout + out.stderr


def test_table_getitem_errors():
    t = Table(["alpha"], {"alpha": np.array([0.5])}, {})
    with pytest.raises(KeyError, match="alpha"):
        t["eta"]
    assert "alpha" in t and list(t) == ["alpha"]


def test_convergence_table_fake(fake):
    t = table_mod.convergence([0.5, 0.9], "eta", orders=[1, 2, 3])
    assert t.columns == ("alpha", "order", "eta", "eta_err", "change")
    assert t["order"].tolist() == [1, 2, 3, 1, 2, 3]
    assert t["alpha"].tolist() == [0.5] * 3 + [0.9] * 3
    assert math.isnan(t["change"][0]) and t["change"][1] == 0.0
    assert [c[2]["order"] for c in fake.calls] == [1, 2, 3]
    assert t.metadata["orders"] == [1, 2, 3]
    with pytest.warns(granular_transport.NotConvergedWarning, match="a3 has not converged at the highest order 4"):
        h = table_mod.convergence(0.5, "a3", orders=[3, 4])
    assert h["order"].tolist() == [3, 4]
    with pytest.raises(ValueError, match="quantity"):
        table_mod.convergence(0.5, "viscosity")
    with pytest.raises(ValueError, match="orders"):
        table_mod.convergence(0.5, "a3", orders=[2])


# --------------------------------------------------------------------------------------------
# integration with the real solvers
# --------------------------------------------------------------------------------------------
@needs_hcs
def test_real_hcs_table_vectorised_equals_scalar_loop():
    alpha = np.array([[0.3, 0.7], [0.9, 1.0]])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t = table(alpha, columns="alpha,a2,a3,zeta,zeta_err,hcs_converged", hcs_order=3, method="sonine")
        for idx in np.ndindex(alpha.shape):
            s = table(float(alpha[idx]), columns="alpha,a2,a3,zeta,zeta_err,hcs_converged", hcs_order=3,
                      method="sonine")
            for c in t.columns:
                assert type(s[c]) in (float, bool)
                np.testing.assert_allclose(t[c][idx], s[c], rtol=1e-12, atol=1e-15, err_msg=c)


@needs_hcs
def test_real_hcs_table_equals_hcs():
    from granular_transport.api import hcs

    alpha = np.linspace(0.2, 1, 5)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t = table(alpha, columns="alpha,a2,a3,a4,zeta", hcs_order=4, method="sonine")
        r = hcs(alpha, order=4, method="sonine")
    np.testing.assert_array_equal(t["a2"], r.a2)
    np.testing.assert_array_equal(t["a4"], r.coefficients[:, 2])
    np.testing.assert_array_equal(t["zeta"], r.zeta)


@needs_transport
@pytest.mark.parametrize("method", ["converged", "first-sonine", "modified-sonine", "sonine"])
def test_real_table_equals_transport(method):
    from granular_transport.api import transport

    alpha = np.array([0.3, 0.6, 0.9, 1.0])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t = table(alpha, method=method)
        r = transport(alpha, method=method)
    for c in t.columns:
        np.testing.assert_array_equal(t[c], np.asarray(getattr(r, c)), err_msg=c)
    assert t.metadata["method"] == method


@needs_transport
def test_real_table_vectorised_equals_scalar_loop():
    alpha = np.array([[0.4, 0.8], [0.95, 1.0]])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t = table(alpha, method="sonine")
        for idx in np.ndindex(alpha.shape):
            s = table(float(alpha[idx]), method="sonine")
            for c in t.columns:
                assert type(s[c]) is float, c
                np.testing.assert_allclose(t[c][idx], s[c], rtol=1e-12, atol=1e-14, err_msg=c)


@needs_transport
@pytest.mark.parametrize("method", ["converged", "first-sonine", "modified-sonine", "sonine"])
def test_real_hcs_columns_agree_with_transport_cooling_state(method):
    """An HCS-only table gives the a2 and zeta that the transport solver of the same method uses."""
    alpha = np.array([0.3, 0.7, 0.95])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        h = table(alpha, method=method, columns="alpha,a2,zeta")
        t = table(alpha, method=method, columns="alpha,a2,zeta,eta")
    np.testing.assert_allclose(h["a2"], t["a2"], rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(h["zeta"], t["zeta"], rtol=1e-10, atol=1e-14)


def test_blocks_give_one_summary_warning(fake, monkeypatch):
    inner = fake.transport

    def warning_transport(alpha, **kw):
        warnings.warn(f"not converged at {np.atleast_1d(alpha)[0]}", granular_transport.NotConvergedWarning)
        return inner(alpha, **kw)

    monkeypatch.setattr(table_mod, "_call_transport", warning_transport)
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        table(np.linspace(0, 1, 10), progress=lambda done, total: None)
    msgs = [str(w.message) for w in got]
    assert len(msgs) == 1 and msgs[0].startswith("not converged at 0.0") and "9 similar" in msgs[0]
