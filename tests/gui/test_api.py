"""The server's API against the real app and the REAL sim session: bad input on every endpoint, token, rate limit.

The session is ticked by hand (``session.step()``) so each case sets up exactly the cell it needs.
Clients are placed with TestClient's ``client=`` (the ASGI scope's peer address); one test also
runs a real uvicorn on a non-loopback address of this machine.
"""

from __future__ import annotations

import asyncio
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
    short_scenario,
    wait_for,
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


def enter(c: TestClient, headers: dict[str, str] | None = None) -> None:
    """The worker switches "I'm in the cell" on (a claim needs them in the cell)."""
    resp = c.post("/api/presence", json={"worker": "worker", "present": True}, headers=headers or {})
    assert resp.status_code == 202, resp.text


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
    enter(client)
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
    enter(client)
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
        page = c.get("/", params={"worker": "worker", "token": TOKEN})
        assert page.status_code == 200
        # the token moved from the address into the cookie: a redirect to the page without it
        (redirect,) = page.history
        assert redirect.status_code == 303 and redirect.headers["location"] == "/?worker=worker"
        cookie = redirect.headers["set-cookie"]
        assert f"costbt_token={TOKEN}" in cookie and "HttpOnly" in cookie and "SameSite=Strict" in cookie
        assert "token" not in str(page.url.query)
        # the page opened with the token carries it for its script's POST header
        assert f'<meta name="costbt-token" content="{TOKEN}">' in page.text
        assert c.get("/api/state").status_code == 200  # the cookie the page set
        c.cookies.clear()
        assert c.get("/api/state", headers=AUTH).status_code == 200
        enter(c, AUTH)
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
    enter(client)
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
            enter(c)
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


# -- issue 13 -------------------------------------------------------------------------------------
DEEP = b"[" * 3000


@pytest.mark.parametrize("path", ["/api/claim", "/api/release", "/api/presence"])
@pytest.mark.parametrize("body", [DEEP, b'{"worker": ' + b"[" * 2000, b'{"worker": "worker", "task": ' + b"[" * 1500])
def test_a_deeply_nested_body_is_400_not_a_server_error(client: TestClient, path: str, body: bytes) -> None:
    """Issue 13.1: the parser's RecursionError is bad input (400 bad-json), never a 500 with a traceback."""
    refused(client.post(path, content=body, headers={"Content-Type": "application/json"}), "bad-json")
    assert client.get("/api/state").status_code == 200


def test_a_deeply_nested_body_keeps_the_connection_on_a_real_server(tmp_path: Path) -> None:
    """Issue 13.1 through uvicorn: the refusal is a 400 and the same keep-alive client goes on."""
    s = make_served(tmp_path / "t.jsonl", ServeConfig())
    with RealServer(s, "127.0.0.1") as srv, httpx.Client(base_url=srv.url, timeout=10) as c:
        for _ in range(3):
            refused(c.post("/api/presence", content=DEEP, headers={"Content-Type": "application/json"}), "bad-json")
            assert c.get("/api/state").status_code == 200
        assert c.post("/api/presence", json={"worker": "worker", "present": True}).status_code == 202


def test_a_run_ended_by_its_duration_is_over_at_once(tmp_path: Path, caplog: Any) -> None:
    """Issue 13.2: at the scenario's duration the trace ends (`end`), the state is over, intentions are refused."""
    s = make_served(
        tmp_path / "t.jsonl", ServeConfig(), speed=20.0, start_session=True, scenario=short_scenario(tmp_path, 1)
    )
    with local(s.app) as c:
        wait_for("the run's end", lambda: s.state.finished is not None)
        events = s.events()
        kinds = [e["event"] for e in events]
        assert kinds[-2:] == ["blackboard", "end"] and "halt_tree" in kinds[-40:]
        ticks = s.state.tick
        assert events[-1]["ticks"] == ticks and events[-1]["status"] == "RUNNING" and 10 <= ticks <= 11
        state = c.get("/api/state").json()
        assert state["over"] is True and state["finished"] == {"ticks": ticks, "status": "RUNNING"}
        refused(c.post("/api/presence", json={"worker": "worker", "present": True}), "run-over")
        refused(c.post("/api/claim", json={"worker": "worker", "task": "rotor"}), "run-over")
        refused(c.post("/api/release", json={"worker": "worker", "task": "rotor"}), "run-over")
        assert not s.session.running
        wait_for("the log line", lambda: any("the run is over" in r.getMessage() for r in caplog.records))
        assert any("the scenario's duration ran out after" in r.getMessage() for r in caplog.records)
    ends = [e for e in s.events() if e["event"] == "end"]
    assert len(ends) == 1  # the shutdown does not end it twice


