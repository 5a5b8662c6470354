r"""Collisional-transfer integrals of the Enskog gas on the speed grid of the radial solvers.

The first-order Enskog collision operator differs from the Boltzmann one by the *transfer term*
(docs/theory.md (Enskog), eq. (2.1)): a pair integral with one extra factor :math:`\hat\sigma_i` and the
gradient acting on particle 2.  With :math:`\hat\sigma = e_z` and the angular quadrature of
:func:`granular_transport.collision.radial_quadrature.pair_geometry` (directions of
:math:`c_1, c_2` relative to :math:`\hat\sigma`, relative azimuth averaged), every such integral is
a sum over speed pairs (a, b) and quadrature points P,

.. math::
    \int dc_1dc_2\,d\hat\sigma\,\Theta(\hat\sigma\cdot g)(\hat\sigma\cdot g)\,F(c_1)G(c_2)\,Q
    = |S^{d-1}|\sum_{a,b}F_aG_b\sum_P\omega_P\,\langle Q\rangle_P ,

:math:`F_a = W_aF(c_a)` (radial weights included), :math:`\omega_P` the weights of ``pair_geometry``
(angular weight times :math:`g_z`).  The azimuthal averages needed here (only z-components change
in a collision, :math:`z_1' = z_1 - \beta g_z`, :math:`\beta = (1+\alpha)/2`):

* vector test function :math:`c\,s(x)` contracted with :math:`\hat\sigma`:
  :math:`\langle\hat\sigma\cdot\Delta(cs)\rangle = z_1's(x_1') - z_1s(x_1)`;
* tensor test function :math:`D(c)s(x)`, :math:`D = cc - xI/d`, contracted with
  :math:`c_2` and :math:`\hat\sigma`: :math:`\langle c_2\cdot\Delta(Ds)\cdot\hat\sigma\rangle =
  z_2[(z_1'^2 - x_1'/d)s(x_1') - (z_1^2 - x_1/d)s(x_1)]` (the perpendicular part of
  :math:`c_2\cdot c_1'` averages to zero).

:func:`transfer_kernels` returns the alpha-dependent kernels of the sources (:func:`transfer_kernels_tests`
for any test factors, and a scalar kind); :func:`pair_weights`
the alpha-independent pair weights of the collisional fluxes and of the HCS-only integrals.  The
exact first-Sonine values of the same integrals (:func:`granular_transport.enskog.first_sonine.transfer_integrals`)
check them (``tests/test_enskog_radial.py``).
"""
from functools import lru_cache

import numpy as np

from granular_transport.collision.radial_kernels import CLAMP
from granular_transport.collision.radial_quadrature import N_ANG, chebyshev_rows, for_each_speed, pair_geometry


def sphere_area(dim):
    """|S^{d-1}| = 2 pi^{d/2} / Gamma(d/2)."""
    from math import gamma, pi

    return 2.0 * pi ** (dim / 2.0) / gamma(dim / 2.0)


