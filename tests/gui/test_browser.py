"""The pages in a real browser: headless system Chromium driven by Playwright, against a real uvicorn
serving the paper's experiment on the REAL sim backend, ticking on its own at wall-clock pace.

Screenshots of both views go to ``out/screenshots/`` (worker view at a phone's 390x844).
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from playwright.sync_api import Browser, Page, expect, sync_playwright

from costbt_dsl.gui.app import ServeConfig
from tests.gui.conftest import (
    PRESENT_WEIGHTS,
    REPO,
    TOKEN,
    RealServer,
    Served,
    lan_address,
    make_served,
    short_scenario,
)

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
SHOTS = REPO / "out" / "screenshots"
PHONE = {"width": 390, "height": 844}
DESKTOP = {"width": 1366, "height": 1000}
#: Simulated seconds per wall second: the robot's first task (gear2, 10.8 s) takes 5.4 s of wall time,
#: time for the page to flip presence and claim the rotor before the robot starts it.
SPEED = 2.0


@pytest.fixture(scope="module")
def browser() -> Iterator[Browser]:
    """Headless system Chromium (the Makefile's `system` target installs it; no browser download)."""
    if shutil.which(CHROMIUM) is None:
        pytest.fail(f"{CHROMIUM} is missing: install the chromium package (make system)")
    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True)
        yield b
        b.close()


def _live(tmp_path: Path, speed: float) -> Iterator[tuple[Served, RealServer]]:
    s = make_served(tmp_path / "trace.jsonl", ServeConfig(token=TOKEN), speed=speed, start_session=True)
    with RealServer(s, "127.0.0.1") as srv:
        yield s, srv
    s.fanout.tee.close()  # type: ignore[union-attr]


@pytest.fixture
def live(tmp_path: Path) -> Iterator[tuple[Served, RealServer]]:
    """The experiment ticking on its own, served on loopback."""
    yield from _live(tmp_path, SPEED)


#: The claim test needs the robot still carrying gear2 (0-10.8 s of sim time) when the pages have loaded
#: and the worker has pressed: at half speed that is 21.6 s of wall time, enough for a slow Chromium start
#: (at 2x, 5.4 s, it once ran out on a loaded CI machine).
SLOW_SPEED = 0.5


@pytest.fixture
def live_slow(tmp_path: Path) -> Iterator[tuple[Served, RealServer]]:
    """As :func:`live`, at :data:`SLOW_SPEED`."""
    yield from _live(tmp_path, SLOW_SPEED)


def _trace(served: Served) -> list[dict[str, Any]]:
    return [json.loads(line) for line in served.trace_path.read_text("utf-8").splitlines() if line.strip()]


def _plan(page: Page) -> list[str]:
    return [t.strip() for t in page.locator("#plan li:not(.empty)").all_inner_texts()]


