"""Shipped exact closed-form data (named methods): regeneration, agreement with the float engine."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from granular_transport.symbolic.shipped import DATA_FILE, evaluate, vectorized
from granular_transport.ce.sonine import named_method_engine

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "scripts"))


def test_regenerating_first_sonine_values_reproduces_shipped_data():
    import make_named_method_data as gen
    from granular_transport.symbolic.closed_forms import closed_form

    with open(DATA_FILE) as fh:
        shipped = json.load(fh)
    for dim in (2, 3):
        for q in ("eta", "kappa", "mu", "zeta", "a2"):
            fresh = gen.rational_entry(closed_form(q, "first-sonine", dim))
            assert shipped["methods"]["first-sonine"][str(dim)][q] == fresh, (dim, q)


def test_regenerating_the_whole_file_reproduces_shipped_data():
    out = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "make_named_method_data.py"), "--check"],
                         capture_output=True, text=True, timeout=1200)
    assert out.returncode == 0, out.stdout + out.stderr


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("method", ["first-sonine", "modified-sonine"])
def test_data_path_equals_float_engine(method, dim):
    al = np.linspace(0, 1, 301)
    fast = evaluate(al, method, dim)
    eng, a_full, zeta = named_method_engine(al, dim, method, ("eta", "kappa", "mu"))
    for q in ("eta", "kappa", "mu"):
        assert np.allclose(fast[q], eng[q], rtol=1e-12, atol=1e-14), q
    assert np.allclose(fast["zeta"], zeta, rtol=1e-12, atol=1e-15)
    assert np.allclose(fast["a2"], a_full[:, 2], rtol=1e-12, atol=1e-15)


def test_vectorized_function():
    f = vectorized("kappa", "modified-sonine", 2)
    assert f(1.0) == pytest.approx(1.0, abs=1e-14) and isinstance(f(0.3), float)
    al = np.array([[0.1, 0.5], [0.9, 1.0]])
    assert f(al).shape == (2, 2)
    with pytest.raises(ValueError, match="alpha"):
        f(1.5)
    with pytest.raises(ValueError, match="quantity"):
        vectorized("viscosity")
