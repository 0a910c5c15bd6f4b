"""Fixtures of the web page's tests: the paper's experiment on the REAL sim backend, served by the real app."""

from __future__ import annotations

import json
import subprocess
import threading
import time
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from costbt_dsl.backend import load as load_backend
from costbt_dsl.compile.graph import graph_from_loaded
from costbt_dsl.gui.app import ServeConfig, create_app
from costbt_dsl.gui.events import TraceFanout
from costbt_dsl.gui.live_state import LiveState
from costbt_dsl.gui.server import bind, make_server
from costbt_dsl.gui.session_protocol import LiveSession
from costbt_dsl.gui.sessions import SessionOptions, open_session
from costbt_dsl.gui.tree_svg import TreeDrawing, draw_tree
from costbt_dsl.loader import Loaded, load

with warnings.catch_warnings():  # Starlette 1.x suggests httpx2; the test client works with httpx
    warnings.simplefilter("ignore")
    from starlette.testclient import TestClient

__all__ = ["RealServer", "Served", "TestClient", "lan_address", "make_served", "short_scenario", "wait_for"]

REPO = Path(__file__).resolve().parents[2]
EXPERIMENT = REPO / "trees" / "paper" / "experiment.xml"
#: One worker, outside at first, acting only through the page.
SCENARIO = Path(__file__).resolve().parent / "serve.scenario.yaml"
#: The weights of the experiment's rules (trees/paper/experiment.xml).
PRESENT_WEIGHTS = {"eta": 0.51, "rho": 0.49, "xi": 0.6, "upsilon": 0.0}
ALONE_WEIGHTS = {"eta": 0.0, "rho": 1.0, "xi": 0.0, "upsilon": 0.0}
TOKEN = "test-token-0123456789"


@dataclass
class Served:
    """A served session: the app and what it is made of, with the trace file it writes."""

    app: Any
    session: LiveSession
    state: LiveState
    fanout: TraceFanout
    trace_path: Path
    drawing: TreeDrawing | None

    def events(self) -> list[dict[str, Any]]:
        """The trace written so far."""
        self.fanout.tee.flush()  # type: ignore[union-attr]
        text = self.trace_path.read_text("utf-8")
        return [json.loads(line) for line in text.splitlines() if line.strip()]

    def step_until(self, predicate: Any, limit: int = 5000) -> None:
        """Tick by hand until ``predicate(state)`` holds."""
        for _ in range(limit):
            if predicate(self.state):
                return
            assert self.session.step(), "the run ended before the condition held"
        raise AssertionError("condition not reached")


def load_experiment(options: SessionOptions) -> Loaded:
    """trees/paper/experiment.xml loaded for the sim backend."""
    backend = load_backend("sim")
    loaded = load(str(EXPERIMENT), known_leaves=options.leaf_names(backend), allow_unknown=True, warn_unknown=False)
    assert loaded.ok, loaded.diagnostics
    return loaded


def make_served(
    trace_path: Path,
    config: ServeConfig,
    *,
    speed: float = 1.0,
    start_session: bool = False,
    draw: bool = True,
    clock: Any = None,
    scenario: Path = SCENARIO,
) -> Served:
    """The experiment on the real sim, served by the real app (the session not started unless asked)."""
    options = SessionOptions(scenario=str(scenario), speed=speed)
    loaded = load_experiment(options)
    assert loaded.document is not None and loaded.main_tree is not None
    drawing = draw_tree(graph_from_loaded(loaded.document, loaded.catalogue, loaded.main_tree)) if draw else None
    state = LiveState([t.id for t in loaded.document.task_list()], (), loaded.main_tree, "sim")
    tee = open(trace_path, "w", encoding="utf-8")  # noqa: SIM115 - closed by the fixture
    fanout = TraceFanout(state, tee)
    session = open_session("sim", loaded, options, fanout)
    state.workers = session.info.workers
    state.presence_settable = session.info.presence_settable
    kwargs: dict[str, Any] = {"start_session": start_session}
    if clock is not None:
        kwargs["clock"] = clock
    app = create_app(session, fanout, drawing, config, **kwargs)
    return Served(app, session, state, fanout, trace_path, drawing)


@pytest.fixture
def served(tmp_path: Path) -> Iterator[Served]:
    """The experiment served with a token and a generous claim limit; ticked by hand."""
    s = make_served(tmp_path / "trace.jsonl", ServeConfig(token=TOKEN, claim_rate=100.0, claim_burst=100))
    yield s
    s.session.stop()
    s.fanout.tee.close()  # type: ignore[union-attr]


def short_scenario(tmp_path: Path, duration: float) -> Path:
    """tests/gui/serve.scenario.yaml with the run cut off after ``duration`` simulated seconds."""
    text = SCENARIO.read_text("utf-8").replace("duration: 3600", f"duration: {duration}")
    assert f"duration: {duration}" in text
    path = tmp_path / "short.scenario.yaml"
    path.write_text(text, "utf-8")
    return path


def wait_for(what: str, predicate: Any, timeout: float = 60.0) -> None:
    """Poll ``predicate()`` until it holds (fails after ``timeout`` s: a hang, not a timing assertion)."""
    deadline = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < deadline, f"{what}: not within {timeout} s"
        time.sleep(0.05)


def lan_address() -> str | None:
    """A non-loopback IPv4 address of this machine (``hostname -I``), or None."""
    try:
        out = subprocess.run(["hostname", "-I"], capture_output=True, text=True, timeout=10, check=False).stdout
    except OSError:
        return None
    for addr in out.split():
        if "." in addr and not addr.startswith("127."):
            return addr
    return None


class RealServer:
    """uvicorn serving a Served app on a thread, on ``host`` and a free port."""

    def __init__(self, served: Served, host: str) -> None:
        self.served = served
        self.sock = bind(host, 0)
        self.port = int(self.sock.getsockname()[1])
        self.url = f"http://{host}:{self.port}"
        self.server = make_server(served.app, served.fanout)
        self.thread = threading.Thread(target=self.server.run, kwargs={"sockets": [self.sock]}, daemon=True)

    def __enter__(self) -> RealServer:
        self.thread.start()
        deadline = time.monotonic() + 20
        while not self.server.started:
            assert time.monotonic() < deadline, "uvicorn did not start"
            time.sleep(0.02)
        return self

    def __exit__(self, *exc: object) -> None:
        self.server.request_stop()
        self.thread.join(20)
        self.sock.close()
        assert not self.thread.is_alive()
