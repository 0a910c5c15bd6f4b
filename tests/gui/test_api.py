"""The server's API against the real app and the REAL sim session: bad input on every endpoint, token, rate limit.

The session is ticked by hand (``session.step()``) so each case sets up exactly the cell it needs.
Clients are placed with TestClient's ``client=`` (the ASGI scope's peer address); one test also
runs a real uvicorn on a non-loopback address of this machine.
"""

from __future__ import annotations

import dataclasses
import json
import logging
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest

from costbt_dsl.gui.api_errors import CODES, STATUS
from costbt_dsl.gui.app import ServeConfig
from tests.gui.conftest import (
    ALONE_WEIGHTS,
    PRESENT_WEIGHTS,
    TOKEN,
    RealServer,
    Served,
    TestClient,
    lan_address,
    make_served,
)

LOOPBACK = ("127.0.0.1", 51000)
REMOTE = ("192.168.77.20", 51000)
LOCAL_URL = "http://127.0.0.1:8000"
REMOTE_URL = "http://192.168.77.1:8000"
AUTH = {"X-Costbt-Token": TOKEN}


def local(app: Any) -> TestClient:
    """A client on loopback addressing a loopback host: no token needed."""
    return TestClient(app, base_url=LOCAL_URL, client=LOOPBACK)


def remote(app: Any) -> TestClient:
    """A client on another machine of the LAN."""
    return TestClient(app, base_url=REMOTE_URL, client=REMOTE)


def refused(resp: httpx.Response, code: str) -> None:
    """``resp`` is the refusal ``code`` with its status."""
    assert resp.status_code == STATUS[code], (resp.status_code, resp.text)
    assert resp.json()["error"] == code, resp.text


@pytest.fixture
def client(served: Served) -> Iterator[TestClient]:
    """A loopback client of the served experiment, lifespan running."""
    with local(served.app) as c:
        yield c


# -- pages and state ----------------------------------------------------------------------------
def test_pages_and_assets_are_served_locally(client: TestClient) -> None:
    worker = client.get("/")
    assert worker.status_code == 200 and "text/html" in worker.headers["content-type"]
    assert "/static/worker.js" in worker.text and "http" not in worker.text.split("<body", 1)[1]
    operator = client.get("/operator")
    assert operator.status_code == 200 and "/static/operator.js" in operator.text
    for name in ("live.js", "worker.js", "operator.js", "chart.js", "style.css"):
        asset = client.get(f"/static/{name}")
        assert asset.status_code == 200
        assert "http://" not in asset.text and "https://" not in asset.text and "@import" not in asset.text  # no CDN
    assert client.get("/static/nothing.js").status_code == 404
    assert client.get("/static/../app.py").status_code == 404


def test_state_lists_tasks_and_workers(client: TestClient, served: Served) -> None:
    served.session.step()
    state = client.get("/api/state").json()
    assert [t["id"] for t in state["tasks"]] == ["gear1", "gear2", "rotor", "stator"]
    assert state["workers"] == ["worker"]
    assert state["tick"] == 1 and state["weights"] == ALONE_WEIGHTS
    assert state["plan"] == ["gear2", "rotor", "stator", "gear1"]  # the robot alone: the closest first
    assert state["diagram"] is True
    assert state["statuses"]["boxing"] == "RUNNING" and state["robot"]["task"] == "gear2"


def test_tree_svg_tags_every_node_with_its_path(client: TestClient) -> None:
    resp = client.get("/api/tree.svg")
    assert resp.status_code == 200 and resp.headers["content-type"].startswith("image/svg+xml")
    assert 'data-path="boxing"' in resp.text and 'data-path="pp_rotor/approach"' in resp.text


def test_no_diagram_is_503(tmp_path: Path) -> None:
    s = make_served(tmp_path / "t.jsonl", ServeConfig(), draw=False)
    try:
        with local(s.app) as c:
            refused(c.get("/api/tree.svg"), "no-diagram")
    finally:
        s.session.stop()


