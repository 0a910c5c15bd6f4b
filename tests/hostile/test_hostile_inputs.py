"""A hostile corpus through the command line (issue 13, items 16, 17, 21): every file is bad input.

Each case writes a few files, runs one ``costbt`` command on them and expects what a user must see:
exit code 1, exactly one ``file:line:col: error[CODE]: message`` line at the problem, no traceback,
no "internal error". The corpus is generated (deep nesting and long numbers are large files).
"""

from __future__ import annotations

import json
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


_START = '{"event":"start","version":1,"tree":"M","backend":"dry-run","tick_mode":"once"}\n'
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
    # --- 21: JSON inputs (graph.json, trace lines) nested too deeply or holding huge integers
    "graph-json-deep": Case(
        {"g.graph.json": "[" * DEEP + "]" * DEEP},
        ("run", "{g.graph.json}"),
        "g.graph.json:1:501",
        "GRAPH002",
        ("nests deeper than 500 levels",),
    ),
    "graph-json-5000-digit-int": Case(
        {"g.graph.json": '{"graph": {"x": ' + BIG + "}}"},
        ("run", "{g.graph.json}"),
        "g.graph.json:1:17",
        "GRAPH002",
        ("integer of 5000 digits",),
    ),
    "trace-line-deep": Case(
        {"t.jsonl": _START + "[" * DEEP + "]" * DEEP + "\n"},
        ("plot", "{t.jsonl}", "-o", "{plots.d}"),
        "t.jsonl:2:501",
        "TRACE002",
        ("nests deeper than 500 levels",),
    ),
    "trace-line-5000-digit-int": Case(
        {"t.jsonl": _START + '{"event":"tick","tick":' + BIG + ',"time":0}\n'},
        ("plot", "{t.jsonl}", "-o", "{plots.d}"),
        "t.jsonl:2:24",
        "TRACE002",
        ("integer of 5000 digits",),
    ),
    "trace-nan-time-is-named": Case(
        {"t.jsonl": _START + '{"event":"tick","tick":1,"time":NaN}\n'},
        ("plot", "{t.jsonl}", "-o", "{plots.d}"),
        "t.jsonl:2:1",
        "TRACE003",
        ("'time' must be a number, not NaN (not a JSON number)",),
    ),
    "diagram-overlay-trace-deep": Case(
        {"hello.xml": HELLO, "t.jsonl": _START + "[" * DEEP + "]" * DEEP + "\n"},
        ("diagram", "{hello.xml}", "--trace", "{t.jsonl}", "--at", "1", "-o", "{d.svg}"),
        "t.jsonl:2:501",
        "OVL002",
        ("nests deeper than 500 levels",),
    ),
    # --- 21: .cbt files with nothing to run
    "cbt-empty": Case({"t.cbt": ""}, ("validate", "{t.cbt}"), "t.cbt:1:1", "CBT014", ("the file is empty",)),
    "cbt-comments-only": Case(
        {"t.cbt": "// nothing yet\n"}, ("validate", "{t.cbt}"), "t.cbt:1:1", "CBT014", ("the file is empty",)
    ),
    "cbt-root-line-only-run": Case(
        {"t.cbt": 'root BTCPP_format="4"\n'}, ("run", "{t.cbt}"), "t.cbt:1:1", "BLD001", ("defines no tree",)
    ),
    "cbt-root-line-only-compile": Case(
        {"t.cbt": 'root BTCPP_format="4"\n'},
        ("compile", "{t.cbt}", "-o", "{out.dir}"),
        "t.cbt:1:1",
        "BLD001",
        ("no main tree to compile",),
    ),
    "xml-no-tree-diagram": Case(
        {"t.xml": '<root BTCPP_format="4"/>\n'},
        ("diagram", "{t.xml}", "-o", "{out.svg}"),
        "t.xml:1:1",
        "BLD001",
        ("defines no tree",),
    ),
    "xml-no-tree-run": Case(
        {"t.xml": '<root BTCPP_format="4"/>\n'}, ("run", "{t.xml}"), "t.xml:1:1", "BLD001", ("defines no tree",)
    ),
    # --- 21: include cycles through files of different syntaxes
    "include-cycle-xml-yaml": Case(
        {
            "a.xml": '<root BTCPP_format="4"><include path="b.yaml"/>'
            '<BehaviorTree ID="M"><AlwaysSuccess/></BehaviorTree></root>\n',
            "b.yaml": "includes:\n  - path: a.xml\ntrees:\n  - ID: N\n    root:\n      AlwaysSuccess: {}\n",
        },
        ("validate", "{a.xml}"),
        "b.yaml:2:11",
        "YAML007",
        ("include cycle: ", "a.xml → ", "b.yaml → ", "a.xml; remove one of these includes"),
    ),
    "include-cycle-cbt-yaml": Case(
        {
            "a.cbt": 'include "b.yaml"\ntree M {\n  AlwaysSuccess\n}\n',
            "b.yaml": "includes:\n  - path: a.cbt\ntrees:\n  - ID: N\n    root:\n      AlwaysSuccess: {}\n",
        },
        ("validate", "{a.cbt}"),
        "b.yaml:2:11",
        "YAML007",
        ("include cycle: ",),
    ),
    "include-cycle-yaml-cbt-xml": Case(
        {
            "a.yaml": "includes:\n  - path: b.cbt\ntrees:\n  - ID: M\n    root:\n      AlwaysSuccess: {}\n",
            "b.cbt": 'include "c.xml"\ntree N {\n  AlwaysSuccess\n}\n',
            "c.xml": '<root BTCPP_format="4">\n  <include path="a.yaml"/>\n</root>\n',
        },
        ("validate", "{a.yaml}"),
        "c.xml:2:12",
        "XML022",
        ("include cycle: ",),
    ),
    "task-position-1e308": Case(
        {
            "t.yaml": "trees:\n  - ID: M\n    root:\n      AlwaysSuccess: {}\n"
            "tasks:\n  - {id: a, position: [1.0e+308, -1.0e+308, 0], weight: 1, duration: 2}\n"
        },
        ("validate", "{t.yaml}"),
        "t.yaml:6:13",
        "COST003",
        ("within ±1e+06",),
    ),
    "script-literal-5000-digits": Case(
        {"t.xml": _xml(f'<Script code="x := {BIG}"/>')},
        ("validate", "{t.xml}"),
        "t.xml:3:22",
        "SCR401",
        ("integer literal '999999999999999999999999999... (5000 characters)' is out of range",),
    ),
}


