"""Checks of output paths before any work is done (the CLI's side of :mod:`halfcar_mj._io`).

Nothing is created here: a command that then fails on its input leaves no
empty folder behind. The writes themselves go through :mod:`halfcar_mj._io`.
"""

from __future__ import annotations

import os
from pathlib import Path

from halfcar_mj.errors import HalfcarError


def _existing_ancestor(path: Path) -> Path:
    p = path
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def _check_folder(option: str, path: Path, folder: Path) -> None:
    base = _existing_ancestor(folder)
    if not base.is_dir():
        raise HalfcarError(f"cannot write {option} {path}: {base} is a file, not a folder")
    if not os.access(base, os.W_OK | os.X_OK):
        raise HalfcarError(f"cannot write {option} {path}: folder {base} is not writable")


def check_file(option: str, path: str | Path) -> Path:
    """Raise a one-line error unless ``path`` can be written as a file.

    Parameters
    ----------
    option : str
        The flag, for the message (``"--json"``).
    path : str or Path
        The file to write later (its folders may be missing; they are made then).

    Returns
    -------
    Path
    """
    path = Path(path)
    if path.is_dir():
        raise HalfcarError(f"cannot write {option} {path}: it is a folder")
    _check_folder(option, path, path.parent)
    return path


def check_folder(option: str, path: str | Path) -> Path:
    """Raise a one-line error unless ``path`` can be (made and) written as a folder.

    Parameters
    ----------
    option : str
        The flag, for the message (``"--out"``).
    path : str or Path
        The folder to write into later.

    Returns
    -------
    Path
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise HalfcarError(f"cannot write {option} {path}: it exists and is not a folder")
    _check_folder(option, path, path)
    return path


def prepare_file(option: str, path: str | Path) -> Path:
    """:func:`check_file`, then make the missing folders of ``path``.

    Parameters
    ----------
    option : str
        The flag, for the message (``"--json"``).
    path : str or Path
        The file to be written.
    """
    path = check_file(option, path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise HalfcarError(f"cannot write {option} {path}: {exc.strerror or exc}") from None
    return path


def write_json(option: str, path: str | Path, data) -> Path:
    """Write ``data`` as JSON to ``path``, atomically, after :func:`prepare_file`.

    Parameters
    ----------
    option : str
        The flag, for the message (``"--json"``).
    path : str or Path
        The file to write.
    data : object
        What to write (as :func:`halfcar_mj._io.write_json` takes it).
    """
    from halfcar_mj import _io  # imports numpy: the parsers, which import this, must not

    return _io.write_json(prepare_file(option, path), data)
