"""The server's parts on their own: loopback detection, the token policy, the rate limiter, the fan-out
(a slow client never blocks the tree), the ticker's pace and stop, the tree's SVG tags."""

from __future__ import annotations

import asyncio
import io
import json
import logging
import threading
import time

import pytest

from costbt_dsl.gui.events import CLOSED, OVERFLOW, TraceFanout
from costbt_dsl.gui.live_state import COST_HISTORY, TRACE_TAIL, LiveState
from costbt_dsl.gui.refusal_log import RefusalLog
from costbt_dsl.gui.security import Access, RateLimiter, TokenPolicy, is_loopback, new_token
from costbt_dsl.gui.ticker import Ticker
from costbt_dsl.gui.tree_svg import tag_svg


@pytest.mark.parametrize(
    ("host", "expected"),
    [
        ("127.0.0.1", True),
        ("127.8.9.10", True),
        ("::1", True),
        ("[::1]", True),
        ("::ffff:127.0.0.1", True),
        ("localhost", True),
        ("192.168.1.4", False),
        ("10.0.0.1", False),
        ("::ffff:192.168.1.4", False),
        ("fe80::1%eth0", False),
        ("0.0.0.0", False),
        ("testclient", False),
        ("localhost.evil.example", False),
        ("", False),
        (None, False),
    ],
)
def test_is_loopback(host: str | None, expected: bool) -> None:
    assert is_loopback(host) is expected


def test_tokens_are_long_random_and_url_safe() -> None:
    tokens = {new_token() for _ in range(50)}
    assert len(tokens) == 50
    assert all(len(t) >= 43 and t.replace("-", "").replace("_", "").isalnum() for t in tokens)


def test_token_policy() -> None:
    p = TokenPolicy("s3cret")
    assert p.check("127.0.0.1", None) is Access.granted
    assert p.check("192.168.1.4", None) is Access.missing
    assert p.check("192.168.1.4", "") is Access.missing
    assert p.check("192.168.1.4", "s3cre") is Access.wrong
    assert p.check("192.168.1.4", "s3cret!") is Access.wrong
    assert p.check("192.168.1.4", "s3cret") is Access.granted
    assert p.check("192.168.1.4", "sëcret") is Access.wrong  # non-ASCII compares, never raises
    strict = TokenPolicy("s3cret", loopback_exempt=False)
    assert strict.check("127.0.0.1", None) is Access.missing
    assert TokenPolicy(None).check("192.168.1.4", "anything") is Access.wrong


def test_rate_limiter_buckets_refill_per_key() -> None:
    now = [0.0]
    rl = RateLimiter(rate=1.0, burst=2, clock=lambda: now[0])
    assert rl.acquire("a") == 0.0 and rl.acquire("a") == 0.0
    assert rl.acquire("a") == pytest.approx(1.0)
    assert rl.acquire("b") == 0.0
    now[0] = 0.5
    assert rl.acquire("a") == pytest.approx(0.5)
    now[0] = 1.0
    assert rl.acquire("a") == 0.0
    now[0] = 100.0  # refills to the burst, not beyond
    assert [rl.acquire("a") for _ in range(3)][:2] == [0.0, 0.0] and rl.acquire("a") > 0
    with pytest.raises(ValueError):
        RateLimiter(rate=0.0, burst=1, clock=time.monotonic)


def _start_line() -> str:
    return '{"event":"start","version":1,"tree":"T","backend":"sim","tick_mode":"once"}\n'


def _tick_lines(k: int) -> str:
    tick = f'{{"event":"tick","tick":{k},"time":{k / 10}}}\n'
    return tick + f'{{"event":"root","tick":{k},"time":{k / 10},"status":"RUNNING"}}\n'


def test_fanout_tees_folds_and_publishes_complete_lines() -> None:
    state = LiveState(["a"], ["w"], "T", "sim")
    tee = io.StringIO()
    fan = TraceFanout(state, tee)
    fan.write(_start_line())
    fan.write('{"event":"tick","tick":1,"ti')
    fan.flush()
    assert tee.getvalue() == _start_line() and state.seq == 1
    fan.write('me":0.0}\n')
    fan.flush()
    assert state.tick == 1 and state.seq == 2 and tee.getvalue().endswith('"time":0.0}\n')