# -- claims -----------------------------------------------------------------------------------
def test_claim_becomes_the_sim_claim_event_and_the_plan_drops_the_task(client: TestClient, served: Served) -> None:
    served.session.step()
    resp = client.post("/api/claim", json={"worker": "worker", "task": "rotor"})
    assert resp.status_code == 202 and resp.json()["accepted"] is True
    served.session.step()
    events = served.events()
    claims = [e for e in events if e["event"] == "task" and e["phase"] == "claim" and e["agent"] == "worker"]
    assert claims == [
        {"event": "task", "tick": 2, "time": claims[0]["time"], "task": "rotor", "agent": "worker", "phase": "claim"}
    ]
    plans = [e["order"] for e in events if e["event"] == "plan" and e["tick"] >= 2]
    assert plans and "rotor" not in plans[-1]
    assert client.get("/api/state").json()["claims"]["rotor"] == "worker"


def test_duplicate_claim_is_409_pending_and_after(client: TestClient, served: Served, caplog: Any) -> None:
    served.session.step()
    assert client.post("/api/claim", json={"worker": "worker", "task": "stator"}).status_code == 202
    with caplog.at_level(logging.WARNING, logger="costbt.gui"):
        refused(client.post("/api/claim", json={"worker": "worker", "task": "stator"}), "already-claimed")
    assert any("409 already-claimed" in r.getMessage() for r in caplog.records)
    served.session.step()
    refused(client.post("/api/claim", json={"worker": "worker", "task": "stator"}), "already-claimed")


def test_claim_of_a_done_task_is_409(client: TestClient, served: Served) -> None:
    served.step_until(lambda st: "gear2" in st.done)
    refused(client.post("/api/claim", json={"worker": "worker", "task": "gear2"}), "task-done")


def test_claim_of_what_the_robot_carries_is_409(client: TestClient, served: Served) -> None:
    served.step_until(lambda st: st.robot_carrying() == "gear2")
    refused(client.post("/api/claim", json={"worker": "worker", "task": "gear2"}), "robot-holds")
    state = client.get("/api/state").json()
    assert next(t for t in state["tasks"] if t["id"] == "gear2")["robot_holds"] is True


def test_claim_after_the_run_is_409(client: TestClient, served: Served) -> None:
    while served.session.step():
        pass
    refused(client.post("/api/claim", json={"worker": "worker", "task": "gear1"}), "run-over")


@pytest.mark.parametrize(
    ("body", "content_type", "code"),
    [
        (b"{not json", "application/json", "bad-json"),
        (b"\xff\xfe", "application/json", "bad-json"),
        (b"[1, 2]", "application/json", "bad-body"),
        (b'{"worker": "worker"}', "application/json", "bad-body"),
        (b'{"worker": "worker", "task": 3}', "application/json", "bad-body"),
        (b'{"worker": "worker", "task": "  "}', "application/json", "bad-body"),
        (b'{"worker": "worker", "task": "rotor", "admin": true}', "application/json", "bad-body"),
        (b'{"worker": "worker", "task": "rotor"}', "text/plain", "unsupported-media-type"),
        (b'{"worker": "worker", "task": "rotor"}', "", "unsupported-media-type"),
        (b'{"worker": "nobody", "task": "rotor"}', "application/json", "unknown-worker"),
        (b'{"worker": "worker", "task": "flux"}', "application/json", "unknown-task"),
        (b'{"worker": "worker", "task": "' + b"x" * 5000 + b'"}', "application/json", "body-too-large"),
    ],
)
def test_bad_claims_are_refused_and_logged(
    client: TestClient, served: Served, caplog: Any, body: bytes, content_type: str, code: str
) -> None:
    headers = {"Content-Type": content_type} if content_type else {}
    with caplog.at_level(logging.WARNING, logger="costbt.gui"):
        refused(client.post("/api/claim", content=body, headers=headers), code)
    assert any(f"{STATUS[code]} {code}" in r.getMessage() and "/api/claim" in r.getMessage() for r in caplog.records)
    served.session.step()
    assert not [e for e in served.events() if e["event"] == "task" and e["agent"] == "worker"]


@pytest.mark.parametrize(
    ("body", "code"),
    [
        (b"nope", "bad-json"),
        (b'{"worker": "worker", "present": "yes"}', "bad-body"),
        (b'{"worker": "worker", "present": 1}', "bad-body"),
        (b'{"present": true}', "bad-body"),
        (b'"worker"', "bad-body"),
        (b'{"worker": "ghost", "present": true}', "unknown-worker"),
    ],
)
def test_bad_presence_is_refused_and_logged(client: TestClient, caplog: Any, body: bytes, code: str) -> None:
    with caplog.at_level(logging.WARNING, logger="costbt.gui"):
        refused(client.post("/api/presence", content=body, headers={"Content-Type": "application/json"}), code)
    assert any(f"{STATUS[code]} {code}" in r.getMessage() for r in caplog.records)


