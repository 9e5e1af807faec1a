"""GLSL source assembly: ``#include``, injected defines and ``#line`` bookkeeping.

Every file taking part in a program gets a small integer id K and the assembled text carries
``#line (K * LINE_STRIDE + N) K`` directives. The line number alone then names the file and
the line the user sees, whatever was included or injected above it: Mesa does not keep the
source-string number of ``#line`` reliably in its messages (seen: an error inside an included
file reported as source 0), but it does keep line numbers. ``shader_errors`` decodes the
driver's messages back into ``{file, line, stage, message}``.

Conventions (documented in shaders/README.md):
- stage files start with ``#version 330 core``; included files may have a ``#version`` line too
  (it is dropped when included, so a library file can also be checked on its own);
- ``#include "lib/name.glsl"`` paths are relative to the shaders folder, each file is included at
  most once per program (an implicit include guard), a cycle is an error;
- a ``#pragma libraries`` line includes the program's listed libraries (ProgramSpec.libraries)
  there, so a generic stage (post/fused.frag) takes the files its caller names;
- defines are injected right after ``#version``.
"""

from __future__ import annotations

import hashlib
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

SHADER_SUFFIXES = (".vert", ".frag", ".geom", ".glsl")
# Used with fullmatch ('$' alone matches before a final newline). Bounded so that no name
# reaches the OS limits (255 bytes a name): the OS's "file name too long" is no message.
SHADER_PATH_RE = re.compile(
    r"^[A-Za-z0-9_\-]{1,64}(/[A-Za-z0-9_\-]{1,64}){0,7}\.(vert|frag|geom|glsl)$"
)
INCLUDE_RE = re.compile(r'^\s*#\s*include\s+"([^"]+)"\s*(//.*)?$')
# Where a program's listed libraries (ProgramSpec.libraries) are included.
LIBRARIES_RE = re.compile(r"^\s*#\s*pragma\s+libraries\s*(//.*)?$")
VERSION_RE = re.compile(r"^\s*#\s*version\s+(\d+)(\s+\w+)?\s*$")
MAX_SOURCE_BYTES = 256 * 1024
LINE_STRIDE = 100_000  # no shader file may be this long


@dataclass
class SourceError(Exception):
    """A problem found before the driver sees the source (missing file, include cycle...)."""

    file: str
    line: int
    stage: str
    message: str

    def __str__(self) -> str:
        return f"{self.file}:{self.line}: {self.message}"

    def as_dict(self) -> dict[str, object]:
        return {"file": self.file, "line": self.line, "stage": self.stage, "message": self.message}


def check_shader_path(path: str) -> str:
    """A normalised shader path, or ValueError: relative, inside shaders/, a known suffix."""
    if not isinstance(path, str) or not SHADER_PATH_RE.fullmatch(path):
        raise ValueError(
            f"invalid shader path {shown(path)}: use a relative path like 'lib/name.glsl' of at "
            "most 8 parts of 1-64 letters, digits, '_' and '-', ending in one of "
            f"{', '.join(SHADER_SUFFIXES)}"
        )
    return str(PurePosixPath(path))


def shown(text: object, limit: int = 80) -> str:
    """A user's name for a message: repr'd (control characters visible), cut when long."""
    r = repr(text)
    return r if len(r) <= limit else f"{r[: limit - 5]}...{r[-1]} ({len(str(text))} characters)"


class ShaderReadError(Exception):
    """A shader file that exists but cannot be read; the message names it relative to the
    shaders folder (never the server's absolute path)."""


class ShaderFiles:
    """Reads shader files from disk, with per-request overrides taking precedence; ``stages``
    (a preset's ``stages``) replaces a stage file of any program by another file."""

    def __init__(
        self,
        root: Path,
        overrides: Mapping[str, str] | None = None,
        stages: Mapping[str, str] | None = None,
    ) -> None:
        self.root = root
        self.overrides = dict(overrides or {})
        self.stages = dict(stages or {})
        self._signature: str | None = None
        # A stamp per file, taken once: an instance serves one frame (Renderer.render makes
        # one each time), whose every draw asks for its programs' files.
        self._stamps: dict[str, tuple[int, int] | None] = {}

    def signature(self) -> str:
        """What, beside the files on disk, decides the programs built from here: the overrides'
        texts and the stage redirections (a digest, computed once)."""
        if self._signature is None:
            h = hashlib.sha256()
            for name, text in sorted(self.overrides.items()):
                h.update(f"{len(name)}:{name}{len(text)}:".encode())
                h.update(text.encode())
            h.update(repr(sorted(self.stages.items())).encode())
            self._signature = h.hexdigest()
        return self._signature

    def stamp(self, path: str) -> tuple[int, int] | None:
        """A file's (mtime_ns, size) on disk, (0, 0) for an override (its text is in the
        signature), None when it cannot be read: what proves an assembled source is current.
        Read once per instance."""
        if path in self.overrides:
            return (0, 0)
        if path not in self._stamps:
            try:
                st = (self.root / path).stat()
                self._stamps[path] = (st.st_mtime_ns, st.st_size)
            except OSError:
                self._stamps[path] = None
        return self._stamps[path]

    def edited(self, files: tuple[str, ...], stages: list[str]) -> bool:
        """Whether a program of these source ``files`` and stage paths holds edited GLSL (an
        override, or a stage redirected to another file) rather than only the project's."""
        return any(f in self.overrides for f in files) or any(s in self.stages for s in stages)

    def stage(self, path: str) -> str:
        """The file a program's stage ``path`` is built from: itself unless redirected."""
        return self.stages.get(path, path)

    def read(self, path: str) -> str | None:
        """The source of ``path`` (relative to the root), None when there is no such file, or
        ShaderReadError when it cannot be read (not UTF-8, no permission, any other OSError)."""
        if path in self.overrides:
            return self.overrides[path]
        file = self.root / path
        try:
            return file.read_text(encoding="utf-8")
        except (FileNotFoundError, NotADirectoryError, IsADirectoryError):
            return None
        except UnicodeDecodeError:
            raise ShaderReadError(f"shader file {path!r} is not UTF-8 text") from None
        except OSError as exc:  # permissions, a name too long, a loop of links...
            reason = exc.strerror or type(exc).__name__
            raise ShaderReadError(f"shader file {path!r} cannot be read: {reason}") from None


