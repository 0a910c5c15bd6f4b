"""The Python blocks of docs/python-api.md and docs/api-reference.md run, so the docs cannot rot.

Conventions in the Markdown files:

* every ```python block runs, in order; the blocks of one file share one namespace and run in a
  fresh temporary working directory;
* a block whose first line is ``# not run`` is shown only (deliberately not runnable);
* a block whose first line is ``# file: NAME`` is written to ``NAME`` in that directory instead of run
  (a node package the next blocks load);
* an ```output block right after a python block is what that block prints; ``...`` in it matches any
  text (paths, a long log);
* ```bash, ```toml and other blocks are not run.

A block is compiled with the Markdown file's name and its own line numbers, so a failing snippet's
traceback points at the line in the doc.
"""

from __future__ import annotations

import contextlib
import io
import re
from dataclasses import dataclass
from pathlib import Path

import pytest

import costbt_dsl

DOCS = Path(__file__).resolve().parents[2] / "docs"
TUTORIAL = DOCS / "python-api.md"
REFERENCE = DOCS / "api-reference.md"

#: Fewest blocks each file must execute (and check against an output block): a test that silently
#: runs nothing, because a fence was mistyped or the parser broke, must fail.
MIN_EXECUTED = {TUTORIAL.name: 14, REFERENCE.name: 18}
MIN_CHECKED = {TUTORIAL.name: 9, REFERENCE.name: 16}

_FENCE = re.compile(r"^```(\S*)[^\n]*$")


@dataclass
class Block:
    """One fenced block: its info string's language, its text and the line its text starts on."""

    lang: str
    code: str
    line: int
    output: str | None = None


def blocks(path: Path) -> list[Block]:
    """The fenced blocks of ``path``, each python block with the output block that follows it, if any."""
    lines = path.read_text(encoding="utf-8").splitlines()
    found: list[Block] = []
    i = 0
    while i < len(lines):
        m = _FENCE.match(lines[i])
        if m is None or not m.group(1):
            i += 1
            continue
        start = i + 1
        end = start
        while end < len(lines) and lines[end].rstrip() != "```":
            end += 1
        if end == len(lines):
            raise AssertionError(f"{path.name}:{i + 1}: the ```{m.group(1)} block is never closed")
        found.append(Block(m.group(1), "\n".join(lines[start:end]) + "\n", start + 1))
        i = end + 1
    out: list[Block] = []
    for block in found:
        if block.lang == "output":
            if not out or out[-1].lang != "python" or out[-1].output is not None:
                raise AssertionError(f"{path.name}:{block.line}: an output block must follow a python block")
            out[-1].output = block.code
        else:
            out.append(block)
    return out


def _matches(expected: str, got: str) -> bool:
    """``got`` equals ``expected`` line for line, ``...`` in ``expected`` matching anything."""
    pattern = ".*".join(re.escape(part) for part in expected.strip().split("..."))
    return re.fullmatch(pattern, got.strip(), re.DOTALL) is not None


def run_blocks(path: Path) -> tuple[int, int]:
    """Run the python blocks of ``path`` in the current directory; return (executed, output-checked)."""
    namespace: dict[str, object] = {"__name__": f"docs_{path.stem.replace('-', '_')}"}
    executed = checked = 0
    for block in blocks(path):
        if block.lang != "python":
            continue
        first = block.code.split("\n", 1)[0].strip()
        if first == "# not run":
            continue
        if first.startswith("# file:"):
            Path(first.removeprefix("# file:").strip()).write_text(block.code, encoding="utf-8")
            continue
        code = compile("\n" * (block.line - 1) + block.code, str(path), "exec")
        stdout = io.StringIO()
        with contextlib.redirect_stdout(stdout):
            exec(code, namespace)
        executed += 1
        if block.output is not None:
            got = stdout.getvalue()
            assert _matches(block.output, got), (
                f"{path.name}:{block.line}: the block printed\n{got}\nbut the doc says\n{block.output}"
            )
            checked += 1
    return executed, checked


@pytest.mark.parametrize("doc", [TUTORIAL, REFERENCE], ids=lambda p: p.name)
def test_python_blocks_run(doc: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Every runnable python block of ``doc`` runs and prints what the doc says."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    executed, checked = run_blocks(doc)
    assert executed >= MIN_EXECUTED[doc.name], f"only {executed} python blocks of {doc.name} ran"
    assert checked >= MIN_CHECKED[doc.name], f"only {checked} python blocks of {doc.name} have their output checked"


def test_every_public_name_is_in_the_reference() -> None:
    """Each name of ``costbt_dsl.__all__`` has a heading or a mention in the reference."""
    text = REFERENCE.read_text(encoding="utf-8")
    missing = [name for name in costbt_dsl.__all__ if f"`{name}" not in text]
    assert not missing, f"not in docs/api-reference.md: {missing}"


def test_every_public_name_imports() -> None:
    """What the reference documents exists."""
    for name in costbt_dsl.__all__:
        assert getattr(costbt_dsl, name) is not None


def test_output_matching() -> None:
    """The ``...`` wildcard of output blocks, and that a wrong output is caught."""
    assert _matches("a\n...\nc\n", "a\nb\nb\nc\n")
    assert _matches("at .../x.py:...", "at /tmp/p/x.py:12")
    assert not _matches("a\nc\n", "a\nb\nc\n")
    assert not _matches("SUCCESS", "FAILURE")


def test_block_conventions(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """``# not run`` blocks are skipped, ``# file:`` blocks written, wrong output fails the run."""
    doc = tmp_path / "doc.md"
    doc.write_text(
        "```python\n# file: helper.py\nVALUE = 3\n```\n\n"
        "```python\n# not run\nraise SystemExit('not run')\n```\n\n"
        "```python\nfrom helper import VALUE\nprint(VALUE)\n```\n\n```output\n3\n```\n\n"
        "```bash\nexit 1\n```\n",
        encoding="utf-8",
    )
    monkeypatch.chdir(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    assert run_blocks(doc) == (1, 1)
    doc.write_text("```python\nprint(4)\n```\n\n```output\n3\n```\n", encoding="utf-8")
    with pytest.raises(AssertionError, match="printed"):
        run_blocks(doc)
