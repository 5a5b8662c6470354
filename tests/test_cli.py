"""Tests of the command line, called through ``main([...])`` (and a few subprocesses).

Structure and bad-input tests use fake solvers (granular_transport.io.table._call_*); the
integration tests compare the CLI with the real Python API.
"""
import csv
import importlib
import io
import json
import math
import os
import re
import shutil
import subprocess
import sys
import types
import warnings

import numpy as np
import pytest

import granular_transport
from granular_transport.io import cli

table_mod = importlib.import_module("granular_transport.io.table")
PKG_DIR = os.path.dirname(granular_transport.__file__)
REPO = os.path.dirname(PKG_DIR)


def _have(name):
    """True if module ``name`` (a path relative to the package, without .py) exists."""
    return (os.path.exists(os.path.join(PKG_DIR, name + ".py"))
            or os.path.exists(os.path.join(PKG_DIR, name, "__init__.py")))


needs_transport = pytest.mark.skipif(not _have("ce/sonine"), reason="ce/sonine.py not written yet")
needs_closed_forms = pytest.mark.skipif(not _have("symbolic/closed_forms"),
                                        reason="symbolic/closed_forms.py not written yet")
needs_hcs = pytest.mark.skipif(not _have("cooling_state/sonine"), reason="cooling_state/sonine.py not written yet")
needs_dsmc = pytest.mark.skipif(not _have("dsmc"), reason="dsmc not written yet")
needs_methods = pytest.mark.skipif(not _have("methods"), reason="methods.py not written yet")


class TTY(io.StringIO):
    def isatty(self):
        return True


def run(argv, stderr=None):
    """Run main(argv); return (status, stdout text, stderr text)."""
    out = io.StringIO()
    err = io.StringIO() if stderr is None else stderr
    status = cli.main(argv, stdout=out, stderr=err)
    return status, out.getvalue(), err.getvalue()


# --------------------------------------------------------------------------------------------
# fake solvers
# --------------------------------------------------------------------------------------------
def _like(alpha, value):
    arr = np.asarray(value, dtype=float)
    return arr.item() if np.ndim(alpha) == 0 else arr


class Fake:
    def __init__(self):
        self.calls = []

    def hcs(self, alpha, dim=3, order=2, nonlinear=True, method=None):
        self.calls.append(("hcs", dict(dim=dim, order=order, nonlinear=nonlinear)))
        a = np.asarray(alpha, dtype=float)
        coeffs = np.stack([0.01 * (k + 1) * (1 - a) for k in range(order - 1)], axis=-1)
        return types.SimpleNamespace(alpha=_like(alpha, a), a2=_like(alpha, coeffs[..., 0]), coefficients=coeffs,
                                     coefficients_err=coeffs * 0, zeta=_like(alpha, 1 - a * a),
                                     a2_err=_like(alpha, 0 * a), zeta_err=_like(alpha, 0 * a),
                                     converged=True, metadata={"order": order, "nonlinear": nonlinear})

    def transport(self, alpha, dim=3, method=None, **kw):
        self.calls.append(("transport", dict(dim=dim, **({"method": method} if method is not None else {}), **kw)))
        a = np.asarray(alpha, dtype=float)
        if kw.get("order") == 99:
            warnings.warn("not converged at alpha=0.1", UserWarning)
        return types.SimpleNamespace(alpha=_like(alpha, a), eta=_like(alpha, 1 + a / 3), kappa=_like(alpha, 1 + a / 7),
                                     mu=_like(alpha, (1 - a) / 11), zeta=_like(alpha, 1 - a * a),
                                     a2=_like(alpha, 0.02 * (1 - a)), eta_err=_like(alpha, 1e-3 * a),
                                     kappa_err=_like(alpha, 2e-3 * a), mu_err=_like(alpha, 3e-3 * a),
                                     zeta_err=_like(alpha, 0 * a), converged=True,
                                     metadata={"method": method, "order": kw.get("order", 4), "dim": dim})


@pytest.fixture
def fake(monkeypatch):
    f = Fake()
    monkeypatch.setattr(table_mod, "_call_hcs", f.hcs)
    monkeypatch.setattr(table_mod, "_call_transport", f.transport)
    return f


# --------------------------------------------------------------------------------------------
# table
# --------------------------------------------------------------------------------------------
def test_table_csv_eleven_rows(fake):
    status, out, err = run(["table", "--dim", "3", "--alpha", "0:1:0.1", "--format", "csv"])
    assert status == 0, err
    rows = list(csv.reader(io.StringIO(out)))
    assert rows[0] == ["alpha", "a2", "zeta", "eta", "kappa", "mu", "eta_err", "kappa_err", "mu_err"]
    assert len(rows) == 12
    assert [float(r[0]) for r in rows[1:]] == [round(0.1 * i, 12) for i in range(11)]
    assert err == ""


def test_table_first_sonine_has_no_error_columns(fake):
    status, out, _ = run(["table", "--alpha", "0.5", "--method", "first-sonine", "--format", "csv"])
    assert status == 0
    assert out.splitlines()[0] == "alpha,a2,zeta,eta,kappa,mu"
    assert len(out.splitlines()) == 2


@pytest.mark.parametrize("spec, values", [
    ("0.5", [0.5]),
    ("0.1,0.5,0.9", [0.1, 0.5, 0.9]),
    ("0:1:0.25", [0, 0.25, 0.5, 0.75, 1]),
    ("0.5:0.9:0.1", [0.5, 0.6, 0.7, 0.8, 0.9]),
    ("0:1:0.3", [0, 0.3, 0.6, 0.9]),
    ("0.7:0.7:0.1", [0.7]),
])
def test_alpha_specs(spec, values):
    got = np.atleast_1d(cli.parse_alpha(spec))
    assert got.tolist() == values
    assert cli.parse_alpha("0:1:0.1").tolist()[3] == 0.3  # no 0.30000000000000004


