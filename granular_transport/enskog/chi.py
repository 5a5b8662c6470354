r"""Contact values chi(phi) of the pair distribution function and their exact derivatives.

The Enskog collision operator weighs every collision by the pair correlation at contact,
:math:`\chi(\phi)`, a function of the packing fraction
:math:`\phi = \frac{\pi^{d/2}}{2^{d-1} d\,\Gamma(d/2)}\,n\sigma^d` (d = 3: :math:`\pi n\sigma^3/6`;
d = 2: :math:`\pi n\sigma^2/4`). The transport coefficients need :math:`\chi` and
:math:`\partial\ln\chi/\partial\phi` (``docs/theory.md`` (Enskog) §4: the density-gradient terms carry the
logarithmic derivative). Every model below returns both exactly (closed-form derivative) and
``dchi_dphi`` = chi * dlnchi_dphi.

Models (name -- dimension -- formula -- source -- range):

``"carnahan-starling"`` (d = 3)
    :math:`\chi = (1 - \phi/2)/(1 - \phi)^3`; from the Carnahan-Starling equation of state,
    Carnahan & Starling, J. Chem. Phys. 51, 635 (1969), through
    :math:`p/nT = 1 + 4\phi\chi`. Pole at phi = 1 (the enforced limit); accurate on the fluid
    branch, phi < 0.494 (freezing), and used up to random close packing in practice.
``"henderson"`` (d = 2)
    :math:`\chi = (1 - 7\phi/16)/(1 - \phi)^2`; Henderson, Mol. Phys. 30, 971 (1975), from his
    equation of state :math:`p/nT = (1 + \phi^2/8)/(1 - \phi)^2 = 1 + 2\phi\chi`. Pole at
    phi = 1 (enforced limit); fluid branch phi < 0.70 (disk freezing).
``"torquato"`` (d = 3)
    Torquato, Phys. Rev. E 51, 3170 (1995), in our notation:
    Carnahan-Starling for :math:`\phi \le \phi_f = 0.49` (freezing), and
    :math:`\chi = \chi_{CS}(\phi_f)\,(\phi_c - \phi_f)/(\phi_c - \phi)` on the metastable branch
    :math:`\phi_f < \phi < \phi_c = 0.64` (random close packing, the enforced limit). The
    derivative jumps at phi_f; at phi = phi_f exactly the fluid (left) branch is used.
``"lun-savage"`` (d = 3)
    :math:`\chi = (1 - \phi/\phi_{max})^{-5\phi_{max}/2}`; Lun & Savage, Acta Mech. 63, 15 (1986).
    ``phi_max`` (default 0.64) is the enforced limit.
``"ma-ahmadi"`` (d = 3)
    :math:`\chi = (1 + 2.5\phi + 4.5904\phi^2 + 4.515439\phi^3)/[1 - (\phi/\phi_m)^3]^{0.67802}`,
    :math:`\phi_m = 0.64356`; Ma & Ahmadi, J. Chem. Phys. 84, 3449 (1986). The phi^2
    coefficient 4.5904 is the one consistent with the exact fourth virial coefficient (the
    hard-sphere value gives 4.5913); MFIX's ``rdf_mod.f`` types 4.5094 (see docs/theory.md, Enskog §9).
    phi_m is the enforced limit.

:func:`contact_value` resolves a model name, a user value ``chi`` (float, with its
``dlnchi_dphi``), or a callable; see there for the finite-difference rule used when a callable
returns chi only.
"""
import math
import numbers
from collections import namedtuple

ContactValue = namedtuple("ContactValue", ["chi", "dlnchi_dphi", "dchi_dphi", "model"])
ContactValue.__doc__ = """Contact value at one packing fraction.

Attributes
----------
chi : float
    Contact value chi(phi) [-].
dlnchi_dphi : float
    d ln chi / d phi [-].
dchi_dphi : float
    d chi / d phi = chi * dlnchi_dphi [-].
model : str
    Model name, ``"user"`` for a float, or ``"callable"``.
"""

