"""Tables of reduced transport coefficients: the computation.

:func:`table` evaluates the requested columns over an array of restitution coefficients and
returns a :class:`Table`; :func:`convergence` tabulates one quantity order by order.  Only the
solvers that the requested columns need are run: a table of ``alpha, a2, a3, zeta`` calls
:func:`granular_transport.hcs` alone, and the transport solver runs only when a column of
``eta, kappa, mu`` (or their error estimates) is asked for.

Every table carries its metadata (method, Sonine orders, weight, dimension, reduced units,
package version) in :attr:`Table.metadata`, and every export writes it out: as comment lines in
text, LaTeX and (on request) CSV, and as the ``"metadata"`` object in JSON.  The output
formats themselves live in :mod:`granular_transport.io.formats`; :class:`Table` holds the
columns and delegates its ``to_*`` methods there.

All numbers are in the reduced units of ``docs/theory.md``:
eta* = eta/eta0, kappa* = kappa/kappa0, mu* = n mu/(T kappa0), zeta* = zeta/nu0, nu0 = n T/eta0.
"""
import warnings

import numpy as np

from granular_transport import solvers
from granular_transport import validate as _validate
from granular_transport.io import formats
from granular_transport.io.formats import SONINE_COLUMN, SONINE_ERR_COLUMN
from granular_transport.results import NotConvergedWarning

#: The methods known to the table and the command line (see :func:`granular_transport.methods`).
METHODS = solvers.names("transport")

#: Columns of a table when ``columns`` is not given.
DEFAULT_COLUMNS = ("alpha", "a2", "zeta", "eta", "kappa", "mu")

#: Error-estimate columns added to the default columns for ``method="sonine"``.
DEFAULT_ERROR_COLUMNS = ("eta_err", "kappa_err", "mu_err")

#: Columns computed by :func:`granular_transport.hcs` (plus ``a3``, ``a4``, ... up to the HCS order).
HCS_COLUMNS = ("a2", "zeta", "a2_err", "zeta_err", "hcs_converged")

#: Columns computed by :func:`granular_transport.transport`.
TRANSPORT_COLUMNS = ("eta", "kappa", "mu", "eta_err", "kappa_err", "mu_err", "converged")

#: Transport quantities that can be restricted with ``quantities=``.
TRANSPORT_QUANTITIES = ("eta", "kappa", "mu")

#: One-line statement of the reduced units, stored in every table's metadata.
UNITS = (
    "reduced: eta*=eta/eta0, kappa*=kappa/kappa0, mu*=n*mu/(T*kappa0), zeta*=zeta/nu0, "
    "nu0=n*T/eta0, eta0=((d+2)/8)*Gamma(d/2)*pi^(-(d-1)/2)*sigma^(1-d)*sqrt(m*T), "
    "kappa0=d(d+2)/(2(d-1))*eta0/m, T an energy; a_k are Sonine coefficients of the HCS"
)


def _version():
    from granular_transport.version import __version__

    return __version__


# --------------------------------------------------------------------------------------------
# Solver calls (kept behind two small functions so that the imports stay lazy)
# --------------------------------------------------------------------------------------------
def _call_hcs(alpha, **kwargs):
    from granular_transport.api import hcs

    return hcs(alpha, **kwargs)


def _call_transport(alpha, **kwargs):
    from granular_transport.api import transport

    return transport(alpha, **kwargs)


def _default_hcs_order():
    """HCS order K that ``transport(method='sonine')`` uses by default."""
    try:
        from granular_transport.solvers.sonine import DEFAULT_HCS_ORDER
    except ImportError:  # pragma: no cover - transport module not available
        return 4
    return DEFAULT_HCS_ORDER


def _hcs_kwargs(method, dim, hcs_order, hcs_nonlinear, level=None):
    """Arguments of :func:`hcs` giving the cooling state that ``transport(method=...)`` uses."""
    if method == "sonine":
        order = _default_hcs_order() if hcs_order is None else hcs_order
        return {"dim": dim, "method": "sonine", "order": order,
                "nonlinear": True if hcs_nonlinear is None else hcs_nonlinear}
    if method == "radial":  # the Sonine-free HCS (a2, a3 from the moments)
        return {"dim": dim, "method": "radial", **({"level": level} if level is not None else {})}
    if method == "converged":  # the shipped radial series (a2, a3 from the moments)
        return {"dim": dim, "method": "converged"}
    # first and modified Sonine: linear first-Sonine a2 (docs/theory.md, "Homogeneous cooling state" and "First Sonine approximation")
    return {"dim": dim, "method": "sonine", "order": 2, "nonlinear": False}


