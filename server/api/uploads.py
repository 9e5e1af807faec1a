"""What every upload route shares: a raw octet-stream body read under a size limit, a checked
file name, and content-addressed atomic storage in the uploads folder."""

from __future__ import annotations

import hashlib
import re
from pathlib import Path

from fastapi import HTTPException, Request

from ..atomic import write_atomic
from .errors import write_error

FILENAME_RE = re.compile(r"^[A-Za-z0-9_\-. ]{1,128}$")


def upload_suffix(filename: str, allowed: tuple[str, ...]) -> str:
    """The lower-case suffix of a user's file name, or a 422 naming what is accepted."""
    if not FILENAME_RE.fullmatch(filename) or "." not in filename:
        raise HTTPException(422, {"error": "filename", "message": "filename must be like part.obj"})
    suffix = filename.rsplit(".", 1)[1].lower()
    if suffix not in allowed:
        raise HTTPException(
            422,
            {
                "error": "format",
                "message": f"unsupported format {suffix!r}; use one of {', '.join(allowed)}",
            },
        )
    return suffix


async def read_body(request: Request, limit: int) -> bytes:
    """The raw body (application/octet-stream), refused with 413 past ``limit`` bytes."""
    kind = request.headers.get("content-type", "").split(";")[0].strip().lower()
    if kind != "application/octet-stream":
        raise HTTPException(
            415, {"error": "content_type", "message": "send the file as application/octet-stream"}
        )
    declared = request.headers.get("content-length")
    if declared and declared.isdigit() and int(declared) > limit:
        raise HTTPException(413, {"error": "too_large", "message": f"limit is {limit} bytes"})
    chunks, size = [], 0
    async for chunk in request.stream():
        size += len(chunk)
        if size > limit:
            raise HTTPException(413, {"error": "too_large", "message": f"limit is {limit} bytes"})
        chunks.append(chunk)
    data = b"".join(chunks)
    if not data:
        raise HTTPException(422, {"error": "empty", "message": "the body is empty"})
    return data


def content_name(data: bytes, suffix: str) -> str:
    """The stored name of an upload: its content hash, so the same file is stored once."""
    return f"{hashlib.sha256(data).hexdigest()[:32]}.{suffix}"


def store(folder: Path, name: str, data: bytes, filename: str) -> Path:
    """Store atomically unless the same content (same name) is already there. A write that
    fails (a full disk: 507, else 409) names the user's ``filename``; nothing is left."""
    path = folder / name
    if not path.exists():
        try:
            write_atomic(path, data)
        except OSError as exc:
            raise write_error(f"the upload {filename}", exc) from None
    return path
