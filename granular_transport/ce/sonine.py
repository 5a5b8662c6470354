r"""The linearised Chapman-Enskog equations in a Sonine basis: tables, Galerkin solves, named structures.

The scaled equations (``docs/theory.md``, "The scaled equations actually solved") are projected on
N Sonine polynomials per family with Maxwellian or HCS weight (:mod:`granular_transport.ce.galerkin`)
using the engine's collision tables (:mod:`granular_transport.collision.moments`); the HCS comes from
:mod:`granular_transport.cooling_state.sonine`.  Also here: the N = 1 structures of the named
approximations, first Sonine (Brey, Dufty, Kim & Santos, Phys. Rev. E 58, 4638 (1998)) and modified
Sonine (Garzó, Santos & Montanero, Physica A 376, 94 (2007)), from the same engine; their shipped
exact closed forms (:mod:`granular_transport.symbolic.shipped`) are generated from these.
The methods built on them, with error estimates and checks, are in :mod:`granular_transport.solvers`.
"""
from fractions import Fraction
from functools import lru_cache

import numpy as np


@lru_cache(maxsize=None)
def slot_summed_tables(order, nmax, kmax, dim, want):
    """Collision tables for the families in ``want``: dict family -> AlphaPoly of slot 1 + slot 2.

    The linearised operator only needs R[.; X, phi] + R[.; phi, X], so the two slots are summed
    once (same Chebyshev degree in alpha), halving every later evaluation.
    """
    from granular_transport.basis.alphapoly import AlphaPoly
    from granular_transport.collision.moments import collision_moments

    out = {}
    if "kappa" in want or "mu" in want:
        out["vector"] = AlphaPoly(collision_moments("vector", 1, order, nmax, kmax, dim).coefficients
                                  + collision_moments("vector", 2, order, nmax, kmax, dim).coefficients)
    if "eta" in want:
        out["tensor"] = AlphaPoly(collision_moments("tensor", 1, order - 1, nmax, kmax, dim).coefficients
                                  + collision_moments("tensor", 2, order - 1, nmax, kmax, dim).coefficients)
    return out


def hcs_state(alpha, dim, hcs_order, hcs_nonlinear):
    from granular_transport.cooling_state.sonine import solve

    a_full, zeta, ok = solve(alpha, hcs_order, dim, hcs_nonlinear)
    return a_full, zeta


def table_sizes(order, hcs_order, weight):
    """Sizes (order, nmax, kmax) of the tables a solve at (order, hcs_order, weight) needs."""
    return order, order + (hcs_order if weight == "hcs" else 0), hcs_order


def sonine_galerkin(alpha, dim, order, hcs_order, weight, hcs_nonlinear, want, state=None, condition=False):
    """eta*, kappa*, mu* (dict) of the ``sonine`` method for a flat float array ``alpha``.

    ``state``: the HCS (a_full, zeta) already solved (default: solved here); ``condition``: also
    return the equilibrated condition number of the Galerkin matrices
    (:func:`granular_transport.ce.galerkin.equilibrated_condition`) as ``"_cond"``.
    """
    from granular_transport.ce.galerkin import one_particle_tables_float, transport_galerkin

    a_full, zeta = state if state is not None else hcs_state(alpha, dim, hcs_order, hcs_nonlinear)
    sizes = table_sizes(order, hcs_order, weight)
    evaluated = evaluate_tables(alpha, sizes, dim, want)
    one = one_particle_tables_float(sizes[1], sizes[2], dim)
    res = transport_galerkin(order, a_full, zeta, dim, weight, evaluated.get("vector"), None,
                             evaluated.get("tensor"), None, one, want=want, condition=condition)
    res.pop("_xA", None)
    return res, a_full, zeta


def sonine_systems(alpha, dim, order, hcs_order, weight, hcs_nonlinear=True, state=None):
    """The Galerkin systems that :func:`sonine_galerkin` solves, for all three families.

    ``state``: the HCS (a_full, zeta) already solved (default: solved here).  Returns the dict of
    :func:`granular_transport.ce.galerkin.galerkin_systems` (``"vector"``: E, MA, MB, Gram, bA, bB,
    flux, pref; ``"tensor"``: E, MC, bC, flux, pref), batched over the flat float array ``alpha``;
    solving them as :func:`granular_transport.ce.galerkin.transport_galerkin` does gives the
    ``sonine`` method's eta*, kappa*, mu*.
    """
    from granular_transport.ce.galerkin import galerkin_systems, one_particle_tables_float

    want = ("eta", "kappa", "mu")
    a_full, zeta = state if state is not None else hcs_state(alpha, dim, hcs_order, hcs_nonlinear)
    sizes = table_sizes(order, hcs_order, weight)
    evaluated = evaluate_tables(alpha, sizes, dim, want)
    one = one_particle_tables_float(sizes[1], sizes[2], dim)
    return galerkin_systems(order, a_full, zeta, dim, weight, evaluated["vector"], evaluated["tensor"], one)


def evaluate_tables(alpha, sizes, dim, want):
    """Slot-summed collision tables of ``sizes`` = (order, nmax, kmax) at ``alpha``: dict family -> array."""
    return {fam: table(alpha) for fam, table in slot_summed_tables(sizes[0], sizes[1], sizes[2], dim, tuple(sorted(want))).items()}


def first_order_state(alpha, dim):
    """Linear (van Noije-Ernst) a2 and zeta* linear in a2, both from the engine."""
    from granular_transport.cooling_state.sonine import hcs_tables, solve

    a_full, _, _ = solve(alpha, 2, dim, False)
    R = hcs_tables(2, dim)(alpha)
    cz = (dim + 2) / (2.0 * dim)
    a2 = a_full[:, 2]
    zeta = cz * (R[:, 1, 0, 0] + a2 * (R[:, 1, 2, 0] + R[:, 1, 0, 2]))
    return a_full, zeta