def test_worker_claims_the_rotor_and_enters_the_cell(browser: Browser, live_slow: tuple[Served, RealServer]) -> None:
    served, srv = live_slow
    ctx = browser.new_context(viewport=PHONE, device_scale_factor=2, is_mobile=True, has_touch=True)
    worker = ctx.new_page()
    operator = browser.new_page(viewport=DESKTOP)
    worker.goto(srv.url + "/")
    operator.goto(srv.url + "/operator")
    rotor = worker.get_by_role("button", name="I'll do the rotor")
    # outside the cell no task can be taken, and the page says why
    expect(rotor).to_contain_text("step into the cell first", timeout=15_000)
    expect(rotor).to_be_disabled()
    expect(worker.locator("#tasks-hint")).to_contain_text("I'm in the cell")
    expect(worker.locator("#plan li").first).not_to_have_text("no task left for the robot", timeout=15_000)
    assert "rotor" in _plan(worker)
    expect(worker.locator("#robot-now")).to_contain_text("gear2", timeout=15_000)

    # flip presence: the next costs event carries the rule "worker in the cell"'s weights
    worker.get_by_role("switch").check()
    expect(rotor).to_be_enabled(timeout=15_000)
    expect(worker.locator("#tasks-hint")).to_have_text("")
    expect(operator.locator("#f-present")).to_have_text("present", timeout=15_000)
    expect(operator.locator("#f-weights")).to_have_text("η=0.51 ρ=0.49 ξ=0.60 υ=0.00", timeout=15_000)
    events = _trace(served)
    entered = next(e["tick"] for e in events if e["event"] == "blackboard" and e["values"].get("human_present"))
    first_costs = next(e for e in events if e["event"] == "costs" and e["tick"] >= entered)
    assert first_costs["tick"] == entered and first_costs["weights"] == PRESENT_WEIGHTS

    # press the rotor: the trace shows the claim and the robot's plan drops the task
    rotor.click()
    expect(worker.locator("#note")).to_contain_text("You took the rotor", timeout=15_000)
    expect(rotor).to_contain_text("you're on it · tap to give it back", timeout=15_000)
    claim_line = operator.locator("#trace div.ev-task", has_text='"task":"rotor","agent":"worker","phase":"claim"')
    expect(claim_line).to_have_count(1, timeout=15_000)
    expect(worker.locator("#plan")).not_to_contain_text("rotor", timeout=15_000)
    events = _trace(served)
    claim = next(e for e in events if e["event"] == "task" and e["agent"] == "worker" and e["phase"] == "claim")
    assert claim["task"] == "rotor"
    later_plans = [e for e in events if e["event"] == "plan" and e["tick"] >= claim["tick"]]
    assert later_plans and all("rotor" not in e["order"] for e in later_plans)
    assert "rotor" not in _plan(worker)

    # the tree is recoloured live: some node is RUNNING
    expect(operator.locator('#tree g.node[data-status="RUNNING"]').first).to_be_visible(timeout=15_000)
    expect(operator.locator("#legend span")).to_have_count(4)
    operator.wait_for_timeout(1500)  # let the chart gather a few seconds of costs

    SHOTS.mkdir(parents=True, exist_ok=True)
    worker.screenshot(path=str(SHOTS / "worker.png"), full_page=True)
    operator.screenshot(path=str(SHOTS / "operator.png"), full_page=True)
    ctx.close()
    operator.close()


def test_buttons_disable_when_the_robot_holds_the_task_or_it_is_done(
    browser: Browser, live: tuple[Served, RealServer]
) -> None:
    served, srv = live
    page = browser.new_page(viewport=PHONE)
    page.goto(srv.url + "/")
    gear2 = page.get_by_role("button", name="I'll do the gear2")
    expect(gear2).to_contain_text("the robot is carrying it", timeout=30_000)
    expect(gear2).to_be_disabled()
    expect(gear2).to_contain_text("done ✓", timeout=30_000)
    expect(gear2).to_be_disabled()
    events = _trace(served)
    assert any(e["event"] == "task" and e["task"] == "gear2" and e["phase"] == "done" for e in events)
    page.close()


def test_without_the_token_a_lan_browser_is_refused(browser: Browser, tmp_path: Path) -> None:
    addr = lan_address()
    if addr is None:
        pytest.fail("this machine has no non-loopback IPv4 address (hostname -I) to serve the pages on")
    s = make_served(tmp_path / "trace.jsonl", ServeConfig(token=TOKEN), speed=SPEED, start_session=True)
    with RealServer(s, addr) as srv:
        page = browser.new_page(viewport=PHONE)
        resp = page.goto(srv.url + "/")
        assert resp is not None and resp.status == 401
        resp = page.goto(srv.url + "/?token=not-the-token")
        assert resp is not None and resp.status == 403
        resp = page.goto(srv.url + f"/?token={TOKEN}")
        assert resp is not None and resp.status == 200
        # the token left the address bar for an HttpOnly cookie (a redirect)
        assert "token" not in page.url and page.url == srv.url + "/"
        page.get_by_role("switch").check()
        gear1 = page.get_by_role("button", name="I'll do the gear1")
        expect(gear1).to_be_enabled(timeout=15_000)
        expect(page.locator("#conn")).to_have_class("conn live")
        gear1.click()
        expect(gear1).to_contain_text("you're on it", timeout=15_000)
        page.close()
    events = [json.loads(line) for line in s.trace_path.read_text("utf-8").splitlines()]
    assert any(e["event"] == "task" and e["agent"] == "worker" and e["task"] == "gear1" for e in events)
    s.fanout.tee.close()  # type: ignore[union-attr]


