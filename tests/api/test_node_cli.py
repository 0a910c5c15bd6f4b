"""The command line with the user's own nodes: ``--nodes``, node package errors, precedence, exit codes."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from costbt_dsl import DiagnosticError, Factory, SyncActionNode
from costbt_dsl.api.codes import CODES

COSTBT = str(Path(sys.executable).parent / "costbt")
REPO = Path(__file__).resolve().parents[2]

NODES = '''\
import asyncio
from costbt_dsl import AsyncActionNode, InputPort, NodeStatus, OutputPort, StatefulActionNode


class Dock(StatefulActionNode):
    """Dock at a charging station."""

    provided_ports = (InputPort("station", str, description="the station"), OutputPort("docked_at"))

    def on_start(self):
        return NodeStatus.RUNNING

    def on_running(self):
        self.set_output("docked_at", self.get_input("station"))
        return NodeStatus.SUCCESS


class Drive(AsyncActionNode):
    """Drive for some seconds."""

    provided_ports = (InputPort("seconds", float, default=1.0),)

    async def run(self):
        await asyncio.sleep(self.get_input("seconds"))
        return NodeStatus.SUCCESS


def register(factory):
    factory.register(Dock)
    factory.register(Drive)

    @factory.condition("Broken")
    def broken(node):
        raise RuntimeError("encoder lost")

    @factory.action("Forgetful")
    def forgetful(node):
        pass
'''

TREE = """\
<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence>
      <Drive seconds="0.5"/>
      <Dock station="north" docked_at="{where}"/>
      {extra}
    </Sequence>
  </BehaviorTree>
