"""Section parsers shared by scenario and sweep files (one checker per kind of table).

A scenario file and a sweep file share their header (``name``, ``description``),
a path that is relative to the file's folder (a sweep's ``scenario``, a
scenario's ``[road] path``) and a table of controller options checked by
building the controller. Each is parsed here, once, with
:class:`~halfcar_mj.errors.ScenarioError` messages on one line naming the file,
the key, the value and what was expected.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from halfcar_mj import _checks
from halfcar_mj.errors import ParameterError, ScenarioError

__all__ = ["header", "file_path", "check_controller", "first_line"]


def header(src: str, data: dict, *, empty: bool = True) -> tuple[str, str]:
    """``(name, description)`` of a file: ``name`` defaults to the file's stem.

    Parameters
    ----------
    src : str
        The file (or ``"<dict>"``), for the messages; its stem is the default name.
    data : dict
        The parsed document.
    empty : bool
        Accept ``name = ""``.
    """
    name = _checks.string(f"{src}: name", data.get("name", Path(src).stem), empty=empty,
                          error=ScenarioError)
    description = _checks.string(f"{src}: description", data.get("description", ""),
                                 error=ScenarioError)
    return name, description


def file_path(src: str, key: str, value: Any, base_dir: Path | None) -> Path:
    """The file a key names, a relative path taken from ``base_dir`` (the file's folder).

    Parameters
    ----------
    src : str
        The file the key is in, for the message.
    key : str
        The key (``"[road] path"``), for the message.
    value : Any
        The key's value: a non-empty string.
    base_dir : Path or None
        Folder of the file holding the key (itself relative to the working
        folder or absolute); None takes a relative path from the working folder.

    Returns
    -------
    Path
        The resolved path, absolute (symbolic links kept).

    Raises
    ------
    ScenarioError
        ``"SRC: KEY = 'VALUE' names no file (looked for RESOLVED)"`` when the
        file does not exist.
    """
    text = _checks.string(f"{src}: {key}", value, empty=False, error=ScenarioError)
    path = Path(text).expanduser()
    if not path.is_absolute() and base_dir is not None:
        path = Path(base_dir) / path
    path = path.absolute()  # the same file whatever the working folder later (workers)
    if not path.is_file():
        raise ScenarioError(f"{src}: {key} = {text!r} names no file (looked for {path}); "
                            "expected an existing file, relative paths taken from the "
                            "folder of the file that names it")
    return path


def first_line(exc: BaseException) -> str:
    """The first line of the message of ``exc`` (its repr when the message is empty)."""
    text = str(exc).strip()
    return text.splitlines()[0] if text else repr(exc)


def check_controller(src: str, where: str, name: str, vehicle: Any,
                     options: dict) -> None:
    """Build controller ``name`` on ``vehicle`` with ``options`` to check them.

    Parameters
    ----------
    src : str
        The file, for the message.
    where : str
        The table, for the message (``"[controllers.lqr]"``).
    name : str
        Controller name.
    vehicle : vehicle parameters
        The car the controller is designed on.
    options : dict
        Its keyword options.

    Raises
    ------
    ScenarioError
        ``"SRC: WHERE REASON"`` with the first line of the controller's own error.
    """
    # Lazy: the controllers (and what they import) load only when a file has controller options.
    from halfcar_mj.controllers import make

    try:
        make(name, vehicle, **options)
    except (ParameterError, TypeError, ValueError) as exc:
        raise ScenarioError(f"{src}: {where} {first_line(exc)}") from None
