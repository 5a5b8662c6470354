r"""The shipped dense (Enskog) response of the converged solution: series in alpha with certificates.

``granular_transport/data/dense_converged.json``, written by ``scripts/make_dense_converged.py``,
holds for d = 2 and 3 the Chebyshev series in :math:`t = 2\alpha - 1` of the response entries of
:mod:`granular_transport.enskog.response` that the dilute converged series
(:mod:`granular_transport.symbolic.converged`) do not already give, each with its certificate (the
largest deviation from fresh radial solves at check alpha values, also per alpha bin) and the
envelope of the radial solver's own error estimate per bin.  :func:`response` returns the whole
response (dilute entries from the dilute series) with the error bound: the certificate over all
alpha (the check points are a few per bin) + the solver envelope of the alpha bin.
"""
import json
import os
from functools import lru_cache

import numpy as np

DATA_FILE = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "data", "dense_converged.json")
REGENERATE = "python scripts/make_dense_converged.py solve --dim 2 && ... --dim 3 && python scripts/make_dense_converged.py fit"
FORMAT = 1
#: Response entries taken from the dilute converged series: response name -> dilute quantity.
DILUTE = {"zeta": "zeta", "a2": "a2", "kappa0": "kappa", "mu0": "mu", "eta0": "eta"}


class DenseDataError(RuntimeError):
    """The shipped dense data file is missing, truncated or of another format."""


@lru_cache(maxsize=None)
def data():
    """The parsed data file, checked for its format and dimensions."""
    try:
        with open(DATA_FILE, encoding="utf-8") as fh:
            raw = json.load(fh)
    except FileNotFoundError:
        raise DenseDataError(f"{DATA_FILE}: missing; regenerate it with `{REGENERATE}`") from None
    except (OSError, ValueError) as exc:
        raise DenseDataError(f"{DATA_FILE}: unreadable ({exc}); regenerate it with `{REGENERATE}`") from None
    if not isinstance(raw, dict) or raw.get("format") != FORMAT or set(raw.get("dims", {})) != {"2", "3"}:
        raise DenseDataError(f"{DATA_FILE}: not format {FORMAT} with d = 2 and 3; regenerate it with `{REGENERATE}`")
    return raw


@lru_cache(maxsize=None)
def _tables(dim):
    raw = data()
    ent = raw["dims"][str(dim)]
    names = tuple(raw["entries"])
    deg = max(len(ent[k]["coef"]) for k in names)
    C = np.zeros((len(names), deg))
    for i, k in enumerate(names):
        C[i, :len(ent[k]["coef"])] = ent[k]["coef"]
    # the certificate over all alpha (the check points are a few per bin, so a per-bin maximum could
    # miss the largest deviation between them) plus the solver's error envelope of the bin
    err = np.array([ent[k]["certificate"]["max_abs"] + np.asarray(ent[k]["solver_err_bins"]) for k in names])
    return names, C, err


def version():
    """One line: generator, level, nodes, date, package version."""
    raw = data()
    p = raw["parameters"]
    return (f"{raw['generated_by']} (radial level {p['level']}, {p['nodes']} Chebyshev nodes, {raw['date']}, "
            f"package {raw['package_version']})")


def response(alpha, dim):
    """The converged dense response at the flat float array ``alpha``: (values, errors) dicts of arrays.

    Entries of :data:`DILUTE` come from :func:`granular_transport.symbolic.converged.evaluate`; the
    others from this module's series, with the error bound of their alpha bin.
    """
    from granular_transport.symbolic.converged import evaluate

    alpha = np.asarray(alpha, dtype=float).ravel()
    dv, de = evaluate(alpha, dim, tuple(DILUTE.values()))
    vals = {k: dv[q] for k, q in DILUTE.items()}
    errs = {k: de[q] for k, q in DILUTE.items()}
    names, C, err = _tables(dim)
    V = C @ np.polynomial.chebyshev.chebvander(2.0 * alpha - 1.0, C.shape[1] - 1).T  # (len(names), n)
    idx = np.minimum((alpha * err.shape[1]).astype(np.intp), err.shape[1] - 1)
    for i, k in enumerate(names):
        vals[k] = V[i]
        errs[k] = err[i, idx]
    return vals, errs
