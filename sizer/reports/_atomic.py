"""Write files so that a failed or interrupted run never leaves a half-written file, never
clobbers the previous one and never leaves a folder it created.

Every output goes through :func:`atomic_path`: it is written to a temporary file beside
its destination. Inside :func:`staged_outputs` (the command line runs every command in
one) the temporary files are renamed into place together when the command has finished,
and only if no interrupt was received; on any failure they are removed, with the folders
made for them. Outside it, each file is renamed as soon as it is written.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

from .. import _interrupt
from ..errors import InputError

_active: list = []      # the stager of the running command, if any


def _same_file(a: Path, b: Path) -> bool:
    try:
        if a.exists() and b.exists():
            return os.path.samefile(a, b)
        return a.resolve() == b.resolve()
    except OSError:
        return False


def check_output_path(path, what="output file", inputs=()) -> Path:
    """Fail early (InputError, exit 2) if ``path`` cannot be written; create nothing.

    The folder may be missing, but then the nearest existing folder above it must be a
    writable folder. ``inputs`` are the run's input files: the output may not be one.
    """
    path = Path(path)
    if path.is_dir():
        raise InputError(path, allowed=f"is a directory; expected a path for the {what}")
    parent = path.parent if str(path.parent) else Path(".")
    existing = parent
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        raise InputError(path, allowed=f"{existing} is not a directory")
    if not os.access(existing, os.W_OK | os.X_OK):
        if existing == parent:
            raise InputError(path, allowed=f"folder {parent} is not writable")
        raise InputError(path, allowed=f"cannot create folder {parent}: {existing} is not writable")
    if path.exists() and not path.is_file():
        raise InputError(path, allowed=f"exists and is not a regular file (a device, a pipe ...); the {what} "
                         "needs a path for a file")
    if path.exists() and not os.access(path, os.W_OK):
        raise InputError(path, allowed="exists and is not writable")
    for source in inputs:
        if source is not None and _same_file(path, Path(source)):
            raise InputError(path, allowed=f"is an input file of this run; the {what} would overwrite it: "
                             "give another output path")
    # os.access says yes to root everywhere, /proc and /sys included: create (and remove) a file
    # there, as the run will, so that a folder that takes no files fails now and not at the end
    try:
        fd, probe = tempfile.mkstemp(prefix=".sizer-probe-", dir=existing)
    except OSError as exc:
        raise InputError(path, allowed=f"no file can be created in {existing} ({exc.strerror})") from None
    os.close(fd)
    os.unlink(probe)
    return path


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


class OutputStager:
    """Output files of one run: staged under temporary names, renamed into place at the end.

    ``stage(path)`` gives the temporary path to write; ``commit()`` renames every staged
    file into place (never after an interrupt); ``discard()`` removes them and any folder
    made for them.
    """

    def __init__(self):
        self._staged: list[tuple[Path, Path]] = []
        self._created: list[Path] = []

    def stage(self, path, suffix="") -> Path:
        path = check_output_path(path)
        missing = []
        folder = path.parent if str(path.parent) else Path(".")
        while not folder.exists():
            missing.append(folder)
            folder = folder.parent
        try:
            for f in reversed(missing):
                f.mkdir()
                self._created.append(f)
        except OSError as exc:
            raise InputError(path, allowed=f"cannot create folder {f} ({exc.strerror})") from None
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix or path.suffix, dir=path.parent)
        os.close(fd)
        self._staged.append((Path(tmp), path))
        return Path(tmp)

    def drop(self, tmp) -> None:
        """Forget (and remove) one staged file whose writing failed."""
        for item in list(self._staged):
            if item[0] == Path(tmp):
                self._staged.remove(item)
                with contextlib.suppress(OSError):
                    os.unlink(item[0])

    @property
    def paths(self) -> list[Path]:
        return [p for _, p in self._staged]

    def commit(self) -> None:
        _interrupt.check()          # an interrupted run changes no output file
        with _interrupt.deferred():
            for tmp, path in self._staged:
                # mkstemp makes the file private (0600); give it the mode a plain open() would,
                # or keep the mode of the file it replaces
                mode = path.stat().st_mode & 0o777 if path.exists() else 0o666 & ~_umask()
                os.chmod(tmp, mode)
                os.replace(tmp, path)
            self._staged, self._created = [], []

    def discard(self) -> None:
        for tmp, _ in self._staged:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
        for folder in reversed(self._created):
            with contextlib.suppress(OSError):
                folder.rmdir()          # only if empty: never a folder with someone's files
        self._staged, self._created = [], []


@contextlib.contextmanager
def staged_outputs():
    """Stage every :func:`atomic_path` write inside the block; rename them all at its end.

    Nested blocks join the outer one, which commits.
    """
    if _active:
        yield _active[-1]
        return
    stager = OutputStager()
    _active.append(stager)
    try:
        yield stager
        stager.commit()
    except BaseException:
        stager.discard()
        raise
    finally:
        _active.remove(stager)


@contextlib.contextmanager
def atomic_path(path, suffix=""):
    """Yield a temporary path beside ``path``; it replaces ``path`` only when the run succeeds.

    On any exception (KeyboardInterrupt included) the temporary file is removed and the
    previous ``path``, if any, is left untouched.
    """
    with staged_outputs() as stager:
        tmp = stager.stage(path, suffix)
        try:
            yield tmp
        except BaseException:
            stager.drop(tmp)
            raise
