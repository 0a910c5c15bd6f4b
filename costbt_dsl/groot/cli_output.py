"""``--btlog FILE`` for the commands that run a tree (``costbt run``, ``costbt serve``): open, check, report.

The file is checked like every output (its folder made, never a FIFO, a device, a folder or one
of the run's inputs: ``OUT001``–``OUT003``, one located line, exit 1) before the run, and emptied
only when the run begins, so a refused run leaves an existing log as it was. A write that fails
during the run (a full disk) does not stop the run: the log ends after its last whole record and
``OUT001`` says so at the end (exit 1).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterable
from typing import TYPE_CHECKING

from costbt_dsl.cli.common import OutputFormat, check_output_file, fail
from costbt_dsl.diagnostics import Diagnostic, SourceSpan, error
from costbt_dsl.groot.btlog import BtlogFile, BtlogWriter

if TYPE_CHECKING:
    from costbt_dsl.loader import Loaded

__all__ = ["btlog_write_failure", "open_btlog"]


def open_btlog(
    stack: contextlib.ExitStack, path: str, loaded: Loaded, inputs: Iterable[str], fmt: OutputFormat
) -> BtlogWriter:
    """A ``.btlog`` writer for the main tree of ``loaded``, writing ``path`` (closed with ``stack``)."""
    from costbt_dsl.groot.tree_xml import tree_xml

    where = SourceSpan(path, 1, 1)
    doc = loaded.document
    if doc is None or loaded.main_tree is None:
        fail([error("BLD001", "no main tree to run: the document defines no tree", where)], fmt)
    try:
        xml = tree_xml(doc.tree_map(), loaded.main_tree, loaded.catalogue)
    except ValueError as exc:  # a missing or recursive subtree: validation has said so already
        fail([error("BLD001", str(exc), doc.span)], fmt)
    check_output_file(path, list(inputs))
    try:
        file = BtlogFile.open(path)
    except IsADirectoryError:
        fail([error("OUT002", "the output is not a regular file; write to a file", where)], fmt)
    except OSError as exc:
        fail([error("OUT001", f"cannot write the output: {exc.strerror or exc}", where)], fmt)
    stack.callback(file.close)
    return BtlogWriter(file, xml, on_begin=file.begin)


def btlog_write_failure(writer: BtlogWriter | None) -> Diagnostic | None:
    """OUT001 when writing the log failed during the run (it then ends after its last whole record)."""
    if writer is None or not isinstance(writer.sink, BtlogFile) or writer.sink.error is None:
        return None
    file = writer.sink
    assert file.error is not None
    reason = file.error.strerror or str(file.error)
    message = f"cannot write the .btlog: {reason}; it ends after its last whole record"
    return error("OUT001", message, SourceSpan(file.path, 1, 1))