def transfer_kernels(c, alpha, dim, ntest, X, lam=0.0, n_ang=None):
    r"""Kernels of the transfer sources (vector, tensor and scalar test functions) and of the scalar collision integral.

    Parameters
    ----------
    c : numpy.ndarray
        Speed nodes (:func:`granular_transport.collision.radial_quadrature.radial_rule`).
    alpha : float
        Restitution coefficient.
    dim : {2, 3}
        Dimension.
    ntest : int
        Number of test factors :math:`s_p = e^{\lambda\sigma}T_p(2\sigma/\sigma_{max} - 1)`.
    X : float
        c_max^2 (scale of the test factors; held constant beyond it, as in the transport kernels).
    lam : float
        Exponent of the test weight.
    n_ang : int, optional
        Angular nodes per piece (default :data:`radial_quadrature.N_ANG`).

    Returns
    -------
    numpy.ndarray
        Shape (4, ntest, N, N): ``[0, p, a, b]`` = :math:`|S^{d-1}|\sum_P\omega_P[z_1's_p(x_1') - z_1s_p(x_1)]`,
        ``[1, p, a, b]`` = :math:`|S^{d-1}|\sum_P\omega_P z_2[(z_1'^2 - x_1'/d)s_p(x_1') - (z_1^2 - x_1/d)s_p(x_1)]`,
        ``[2, p, a, b]`` = :math:`|S^{d-1}|\sum_P\omega_P z_2[s_p(x_1') - s_p(x_1)]` (scalar test function,
        partner factor along :math:`c_2`) and ``[3, p, a, b]`` = :math:`|S^{d-1}|\sum_P\omega_P[s_p(x_1') - s_p(x_1)]`
        (scalar collision integral) for particle 1 at speed c_a and particle 2 at speed c_b
        (the kinds "vector", "tensor", "scalar", "collision" of :func:`transfer_kernels_tests`).  So that
        :math:`\int dc_1dc_2d\hat\sigma\,\Theta(\hat\sigma\cdot g)(\hat\sigma\cdot g)F(c_1)G(c_2)\,\hat\sigma\cdot\Delta(cs_p)
        = \sum_{ab}F_aG_bK[0,p,a,b]`.
    """
    smax = np.sqrt(1.0 + X) - 1.0

    def tests(x):
        xc = np.minimum(x, X) if CLAMP else x
        sig = np.sqrt(1.0 + xc) - 1.0
        return chebyshev_rows(2.0 * sig / smax - 1.0, ntest, np.exp(lam * sig) if lam else None)

    kinds = ("vector", "tensor", "scalar", "collision")
    K = transfer_kernels_tests(c, alpha, dim, {kind: tests for kind in kinds}, n_ang)
    return np.stack([K[kind] for kind in kinds])


def transfer_kernels_tests(c, alpha, dim, tests, n_ang=None):
    r"""Kernels of the transfer sources for test factors given as functions of :math:`x = c^2`.

    Parameters
    ----------
    c : numpy.ndarray
        Speed nodes (:func:`granular_transport.collision.radial_quadrature.radial_rule`).
    alpha : float
        Restitution coefficient.
    dim : {2, 3}
        Dimension.
    tests : mapping
        Kind -> callable ``s(x)`` returning the test factors :math:`s_p(x)`, p < n, with shape
        ``(n,) + x.shape`` (a callable shared by several kinds is evaluated once).  Kinds:
        ``"vector"`` (test function :math:`c\,s_p` contracted with :math:`\hat\sigma`),
        ``"tensor"`` (:math:`D(c)s_p` contracted with :math:`c_2` and :math:`\hat\sigma`, as in
        :func:`transfer_kernels`), ``"scalar"`` (:math:`s_p`, partner factor along :math:`c_2`:
        :math:`\langle z_2[s_p(x_1') - s_p(x_1)]\rangle`), ``"collision"`` (:math:`s_p`, no partner
        factor: the scalar collision integral).
    n_ang : int, optional
        Angular nodes per piece (default :data:`radial_quadrature.N_ANG`).

    Returns
    -------
    dict of numpy.ndarray
        Kind -> (n, N, N), particle 1 at c_a, particle 2 at c_b:
        vector :math:`|S^{d-1}|\sum_P\omega_P[z_1's_p(x_1') - z_1s_p(x_1)]`;
        tensor :math:`|S^{d-1}|\sum_P\omega_P z_2[(z_1'^2 - x_1'/d)s_p(x_1') - (z_1^2 - x_1/d)s_p(x_1)]`;
        scalar :math:`|S^{d-1}|\sum_P\omega_P z_2[s_p(x_1') - s_p(x_1)]`;
        collision :math:`|S^{d-1}|\sum_P\omega_P[s_p(x_1') - s_p(x_1)]`.  So that, e.g.,
        :math:`\int dc_1dc_2d\hat\sigma\,\Theta(\hat\sigma\cdot g)(\hat\sigma\cdot g)F(c_1)\,\hat\sigma\cdot c_2G(c_2)\,\Delta s_p
        = \sum_{ab}F_aG_bK_{\rm scalar}[p,a,b]` (radial weights in F_a, G_b).
    """
    unknown = set(tests) - {"vector", "tensor", "scalar", "collision"}
    if unknown:
        raise ValueError(f"unknown kernel kinds {sorted(unknown)}")
    n_ang = n_ang or N_ANG
    n = len(c)
    sizes = {kind: len(fn(np.zeros(1))) for kind, fn in tests.items()}
    out = {kind: np.empty((m, n, n)) for kind, m in sizes.items()}
    beta = 0.5 * (1.0 + alpha)

    def row(i):
        c1 = c[i]
        x1 = c1 * c1
        z1, z2, g, om = pair_geometry(c1, c, dim, n_ang)
        bg = beta * g
        z1p = z1 - bg
        x1p = x1 - bg * (2.0 * z1 - bg)
        values = {}
        for kind, fn in tests.items():
            if fn not in values:
                values[fn] = (fn(x1p), fn(np.array([x1]))[:, 0])  # (p, b, P), (p,)
            Vp, V1 = values[fn]
            if kind == "vector":
                gain = np.einsum("bP,pbP->pb", om * z1p, Vp)
                loss = V1[:, None] * (om * z1).sum(1)[None, :]
            elif kind == "tensor":
                gain = np.einsum("bP,pbP->pb", om * z2 * (z1p * z1p - x1p / dim), Vp)
                loss = V1[:, None] * (om * z2 * (z1 * z1 - x1 / dim)).sum(1)[None, :]
            elif kind == "scalar":
                gain = np.einsum("bP,pbP->pb", om * z2, Vp)
                loss = V1[:, None] * (om * z2).sum(1)[None, :]
            else:
                gain = np.einsum("bP,pbP->pb", om, Vp)
                loss = V1[:, None] * om.sum(1)[None, :]
            out[kind][:, i, :] = gain - loss

    for_each_speed(row, n)
    area = sphere_area(dim)
    for v in out.values():
        v *= area
    return out


