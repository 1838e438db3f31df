"""One validation layer for parameters from Python and from scenario files.

Every parameter object of headway checks its fields when it is constructed, with the checks of
this module; the scenario loader (:mod:`headway.io.scenario`) builds the same objects and re-raises
a failure under the key's dotted path in the file (``vehicle.m``, ``control.kp``). So a value is
refused with the same message whether it comes from a notebook or a TOML file, and at once,
never later as an ``AttributeError`` or ``ZeroDivisionError`` deep inside a run.
"""
from __future__ import annotations

import math
import numbers
from typing import Any, Iterable, SupportsInt, cast

__all__ = ["ParameterError", "check_number", "check_choice", "check_bool", "check_int", "reraise_under"]


class ParameterError(ValueError):
    """A parameter value that is not allowed.

    The three arguments are kept as attributes of the same names.

    Parameters
    ----------
    key : str
        The field's name, or its dotted path in a scenario file (``"vehicle.m"``).
    value : object
        The value found.
    allowed : str
        What would have been accepted.
    """

    def __init__(self, key: str, value: Any, allowed: str):
        self.key, self.value, self.allowed = key, value, allowed
        super().__init__(f"{key} = {value!r}: {allowed}")

    def __reduce__(self):  # picklable across Dask workers
        return (type(self), (self.key, self.value, self.allowed))


def check_number(key: str, v: Any, *, minimum: float | None = None, strict: bool = False,
                 maximum: float | None = None, finite: bool = True) -> float:
    """``v`` as a float, or :class:`ParameterError` naming ``key``.

    Parameters
    ----------
    key : str
        Name the error reports (a field name or dotted scenario key).
    v : object
        The value to check: a real number (not a bool; numpy scalars are accepted).
    minimum, maximum : float, optional
        Bounds; ``v <= maximum`` is required, and ``v >= minimum`` (``v > minimum`` with ``strict``).
    strict : bool
        The lower bound is strict.
    finite : bool
        Refuse ``inf`` (``False`` admits it); NaN is always refused.

    Returns
    -------
    float
        ``v`` converted to float.
    """
    if isinstance(v, bool) or not isinstance(v, numbers.Real):  # numpy scalars are Real too
        raise ParameterError(key, v, "must be a number")
    v = float(v)
    if math.isnan(v) or (finite and not math.isfinite(v)):
        raise ParameterError(key, v, "must be a finite number" if finite else "must be a number (not NaN)")
    if minimum is not None:
        if strict and not v > minimum:
            raise ParameterError(key, v, f"must be > {minimum:g}")
        if not strict and v < minimum:
            raise ParameterError(key, v, f"must be >= {minimum:g}")
    if maximum is not None and v > maximum:
        raise ParameterError(key, v, f"must be <= {maximum:g}")
    return v


def check_int(key: str, v: Any, *, minimum: int | None = None) -> int:
    """``v`` as an int (an integral number), or :class:`ParameterError`.

    Parameters
    ----------
    key : str
        Name the error reports.
    v : object
        The value: a real number with an integral value (``3`` or ``3.0``; not a bool).
    minimum : int, optional
        Smallest value allowed.

    Returns
    -------
    int
    """
    if isinstance(v, bool) or not isinstance(v, numbers.Real) or not float(v).is_integer():
        raise ParameterError(key, v, "must be an integer")
    v = int(cast(SupportsInt, v))  # typeshed's numbers.Real lacks __int__; every Real admitted here has it
    if minimum is not None and v < minimum:
        raise ParameterError(key, v, f"must be >= {minimum}")
    return v


def check_choice(key: str, v: Any, choices: Iterable) -> Any:
    """``v`` if it is one of ``choices``, else :class:`ParameterError` listing them.

    Parameters
    ----------
    key : str
        Name the error reports.
    v : object
        The value.
    choices : iterable
        The values allowed.

    Returns
    -------
    object
        ``v`` itself.
    """
    choices = tuple(choices)
    if v not in choices:
        raise ParameterError(key, v, f"must be one of {', '.join(map(repr, choices))}")
    return v


def check_bool(key: str, v: Any) -> bool:
    """``v`` if it is ``True`` or ``False``, else :class:`ParameterError`.

    Parameters
    ----------
    key : str
        Name the error reports.
    v : object
        The value (numbers, 0 and 1 included, are refused).

    Returns
    -------
    bool
    """
    if not isinstance(v, bool):
        raise ParameterError(key, v, "must be true or false")
    return v


def reraise_under(prefix: str, exc: ParameterError, error_type=ParameterError):
    """``exc`` again with its key under ``prefix`` (``"kp"`` -> ``"control.kp"``), as ``error_type``.

    Parameters
    ----------
    prefix : str
        Dotted path to put in front of the key (``""``: the key unchanged).
    exc : ParameterError
        The error to re-key.
    error_type : type
        A :class:`ParameterError` subclass taking ``(key, value, allowed)``.

    Returns
    -------
    ParameterError
        A new error of ``error_type`` (to be raised by the caller).
    """
    key = exc.key if not prefix else f"{prefix}.{exc.key}"
    return error_type(key, exc.value, exc.allowed)
