"""Moderately dense granular gas: Enskog kinetic theory at Navier-Stokes order.

Extends the dilute Chapman-Enskog coefficients of the package to the Enskog equation of a gas
of smooth inelastic hard spheres (d = 3) or disks (d = 2) at packing fraction phi with the
contact value chi(phi) of the pair distribution (Garzó & Dufty, Phys. Rev. E 59, 5895 (1999)).
The derivation is in ``docs/theory.md`` (Enskog); the public entry point is
``granular_transport.transport(alpha, phi=...)`` (:mod:`granular_transport.dense`).

Modules (import them explicitly; nothing is imported here, so ``import granular_transport``
stays cheap):

- :mod:`granular_transport.enskog.chi` -- contact-value models chi(phi) with exact
  d ln chi / d phi, and the resolver ``contact_value``;
- :mod:`granular_transport.enskog.response` -- every dense coefficient at any phi from a few
  functions of alpha (the *response* each method provides);
- :mod:`granular_transport.enskog.first_sonine` -- dense first Sonine (GD99) from the package's
  dilute engine plus exact collisional-transfer integrals;
- :mod:`granular_transport.enskog.modified_sonine` -- dense modified Sonine (Garzó, Tenneti,
  Subramaniam & Hrenya 2012);
- :mod:`granular_transport.enskog.sonine_response` -- the Sonine Galerkin response at any order;
- :mod:`granular_transport.enskog.radial_response` -- the Sonine-free (converged) response;
- :mod:`granular_transport.enskog.gd99_first_sonine` -- the published 3D first-Sonine set, typed
  from its published transcription, used only as an independent test oracle.
"""
