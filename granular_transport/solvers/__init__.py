"""Layer 5, the methods: one module per method, all implementing :class:`.base.Method`.

:data:`REGISTRY` maps each name to its method; :func:`granular_transport.methods`, the command-line
choices and ``docs/api.md`` are generated from it.  Adding a method is one new module here and one
entry below.
"""
from granular_transport.solvers.converged import Converged
from granular_transport.solvers.first_sonine import FirstSonine
from granular_transport.solvers.modified_sonine import ModifiedSonine
from granular_transport.solvers.radial import Radial
from granular_transport.solvers.sonine import Sonine

#: name -> method, in the order the documentation lists them.
REGISTRY = {m.name: m for m in (Converged(), FirstSonine(), ModifiedSonine(), Sonine(), Radial())}


def get(name, kind):
    """The registered method ``name`` that provides ``kind`` ("hcs" or "transport"); ValueError otherwise."""
    choices = names(kind)
    if not isinstance(name, str) or name not in choices:
        raise ValueError(f"method must be one of {', '.join(repr(c) for c in choices)} for {kind}; got {name!r}")
    return REGISTRY[name]


def names(kind=None):
    """Registered method names (providing ``kind`` if given), in registry order."""
    return tuple(n for n, m in REGISTRY.items() if kind is None or m.provides(kind))


def check_options(method, kind, given):
    """``method.check_options(kind, given)``; an option of another method names that method."""
    try:
        return method.check_options(kind, given)
    except ValueError as exc:
        unknown = [k for k, v in given.items() if v is not None
                   and k not in {o.name for o in getattr(method, kind + "_options")}]
        owners = [n for n in names(kind) if unknown and unknown[0] in
                  {o.name for o in getattr(REGISTRY[n], kind + "_options")}]
        if not owners:
            raise
        raise ValueError(f"{exc}; {unknown[0]} is an option of method {', '.join(repr(o) for o in owners)}: "
                         f"pass method={owners[0]!r}") from None