#: Torquato (1995): freezing and random-close-packing fractions.
TORQUATO_PHI_FREEZE = 0.49
TORQUATO_PHI_RCP = 0.64
#: Lun & Savage (1986): default maximum packing.
LUN_SAVAGE_PHI_MAX = 0.64
#: Ma & Ahmadi (1986): maximum packing and exponent.
MA_AHMADI_PHI_MAX = 0.64356
MA_AHMADI_EXPONENT = 0.67802
MA_AHMADI_COEFFS = (1.0, 2.5, 4.5904, 4.515439)

#: Finite-difference step for a callable that returns chi only (see :func:`contact_value`).
FD_STEP = 1e-5


def carnahan_starling(phi):
    r"""Carnahan-Starling contact value for hard spheres (d = 3).

    :math:`\chi = (1-\phi/2)/(1-\phi)^3`, :math:`\partial_\phi\ln\chi = -\frac{1}{2-\phi} + \frac{3}{1-\phi}`
    (Carnahan & Starling, J. Chem. Phys. 51, 635 (1969)).

    Parameters
    ----------
    phi : float or numpy.ndarray
        Packing fraction [-], 0 <= phi < 1 (not checked here; use :func:`contact_value`).

    Returns
    -------
    tuple
        (chi, dlnchi_dphi) [-].
    """
    chi = (1 - phi / 2) / (1 - phi) ** 3
    return chi, -1 / (2 - phi) + 3 / (1 - phi)


def henderson(phi):
    r"""Henderson contact value for hard disks (d = 2).

    :math:`\chi = (1-7\phi/16)/(1-\phi)^2`, :math:`\partial_\phi\ln\chi = -\frac{7}{16-7\phi} + \frac{2}{1-\phi}`
    (Henderson, Mol. Phys. 30, 971 (1975)).

    Parameters
    ----------
    phi : float or numpy.ndarray
        Packing fraction [-], 0 <= phi < 1.

    Returns
    -------
    tuple
        (chi, dlnchi_dphi) [-].
    """
    chi = (1 - 7 * phi / 16) / (1 - phi) ** 2
    return chi, -7 / (16 - 7 * phi) + 2 / (1 - phi)


def torquato(phi, phi_f=TORQUATO_PHI_FREEZE, phi_c=TORQUATO_PHI_RCP):
    r"""Torquato (1995) contact value for hard spheres beyond freezing (d = 3).

    Carnahan-Starling for :math:`\phi \le \phi_f`;
    :math:`\chi_{CS}(\phi_f)(\phi_c-\phi_f)/(\phi_c-\phi)` for :math:`\phi_f < \phi < \phi_c`, where
    :math:`\partial_\phi\ln\chi = 1/(\phi_c - \phi)` (Torquato, Phys. Rev. E 51, 3170 (1995)).

    Parameters
    ----------
    phi : float
        Packing fraction [-], 0 <= phi < phi_c.
    phi_f, phi_c : float
        Freezing and random-close-packing fractions [-] (0.49 and 0.64 in the paper).

    Returns
    -------
    tuple
        (chi, dlnchi_dphi) [-].
    """
    if phi <= phi_f:
        return carnahan_starling(phi)
    chi_f = carnahan_starling(phi_f)[0]
    return chi_f * (phi_c - phi_f) / (phi_c - phi), 1 / (phi_c - phi)


def lun_savage(phi, phi_max=LUN_SAVAGE_PHI_MAX):
    r"""Lun-Savage contact value (d = 3).

    :math:`\chi = (1-\phi/\phi_{max})^{-5\phi_{max}/2}`,
    :math:`\partial_\phi\ln\chi = \frac{5}{2}\,\frac{1}{1-\phi/\phi_{max}}` (Lun & Savage, Acta Mech. 63, 15 (1986)).

    Parameters
    ----------
    phi : float or numpy.ndarray
        Packing fraction [-], 0 <= phi < phi_max.
    phi_max : float
        Maximum packing fraction [-] (default 0.64).

    Returns
    -------
    tuple
        (chi, dlnchi_dphi) [-].
    """
    u = 1 - phi / phi_max
    return u ** (-2.5 * phi_max), 2.5 / u


