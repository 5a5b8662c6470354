"""The shipped radial reference values still match the solver (a random subset, re-solved)."""
import importlib.util
import json
import os
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parent.parent
DATA = json.loads((REPO / "tests" / "data" / "radial_reference.json").read_text())


def _script():
    spec = importlib.util.spec_from_file_location("make_radial_reference", REPO / "scripts" / "make_radial_reference.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_alpha_sets_are_the_scripts():
    sets = _script().alpha_sets()
    assert sets == DATA["alpha_sets"]
    assert DATA["level"] == 4


@pytest.mark.slow
def test_random_subset_regenerates():
    seed = int(os.environ.get("GT_REFERENCE_SEED", np.random.SeedSequence().entropy % 2**32))
    print(f"reference subset seed {seed} (GT_REFERENCE_SEED to repeat)")
    rng = np.random.default_rng(seed)
    for dim in (2, 3):
        v = DATA["values"][str(dim)]
        idx = rng.choice(len(v["alpha"]), 2, replace=False)
        fresh = _script().solve([v["alpha"][i] for i in idx], dim, DATA["level"])
        for q in ("eta", "kappa", "mu", "zeta", "a2"):
            # fresh solves reproduce to ~1e-9, at most 1.5e-8 measured, across machines (BLAS kernels, condition up to
            # ~6e10); the bar 1e-7 is the accuracy promised for the converged values (docs/accuracy.md)
            np.testing.assert_allclose(fresh[q], np.array(v[q])[idx], rtol=1e-7, atol=1e-12, err_msg=(dim, q, seed))
