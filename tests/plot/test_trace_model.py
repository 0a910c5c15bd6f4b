"""Reading traces into the typed model: events, derived views, and located errors for broken traces."""

from __future__ import annotations

import json
import re

import pytest
from sim_like import DETECTED_AT, WriteTrace, cooperative_lines, cooperative_trace

from costbt_dsl.diagnostics import DiagnosticError, render_concise
from costbt_dsl.plot.trace_model import CODES, TaskEvent, WorkInterval, parse_trace, read_trace

START = '{"event":"start","version":1,"tree":"T","backend":"sim","tick_mode":"once"}'


def lines(*events: dict[str, object]) -> list[str]:
    return [START, *(json.dumps(e) for e in events)]


def problems(text: list[str] | str, path: str = "t.jsonl") -> list[str]:
    source = text.splitlines() if isinstance(text, str) else text
    with pytest.raises(DiagnosticError) as info:
        parse_trace(source, path)
    return [render_concise(d) for d in info.value.diagnostics]


def test_the_cooperative_trace_reads_into_every_list() -> None:
    trace = parse_trace(cooperative_lines(), "coop.jsonl")
    assert (trace.tree, trace.backend, trace.ticks, trace.end_time, trace.status) == (
        "Boxing",
        "sim",
        31,
        30.0,
        "SUCCESS",
    )
    assert trace.task_ids == ("gear1", "gear2", "rotor", "stator")
    assert len(trace.costs) == 31 and list(trace.costs[-1].costs) == ["stator"]  # before the last tick
    assert trace.costs[0].weights["rho"] == 1.0 and trace.costs[5].weights["eta"] == 0.51
    assert trace.costs[0].terms["E"]["gear2"] == pytest.approx(0.4)
    assert trace.tasks[0] == TaskEvent(2, 1.0, "gear2", "robot", "start")
    assert trace.agents[0].position == (0.5, 1.2, 0.0) and trace.agents[0].carrying is None
    assert trace.detections() == [DETECTED_AT]
    assert trace.presence_start() == DETECTED_AT
    assert trace.agent_ids() == ["robot", "human"]


def test_intervals_pair_starts_with_done_and_abandon() -> None:
    trace = parse_trace(cooperative_lines())
    got = [(w.agent, w.task, w.start, w.end, w.outcome) for w in trace.intervals()]
    assert got == [
        ("robot", "gear2", 1.0, 4.0, "done"),
        ("robot", "stator", 5.0, 8.0, "abandon"),
        ("human", "rotor", 6.0, 12.0, "done"),
        ("human", "stator", 8.0, 9.0, "abandon"),
        ("human", "gear1", 13.0, 18.0, "done"),
        ("robot", "stator", 20.0, 30.0, "done"),
    ]


def test_a_task_still_running_at_the_end_is_open() -> None:
    trace = parse_trace(
        lines(
            {"event": "task", "tick": 1, "time": 0.0, "task": "a", "agent": "robot", "phase": "claim"},
            {"event": "task", "tick": 2, "time": 1.5, "task": "a", "agent": "robot", "phase": "start"},
        )
    )
    assert trace.intervals() == [WorkInterval("robot", "a", 0.0, 1.5, None, "running")]


def test_paths_and_pick_positions_come_from_agent_events() -> None:
    trace = parse_trace(cooperative_lines())
    paths = trace.paths()
    assert paths["robot"][0] == (0.0, (0.5, 1.2, 0.0)) and paths["robot"][-1] == (30.0, (1.0, 0.0, 0.0))
    assert trace.task_positions() == {
        "gear2": (0.0, 1.4, 0.0),
        "rotor": (0.0, 0.9, 0.0),
        "gear1": (2.0, 1.0, 0.0),
        "stator": (2.0, 1.6, 0.0),
    }
    assert set(trace.drop_positions()) == {(1.0, 0.0, 0.0)}


def test_a_dry_run_trace_derives_the_workers_tasks_and_paths_from_the_blackboard(dry_run_trace: str) -> None:
    trace = read_trace(dry_run_trace)
    assert not trace.tasks and not trace.agents
    assert trace.backend == "dry-run" and len(trace.costs) == trace.ticks
    assert trace.plans[0].order[0] == "gear2"
    derived = [(e.task, e.agent, e.phase) for e in trace.task_events()]
    assert derived == [
        ("rotor", "human", "claim"),
        ("rotor", "human", "start"),
        ("rotor", "human", "done"),
        ("gear1", "human", "claim"),
        ("gear1", "human", "start"),
        ("gear1", "human", "done"),
    ]
    assert all(e.derived for e in trace.task_events())
    assert trace.detections() == [4.0]
    assert trace.paths()["robot"] == [(0.0, (0.5, 1.2, 0.0))]
    assert trace.paths()["human"] == [(4.0, (-0.3, 1.0, 0.0))]  # absent before: no path point


def test_a_claim_that_disappears_undone_is_an_abandon() -> None:
    def bb(tick: int, claims: dict[str, str], done: list[str]) -> dict[str, object]:
        values = {"task_claims": claims, "tasks_done": done}
        return {"event": "blackboard", "tick": tick, "time": float(tick), "values": values}

    trace = parse_trace(lines(bb(1, {"a": "w"}, []), bb(2, {}, []), bb(3, {"a": "w"}, []), bb(4, {}, ["a"])))
    assert [(e.time, e.phase) for e in trace.task_events() if e.phase != "start"] == [
        (1.0, "claim"),
        (2.0, "abandon"),
        (3.0, "claim"),
        (4.0, "done"),
    ]


def test_unknown_events_are_accepted() -> None:
    trace = parse_trace(lines({"event": "leaf", "node": "x"}, {"event": "future_event", "what": 1}))
    assert trace.costs == () and trace.tree == "T"


