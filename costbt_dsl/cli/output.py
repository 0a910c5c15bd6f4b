"""Writing a command's output file safely: regular files only, never an input, never blocking.

``open(path, "w")`` waits for ever on a FIFO nobody reads, writes into a device, and truncates the
command's own input when ``-o`` names it. :func:`write_output` opens without blocking and without
truncating, refuses anything but a regular file (``OUT002``) and a file that is one of the
command's inputs through any link (``OUT003``), and only then replaces the content; a write that
fails (a full disk, a folder that cannot be made) is ``OUT001``. :func:`check_output` makes the same
checks for a file another program (graphviz's ``dot``) writes.

Codes (each one line, located at the output, exit 1):

- ``OUT001``: the output cannot be written (its folder cannot be made, the disk is full, …);
- ``OUT002``: the output is not a regular file (a FIFO, a device, a directory);
- ``OUT003``: the output is one of the command's input files.
"""

from __future__ import annotations

import errno
import os
import stat
from collections.abc import Iterable

__all__ = ["OUTPUT_CODES", "OutputError", "check_output", "write_output"]

#: The output codes and what they mean.
OUTPUT_CODES = {
    "OUT001": "the output file cannot be written (its folder, a full disk, an I/O error)",
    "OUT002": "the output is not a regular file (a FIFO, a device, a directory): it is not written",
    "OUT003": "the output is one of the command's input files: it is not overwritten",
}


class OutputError(Exception):
    """An output that is refused or cannot be written; nothing was written into an existing file then.

    Attributes:
        code: ``OUT001``, ``OUT002`` or ``OUT003``.
        message: one line saying why.
    """

    def __init__(self, code: str, message: str) -> None:
        super().__init__(message)
        self.code = code
        self.message = message


def _key(st: os.stat_result) -> tuple[int, int]:
    return (st.st_dev, st.st_ino)


def _input_keys(inputs: Iterable[str]) -> dict[tuple[int, int], str]:
    keys: dict[tuple[int, int], str] = {}
    for name in inputs:
        try:
            keys.setdefault(_key(os.stat(name)), name)
        except (OSError, ValueError):
            continue
    return keys


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a FIFO"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def _refuse(st: os.stat_result, keys: dict[tuple[int, int], str]) -> None:
    if not stat.S_ISREG(st.st_mode):
        raise OutputError("OUT002", f"the output is {_kind(st.st_mode)}, not a regular file; write to a file")
    same = keys.get(_key(st))
    if same is not None:
        raise OutputError("OUT003", f"the output would overwrite '{same}', an input of this command; write elsewhere")


def check_output(path: str, inputs: Iterable[str] = ()) -> None:
    """Refuse ``path`` as an output (OUT002, OUT003) before another program writes it; make its folder (OUT001).

    Raises:
        OutputError: the output is not a regular file, is an input, or its folder cannot be made.
    """
    _make_folder(path)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return
    except OSError as exc:
        raise OutputError("OUT001", f"cannot write the output: {exc.strerror or exc}") from None
    _refuse(st, _input_keys(inputs))


def write_output(path: str, data: bytes, inputs: Iterable[str] = ()) -> None:
    """Replace ``path``'s content by ``data`` (its folder made), checked first as the module docstring says.

    Raises:
        OutputError: OUT001, OUT002 or OUT003; an existing file is untouched by a refusal.
    """
    keys = _input_keys(inputs)
    check_output(path)
    flags = os.O_WRONLY | os.O_CREAT | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
    created = not os.path.lexists(path)
    try:
        fd = os.open(path, flags, 0o666)
    except OSError as exc:
        if exc.errno == errno.ENXIO:  # a FIFO that appeared since the check, with no reader
            raise OutputError("OUT002", "the output is a FIFO, not a regular file; write to a file") from None
        raise OutputError("OUT001", f"cannot write the output: {exc.strerror or exc}") from None
    try:
        _refuse(os.fstat(fd), keys)
        os.set_blocking(fd, True)
        os.ftruncate(fd, 0)
        view = memoryview(data)
        while view:
            view = view[os.write(fd, view) :]
    except OutputError:
        os.close(fd)
        raise
    except OSError as exc:
        os.close(fd)
        if created:
            _unlink(path)
        raise OutputError("OUT001", f"cannot write the output: {exc.strerror or exc}") from None
    try:
        os.close(fd)
    except OSError as exc:  # a deferred write error (network file systems)
        raise OutputError("OUT001", f"cannot write the output: {exc.strerror or exc}") from None


def _make_folder(path: str) -> None:
    folder = os.path.dirname(path)
    if not folder:
        return
    try:
        os.makedirs(folder, exist_ok=True)
    except OSError as exc:
        raise OutputError("OUT001", f"cannot create the output's folder: {exc.strerror or exc}") from None


def _unlink(path: str) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass
