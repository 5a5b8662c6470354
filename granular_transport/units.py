r"""SI values of the transport coefficients from their reduced values.

The reduced units (``docs/theory.md``, physics notes section 5) are built on the elastic
first-Sonine shear viscosity of a gas of hard spheres (d = 3) or disks (d = 2):

.. math::

    \eta_0 = \frac{d+2}{8}\,\Gamma\!\left(\frac d2\right)\pi^{-(d-1)/2}\,\sigma^{1-d}\,(mT)^{1/2},
    \qquad
    \kappa_0 = \frac{d(d+2)}{2(d-1)}\,\frac{\eta_0}{m},
    \qquad
    \nu_0 = \frac{nT}{\eta_0},

and

.. math::

    \eta = \eta^*\eta_0,\qquad \kappa = \kappa^*\kappa_0,\qquad
    \mu = \mu^*\,\frac{T\kappa_0}{n},\qquad \zeta = \zeta^*\nu_0 .

Here the granular temperature T is an **energy** [J] (T = m <V^2>/d), as everywhere in
kinetic theory of granular gases.  The fluxes are P_ij = p delta_ij - eta(...) and
q = -kappa grad T - mu grad n, so with T in joules the units are (d = 3 | d = 2):

=========  ==========================  =========================
quantity   d = 3                       d = 2
=========  ==========================  =========================
eta        Pa s = kg m^-1 s^-1         kg s^-1 (= Pa s m)
kappa      m^-1 s^-1 (per J/m of       s^-1
           gradient of T in joules)
mu         J m^2 s^-1                  J m^2 s^-1
zeta       s^-1                        s^-1
=========  ==========================  =========================

With ``temperature_in_kelvin=True`` the temperature argument is read in kelvin,
T[J] = k_B T[K], and kappa is returned for a gradient of T in kelvin, kappa[K] = k_B kappa,
in W m^-1 K^-1 (3D) or W K^-1 (2D); eta, mu and zeta do not change meaning.

The dense gas (Enskog, ``docs/theory.md`` (Enskog) §1) uses the same units, so in addition

.. math::

    \lambda = \lambda^*\eta_0,\qquad p = p^*\,nT,\qquad \zeta_0 = \zeta_0^*\nu_0,

with the kinetic parts eta_k, kappa_k, mu_k converted like eta, kappa, mu and zeta_U
(:math:`\zeta = \zeta_0 + \zeta_U\nabla\cdot U`) dimensionless: lambda (bulk viscosity) in Pa s |
kg s^-1, p in Pa | N m^-1 (= kg s^-2), zeta0 in s^-1.  Instead of the particle mass m and the number
density n a CFD code may give the material density rho_p and the solid fraction phi:

.. math::

    m = \rho_p V_p,\qquad n = \phi / V_p,\qquad
    V_p = \frac{\pi^{d/2}}{\Gamma(d/2+1)}\Big(\frac{\sigma}{2}\Big)^d
    \quad (d = 3:\ \pi\sigma^3/6;\ d = 2:\ \pi\sigma^2/4),

where for disks (d = 2) the particle "volume" V_p is the area of a disk, so rho_p is a mass per
area [kg m^-2] and n a number per area [m^-2].
"""
import math

import numpy as np

from granular_transport import validate as _validate

#: Boltzmann constant [J/K] (exact, SI 2019).
K_B = 1.380649e-23


def _units(dim, kelvin):
    if dim == 3:
        u = {"eta": "Pa s", "kappa": "m^-1 s^-1", "mu": "J m^2 s^-1", "zeta": "s^-1",
             "eta0": "Pa s", "kappa0": "m^-1 s^-1", "nu0": "s^-1", "p": "Pa"}
        if kelvin:
            u["kappa"] = u["kappa0"] = "W m^-1 K^-1"
    else:
        u = {"eta": "kg s^-1", "kappa": "s^-1", "mu": "J m^2 s^-1", "zeta": "s^-1",
             "eta0": "kg s^-1", "kappa0": "s^-1", "nu0": "s^-1", "p": "N m^-1"}
        if kelvin:
            u["kappa"] = u["kappa0"] = "W K^-1"
    u.update(eta_k=u["eta"], lambda_=u["eta"], kappa_k=u["kappa"], mu_k=u["mu"], zeta0=u["zeta"], zeta_U="-")
    return u