def test_presence_switches_the_weights(client: TestClient, served: Served) -> None:
    served.session.step()
    assert served.state.weights == ALONE_WEIGHTS
    assert client.post("/api/presence", json={"worker": "worker", "present": True}).status_code == 202
    served.session.step()
    costs = [e for e in served.events() if e["event"] == "costs"]
    assert costs[-1]["weights"] == PRESENT_WEIGHTS and costs[-1]["tick"] == 2
    assert client.get("/api/state").json()["human_present"] is True
    assert client.post("/api/presence", json={"worker": "worker", "present": False}).status_code == 202
    served.session.step()
    assert [e for e in served.events() if e["event"] == "costs"][-1]["weights"] == ALONE_WEIGHTS


def test_presence_is_read_only_where_the_backend_reads_it_from_sensors(client: TestClient, served: Served) -> None:
    # the ros2 session says so (tests/gui/test_ros2_serve.py runs it over DDS); here the sim session is told the same
    served.session._info = dataclasses.replace(served.session.info, presence_settable=False)  # type: ignore[attr-defined]
    assert client.get("/api/state").json()["presence_settable"] is False
    refused(client.post("/api/presence", json={"worker": "worker", "present": True}), "presence-read-only")
    served.session.step()
    assert client.get("/api/state").json()["human_present"] is not True


def test_wrong_methods_and_paths(client: TestClient) -> None:
    assert client.get("/api/claim").status_code == 405
    assert client.post("/api/state", json={}).status_code == 405
    assert client.get("/api/nothing").status_code == 404


# -- the token ----------------------------------------------------------------------------------
def test_remote_clients_need_the_token(served: Served, caplog: Any) -> None:
    with remote(served.app) as c, caplog.at_level(logging.WARNING, logger="costbt.gui"):
        for path in ("/", "/operator", "/api/state", "/api/tree.svg", "/static/live.js", "/api/events"):
            refused(c.get(path), "token-missing")
        refused(c.post("/api/claim", json={"worker": "worker", "task": "rotor"}), "token-missing")
        refused(c.get("/api/state", params={"token": "guess"}), "token-wrong")
        refused(
            c.post("/api/claim", json={"worker": "worker", "task": "rotor"}, headers={"X-Costbt-Token": "x"}),
            "token-wrong",
        )
        # state-changing requests carry the token in the header, not in the URL
        refused(
            c.post("/api/claim", params={"token": TOKEN}, json={"worker": "worker", "task": "rotor"}), "token-missing"
        )
    assert any("192.168.77.20" in r.getMessage() and "401 token-missing" in r.getMessage() for r in caplog.records)


def test_remote_clients_with_the_token_get_in(served: Served) -> None:
    with remote(served.app) as c:
        page = c.get("/", params={"token": TOKEN})
        assert page.status_code == 200
        assert "costbt_token=" in page.headers["set-cookie"] and "HttpOnly" in page.headers["set-cookie"]
        assert c.get("/api/state").status_code == 200  # the cookie the page set
        c.cookies.clear()
        assert c.get("/api/state", headers=AUTH).status_code == 200
        assert c.post("/api/claim", json={"worker": "worker", "task": "rotor"}, headers=AUTH).status_code == 202


def test_a_rebound_host_name_gets_no_loopback_exemption(served: Served) -> None:
    with TestClient(served.app, base_url="http://evil.example:8000", client=LOOPBACK) as c:
        refused(c.post("/api/claim", json={"worker": "worker", "task": "rotor"}), "token-missing")
        refused(c.get("/api/state"), "token-missing")


def test_cross_origin_posts_are_refused(client: TestClient) -> None:
    resp = client.post(
        "/api/claim", json={"worker": "worker", "task": "rotor"}, headers={"Origin": "http://evil.example"}
    )
    refused(resp, "cross-origin")
    ok = client.post("/api/claim", json={"worker": "worker", "task": "rotor"}, headers={"Origin": LOCAL_URL})
    assert ok.status_code == 202


def test_without_a_token_only_loopback_gets_in(tmp_path: Path) -> None:
    s = make_served(tmp_path / "t.jsonl", ServeConfig(token=None))
    try:
        with remote(s.app) as c:
            refused(c.get("/api/state"), "token-missing")
            refused(c.get("/api/state", headers={"X-Costbt-Token": "anything"}), "token-wrong")
        with local(s.app) as c:
            assert c.get("/api/state").status_code == 200
    finally:
        s.session.stop()


