"""Input checking shared by the Python API and the command line.

Every public entry point funnels its arguments through these functions so that bad input
always produces a :class:`ValueError` naming the parameter and the allowed range.
"""
import numbers

import numpy as np

#: Dimensions for which every part of the library is implemented and tested.
SUPPORTED_DIMS = (2, 3)


def check_alpha(alpha):
    """Return ``alpha`` as a float64 array after checking 0 <= alpha <= 1 and finiteness.

    Parameters
    ----------
    alpha : float or array_like
        Normal restitution coefficient(s) [-]; the allowed range is the closed interval [0, 1].

    Returns
    -------
    numpy.ndarray
        ``alpha`` as float64 with its original shape (0-d for a scalar).

    Raises
    ------
    ValueError
        If any value is NaN, infinite, outside [0, 1], or not a real number (e.g. a string).
    """
    if isinstance(alpha, (str, bytes)):
        raise ValueError(f"alpha must be a real number in [0, 1], got the string {alpha!r}")
    try:
        arr = np.asarray(alpha)
    except Exception as exc:  # pragma: no cover - exotic objects
        raise ValueError(f"alpha must be a real number in [0, 1], got {alpha!r}") from exc
    if arr.dtype.kind == "b" or isinstance(alpha, (bool, np.bool_)):
        raise ValueError(f"alpha must be a real number in [0, 1], got a boolean {alpha!r}")
    if arr.dtype.kind not in "iuf":
        raise ValueError(f"alpha must be a real number in [0, 1], got {alpha!r} (dtype {arr.dtype})")
    arr = arr.astype(np.float64)
    if arr.size == 0:
        raise ValueError("alpha must contain at least one value in [0, 1], got an empty array")
    if not np.all(np.isfinite(arr)):
        raise ValueError("alpha must be a real number in [0, 1], got NaN or infinity")
    if np.any(arr < 0.0) or np.any(arr > 1.0):
        bad = arr[(arr < 0.0) | (arr > 1.0)].flat[0]
        raise ValueError(f"alpha must lie in [0, 1], got {bad!r}")
    return arr


def check_dim(dim, allowed=SUPPORTED_DIMS):
    """Return ``dim`` as int after checking it is one of ``allowed``."""
    if isinstance(dim, bool) or not isinstance(dim, numbers.Integral):
        if isinstance(dim, numbers.Real) and float(dim).is_integer():
            dim = int(dim)
        else:
            raise ValueError(f"dim must be one of {list(allowed)}, got {dim!r}")
    dim = int(dim)
    if dim not in allowed:
        raise ValueError(f"dim must be one of {list(allowed)}, got {dim!r}")
    return dim


def check_int(value, name, lo, hi):
    """Return ``value`` as int after checking ``lo <= value <= hi``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        if isinstance(value, numbers.Real) and not isinstance(value, bool) and float(value).is_integer():
            value = int(value)
        else:
            raise ValueError(f"{name} must be an integer in [{lo}, {hi}], got {value!r}")
    value = int(value)
    if not lo <= value <= hi:
        raise ValueError(f"{name} must be an integer in [{lo}, {hi}], got {value!r}")
    return value


def check_choice(value, name, choices):
    """Return ``value`` after checking it is one of ``choices`` (strings)."""
    if not isinstance(value, str) or value not in choices:
        raise ValueError(f"{name} must be one of {', '.join(repr(c) for c in choices)}; got {value!r}")
    return value


def check_bool(value, name):
    """Return ``value`` as bool; only genuine booleans (or numpy bools) are accepted."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    raise ValueError(f"{name} must be True or False, got {value!r}")


def check_positive_float(value, name):
    """Return ``value`` as float after checking it is finite and > 0."""
    if isinstance(value, (str, bytes, bool)) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")
    value = float(value)
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")
    return value


def check_finite(value, name, meaning="a finite real number"):
    """Return ``value`` as a float64 array after checking every element is a finite real number.

    Parameters
    ----------
    value : float or array_like
        The value(s); any shape, at least one element.
    name : str
        Parameter name used in the error message.
    meaning : str
        What the parameter is, for the error message (e.g. ``"the reduced shear viscosity
        eta* [-], a finite real number"``).

    Returns
    -------
    numpy.ndarray
        ``value`` as float64 with its original shape (0-d for a scalar).

    Raises
    ------
    ValueError
        If ``value`` is a string, a boolean, not numeric, empty, or has a NaN or infinite element.
    """
    if isinstance(value, (str, bytes, bool, np.bool_)):
        raise ValueError(f"{name} must be {meaning}, got {value!r}")
    try:
        arr = np.asarray(value)
    except Exception as exc:  # pragma: no cover - exotic objects
        raise ValueError(f"{name} must be {meaning}, got {value!r}") from exc
    if arr.dtype.kind not in "iuf":
        raise ValueError(f"{name} must be {meaning}, got {value!r}")
    arr = arr.astype(np.float64)
    if arr.size == 0:
        raise ValueError(f"{name} must be {meaning}, got an empty array")
    if not np.all(np.isfinite(arr)):
        bad = arr[~np.isfinite(arr)].flat[0]
        raise ValueError(f"{name} must be {meaning}, got {float(bad)!r}")
    return arr


def check_speeds(c, cmax=np.inf):
    """Reduced speeds ``c`` as a float64 array after checking 0 <= c <= cmax and finiteness."""
    if isinstance(c, (str, bytes, bool, np.bool_)):
        raise ValueError(f"c must be a real speed >= 0, got {c!r}")
    try:
        arr = np.asarray(c, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"c must be a real speed >= 0 (or an array of them), got {c!r}") from None
    if arr.size == 0:
        raise ValueError("c must contain at least one speed")
    if not np.all(np.isfinite(arr)) or np.any(arr < 0.0) or np.any(arr > cmax):
        bad = arr[~(np.isfinite(arr) & (arr >= 0.0) & (arr <= cmax))].flat[0]
        upper = "" if np.isinf(cmax) else f", <= {cmax:g} (the speed grid of the radial solution)"
        raise ValueError(f"c must be a speed >= 0{upper}; got {float(bad)!r}")
    return arr
