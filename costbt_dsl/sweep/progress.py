"""A progress report on stderr: a bar redrawn in place on a terminal, plain ``k/n`` lines otherwise."""

from __future__ import annotations

from typing import IO

__all__ = ["Progress"]

_WIDTH = 30


class Progress:
    """Reports ``done`` of ``total`` runs.

    Args:
        total: how many runs there are.
        stream: where to write (stderr).
        tty: redraw one line with a bar (a terminal) or write a line per update; default: ``stream.isatty()``.
    """

    def __init__(self, total: int, stream: IO[str], tty: bool | None = None) -> None:
        self.total = total
        self.stream = stream
        self.tty = stream.isatty() if tty is None else tty
        self.done = 0
        self.failed = 0

    def advance(self, failed: bool = False) -> None:
        """One more run finished (``failed``: it ended in an error)."""
        self.done += 1
        self.failed += 1 if failed else 0
        note = f", {self.failed} failed" if self.failed else ""
        if self.tty:
            filled = round(_WIDTH * self.done / self.total) if self.total else _WIDTH
            bar = "#" * filled + "." * (_WIDTH - filled)
            end = "\n" if self.done >= self.total else ""
            self.stream.write(f"\rsweep [{bar}] {self.done}/{self.total}{note}{end}")
        else:
            self.stream.write(f"sweep {self.done}/{self.total}{note}\n")
        self.stream.flush()
