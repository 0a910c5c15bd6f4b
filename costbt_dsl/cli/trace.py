"""``costbt trace import RUN.btlog -o T.jsonl`` and ``costbt trace export T.jsonl --tree FILE -o RUN.btlog``.

Between BehaviorTree.CPP's FileLogger2 logs (which Groot2 replays) and costbt's JSONL trace (which
``costbt diagram --trace`` and ``costbt plot`` read): statuses and their times; see
:mod:`costbt_dsl.groot.btlog_read` for how ticks and times are mapped, and docs/groot2.md.
"""

from __future__ import annotations

import json
import os
import sys
from enum import Enum
from typing import Annotated

import typer

from costbt_dsl.cli.common import (
    AllowUnknownOption,
    OutputFormat,
    check_path_option,
    fail,
    load_backend,
    load_for_run,
    make_factory,
    usage_error,
    write_text,
)
from costbt_dsl.diagnostics import SourceSpan, error

__all__ = ["trace_app"]

trace_app = typer.Typer(
    name="trace",
    help="Convert run logs: BT.CPP/Groot2 .btlog files to costbt traces and back.",
    no_args_is_help=True,
    rich_markup_mode=None,
)


class LogFormat(str, Enum):
    """What ``trace export`` writes."""

    btlog = "btlog"


def _read_bytes(path: str, code: str, what: str) -> bytes:
    """The content of the regular file ``path``; one located line and exit 1 when it cannot be read."""
    import stat

    try:
        with open(path, "rb", opener=lambda p, f: os.open(p, f | getattr(os, "O_NONBLOCK", 0))) as fh:
            if not stat.S_ISREG(os.fstat(fh.fileno()).st_mode):
                fail([error(code, f"cannot read the {what}: not a regular file", SourceSpan(path, 1, 1))])
            return fh.read()
    except OSError as exc:
        fail([error(code, f"cannot read the {what}: {exc.strerror or exc}", SourceSpan(path, 1, 1))])


@trace_app.command("import")
def import_cmd(
    log: Annotated[str, typer.Argument(help="A .btlog written by BT.CPP's FileLogger2 or by costbt.", metavar="RUN")],
    output: Annotated[str, typer.Option("-o", "--output", help="The JSON Lines trace to write.")],
) -> None:
    """Write a .btlog's status changes as a costbt JSON Lines trace (for costbt diagram --trace, costbt plot).

    Each distinct timestamp of the log becomes a root tick call; `time` is seconds since the log's t0.

    Example:

        costbt trace import out/run.btlog -o out/run.jsonl
    """
    from costbt_dsl.groot.btlog_read import BtlogError, parse_btlog, trace_events

    check_path_option(output, "-o")
    data = _read_bytes(log, "LOG001", ".btlog")
    try:
        parsed = parse_btlog(data)
        lines = [json.dumps(ev, separators=(",", ":")) for ev in trace_events(parsed)]
    except BtlogError as exc:
        fail([error(exc.code, exc.message, SourceSpan(log, 1, 1))])
    write_text(output, "\n".join(lines) + "\n", [log])
    cut = f" (a cut record of {parsed.trailing} bytes at the end was ignored)" if parsed.trailing else ""
    sys.stdout.write(f"{len(parsed.records)} status change(s) written to {output}{cut}\n")


@trace_app.command("export")
def export_cmd(
    trace: Annotated[str, typer.Argument(help="A costbt JSON Lines trace (costbt run --trace).", metavar="TRACE")],
    tree: Annotated[str, typer.Option("--tree", help="The document the trace was run from.")],
    output: Annotated[str, typer.Option("-o", "--output", help="The .btlog to write.")],
    to: Annotated[LogFormat, typer.Option("--to", help="btlog (BT.CPP FileLogger2, for Groot2).")] = LogFormat.btlog,
    backend: Annotated[
        str,
        typer.Option("--backend", help="The backend the trace was run on (its node types are in the XML's models)."),
    ] = "dry-run",
    allow_unknown: AllowUnknownOption = False,
) -> None:
    """Write a costbt trace's status changes as a .btlog that Groot2 replays (the tree's XML embedded).

    t0 is the trace file's modification time; each record's time is the trace's `time` minus that
    of its first tick.

    Example:

        costbt trace export out/run.jsonl --tree trees/paper/experiment.xml -o out/run.btlog
    """
    from costbt_dsl.groot.btlog import encode_header, encode_record
    from costbt_dsl.groot.btlog_read import BtlogError, records_from_trace
    from costbt_dsl.groot.tree_xml import groot_tree

    del to  # one format so far
    check_path_option(output, "-o")
    if not output.endswith(".btlog"):
        usage_error(f"-o needs a file name ending in .btlog (Groot2 recognises the log by it), not '{output}'")
    from costbt_dsl.backend import backend_factory

    factory = backend_factory(load_backend(backend), make_factory(None, OutputFormat.text))
    loaded, _diags = load_for_run(tree, set(), allow_unknown, OutputFormat.text, factory)
    assert loaded.document is not None and loaded.main_tree is not None
    made = groot_tree(loaded.document.tree_map(), loaded.main_tree, loaded.catalogue)
    text = _read_bytes(trace, "LOG001", "trace").decode("utf-8", errors="replace")
    events = []
    for number, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        try:
            events.append(json.loads(line))
        except json.JSONDecodeError as exc:
            fail([error("LOG004", f"not a costbt trace: {exc.msg}", SourceSpan(trace, number, exc.colno))])
    if not events or not isinstance(events[0], dict) or events[0].get("event") != "start":
        fail([error("LOG004", "not a costbt trace: the first event is not 'start'", SourceSpan(trace, 1, 1))])
    if events[0].get("tree") != loaded.main_tree:
        message = f"the trace is of tree '{events[0].get('tree')}', not of '{loaded.main_tree}' ({tree})"
        fail([error("LOG004", message, SourceSpan(trace, 1, 1))])
    try:
        records = list(
            records_from_trace((e for e in events if isinstance(e, dict)), {n.path: n.uid for n in made.nodes})
        )
    except BtlogError as exc:
        fail([error(exc.code, exc.message, SourceSpan(trace, 1, 1))])
    t0 = int(os.stat(trace).st_mtime * 1_000_000)
    data = encode_header(made.xml, t0) + b"".join(encode_record(*r) for r in records)
    from costbt_dsl.cli.output import OutputError, write_output

    try:
        write_output(output, data, [trace, tree])
    except OutputError as exc:
        fail([error(exc.code, exc.message, SourceSpan(output, 1, 1))])
    sys.stdout.write(f"{len(records)} status change(s) written to {output}\n")