def test_table_options_passed_through(fake):
    status, out, err = run(["table", "--alpha", "0.5", "--order", "6", "--hcs-order", "4", "--weight",
                            "maxwellian", "--tol", "1e-6", "--quantities", "eta,kappa", "--hcs-linear",
                            "--columns", "alpha,eta,kappa", "--dim", "2", "--format", "csv"])
    assert status == 0, err
    kw = [c for c in fake.calls if c[0] == "transport"][0][1]
    # with --tol no method is passed (the tolerance chooses it); the options are passed on, so that
    # transport() can refuse them (test_tol_with_method_options_is_an_error)
    assert kw == dict(dim=2, order=6, hcs_order=4, weight="maxwellian", tol=1e-6,
                      quantities=("eta", "kappa"), hcs_nonlinear=False)
    assert out.splitlines()[0] == "alpha,eta,kappa"


def test_option_the_method_does_not_have_is_an_error():
    """--hcs-linear with the radial method used to be ignored silently."""
    status, out, err = run(["table", "--alpha", "0.5", "--method", "radial", "--hcs-linear"])
    assert status == 2 and out == ""
    assert err.count("\n") == 1 and "hcs_nonlinear is not an option of method 'radial'" in err


def test_tol_with_method_options_is_an_error():
    status, out, err = run(["table", "--alpha", "0.5", "--tol", "1e-3", "--order", "4"])
    assert status == 2 and out == ""
    assert err.count("\n") == 1 and "tol chooses the method" in err


def test_table_hcs_columns_only_run_hcs(fake):
    status, out, _ = run(["table", "--alpha", "0.5,0.6", "--columns", "alpha,a2,a3,zeta", "--hcs-order", "3",
                          "--method", "sonine"])
    assert status == 0
    assert [c[0] for c in fake.calls] == ["hcs"]


@pytest.mark.parametrize("fmt", ["text", "csv", "latex", "json", "markdown"])
def test_table_formats(fake, fmt):
    status, out, _ = run(["table", "--alpha", "0.2,0.4", "--format", fmt, "--digits", "4"])
    assert status == 0
    if fmt == "json":
        doc = json.loads(out)
        assert doc["metadata"]["method"] == "converged"
        assert doc["columns"]["alpha"] == [0.2, 0.4]
        assert doc["columns"]["eta"] == [float(f"{1 + 0.2 / 3:.4g}"), float(f"{1 + 0.4 / 3:.4g}")]
    elif fmt == "latex":
        assert "\\begin{tabular}" in out and "\\toprule" in out and "% metadata:" in out
        assert r"$\eta^*$" in out
    elif fmt == "markdown":
        assert "| alpha | a2 |" in out
    elif fmt == "text":
        assert "# method: converged" in out and "1.067" in out
    else:
        assert out.splitlines()[1].startswith("0.2,0.016,0.96,1.067,")


def test_table_csv_comments(fake):
    status, out, _ = run(["table", "--alpha", "0.5", "--format", "csv", "--comments"])
    assert status == 0 and out.startswith("# ")
    assert [ln for ln in out.splitlines() if not ln.startswith("#")][0].startswith("alpha,")


def test_table_output_file(fake, tmp_path):
    path = tmp_path / "t.csv"
    status, out, _ = run(["table", "--alpha", "0.5", "--format", "csv", "-o", str(path)])
    assert status == 0 and out == ""
    assert path.read_text().splitlines()[0].startswith("alpha,a2")
    assert [p.name for p in tmp_path.iterdir()] == ["t.csv"]


def test_warnings_go_to_stderr_once(fake):
    status, out, err = run(["table", "--alpha", "0.1,0.2", "--order", "99", "--method", "sonine", "--format", "csv"])
    assert status == 0
    assert err == "granular-transport: warning: not converged at alpha=0.1\n"
    assert "warning" not in out


def test_progress_bar_only_on_a_terminal(fake):
    tty = TTY()
    status, out, _ = run(["table", "--alpha", "0:1:0.05", "--format", "csv"], stderr=tty)
    assert status == 0
    bar = tty.getvalue()
    assert "\r" in bar and "100.0%" in bar and bar.endswith("\n")
    assert len(out.splitlines()) == 22  # values unaffected by the blocks
    status, _, err = run(["table", "--alpha", "0:1:0.05", "--format", "csv"])
    assert err == ""


def test_progress_bar_unit():
    from granular_transport.io.progress import ProgressBar

    s = TTY()
    bar = ProgressBar(total=4, label="x", stream=s, min_interval=0)
    for i in range(5):
        bar(i)
    bar.close()
    text = s.getvalue()
    assert text.count("\r") == 5 and "(4/4)" in text and text.endswith("\n")
    quiet = io.StringIO()
    bar = ProgressBar(stream=quiet)
    bar(0.5)
    bar.close()
    assert quiet.getvalue() == "" and not bar.enabled
    s = TTY()
    bar = ProgressBar(stream=s, min_interval=0)
    bar(0.25)
    bar(1.0)
    assert "25.0%" in s.getvalue() and "100.0%" in s.getvalue()