def _transport_kwargs(method, dim, order, hcs_order, weight, hcs_nonlinear, tol, quantities, level=None):
    """Arguments of :func:`transport`: only those given (None leaves the method's own; with ``tol`` the
    method is None unless the caller named one, and :func:`transport` refuses a method or options
    together with ``tol``)."""
    kwargs = {"dim": dim}
    for key, value in (("method", method), ("level", level), ("hcs_nonlinear", hcs_nonlinear), ("order", order),
                       ("hcs_order", hcs_order), ("weight", weight), ("tol", tol), ("quantities", quantities)):
        if value is not None:
            kwargs[key] = value
    return kwargs


def _base(name):
    return name[:-4] if name.endswith("_err") else name


def _check_columns(columns, method):
    """Return the column names as a tuple after checking each is known."""
    if columns is None:
        cols = DEFAULT_COLUMNS + (DEFAULT_ERROR_COLUMNS if method in ("converged", "sonine", "radial") else ())
        return tuple(cols)
    if isinstance(columns, str):
        columns = [c.strip() for c in columns.split(",") if c.strip()]
    cols = tuple(columns)
    if not cols:
        raise ValueError("columns must name at least one column")
    allowed = ("alpha",) + HCS_COLUMNS + TRANSPORT_COLUMNS
    for c in cols:
        if not isinstance(c, str) or not (c in allowed or SONINE_COLUMN.match(c) or SONINE_ERR_COLUMN.match(c)):
            raise ValueError(
                f"columns: unknown column {c!r}; allowed are {', '.join(allowed)} and a3, a4, ... "
                "(Sonine coefficients up to the HCS order) with their errors a3_err, a4_err, ..."
            )
    if len(set(cols)) != len(cols):
        dup = [c for c in cols if cols.count(c) > 1][0]
        raise ValueError(f"columns: {dup!r} is listed twice")
    return cols


def _check_quantities(quantities):
    if quantities is None:
        return None
    if isinstance(quantities, str):
        quantities = [q.strip() for q in quantities.split(",") if q.strip()]
    quantities = tuple(quantities)
    if not quantities:
        raise ValueError(f"quantities must name at least one of {', '.join(TRANSPORT_QUANTITIES)}")
    for q in quantities:
        _validate.check_choice(q, "quantities", TRANSPORT_QUANTITIES)
    return quantities


def _flat(value, n):
    """``value`` (scalar or array of n entries) as a 1-D array of length n."""
    arr = np.asarray(value)
    return arr.reshape(n) if arr.size == n else np.broadcast_to(arr, (n,)).copy()


def _column_from(result, name, n, kind):
    """Extract column ``name`` (flattened, length n) from an HCS or transport result."""
    if name == "alpha":
        return np.asarray(_flat(result.alpha, n), dtype=float)
    if name == "hcs_converged" or (name == "converged" and kind == "transport"):
        return _flat(result.converged, n).astype(bool)
    m = SONINE_COLUMN.match(name) or SONINE_ERR_COLUMN.match(name)
    if m and kind == "hcs" and not (name == "a2_err" and not hasattr(result, "coefficients_err")):
        k = int(m.group(1))
        attr = "coefficients_err" if name.endswith("_err") else "coefficients"
        coeffs = np.asarray(getattr(result, attr), dtype=float).reshape(n, -1)
        if k - 2 >= coeffs.shape[1]:
            raise ValueError(
                f"columns: {name} needs an HCS order of at least {k}; this table's HCS order gives "
                f"a2..a{coeffs.shape[1] + 1} (raise hcs_order)"
            )
        return coeffs[:, k - 2].copy()
    return np.asarray(_flat(getattr(result, name), n), dtype=float)


def _merge_metadata(base, dim, method, columns, extra):
    """Table metadata: the solver's metadata, completed by the table's own arguments."""
    meta = {"package": "granular_transport", "version": _version(), "dim": dim, "method": method}
    for key, value in (base or {}).items():
        if key not in meta:
            meta[key] = value
        elif key == "method" and value != method:
            meta["solver_method"] = value  # e.g. the order selection of transport(tol=...)
    for key, value in extra.items():
        if value is not None:
            meta.setdefault(key, value)
    meta["units"] = UNITS  # one statement for every column (the solvers' own is per quantity)
    meta["columns"] = list(columns)
    return meta


