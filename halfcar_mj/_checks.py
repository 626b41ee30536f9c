"""Input checks shared by the whole package: one message format.

Every check raises :class:`~halfcar_mj.errors.ParameterError` (or the error
class given) with one line, ``"NAME must be RULE, got VALUE"``. Numbers are
accepted as Python or numpy scalars; booleans are refused wherever a number is
expected (``True`` is not 1 m/s). Values are printed plainly (``0.0``, not
``np.float64(0.0)``).
"""

from __future__ import annotations

import math
import numbers
import re
import tomllib
from collections.abc import Callable, Collection, Sequence
from pathlib import Path
from typing import Any, Literal, overload

import numpy as np

from halfcar_mj._names import did_you_mean, one_of_message
from halfcar_mj.errors import ParameterError

__all__ = [
    "show",
    "is_number",
    "number",
    "real",
    "string",
    "table",
    "keys",
    "read_toml",
    "parse_toml",
    "integer",
    "boolean",
    "choice",
    "vector",
    "matrix",
    "check_shape",
]


def show(value: Any, width: int = 80) -> str:
    """Short, plain text of a value for an error message, on one line.

    Parameters
    ----------
    value : Any
        The value given.
    width : int
        Longest text in characters; a longer one is cut and ends in ``"..."``.
    """
    if isinstance(value, (bool, np.bool_)):
        return repr(bool(value))
    if isinstance(value, numbers.Integral):
        return repr(int(value))
    if isinstance(value, numbers.Real):
        return repr(float(value))
    if isinstance(value, np.ndarray):
        if value.size > 8:
            return f"array of shape {value.shape}"
        text = np.array2string(value, separator=", ")
    else:
        text = repr(value)
    if not isinstance(value, str):  # a list or dict repr may span lines; a str repr cannot
        text = " ".join(text.split())
    return text if len(text) <= width else text[:width - 3] + "..."


def is_number(value: Any) -> bool:
    """True for a real scalar (Python or numpy) that is not a bool.

    Parameters
    ----------
    value : Any
    """
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


@overload
def number(
    name: str, value: Any, unit: str = "", *, low: float | None = None,
    high: float | None = None, strict: bool = False, allow_none: Literal[False] = False,
    error: type[Exception] = ParameterError,
) -> float: ...
@overload
def number(
    name: str, value: Any, unit: str = "", *, low: float | None = None,
    high: float | None = None, strict: bool = False, allow_none: bool,
    error: type[Exception] = ParameterError,
) -> float | None: ...
def number(
    name: str,
    value: Any,
    unit: str = "",
    *,
    low: float | None = None,
    high: float | None = None,
    strict: bool = False,
    allow_none: bool = False,
    error: type[Exception] = ParameterError,
) -> float | None:
    """Return ``value`` as a finite float, or raise a one-line error.

    Parameters
    ----------
    name : str
        Field name for the message (may include a source, ``"seed.toml: speed"``).
    value : Any
        The value given.
    unit : str
        Unit for the message (``"m/s"``).
    low, high : float, optional
        Bounds; ``strict`` makes ``low`` exclusive (``> low``). ``high`` is inclusive.
    allow_none : bool
        Return None for None instead of refusing it.
    error : type
        Exception class to raise.
    """
    if value is None and allow_none:
        return None
    u = f" {unit}" if unit else ""
    if not is_number(value) or not math.isfinite(float(value)):
        rule = "a finite number"
        if low is not None:
            rule += f" {'>' if strict else '>='} {low:g}"
        raise error(f"{name} must be {rule}{u}, got {show(value)}")
    v = float(value)
    if low is not None and (v <= low if strict else v < low):
        raise error(f"{name} must be {'>' if strict else '>='} {low:g}{u}, got {show(value)}")
    if high is not None and v > high:
        raise error(f"{name} must be <= {high:g}{u}, got {show(value)}")
    return v


def real(
    name: str,
    value: Any,
    unit: str = "",
    *,
    low: float | None = None,
    high: float | None = None,
    strict: bool = False,
    error: type[Exception] = ParameterError,
) -> float:
    """Return ``value`` as a finite float (never None), or raise a one-line error.

    :func:`number` without ``allow_none``: the same rules and messages, typed
    ``float`` for the caller.

    Parameters
    ----------
    name : str
        Field name for the message.
    value : Any
        The value given.
    unit : str
        Unit for the message (``"m/s"``).
    low, high : float, optional
        Bounds; ``strict`` makes ``low`` exclusive. ``high`` is inclusive.
    error : type
        Exception class to raise.
    """
    return number(name, value, unit, low=low, high=high, strict=strict, error=error)