def _expand(arg: str, folder: Path) -> str:
    return re.sub(r"\{([^{}]+\.[a-z.]+)\}", lambda m: str(folder / m.group(1)), arg)


def test_a_valid_tree_250_nodes_deep_runs_from_its_graph_json(tmp_path: Path) -> None:
    """The validator accepts 256 levels; the graph decoder recursed out of stack at about 240."""
    depth = 250
    tree = tmp_path / "deep.xml"
    tree.write_text(_xml("<Sequence>" * depth + "<AlwaysSuccess/>" + "</Sequence>" * depth), encoding="utf-8")
    runner = CliRunner()
    compiled = runner.invoke(app, ["compile", str(tree), "-o", str(tmp_path)])
    assert compiled.exit_code == 0, compiled.stdout + compiled.stderr
    ran = runner.invoke(app, ["run", str(tmp_path / "deep.graph.json")])
    assert (ran.exit_code, ran.stdout.strip()) == (0, "SUCCESS after 1 tick(s)"), ran.stdout + ran.stderr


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
    assert len(got["msg"]) < 400, got["msg"][:300]  # a long value is shortened, not echoed whole


@pytest.mark.parametrize(
    ("value", "words"),
    [(1.5, "field 'id' is a number, not an integer"), (float("nan"), "field 'id' is NaN (not a JSON number)")],
    ids=["float-id", "nan-id"],
)
def test_a_graph_json_field_of_the_wrong_number_says_which(tmp_path: Path, value: float, words: str) -> None:
    """It said "field 'id' is a number, not a number"."""
    tree = tmp_path / "t.xml"
    tree.write_text(TINY, encoding="utf-8")
    runner = CliRunner()
    assert runner.invoke(app, ["compile", str(tree), "-o", str(tmp_path)]).exit_code == 0
    graph = tmp_path / "t.graph.json"
    data = json.loads(graph.read_text(encoding="utf-8"))
    data["nodes"][0]["id"] = value
    graph.write_text(json.dumps(data), encoding="utf-8")
    ran = runner.invoke(app, ["run", str(graph)])
    (line,) = ran.stderr.splitlines()
    assert ran.exit_code == 1 and line.startswith(f"{graph}:1:") and "error[GRAPH003]" in line and words in line


def test_a_non_finite_number_in_a_graph_json_document_is_refused(tmp_path: Path) -> None:
    """A NaN task weight would reach the cost model at run time."""
    source = tmp_path / "t.yaml"
    source.write_text(
        "trees:\n  - ID: M\n    root:\n      AlwaysSuccess: {}\n"
        "tasks:\n  - {id: a, position: [1, 0, 0], weight: 1.5, duration: 2}\n",
        encoding="utf-8",
    )
    runner = CliRunner()
    compiled = runner.invoke(app, ["compile", str(source), "-o", str(tmp_path)])
    assert compiled.exit_code == 0, compiled.stderr
    graph = tmp_path / "t.graph.json"
    graph.write_text(graph.read_text(encoding="utf-8").replace('"weight": 1.5', '"weight": NaN'), encoding="utf-8")
    ran = runner.invoke(app, ["run", str(graph)])
    (line,) = ran.stderr.splitlines()
    assert ran.exit_code == 1 and "error[GRAPH005]: expected a number, found NaN (not a JSON number)" in line
