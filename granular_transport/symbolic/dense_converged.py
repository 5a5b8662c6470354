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
REGENERATE = ("python scripts/make_dense_converged.py solve --dim 2 && python scripts/make_dense_converged.py solve "
              "--dim 3 && python scripts/make_dense_converged.py fit")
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
    """Every response entry as one array: (names, C (entries, degree + 1), offsets, 1 - alpha and
    1 - alpha^2 factor masks, error bins (entries, bins)); the dilute entries from the dilute series."""
    from granular_transport.symbolic.converged import QUANTITIES, representation

    raw = data()
    ent = raw["dims"][str(dim)]
    dense = tuple(raw["entries"])
    rep = representation(dim)
    names = tuple(DILUTE) + dense
    deg = max(max(len(ent[k]["coef"]) for k in dense), rep.C.shape[0])
    C = np.zeros((len(names), deg))
    offset = np.zeros(len(names))
    kinds = []
    err = []
    for i, k in enumerate(names):
        if k in DILUTE:
            j = QUANTITIES.index(DILUTE[k])
            C[i, :rep.C.shape[0]] = rep.C[:, j]
            offset[i] = rep.offset[j]
            kinds.append(rep.factor[j])
            err.append(np.asarray(rep.err_bins[:, j]))
        else:
            C[i, :len(ent[k]["coef"])] = ent[k]["coef"]
            kinds.append("1")
            # the certificate over all alpha (the check points are a few per bin, so a per-bin maximum
            # could miss the largest deviation between them) plus the solver's error envelope of the bin
            err.append(ent[k]["certificate"]["max_abs"] + np.asarray(ent[k]["solver_err_bins"]))
    if len({e.size for e in err}) != 1:
        raise DenseDataError(f"{DATA_FILE}: its alpha bins differ from those of the dilute series; regenerate it")
    kinds = np.array(kinds)
    return names, C, offset, kinds == "1-alpha", kinds == "1-alpha^2", np.array(err)


def version():
    """One line: generator, level, nodes, date, package version."""
    raw = data()
    p = raw["parameters"]
    return (f"{raw['generated_by']} (radial level {p['level']}, {p['nodes']} Chebyshev nodes, {raw['date']}, "
            f"package {raw['package_version']})")


def response(alpha, dim):
    """The converged dense response at the flat float array ``alpha``: (values, errors) dicts of arrays.

    The entries of :data:`DILUTE` are the dilute converged series (the values of
    :func:`granular_transport.symbolic.converged.evaluate`, to rounding), the others this module's
    series; all are summed in one matrix product.  Errors: the bound of the alpha bin.
    """
    alpha = np.asarray(alpha, dtype=float).ravel()
    names, C, offset, f1, f2, err = _tables(dim)
    # T_k(t) = cos(k arccos t): one vectorised call (round-off ~ k eps, below 1e-13 at these degrees)
    T = np.cos(np.arange(C.shape[1])[:, None] * np.arccos(np.clip(2.0 * alpha - 1.0, -1.0, 1.0))[None, :])
    V = C @ T  # (len(names), n)
    V[f1] *= 1.0 - alpha
    V[f2] *= 1.0 - alpha * alpha
    V += offset[:, None]
    idx = np.minimum((alpha * err.shape[1]).astype(np.intp), err.shape[1] - 1)
    E = err[:, idx]
    return dict(zip(names, V)), dict(zip(names, E))
