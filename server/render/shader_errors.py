"""Turn a driver's compile/link log into structured errors pointing at the user's files."""

from __future__ import annotations

import re
from dataclasses import dataclass

from .shader_source import AssembledSource

# moderngl prefixes each stage's log with its name and a row of '='.
SECTION_RE = re.compile(r"^(vertex_shader|fragment_shader|geometry_shader|Program)\s*$")
STAGE_NAMES = {
    "vertex_shader": "vertex",
    "fragment_shader": "fragment",
    "geometry_shader": "geometry",
    "Program": "link",
}
# Mesa: "0:12(5): error: msg"; NVIDIA: "0(12) : error C0000: msg"; AMD/ANGLE: "ERROR: 0:12: msg"
MESSAGE_RES = (
    re.compile(
        r"^(?P<src>\d+):(?P<line>\d+)\((?P<col>\d+)\):\s*(?P<sev>error|warning)\S*:?\s*(?P<msg>.*)$"
    ),
    re.compile(
        r"^(?P<src>\d+)\((?P<line>\d+)\)\s*:\s*(?P<sev>error|warning)\s*\w*:\s*(?P<msg>.*)$"
    ),
    re.compile(r"^(?P<sev>ERROR|WARNING):\s*(?P<src>\d+):(?P<line>\d+):\s*(?P<msg>.*)$"),
)


@dataclass(frozen=True)
class ShaderError:
    file: str | None
    line: int | None
    stage: str
    message: str
    severity: str = "error"
    column: int | None = None

    def as_dict(self) -> dict[str, object]:
        return {
            "file": self.file,
            "line": self.line,
            "column": self.column,
            "stage": self.stage,
            "severity": self.severity,
            "message": self.message,
        }


class ShaderBuildError(Exception):
    """A program failed to compile or link; ``errors`` say where."""

    def __init__(self, errors: list[ShaderError]) -> None:
        super().__init__("; ".join(f"{e.file}:{e.line}: {e.message}" for e in errors))
        self.errors = errors


def parse_log(log: str, sources: dict[str, AssembledSource]) -> list[ShaderError]:
    """Parse moderngl's exception text; ``sources`` maps stage name ('vertex'...) to its source."""
    errors: list[ShaderError] = []
    stage = "link"
    for raw in log.splitlines():
        line = raw.strip()
        if not line or set(line) == {"="} or line.startswith("GLSL "):
            continue
        section = SECTION_RE.match(line)
        if section:
            stage = STAGE_NAMES[section.group(1)]
            continue
        errors.append(_parse_line(line, stage, sources.get(stage)))
    if not errors:
        errors.append(ShaderError(None, None, stage, log.strip() or "unknown shader error"))
    # Warnings alone do not fail a build; keep them only beside real errors.
    return [e for e in errors if e.severity == "error"] + [
        e for e in errors if e.severity != "error"
    ]


def _parse_line(line: str, stage: str, source: AssembledSource | None) -> ShaderError:
    for pattern in MESSAGE_RES:
        match = pattern.match(line)
        if match and source is not None:
            file, local = source.locate(int(match.group("line")))
            col = match.groupdict().get("col")
            return ShaderError(
                file,
                local,
                stage,
                match.group("msg").strip(),
                match.group("sev").lower(),
                int(col) if col else None,
            )
    # Link errors and unrecognised formats carry no position.
    message = re.sub(r"^(error|ERROR):\s*", "", line)
    file = source.files[0] if source is not None else None
    return ShaderError(file if stage != "link" else None, None, stage, message)
