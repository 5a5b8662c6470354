r"""The shipped, certified representation of the converged (radial) solution, evaluated with numpy.

For d = 2 and 3 and :math:`\alpha \in [0, 1]` each quantity q of the radial solver
(:mod:`granular_transport.ce.radial`, :mod:`granular_transport.cooling_state.radial`) at the
resolution level of the data file is represented as

.. math::
    q(\alpha) = q_1 + f_q(\alpha) \sum_{k=0}^{n_q} c_{q,k}\, T_k(2\alpha - 1),

with :math:`f_q` = 1, :math:`1-\alpha` or :math:`1-\alpha^2` (the exact zero of the quantity at
:math:`\alpha = 1`) and :math:`q_1` the solver's own value at :math:`\alpha = 1` (zero but for its
discretisation error) where :math:`f_q \ne 1`.  The coefficients interpolate the solver at
Chebyshev points of the first kind; the certificate is the largest deviation from fresh solves at
about 2000 other alpha values per dimension (``docs/accuracy.md``, "The converged default").

The error returned with a value is the certificate of the alpha bin (the largest deviation found in
the bin) plus the largest error estimate of the solver itself in that bin.

The data file ``granular_transport/data/converged.json`` is written by ``scripts/make_converged.py``;
a missing, truncated or foreign file raises :class:`ConvergedDataError` naming the file and the
command that regenerates it.
"""
import json
import os
from functools import lru_cache

import numpy as np

#: The data file and how it is made.
DATA_FILE = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "data", "converged.json")
REGENERATE = "python scripts/make_converged.py solve && python scripts/make_converged.py fit"
#: Format of the data file this module reads.
FORMAT = 1
#: Quantities of the representation, in column order.
QUANTITIES = ("eta", "kappa", "mu", "zeta", "a2", "a3", "tail_slope")
#: Rows of the Chebyshev basis evaluated at a time (bounds the temporary memory, keeps it in cache).
CHUNK = 8192
#: Up to this many alpha values the basis is built in Python floats (a scalar call costs microseconds).
SMALL = 8


class ConvergedDataError(RuntimeError):
    """The shipped data file of the converged representation is missing, truncated or foreign."""


def _fail(problem):
    raise ConvergedDataError(f"{DATA_FILE}: {problem}; regenerate it with `{REGENERATE}`")


class Representation:
    """The series of one dimension as arrays: ``C`` (degree + 1, Q), offsets, factor kinds, error bins."""

    def __init__(self, dim, entry, meta):
        self.dim = dim
        qs = entry["quantities"]
        missing = [q for q in QUANTITIES if q not in qs]
        if missing:
            _fail(f"d = {dim} lacks {', '.join(missing)}")
        deg = max(len(qs[q]["coef"]) for q in QUANTITIES)
        self.C = np.zeros((deg, len(QUANTITIES)))
        for j, q in enumerate(QUANTITIES):
            c = np.asarray(qs[q]["coef"], dtype=float)
            self.C[:c.size, j] = c
        self.offset = np.array([qs[q]["offset"] for q in QUANTITIES], dtype=float)
        self.factor = tuple(qs[q]["factor"] for q in QUANTITIES)
        self.degree = {q: len(qs[q]["coef"]) - 1 for q in QUANTITIES}
        cert = np.array([qs[q]["certificate"]["bins_abs"] for q in QUANTITIES], dtype=float).T
        solver = np.array([qs[q]["solver_err_bins"] for q in QUANTITIES], dtype=float).T
        self.bins = cert.shape[0]
        self.certificate_bins, self.solver_bins = cert, solver
        self.err_bins = cert + solver  # (bins, Q)
        self.certificate = {q: dict(qs[q]["certificate"]) for q in QUANTITIES}
        self.level = meta["parameters"]["level"]
        self.tail_c = float(meta["parameters"]["tail_c"])
        dist = entry["distribution"]
        self.theta_coef = np.asarray(dist["coef"], dtype=float)  # (M, nodes): theta_q(alpha) series
        self.cmax = float(dist["cmax"])
        self.distribution_certificate = dict(dist["certificate"])
        self._plans = {}  # names -> cached rows for evaluate_scalar
        if not (np.all(np.isfinite(self.C)) and np.all(np.isfinite(self.err_bins))):
            _fail(f"non-finite coefficients for d = {dim}")

    def columns(self, names):
        return [QUANTITIES.index(q) for q in names]

    def evaluate_scalar(self, alpha, names):
        """(values, errors) as lists of Python floats at one Python float ``alpha`` in [0, 1].

        Pure Python on cached rows (a scalar call costs microseconds); :meth:`evaluate` uses it for
        batches of at most ``SMALL`` values; larger batches sum the same series in another order
        (equal to about 1e-15 relative).
        """
        plan = self._plans.get(names)
        if plan is None:
            cols = self.columns(names)
            K = max(self.degree[q] for q in names) + 1
            plan = (K, [self.C[:K, j].tolist() for j in cols], [self.factor[j] for j in cols],
                    [float(self.offset[j]) for j in cols], [self.err_bins[:, j].tolist() for j in cols])
            self._plans[names] = plan
        K, rows, kinds, offsets, err_cols = plan
        t2 = 4.0 * alpha - 2.0
        b = [1.0, 0.5 * t2]
        for _ in range(2, K):
            b.append(t2 * b[-1] - b[-2])
        fac = {"1": 1.0, "1-alpha": 1.0 - alpha, "1-alpha^2": 1.0 - alpha * alpha}
        vals = [off + fac[kind] * sum(c * x for c, x in zip(row, b)) for row, kind, off in zip(rows, kinds, offsets)]
        i = min(int(alpha * self.bins), self.bins - 1)
        return vals, [e[i] for e in err_cols]

    def evaluate(self, alpha, names=QUANTITIES):
        """(values, errors): arrays (len(names), n) at the flat float array ``alpha``."""
        names = tuple(names)
        n = alpha.size
        if n <= SMALL:  # Python floats (evaluate_scalar): no per-degree numpy calls on tiny arrays
            pairs = [self.evaluate_scalar(a, names) for a in alpha.tolist()]
            return (np.array([v for v, _ in pairs]).T.reshape(len(names), n),
                    np.array([e for _, e in pairs]).T.reshape(len(names), n))
        cols = self.columns(names)
        K = max(self.degree[q] for q in names) + 1
        CT = np.ascontiguousarray(self.C[:K, cols].T)  # (Q, K)
        vals = np.empty((len(cols), n))
        B = np.empty((K, min(n, CHUNK)))
        for s in range(0, n, CHUNK):
            a = alpha[s:s + CHUNK]
            m = a.size
            Bm = B[:, :m]
            t2 = np.multiply(a, 4.0, out=Bm[min(1, K - 1)])
            t2 -= 2.0
            if K > 2:
                t2 = t2.copy()
            Bm[0] = 1.0
            if K > 1:
                Bm[1] *= 0.5
            for k in range(2, K):
                np.multiply(t2, Bm[k - 1], out=Bm[k])
                Bm[k] -= Bm[k - 2]
            np.matmul(CT, Bm, out=vals[:, s:s + m])
        for i, j in enumerate(cols):
            kind = self.factor[j]
            if kind == "1-alpha":
                vals[i] *= 1.0 - alpha
            elif kind == "1-alpha^2":
                vals[i] *= 1.0 - alpha * alpha
            if self.offset[j]:
                vals[i] += self.offset[j]
        idx = np.multiply(alpha, self.bins).astype(np.intp)  # alpha = 1 -> bins, clipped to the last bin
        errs = np.empty_like(vals)
        for i, j in enumerate(cols):
            np.take(self.err_bins[:, j], idx, out=errs[i], mode="clip")
        return vals, errs

    def distribution(self, alpha):
        """The HCS distribution at the flat float array ``alpha``: a callable c -> (n, c.size)
        (:class:`granular_transport.cooling_state.radial.LogDensity`)."""
        from granular_transport.cooling_state.radial import LogDensity

        return LogDensity(np.polynomial.chebyshev.chebval(2.0 * alpha - 1.0, self.theta_coef.T).T, self.cmax)


