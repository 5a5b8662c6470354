r"""The dense (Enskog) coefficients at any packing fraction from a few functions of alpha alone.

At fixed alpha the kinetic Chapman-Enskog equations of the Enskog gas are the dilute ones (operator
and cooling rate times chi, which divides out), with sources that are the dilute ones plus terms
linear in phi*chi; the collisional fluxes are linear functionals of the solutions plus moments of
the HCS (docs/enskog.md, "Any order: the response decomposition").  Every method therefore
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

#: The functions of alpha a method provides (all [-]; docs/enskog.md, "Any order").
RESPONSE_NAMES = ("zeta", "a2", "kappa0", "kappa1", "tq0", "tq1", "mu0", "mu_a", "mu_b", "mu_c",
                  "tB0", "tBa", "tBb", "tBc", "eta0", "eta1", "tp0", "tp1", "kc", "lc", "z10", "z11")

#: The dense quantities of :func:`combine`.
DENSE_QUANTITIES = ("p", "zeta0", "zeta_U", "eta_k", "eta", "lambda", "kappa_k", "kappa", "mu_k", "mu")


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
        kinetic parts eta_k*, kappa_k*, mu_k* (units of docs/enskog.md §1).
    """
    phi = np.asarray(phi, dtype=float)
    chi = np.asarray(chi, dtype=float)
    D = np.asarray(dlnchi_dphi, dtype=float)
    x = phi * chi
    pD = phi * D
    kappa_k = (r["kappa0"] + x * r["kappa1"]) / chi
    mu_k = (r["mu0"] + pD * r["mu_a"] + x * (1.0 + pD) * r["mu_b"] + x * (1.0 + 0.5 * pD) * r["mu_c"]) / chi
    eta_k = (r["eta0"] + x * r["eta1"]) / chi
    lam = phi * x * r["lc"]
    return {
        "p": 1.0 + 2.0 ** (dim - 2) * (1.0 + np.asarray(alpha, dtype=float)) * x,
        "zeta0": chi * r["zeta"],
        "zeta_U": x * (r["z10"] + r["z11"]),
        "eta_k": eta_k,
        "eta": eta_k + phi * (r["tp0"] + x * r["tp1"]) + dim / (dim + 2.0) * lam,
        "lambda": lam,
        "kappa_k": kappa_k,
        "kappa": kappa_k + phi * (r["tq0"] + x * r["tq1"]) + phi * x * r["kc"],
        "mu_k": mu_k,
        "mu": mu_k + phi * (r["tB0"] + pD * r["tBa"] + x * (1.0 + pD) * r["tBb"] + x * (1.0 + 0.5 * pD) * r["tBc"]),
    }


def propagate(r, err, phi, chi, dlnchi_dphi, alpha, dim):
    """Error bounds of :func:`combine`: sum over the response entries of |d quantity / d entry| * error.

    ``err`` maps :data:`RESPONSE_NAMES` to absolute errors (missing entries: 0).  Every quantity of
    :func:`combine` is linear in each entry; the derivatives are written out here (``r`` is not
    needed; it is accepted so that the call mirrors :func:`combine`).
    """
    phi = np.asarray(phi, dtype=float)
    chi = np.asarray(chi, dtype=float)
    D = np.asarray(dlnchi_dphi, dtype=float)
    x = phi * chi
    pD = phi * D
    zero = np.zeros(np.broadcast(phi, chi, D, np.asarray(alpha)).shape)

    def e(k):
        return np.abs(np.asarray(err.get(k, 0.0), dtype=float))

    ic = 1.0 / chi
    cb, cc = np.abs(x * (1.0 + pD)), np.abs(x * (1.0 + 0.5 * pD))
    apD = np.abs(pD)
    kappa_k = ic * (e("kappa0") + x * e("kappa1"))
    mu_k = ic * (e("mu0") + apD * e("mu_a") + cb * e("mu_b") + cc * e("mu_c"))
    eta_k = ic * (e("eta0") + x * e("eta1"))
    lam = phi * x * e("lc")
    return {
        "p": zero,
        "zeta0": zero + chi * e("zeta"),
        "zeta_U": zero + x * (e("z10") + e("z11")),
        "eta_k": zero + eta_k,
        "eta": zero + eta_k + phi * (e("tp0") + x * e("tp1")) + dim / (dim + 2.0) * lam,
        "lambda": zero + lam,
        "kappa_k": zero + kappa_k,
        "kappa": zero + kappa_k + phi * (e("tq0") + x * e("tq1")) + phi * x * e("kc"),
        "mu_k": zero + mu_k,
        "mu": zero + mu_k + phi * (e("tB0") + apD * e("tBa") + cb * e("tBb") + cc * e("tBc")),
    }