def ma_ahmadi(phi, phi_max=MA_AHMADI_PHI_MAX):
    r"""Ma-Ahmadi contact value (d = 3).

    :math:`\chi = P(\phi)/[1-(\phi/\phi_m)^3]^{0.67802}`, :math:`P = 1 + 2.5\phi + 4.5904\phi^2 + 4.515439\phi^3`,
    :math:`\partial_\phi\ln\chi = P'/P + 3\cdot 0.67802\,\phi^2/(\phi_m^3 - \phi^3)`
    (Ma & Ahmadi, J. Chem. Phys. 84, 3449 (1986)).

    Parameters
    ----------
    phi : float or numpy.ndarray
        Packing fraction [-], 0 <= phi < phi_max.
    phi_max : float
        phi_m [-] (0.64356 in the paper).

    Returns
    -------
    tuple
        (chi, dlnchi_dphi) [-].
    """
    c0, c1, c2, c3 = MA_AHMADI_COEFFS
    P = c0 + c1 * phi + c2 * phi**2 + c3 * phi**3
    dP = c1 + 2 * c2 * phi + 3 * c3 * phi**2
    den = 1 - (phi / phi_max) ** 3
    chi = P / den**MA_AHMADI_EXPONENT
    return chi, dP / P + 3 * MA_AHMADI_EXPONENT * phi**2 / (phi_max**3 - phi**3)


_Model = namedtuple("_Model", ["func", "dim", "phi_max", "source"])

#: Registered models: name -> (function, dimension, enforced phi limit, source).
MODELS = {
    "carnahan-starling": _Model(carnahan_starling, 3, 1.0, "Carnahan & Starling, J. Chem. Phys. 51, 635 (1969)"),
    "henderson": _Model(henderson, 2, 1.0, "Henderson, Mol. Phys. 30, 971 (1975)"),
    "torquato": _Model(torquato, 3, TORQUATO_PHI_RCP, "Torquato, Phys. Rev. E 51, 3170 (1995)"),
    "lun-savage": _Model(lun_savage, 3, LUN_SAVAGE_PHI_MAX, "Lun & Savage, Acta Mech. 63, 15 (1986)"),
    "ma-ahmadi": _Model(ma_ahmadi, 3, MA_AHMADI_PHI_MAX, "Ma & Ahmadi, J. Chem. Phys. 84, 3449 (1986)"),
}
_ALIASES = {"cs": "carnahan-starling", "carnahan_starling": "carnahan-starling", "carnahanstarling": "carnahan-starling",
            "lun_savage": "lun-savage", "lunsavage": "lun-savage", "ma_ahmadi": "ma-ahmadi", "maahmadi": "ma-ahmadi"}


def _check_phi(phi, limit, what):
    if isinstance(phi, bool) or not isinstance(phi, numbers.Real):
        raise ValueError(f"phi must be a real number in [0, {limit}), got {phi!r}")
    phi = float(phi)
    if math.isnan(phi) or math.isinf(phi):
        raise ValueError(f"phi must be a real number in [0, {limit}), got {phi!r}")
    if phi < 0 or phi >= limit:
        raise ValueError(f"phi must lie in [0, {limit}) for {what}, got {phi!r}")
    return phi


def _check_chi(chi, source):
    try:
        chi = float(chi)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"chi from {source} must be a positive real number, got {chi!r}") from exc
    if math.isnan(chi) or math.isinf(chi) or chi <= 0:
        raise ValueError(f"chi from {source} must be a positive finite number, got {chi!r}")
    return chi


def _check_deriv(value, name, source):
    try:
        value = float(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} from {source} must be a real number, got {value!r}") from exc
    if math.isnan(value) or math.isinf(value):
        raise ValueError(f"{name} from {source} must be finite, got {value!r}")
    return value


def _call_chi(func, phi):
    out = func(phi)
    if isinstance(out, tuple):
        if len(out) != 2:
            raise ValueError("a chi callable must return chi or (chi, dchi_dphi), "
                             f"got a tuple of length {len(out)}")
        return _check_chi(out[0], "the callable"), _check_deriv(out[1], "dchi_dphi", "the callable")
    return _check_chi(out, "the callable"), None