def particle_volume(sigma, dim=3):
    r"""Volume of one particle: pi sigma^3/6 (d = 3, a sphere) or the area pi sigma^2/4 (d = 2, a disk).

    Parameters
    ----------
    sigma : float or array_like
        Particle diameter [m].
    dim : {2, 3}
        Dimension.

    Returns
    -------
    float or numpy.ndarray
        V_p in m^3 (d = 3) or m^2 (d = 2): :math:`\pi^{d/2}(\sigma/2)^d/\Gamma(d/2+1)`.
    """
    dim = _validate.check_dim(dim)
    sigma = _positive(sigma, "sigma")
    return _out(math.pi ** (dim / 2.0) / math.gamma(dim / 2.0 + 1.0) * (sigma / 2.0) ** dim)


def _positive(value, name):
    if isinstance(value, (str, bytes, bool)):
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a positive finite number, got {value!r}") from exc
    if arr.size == 0 or not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")
    return arr


def _out(arr):
    arr = np.asarray(arr, dtype=float)
    return arr.item() if arr.ndim == 0 else arr


def reference_viscosity(sigma, m, T, dim=3):
    """eta0 = ((d+2)/8) Gamma(d/2) pi^{-(d-1)/2} sigma^{1-d} (m T)^{1/2}.

    Parameters
    ----------
    sigma : float or array_like
        Particle diameter [m].
    m : float or array_like
        Particle mass [kg].
    T : float or array_like
        Granular temperature as an energy [J].
    dim : {2, 3}
        Dimension.

    Returns
    -------
    float or numpy.ndarray
        eta0 in Pa s (3D) or kg/s (2D).  3D: (5/(16 sigma^2)) (m T/pi)^{1/2};
        2D: (1/(2 sigma)) (m T/pi)^{1/2}.
    """
    dim = _validate.check_dim(dim)
    sigma = _positive(sigma, "sigma")
    m = _positive(m, "m")
    T = _positive(T, "T")
    pref = (dim + 2) / 8.0 * math.gamma(dim / 2.0) * math.pi ** (-(dim - 1) / 2.0)
    return _out(pref * sigma ** (1 - dim) * np.sqrt(m * T))


class DimensionalResult:
    """SI values of the coefficients, with the reference scales and the units used.

    Attributes
    ----------
    eta, kappa, mu, zeta : float, numpy.ndarray or None
        SI values (None where the reduced value was not given).
    p, zeta0, zeta_U, lambda_, eta_k, kappa_k, mu_k : float, numpy.ndarray or None
        Dense gas: pressure, cooling rate, its first-order coefficient (dimensionless), bulk
        viscosity and the kinetic parts (None where not given).
    eta0, kappa0, nu0 : float or numpy.ndarray
        The reference scales.
    units : dict
        Quantity name (``lambda_`` for the bulk viscosity) -> unit string.
    metadata : dict
        dim, temperature_in_kelvin, the particle mass ``m`` and number density ``n`` used, the
        formulas (and ``phi``, ``rho_p``, ``particle_volume`` where m or n came from them).
    """

    def __init__(self, values, units, metadata):
        self._values = dict(values)
        self.units = dict(units)
        self.metadata = dict(metadata)
        for key, value in self._values.items():
            setattr(self, key, value)

    def as_dict(self):
        """Quantity name -> SI value (given quantities and reference scales)."""
        return {k: v for k, v in self._values.items() if v is not None}

    def __repr__(self):
        parts = ", ".join(f"{k}={v!r} {self.units.get(k, '')}".rstrip() for k, v in self.as_dict().items())
        return f"DimensionalResult({parts})"


