"""What the syntax and schema tests share: the shared BT.CPP corpus and the "validates the same" check."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

import pytest

from costbt_dsl.diagnostics import Diagnostic, has_errors
from costbt_dsl.frontends import parse_xml_file, parse_xml_string
from costbt_dsl.frontends.writers import write_xml
from costbt_dsl.frontends.writers.compare import ir_difference
from costbt_dsl.ir.document import Document
from costbt_dsl.loader import load

REPO = Path(__file__).resolve().parents[1]
CORPUS = REPO.parent / "shared" / "corpus" / "btcpp-xml"


#: A v3 document with the element names the IR keeps apart from the node IDs (SequenceStar, SubTreePlus).
V3_NAMES = (
    '<root><BehaviorTree ID="T"><SequenceStar><SubTreePlus ID="S" a="{b}"/><Action ID="SequenceStar"/>'
    '</SequenceStar></BehaviorTree><BehaviorTree ID="S"><AlwaysSuccess/></BehaviorTree></root>'
)

Reader = Callable[[str], tuple[Document | None, list[Diagnostic]]]


def assert_through_syntax(doc: Document, write: Callable[[Document], str], read: Reader) -> str:
    """Write ``doc`` with ``write``, read it back with ``read``, then through XML: the IR is ``doc``'s each time.

    Returns the written text, for the caller's checks of its form.
    """
    text = write(doc)
    again, diagnostics = read(text)
    assert again is not None and diagnostics == []
    assert ir_difference(doc, again) is None
    xml_again, _ = parse_xml_string(write_xml(again))
    assert ir_difference(doc, xml_again) is None
    return text


def corpus_files() -> list[str]:
    """Every XML file of the shared corpus (a failure under CI when the corpus is missing, else a skip)."""
    if not CORPUS.is_dir():
        if os.environ.get("CI") == "true":
            pytest.fail(f"the shared corpus is missing: {CORPUS}")
        pytest.skip(f"the shared corpus is not here: {CORPUS}")
    return sorted(str(p) for p in CORPUS.rglob("*.xml"))


def corpus_files_if_present() -> list[str]:
    """The corpus files when the corpus is here (or CI requires it), else none."""
    return corpus_files() if CORPUS.is_dir() or os.environ.get("CI") == "true" else []


def codes(diagnostics: list[Diagnostic]) -> list[str]:
    """The codes of ``diagnostics``, sorted."""
    return sorted(d.code for d in diagnostics)


def assert_converted_files_validate_the_same(
    files: list[str], tmp_path: Path, write: Callable[[Document], str], suffix: str
) -> int:
    """Write each loadable XML file of ``files`` with ``write`` and check the loader says the same of both.

    Same codes (the XML front end's own ``XML…`` codes aside), same verdict and main tree, with and
    without unknown IDs allowed; every diagnostic of the written file names the written file (or a
    file that is not of this syntax, an include). Returns how many files were compared.
    """
    checked = 0
    for path in files:
        doc, diagnostics = parse_xml_file(path)
        if doc is None or has_errors(diagnostics) or doc.includes:
            continue
        target = tmp_path / f"{checked}{suffix}"
        target.write_text(write(doc), encoding="utf-8")
        for allow_unknown in (False, True):
            xml, other = load(path, allow_unknown=allow_unknown), load(str(target), allow_unknown=allow_unknown)
            expected = [c for c in codes(xml.diagnostics) if not c.startswith("XML")]
            assert codes(other.diagnostics) == expected, path
            assert (other.ok, other.main_tree) == (xml.ok, xml.main_tree), path
            for d in other.diagnostics:
                assert d.span.path == str(target) or not d.span.path.endswith(suffix), d
        checked += 1
    return checked
