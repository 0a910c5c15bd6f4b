// costbt serve: the connection both pages share. Updates are pushed by the server (Server-Sent
// Events); the pages never poll. A dropped stream reconnects by itself and starts again from the
// server's snapshot; while it is down the page says so (the #conn-banner) and its controls are off.
"use strict";

const Live = (() => {
  // A page opened with the token (now in an HttpOnly cookie, out of the address bar) carries it
  // here for the POST header; on loopback there is none and none is needed.
  const meta = document.querySelector('meta[name="costbt-token"]');
  const token = meta ? meta.getAttribute("content") || "" : "";
  /** Seconds before a stream the server ended (or refused) is opened again. */
  const REOPEN_MS = 2000;
  let connected = false;

  /** URL of a path of this server (the cookie carries the token). */
  function url(path) {
    return path;
  }

  /** POST a JSON body with the token header; resolves to {ok, status, body}, never rejects. */
  async function post(path, body) {
    const headers = { "Content-Type": "application/json" };
    if (token) headers["X-Costbt-Token"] = token;
    let resp;
    try {
      resp = await fetch(path, { method: "POST", headers, body: JSON.stringify(body), credentials: "same-origin" });
    } catch (e) {
      return { ok: false, status: 0, body: { message: "the server cannot be reached: nothing was sent to the robot" } };
    }
    let data = {};
    try { data = await resp.json(); } catch (e) { data = {}; }
    return { ok: resp.ok, status: resp.status, body: data };
  }

  function showConn(kind) {
    connected = kind === "live";
    const dot = document.getElementById("conn");
    if (dot) {
      dot.className = `conn ${kind}`;
      dot.title = connected ? "connected" : kind === "lost" ? "connection lost" : "connecting…";
    }
    const banner = document.getElementById("conn-banner");
    if (banner) banner.hidden = kind !== "lost";
  }

  /**
   * Open the event stream. onState(snapshot) gets the full snapshot first (and after every
   * reconnect); onBatch(state, events) gets each later batch; onConn(kind) gets "live" or "lost".
   */
  function connect({ onState, onBatch, onConn }) {
    let seq = 0;
    let source = null;
    let timer = null;
    function lost() {
      showConn("lost");
      if (onConn) onConn("lost");
    }
    function reopen() {
      if (source) source.close();
      if (timer === null) timer = setTimeout(() => { timer = null; open(); }, REOPEN_MS);
    }
    function open() {
      source = new EventSource(url("/api/events"));
      source.addEventListener("state", (e) => {
        const snap = JSON.parse(e.data);
        seq = snap.seq || 0;
        showConn("live");
        if (onConn) onConn("live");
        onState(snap);
      });
      source.addEventListener("trace", (e) => {
        const batch = JSON.parse(e.data);
        if (batch.seq <= seq) return;
        seq = batch.seq;
        onBatch(batch.state, batch.events);
      });
      source.addEventListener("overflow", () => { source.close(); open(); });
      source.addEventListener("bye", () => { lost(); reopen(); });
      source.onerror = () => {
        lost();
        // the browser retries by itself unless the server answered with an error: then we do
        if (source.readyState === EventSource.CLOSED) reopen();
      };
    }
    showConn("connecting");
    open();
  }

  /** Whether the event stream is up. */
  function isConnected() {
    return connected;
  }

  /** Why the run ended, in words, from a state's `finished` and `error`. */
  function endText(s) {
    if (!s.over) return "";
    const status = (s.finished && s.finished.status) || s.root;
    if (s.error) return `The run has ended: a node failed (${s.error}). Nothing more will happen.`;
    if (status === "SUCCESS") return "The run is over: the tree succeeded. Nothing more will happen.";
    if (status === "FAILURE") return "The run is over: the tree failed. Nothing more will happen.";
    return "The run has ended before the tree finished (its time ran out, or the server was stopped). "
      + "Nothing more will happen.";
  }

  /** Text for a number of seconds. */
  function seconds(t) {
    return `${(Number(t) || 0).toFixed(1)} s`;
  }

  /** A DOM element with attributes and children. */
  function el(tag, attrs, ...children) {
    const node = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (k === "class") node.className = v;
      else if (k === "text") node.textContent = v;
      else node.setAttribute(k, v);
    }
    for (const c of children) node.append(c);
    return node;
  }

  return { token, url, post, connect, isConnected, endText, seconds, el };
})();
