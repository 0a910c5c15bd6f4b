"""Keep every XML tree of a folder present in all three syntaxes: ``NAME.xml`` → ``NAME.yaml``, ``NAME.cbt``.

The XML file is the source; its siblings are written from its IR (:func:`write_yaml`, :func:`write_cbt`)
so the three files hold the same document. Run it after adding or editing an XML tree::

    python -m costbt_dsl.frontends.writers.sync trees/           # rewrite the siblings that differ
    python -m costbt_dsl.frontends.writers.sync trees/ --check   # only say which are out of date (exit 1)

Files whose name has a second suffix (``hello.script.yaml``, the dry-run scripts) are not trees and are
left alone. An XML file that does not read cleanly is reported (``path:line:col: error[CODE]: …``) and
makes the command exit 1; its siblings are not touched.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from costbt_dsl.diagnostics import Diagnostic, has_errors, render_concise
from costbt_dsl.frontends.writers.cbt_writer import write_cbt
from costbt_dsl.frontends.writers.yaml_writer import write_yaml
from costbt_dsl.frontends.xml import parse_xml_file
from costbt_dsl.ir.document import Document

__all__ = ["SIBLINGS", "Sibling", "expected_siblings", "main", "sync_folder", "tree_sources"]

#: The sibling suffixes and the writer of each.
SIBLINGS: dict[str, Callable[[Document], str]] = {".yaml": write_yaml, ".cbt": write_cbt}
#: The command that regenerates the siblings of ``trees/`` (for messages).
COMMAND = "python -m costbt_dsl.frontends.writers.sync trees/"


@dataclass(frozen=True, slots=True)
class Sibling:
    """One file that should exist next to an XML tree, with the text it should have."""

    source: Path
    path: Path
    text: str

    def is_current(self) -> bool:
        """True when the file exists with exactly this text."""
        try:
            return self.path.read_text(encoding="utf-8") == self.text
        except (OSError, UnicodeDecodeError):
            return False


def tree_sources(folder: Path) -> list[Path]:
    """Every XML tree under ``folder`` (recursively), sorted; names with two suffixes are skipped."""
    return sorted(p for p in folder.rglob("*.xml") if len(p.suffixes) == 1)


def expected_siblings(source: Path) -> tuple[list[Sibling], list[Diagnostic]]:
    """The siblings of one XML tree, or the diagnostics that keep it from being converted."""
    document, diagnostics = parse_xml_file(str(source))
    if document is None or has_errors(diagnostics):
        return [], diagnostics
    out = [Sibling(source, source.with_suffix(suffix), write(document)) for suffix, write in SIBLINGS.items()]
    return out, []


def sync_folder(folder: Path, check: bool = False) -> tuple[list[Sibling], list[Diagnostic]]:
    """Bring the siblings of every XML tree under ``folder`` up to date (or, with ``check``, only list them).

    Returns:
        The siblings that were (or, with ``check``, would be) written, and the errors of unreadable trees.
    """
    changed: list[Sibling] = []
    problems: list[Diagnostic] = []
    for source in tree_sources(folder):
        siblings, diagnostics = expected_siblings(source)
        problems.extend(d for d in diagnostics if d.is_error)
        for sibling in siblings:
            if sibling.is_current():
                continue
            changed.append(sibling)
            if not check:
                sibling.path.write_text(sibling.text, encoding="utf-8", newline="\n")
    return changed, problems


def main(argv: Sequence[str] | None = None) -> int:
    """The command line: ``sync FOLDER [--check]``; exit 0 when all is current (or was made so)."""
    parser = argparse.ArgumentParser(
        prog="python -m costbt_dsl.frontends.writers.sync",
        description="Write the .yaml and .cbt siblings of every XML tree in a folder from the XML.",
    )
    parser.add_argument("folder", type=Path, help="the folder of XML trees, e.g. trees/")
    parser.add_argument("--check", action="store_true", help="change nothing; exit 1 if a sibling is out of date")
    args = parser.parse_args(argv)
    if not args.folder.is_dir():
        sys.stderr.write(f"error: {args.folder} is not a folder\n")
        return 2
    changed, problems = sync_folder(args.folder, check=args.check)
    for d in problems:
        sys.stderr.write(render_concise(d) + "\n")
    for sibling in changed:
        verb = "out of date" if args.check else "wrote"
        sys.stdout.write(f"{verb}: {sibling.path} (from {sibling.source.name})\n")
    if problems or (args.check and changed):
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