def test_a_claim_from_outside_the_cell_is_refused(client: TestClient, served: Served) -> None:
    """Issue 13.3: a worker must be in the cell to claim (else nobody would ever do the task)."""
    served.session.step()
    resp = client.post("/api/claim", json={"worker": "worker", "task": "rotor"})
    refused(resp, "not-present")
    assert "not in the cell" in resp.json()["message"]
    assert client.get("/api/state").json()["present"] == {"worker": False}
    served.session.step()
    assert not [e for e in served.events() if e["event"] == "task" and e["agent"] == "worker"]
    assert client.get("/api/state").json()["present"] == {"worker": False}
    # entering and claiming before the next tick: the presence applies first, the claim holds
    enter(client)
    assert client.get("/api/state").json()["present"] == {"worker": True}  # not a snapshot of before
    assert client.post("/api/claim", json={"worker": "worker", "task": "rotor"}).status_code == 202
    assert next(t for t in client.get("/api/state").json()["tasks"] if t["id"] == "rotor")["pending"] is True
    served.session.step()
    assert served.state.claims.get("rotor") == "worker"
    # leaving withdraws the claim (the cell's abandon): the robot plans the rotor again
    assert client.post("/api/presence", json={"worker": "worker", "present": False}).status_code == 202
    refused(client.post("/api/claim", json={"worker": "worker", "task": "stator"}), "not-present")
    served.session.step()
    served.session.step()
    assert "rotor" not in served.state.claims and "rotor" in served.state.plan
    phases = [e["phase"] for e in served.events() if e["event"] == "task" and e["agent"] == "worker"]
    assert phases[-1] == "abandon"


def test_a_claim_can_be_given_back_and_a_mis_tap_undone(client: TestClient, served: Served) -> None:
    """Issue 13.3: /api/release gives a held claim back (abandon); a pending one is undone in the same tick."""
    served.session.step()
    enter(client)
    refused(client.post("/api/release", json={"worker": "worker", "task": "rotor"}), "not-holder")
    assert client.post("/api/claim", json={"worker": "worker", "task": "rotor"}).status_code == 202
    served.session.step()
    assert "rotor" not in served.state.plan
    assert client.post("/api/release", json={"worker": "worker", "task": "rotor"}).status_code == 202
    assert next(t for t in client.get("/api/state").json()["tasks"] if t["id"] == "rotor")["releasing"] is True
    refused(client.post("/api/release", json={"worker": "worker", "task": "rotor"}), "not-holder")  # once
    served.session.step()
    assert "rotor" not in served.state.claims and "rotor" in served.state.plan
    # a mis-tap: claimed and undone before the next tick; the trace shows both, the task is free
    assert client.post("/api/claim", json={"worker": "worker", "task": "stator"}).status_code == 202
    assert client.post("/api/release", json={"worker": "worker", "task": "stator"}).status_code == 202
    assert next(t for t in client.get("/api/state").json()["tasks"] if t["id"] == "stator")["holder"] is None
    served.session.step()
    tick = served.state.tick
    stator = [
        e["phase"] for e in served.events() if e["event"] == "task" and e["task"] == "stator" and e["tick"] == tick
    ]
    assert stator == ["claim", "abandon"] and "stator" not in served.state.claims
    assert "stator" in served.state.plan


def test_release_is_refused_where_the_backend_cannot_give_a_claim_back(client: TestClient, served: Served) -> None:
    """ros2's session says releasable=False: the page is told, and a release is refused."""
    served.session._info = dataclasses.replace(served.session.info, releasable=False)  # type: ignore[attr-defined]
    assert client.get("/api/state").json()["releasable"] is False
    refused(client.post("/api/release", json={"worker": "worker", "task": "rotor"}), "release-unsupported")


def test_many_clients_share_one_snapshot_built_off_the_loop(tmp_path: Path) -> None:
    """Issue 13.4: 120 streams opened at once: one snapshot is built, on a worker thread, not per client."""
    s = make_served(tmp_path / "t.jsonl", ServeConfig())
    for _ in range(30):
        s.session.step()
    cache = s.app.state.snapshots

    async def clients(url: str) -> list[dict[str, Any]]:
        limits = httpx.Limits(max_connections=200)
        async with httpx.AsyncClient(base_url=url, timeout=30, limits=limits) as c:

            async def first(i: int) -> dict[str, Any]:
                async with c.stream("GET", "/api/events") as resp:
                    data = ""
                    async for line in resp.aiter_lines():
                        if line.startswith("data: "):
                            data = line[6:]
                            break
                    return dict(json.loads(data))

            return list(await asyncio.gather(*(first(i) for i in range(120))))

    with RealServer(s, "127.0.0.1") as srv:
        firsts = asyncio.run(clients(srv.url))
        state = httpx.get(srv.url + "/api/state", timeout=10).json()
        loop_thread = srv.thread.ident
    assert all(f["tick"] == 30 and f["seq"] == firsts[0]["seq"] for f in firsts)
    assert state["seq"] == firsts[0]["seq"]
    assert cache.builds == 1  # one build for 121 readers of one batch
    assert loop_thread not in cache.build_threads