def test_a_slow_client_never_blocks_the_tree_and_is_cut_off() -> None:
    """A subscriber whose loop does not run at all: publishing stays instant, its queue overflows."""
    state = LiveState(["a"], ["w"], "T", "sim")
    fan = TraceFanout(state, None, queue_batches=8)
    stalled = asyncio.new_event_loop()
    try:
        slow = fan.subscribe(stalled)
        for k in range(1, 501):
            fan.write(_tick_lines(k))
            fan.flush()
        assert state.tick == 500  # the tree's side went on: nothing waited for the reader
        stalled.run_until_complete(asyncio.sleep(0))  # its callbacks run now, long after the fact
        assert slow.queue.qsize() == 1
        assert stalled.run_until_complete(slow.get()) == OVERFLOW
        fan.close()
        late = fan.subscribe(stalled)
        assert stalled.run_until_complete(late.get()) == CLOSED
    finally:
        stalled.close()


def test_a_reading_client_gets_every_batch_in_order() -> None:
    state = LiveState(["a"], ["w"], "T", "sim")
    fan = TraceFanout(state, None, queue_batches=8)
    loop = asyncio.new_event_loop()
    try:
        sub = fan.subscribe(loop)
        seen: list[str] = []
        for k in range(1, 21):
            fan.write(_tick_lines(k))
            fan.flush()
            loop.run_until_complete(asyncio.sleep(0))
            seen.append(loop.run_until_complete(sub.get()))
        assert [f'"seq":{k}' in s for k, s in enumerate(seen, 1)] == [True] * 20
        assert f'"tick":{20}' in seen[-1]
        fan.unsubscribe(sub)
        assert fan.subscribers == 0
    finally:
        loop.close()


def test_ticker_keeps_the_pace_and_stops_at_once() -> None:
    calls: list[float] = []
    ticker = Ticker(lambda: calls.append(time.monotonic()) or True, period=0.5, speed=1.0)
    ticker.start()
    while len(calls) < 2:
        time.sleep(0.01)
    t0 = time.monotonic()
    ticker.stop()
    assert not ticker.running and time.monotonic() - t0 < 0.5  # woken, not slept out
    assert calls[1] - calls[0] >= 0.45


def test_ticker_ends_when_the_run_is_over_and_reports_errors() -> None:
    n = [0]

    def step() -> bool:
        n[0] += 1
        return n[0] < 3

    t = Ticker(step, period=0.001, speed=1.0)
    t.start()
    deadline = time.monotonic() + 10
    while t.running and time.monotonic() < deadline:
        time.sleep(0.01)
    assert n[0] == 3 and t.finished

    def boom() -> bool:
        raise RuntimeError("sim bug")

    bad = Ticker(boom, period=0.001, speed=1.0)
    bad.start()
    deadline = time.monotonic() + 10
    while bad.running and time.monotonic() < deadline:
        time.sleep(0.01)
    assert isinstance(bad.error, RuntimeError) and not bad.finished
    with pytest.raises(ValueError):
        Ticker(step, period=0.1, speed=0.0)


def test_stop_waits_for_the_tick_in_progress() -> None:
    inside = threading.Event()
    release = threading.Event()
    done: list[bool] = []

    def step() -> bool:
        inside.set()
        release.wait(10)
        done.append(True)
        return True

    t = Ticker(step, period=0.01, speed=1.0)
    t.start()
    inside.wait(10)
    stopper = threading.Thread(target=t.stop)
    stopper.start()
    time.sleep(0.05)
    assert stopper.is_alive()  # stop() waits: the tree is never halted in the middle of a tick
    release.set()
    stopper.join(10)
    assert done == [True] and not t.running


SVG = b"""<?xml version="1.0"?>
<svg xmlns="http://www.w3.org/2000/svg" width="200pt" height="100pt" viewBox="0 0 200 100">
<g id="graph0" class="graph"><title>T</title>
<!-- n1 -->
<g id="node1" class="node"><title>n1</title><polygon points="0,0 1,1" fill="none"/></g>
<g id="node2" class="node"><title>n2</title><ellipse cx="1" cy="1" rx="1" ry="1"/></g>
<g id="edge1" class="edge"><title>n1&#45;&gt;n2</title></g>
<g id="node3" class="node"><title>other</title></g>
</g></svg>"""


def test_tag_svg_names_nodes_by_runtime_path() -> None:
    out = tag_svg(SVG, {1: "root", 2: "root/child::2"}, {1: "control", 2: "condition"})
    assert 'data-path="root"' in out and 'data-path="root/child::2"' in out
    assert 'data-kind="condition"' in out
    assert 'width="200pt"' not in out and 'viewBox="0 0 200 100"' in out
    assert out.count("data-path=") == 2 and "<!--" not in out and "<?xml" not in out


