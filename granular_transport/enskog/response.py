r"""The dense (Enskog) coefficients at any packing fraction from a few functions of alpha alone.

At fixed alpha the kinetic Chapman-Enskog equations of the Enskog gas are the dilute ones (operator
and cooling rate times chi, which divides out), with sources that are the dilute ones plus terms
linear in phi*chi; the collisional fluxes are linear functionals of the solutions plus moments of
the HCS (docs/theory.md (Enskog), "Any order: the response decomposition").  Every method therefore
provides the same *response*: the dilute fluxes and the fluxes of the solutions driven by the
transfer sources, per unit phi*chi, as functions of alpha only (:data:`RESPONSE_NAMES`).
:func:`combine` turns a response into p*, zeta0*, zeta_U, eta*, lambda*, kappa*, mu* (and their
kinetic parts) for any phi, chi and d ln chi/d phi, exactly and at numpy speed, so that a phi grid
costs nothing beyond the alpha grid.

With :math:`x = \phi\chi`, :math:`D = \partial\ln\chi/\partial\phi`:

.. math::
    \chi\kappa_k^* = \kappa_0 + x\kappa_1,\qquad
    \chi\mu_k^* = \mu_0 + \phi D\,\mu_a + x(1+\phi D)\mu_b + x(1+\tfrac12\phi D)\mu_c,\qquad
    \chi\eta_k^* = \eta_0 + x\eta_1,

.. math::
    \kappa^* = \kappa_k^* + \phi(t_{q0} + x t_{q1}) + \phi^2\chi\,k_c,\qquad
    \mu^* = \mu_k^* + \phi[t_{B0} + \phi D\,t_{Ba} + x(1+\phi D)t_{Bb} + x(1+\tfrac12\phi D)t_{Bc}],

.. math::
    \eta^* = \eta_k^* + \phi(t_{p0} + x t_{p1}) + \tfrac{d}{d+2}\lambda^*,\quad \lambda^* = \phi^2\chi\,l_c,\quad
    p^* = 1 + 2^{d-2}(1+\alpha)x,\quad \zeta_0^* = \chi\zeta^*,\quad \zeta_U = x(z_{10} + z_{11}).
"""
import numpy as np

#: The functions of alpha a method provides (all [-]; docs/theory.md (Enskog), "Any order").
RESPONSE_NAMES = ("zeta", "a2", "kappa0", "kappa1", "tq0", "tq1", "mu0", "mu_a", "mu_b", "mu_c",
                  "tB0", "tBa", "tBb", "tBc", "eta0", "eta1", "tp0", "tp1", "kc", "lc", "z10", "z11")

#: The dense quantities of :func:`combine`.
DENSE_QUANTITIES = ("p", "zeta0", "zeta_U", "eta_k", "eta", "lambda", "kappa_k", "kappa", "mu_k", "mu")


#: Each dense quantity as a sum of products (alpha part) x (phi part): quantity -> list of
#: (phi factor, [(response entry, constant), ...]) with the alpha part the sum of constant * entry;
#: "one" is the entry 1, "p1" the entry 2^{d-2}(1 + alpha).  Derived from the formulas of the
#: module docstring with x = phi chi, x/chi = phi.
TERMS = {
    "p": [("one", [("one", 1.0)]), ("x", [("p1", 1.0)])],
    "zeta0": [("chi", [("zeta", 1.0)])],
    "zeta_U": [("x", [("z10", 1.0), ("z11", 1.0)])],
    "eta_k": [("ichi", [("eta0", 1.0)]), ("phi", [("eta1", 1.0)])],
    "eta": [("ichi", [("eta0", 1.0)]), ("phi", [("eta1", 1.0), ("tp0", 1.0)]),
            ("phix", [("tp1", 1.0), ("lc", "bulk")])],
    "lambda": [("phix", [("lc", 1.0)])],
    "kappa_k": [("ichi", [("kappa0", 1.0)]), ("phi", [("kappa1", 1.0)])],
    "kappa": [("ichi", [("kappa0", 1.0)]), ("phi", [("kappa1", 1.0), ("tq0", 1.0)]),
              ("phix", [("tq1", 1.0), ("kc", 1.0)])],
    "mu_k": [("ichi", [("mu0", 1.0)]), ("pD_chi", [("mu_a", 1.0)]), ("phi1D", [("mu_b", 1.0)]),
             ("phi1hD", [("mu_c", 1.0)])],
    "mu": [("ichi", [("mu0", 1.0)]), ("pD_chi", [("mu_a", 1.0)]), ("phi1D", [("mu_b", 1.0)]),
           ("phi1hD", [("mu_c", 1.0)]), ("phi", [("tB0", 1.0)]), ("phi2D", [("tBa", 1.0)]),
           ("phix1D", [("tBb", 1.0)]), ("phix1hD", [("tBc", 1.0)])],
}


#: The phi factors of :data:`TERMS`, in the order of the rows of :func:`phi_factors`.
FACTORS = ("one", "x", "chi", "ichi", "phi", "phix", "pD_chi", "phi1D", "phi1hD", "phi2D", "phix1D", "phix1hD")
#: The alpha entries: the response and the two method-independent ones.
ENTRIES = RESPONSE_NAMES + ("one", "p1")


def _compile(dim):
    """TERMS as arrays: the constant matrix M (terms x ENTRIES) and |M|, each term's factor row, quantity slices."""
    rows, fac, slices = [], [], {}
    for q in DENSE_QUANTITIES:
        start = len(rows)
        for name, entries in TERMS[q]:
            row = np.zeros(len(ENTRIES))
            for k, c in entries:
                row[ENTRIES.index(k)] = dim / (dim + 2.0) if c == "bulk" else c
            rows.append(row)
            fac.append(FACTORS.index(name))
        slices[q] = slice(start, len(rows))
    M = np.array(rows)
    return M, np.abs(M), np.array(fac), slices