# --- located errors: one line per problem, the code and exact line:col


CASES: list[tuple[str, list[str]]] = [
    (
        START + "\n{not json\n",
        ["t.jsonl:2:2: error[TRACE002]: not JSON: Expecting property name enclosed in double quotes"],
    ),
    (START + "\n[1, 2]\n", ["t.jsonl:2:1: error[TRACE002]: a trace line must be a JSON object with an 'event' string"]),
    (
        START + '\n{"event":"costs","tick":1,"time":0,"weights":{},"costs":{}}\n',
        ["t.jsonl:2:1: error[TRACE003]: 'costs' event without 'terms'"],
    ),
    (
        START + '\n{"event":"task","tick":"1","time":0,"task":"a","agent":"robot","phase":"start"}\n',
        ["t.jsonl:2:1: error[TRACE003]: 'task' event: 'tick' must be an integer, not a string"],
    ),
    (
        START + '\n{"event":"task","tick":1,"time":0,"task":"a","agent":"robot","phase":"begin"}\n',
        ["t.jsonl:2:1: error[TRACE003]: 'task' event: phase 'begin' is not one of claim, start, done, abandon"],
    ),
    (
        START + '\n{"event":"agent","tick":1,"time":0,"agent":"robot","position":[1,2],"carrying":null}\n',
        [
            "t.jsonl:2:1: error[TRACE003]: 'agent' event: 'position' must be a list of 3 numbers within ±1e+12, "
            "not a list of 2"
        ],
    ),
    (
        START + '\n{"event":"agent","tick":1,"time":0,"agent":"robot","position":[1,2,0],"carrying":3}\n',
        ["t.jsonl:2:1: error[TRACE003]: 'agent' event: 'carrying' must be a task id or null, not a number"],
    ),
    (
        START + '\n{"event":"costs","tick":1,"time":0,"weights":{},"costs":{},"terms":{"H":{"a":"x"}}}\n',
        ["t.jsonl:2:1: error[TRACE003]: 'costs' event: terms['H'] must map task ids to numbers"],
    ),
    ('{"event":"tick","tick":1,"time":0}\n', ["t.jsonl:1:1: error[TRACE004]: the first event is 'tick', not 'start'"]),
    (
        '{"event":"start","version":2}\n',
        ["t.jsonl:1:1: error[TRACE004]: trace version 2 is not supported (only 1)"],
    ),
    ("\n\n", ["t.jsonl:1:1: error[TRACE005]: the trace is empty"]),
]
MISSING = "/nonexistent/dir/t.jsonl"
MISSING_EXPECTED = f"{MISSING}:1:1: error[TRACE001]: cannot read the trace: No such file or directory"


@pytest.mark.parametrize(("text", "expected"), CASES)
def test_broken_traces_are_located(text: str, expected: list[str]) -> None:
    assert problems(text) == expected


def test_every_bad_line_is_reported_not_only_the_first() -> None:
    text = START + "\nnope\n" + '{"event":"plan","tick":1,"time":0,"node":"n","path":"n"}\n' + "[]\n"
    assert [p.split(": error")[0] for p in problems(text)] == ["t.jsonl:2:1", "t.jsonl:3:1", "t.jsonl:4:1"]


def test_a_missing_file_is_one_located_error() -> None:
    with pytest.raises(DiagnosticError) as info:
        read_trace(MISSING)
    assert [render_concise(d) for d in info.value.diagnostics] == [MISSING_EXPECTED]


def test_every_trace_code_is_emitted_by_a_case_with_its_line_and_column() -> None:
    expected = [line for _, out in CASES for line in out] + [MISSING_EXPECTED]
    emitted = {re.match(r"^[^:]+:\d+:\d+: error\[(\w+)\]", line).group(1) for line in expected}  # type: ignore[union-attr]
    assert emitted == set(CODES)


def test_a_trace_file_reads_as_its_lines(write_trace: WriteTrace) -> None:
    path = write_trace(cooperative_trace())
    assert read_trace(path) == parse_trace(cooperative_lines(), path)


def test_numbers_are_bounded_and_non_finite_texts_are_missing_values() -> None:
    """Issue 13, item 17: a finite 1e308 broke the plot's arithmetic; "inf"/"nan" are the writer's texts."""
    costs = {"event": "costs", "tick": 1, "time": 0.5, "weights": {"eta": "inf"}, "costs": {"a": 1, "b": "nan"}}
    costs["terms"] = {"R": {"a": "-inf", "b": 0.5}}
    bb = {"event": "blackboard", "tick": 1, "time": 0.5, "values": {"robot_position": [1e308, 0, 0]}}
    trace = parse_trace(lines(costs, bb))
    sample = trace.costs[0]
    assert (sample.weights, sample.costs, sample.terms) == ({}, {"a": 1.0}, {"R": {"b": 0.5}})
    assert trace.world[0].robot_position is None
    assert problems(lines({"event": "tick", "tick": 10**400, "time": 0})) == [
        "t.jsonl:2:1: error[TRACE003]: 'tick' event: 'tick' is an integer of 1329 bits; "
        "a trace's ticks are from 0 to 1e+12"
    ]


def test_messages_never_echo_an_unbounded_value() -> None:
    task = {"event": "task", "tick": 1, "time": 0, "task": "a", "agent": "r", "phase": "x" * 3000}
    (message,) = problems(lines(task))
    assert "phase 'xxx" in message and len(message) < 200
    (message,) = problems(['{"event":"start","version":' + "9" * 1000 + "}"])
    assert "trace version an integer of 3322 bits is not supported" in message and len(message) < 200
