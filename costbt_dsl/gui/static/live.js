// costbt serve: the connection both pages share. Updates are pushed by the server (Server-Sent
// Events); the pages never poll. A dropped stream reconnects by itself and starts again from the
// server's snapshot.
"use strict";

const Live = (() => {
  const params = new URLSearchParams(window.location.search);
  const token = params.get("token") || sessionStorage.getItem("costbt-token") || "";
  if (params.get("token")) sessionStorage.setItem("costbt-token", params.get("token"));

  /** URL of an API path, carrying the token for GET requests that cannot send headers. */
  function url(path) {
    return token ? `${path}?token=${encodeURIComponent(token)}` : path;
  }

  /** POST a JSON body with the token header; resolves to {ok, status, body}. */
  async function post(path, body) {
    const headers = { "Content-Type": "application/json" };
    if (token) headers["X-Costbt-Token"] = token;
    const resp = await fetch(path, { method: "POST", headers, body: JSON.stringify(body), credentials: "same-origin" });
    let data = {};
    try { data = await resp.json(); } catch (e) { data = {}; }
    return { ok: resp.ok, status: resp.status, body: data };
  }

  /**
   * Open the event stream. onState(snapshot) gets the full snapshot first (and after every
   * reconnect); onBatch(state, events) gets each later batch; onConn(kind) gets "live" or "lost".
   */
  function connect({ onState, onBatch, onConn }) {
    let seq = 0;
    let source = null;
    function open() {
      source = new EventSource(url("/api/events"));
      source.addEventListener("state", (e) => {
        const snap = JSON.parse(e.data);
        seq = snap.seq || 0;
        onConn("live");
        onState(snap);
      });
      source.addEventListener("trace", (e) => {
        const batch = JSON.parse(e.data);
        if (batch.seq <= seq) return;
        seq = batch.seq;
        onBatch(batch.state, batch.events);
      });
      source.addEventListener("overflow", () => { source.close(); open(); });
      source.addEventListener("bye", () => { source.close(); onConn("lost"); });
      source.onerror = () => onConn("lost");
    }
    open();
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

  return { token, url, post, connect, seconds, el };
})();