def string(name: str, value: Any, *, empty: bool = True,
           error: type[Exception] = ParameterError) -> str:
    """Return ``value`` if it is a string (a non-empty one unless ``empty``).

    Parameters
    ----------
    name : str
        Field name for the message.
    value : Any
    empty : bool
        Accept ``""``.
    error : type
        Exception class to raise.
    """
    if not isinstance(value, str) or (not empty and not value):
        what = "a string" if empty else "a non-empty string"
        raise error(f"{name} must be {what}, got {show(value)}")
    return value


def table(name: str, value: Any, *, error: type[Exception] = ParameterError) -> dict:
    """Return ``value`` if it is a table (a dict, as TOML gives it).

    Parameters
    ----------
    name : str
        The table's name for the message (``"seed.toml: [model]"``).
    value : Any
    error : type
        Exception class to raise.
    """
    if not isinstance(value, dict):
        raise error(f"{name} must be a table, got {show(value)}")
    return value


def keys(
    where: str,
    mapping: Any,
    valid: Collection[str],
    *,
    what: str = "key",
    hint: Callable[[str], str] | None = None,
    error: type[Exception] = ParameterError,
) -> None:
    """Refuse the first key of ``mapping`` that is not in ``valid``, naming the closest one.

    The message is ``"WHERE unknown WHAT 'spedd'; expected one of A, B; did you mean
    'speed'?"`` (the suggestion only when a valid key is close, by :mod:`difflib`).

    Parameters
    ----------
    where : str
        Source and table for the message (``"seed.toml: [model]"``; may be empty).
    mapping : Mapping
        The table whose keys are checked (in their order).
    valid : collection of str
        The keys allowed.
    what : str
        What a key is, for the message (``"key"``, ``"VehicleParams field"``).
    hint : callable, optional
        Text put after the key's name (e.g. ``" (a field of the full vehicle)"``); a
        non-empty hint replaces the did-you-mean.
    error : type
        Exception class to raise.
    """
    bad = [k for k in mapping if k not in valid]
    if not bad:
        return
    key = bad[0]
    options = sorted(valid)
    extra = hint(key) if hint is not None else ""
    prefix = f"{where} " if where else ""
    close = "" if extra else did_you_mean(key, options)  # a hint says more than a near name
    raise error(f"{prefix}unknown {what} {key!r}{extra}; expected one of {', '.join(options)}"
                f"{close}")


_TOML_WHERE = re.compile(r"\s*\(at (?:line (\d+), column (\d+)|(end of document))\)\s*$")