# --------------------------------------------------------------------------------------------
# bad usage and bad values: one line on stderr, status 2, no traceback, no output file
# --------------------------------------------------------------------------------------------
BAD = [
    ([], "required: COMMAND"),
    (["frobnicate"], "invalid choice"),
    (["table", "--alpha", "1.5"], "alpha must lie in [0, 1], got 1.5"),
    (["table", "--alpha", "-0.1"], "alpha"),
    (["table", "--alpha", "abc"], "'abc' is not a number"),
    (["table", "--alpha", "nan"], "alpha"),
    (["table", "--alpha", "0.1,,0.3"], "empty item"),
    (["table", "--alpha", "0:1"], "start:stop:step"),
    (["table", "--alpha", "0:1:0"], "step must be positive"),
    (["table", "--alpha", "0:1:-0.1"], "step must be positive"),
    (["table", "--alpha", "0.9:0.1:0.1"], "stop must not be below"),
    (["table", "--alpha", "0:1:1e-9"], "at most"),
    (["table", "--alpha", "0:2:0.5"], "alpha must lie in [0, 1]"),
    (["table", "--dim", "4"], "invalid choice: 4"),
    (["table", "--dim", "x"], "--dim"),
    (["table", "--method", "exact"], "invalid choice: 'exact'"),
    (["table", "--order", "0"], "--order"),
    (["table", "--order", "two"], "--order"),
    (["table", "--hcs-order", "1"], "--hcs-order"),
    (["table", "--tol", "-1"], "--tol"),
    (["table", "--digits", "0"], "--digits"),
    (["table", "--digits", "99"], "in [1, 17]"),
    (["table", "--columns", "alpha,foo"], "unknown column 'foo'"),
    (["table", "--columns", "alpha,,eta"], "--columns"),
    (["table", "--quantities", "viscosity"], "quantities"),
    (["table", "--columns", "alpha,eta", "--quantities", "kappa"], "not among the computed"),
    (["table", "--format", "xml"], "invalid choice: 'xml'"),
    (["table", "--weight", "uniform"], "invalid choice: 'uniform'"),
    (["table", "--bogus"], "unrecognized arguments"),
    (["closed-form"], "required: QUANTITY"),
    (["closed-form", "viscosity"], "invalid choice: 'viscosity'"),
    (["closed-form", "eta", "--method", "sonine"], "invalid choice: 'sonine'"),
    (["closed-form", "eta", "--format", "rust"], "invalid choice: 'rust'"),
    (["closed-form", "eta", "--dim", "1"], "invalid choice: 1"),
    (["convergence", "eta"], "required: --alpha"),
    (["convergence", "eta", "--alpha", "0.5", "--orders", "0:3"], "below 1"),
    (["convergence", "eta", "--alpha", "0.5", "--orders", "a,b"], "not a list of integers"),
    (["convergence", "viscosity", "--alpha", "0.5"], "quantity must be one of"),
    (["dsmc"], "required: --alpha"),
    (["dsmc", "--alpha", "0.5,0.6"], "one value"),
    (["dsmc", "--alpha", "0.5", "--particles", "1"], "--particles"),
    (["dsmc", "--alpha", "0.5", "--seed", "-3"], "--seed"),
    (["dsmc", "--alpha", "0.5", "--collisions", "0"], "--collisions"),
]


@pytest.mark.parametrize("argv, message", BAD, ids=[" ".join(a) or "empty" for a, _ in BAD])
def test_bad_input(fake, argv, message, tmp_path):
    target = tmp_path / "out.txt"
    status, out, err = run(argv + ["-o", str(target)] if argv and argv[0] in ("table", "convergence")
                           and "--bogus" not in argv else argv)
    assert status == 2
    assert out == ""
    assert err.count("\n") == 1 and err.endswith("\n"), err
    assert err.startswith("granular-transport"), err
    assert "error:" in err and "Traceback" not in err
    assert message in err, err
    assert not target.exists()


def test_bad_value_does_not_truncate_existing_output(fake, tmp_path):
    target = tmp_path / "out.csv"
    target.write_text("precious\n")
    status, out, err = run(["table", "--columns", "alpha,foo", "-o", str(target)])
    assert status == 2 and target.read_text() == "precious\n"
    status, _, _ = run(["table", "--alpha", "0.5", "--columns", "alpha,a9", "--hcs-order", "3", "-o", str(target)])
    assert status == 2 and target.read_text() == "precious\n"
    assert [p.name for p in tmp_path.iterdir()] == ["out.csv"]


@pytest.mark.parametrize("where", ["missing-folder", "directory"])
def test_bad_output_path(fake, tmp_path, where):
    path = tmp_path / "nope" / "t.csv" if where == "missing-folder" else tmp_path
    status, out, err = run(["table", "--alpha", "0.5", "-o", str(path)])
    assert status == 2 and err.count("\n") == 1 and "--output" in err
    assert fake.calls == []  # checked before any computation


def test_help_and_version(capsys):
    assert cli.main(["--help"]) == 0
    assert "table" in capsys.readouterr().out
    assert cli.main(["table", "--help"]) == 0
    assert "--alpha" in capsys.readouterr().out
    assert cli.main(["--version"]) == 0
    assert granular_transport.__version__ in capsys.readouterr().out