def contact_value(chi, phi, dim, dlnchi_dphi=None, phi_max=None):
    r"""Resolve a contact-value specification at one packing fraction.

    Parameters
    ----------
    chi : str, float or callable
        - a model name of :data:`MODELS` (case-insensitive; aliases ``"cs"``, underscores);
        - a float: the contact value itself [-]; then ``dlnchi_dphi`` is required;
        - a callable ``f(phi)`` returning chi or ``(chi, dchi_dphi)``. If it returns chi only,
          d chi/d phi is the central difference :math:`[\chi(\phi+h) - \chi(\phi-h)]/(2h)`,
          :math:`h = 10^{-5}` (error ~ h^2 chi''' ~ 1e-10 for smooth chi), or the one-sided
          second-order :math:`[-3\chi(\phi) + 4\chi(\phi+h) - \chi(\phi+2h)]/(2h)` when
          phi < h.
    phi : float
        Packing fraction [-]. Must satisfy 0 <= phi < the model's limit (``MODELS[name].phi_max``;
        for a float or callable, 1 or ``phi_max`` if given).
    dim : {2, 3}
        Dimension; a model must support it.
    dlnchi_dphi : float, optional
        d ln chi / d phi [-], required with a float ``chi``; ignored otherwise.
    phi_max : float, optional
        Overrides the limit (and, for ``"lun-savage"`` and ``"ma-ahmadi"``, the model's maximum
        packing parameter; for ``"torquato"``, its random-close-packing fraction).

    Returns
    -------
    ContactValue
        (chi, dlnchi_dphi, dchi_dphi, model).

    Raises
    ------
    ValueError
        phi negative, NaN or at/beyond the limit; an unknown model name; a model that does not
        support ``dim``; chi <= 0, NaN or infinite (including a callable's return value); a float
        chi without ``dlnchi_dphi``.

    Examples
    --------
    >>> cv = contact_value("carnahan-starling", 0.3, 3)
    >>> round(cv.chi, 6), round(cv.dlnchi_dphi, 6)
    (2.478134, 3.697479)
    """
    from granular_transport.validate import check_dim

    dim = check_dim(dim)
    if isinstance(chi, str):
        key = chi.strip().lower().replace(" ", "-")
        key = _ALIASES.get(key, key)
        if key not in MODELS:
            raise ValueError(f"chi must be one of {sorted(MODELS)}, a positive float or a callable, got {chi!r}")
        model = MODELS[key]
        if dim != model.dim:
            raise ValueError(f"chi model {key!r} is for dim={model.dim}, got dim={dim}")
        limit = model.phi_max if phi_max is None else float(phi_max)
        phi = _check_phi(phi, limit, f"chi model {key!r}")
        if key == "torquato":
            value, dln = model.func(phi, phi_c=limit)
        elif key in ("lun-savage", "ma-ahmadi"):
            value, dln = model.func(phi, phi_max=limit)
        else:
            value, dln = model.func(phi)
        value = _check_chi(value, f"model {key!r}")
        return ContactValue(value, float(dln), value * float(dln), key)
    limit = 1.0 if phi_max is None else float(phi_max)
    if callable(chi):
        phi = _check_phi(phi, limit, "a chi callable")
        value, dchi = _call_chi(chi, phi)
        if dchi is None:
            h = FD_STEP
            if phi >= h:
                dchi = (_call_chi(chi, phi + h)[0] - _call_chi(chi, phi - h)[0]) / (2 * h)
            else:
                dchi = (-3 * value + 4 * _call_chi(chi, phi + h)[0] - _call_chi(chi, phi + 2 * h)[0]) / (2 * h)
        return ContactValue(value, dchi / value, dchi, "callable")
    if isinstance(chi, bool) or not isinstance(chi, numbers.Real):
        raise ValueError(f"chi must be a model name, a positive float or a callable, got {chi!r}")
    phi = _check_phi(phi, limit, "a user chi")
    value = _check_chi(chi, "the user")
    if dlnchi_dphi is None:
        raise ValueError("dlnchi_dphi (d ln chi / d phi) is required with a float chi: the density-gradient "
                         "coefficient mu needs it")
    dln = _check_deriv(dlnchi_dphi, "dlnchi_dphi", "the user")
    return ContactValue(value, dln, value * dln, "user")