def test_presence_is_rate_limited_per_client(tmp_path: Path) -> None:
    """Issue 13.5: presence changes have their own token bucket, as claims do."""
    now = [100.0]
    s = make_served(tmp_path / "t.jsonl", ServeConfig(presence_rate=0.5, presence_burst=2), clock=lambda: now[0])
    try:
        with local(s.app) as c:
            for present in (True, False):
                assert c.post("/api/presence", json={"worker": "worker", "present": present}).status_code == 202
            resp = c.post("/api/presence", json={"worker": "worker", "present": True})
            refused(resp, "rate-limited")
            assert resp.headers["Retry-After"] == "2"
            now[0] += 2.0
            assert c.post("/api/presence", json={"worker": "worker", "present": True}).status_code == 202
    finally:
        s.session.stop()


def test_refusals_are_rate_limited_and_logged_aggregated(tmp_path: Path, caplog: Any) -> None:
    """Issue 13.5: a LAN host without the token gets 10 refusals, then 429s; the log has a line per window."""
    now = [100.0]
    s = make_served(tmp_path / "t.jsonl", ServeConfig(token=TOKEN), clock=lambda: now[0])
    try:
        with remote(s.app) as c, caplog.at_level(logging.WARNING, logger="costbt.gui"):
            for _ in range(10):
                refused(c.get("/api/state"), "token-missing")
            for _ in range(40):
                refused(c.get("/api/state"), "rate-limited")
            refused(c.get("/api/state", headers=AUTH), "rate-limited")  # not even checked now
            lines = [r.getMessage() for r in caplog.records]
            assert len([m for m in lines if "401 token-missing" in m]) == 1
            assert len([m for m in lines if "429 rate-limited" in m]) == 1
            now[0] += 61.0
            assert c.get("/api/state", headers=AUTH).status_code == 200  # refilled
            refused(c.get("/api/state"), "token-missing")
            lines = [r.getMessage() for r in caplog.records]
            assert any("9 more 401 token-missing from 192.168.77.20" in m for m in lines), lines
            assert len([m for m in lines if "401 token-missing" in m and m.startswith("refused")]) == 2
            # the loopback client is never limited
            with local(s.app) as mine:
                assert all(mine.get("/api/state").status_code == 200 for _ in range(20))
        lines = [r.getMessage() for r in caplog.records]
        assert any("40 more 429 rate-limited from 192.168.77.20" in m for m in lines), lines  # flushed at shutdown
    finally:
        s.session.stop()


SECURITY = {
    "x-frame-options": "DENY",
    "x-content-type-options": "nosniff",
    "referrer-policy": "no-referrer",
}


def _secure(resp: httpx.Response) -> None:
    for name, value in SECURITY.items():
        assert resp.headers.get(name) == value, (resp.request.url, name, resp.headers)
    csp = resp.headers["content-security-policy"]
    assert "frame-ancestors 'none'" in csp and "script-src 'self'" in csp and "default-src 'none'" in csp


def test_every_response_carries_the_security_headers(served: Served) -> None:
    """Issue 13.6: CSP (no framing, only the server's own scripts), X-Frame-Options, nosniff, on every answer."""
    with local(served.app) as c:
        for path in ("/", "/operator", "/static/live.js", "/static/style.css", "/api/state", "/api/tree.svg"):
            _secure(c.get(path))
        _secure(c.get("/static/nothing.js"))
        _secure(c.get("/api/nothing"))
        _secure(c.post("/api/presence", json={"worker": "worker", "present": True}))
        _secure(c.post("/api/claim", content=b"{", headers={"Content-Type": "application/json"}))
    with remote(served.app) as c:
        _secure(c.get("/"))  # a refusal by the middleware
        page = c.get("/?token=" + TOKEN)
        _secure(page)
        _secure(page.history[0])  # the redirect that moves the token into the cookie
    for name in ("index.html", "operator.html"):  # nothing inline that the policy would block
        html = (Path(__file__).resolve().parents[2] / "costbt_dsl" / "gui" / "static" / name).read_text("utf-8")
        assert "style=" not in html and "<script>" not in html and "onclick" not in html


def test_a_token_in_the_address_moves_into_the_cookie(served: Served) -> None:
    """Issue 13.6: a page opened with ?token= is redirected without it; only pages redirect."""
    with remote(served.app) as c:
        resp = c.get("/operator", params={"token": TOKEN}, follow_redirects=False)
        assert resp.status_code == 303 and resp.headers["location"] == "/operator"
        assert f"costbt_token={TOKEN}" in resp.headers["set-cookie"]
        c.cookies.clear()
        api = c.get("/api/state", params={"token": TOKEN}, follow_redirects=False)
        assert api.status_code == 200  # scripts may still name it on API reads
        c.cookies.clear()
        wrong = c.get("/", params={"token": "nope"}, follow_redirects=False)
        refused(wrong, "token-wrong")
        assert "set-cookie" not in wrong.headers
    with local(served.app) as c:  # no token, no meta: nothing to leak
        assert "costbt-token" not in c.get("/").text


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
        assert c.post("/api/presence", json={"worker": "worker", "present": True}, headers=AUTH).status_code == 202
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