def test_python_dash_m_and_bad_usage_in_subprocess():
    env = dict(os.environ, PYTHONPATH=REPO + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.run([sys.executable, "-m", "granular_transport", "table", "--alpha", "7"],
                          capture_output=True, text=True, env=env, cwd=REPO)
    assert proc.returncode == 2
    assert proc.stdout == "" and proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    proc = subprocess.run([sys.executable, "-m", "granular_transport", "--version"],
                          capture_output=True, text=True, env=env, cwd=REPO)
    assert proc.returncode == 0 and granular_transport.__version__ in proc.stdout


# --------------------------------------------------------------------------------------------
# convergence and dsmc with fakes
# --------------------------------------------------------------------------------------------
def test_convergence_fake(fake):
    status, out, err = run(["convergence", "kappa", "--alpha", "0.5", "--orders", "1:4", "--format", "csv"])
    assert status == 0, err
    rows = list(csv.reader(io.StringIO(out)))
    assert rows[0] == ["alpha", "order", "kappa", "kappa_err", "change"]
    assert [r[1] for r in rows[1:]] == ["1", "2", "3", "4"]
    assert [c[1]["order"] for c in fake.calls] == [1, 2, 3, 4]
    status, out, _ = run(["convergence", "a2", "--alpha", "0.5,0.6", "--orders", "2,4,6", "--format", "json"])
    doc = json.loads(out)
    assert doc["columns"]["order"] == [2, 4, 6, 2, 4, 6]
    assert [c[1]["order"] for c in fake.calls[4:]] == [2, 4, 6]


class FakeDSMC:
    def __init__(self):
        self.calls = []

    def hcs(self, alpha, dim=3, progress=None, **kw):
        self.calls.append(dict(alpha=alpha, dim=dim, **kw))
        if progress is not None:
            for f in (0.0, 0.5, 1.0):
                progress(f)
        r = types.SimpleNamespace(metadata={"method": "dsmc", "seed": kw.get("seed")})
        r.as_dict = lambda: {"alpha": alpha, "a2": 0.0123, "a2_err": 0.001, "zeta": 0.2, "particles": 100.0}
        return r


@pytest.fixture
def fake_dsmc(monkeypatch):
    f = FakeDSMC()
    monkeypatch.setitem(sys.modules, "granular_transport.dsmc", f)
    monkeypatch.setattr(granular_transport, "dsmc", f, raising=False)
    return f


def test_dsmc_fake(fake_dsmc):
    tty = TTY()
    status, out, _ = run(["dsmc", "--alpha", "0.8", "--dim", "2", "--particles", "500", "--collisions", "3",
                          "--seed", "7", "--replicas", "4", "--format", "json"], stderr=tty)
    assert status == 0
    assert fake_dsmc.calls == [dict(alpha=0.8, dim=2, particles=500, collisions=3.0, seed=7, replicas=4)]
    doc = json.loads(out)
    assert doc["result"]["a2"] == 0.0123 and doc["metadata"]["seed"] == 7
    assert "100.0%" in tty.getvalue()
    status, out, err = run(["dsmc", "--alpha", "0.8"])
    assert status == 0 and err == ""
    assert "a2" in out and "# method: dsmc" in out and "particles  100" in out
    status, out, _ = run(["dsmc", "--alpha", "0.8", "--format", "csv"])
    assert out.splitlines()[0] == "alpha,a2,a2_err,zeta,particles"


@needs_dsmc
def test_dsmc_real_small():
    status, out, err = run(["dsmc", "--alpha", "0.9", "--particles", "200", "--collisions", "1", "--burn-in", "1",
                            "--replicas", "2", "--seed", "3", "--format", "json"])
    assert status == 0, err
    doc = json.loads(out)
    assert doc["metadata"]["seed"] == 3 and math.isfinite(doc["result"]["a2"])


# --------------------------------------------------------------------------------------------
# integration: CLI equals Python API
# --------------------------------------------------------------------------------------------
@needs_transport
def test_cli_table_equals_python_api():
    from granular_transport.api import transport

    status, out, err = run(["table", "--dim", "3", "--alpha", "0:1:0.1", "--format", "csv"])
    assert status == 0, err
    rows = list(csv.reader(io.StringIO(out)))
    header = rows[0]
    assert header[:6] == ["alpha", "a2", "zeta", "eta", "kappa", "mu"]
    assert len(rows) == 12
    alpha = np.array([float(r[0]) for r in rows[1:]])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = transport(alpha, dim=3)
    for j, name in enumerate(header):
        got = np.array([float(r[j]) for r in rows[1:]])
        np.testing.assert_array_equal(got, np.asarray(getattr(ref, name), dtype=float), err_msg=name)


@needs_transport
@pytest.mark.parametrize("method", ["first-sonine", "modified-sonine"])
def test_cli_table_closed_methods_equal_api(method):
    from granular_transport.api import transport

    status, out, err = run(["table", "--dim", "2", "--alpha", "0.2,0.5,0.8", "--method", method, "--format", "json"])
    assert status == 0, err
    doc = json.loads(out)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = transport(np.array([0.2, 0.5, 0.8]), dim=2, method=method)
    for name in ("a2", "zeta", "eta", "kappa", "mu"):
        assert doc["columns"][name] == np.asarray(getattr(ref, name)).tolist(), name
    assert doc["metadata"]["method"] == method and doc["metadata"]["dim"] == 2


@needs_transport
def test_cli_convergence_real():
    status, out, err = run(["convergence", "eta", "--alpha", "0.9", "--orders", "1:3", "--format", "csv"])
    assert status == 0, err
    rows = list(csv.reader(io.StringIO(out)))
    assert len(rows) == 4 and [r[1] for r in rows[1:]] == ["1", "2", "3"]


@needs_hcs
def test_cli_convergence_hcs_real():
    status, out, err = run(["convergence", "a2", "--alpha", "0.5", "--orders", "2:4", "--format", "json"])
    assert status == 0, err
    doc = json.loads(out)
    from granular_transport.api import hcs

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        want = [hcs(np.array([0.5]), order=k, method="sonine").a2[0] for k in (2, 3, 4)]
    assert doc["columns"]["a2"] == want


@needs_transport
def test_table_does_not_import_sympy():
    code = ("import sys\nfrom granular_transport.io.cli import main\n"
            "status = main(['table', '--alpha', '0.5', '--method', 'first-sonine'])\n"
            "print('SYMPY', 'sympy' in sys.modules, status)\n")
    env = dict(os.environ, PYTHONPATH=REPO + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=REPO)
    assert "SYMPY False 0" in proc.stdout, proc.stdout + proc.stderr


def test_cli_module_import_is_light():
    code = "import sys, granular_transport.io.cli; print(sorted(m for m in ('sympy', 'scipy', 'pandas', 'matplotlib') if m in sys.modules))"
    env = dict(os.environ, PYTHONPATH=REPO + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=REPO)
    assert proc.stdout.strip() == "[]", proc.stdout + proc.stderr


@needs_transport
def test_library_value_error_is_one_line(tmp_path):
    target = tmp_path / "t.csv"
    status, out, err = run(["table", "--alpha", "0.5", "--method", "first-sonine", "--order", "3", "-o", str(target)])
    assert status == 2 and out == "" and err.count("\n") == 1 and "order" in err
    assert not target.exists()


@pytest.mark.skipif(not _have("selection"), reason="selection.py (transport tol=) not written yet")
def test_table_tol_equals_python_api():
    from granular_transport.api import transport

    # one mild alpha and a loose tolerance keep the order selection cheap
    status, out, err = run(["table", "--alpha", "0.9,0.95", "--tol", "1e-2", "--format", "json"])
    assert status == 0, err
    doc = json.loads(out)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = transport(np.array([0.9, 0.95]), tol=1e-2)
    for name in ("eta", "kappa", "mu"):
        assert doc["columns"][name] == np.asarray(getattr(ref, name)).tolist(), name


def test_missing_module_is_one_line(monkeypatch):
    def boom(alpha, **kw):
        raise ModuleNotFoundError("No module named 'granular_transport.selection'")

    monkeypatch.setattr(table_mod, "_call_transport", boom)
    status, out, err = run(["table", "--alpha", "0.5", "--tol", "1e-3"])
    assert status == 1 and out == "" and err.count("\n") == 1 and "selection" in err


@needs_transport
def test_weight_choices_match_transport():
    mod = importlib.import_module("granular_transport.solvers.sonine")
    assert set(cli.WEIGHTS) == set(mod.WEIGHTS)


@needs_methods
def test_methods_subcommand_matches_api():
    from granular_transport.api import methods

    status, out, _ = run(["methods"])
    assert status == 0
    names = set(methods())
    assert set(cli.METHODS) <= names
    for name in names:
        assert name in out


# --------------------------------------------------------------------------------------------
# closed-form
# --------------------------------------------------------------------------------------------
QUANTITIES = ["eta", "kappa", "mu", "zeta", "a2", "nu_eta", "nu_kappa"]


def _expr(q, method, dim):
    from granular_transport.symbolic.closed_forms import closed_form

    return closed_form(q, method=method, dim=dim)


@needs_closed_forms
@pytest.mark.parametrize("q", QUANTITIES)
@pytest.mark.parametrize("method", ["first-sonine", "modified-sonine"])
def test_closed_form_latex_equals_sympy_latex(q, method):
    import sympy

    status, out, err = run(["closed-form", q, "--method", method, "--dim", "3", "--format", "latex", "--bare"])
    assert status == 0, err
    assert out == sympy.latex(_expr(q, method, 3)) + "\n"
    status, out2, _ = run(["closed-form", q, "--method", method, "--format", "latex"])
    lines = out2.splitlines()
    assert lines[0].startswith("% ") and method in lines[0] and lines[1] == out.strip()


LATEX = shutil.which("pdflatex") or shutil.which("latex")


@needs_closed_forms
@pytest.mark.skipif(LATEX is None, reason="no LaTeX engine installed")
def test_closed_form_latex_compiles(tmp_path):
    body = []
    for q in QUANTITIES:
        for method in ("first-sonine", "modified-sonine"):
            status, out, _ = run(["closed-form", q, "--method", method, "--format", "latex"])
            assert status == 0
            comment, expr = out.splitlines()
            body.append(f"{comment}\n\\[ {expr} \\]\n")
    doc = "\\documentclass{article}\n\\usepackage{amsmath}\n\\begin{document}\n" + "".join(body) + "\\end{document}\n"
    (tmp_path / "cf.tex").write_text(doc)
    proc = subprocess.run([LATEX, "-interaction=nonstopmode", "-halt-on-error", "cf.tex"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout[-3000:]


@needs_closed_forms
def test_closed_form_latex_parses_back():
    import sympy

    from sympy.parsing.latex import parse_latex

    expr = _expr("eta", "first-sonine", 3)
    status, out, _ = run(["closed-form", "eta", "--bare"])
    try:
        back = parse_latex(out.strip())
    except ImportError as exc:  # needs antlr4-python3-runtime 4.11 (optional)
        pytest.skip(str(exc))
    alpha = sympy.Symbol("alpha")
    for a in (0.2, 0.7):
        assert float(back.subs(alpha, a)) == pytest.approx(float(expr.subs(alpha, a)), rel=1e-12)


@needs_closed_forms
@pytest.mark.parametrize("q", ["eta", "kappa", "mu", "a2"])
@pytest.mark.parametrize("dim", [2, 3])
def test_closed_form_sympy_and_python_round_trip(q, dim):
    import sympy

    expr = _expr(q, "modified-sonine", dim)
    alpha = sympy.Symbol("alpha")
    status, out, _ = run(["closed-form", q, "--method", "modified-sonine", "--dim", str(dim), "--format", "sympy", "--bare"])
    assert sympy.simplify(sympy.sympify(out.strip(), locals={"alpha": alpha}) - expr) == 0
    status, out, _ = run(["closed-form", q, "--method", "modified-sonine", "--dim", str(dim), "--format", "python"])
    assert out.startswith("# ")
    code = out.splitlines()[1]
    for a in (0.0, 0.35, 0.9, 1.0):
        value = eval(code, {"math": math, "alpha": a})
        assert value == pytest.approx(float(expr.subs(alpha, a)), rel=1e-12, abs=1e-15)


INT_DIVISION = re.compile(r"(?<![\w.])\d+\s*/\s*\d+(?![\w.])")


@needs_closed_forms
@pytest.mark.parametrize("q", QUANTITIES)
@pytest.mark.parametrize("fmt", ["c", "fortran"])
def test_closed_form_code_has_no_integer_division(q, fmt):
    status, out, err = run(["closed-form", q, "--method", "first-sonine", "--format", fmt, "--bare"])
    assert status == 0, err
    assert not INT_DIVISION.search(out), out
    if fmt == "fortran":
        for line in out.splitlines()[:-1]:
            assert line.endswith("&"), "free-form continuation lines end with &"


@needs_closed_forms
@pytest.mark.skipif(shutil.which("gcc") is None and shutil.which("cc") is None, reason="no C compiler")
@pytest.mark.parametrize("method", ["first-sonine", "modified-sonine"])
def test_closed_form_c_compiles_and_evaluates(method, tmp_path):
    """The C output, compiled as C99, gives the sympy value (catches 7/16 == 0 bugs)."""
    import sympy

    cc = shutil.which("gcc") or shutil.which("cc")
    alpha = sympy.Symbol("alpha")
    funcs, calls = [], []
    for q in QUANTITIES:
        status, out, _ = run(["closed-form", q, "--method", method, "--format", "c", "--assign", "r"])
        funcs.append(f"static double f_{q}(double alpha) {{ double r;\n{out}\nreturn r; }}\n")
        calls.append(f'printf("%.17g\\n", f_{q}(a));')
    src = ("#include <math.h>\n#include <stdio.h>\n#include <stdlib.h>\n" + "".join(funcs)
           + "int main(int argc, char **argv) { double a = atof(argv[1]);\n" + "\n".join(calls) + "\nreturn 0; }\n")
    (tmp_path / "f.c").write_text(src)
    subprocess.run([cc, "-std=c99", "-Wall", "-Werror", "-o", str(tmp_path / "f"), str(tmp_path / "f.c"), "-lm"],
                   check=True, capture_output=True, text=True)
    for a in (0.25, 0.8):
        got = subprocess.run([str(tmp_path / "f"), repr(a)], check=True, capture_output=True, text=True).stdout.split()
        for q, g in zip(QUANTITIES, got):
            want = float(_expr(q, method, 3).subs(alpha, sympy.Rational(str(a))))
            assert float(g) == pytest.approx(want, rel=1e-12, abs=1e-15), q


@needs_closed_forms
@pytest.mark.skipif(shutil.which("gfortran") is None, reason="no Fortran compiler")
def test_closed_form_fortran_compiles(tmp_path):
    import sympy

    status, out, _ = run(["closed-form", "kappa", "--method", "first-sonine", "--format", "fortran", "--assign", "r",
                          "--bare"])
    src = ("program t\nimplicit none\nreal(8) :: alpha, r\nalpha = 0.3d0\n" + out + "\nprint '(ES25.17)', r\nend program t\n")
    (tmp_path / "t.f90").write_text(src)
    subprocess.run(["gfortran", "-o", str(tmp_path / "t"), str(tmp_path / "t.f90")], check=True)
    got = float(subprocess.run([str(tmp_path / "t")], capture_output=True, text=True, check=True).stdout)
    want = float(_expr("kappa", "first-sonine", 3).subs(sympy.Symbol("alpha"), sympy.Rational(3, 10)))
    assert got == pytest.approx(want, rel=1e-12)


@needs_closed_forms
def test_closed_form_output_file(tmp_path):
    path = tmp_path / "eta.c"
    status, out, _ = run(["closed-form", "eta", "--format", "c", "-o", str(path)])
    assert status == 0 and out == "" and path.read_text().startswith("// eta*")


# --------------------------------------------------------------------------------------------
# reproducers of failures found by fuzzing the command line (see also tests/test_cli_fuzz.py)
# --------------------------------------------------------------------------------------------
def _assert_usage_error(status, out, err, *fragments):
    assert status == 2, (status, err)
    assert out == ""
    assert err.count("\n") == 1 and err.endswith("\n") and err.strip(), err
    assert err.startswith("granular-transport") and "error:" in err and "Traceback" not in err, err
    for fragment in fragments:
        assert fragment in err, err


def test_alpha_range_with_infinite_stop_is_a_usage_error(fake, tmp_path):
    """``--alpha 0:inf:0.1`` raised OverflowError in the range parser (exit 1, traceback)."""
    target = tmp_path / "out.csv"
    status, out, err = run(["table", "--alpha", "0:inf:0.1", "-o", str(target)])
    _assert_usage_error(status, out, err, "'0:inf:0.1': the stop must be a finite number, got inf",
                        "allowed: a value in [0, 1]")
    assert not target.exists() and fake.calls == []


@pytest.mark.parametrize("spec", ["0:1:inf", "0:1:nan"])
def test_alpha_range_with_infinite_step_names_the_step(fake, spec):
    """``--alpha 0:1:inf`` said "got nan" (the NaN of inf * 0); the message names the step."""
    status, out, err = run(["table", "--alpha", spec])
    _assert_usage_error(status, out, err, f"{spec!r}: the step must be positive and finite, got",
                        "start:stop:step")
    assert "got nan;" not in err or spec.endswith("nan")


@pytest.mark.parametrize("spec, message", [
    ("nan:1:0.1", "the start must be a finite number, got nan"),
    ("0:1:5e-324", "gives more than 1e15 values; at most 1000000"),
    ("0:1:1e-300", "gives more than 1e15 values"),
    ("0:1.5:0.1", "alpha must lie in [0, 1], got the stop 1.5 of '0:1.5:0.1'"),
])
def test_alpha_range_edge_cases(fake, spec, message):
    status, out, err = run(["table", "--alpha", spec])
    _assert_usage_error(status, out, err, message)
    assert len(err) < 400  # 0:1:1e-300 used to print a 300-digit count


@pytest.mark.parametrize("argv", [
    ["table", "--alpha", "-1:1:0.5"],
    ["table", "--alp", "-1:1:0.5"],  # an abbreviation, as argparse allows
    ["convergence", "eta", "--alpha", "-1:1:0.5"],
])
def test_negative_looking_alpha_reaches_the_alpha_check(fake, argv):
    """``--alpha -1:1:0.5`` said "expected one argument": argparse took the value for an option."""
    status, out, err = run(argv)
    _assert_usage_error(status, out, err, "argument --alpha: alpha must lie in [0, 1], got the start -1.0")


@pytest.mark.parametrize("argv, message", [
    (["table", "--alpha", "-inf"], "alpha must lie in [0, 1], got -inf"),
    (["table", "--alpha", "-0.5,0.5"], "alpha must lie in [0, 1], got -0.5"),
    (["table", "--tol", "-1e-6"], "argument --tol: '-1e-6' is not a positive number"),
    (["table", "--order", "-2"], "argument --order: '-2' is not an integer >= 1"),
    (["dsmc", "--alpha", "0.5", "--burn-in", "-1e3"], "argument --burn-in: '-1e3' is not a non-negative"),
    (["table", "--alpha", "--method", "sonine"], "argument --alpha: expected one argument"),  # not joined
])
def test_negative_looking_values_of_other_options(fake, argv, message):
    status, out, err = run(argv)
    _assert_usage_error(status, out, err, message)


def test_attach_negative_values_keeps_everything_else():
    parser = cli.build_parser()
    argv = ["table", "--alpha", "-1:1:0.5", "-o", "-1.csv", "--hcs-linear", "--", "-5"]
    assert cli.attach_negative_values(argv, parser) == ["table", "--alpha=-1:1:0.5", "-o-1.csv",
                                                         "--hcs-linear", "--", "-5"]
    assert cli.attach_negative_values(["table", "--alpha", "-x"], parser) == ["table", "--alpha", "-x"]


def test_convergence_orders_message_shows_allowed_range_and_given_orders(fake):
    """``convergence a99`` said "orders must be an integer in [99, 200], got 2"."""
    status, out, err = run(["convergence", "a99", "--alpha", "0.5"])
    _assert_usage_error(status, out, err, "orders must be integers in [99, 200] for a99",
                        "got the default orders [2, 3, 4, 5, 6, 7, 8]")
    status, out, err = run(["convergence", "eta", "--alpha", "0.5", "--orders", "1,2,300"])
    _assert_usage_error(status, out, err, "orders must be integers in [1, 200]; got orders [1, 2, 300] (300 is not)")
    assert fake.calls == []


def test_closed_stdout_pipe_ends_quietly(tmp_path):
    """``granular-transport methods | head -0`` printed "[Errno 32] Broken pipe" and exited 2."""
    env = dict(os.environ, PYTHONPATH=REPO + os.pathsep + os.environ.get("PYTHONPATH", ""))
    # The reader closes its end before the command writes: the write raises BrokenPipeError.
    code = ("import os, subprocess, sys\n"
            "r, w = os.pipe()\n"
            "os.close(r)\n"
            "p = subprocess.run([sys.executable, '-m', 'granular_transport', 'methods'], stdout=w,"
            " stderr=subprocess.PIPE, text=True)\n"
            "print(p.returncode); print(repr(p.stderr))\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=REPO)
    assert proc.returncode == 0, proc.stderr
    status, stderr_repr = proc.stdout.splitlines()
    assert status == "0" and stderr_repr == "''"


def test_closed_stdout_in_process_returns_zero(fake):
    class Closed(io.StringIO):
        def write(self, text):
            raise BrokenPipeError(32, "Broken pipe")

    err = io.StringIO()
    assert cli.main(["methods"], stdout=Closed(), stderr=err) == 0
    assert err.getvalue() == ""


def test_library_value_error_is_one_line(monkeypatch, tmp_path):
    """An option the method does not use: the library's ValueError becomes one line, status 2."""
    def transport(alpha, **kw):
        if "hcs_nonlinear" in kw:
            raise ValueError("hcs_nonlinear is not used by method 'radial' (its cooling state comes from\n"
                             "the moment equations); leave it out")
        raise AssertionError("the fake expects hcs_nonlinear")

    monkeypatch.setattr(table_mod, "_call_transport", transport)
    target = tmp_path / "t.csv"
    status, out, err = run(["table", "--alpha", "0.5", "--method", "radial", "--hcs-linear", "-o", str(target)])
    _assert_usage_error(status, out, err, "hcs_nonlinear is not used by method 'radial' (its cooling state "
                                          "comes from the moment equations); leave it out")
    assert not target.exists()


def test_hcs_nonlinear_passed_only_when_hcs_linear_given(fake):
    """Without --hcs-linear the table leaves the method's own cooling-state choice (no keyword)."""
    for method in ("first-sonine", "sonine"):
        fake.calls.clear()
        assert run(["table", "--alpha", "0.5", "--method", method, "--columns", "alpha,eta"])[0] == 0
        kw = [c for c in fake.calls if c[0] == "transport"][0][1]
        assert "hcs_nonlinear" not in kw
    fake.calls.clear()
    assert run(["table", "--alpha", "0.5", "--columns", "alpha,eta", "--hcs-linear", "--method", "sonine"])[0] == 0
    assert fake.calls[0][1]["hcs_nonlinear"] is False


def test_memory_error_is_one_line(monkeypatch, tmp_path):
    """hcs rows over 1e6 alpha at high order ran out of memory with a traceback."""
    def hcs(alpha, **kw):
        raise MemoryError()

    monkeypatch.setattr(table_mod, "_call_hcs", hcs)
    target = tmp_path / "t.csv"
    status, out, err = run(["table", "--alpha", "0:1:0.00000125", "--columns", "alpha,a2", "--hcs-order", "40",
                            "--method", "sonine", "-o", str(target)])
    _assert_usage_error(status, out, err, "not enough memory for 'table' over 800001 alpha value(s) at HCS order 40",
                        "use fewer alpha values or a lower order")
    assert not target.exists()


# --------------------------------------------------------------------------------------------
# the command line: granular-transport dsmc --transport
# --------------------------------------------------------------------------------------------
CLI_RUN = ["dsmc", "--alpha", "0.8", "--dim", "2", "--transport", "--particles", "200", "--collisions", "300",
           "--replicas", "2", "--seed", "4", "--workers", "1"]


def test_cli_transport_is_the_api_run_with_a_progress_bar():
    """``dsmc --transport`` prints the numbers of dsmc.transport with the same arguments (the same
    seed: the same chain, so equal to the last bit), their error bars, windows and tails, and shows
    a progress bar on a terminal; the short run's not-converged warning goes to stderr as one line."""
    pytest.importorskip("numba")
    from granular_transport import dsmc
    tty = TTY()
    status, out, err = run(CLI_RUN + ["--format", "json"], stderr=tty)
    assert status == 0, err
    got = json.loads(out)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", granular_transport.NotConvergedWarning)
        r = dsmc.transport(0.8, 2, particles=200, collisions=300, replicas=2, seed=4, workers=1)
    res = got["result"]
    for c in ("eta", "kappa", "mu", "a2", "zeta"):
        assert res[c] == getattr(r, c) and res[c + "_err"] == getattr(r, c + "_err"), c
    assert got["metadata"]["seed"] == 4 and got["metadata"]["method"] == "dsmc-green-kubo"
    bar = tty.getvalue()
    assert "\r" in bar and "100.0%" in bar, bar
    assert all(line.startswith("granular-transport") for line in bar.replace("\r", "\n").splitlines()
               if "warning" in line)
    status, text, _ = run(CLI_RUN)
    assert status == 0
    for key in ("eta", "eta_err", "kappa", "kappa_err", "mu", "mu_err", "window", "tail"):
        assert any(line.split()[0].startswith(key) for line in text.splitlines() if line and line[0] != "#"), key


@pytest.mark.parametrize("extra,word", [(["--step", "0.1"], "--step"), (["--backend", "numpy"], "--backend"),
                                        (["--replicas", "1"], "replicas"), (["--particles", "1"], "--particles")])
def test_cli_transport_bad_input_is_one_line_and_status_2(extra, word):
    pytest.importorskip("numba")
    argv = list(CLI_RUN)
    for flag in ("--replicas", "--particles"):
        if flag in extra:
            k = argv.index(flag)
            del argv[k:k + 2]
    status, out, err = run(argv + extra)
    assert status == 2 and out == "", (status, out, err)
    assert err.count("\n") == 1 and err.startswith("granular-transport") and word in err and "Traceback" not in err, err


def test_cli_transport_interrupt_leaves_no_output_file(tmp_path, monkeypatch):
    """Ctrl-C during the run: status 130, one line, and --output neither created nor touched."""
    pytest.importorskip("numba")
    from granular_transport import dsmc

    def interrupted(*args, progress=None, **kw):
        if progress is not None:
            progress(0.5)
        raise KeyboardInterrupt

    monkeypatch.setattr(dsmc, "transport", interrupted)
    new = tmp_path / "new.json"
    status, out, err = run(CLI_RUN + ["--format", "json", "-o", str(new)])
    assert (status, out, err) == (130, "", "granular-transport: interrupted\n") and not new.exists()
    old = tmp_path / "old.json"
    old.write_text("kept\n")
    status, _, _ = run(CLI_RUN + ["-o", str(old)])
    assert status == 130 and old.read_text() == "kept\n"
    assert os.listdir(tmp_path) == ["old.json"]  # no temporary file left behind either
