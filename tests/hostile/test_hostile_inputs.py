"""A hostile corpus through the command line (issue 13, items 16, 17, 21): every file is bad input.

Each case writes a few files, runs one ``costbt`` command on them and expects what a user must see:
exit code 1, exactly one ``file:line:col: error[CODE]: message`` line at the problem, no traceback,
no "internal error". The corpus is generated (deep nesting and long numbers are large files).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import pytest
from typer.testing import CliRunner

from costbt_dsl.cli.app import app

REPO = Path(__file__).resolve().parents[2]
HELLO = (REPO / "trees" / "hello.xml").read_text(encoding="utf-8")


def _xml(node: str) -> str:
    """A document whose main tree M is ``node``, on line 3 column 3."""
    return f'<root BTCPP_format="4">\n<BehaviorTree ID="M">\n  {node}\n</BehaviorTree>\n</root>\n'


TINY = _xml("<AlwaysSuccess/>")
BIG = "9" * 5000
DEEP = 100_000
_LINE = re.compile(r"^(?P<where>.+?:\d+:\d+): (?P<severity>error|warning)\[(?P<code>[A-Z]+[0-9]+)\]: (?P<msg>.+)$")


@dataclass(frozen=True)
class Case:
    """Files to write, the command (``{name}`` is a written file's path) and the one error expected."""

    files: dict[str, str]
    args: tuple[str, ...]
    where: str  # "name:line:col"
    code: str
    words: tuple[str, ...] = field(default=())  # must appear in the message


def _laughs() -> str:
    lines = ["blackboard:", '  a: &a ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for prev, cur in zip("abcdefgh", "bcdefghi", strict=True):
        lines.append(f"  {cur}: &{cur} [{', '.join([f'*{prev}'] * 9)}]")
    return "\n".join(lines) + "\n"


def _script(text: str) -> dict[str, str]:
    return {"hello.xml": HELLO, "s.script.yaml": text}


_RUN_SCRIPT = ("run", "{hello.xml}", "--script", "{s.script.yaml}", "--trace", "{out.jsonl}")

CASES: dict[str, Case] = {
    # --- 16: the YAML reader of scripts and scenarios refuses what the document front end refuses
    "script-deep-nesting": Case(
        _script("blackboard:\n  x: " + "[" * DEEP + "]" * DEEP + "\n"),
        _RUN_SCRIPT,
        "s.script.yaml:2:104",
        "DRY001",
        ("nested more than 100 levels",),
    ),
    "script-python-tag": Case(
        _script('blackboard:\n  x: !!python/object/apply:os.system ["echo hi"]\n'),
        _RUN_SCRIPT,
        "s.script.yaml:2:6",
        "DRY001",
        ("!!python/object/apply:os.system", "not supported"),
    ),
    "script-5000-digit-int": Case(
        _script(f"ticks: {BIG}\n"), _RUN_SCRIPT, "s.script.yaml:1:8", "DRY001", ("out of range",)
    ),
    "script-billion-laughs": Case(_script(_laughs()), _RUN_SCRIPT, "s.script.yaml:3:10", "DRY001", ("aliases",)),
    "script-self-alias": Case(
        _script("blackboard:\n  x: &a [*a]\n"), _RUN_SCRIPT, "s.script.yaml:2:10", "DRY001", ("aliases",)
    ),
    "script-duplicate-key": Case(
        _script("ticks: 2\nticks: 3\n"), _RUN_SCRIPT, "s.script.yaml:2:1", "DRY001", ("'ticks' is written twice",)
    ),
    "scenario-duplicate-key": Case(
        {"t.xml": TINY, "s.scenario.yaml": "period: 0.1\nperiod: 0.2\n"},
        ("run", "{t.xml}", "--backend", "sim", "--scenario", "{s.scenario.yaml}"),
        "s.scenario.yaml:2:1",
        "SIM001",
        ("'period' is written twice",),
    ),
    "scenario-alias": Case(
        {"t.xml": TINY, "s.scenario.yaml": "box: &b [1, 0, 0.8]\nrobot: {start: *b}\n"},
        ("run", "{t.xml}", "--backend", "sim", "--scenario", "{s.scenario.yaml}"),
        "s.scenario.yaml:2:16",
        "SIM001",
        ("aliases",),
    ),
    # --- 17: numbers are checked where they are read
    "script-period-nan": Case(_script("period_ms: .nan\n"), _RUN_SCRIPT, "s.script.yaml:1:12", "DRY001", ("finite",)),
    "script-period-inf": Case(_script("period_ms: .inf\n"), _RUN_SCRIPT, "s.script.yaml:1:12", "DRY001", ("finite",)),
    "script-period-huge": Case(
        _script("period_ms: 1.0e+300\n"), _RUN_SCRIPT, "s.script.yaml:1:12", "DRY002", ("period_ms",)
    ),
    "num-cycles-5000-digits-xml": Case(
        {"t.xml": _xml(f'<Repeat num_cycles="{BIG}"><AlwaysSuccess/></Repeat>')},
        ("validate", "{t.xml}"),
        "t.xml:3:11",
        "PORT203",
        ("out of range",),
    ),
    "num-cycles-5000-digits-yaml": Case(
        {
            "t.yaml": f'trees:\n  - ID: M\n    root:\n      Repeat:\n        num_cycles: "{BIG}"\n'
            "        children: [AlwaysSuccess: {}]\n"
        },
        ("validate", "{t.yaml}"),
        "t.yaml:5:9",
        "PORT203",
        ("out of range",),
    ),
    "num-cycles-5000-digits-cbt": Case(
        {"t.cbt": f'root BTCPP_format="4"\ntree M {{\n  Repeat num_cycles="{BIG}" {{\n    AlwaysSuccess\n  }}\n}}\n'},
        ("validate", "{t.cbt}"),
        "t.cbt:3:10",
        "PORT203",
        ("out of range",),
    ),
    "num-cycles-from-blackboard": Case(
        {
            "t.xml": _xml('<Repeat num_cycles="{n}"><AlwaysSuccess/></Repeat>'),
            "s.script.yaml": f'blackboard:\n  n: "{BIG}"\n',
        },
        ("run", "{t.xml}", "--script", "{s.script.yaml}"),
        "t.xml:3:3",
        "RUN001",
        ("num_cycles", "out of range"),
    ),
}


def _expand(arg: str, folder: Path) -> str:
    return re.sub(r"\{([^{}]+\.[a-z.]+)\}", lambda m: str(folder / m.group(1)), arg)


@pytest.mark.parametrize("name", sorted(CASES))
def test_hostile_input_is_one_located_error(name: str, tmp_path: Path) -> None:
    case = CASES[name]
    for file, text in case.files.items():
        (tmp_path / file).write_text(text, encoding="utf-8")
    result = CliRunner().invoke(app, [_expand(a, tmp_path) for a in case.args])
    out = result.stdout + result.stderr
    assert "Traceback" not in out and "internal error" not in out, out[-2000:]
    assert result.exit_code == (4 if case.code == "RUN001" else 1), out[-2000:]  # 4: a node raised (RUN001)
    errors = [m for m in map(_LINE.match, result.stderr.splitlines()) if m and m["severity"] == "error"]
    assert len(errors) == 1, result.stderr[-2000:]
    (got,) = errors
    assert (got["where"], got["code"]) == (str(tmp_path / case.where), case.code), got.group(0)[:300]
    for word in case.words:
        assert word in got["msg"], got["msg"][:300]
