"""Write files so that a failure never leaves a half-written file or clobbers the old one."""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

from ..errors import InputError


def check_output_path(path, what="output file") -> Path:
    """Fail early (InputError, exit 2) if ``path`` cannot be written."""
    path = Path(path)
    if path.is_dir():
        raise InputError(path, allowed=f"is a directory; expected a path for the {what}")
    parent = path.parent if str(path.parent) else Path(".")
    if parent.exists() and not parent.is_dir():
        raise InputError(path, allowed=f"{parent} is not a directory")
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(path, allowed=f"cannot create folder {parent} ({exc.strerror})") from None
    if not os.access(parent, os.W_OK):
        raise InputError(path, allowed=f"folder {parent} is not writable")
    if path.exists() and not os.access(path, os.W_OK):
        raise InputError(path, allowed="exists and is not writable")
    return path


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_path(path, suffix=""):
    """Yield a temporary path beside ``path``; rename it over ``path`` only on success.

    On any exception (KeyboardInterrupt included) the temporary file is removed
    and the previous ``path``, if any, is left untouched.
    """
    path = check_output_path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix or path.suffix, dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        # mkstemp makes the file private (0600); give it the mode a plain open() would,
        # or keep the mode of the file it replaces
        mode = path.stat().st_mode & 0o777 if path.exists() else 0o666 & ~_umask()
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