def table(alpha, dim=3, method=None, columns=None, order=None, hcs_order=None, weight=None,
          hcs_nonlinear=None, tol=None, quantities=None, progress=None, level=None):
    """Tabulate reduced HCS and transport coefficients over restitution coefficients ``alpha``.

    Parameters
    ----------
    alpha : float or array_like
        Normal restitution coefficient(s) [-] in [0, 1]; any array shape.  The table has one
        row per element (in C order); column arrays keep the shape of ``alpha``.
    dim : {2, 3}
        Dimension: 3 for hard spheres, 2 for hard disks.
    method : {"sonine", "first-sonine", "modified-sonine", "radial"}
        Approximation used for the transport coefficients, see :func:`granular_transport.methods`.
    columns : sequence of str or str, optional
        Column names (or one comma-separated string).  Allowed: ``alpha``, ``a2``, ``a3``, ...
        (HCS Sonine coefficients up to the HCS order) and their errors ``a2_err``, ``a3_err``, ...,
        ``zeta``, ``zeta_err``,
        ``hcs_converged``, ``eta``, ``kappa``, ``mu``, ``eta_err``, ``kappa_err``, ``mu_err``,
        ``converged``.  Default: ``alpha, a2, zeta, eta, kappa, mu``, plus
        ``eta_err, kappa_err, mu_err`` for ``method="sonine"``.
    order : int, optional
        Sonine order N of the transport solution (``method="sonine"``); solver default if None.
    level : int, optional
        Resolution level of ``method="radial"`` (1..4); solver default if None.
    hcs_order : int, optional
        Sonine order K of the cooling state (a_2..a_K); solver default if None.
    weight : str, optional
        Weight of the trial functions in the ``sonine`` method (e.g. ``"maxwellian"``);
        solver default if None.
    hcs_nonlinear : bool, optional
        Keep the terms quadratic in the a_k when solving for the cooling state; None (default)
        leaves the method's own choice (nonlinear for ``sonine``, linear for the first and
        modified Sonine methods) and passes nothing to the solver.
    tol : float, optional
        Target accuracy passed to :func:`granular_transport.transport`.
    quantities : sequence of str or str, optional
        Subset of ``eta, kappa, mu`` for the transport solver to compute.  If None, the subset
        that the requested columns need.
    progress : callable, optional
        ``progress(done, total)`` is called after each block of rows; the rows are then computed
        in blocks (a vectorised call equals the loop of scalar calls, so the values are the same).

    Returns
    -------
    Table
        The columns, in the order requested, and :attr:`Table.metadata`.

    Raises
    ------
    ValueError
        For an unknown column or method, or a bad value of any parameter.

    Examples
    --------
    >>> import granular_transport as gt
    >>> t = gt.table([0.5, 0.9], method="first-sonine", columns="alpha,a2,eta")
    >>> print(t.to_csv())                                       # doctest: +SKIP
    """
    alpha_arr = _validate.check_alpha(alpha)
    dim = _validate.check_dim(dim)
    method_given = method is not None
    method = _validate.check_choice("converged" if method is None else method, "method", METHODS)
    if hcs_nonlinear is not None:
        hcs_nonlinear = _validate.check_bool(hcs_nonlinear, "hcs_nonlinear")
    sonine_only = [name for name, value in (("order", order), ("hcs_order", hcs_order), ("weight", weight),
                                              ("hcs_nonlinear", hcs_nonlinear)) if value is not None]
    if method == "converged" and sonine_only and (method_given or tol is None):
        raise ValueError(f"{sonine_only[0]} is an option of method 'sonine', not of method {method!r}: pass "
                         "method='sonine'")
    if level is not None and method != "radial" and (method_given or tol is None):
        raise ValueError(f"level is an option of method 'radial', not of method {method!r}: pass method='radial'")
    cols = _check_columns(columns, method)
    quantities = _check_quantities(quantities)
    if progress is not None and not callable(progress):
        raise ValueError(f"progress must be a callable or None, got {progress!r}")

    transport_cols = [c for c in cols if c in TRANSPORT_COLUMNS]
    if quantities is not None:
        missing = [c for c in transport_cols if _base(c) in TRANSPORT_QUANTITIES and _base(c) not in quantities]
        if missing:
            raise ValueError(
                f"columns: {missing[0]!r} is not among the computed quantities {', '.join(quantities)}"
            )
    # a2 and zeta* (and their errors) are part of the named methods (zeta* linear in a2), so they
    # come from transport() there; for "sonine" the HCS solver alone gives them when no transport
    # column is requested.
    shared = {"a2", "zeta", "a2_err", "zeta_err"}
    need_transport = bool(transport_cols) or (method != "sonine" and any(c in shared for c in cols))
    from_transport = set(TRANSPORT_COLUMNS) | (shared if need_transport else set())
    hcs_cols = [c for c in cols if c != "alpha" and c not in from_transport]
    need_hcs = bool(hcs_cols)
    if need_transport and quantities is None:
        wanted = tuple(q for q in TRANSPORT_QUANTITIES if any(_base(c) == q for c in transport_cols))
        if not wanted:
            quantities = ("eta",)  # the cheapest; only a2 and zeta* are used
        elif len(wanted) < len(TRANSPORT_QUANTITIES):
            quantities = wanted

    hkw = _hcs_kwargs(method, dim, hcs_order, hcs_nonlinear, level)
    tkw = _transport_kwargs(method if (method_given or tol is None) else None, dim, order, hcs_order, weight,
                            hcs_nonlinear, tol, quantities, level)

    shape = alpha_arr.shape
    flat = alpha_arr.reshape(-1)
    n = flat.size
    if progress is None or n == 1:
        blocks = [slice(0, n)]
    else:
        nblocks = min(n, 100)
        if method == "radial":  # whole batches of the radial solver (which shares work within one)
            from granular_transport.ce.radial import BATCH

            nblocks = -(-n // BATCH)
        edges = np.linspace(0, n, nblocks + 1).round().astype(int)
        blocks = [slice(a, b) for a, b in zip(edges[:-1], edges[1:]) if b > a]

    parts = {c: [] for c in cols}
    meta_t = meta_h = None
    if progress is not None:
        progress(0, n)
    caught = []
    for block in blocks:
        arg = alpha if (n == 1 and not shape) else flat[block]
        m = block.stop - block.start
        if len(blocks) > 1:  # one summary warning instead of one per block
            with warnings.catch_warnings(record=True) as got:
                warnings.simplefilter("always", NotConvergedWarning)
                res_t = _call_transport(arg, **tkw) if need_transport else None
                res_h = _call_hcs(arg, **hkw) if need_hcs else None
            for w in got:
                if issubclass(w.category, NotConvergedWarning):
                    caught.append(w)
                else:
                    warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
        else:
            res_t = _call_transport(arg, **tkw) if need_transport else None
            res_h = _call_hcs(arg, **hkw) if need_hcs else None
        if res_t is not None and meta_t is None:
            meta_t = dict(getattr(res_t, "metadata", {}) or {})
        if res_h is not None and meta_h is None:
            meta_h = dict(getattr(res_h, "metadata", {}) or {})
        for c in cols:
            if c == "alpha":
                parts[c].append(np.asarray(flat[block], dtype=float))
            elif c in hcs_cols:
                parts[c].append(_column_from(res_h, c, m, "hcs"))
            else:
                parts[c].append(_column_from(res_t, c, m, "transport"))
        if progress is not None:
            progress(block.stop, n)

    if caught:
        more = f" [and {len(caught) - 1} similar warning(s) from other blocks of rows]" if len(caught) > 1 else ""
        warnings.warn(f"{caught[0].message}{more}", NotConvergedWarning, stacklevel=2)
    data = {c: (parts[c][0] if len(parts[c]) == 1 else np.concatenate(parts[c])).reshape(shape) for c in cols}
    extra = {"order": order, "hcs_order": hcs_order, "weight": weight, "hcs_nonlinear": hcs_nonlinear,
             "tol": tol, "quantities": list(quantities) if quantities else None}
    if meta_t is not None:
        base = meta_t
    elif meta_h is not None:
        # an HCS-only table: the solver's "order" is the HCS order K
        base = dict(meta_h)
        if "order" in base:
            base["hcs_order"] = base.pop("order")
        if "nonlinear" in base:
            base["hcs_nonlinear"] = base.pop("nonlinear")
        extra.pop("order")
    else:
        base = None
    meta = _merge_metadata(base, dim, method, cols, extra)
    if meta_t is not None and meta_h is not None:
        meta["hcs"] = meta_h
    meta["solvers"] = [s for s, used in (("transport", need_transport), ("hcs", need_hcs)) if used]
    return Table(cols, data, meta, shape=shape)


#: Highest Sonine order that :func:`convergence` accepts.
MAX_ORDER = 200


def _check_orders(orders, lo, hi, quantity, default):
    """``orders`` as a list of int in [lo, hi]; else a ValueError showing what was given."""
    if isinstance(orders, (str, bytes)):
        raise ValueError(f"orders must be a sequence of integers in [{lo}, {hi}], got the string {orders!r}")
    try:
        given = list(orders)
    except TypeError:
        raise ValueError(f"orders must be a sequence of integers in [{lo}, {hi}], got {orders!r}") from None
    if not given:
        raise ValueError(f"orders must contain at least one integer in [{lo}, {hi}]")
    checked = []
    for o in given:
        try:
            checked.append(_validate.check_int(o, "orders", lo, hi))
        except ValueError:
            shown = ", ".join(repr(v) for v in given[:8]) + (", ..." if len(given) > 8 else "")
            why = f" for {quantity} (the HCS order K must be at least {lo})" if lo > 2 else ""
            what = "the default orders" if default else "orders"
            raise ValueError(f"orders must be integers in [{lo}, {hi}]{why}; got {what} [{shown}]"
                             f" ({o!r} is not)") from None
    return checked


def convergence(alpha, quantity="eta", dim=3, orders=None, hcs_order=None, weight=None,
                hcs_nonlinear=True, progress=None):
    """Tabulate one quantity order by order in the Sonine expansion.

    Parameters
    ----------
    alpha : float or array_like
        Restitution coefficient(s) [-] in [0, 1].
    quantity : {"eta", "kappa", "mu", "zeta", "a2", "a3", ...}
        ``eta``, ``kappa``, ``mu``: the transport solver at Sonine order N = each of ``orders``
        (HCS order fixed by ``hcs_order``); ``zeta``, ``a2``, ``a3``, ...: the HCS solver at
        order K = each of ``orders``.
    dim : {2, 3}
        Dimension.
    orders : sequence of int, optional
        The orders to tabulate; default 1..8 for transport quantities, 2..8 for HCS ones.
    hcs_order : int, optional
        HCS order used for transport quantities; solver default if None.
    weight : str, optional
        Trial-function weight of the transport solver; solver default if None.
    hcs_nonlinear : bool
        Keep the terms quadratic in the a_k in the cooling state.
    progress : callable, optional
        ``progress(done, total)`` after each order.

    Returns
    -------
    Table
        Columns ``alpha, order, <quantity>, <quantity>_err, change`` with one row per
        (alpha, order), alpha varying slowest; ``change`` is the difference from the previous
        order at the same alpha (NaN for the first).  The solvers' per-order convergence warnings are not
        repeated; one :class:`~granular_transport.results.NotConvergedWarning` is emitted if the
        highest order has not converged.

    Notes
    -----
    The first call at a high order builds the collision tables of that order (seconds for
    N around 8); later calls in the same process reuse them.
    """
    alpha_arr = _validate.check_alpha(alpha).reshape(-1)
    dim = _validate.check_dim(dim)
    hcs_nonlinear = _validate.check_bool(hcs_nonlinear, "hcs_nonlinear")
    is_transport = quantity in TRANSPORT_QUANTITIES
    if not (is_transport or quantity in ("zeta", "a2") or (isinstance(quantity, str) and SONINE_COLUMN.match(quantity))):
        raise ValueError(
            f"quantity must be one of eta, kappa, mu, zeta, a2, a3, ...; got {quantity!r}"
        )
    default = orders is None
    if default:
        orders = range(1, 9) if is_transport else range(2, 9)
    lo = 1 if is_transport else 2
    if not is_transport and SONINE_COLUMN.match(quantity):
        lo = max(lo, int(quantity[1:]))
    orders = _check_orders(orders, lo, MAX_ORDER, quantity, default)

    n = alpha_arr.size
    values = np.empty((n, len(orders)))
    errors = np.full((n, len(orders)), np.nan)
    if progress is not None and not callable(progress):
        raise ValueError(f"progress must be a callable or None, got {progress!r}")
    meta = None
    last_converged = None
    if progress is not None:
        progress(0, len(orders))
    for j, k in enumerate(orders):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", NotConvergedWarning)
            if is_transport:
                kw = _transport_kwargs("sonine", dim, k, hcs_order, weight, hcs_nonlinear, None, (quantity,))
                res = _call_transport(alpha_arr, **kw)
                values[:, j] = _flat(getattr(res, quantity), n)
                errors[:, j] = _flat(getattr(res, quantity + "_err"), n)
            else:
                res = _call_hcs(alpha_arr, dim=dim, method="sonine", order=k, nonlinear=hcs_nonlinear)
                values[:, j] = _column_from(res, quantity, n, "hcs")
                errors[:, j] = _column_from(res, quantity + "_err", n, "hcs")
        last_converged = _flat(getattr(res, "converged", True), n).astype(bool)
        if meta is None:
            meta = dict(getattr(res, "metadata", {}) or {})
        if progress is not None:
            progress(j + 1, len(orders))
    if last_converged is not None and not np.all(last_converged):
        bad = alpha_arr[~last_converged]
        warnings.warn(
            f"{quantity} has not converged at the highest order {orders[-1]} for {bad.size} alpha value(s), "
            f"e.g. alpha={bad[0]:.6g}; see the {quantity}_err and change columns", NotConvergedWarning,
            stacklevel=2)
    change = np.full_like(values, np.nan)
    change[:, 1:] = np.diff(values, axis=1)
    cols = ("alpha", "order", quantity, quantity + "_err", "change")
    data = {
        "alpha": np.repeat(alpha_arr, len(orders)),
        "order": np.tile(np.asarray(orders, dtype=int), n),
        quantity: values.reshape(-1),
        quantity + "_err": errors.reshape(-1),
        "change": change.reshape(-1),
    }
    extra = {"orders": list(orders), "hcs_order": hcs_order if is_transport else None, "weight": weight,
             "hcs_nonlinear": hcs_nonlinear, "quantity": quantity,
             "order_kind": "transport order N" if is_transport else "HCS order K"}
    meta = _merge_metadata(meta, dim, "sonine", cols, extra)
    meta["order"] = list(orders)
    meta["orders"] = list(orders)
    return Table(cols, data, meta, shape=(data["alpha"].size,))


# --------------------------------------------------------------------------------------------
# The table object
# --------------------------------------------------------------------------------------------
class Table:
    """Columns of coefficients over restitution coefficients, with their metadata.

    Parameters
    ----------
    columns : sequence of str
        Column names, in display order.
    data : dict
        Column name -> array (all of the same shape).
    metadata : dict
        Method, orders, weight, dimension, units, package version, ...
    shape : tuple
        Shape of the ``alpha`` the table was computed for; ``()`` for a scalar.

    Notes
    -----
    ``t["eta"]`` gives a column shaped like ``alpha`` (a Python float for scalar ``alpha``);
    ``len(t)`` is the number of rows; :meth:`rows` yields one dict per row.  The exports
    (:meth:`to_text`, :meth:`to_csv`, ...) are those of :mod:`granular_transport.io.formats`.
    """

    #: Export format name -> method name, as used by the command line.
    FORMATS = dict(formats.FORMATS)

    def __init__(self, columns, data, metadata, shape=None):
        self.columns = tuple(columns)
        self._data = {c: np.asarray(data[c]) for c in self.columns}
        first = self._data[self.columns[0]]
        self.shape = tuple(first.shape if shape is None else shape)
        self.metadata = dict(metadata)

    # ---- access ------------------------------------------------------------------------
    def __getitem__(self, name):
        if name not in self._data:
            raise KeyError(f"no column {name!r}; the columns are {', '.join(self.columns)}")
        arr = self._data[name]
        if arr.shape == ():
            return arr.item()
        return arr.copy()

    def __contains__(self, name):
        return name in self._data

    def __len__(self):
        return int(np.prod(self.shape, dtype=int)) if self.shape else 1

    def __iter__(self):
        return iter(self.columns)

    def as_dict(self):
        """Column name -> values shaped like ``alpha`` (Python scalars for a scalar ``alpha``)."""
        return {c: self[c] for c in self.columns}

    def column(self, name):
        """Column ``name`` flattened to one value per row.

        Parameters
        ----------
        name : str
            Column name.

        Returns
        -------
        numpy.ndarray
            1-D, one value per row (C order of ``alpha``).
        """
        return self._data[name].reshape(-1)

    def rows(self):
        """Yield one ``{column: value}`` dict per row."""
        flat = [self.column(c) for c in self.columns]
        for i in range(len(self)):
            yield {c: v[i].item() for c, v in zip(self.columns, flat)}

    def __repr__(self):
        return self.to_text()

    # ---- exports (formatting in granular_transport.io.formats) --------------------------
    def to_csv(self, path=None, digits=None, metadata=False):
        """CSV text: one header row with the column names, then one row per alpha.

        Parameters
        ----------
        path : str or os.PathLike, optional
            Also write the text to this file (atomically).
        digits : int, optional
            Significant digits; None writes the shortest repr that round-trips the float.
        metadata : bool
            Put the metadata first as ``# key: value`` comment lines (read them back with
            ``pandas.read_csv(..., comment="#")``).

        Returns
        -------
        str
        """
        return formats.to_csv(self, path=path, digits=digits, metadata=metadata)

    def to_text(self, path=None, digits=6):
        """Aligned plain-text table preceded by ``#`` metadata comment lines.

        Parameters
        ----------
        path : str or os.PathLike, optional
            Also write the text to this file (atomically).
        digits : int, optional
            Significant digits (default 6; None for full precision).

        Returns
        -------
        str
        """
        return formats.to_text(self, path=path, digits=digits)

    def to_markdown(self, path=None, digits=6):
        """GitHub-flavoured Markdown pipe table (metadata in an HTML comment above it).

        Parameters
        ----------
        path : str or os.PathLike, optional
            Also write the text to this file (atomically).
        digits : int, optional
            Significant digits (default 6; None for full precision).

        Returns
        -------
        str
        """
        return formats.to_markdown(self, path=path, digits=digits)

    def to_json(self, path=None, digits=None, indent=2):
        """JSON text ``{"metadata": {...}, "shape": [...], "columns": {name: [values]}}``.

        Parameters
        ----------
        path : str or os.PathLike, optional
            Also write the text to this file (atomically).
        digits : int, optional
            Round to this many significant digits; None keeps full precision.
        indent : int or None
            Indentation passed to :func:`json.dumps`.

        Returns
        -------
        str
            Column values are flat lists in row order (reshape with ``shape``); NaN and
            infinity are written as ``null``.
        """
        return formats.to_json(self, path=path, digits=digits, indent=indent)

    def to_latex(self, path=None, digits=6, caption=None, label="tab:granular-transport"):
        """LaTeX ``table`` with a booktabs ``tabular``, caption, label and a metadata comment.

        Needs ``\\usepackage{booktabs}`` in the preamble.

        Parameters
        ----------
        path : str or os.PathLike, optional
            Also write the text to this file (atomically).
        digits : int, optional
            Significant digits (default 6; None for full precision).
        caption : str, optional
            Caption text (LaTeX); a description of the method and dimension by default.
        label : str
            Label for ``\\ref``.

        Returns
        -------
        str
        """
        return formats.to_latex(self, path=path, digits=digits, caption=caption, label=label)

    def to_pandas(self):
        """The table as a :class:`pandas.DataFrame` (``df.attrs["metadata"]`` holds the metadata).

        pandas is not a dependency of granular_transport; this method imports it on call.

        Returns
        -------
        pandas.DataFrame

        Raises
        ------
        ImportError
            If pandas is not installed.
        """
        return formats.to_pandas(self)

    def format(self, fmt, digits=None, **kwargs):
        """Text in format ``fmt`` (one of :attr:`FORMATS`); ``digits`` None keeps each default.

        Parameters
        ----------
        fmt : {"text", "csv", "latex", "json", "markdown"}
            Export format.
        digits : int, optional
            Significant digits; None for the format's default.
        **kwargs
            Passed on to the export method.

        Returns
        -------
        str
        """
        _validate.check_choice(fmt, "format", tuple(self.FORMATS))
        method = getattr(self, self.FORMATS[fmt])
        if digits is not None:
            kwargs["digits"] = digits
        return method(**kwargs)
