"""Tables of the dense-gas (Enskog) coefficients over an (alpha, phi) grid.

:func:`dense_table` evaluates :func:`granular_transport.transport` with ``phi=`` on the grid
alpha x phi and returns a :class:`granular_transport.io.table.Table` in one of two layouts:

- ``"long"``: one row per (phi, alpha) pair (phi outer), with columns from :data:`COLUMNS`;
- ``"matrix"``: one quantity, one row per alpha and one column per phi value (``"phi=0.1"``, ...).

Every export of the table (text, CSV, LaTeX, JSON, Markdown) carries the metadata: method, chi
model, dimension, units (docs/theory.md, Enskog §1), version.
"""
import numpy as np

from granular_transport import validate as _validate

#: Columns of the long layout (``lambda`` is the bulk viscosity).
COLUMNS = ("alpha", "phi", "chi", "dlnchi_dphi", "a2", "p", "zeta0", "zeta_U", "eta", "eta_k", "lambda", "kappa",
           "kappa_k", "mu", "mu_k", "p_err", "zeta0_err", "zeta_U_err", "eta_err", "eta_k_err", "lambda_err",
           "kappa_err", "kappa_k_err", "mu_err", "mu_k_err", "converged")
DEFAULT_COLUMNS = ("alpha", "phi", "chi", "p", "zeta0", "zeta_U", "eta", "lambda", "kappa", "mu", "eta_err",
                   "kappa_err", "mu_err")
#: Quantities a matrix layout can show.
MATRIX_QUANTITIES = tuple(c for c in COLUMNS if c not in ("alpha", "phi", "converged"))
LAYOUTS = ("long", "matrix")
UNITS = ("reduced (docs/theory.md, Enskog section 1; the units of the dilute elastic gas at the same n, T): "
         "eta*=eta/eta0, lambda*=lambda/eta0 (bulk viscosity), kappa*=kappa/kappa0, mu*=n*mu/(T*kappa0), "
         "zeta0*=zeta0/nu0, p*=p/(nT), zeta = zeta0 + zeta_U div U; phi the packing fraction")


def _check_columns(columns):
    if columns is None:
        return DEFAULT_COLUMNS
    if isinstance(columns, str):
        columns = [c.strip() for c in columns.split(",") if c.strip()]
    cols = tuple(columns)
    if not cols:
        raise ValueError("columns must name at least one column")
    for c in cols:
        if c not in COLUMNS:
            raise ValueError(f"columns: unknown column {c!r} for a dense table; allowed are {', '.join(COLUMNS)}")
    if len(set(cols)) != len(cols):
        raise ValueError(f"columns: {[c for c in cols if cols.count(c) > 1][0]!r} is listed twice")
    return cols


def dense_table(alpha, phi, dim=3, method=None, chi=None, dlnchi_dphi=None, columns=None, layout="long",
                quantity="eta", tol=None, **options):
    """Tabulate the dense coefficients over alpha x phi.

    Parameters
    ----------
    alpha, phi : float or array_like
        Restitution coefficients [-] in [0, 1] and packing fractions [-] (1-D or scalars).
    dim : {2, 3}
        Dimension.
    method : str, optional
        A method providing the dense response (default ``"converged"``).
    chi, dlnchi_dphi
        Contact value, as in :func:`granular_transport.transport`.
    columns : sequence of str or str, optional
        Long layout: columns from :data:`COLUMNS` (default :data:`DEFAULT_COLUMNS`).
    layout : {"long", "matrix"}
        Long format (one row per (phi, alpha)) or one quantity as an alpha x phi matrix.
    quantity : str
        Matrix layout: the quantity (:data:`MATRIX_QUANTITIES`, default ``"eta"``).
    tol : float, optional
        Requested accuracy (chooses the method, as in :func:`granular_transport.transport`).
    **options
        Options of the method (e.g. ``level`` of ``radial``).

    Returns
    -------
    Table
    """
    from granular_transport.api import transport
    from granular_transport.io.table import Table

    layout = _validate.check_choice(layout, "layout", LAYOUTS)
    a = _validate.check_alpha(alpha).ravel()
    from granular_transport.dense import check_phi

    p = check_phi(phi).ravel()
    r = transport(a[None, :], dim=dim, method=method, tol=tol, phi=p[:, None], chi=chi, dlnchi_dphi=dlnchi_dphi,
                  **options)
    data = r.as_dict()
    meta = dict(r.metadata, dim=r.dim, method=r.method, chi=r.chi_model, units=UNITS, layout=layout)
    if layout == "long":
        cols = _check_columns(columns)
        out = {c: np.asarray(data[c]).ravel() for c in cols}
        meta["columns"] = list(cols)
        return Table(cols, out, meta, shape=(p.size * a.size,))
    if columns is not None:
        raise ValueError("columns is an option of the long layout; the matrix layout shows one quantity (quantity=)")
    q = _validate.check_choice(quantity, "quantity", MATRIX_QUANTITIES)
    vals = np.asarray(data[q]).reshape(p.size, a.size)
    cols = ("alpha",) + tuple(f"phi={v:.10g}" for v in p)
    if len(set(cols)) != len(cols):
        raise ValueError("phi must not repeat a value in the matrix layout")
    out = {"alpha": a, **{c: vals[i] for i, c in enumerate(cols[1:])}}
    meta.update(quantity=q, columns=list(cols))
    return Table(cols, out, meta, shape=(a.size,))