# -- issue 13 -------------------------------------------------------------------------------------
def _enter(page: Page) -> None:
    page.get_by_role("switch").check()
    expect(page.locator("#presence-note")).to_have_text("The robot knows you are in the cell.", timeout=15_000)


def _worker_events(served: Served, task: str) -> list[str]:
    return [e["phase"] for e in _trace(served) if e["event"] == "task" and e["agent"] == "worker" and e["task"] == task]


def test_a_run_that_ran_out_of_time_says_so_and_turns_everything_off(browser: Browser, tmp_path: Path) -> None:
    """Issue 13.2: at the scenario's duration the page says the run is over; nothing can be pressed."""
    s = make_served(
        tmp_path / "trace.jsonl",
        ServeConfig(token=TOKEN),
        speed=10.0,
        start_session=True,
        scenario=short_scenario(tmp_path, 20),
    )
    with RealServer(s, "127.0.0.1") as srv:
        page = browser.new_page(viewport=PHONE)
        page.goto(srv.url + "/")
        banner = page.locator("#over-banner")
        expect(banner).to_be_visible(timeout=30_000)
        expect(banner).to_contain_text("The run has ended before the tree finished")
        expect(page.locator("#robot-now")).to_have_text("The run has ended")
        expect(page.get_by_role("switch")).to_be_disabled()
        for button in page.locator("#tasks button").all():
            expect(button).to_be_disabled()
        expect(page.locator("#tasks-hint")).to_contain_text("nothing left to take")
        assert _trace(s)[-1]["event"] == "end"  # written when the time ran out, not at shutdown
        page.close()
    s.fanout.tee.close()  # type: ignore[union-attr]


def test_a_claim_is_undone_and_given_back_from_the_page(browser: Browser, live: tuple[Served, RealServer]) -> None:
    """Issue 13.3: "Undo" right after a claim gives it back; a held task is given back with two taps."""
    served, srv = live
    page = browser.new_page(viewport=PHONE)
    page.goto(srv.url + "/")
    gear1 = page.get_by_role("button", name="I'll do the gear1")
    expect(gear1).to_be_disabled(timeout=15_000)  # outside the cell
    _enter(page)
    expect(gear1).to_be_enabled(timeout=15_000)
    gear1.click()
    undo = page.locator("#undo")
    expect(undo).to_be_visible(timeout=15_000)
    undo.click()
    expect(page.locator("#note")).to_contain_text("You gave the gear1 back", timeout=15_000)
    expect(gear1.locator(".state")).to_have_text("", timeout=15_000)
    expect(gear1).to_be_enabled()
    undone = _worker_events(served, "gear1")
    assert undone == [] or (undone[0] == "claim" and undone[-1] == "abandon")  # undone before or after a tick
    # claim again, then give it back with two taps
    gear1.click()
    expect(gear1).to_contain_text("you're on it · tap to give it back", timeout=15_000)
    abandons = _worker_events(served, "gear1").count("abandon")
    gear1.click()
    expect(gear1).to_contain_text("tap again to give it back")
    assert "gear1" not in served.state.pending_releases  # one tap only armed the button
    assert _worker_events(served, "gear1").count("abandon") == abandons
    gear1.click()
    expect(page.locator("#note")).to_contain_text("You gave the gear1 back", timeout=15_000)
    expect(gear1.locator(".state")).to_have_text("", timeout=15_000)
    phases = _worker_events(served, "gear1")
    assert phases[-1] == "abandon" and phases.count("abandon") == abandons + 1
    assert "gear1" not in served.state.claims
    page.close()


