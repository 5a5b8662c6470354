"""Chapman-Enskog transport coefficients of a dilute granular gas of smooth inelastic hard spheres.

Public interface (all reduced quantities in the units of ``docs/theory.md``):

- :func:`hcs` -- homogeneous cooling state: Sonine coefficients a_2..a_K and cooling rate zeta*;
- :func:`transport` -- eta*, kappa*, mu*, zeta* by a named method at any Sonine order;
- :func:`closed_form` -- exact sympy expressions produced by the engine;
- :func:`methods` -- the available method names with a one-line description;
- :func:`table` -- tables of coefficients with CSV / LaTeX / JSON / Markdown export;
- :func:`dimensional` -- SI values from reduced coefficients;
- :func:`stability` -- critical wavenumbers and box sizes of the homogeneous cooling state;
- :func:`spectrum` -- eigenvalues of the linearised kinetic operator at k = 0 (kinetic modes);
- :mod:`granular_transport.dsmc` -- direct simulation Monte Carlo of the cooling state.

Importing the package is cheap: numpy only. sympy, scipy and the collision matrices are loaded on
the first request that needs them.
"""
from granular_transport.version import __version__  # noqa: E402

# The public functions live in granular_transport.api (no subpackage is named like one of them, so
# no later submodule import can rebind these attributes).  These modules import only numpy at load
# time; sympy, scipy and every matrix wait for a request.
from granular_transport.api import closed_form, hcs, method_options, methods, transport  # noqa: E402
from granular_transport.results import HCSResult, NotConvergedWarning, TransportResult  # noqa: E402
from granular_transport.io.table import Table, table  # noqa: E402
from granular_transport.units import dimensional  # noqa: E402

__all__ = ["HCSResult", "NotConvergedWarning", "Table", "TransportResult", "closed_form", "dimensional", "hcs",
           "method_options", "methods", "spectrum", "stability", "table", "transport", "__version__"]


#: Loaded on first use (they are not needed by a table or a transport call): name -> (module, attribute).
_LAZY = {"stability": ("granular_transport.hydro.stability", "stability"),
         "spectrum": ("granular_transport.hydro.spectrum", "spectrum"),
         "dsmc": ("granular_transport.dsmc", None)}


def __getattr__(name):
    if name in _LAZY:
        import importlib

        module, attr = _LAZY[name]
        mod = importlib.import_module(module)
        return mod if attr is None else getattr(mod, attr)
    raise AttributeError(f"module 'granular_transport' has no attribute {name!r}")


def __dir__():
    return __all__ + ["dsmc"]
