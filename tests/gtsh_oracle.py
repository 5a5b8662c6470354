r"""INDEPENDENT TEST ORACLE: the GTSH (2012) monodisperse coefficients, typed by hand from two codes.

**For testing only.** A transcription, not a derivation: the tests compare the engine-built
dense modified-Sonine response (:mod:`granular_transport.enskog.modified_sonine`) with it.

Source 1 -- MFIX (repository ``soufiane92/MFiX-21.3.2``, commit e8a0d92):

- ``model/calc_mu_s.f``, subroutine ``GT_PDE_GTSH`` (``KT_TYPE = GTSH``): ``P_s_v``, ``nuN``,
  ``etaK``, ``Mu_b_v``, ``Mu_s_v``, ``NuK``, ``KthK``, ``Kth_s``, ``Muk``, ``Kphi_s``;
- ``model/kintheory_mod.f``, subroutine ``CALC_GTSH_ENERGY_DISSIPATION_SS``: ``mu2_0``, ``mu4_0``,
  ``mu4_1``, ``A2_gtsh``, ``EDT_s_ip`` (zeta0), ``omega``, ``nu_j``, ``rho_10``, ``rho_11`` (zeta_U).

Garzó, Tenneti, Subramaniam & Hrenya, J. Fluid Mech. 712, 129 (2012) is for a gas-solid
suspension; here every gas-phase term is set to zero (``xsi_gtsh``, ``G_gtsh``, ``TdGama_dT``,
``dGamadn``, ``dPsidn`` and the gas ``zeta_star`` in ``A2_gtsh``), which leaves the dry granular
gas. MFIX's ``IF (EP_SM > SMALL_NUMBER)`` guards and ``max(KthK, SMALL_NUMBER)`` are omitted: in
reduced units nothing is singular at phi = 0. Reduction: MFIX's ``nu0`` is nu0 = nT/eta0
(its own comment), ``eta0`` and ``Kth0 = 3.75 eta0/m`` are eta0, kappa0, ``EDT_s_ip`` is
zeta0 = nu0 zeta0*, and ``Muk`` carries the unit ``Kth0 m theta / n`` = T kappa0 / n of mu*.
MFIX's ``dChiOdphi`` enters only as ``EP_SM/Chi*dChiOdphi`` = phi d ln chi/d phi.

Source 2 -- sedFoam (repository ``SedFoam/sedfoam``): ``solver/kineticTheoryModels/viscosityModel/
Garzo2012/Garzo2012Viscosity.C`` (``mua``, ``lambda``) and ``conductivityModel/Garzo2012/
Garzo2012Conductivity.C`` (``kappa``), in units of rho_p d sqrt(Theta); reduced here with
eta0 = (5 sqrt(pi)/96) rho_p d sqrt(Theta) and kappa0 = (15/4) eta0 / m (sedFoam's kappa multiplies
grad Theta, Theta = T/m). C++ integer division is kept where sedFoam has it (``7/16`` = 0).

All quantities are reduced as in ``docs/theory.md`` (Enskog) §1; d = 3.
"""
import numpy as np


def mfix_a2(alpha):
    r"""``A2_gtsh`` without gas (``zeta_star`` = 0); the common factor sqrt(2 pi) chi cancels."""
    e = np.asarray(alpha, dtype=float)
    mu2_0 = np.sqrt(2 * np.pi) * (1 - e**2)
    mu4_0 = (4.5 + e**2) * mu2_0
    mu4_1 = (6.46875 + 0.9375 * e**2) * mu2_0 + 2 * np.sqrt(2 * np.pi) * (1 + e)
    return (5 * mu2_0 - mu4_0) / (mu4_1 - 5 * (19 / 16 * mu2_0))