@lru_cache(maxsize=16)
def pair_weights(c_key, dim, n_ang=None):
    r"""Alpha-independent pair weights of the collisional fluxes and HCS-only integrals.

    Parameters
    ----------
    c_key : tuple of float
        The speed nodes (as a tuple, for the cache).
    dim : {2, 3}
        Dimension.
    n_ang : int, optional
        Angular nodes per piece.

    Returns
    -------
    dict of numpy.ndarray
        Each (N, N), particle 1 at c_a, particle 2 at c_b, :math:`|S^{d-1}|\sum_P\omega_P\,Q` with Q:
        ``"q"``: :math:`g_z\,G_z z_2` (heat flux, :math:`G_z = (z_1+z_2)/2`);
        ``"P"``: :math:`g_z(z_2^2 - x_2/d)` (pressure tensor);
        ``"G"``: :math:`g_z G_z`; ``"J2"``: :math:`g_z z_2`; ``"J3"``: :math:`g_z^2 z_2`;
        ``"p"``: :math:`g_z` (pressure); ``"z"``: :math:`g_z^2` (cooling rate).  With the :math:`\Theta(\hat\sigma\cdot g)(\hat\sigma\cdot g)` of
        ``pair_geometry`` they are the pair integrals of docs/theory.md, Enskog §5 for general
        :math:`\phi(c_1), \phi(c_2)`.
    """
    n_ang = n_ang or N_ANG
    c = np.asarray(c_key, dtype=float)
    n = len(c)
    keys = ("q", "P", "G", "J2", "J3", "p", "z")
    out = {k: np.empty((n, n)) for k in keys}
    x2 = c * c

    def row(i):
        z1, z2, g, om = pair_geometry(c[i], c, dim, n_ang)
        og = om * g
        Gz = 0.5 * (z1 + z2)
        out["q"][i] = (og * Gz * z2).sum(1)
        out["P"][i] = (og * (z2 * z2 - x2[:, None] / dim)).sum(1)
        out["G"][i] = (og * Gz).sum(1)
        out["J2"][i] = (og * z2).sum(1)
        out["J3"][i] = (og * g * z2).sum(1)
        out["p"][i] = og.sum(1)
        out["z"][i] = (og * g).sum(1)

    for_each_speed(row, n)
    area = sphere_area(dim)
    for v in out.values():
        v *= area
    return out