@lru_cache(maxsize=None)
def data():
    """The parsed data file (dict), checked for format; :class:`ConvergedDataError` otherwise."""
    try:
        with open(DATA_FILE, encoding="utf-8") as fh:
            raw = json.load(fh)
    except FileNotFoundError:
        _fail("missing")
    except (OSError, ValueError) as exc:
        _fail(f"unreadable or truncated ({exc.__class__.__name__}: {exc})")
    if not isinstance(raw, dict) or raw.get("format") != FORMAT:
        _fail(f"format {raw.get('format') if isinstance(raw, dict) else '?'} is not the format {FORMAT} "
              "this version reads")
    if set(raw.get("dims", {})) != {"2", "3"}:
        _fail("it must hold d = 2 and d = 3")
    return raw


@lru_cache(maxsize=None)
def representation(dim):
    """The :class:`Representation` of dimension ``dim`` (2 or 3)."""
    raw = data()
    try:
        return Representation(dim, raw["dims"][str(dim)], raw)
    except (KeyError, TypeError, ValueError) as exc:
        _fail(f"malformed entry for d = {dim} ({exc.__class__.__name__}: {exc})")


def version():
    """A one-line description of the data: generator, level, nodes, date, package version."""
    raw = data()
    p = raw["parameters"]
    return (f"{raw['generated_by']} (radial level {p['level']}, {p['nodes']} Chebyshev nodes, "
            f"{raw['date']}, package {raw['package_version']})")


def evaluate(alpha, dim, names=QUANTITIES):
    """Values and error bounds of ``names`` at alpha (flat float array): two dicts of arrays."""
    vals, errs = representation(dim).evaluate(np.asarray(alpha, dtype=float).ravel(), names)
    return dict(zip(names, vals)), dict(zip(names, errs))


def chebyshev_expression(coef, factor="1", offset=0.0):
    """``offset + f(alpha) sum_k coef[k] T_k(2 alpha - 1)`` as a sympy expression in the symbol ``alpha``.

    Float coefficients with 17 digits times unevaluated ``chebyshevt(k, 2*alpha - 1)`` (expanding
    them into powers of alpha would lose digits); ``factor`` is one of ``"1"``, ``"1-alpha"``,
    ``"1-alpha^2"`` (the f of the module docstring).
    """
    import sympy

    a = sympy.Symbol("alpha")
    t = 2 * a - 1
    s = sympy.Add(*[sympy.Float(repr(float(x)), 17) * sympy.chebyshevt(k, t, evaluate=False)
                    for k, x in enumerate(coef)])
    fac = {"1": 1, "1-alpha": 1 - a, "1-alpha^2": 1 - a ** 2}[factor]
    off = float(offset)
    return sympy.Float(repr(off), 17) + fac * s if off else fac * s


def sympy_expression(quantity, dim):
    """The series of ``quantity`` as a sympy expression in the symbol ``alpha``
    (:func:`chebyshev_expression`).  Evaluate with ``expr.evalf(30, subs={alpha: value})``:
    ``subs`` alone sums in 15-digit floats and loses digits to cancellation at high degree."""
    rep = representation(dim)
    j = QUANTITIES.index(quantity)
    return chebyshev_expression(rep.C[:rep.degree[quantity] + 1, j], rep.factor[j], rep.offset[j])
