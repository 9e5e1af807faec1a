"""Atomic file writes: a crash leaves the old file or the new one, never half of one.

A kill -9 between creating the temp file and renaming it leaves the temp file behind; it is
hidden (``.NAME.RANDOM.tmp``) and ``remove_stale_temps`` clears such files when a store starts.
``replacing`` is the same for a writer that streams (Pillow saving an animation);
``StagedFiles`` writes a batch (a folder of frames, a sweep) that appears whole or not at all;
``check_writable`` tells before a long batch whether its output folder can take files.
"""

from __future__ import annotations

import contextlib
import os
import re
import secrets
import stat
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import BinaryIO

# Our temp names: '.' + the target's stem + '.' + a random part + '.tmp'. The random part is
# 16 hex digits (write_atomic) or the 8 characters tempfile.mkstemp used before.
TEMP_RE = re.compile(r"^\.(?P<stem>.+)\.[a-z0-9_]{8,16}\.tmp$")
# A save takes milliseconds; a temp file this old belongs to a writer that died.
STALE_TEMP_S = 5.0


def write_atomic(path: Path, data: bytes) -> None:
    """Write to a temp file in the same folder, fsync it, rename it over ``path``, then fsync
    the folder so that the rename itself survives a power cut. Two writers at once: the last
    rename wins and neither file is torn.

    The file keeps the mode of the one it replaces; a new file gets 0666 less the umask (the
    mode any other new file gets), not tempfile's 0600."""
    with replacing(path) as f:
        f.write(data)


@contextmanager
def replacing(path: Path) -> Iterator[BinaryIO]:
    """A file open for writing under a temp name beside ``path``: renamed over ``path`` when
    the block ends (as write_atomic does), removed if the block raises."""
    folder = path.parent
    folder.mkdir(parents=True, exist_ok=True)
    tmp, fd = _create_temp(path)
    try:
        try:
            old_mode = stat.S_IMODE(os.stat(path).st_mode)
        except OSError:
            old_mode = None
        if old_mode is not None:
            os.fchmod(fd, old_mode)
        with os.fdopen(fd, "wb") as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    fsync_dir(folder)


class StagedFiles:
    """Files written under temp names now and given their names together by ``commit``:
    until then (and after ``discard``, or a failed commit) none of them is there, and the
    folders made for them are removed again. For batches whose outputs belong together."""

    def __init__(self) -> None:
        self._staged: list[tuple[Path, Path]] = []  # (temp, final)
        self._made: list[Path] = []  # folders this made, outermost first

    def add(self, path: Path, data: bytes) -> None:
        self._make_folder(path.parent)
        tmp, fd = _create_temp(path)
        self._staged.append((tmp, path))
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())

    def commit(self) -> None:
        """Rename every file to its name; if one cannot be, the ones already renamed are
        removed too, and the error raised."""
        for _, path in self._staged:
            if path.is_dir() and not path.is_symlink():
                self.discard()
                raise IsADirectoryError(f"{path} is a folder; cannot write a file there")
        done: list[Path] = []
        try:
            for tmp, path in self._staged:
                os.replace(tmp, path)
                done.append(path)
        except BaseException:
            for path in done:
                path.unlink(missing_ok=True)
            self.discard()
            raise
        for folder in {path.parent for _, path in self._staged}:
            fsync_dir(folder)
        self._staged, self._made = [], []

    def discard(self) -> None:
        for tmp, _ in self._staged:
            tmp.unlink(missing_ok=True)
        for folder in reversed(self._made):
            with contextlib.suppress(OSError):  # something else is in it now: not ours
                folder.rmdir()
        self._staged, self._made = [], []

    def _make_folder(self, folder: Path) -> None:
        missing = [p for p in (folder, *folder.parents) if not p.exists()]
        for p in reversed(missing):
            p.mkdir()
            self._made.append(p)


def check_writable(folder: Path) -> None:
    """Raise OSError (saying why) unless a file can be created in ``folder``, made if missing:
    tried for real, with a temp file, and whatever this made removed again."""
    probe = StagedFiles()
    try:
        probe.add(folder / "write-check", b"")
    finally:
        probe.discard()


def _create_temp(path: Path) -> tuple[Path, int]:
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0)
    while True:
        tmp = path.parent / f".{path.stem}.{secrets.token_hex(8)}.tmp"
        try:
            return tmp, os.open(tmp, flags, 0o666)  # the umask applies, as to any new file
        except FileExistsError:  # pragma: no cover - 64 random bits
            continue


def remove_stale_temps(folder: Path, older_than_s: float = STALE_TEMP_S) -> list[str]:
    """Remove our temp files (``TEMP_RE``, plain files only) last written more than
    ``older_than_s`` ago: leftovers of a writer killed mid-save. Returns the names removed."""
    removed: list[str] = []
    cutoff = time.time() - older_than_s
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for entry in entries:
        if not TEMP_RE.fullmatch(entry.name):
            continue
        try:
            if entry.is_file(follow_symlinks=False) and entry.stat().st_mtime < cutoff:
                os.unlink(entry.path)
                removed.append(entry.name)
        except OSError:  # gone meanwhile, or not ours to remove: leave it
            continue
    if removed:
        fsync_dir(folder)
    return removed


def fsync_dir(folder: Path) -> None:
    """Make a rename or unlink in ``folder`` durable (POSIX); harmless where unsupported."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)