# -- the rate limit -----------------------------------------------------------------------------
def test_claims_are_rate_limited_per_client(tmp_path: Path, caplog: Any) -> None:
    now = [100.0]
    s = make_served(tmp_path / "t.jsonl", ServeConfig(claim_rate=0.5, claim_burst=2), clock=lambda: now[0])
    try:
        with local(s.app) as c, caplog.at_level(logging.WARNING, logger="costbt.gui"):
            assert c.post("/api/claim", json={"worker": "worker", "task": "rotor"}).status_code == 202
            refused(c.post("/api/claim", json={"worker": "worker", "task": "rotor"}), "already-claimed")
            resp = c.post("/api/claim", json={"worker": "worker", "task": "gear1"})
            refused(resp, "rate-limited")
            assert resp.headers["Retry-After"] == "2"
            now[0] += 2.0
            assert c.post("/api/claim", json={"worker": "worker", "task": "gear1"}).status_code == 202
            other = TestClient(s.app, base_url=LOCAL_URL, client=("127.0.0.2", 1))
            assert other.post("/api/claim", json={"worker": "worker", "task": "gear2"}).status_code == 202
        assert any("429 rate-limited" in r.getMessage() for r in caplog.records)
    finally:
        s.session.stop()


# -- every refusal code ---------------------------------------------------------------------------
def test_every_refusal_code_is_exercised() -> None:
    """Each code of api_errors.CODES is produced by a case of this file (the names in the source)."""
    source = Path(__file__).read_text("utf-8")
    for code in CODES:
        assert f'"{code}"' in source.split("def test_every_refusal_code_is_exercised", 1)[0], code
    assert set(CODES) == set(STATUS)


# -- a real uvicorn -------------------------------------------------------------------------------
def test_real_server_on_a_lan_address_needs_the_token(tmp_path: Path) -> None:
    addr = lan_address()
    if addr is None:
        pytest.fail("this machine has no non-loopback IPv4 address (hostname -I) to test a real bind on")
    s = make_served(tmp_path / "t.jsonl", ServeConfig(token=TOKEN))
    with RealServer(s, addr) as srv, httpx.Client(base_url=srv.url, timeout=10) as c:
        refused(c.get("/api/state"), "token-missing")
        refused(c.get("/api/state", params={"token": "wrong"}), "token-wrong")
        assert c.get("/api/state", params={"token": TOKEN}).status_code == 200
        refused(c.post("/api/claim", json={"worker": "worker", "task": "rotor"}), "token-missing")
        assert c.post("/api/claim", json={"worker": "worker", "task": "rotor"}, headers=AUTH).status_code == 202
    events = s.events()
    assert [e["event"] for e in events[-3:]] == ["halt_tree", "blackboard", "end"]


def test_event_stream_pushes_a_snapshot_then_each_tick(tmp_path: Path) -> None:
    s = make_served(tmp_path / "t.jsonl", ServeConfig())
    with RealServer(s, "127.0.0.1") as srv, httpx.Client(base_url=srv.url, timeout=10) as c:
        s.session.step()
        with c.stream("GET", "/api/events") as resp:
            assert resp.headers["content-type"].startswith("text/event-stream")
            lines = resp.iter_lines()
            first = _next_event(lines)
            assert first[0] == "state" and first[1]["tick"] == 1
            seq = first[1]["seq"]  # the start line's batch, then tick 1's
            assert seq == 2 and [e["event"] for e in first[1]["trace_tail"]][:2] == ["start", "tick"]
            s.session.step()
            kind, batch = _next_event(lines)
            assert kind == "trace" and batch["seq"] == seq + 1 and batch["state"]["tick"] == 2
            assert [e["event"] for e in batch["events"]][0] == "tick"
            srv.server.request_stop()
            assert _next_event(lines)[0] == "bye"


def _next_event(lines: Iterator[str]) -> tuple[str, Any]:
    kind, data = "", ""
    for line in lines:
        if line.startswith("event: "):
            kind = line[7:]
        elif line.startswith("data: "):
            data = line[6:]
        elif line == "" and kind:
            return kind, json.loads(data)
    raise AssertionError("the stream ended")
