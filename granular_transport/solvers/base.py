"""The interface every method implements, and the description of its options.

A method is one module in :mod:`granular_transport.solvers` defining a subclass of :class:`Method`
and registered in :data:`granular_transport.solvers.REGISTRY`.  It declares

- ``name`` and a one-line ``description`` (listed by :func:`granular_transport.methods` and the CLI),
- ``hcs_options`` / ``transport_options``: tuples of :class:`Option` (name, kind, range, default,
  doc); an empty tuple of ``None`` means the method does not provide that computation,

and implements ``solve_hcs(alpha, dim, **options)``,
``solve_transport(alpha, dim, quantities, **options)`` and/or ``solve_dense(alpha, dim, **options)``
(the dense-gas response of :mod:`granular_transport.enskog.response`, with ``dense_options``), each taking a checked flat float array of
alpha values and already validated options, and returning an
:class:`~granular_transport.estimate.Estimate`.  The public functions in :mod:`granular_transport.api`
validate input once (:meth:`Method.check_options`), dispatch, and apply the one convergence policy.
"""
from dataclasses import dataclass

from granular_transport.validate import check_bool, check_choice, check_int


@dataclass(frozen=True)
class Option:
    """One option of a method: its name, kind, allowed values, default and a one-line doc.

    ``kind`` is "int" (``lo`` <= value <= ``hi``), "choice" (one of ``choices``) or "bool".
    """

    name: str
    kind: str
    default: object
    doc: str
    lo: int = None
    hi: int = None
    choices: tuple = ()

    def check(self, value):
        """The validated value (the default for None); ValueError naming the option otherwise."""
        if value is None:
            return self.default
        if self.kind == "int":
            return check_int(value, self.name, self.lo, self.hi)
        if self.kind == "choice":
            return check_choice(value, self.name, self.choices)
        if self.kind == "bool":
            return check_bool(value, self.name)
        raise TypeError(f"unknown option kind {self.kind!r}")  # pragma: no cover - programming error

    def describe(self):
        """One line: name, allowed values, default, doc."""
        if self.kind == "int":
            allowed = f"integer {self.lo}..{self.hi}"
        elif self.kind == "choice":
            allowed = "one of " + ", ".join(self.choices)
        else:
            allowed = "True or False"
        return f"{self.name} ({allowed}; default {self.default!r}): {self.doc}"


class Method:
    """Base class of the methods (module docstring)."""

    name = ""
    description = ""
    #: Options of ``solve_hcs`` (None: the method does not compute the HCS on its own).
    hcs_options = None
    #: Options of ``solve_transport`` (None: no transport coefficients).
    transport_options = None
    #: Options of ``solve_dense`` (None: no dense-gas (Enskog) response).
    dense_options = None
    #: Whether the dense coefficients' errors are measured against the converged dense solution
    #: (the Sonine approximations) rather than propagated from the method's own response errors.
    dense_measured = False

    def provides(self, kind):
        """Whether the method computes ``kind`` ("hcs", "transport" or "dense")."""
        return getattr(self, kind + "_options") is not None

    def check_options(self, kind, given):
        """Validated options for ``kind`` from the user's ``given`` dict (None = not given).

        An option the method does not have is an error unless its value is None, so that nothing
        passed is silently ignored.
        """
        specs = {o.name: o for o in getattr(self, kind + "_options")}
        for key, value in given.items():
            if key not in specs and value is not None:
                have = ", ".join(specs) if specs else "none"
                raise ValueError(f"{key} is not an option of method {self.name!r} (its options: {have})")
        return {name: spec.check(given.get(name)) for name, spec in specs.items()}

    def solve_hcs(self, alpha, dim, **options):  # pragma: no cover - interface
        raise NotImplementedError

    def solve_transport(self, alpha, dim, quantities, **options):  # pragma: no cover - interface
        raise NotImplementedError

    def solve_dense(self, alpha, dim, **options):  # pragma: no cover - interface
        """The dense (Enskog) response at ``alpha``: an Estimate whose values and errors are the
        entries of :data:`granular_transport.enskog.response.RESPONSE_NAMES`."""
        raise NotImplementedError