</root>
"""


def costbt(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([COSTBT, *args], cwd=cwd, capture_output=True, text=True, check=False)


@pytest.fixture
def work(tmp_path: Path) -> Path:
    (tmp_path / "robot_nodes.py").write_text(NODES)
    (tmp_path / "tree.xml").write_text(TREE.replace("{extra}", ""))
    return tmp_path


def test_run_uses_the_packages_nodes_in_virtual_time(work: Path) -> None:
    r = costbt("run", "tree.xml", "--nodes", "robot_nodes.py", "--trace", "out/t.jsonl", cwd=work)
    assert r.returncode == 0, r.stderr
    # Drive sleeps 0.5 s of virtual time (done at tick 51, t = 0.5 at 10 ms a tick); Dock then takes 2 ticks
    assert r.stdout.strip() == "SUCCESS after 52 tick(s)"
    events = [json.loads(x) for x in (work / "out" / "t.jsonl").read_text().splitlines()]
    assert [e["status"] for e in events if e["event"] == "leaf" and e["id"] == "Dock"] == ["RUNNING", "SUCCESS"]
    assert events[-2]["values"] == {"where": "north"}


def test_validate_checks_the_python_ports(work: Path) -> None:
    (work / "bad.xml").write_text(TREE.replace("{extra}", '<Dock stations="south"/>'))
    r = costbt("validate", "bad.xml", "--nodes", "robot_nodes.py", cwd=work)
    assert r.returncode == 1
    assert "bad.xml:6:13: error[PORT201]" in r.stderr and "stations" in r.stderr
    r = costbt("validate", "bad.xml", cwd=work)  # without the package the IDs are unknown
    assert r.returncode == 1 and "error[BT103]: unknown node type 'Drive'" in r.stderr


def test_a_raising_node_is_exit_4_with_the_users_line(work: Path) -> None:
    (work / "broken.xml").write_text(TREE.replace("{extra}", "<Broken/>"))
    r = costbt("run", "broken.xml", "--nodes", "robot_nodes.py", "--trace", "t.jsonl", cwd=work)
    assert r.returncode == 4
    line = NODES.splitlines().index('        raise RuntimeError("encoder lost")') + 1
    assert (
        "broken.xml:6:7: error[RUN001]: node 'Broken' (Broken) raised at tick 52: RuntimeError: encoder lost"
        in r.stderr
    )
    assert f"robot_nodes.py:{line})" in r.stderr
    assert "Traceback" not in r.stderr
    [error] = [json.loads(x) for x in (work / "t.jsonl").read_text().splitlines() if '"event":"error"' in x]
    assert error["source"]["line"] == line and error["source"]["path"].endswith("robot_nodes.py")


def test_a_node_returning_no_status_names_its_registration(work: Path) -> None:
    (work / "none.xml").write_text(TREE.replace("{extra}", "<Forgetful/>"))
    r = costbt("run", "none.xml", "--nodes", "robot_nodes.py", cwd=work)
    assert r.returncode == 4
    line = NODES.splitlines().index('    @factory.action("Forgetful")') + 1
    assert "returned None (a missing return statement?), expected SUCCESS or FAILURE" in r.stderr
    assert f"'Forgetful' is registered at {work / 'robot_nodes.py'}:{line}" in r.stderr


def test_a_script_names_a_leaf_it_stands_in_for(work: Path) -> None:
    (work / "s.yaml").write_text("leaves:\n  Dock: [FAILURE]\n")
    r = costbt("run", "tree.xml", "--nodes", "robot_nodes.py", "--script", "s.yaml", cwd=work)
    assert r.returncode == 3 and r.stdout.strip() == "FAILURE after 51 tick(s)"


def test_broken_packages_are_each_one_line(work: Path) -> None:
    (work / "typo.py").write_text("def register(factory):\n    factory.register(Dokc)\n")
    r = costbt("validate", "tree.xml", "--nodes", "typo.py", "--nodes", "no_such_package_xyz", cwd=work)
    assert r.returncode == 1 and "Traceback" not in r.stderr
    typo, missing = r.stderr.strip().splitlines()
    assert typo == (
        f"{work / 'typo.py'}:2:1: error[NODE001]: cannot load the node package 'typo.py': "
        "NameError: name 'Dokc' is not defined"
    )
    assert missing.startswith("<no_such_package_xyz>:1:1: error[NODE001]: cannot load the node package")
    assert "ModuleNotFoundError" in missing


def test_nodes_lists_the_implementation_and_the_backend_wins(work: Path) -> None:
    (work / "mine.py").write_text(
        "from costbt_dsl import NodeStatus, InputPort\n"
        "def register(factory):\n"
        "    factory.register(lambda node: NodeStatus.SUCCESS, 'PickAndPlace', ports=[InputPort('task')])\n"
    )
    r = costbt("nodes", "--nodes", "robot_nodes.py", "--nodes", "mine.py", "--backend", "sim", cwd=work)
    assert r.returncode == 0, r.stderr
    rows = {line.split()[0]: line.split() for line in r.stdout.splitlines()}
    assert rows["Dock"][:4] == ["Dock", "action", "custom", "robot_nodes.py"]
    assert rows["PickAndPlace"][:4] == ["PickAndPlace", "action", "backend", "sim"]  # "sim backend"
    assert rows["Sequence"][3] == "built-in"
    assert "mine.py:3:1: warning[NODE004]: 'PickAndPlace' from mine.py is not used: the sim backend implements it" in (
        r.stderr
    )
    listed = json.loads(costbt("nodes", "--format", "json", "--nodes", "robot_nodes.py", cwd=work).stdout)
    dock = next(n for n in listed if n["id"] == "Dock")
    assert dock["implementation"] == "robot_nodes.py" and dock["doc"] == "Dock at a charging station."
    assert dock["source"].startswith(str(work / "robot_nodes.py"))


def test_palette_and_schemas_carry_the_python_ports(work: Path) -> None:
    r = costbt("nodes", "--format", "xml", "--nodes", "robot_nodes.py", cwd=work)
    assert '<Action ID="Dock">' in r.stdout and 'name="station"' in r.stdout
    xsd = costbt("schema", "--xsd", "--nodes", "robot_nodes.py", cwd=work)
    assert xsd.returncode == 0 and 'name="Dock"' in xsd.stdout and 'name="station"' in xsd.stdout
    js = costbt("schema", "--json-schema", "tree.xml", "--nodes", "robot_nodes.py", cwd=work)
    assert js.returncode == 0 and '"Drive"' in js.stdout
    c = costbt("compile", "tree.xml", "--nodes", "robot_nodes.py", "-o", "out", "--emit", "graph,nodes", cwd=work)
    assert c.returncode == 0, c.stderr
    assert '<Action ID="Drive">' in (work / "out" / "tree.nodes.xml").read_text()
    d = costbt("diagram", "tree.xml", "--nodes", "robot_nodes.py", "-o", "out/tree.dot", cwd=work)
    assert d.returncode == 0 and "Dock" in (work / "out" / "tree.dot").read_text()


# ------------------------------------------------------------------------------------------
# The NODE codes, each with its location
# ------------------------------------------------------------------------------------------


def _node_code_cases(tmp_path: Path) -> dict[str, tuple[str, int]]:
    """code → (path, line) of one case each."""
    out: dict[str, tuple[str, int]] = {}
    bad = tmp_path / "bad_pkg.py"
    bad.write_text("import os\ndef register(factory):\n    os.nope()\n")
    with pytest.raises(DiagnosticError) as e1:
        Factory().load_nodes(str(bad))
    d = e1.value.diagnostics[0]
    out[d.code] = (d.span.path, d.span.line)

    class Probe(SyncActionNode):
        pass

    f = Factory()
    with pytest.raises(DiagnosticError) as e2:
        f.register(Probe, "Fallback")
    d = e2.value.diagnostics[0]
    out[d.code] = (d.span.path, d.span.line)
    with pytest.raises(DiagnosticError) as e3:
        f.register(Probe, ports=["speed"])  # type: ignore[list-item]
    d = e3.value.diagnostics[0]
    out[d.code] = (d.span.path, d.span.line)
    from costbt_backends.sim import SimBackend
    from costbt_dsl.backend import backend_factory

    f.register(Probe, "MoveTo")
    [d] = backend_factory(SimBackend(), f).diagnostics
    out[d.code] = (d.span.path, d.span.line)
    return out


def test_every_node_code_is_emitted_where_the_user_wrote_it(tmp_path: Path) -> None:
    cases = _node_code_cases(tmp_path)
    assert set(cases) == set(CODES)
    assert cases["NODE001"] == (str(tmp_path / "bad_pkg.py"), 3)
    for code in ("NODE002", "NODE003", "NODE004"):
        assert cases[code][0] == __file__, code
    text = Path(__file__).read_text().splitlines()
    assert "class Probe(SyncActionNode):" in text[cases["NODE004"][1] - 1]
    assert "Fallback" in text[cases["NODE002"][1] - 1] or "class Probe" in text[cases["NODE002"][1] - 1]


def test_the_readme_of_codes_is_honest() -> None:
    assert all(("(warning)" in text) == (code == "NODE004") for code, text in CODES.items())
    assert REPO.joinpath("costbt_dsl", "api", "codes.py").is_file()