def modified_frequencies(alpha, dim, a_full, exact=False, families=(True, True)):
    r"""Collision frequencies :math:`\nu_\eta^*, \nu_\kappa^*` of HCS-weighted N = 1 trial functions,
    linearised in a2 (Garzó, Santos & Montanero 2007).  Returns (nu_eta, nu_kappa); an entry is None
    where ``families`` = (tensor wanted, vector wanted) says it is not needed.

    :math:`\nu = \langle\psi|L^*[\phi\Psi]\rangle / \langle\psi|\phi\Psi\rangle` with
    :math:`\phi = \phi_M(1 + a_2 S_2)`; numerator quadratic and denominator linear in a2, expanded
    to first order.
    """
    from granular_transport.ce.galerkin import one_particle_tables, one_particle_tables_float, trial_expansion

    if exact:
        from granular_transport.collision.moments import collision_moments_exact

        tab = one_particle_tables(3, 2, dim)
        cL = -Fraction(dim + 2, 4)

        def table(family, p):
            return (collision_moments_exact(family, 1, p, 3, 2, dim) + collision_moments_exact(family, 2, p, 3, 2, dim))[None]
    else:
        from granular_transport.collision.moments import collision_moments

        tab = one_particle_tables_float(3, 2, dim)
        cL = -(dim + 2) / 4.0

        def table(family, p):
            return collision_moments(family, 1, p, 3, 2, dim)(alpha) + collision_moments(family, 2, p, 3, 2, dim)(alpha)
    a2 = a_full[..., 2]
    base = a_full * 0
    base[..., 0] = 1
    unit = a_full * 0
    unit[..., 2] = 1
    out = []
    for family, G, p, wanted in (("tensor", tab["Gten"], 0, families[0]), ("vector", tab["Gvec"], 1, families[1])):
        if not wanted:
            out.append(None)
            continue
        tb = table(family, p)
        E0 = trial_expansion(family, 1, base, "hcs", tab, 3)[..., 0, :]
        E_plus = trial_expansion(family, 1, base + unit, "hcs", tab, 3)[..., 0, :]
        E_minus = trial_expansion(family, 1, base - unit, "hcs", tab, 3)[..., 0, :]
        E1 = (E_plus - E_minus) / 2  # E is linear in a2 (<x S_k>_M = 0 for k >= 2 keeps lambda linear): exact
        L0 = cL * np.einsum("...rk,...k->...r", tb[..., p, :, :], base)
        L1 = cL * np.einsum("...rk,...k->...r", tb[..., p, :, :], unit)
        n0 = np.einsum("...r,...r->...", L0, E0)
        n1 = np.einsum("...r,...r->...", L1, E0) + np.einsum("...r,...r->...", L0, E1)
        d0 = np.einsum("r,...r->...", G[p], E0)
        d1 = np.einsum("r,...r->...", G[p], E1)
        out.append(n0 / d0 + a2 * (n1 / d0 - n0 * d1 / d0**2))
    return tuple(out)


def named_method_engine(alpha, dim, method, want):
    """first-sonine / modified-sonine through the float engine: (dict eta/kappa/mu, a_full, zeta).

    The production path evaluates the exact closed forms shipped in
    ``granular_transport/data/named_methods.json`` (:mod:`granular_transport.symbolic.shipped`); this
    engine path is the independent float route the tests compare it with.
    """
    from granular_transport.ce.galerkin import one_particle_tables_float

    a_full, zeta = first_order_state(alpha, dim)
    tab = one_particle_tables_float(1, 2, dim)
    return first_sonine_structure(alpha, dim, method, a_full, zeta, tab, want), a_full, zeta


def first_sonine_structure(alpha, dim, method, a_full, zeta, tab, want, exact=False):
    """N = 1, Maxwellian weight Galerkin; for modified-sonine the operator element is nu_mod * Gram."""
    from granular_transport.ce.galerkin import transport_galerkin

    vec = "kappa" in want or "mu" in want
    ten = "eta" in want
    if exact:
        from granular_transport.collision.moments import collision_moments_exact

        def cm(family, slot, p):
            return collision_moments_exact(family, slot, p, 1, 2, dim)[None]
    else:
        from granular_transport.collision.moments import collision_moments

        def cm(family, slot, p):
            return collision_moments(family, slot, p, 1, 2, dim)(alpha)
    V1, V2 = (cm("vector", 1, 1), cm("vector", 2, 1)) if vec else (None, None)
    T1, T2 = (cm("tensor", 1, 0), cm("tensor", 2, 0)) if ten else (None, None)
    if method == "modified-sonine":
        nu_eta, nu_kappa = modified_frequencies(alpha, dim, a_full, exact=exact, families=(ten, vec))
        cL = -Fraction(dim + 2, 4) if exact else -(dim + 2) / 4.0
        # replace <psi|L* X> by nu * <psi|X>_M: put the whole element in the k = 0 slot of table 1
        if vec:
            V1, V2 = np.zeros_like(V1), np.zeros_like(V2)
            V1[..., 1, 1, 0] = nu_kappa * tab["Gvec"][1, 1] / cL
        if ten:
            T1, T2 = np.zeros_like(T1), np.zeros_like(T2)
            T1[..., 0, 0, 0] = nu_eta * tab["Gten"][0, 0] / cL
    res = transport_galerkin(1, a_full, zeta, dim, "maxwellian", V1, V2, T1, T2, tab, want=want)
    res.pop("_xA", None)
    return res