#: Reduced quantities :func:`dimensional` converts: keyword (= attribute) -> how (docs/theory.md, Enskog §1).
CONVERSIONS = {"eta": "eta0", "kappa": "kappa0", "mu": "T kappa0/n", "zeta": "nu0", "p": "n T", "zeta0": "nu0",
               "zeta_U": "1", "lambda_": "eta0", "eta_k": "eta0", "kappa_k": "kappa0", "mu_k": "T kappa0/n"}


def _mass_and_density(result, sigma, m, n, rho_p, phi, dim):
    """(m, n, metadata) from m or rho_p and from n, phi or the dense result's phi (ValueError naming the culprit)."""
    if m is not None and rho_p is not None:
        raise ValueError("rho_p and m both give the particle mass: pass one of them (m = rho_p * particle volume)")
    if m is None and rho_p is None:
        raise ValueError("m (particle mass [kg]) or rho_p (material density [kg m^-d]) is required")
    if n is not None and phi is not None:
        raise ValueError("phi and n both give the number density: pass one of them (n = phi / particle volume)")
    vol = np.asarray(particle_volume(sigma, dim))
    meta = {}
    if rho_p is not None:
        rho_p = _positive(rho_p, "rho_p")
        m = rho_p * vol
        meta["rho_p"] = _out(rho_p)
    else:
        m = _positive(m, "m")
    result_phi = None if result is None else getattr(result, "phi", None)
    if n is not None:
        n = _positive(n, "n")
        if result_phi is not None and not np.allclose(n * vol, result_phi, rtol=1e-6, atol=0.0):
            raise ValueError("n conflicts with the dense result: n * particle volume must equal its phi (to 1e-6); "
                             "pass phi= or leave n out to use the result's phi")
        return m, n, meta
    if phi is None and result_phi is None:
        raise ValueError("n (number density [m^-d]) or phi (solid fraction [-]) is required")
    frac = _solid_fraction(result_phi if phi is None else phi, "phi" if phi is not None else "phi of the dense result")
    if phi is not None and result_phi is not None and not np.allclose(frac, result_phi, rtol=1e-12, atol=0.0):
        raise ValueError(f"phi={phi!r} differs from the phi of the dense result; leave phi out to use the result's")
    meta.update(phi=_out(frac), particle_volume=_out(vol))
    return m, frac / vol, meta


def _solid_fraction(phi, name):
    arr = _positive(phi, name)
    if np.any(arr >= 1.0):
        raise ValueError(f"{name} must be a solid fraction in (0, 1), got {phi!r}")
    return arr