@dataclass(frozen=True)
class AssembledSource:
    text: str
    files: tuple[str, ...]  # index = the source-string id used in #line

    def locate(self, line: int) -> tuple[str, int]:
        """Map a line number from a driver message to (file, line in that file)."""
        index, local = divmod(line, LINE_STRIDE)
        if 0 <= index < len(self.files):
            return self.files[index], local
        return self.files[0], line


def assemble(
    files: ShaderFiles,
    path: str,
    stage: str,
    defines: Mapping[str, object] | None = None,
    libraries: tuple[str, ...] = (),
) -> AssembledSource:
    """Assemble one stage's source: resolve includes, inject defines, add #line directives.
    ``libraries`` are included where the file has its ``#pragma libraries`` line, as #include
    lines there would be (a fused post pass's effects: render/fusion.py)."""
    ids: dict[str, int] = {}
    out: list[str] = []
    included: set[str] = set()

    def file_id(name: str) -> int:
        return ids.setdefault(name, len(ids))

    try:
        main = files.read(path)
    except ShaderReadError as exc:
        raise SourceError(path, 0, stage, str(exc)) from None
    if main is None:
        raise SourceError(path, 0, stage, f"shader file {path!r} not found")
    lines = main.splitlines()
    if not lines or not VERSION_RE.fullmatch(lines[0]):
        raise SourceError(path, 1, stage, "the first line must be a #version directive")
    out.append(lines[0].strip())
    for name, value in (defines or {}).items():
        out.append(f"#define {name} {_define_value(value)}")
    file_id(path)
    included.add(path)

    def emit(name: str, body: list[str], start: int, stack: tuple[str, ...]) -> None:
        me = file_id(name)
        if len(body) >= LINE_STRIDE:
            raise SourceError(name, LINE_STRIDE, stage, "file is too long")
        out.append(f"#line {me * LINE_STRIDE + start} {me}")
        for number, text in enumerate(body[start - 1 :], start=start):
            match = INCLUDE_RE.fullmatch(text)
            if match:
                include(name, number, match.group(1), stack)
            elif LIBRARIES_RE.fullmatch(text):
                for library in libraries:
                    include(name, number, library, stack)
            else:
                out.append(text)
                continue
            # Keep the include line itself (as a blank) so that numbering stays 1:1.
            out.append(f"#line {me * LINE_STRIDE + number} {me}")
            out.append("")

    def include(name: str, number: int, target: str, stack: tuple[str, ...]) -> None:
        """``target`` in place of line ``number`` of ``name`` (once per program)."""
        try:
            target = check_shader_path(target)
        except ValueError as exc:
            raise SourceError(name, number, stage, str(exc)) from None
        if target in stack:
            cycle = " -> ".join((*stack, target))
            raise SourceError(name, number, stage, f"include cycle: {cycle}")
        if target in included:
            return
        included.add(target)
        try:
            source = files.read(target)
        except ShaderReadError as exc:
            raise SourceError(name, number, stage, str(exc)) from None
        if source is None:
            raise SourceError(name, number, stage, f"included file {target!r} not found")
        inc = source.splitlines()
        first = 2 if inc and VERSION_RE.fullmatch(inc[0]) else 1
        if first == 2:
            inc[0] = ""
        emit(target, inc, first, (*stack, target))

    emit(path, lines, 2, (path,))
    text = "\n".join(out) + "\n"
    if len(text.encode()) > 4 * MAX_SOURCE_BYTES:
        raise SourceError(path, 0, stage, "assembled source is too large")
    ordered = tuple(sorted(ids, key=ids.__getitem__))
    return AssembledSource(text, ordered)


def _define_value(value: object) -> str:
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, float):
        return repr(value) if "." in repr(value) or "e" in repr(value) else f"{value}.0"
    text = str(value)
    if "\n" in text:
        raise ValueError("a define value must be one line")
    return text
