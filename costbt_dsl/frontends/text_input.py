"""Reading a front end's input as text: the size limit, UTF-8 decoding and the one internal-error line.

The YAML and DSL front ends read their files the same way (at most :data:`MAX_INPUT_BYTES`, UTF-8 with
an optional byte-order mark) and differ only in the codes they report; every front end reports an
unexpected exception as one ``INT001`` line instead of a traceback.
"""

from __future__ import annotations

import os
import stat
from collections.abc import Callable
from dataclasses import dataclass

from costbt_dsl.diagnostics import Diagnostic, SourceSpan, error
from costbt_dsl.ir.document import Document

__all__ = [
    "MAX_INPUT_BYTES",
    "InputCodes",
    "TextParser",
    "decode_text",
    "internal_error",
    "parse_file_with",
    "parse_text_with",
    "read_regular_file",
    "read_regular_text",
    "read_text_file",
]

#: Larger inputs are refused before parsing.
MAX_INPUT_BYTES = 64 * 1024 * 1024


@dataclass(frozen=True, slots=True)
class InputCodes:
    """The codes a front end reports for input it cannot take as text."""

    not_utf8: str
    too_large: str


def _too_large(path: str, codes: InputCodes) -> list[Diagnostic]:
    return [error(codes.too_large, "the file is too large to read", SourceSpan(path, 1, 1))]


def _decode(data: bytes, path: str, codes: InputCodes) -> tuple[str | None, list[Diagnostic]]:
    try:
        return data.decode("utf-8-sig"), []
    except UnicodeDecodeError as exc:
        return None, [error(codes.not_utf8, f"the file is not valid UTF-8 (byte {exc.start})", SourceSpan(path, 1, 1))]


def decode_text(text: str | bytes, path: str, codes: InputCodes) -> tuple[str | None, list[Diagnostic]]:
    """``text`` as a string (bytes are read as UTF-8), or None and the problem when it cannot be read."""
    if isinstance(text, bytes):
        decoded, problems = _decode(text, path, codes)
        if decoded is None:
            return None, problems
        text = decoded
    if len(text) > MAX_INPUT_BYTES:
        return None, _too_large(path, codes)
    return text, []


def read_regular_file(path: str, limit: int = MAX_INPUT_BYTES + 1) -> tuple[bytes | None, str | None]:
    """Up to ``limit`` bytes of the regular file ``path``, or None and why not, in words.

    Every front end reads its files (and their includes) through this: the file is opened without
    blocking and checked with ``fstat`` first, so a FIFO (which would block for ever) or a device
    (``/dev/zero``, read for ever) is refused as "not a regular file" instead.
    """
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except (OSError, ValueError) as exc:
        return None, (exc.strerror if isinstance(exc, OSError) else None) or str(exc)
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            return None, "not a regular file"
        with os.fdopen(fd, "rb") as f:
            fd = -1  # the file object closes it from here
            return f.read(limit), None
    except OSError as exc:
        return None, exc.strerror or str(exc)
    finally:
        if fd >= 0:
            os.close(fd)


def read_regular_text(path: str) -> tuple[str | None, str | None]:
    """The UTF-8 text of the regular file ``path`` (at most :data:`MAX_INPUT_BYTES`), or None and why not.

    For every other file costbt reads (scripts, scenarios, traces, graph.json, tables): the same
    checks as :func:`read_regular_file`, then the size limit and strict UTF-8 decoding.
    """
    data, problem = read_regular_file(path, MAX_INPUT_BYTES + 1)
    if data is None:
        return None, problem
    if len(data) > MAX_INPUT_BYTES:
        return None, f"the file is too large (more than {MAX_INPUT_BYTES:,} bytes)"
    try:
        return data.decode("utf-8"), None
    except UnicodeDecodeError as exc:
        return None, f"not UTF-8 text (byte {exc.start})"


def read_text_file(path: str, codes: InputCodes) -> tuple[str | None, list[Diagnostic]]:
    """The content of the file ``path`` as text, or None and the problem (``SRC001`` when it cannot be opened)."""
    data, problem = read_regular_file(path)
    if data is None:
        return None, [error("SRC001", f"cannot read file: {problem}", SourceSpan(path, 1, 1))]
    if len(data) > MAX_INPUT_BYTES:
        return None, _too_large(path, codes)
    return _decode(data, path, codes)


def internal_error(path: str, exc: BaseException) -> Diagnostic:
    """The one line that reports an unexpected exception while reading ``path`` (``INT001``)."""
    msg = f"internal error while reading this file ({type(exc).__name__}: {exc}); please report it"
    return error("INT001", " ".join(msg.split()), SourceSpan(path, 1, 1))


#: A front end's reader of decoded text: ``(text, path, base_dir, real path or None)`` → document and diagnostics.
TextParser = Callable[[str, str, str, "str | None"], tuple[Document | None, list[Diagnostic]]]


def parse_text_with(
    parse: TextParser, codes: InputCodes, text: str | bytes, path: str, base_dir: str | None
) -> tuple[Document | None, list[Diagnostic]]:
    """Decode ``text`` and read it with ``parse``; relative includes from ``base_dir`` (default: the cwd)."""
    decoded, problems = decode_text(text, path, codes)
    if decoded is None:
        return None, problems
    return parse(decoded, path, base_dir if base_dir is not None else os.getcwd(), None)


def parse_file_with(parse: TextParser, codes: InputCodes, path: str) -> tuple[Document | None, list[Diagnostic]]:
    """Read the file ``path`` and parse it with ``parse``; relative includes from the file's folder."""
    text, problems = read_text_file(path, codes)
    if text is None:
        return None, problems
    return parse(text, path, os.path.dirname(path) or ".", os.path.realpath(path))