def mfix_gtsh(alpha, phi, chi, dchi_dphi):
    r"""MFIX ``GT_PDE_GTSH`` and ``CALC_GTSH_ENERGY_DISSIPATION_SS``, dry monodisperse limit, reduced.

    Parameters
    ----------
    alpha : array_like
        Restitution coefficient ``C_E`` [-].
    phi, chi, dchi_dphi : float or array_like
        ``EP_SM``, ``Chi`` = ``G_0``, ``dChiOdphi``.

    Returns
    -------
    dict
        ``a2``, ``p``, ``zeta0``, ``nu_eta``, ``eta_k``, ``lambda`` (``Mu_b_v``/eta0), ``eta``,
        ``nu_kappa``, ``kappa_k``, ``kappa``, ``mu_k``, ``mu``, ``zeta10`` (``rho_10``), ``zeta11``
        (``rho_11``), ``zeta_U`` (``EDvel_sM_ip = rho_10 + rho_11``), all [-].
    """
    e = np.asarray(alpha, dtype=float)
    phi = np.asarray(phi, dtype=float)
    chi = np.asarray(chi, dtype=float)
    a2 = mfix_a2(e)
    pD = phi / chi * dchi_dphi
    p = 1 + 2 * (1 + e) * chi * phi
    zeta0 = 5 / 12 * (1 - e**2) * chi * (1 + 0.1875 * a2)  # EDT_s_ip / nu0
    nuN = 0.25 * chi * (3 - e) * (1 + e) * (1 + 0.4375 * a2)
    eta_k = (1 - 0.4 * (1 + e) * (1 - 3 * e) * phi * chi) / (nuN - 0.5 * zeta0)
    lam = 25.6 / np.pi * phi**2 * chi * (1 + e) * (1 - a2 / 16)
    eta = eta_k * (1 + 0.8 * phi * chi * (1 + e)) + 0.6 * lam
    NuK = (1 + e) / 3 * chi * (1 + 2.0625 * (1 - e) + (947 - 579 * e) / 256 * a2)
    kappa_k = 2 / 3 / (NuK - 2 * zeta0) * (1 + 2 * a2 + 0.6 * phi * chi * (1 + e)**2 * (2 * e - 1 + a2 * (1 + e)))
    kappa = kappa_k * (1 + 1.2 * phi * chi * (1 + e)) + 10.24 / np.pi * phi**2 * chi * (1 + e) * (1 + 0.4375 * a2)
    mu_k = (kappa_k * zeta0 * (1 + pD) + 2 / 3 * a2 + 0.8 * phi * chi * (1 + e) * (1 + 0.5 * pD)
            * (e * (e - 1) + a2 / 6 * (16 - 3 * e + 3 * e**2))) / (NuK - 1.5 * zeta0)
    mu = mu_k * (1 + 1.2 * phi * chi * (1 + e))
    # zeta_U: omega, nu_j per unit nu0
    omega = (1 + e) * ((1 - e**2) * (5 * e - 1) - a2 / 6 * (15 * e**3 - 3 * e**2 + 81 * e - 61))
    nu_j = (1 + e) / 192 * chi * (241 - 177 * e + 30 * e**2 - 30 * e**3)
    rho_10 = 2 * chi * phi * (e**2 - 1)
    rho_11 = (25 / 1024 * phi * chi**2 * (1 - e**2) * (1 + 3 / 128 * a2)
              * (omega / 10 - (1 + e) * (1 / 3 - e) * a2 / 2) / (nu_j - 1.5 * zeta0))
    return {"a2": a2, "p": p, "zeta0": zeta0, "nu_eta": nuN, "eta_k": eta_k, "lambda": lam, "eta": eta,
            "nu_kappa": NuK, "kappa_k": kappa_k, "kappa": kappa, "mu_k": mu_k, "mu": mu, "zeta10": rho_10, "zeta11": rho_11,
            "zeta_U": rho_10 + rho_11}


def sedfoam_a2(alpha):
    r"""sedFoam's a2 (``mu4_0 = 7/2 + e^2``; the common factor mu2_0 cancels)."""
    e = np.asarray(alpha, dtype=float)
    mu4_0 = 7 / 2 + e**2
    mu4_1 = 3 / 32 * (69 + 10 * e**2) + 2 / (1 - e)
    return -(mu4_0 - 5) / (mu4_1 - 5 * 19 / 16)


def sedfoam_garzo2012(alpha, phi, chi, a2=None):
    r"""sedFoam ``Garzo2012Viscosity::mua``, ``::lambda`` and ``Garzo2012Conductivity::kappa``, dry, reduced.

    Parameters
    ----------
    alpha : array_like
        Restitution coefficient ``e`` [-], alpha < 1 (sedFoam divides by 1 - e).
    phi, chi : float
        ``alpha`` (solid fraction) and ``g0`` in sedFoam's names.
    a2 : array_like, optional
        Replaces sedFoam's a2 (default: :func:`sedfoam_a2`), to isolate the other differences.

    Returns
    -------
    dict
        ``a2``, ``eta`` (``mua`` = kinetic + contact + bulk part), ``lambda``, ``kappa``, all [-].
    """
    e = np.asarray(alpha, dtype=float)
    a2 = sedfoam_a2(e) if a2 is None else np.asarray(a2, dtype=float)
    sqrt_pi = np.sqrt(np.pi)
    eta0 = 5 * sqrt_pi / 96
    kappa0 = 15 / 4 * eta0
    muk = phi * (1 - 2 / 5 * (1 + e) * (1 - 3 * e) * phi * chi) / (
        96 / (5 * sqrt_pi) * (1 - 0.25 * (1 - e)**2 * (1 + 7 / 16 * a2) - 5 / 24 * (1 - e**2) * (1 + 3 * a2 / 16))
        * chi * phi)
    muc = muk * (4 / 5 * (1 + e) * phi * chi)
    mub = 4 / (5 * sqrt_pi) * (1 + e) * (1 - a2 / 16) * phi**2 * chi
    lam = 5 * sqrt_pi / 96 * (1152 / (45 * np.pi) * (1 + e) * phi**2 * chi)
    kappak = 25 / 64 * sqrt_pi * (1 + 2 * a2 + 3 / 5 * (1 + e)**2 * (2 * e - 1 + a2 * (1 + e))) / (
        (1 - 7 / 16 * (1 - e) + (827 - 459 * e) / 256 * a2) * (1 + e) * chi)
    kappac = kappak * 6 / 5 * (1 + e) * phi * chi
    kappab = 2 / sqrt_pi * (1 + e) * (1 + 0 * a2) * phi**2 * chi  # C++: (1+7/16*a2), 7/16 == 0
    return {"a2": a2, "eta": (muk + muc + mub) / eta0, "lambda": lam / eta0, "kappa": (kappak + kappac + kappab) / kappa0}