def dimensional(result=None, *, sigma, T, m=None, n=None, rho_p=None, phi=None, dim=None, eta=None, kappa=None,
                mu=None, zeta=None, p=None, zeta0=None, zeta_U=None, lambda_=None, eta_k=None, kappa_k=None,
                mu_k=None, temperature_in_kelvin=False):
    r"""Convert reduced coefficients (dilute or dense gas) into SI values.

    Parameters
    ----------
    result : object, optional
        A :class:`~granular_transport.TransportResult` or
        :class:`~granular_transport.results.DenseTransportResult` (or anything with the attributes
        named like the keywords below, ``dim``/``metadata`` and, when dense, ``phi``); its values are
        used for the quantities not given explicitly, its dimension when ``dim`` is None, and a dense
        result's ``phi`` when neither ``n`` nor ``phi`` is given.
    sigma : float or array_like
        Particle diameter [m].
    T : float or array_like
        Granular temperature: an energy [J], or a temperature [K] with
        ``temperature_in_kelvin=True`` (then T[J] = k_B T[K]).
    m : float or array_like, optional
        Particle mass [kg]; or give ``rho_p``.
    n : float or array_like, optional
        Number density [m^-d]; or give ``phi`` (or a dense ``result``).  With a dense ``result``,
        n times the particle volume must equal its phi (to 1e-6 relative).
    rho_p : float or array_like, optional
        Material density of the particles [kg m^-3] (d = 2: mass per area of a disk [kg m^-2]):
        m = rho_p V_p with V_p = pi sigma^3/6 (d = 3) or the disk area pi sigma^2/4 (d = 2)
        (:func:`particle_volume`).
    phi : float or array_like, optional
        Solid fraction [-] in (0, 1): n = phi / V_p (d = 3: phi = pi n sigma^3/6; d = 2: the area
        fraction pi n sigma^2/4).  Default: the ``phi`` of a dense ``result``; given together with
        one, it must equal it.
    dim : {2, 3}, optional
        Dimension; default that of ``result``, else 3.
    eta, kappa, mu, zeta : float or array_like, optional
        Reduced shear viscosity eta* = eta/eta0, thermal conductivity kappa* = kappa/kappa0,
        diffusive heat conductivity mu* = n mu/(T kappa0) and cooling rate zeta* = zeta/nu0 [-];
        finite real numbers.  (Values taken from ``result`` are passed through as they are:
        there NaN marks a quantity the solver did not compute.)
    p, zeta0, zeta_U, lambda_ : float or array_like, optional
        Dense gas (docs/theory.md, Enskog §1): reduced pressure p* = p/(nT), cooling rate
        zeta0* = zeta0/nu0, first-order cooling coefficient zeta_U (zeta = zeta0 + zeta_U div U;
        dimensionless, passed through) and bulk viscosity lambda* = lambda/eta0 [-].
    eta_k, kappa_k, mu_k : float or array_like, optional
        Dense gas: the kinetic parts of eta*, kappa*, mu* [-], converted like them.
    temperature_in_kelvin : bool
        Read ``T`` in kelvin and return kappa (and kappa0) per kelvin: kappa[W/(m K)] = k_B kappa.

    Raises
    ------
    ValueError
        If ``sigma``, ``m``, ``n``, ``T`` or ``rho_p`` is not a positive finite number, ``phi`` not in
        (0, 1), a given reduced value not a finite real number (NaN, infinity, a string), ``dim``
        not 2 or 3; if both or neither of ``m`` and ``rho_p`` are given, both ``n`` and ``phi``, or
        none of ``n``, ``phi`` and a dense ``result``; or if ``phi`` or ``n`` conflicts with the
        dense ``result``'s phi.  The message names the parameter.

    Returns
    -------
    DimensionalResult
        Attributes named like the keywords (None where not given), the reference scales ``eta0``,
        ``kappa0``, ``nu0``, and ``units``.  Inputs broadcast against each other.

    Notes
    -----
    eta = eta* eta0,  kappa = kappa* kappa0,  mu = mu* T kappa0 / n,  zeta = zeta* nu0 and, dense,
    lambda = lambda* eta0,  p = p* n T,  zeta0 = zeta0* nu0 (kinetic parts like the totals), with

    .. math::

        \eta_0 = \frac{d+2}{8}\Gamma(d/2)\pi^{-(d-1)/2}\sigma^{1-d}(mT)^{1/2},\quad
        \kappa_0 = \frac{d(d+2)}{2(d-1)}\frac{\eta_0}{m},\quad \nu_0 = \frac{nT}{\eta_0},\quad
        m = \rho_pV_p,\quad n = \phi/V_p .

    T is an energy in these formulas.  Units with T in joules (3D | 2D): eta, lambda in Pa s | kg/s,
    kappa in 1/(m s) | 1/s (heat flux per gradient of T in J/m), mu in J m^2/s, zeta, zeta0 in 1/s,
    p in Pa | N/m.  With ``temperature_in_kelvin`` kappa is in W/(m K) | W/K.

    Examples
    --------
    Elastic hard-sphere argon-like gas at 273.15 K (first Sonine, eta* = kappa* = 1):

    >>> r = dimensional(eta=1.0, kappa=1.0, sigma=3.6e-10, m=6.63e-26, n=2.7e25, T=273.15,
    ...                 temperature_in_kelvin=True)
    >>> round(r.eta * 1e5, 2), r.units["eta"]
    (2.15, 'Pa s')

    Glass beads (1 mm, 2500 kg/m^3) at solid fraction 0.3 and granular temperature 1e-9 J, with
    the elastic dense pressure p* = 1 + 4 phi chi (Carnahan-Starling chi(0.3) = 2.4781):

    >>> r = dimensional(p=1 + 4 * 0.3 * 2.4781, sigma=1e-3, rho_p=2500.0, phi=0.3, T=1e-9)
    >>> round(r.p, 4), r.units["p"]
    (2.2768, 'Pa')
    """
    kelvin = _validate.check_bool(temperature_in_kelvin, "temperature_in_kelvin")
    given = {"eta": eta, "kappa": kappa, "mu": mu, "zeta": zeta, "p": p, "zeta0": zeta0, "zeta_U": zeta_U,
             "lambda_": lambda_, "eta_k": eta_k, "kappa_k": kappa_k, "mu_k": mu_k}
    explicit = {key: value is not None for key, value in given.items()}
    if result is not None:
        for key in given:
            if given[key] is None and hasattr(result, key):
                given[key] = getattr(result, key)
        if dim is None:
            dim = getattr(result, "dim", None)
            if dim is None:
                dim = (getattr(result, "metadata", None) or {}).get("dim")
    dim = _validate.check_dim(3 if dim is None else dim)
    sigma_a = _positive(sigma, "sigma")
    T_in = _positive(T, "T")
    m_a, n_a, derived = _mass_and_density(result, sigma_a, m, n, rho_p, phi, dim)
    T_J = T_in * K_B if kelvin else T_in

    eta0 = np.asarray(reference_viscosity(sigma_a, m_a, T_J, dim=dim))
    kappa0 = dim * (dim + 2) / (2.0 * (dim - 1)) * eta0 / m_a
    nu0 = n_a * T_J / eta0
    scale = {"eta0": eta0, "kappa0": kappa0 * (K_B if kelvin else 1.0), "T kappa0/n": T_J * kappa0 / n_a,
             "nu0": nu0, "n T": n_a * T_J, "1": 1.0}
    values = {}
    for key, red in given.items():
        if red is None:
            values[key] = None
            continue
        if explicit[key]:
            red = _validate.check_finite(red, key, f"the reduced value {key.rstrip('_')}* [-], a finite real number")
        else:  # from ``result``: NaN marks a quantity that the solver did not compute
            red = np.asarray(red, dtype=float)
        values[key] = _out(red * scale[CONVERSIONS[key]])
    values["eta0"] = _out(eta0)
    values["kappa0"] = _out(kappa0 * (K_B if kelvin else 1.0))
    values["nu0"] = _out(nu0)
    metadata = {
        "dim": dim,
        "temperature_in_kelvin": kelvin,
        "k_B": K_B,
        "m": _out(m_a),
        "n": _out(n_a),
        **derived,
        "formulas": "eta=eta*·eta0, kappa=kappa*·kappa0, mu=mu*·T·kappa0/n, zeta=zeta*·nu0, lambda=lambda*·eta0, "
                    "p=p*·n·T, zeta0=zeta0*·nu0, zeta_U=zeta_U; "
                    "eta0=((d+2)/8)Γ(d/2)π^(-(d-1)/2)σ^(1-d)(mT)^(1/2), "
                    "kappa0=d(d+2)/(2(d-1))·eta0/m, nu0=nT/eta0 (T in J); m=rho_p·V_p, n=phi/V_p, "
                    "V_p=π^(d/2)(σ/2)^d/Γ(d/2+1)",
    }
    if result is not None and getattr(result, "metadata", None):
        metadata["source"] = dict(result.metadata)
    return DimensionalResult(values, _units(dim, kelvin), metadata)