_COMPILED = {d: _compile(d) for d in (2, 3)}


def phi_factors(phi, chi, dlnchi_dphi):
    """The phi factors of :data:`TERMS`: array (len(FACTORS),) + the broadcast shape of the inputs."""
    phi = np.asarray(phi, dtype=float)
    chi = np.asarray(chi, dtype=float)
    pD = phi * np.asarray(dlnchi_dphi, dtype=float)
    x = phi * chi
    px = phi * x
    F = np.empty((len(FACTORS),) + np.broadcast(phi, chi, pD).shape)
    F[0] = 1.0
    F[1], F[2], F[3], F[4], F[5] = x, chi, 1.0 / chi, phi, px
    F[6], F[7], F[8], F[9] = pD / chi, phi * (1.0 + pD), phi * (1.0 + 0.5 * pD), phi * pD
    F[10], F[11] = px * (1.0 + pD), px * (1.0 + 0.5 * pD)
    return F


def entries(r, alpha, dim, difference=False):
    """The alpha entries (:data:`ENTRIES`) as one array (len(ENTRIES),) + shape of alpha.

    With ``difference`` (``r`` a difference of two responses) the entries ``one`` and ``p1``, which
    do not depend on the method, are zero.
    """
    alpha = np.asarray(alpha, dtype=float)
    shape = np.broadcast(alpha, *(np.asarray(r[k]) for k in RESPONSE_NAMES)).shape
    R = np.empty((len(ENTRIES),) + shape)
    for i, k in enumerate(RESPONSE_NAMES):
        R[i] = r[k]
    R[-2] = 0.0 if difference else 1.0
    R[-1] = 0.0 if difference else 2.0 ** (dim - 2) * (1.0 + alpha)
    return R


def error_entries(err, alpha):
    """|error| of each entry of :data:`ENTRIES` (``one``, ``p1`` exact), shaped as :func:`entries`."""
    alpha = np.asarray(alpha, dtype=float)
    shape = np.broadcast(alpha, *(np.asarray(err.get(k, 0.0)) for k in RESPONSE_NAMES)).shape
    E = np.zeros((len(ENTRIES),) + shape)
    for i, k in enumerate(RESPONSE_NAMES):
        E[i] = np.abs(err.get(k, 0.0))
    return E


def _terms(R, F, dim, bound):
    M, absM, fac, slices = _COMPILED[dim]
    A = ((absM if bound else M) @ R.reshape(R.shape[0], -1)).reshape((M.shape[0],) + R.shape[1:])
    B = np.abs(F[fac]) if bound else F[fac]  # (terms,) + phi shape
    return A, B, slices


def combine(r, phi, chi, dlnchi_dphi, alpha, dim):
    r"""Dense coefficients from a response (module docstring).

    Parameters
    ----------
    r : mapping
        :data:`RESPONSE_NAMES` -> arrays (broadcastable with ``phi``).
    phi, chi, dlnchi_dphi : array_like
        Packing fraction, contact value and :math:`\partial\ln\chi/\partial\phi`.
    alpha : array_like
        Restitution coefficient (for p*).
    dim : {2, 3}
        Dimension.

    Returns
    -------
    dict
        :data:`DENSE_QUANTITIES` -> arrays: p* = p/(nT), zeta0* = zeta0/nu0, zeta_U (zeta = zeta0 +
        zeta_U div U), eta*, lambda* (bulk viscosity / eta0), kappa*, mu* = n mu/(T kappa0) and the
        kinetic parts eta_k*, kappa_k*, mu_k* (units of docs/theory.md, Enskog §1).
    """
    return sum_of_products(entries(r, alpha, dim), phi_factors(phi, chi, dlnchi_dphi), dim)


def propagate(r, err, phi, chi, dlnchi_dphi, alpha, dim):
    """Error bounds of :func:`combine`: sum over the response entries of |d quantity / d entry| * error.

    ``err`` maps :data:`RESPONSE_NAMES` to absolute errors (missing entries: 0).  Every quantity is
    linear in each entry, with the derivative the phi factor of its term (:data:`TERMS`) times the
    term's constant.
    """
    return sum_of_products(error_entries(err, alpha), phi_factors(phi, chi, dlnchi_dphi), dim, bound=True)


def sum_of_products(R, F, dim, bound=False):
    """Each quantity's sum over its :data:`TERMS` of alpha part x phi factor (broadcasting).

    ``R``: :func:`entries` (or :func:`error_entries` with ``bound``, which takes absolute values of
    the constants and factors); ``F``: :func:`phi_factors`.
    """
    A, B, slices = _terms(R, F, dim, bound)
    out = {}
    for q, sl in slices.items():
        acc = A[sl.start] * B[sl.start]
        for t in range(sl.start + 1, sl.stop):
            acc = acc + A[t] * B[t]
        out[q] = acc
    return out


def combine_grid(R, F, dim, bound=False):
    """:func:`sum_of_products` on the grid of every phi value x every alpha value.

    ``R`` (len(ENTRIES), n_alpha) and ``F`` (len(FACTORS), n_phi); returns quantity -> array
    (n_phi, n_alpha), one matrix product per quantity.
    """
    A, B, slices = _terms(R, F, dim, bound)
    return {q: B[sl].T @ A[sl] for q, sl in slices.items()}