def test_taking_the_robots_task_says_so_and_takes_two_taps(
    browser: Browser, live_slow: tuple[Served, RealServer]
) -> None:
    """Issue 13.7: the robot's task is marked as the robot's; the first tap only arms the button."""
    served, srv = live_slow
    page = browser.new_page(viewport=PHONE)
    page.goto(srv.url + "/")
    _enter(page)
    robots = page.locator("#tasks button.robot")
    expect(robots).to_have_count(1, timeout=15_000)
    task = str(robots.first.get_attribute("data-task"))
    button = page.locator(f'#tasks button[data-task="{task}"]')
    expect(button).to_contain_text("the robot is on it · tap twice to take it over")
    button.click()
    expect(button).to_contain_text("tap again to take it from the robot")
    assert _worker_events(served, task) == [] and task not in served.state.pending_claims  # nothing sent
    button.click()
    expect(page.locator("#note")).to_contain_text(f"You took the {task} from the robot", timeout=15_000)
    expect(button).to_contain_text("you're on it", timeout=15_000)
    events = _trace(served)
    assert any(
        e["event"] == "task" and e["task"] == task and e["agent"] == "robot" and e["phase"] == "abandon" for e in events
    )
    page.close()


def test_a_lost_connection_is_shown_and_turns_the_buttons_off(browser: Browser, tmp_path: Path) -> None:
    """Issue 13.7: when the stream ends the page says so in words and nothing can be tapped."""
    s = make_served(tmp_path / "trace.jsonl", ServeConfig(token=TOKEN), speed=SPEED, start_session=True)
    srv = RealServer(s, "127.0.0.1")
    with srv:
        page = browser.new_page(viewport=PHONE)
        page.goto(srv.url + "/")
        _enter(page)
        gear1 = page.get_by_role("button", name="I'll do the gear1")
        expect(gear1).to_be_enabled(timeout=15_000)
        expect(page.locator("#conn-banner")).to_be_hidden()
        srv.server.request_stop()
        srv.thread.join(20)
        expect(page.locator("#conn-banner")).to_be_visible(timeout=15_000)
        expect(page.locator("#conn-banner")).to_contain_text("Connection lost")
        expect(page.locator("#conn")).to_have_class("conn lost")
        expect(gear1).to_be_disabled()
        expect(page.get_by_role("switch")).to_be_disabled()
        expect(page.locator("#tasks-hint")).to_contain_text("Not connected")
        page.close()
    s.fanout.tee.close()  # type: ignore[union-attr]


def test_the_pages_run_under_the_policy_and_cannot_be_framed(browser: Browser, live: tuple[Served, RealServer]) -> None:
    """Issue 13.6: no Content-Security-Policy violation on either page; a frame of the page stays empty."""
    _, srv = live
    violations: list[str] = []
    for path in ("/", "/operator"):
        page = browser.new_page(viewport=DESKTOP)
        page.on("console", lambda m: violations.append(m.text) if "Content Security Policy" in m.text else None)
        page.goto(srv.url + path)
        expect(page.locator("#conn")).to_have_class("conn live", timeout=15_000)
        if path == "/operator":
            expect(page.locator("#tree svg")).to_have_count(1, timeout=15_000)
        page.wait_for_timeout(500)
        page.close()
    assert violations == []
    framer = browser.new_page(viewport=DESKTOP)
    framer.set_content(f'<iframe id="f" src="{srv.url}/" width="400" height="600"></iframe>')
    framer.wait_for_timeout(1000)
    frame = framer.frames[1]
    assert frame.locator("#tasks").count() == 0  # blocked by frame-ancestors 'none'
    framer.close()