# -- issue 13 -------------------------------------------------------------------------------------
def test_ticker_calls_on_end_when_the_run_ends_by_itself_not_after_stop() -> None:
    """Issue 13.2: the session ends its run (writes `end`) when the ticker sees the run over."""
    ended: list[str] = []
    n = [0]

    def step() -> bool:
        n[0] += 1
        return n[0] < 3

    t = Ticker(step, period=0.001, speed=1.0, on_end=lambda: ended.append(threading.current_thread().name))
    t.start()
    deadline = time.monotonic() + 10
    while t.running and time.monotonic() < deadline:
        time.sleep(0.01)
    assert ended == ["costbt-ticker"]
    stopped: list[bool] = []
    s = Ticker(lambda: True, period=0.001, speed=1.0, on_end=lambda: stopped.append(True))
    s.start()
    s.stop()
    assert stopped == []


def _costs(tick: int) -> dict[str, object]:
    return {"event": "costs", "tick": tick, "time": tick / 10, "weights": {"eta": 0.5}, "costs": {"a": 1.0, "b": 2.0}}


def test_the_first_snapshot_does_not_grow_with_the_run() -> None:
    """Issue 13.4: the history a late page gets spans the whole run in a bounded number of points."""
    sizes = []
    for ticks in (1_000, 10_000):
        state = LiveState(["a", "b"], ["w"], "T", "sim")
        for k in range(1, ticks + 1):
            state.apply([{"event": "tick", "tick": k, "time": k / 10}, _costs(k)], k)
        snap = state.snapshot()
        history = snap["cost_history"]
        assert len(history) <= COST_HISTORY and len(snap["trace_tail"]) <= TRACE_TAIL
        assert history[0]["tick"] == 1 and history[-1]["tick"] > ticks - ticks // COST_HISTORY * 4
        sizes.append(len(json.dumps(snap)))
    assert sizes[1] < sizes[0] * 1.2  # ten times the run, about the same size


def test_refusal_log_writes_one_line_per_client_and_code_per_window() -> None:
    """Issue 13.5: repeats are counted, then summarised at the next window, on eviction or at flush."""
    now = [0.0]
    out = io.StringIO()
    logger = logging.getLogger("costbt.gui.test-refusals")
    logger.propagate = False
    handler = logging.StreamHandler(out)
    logger.addHandler(handler)
    try:
        log = RefusalLog(logger, window=60.0, clock=lambda: now[0])
        for _ in range(500):
            log.refused("GET", "/", "10.0.0.9", 401, "token-missing", "needs the token")
        log.refused("GET", "/", "10.0.0.9", 403, "token-wrong", "wrong")
        log.refused("GET", "/", "10.0.0.8", 401, "token-missing", "needs the token")
        assert len(out.getvalue().splitlines()) == 3
        now[0] = 61.0
        log.refused("GET", "/", "10.0.0.9", 401, "token-missing", "needs the token")
        lines = out.getvalue().splitlines()
        assert lines[3] == "… 499 more 401 token-missing from 10.0.0.9 in the last 61 s" and len(lines) == 5
        log.refused("GET", "/", "10.0.0.9", 401, "token-missing", "needs the token")
        log.flush()
        assert out.getvalue().splitlines()[-1] == "… 1 more 401 token-missing from 10.0.0.9 in the last 0 s"
    finally:
        logger.removeHandler(handler)


def test_who_counts_as_in_the_cell() -> None:
    """Issue 13.3: the cell's human_present means one worker only when it can mean nobody else."""
    present = [{"event": "blackboard", "tick": 1, "time": 0.0, "values": {"human_present": True}}]
    one = LiveState(["a"], ["w"], "T", "sim")
    assert one.claim_refusal("a", "w") == "not-present"
    one.apply(present, 1)
    assert one.worker_present("w") and one.claim_refusal("a", "w") is None
    two = LiveState(["a"], ["w", "v"], "T", "sim")
    two.apply(present, 1)  # somebody is in: not necessarily w
    assert two.claim_refusal("a", "w") == "not-present"
    two.note_presence("w", True)
    assert two.claim_refusal("a", "w") is None and two.claim_refusal("a", "v") == "not-present"
    sensors = LiveState(["a"], ["w", "v"], "T", "ros2")
    sensors.presence_settable = False  # the sensors say "a human", and the page cannot say who
    sensors.apply(present, 1)
    assert sensors.claim_refusal("a", "v") is None