def read_toml(path: str | Path, what: str = "a TOML file", *,
              error: type[Exception] = ParameterError) -> dict:
    """Read a TOML file, mapping every failure to one line of ``error``.

    ``"PATH: cannot read (REASON); expected WHAT"`` or ``"PATH: not valid TOML at
    line L, column C (REASON); expected WHAT"`` (line and column when tomllib
    gives them).

    Parameters
    ----------
    path : str or Path
        The file.
    what : str
        What the file should be, for the message (``"a scenario file"``).
    error : type
        Exception class to raise.

    Returns
    -------
    dict
        The parsed document.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        reason = getattr(exc, "strerror", None) or str(exc)
        raise error(f"{path}: cannot read ({reason}); expected {what}") from None
    return parse_toml(text, str(path), what, error=error)


def parse_toml(text: str, source: str, what: str = "a TOML document", *,
               error: type[Exception] = ParameterError) -> dict:
    """Parse TOML text with the message of :func:`read_toml` on a syntax error.

    Parameters
    ----------
    text : str
        The document.
    source : str
        Where it came from (the file path), for the message.
    what : str
        What the document should be, for the message.
    error : type
        Exception class to raise.
    """
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        reason = str(exc).splitlines()[0] if str(exc) else "syntax error"
        m = _TOML_WHERE.search(reason)
        at = ""
        if m:
            reason = reason[:m.start()]
            at = (" at the end of the document" if m.group(3)
                  else f" at line {m.group(1)}, column {m.group(2)}")
        raise error(f"{source}: not valid TOML{at} ({reason}); expected {what}") from None


def integer(
    name: str,
    value: Any,
    *,
    low: int | None = None,
    high: int | None = None,
    error: type[Exception] = ParameterError,
) -> int:
    """Return ``value`` as an int (Python or numpy integer, not bool), or raise.

    Parameters
    ----------
    name : str
        Field name for the message.
    value : Any
    low, high : int, optional
        Inclusive bounds.
    error : type
        Exception class to raise.
    """
    if not isinstance(value, numbers.Integral) or isinstance(value, (bool, np.bool_)):
        raise error(f"{name} must be an integer, got {show(value)}")
    v = int(value)
    if low is not None and v < low:
        raise error(f"{name} must be an integer >= {low}, got {v}")
    if high is not None and v > high:
        raise error(f"{name} must be an integer <= {high}, got {v}")
    return v


def boolean(name: str, value: Any, *, error: type[Exception] = ParameterError) -> bool:
    """Return ``value`` if it is a real boolean; strings such as ``"no"`` are refused.

    Parameters
    ----------
    name : str
        Field name for the message.
    value : Any
    error : type
        Exception class to raise.
    """
    if not isinstance(value, (bool, np.bool_)):
        raise error(f"{name} must be true or false (a boolean), got {show(value)}")
    return bool(value)


def choice(
    name: str, value: Any, options: Sequence[str], *, error: type[Exception] = ParameterError
) -> str:
    """Return ``value`` if it is one of ``options``.

    The message names the closest option when one is close
    (``"controller must be one of passive, lqr, fuzzy, got 'fuzy'; did you mean 'fuzzy'?"``).

    Parameters
    ----------
    name : str
        Field name for the message.
    value : Any
    options : sequence of str
    error : type
        Exception class to raise.
    """
    if not isinstance(value, str) or value not in options:
        raise error(one_of_message(name, value, options, shown=show(value)))
    return value


def vector(
    name: str,
    value: Any,
    n: int | None = None,
    unit: str = "",
    *,
    low: float | None = None,
    strict: bool = False,
    broadcast: bool = False,
    error: type[Exception] = ParameterError,
) -> np.ndarray:
    """Return a finite float vector of length ``n`` (a scalar is broadcast if asked).

    Raises with ``"NAME must be N finite numbers (UNIT), got VALUE"`` when the
    value is not a flat sequence of numbers of that length.

    Parameters
    ----------
    name : str
        Field name for the message.
    value : Any
        A list, tuple, 1-D array (or a scalar with ``broadcast``).
    n : int, optional
        Required length (any when None).
    unit : str
        Unit for the message.
    low, strict : optional
        Lower bound of every entry, exclusive when ``strict``.
    broadcast : bool
        Accept one number for all ``n`` entries.
    error : type
        Exception class to raise.
    """
    items = value
    if broadcast and is_number(value):
        items = [value] * (1 if n is None else n)
    if isinstance(items, np.ndarray):
        items = items.tolist() if items.ndim == 1 else None
    if not isinstance(items, (list, tuple)) or not all(is_number(v) for v in items):
        what = f"{n} finite numbers" if n is not None else "a list of finite numbers"
        u = f" ({unit})" if unit else ""
        raise error(f"{name} must be {what}{u}, got {show(value)}")
    if n is not None and len(items) != n:
        raise error(f"{name} must be {n} numbers, got {len(items)}: {show(value)}")
    out = np.array([float(v) for v in items], dtype=float)
    for i, v in enumerate(out):
        number(f"{name}[{i}]", v, unit, low=low, strict=strict, error=error)
    return out


def check_shape(name: str, array: np.ndarray, shape: tuple[int, ...],
                error: type[Exception] = ParameterError) -> None:
    """Raise ``"NAME must have shape (8, 8), found (8, 7)"`` unless the shape matches.

    Parameters
    ----------
    name : str
        Field name for the message.
    array : numpy.ndarray
    shape : tuple of int
    error : type
        Exception class to raise.
    """
    if tuple(array.shape) != tuple(shape):
        raise error(f"{name} must have shape {tuple(shape)}, found {tuple(array.shape)}")


def matrix(name: str, value: Any, shape: tuple[int, ...],
           error: type[Exception] = ParameterError) -> np.ndarray:
    """Return a finite float array of the given shape, or raise a one-line error.

    Parameters
    ----------
    name : str
        Field name for the message.
    value : Any
        Anything numpy can turn into a float array.
    shape : tuple of int
    error : type
        Exception class to raise.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise error(f"{name} must be a numeric array of shape {tuple(shape)}, "
                    f"got {show(value)}") from None
    check_shape(name, arr, shape, error)
    if not np.all(np.isfinite(arr)):
        raise error(f"{name} must be finite, found a nan or inf entry")
    return arr
