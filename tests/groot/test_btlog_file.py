"""BtlogFile: held until the run begins, whole records only, a write error kept (never raised into the run)."""

from __future__ import annotations

import os
from pathlib import Path

from costbt_dsl.groot.btlog import BtlogFile, BtlogWriter
from costbt_dsl.groot.cli_output import btlog_write_failure


def test_an_existing_file_is_kept_until_the_run_begins(tmp_path: Path) -> None:
    path = tmp_path / "r.btlog"
    path.write_bytes(b"previous run")
    file = BtlogFile.open(str(path))
    writer = BtlogWriter(file, "<root/>\n", wall_us=lambda: 7, on_begin=file.begin)
    assert path.read_bytes() == b"previous run"
    writer.on_tick(1, 0.0)
    assert path.read_bytes()[:18] == b"BTCPP4-FileLogger2"
    writer.record(5, 1, 2)
    assert len(path.read_bytes()) == 31 + 8  # not yet: records go out at the end of the tick
    writer.flush()
    file.close()
    assert len(path.read_bytes()) == 31 + 8 + 9


def test_a_run_that_never_began_removes_the_file_it_made(tmp_path: Path) -> None:
    path = tmp_path / "new.btlog"
    BtlogFile.open(str(path)).close()
    assert not path.exists()


def test_a_write_error_is_kept_and_reported(tmp_path: Path) -> None:
    path = tmp_path / "r.btlog"
    file = BtlogFile.open(str(path))
    writer = BtlogWriter(file, "<root/>\n", wall_us=lambda: 7, on_begin=file.begin)
    writer.begin(0.0)
    good = path.stat().st_size
    os.close(file._fd)  # the next write fails (EBADF), as a full disk would (ENOSPC)
    file._fd = os.open(str(path), os.O_RDONLY)
    writer.record(1, 1, 1)
    writer.flush()  # no exception
    assert file.error is not None
    failure = btlog_write_failure(writer)
    assert failure is not None and failure.code == "OUT001" and "last whole record" in failure.message
    file.close()
    assert path.stat().st_size == good
