"""Direct simulation Monte Carlo of the granular gas (independent check of the kinetic theory).

:func:`hcs` simulates the homogeneous cooling state (:mod:`granular_transport.dsmc.homogeneous`);
:func:`transport` measures eta*, kappa*, mu* by Green-Kubo in the same simulation
(:mod:`granular_transport.dsmc.green_kubo`); :func:`relaxation_rate` measures the decay rate of a tensor
(shear) or scalar (a2) perturbation of the HCS against the k = 0 kinetic spectrum
(:mod:`granular_transport.dsmc.relaxation`). The compiled collision loops
(:mod:`granular_transport.dsmc.kernels`: the chain and the HCS run;
:mod:`granular_transport.dsmc.gk_kernels`: the Green-Kubo run) need numba (extra ``fast``) and are
imported only when used. ``docs/dsmc.md`` describes the scheme and its validation.
"""
from granular_transport.dsmc.homogeneous import (BACKENDS, SCHEMES, DSMCResult, hcs, numba_available, tail_slope,
                                                 zeta_prefactor)
from granular_transport.dsmc.green_kubo import GreenKuboResult, transport
from granular_transport.dsmc.relaxation import RelaxationResult, relaxation_rate

__all__ = ["BACKENDS", "SCHEMES", "DSMCResult", "GreenKuboResult", "RelaxationResult", "hcs", "numba_available",
           "relaxation_rate", "tail_slope", "transport", "zeta_prefactor"]
