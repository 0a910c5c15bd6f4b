// costbt serve: the operator's page. Live costs chart, the tree with live statuses, the trace.
"use strict";

(() => {
  const $ = (id) => document.getElementById(id);
  const chart = new CostChart($("chart"), $("legend"));
  const QUIET = new Set(["leaf", "status", "blackboard", "tick", "root", "agent", "costs"]);
  const MAX_LINES = 600;
  const nodes = new Map(); // path -> <g>
  const statuses = new Map(); // path -> last status (kept while the diagram loads)

  $("worker-link").href = Live.url("/");

  function weightsText(w) {
    if (!w || !Object.keys(w).length) return "–";
    const names = { eta: "η", rho: "ρ", xi: "ξ", upsilon: "υ" };
    return Object.entries(w).filter(([k]) => k in names).map(([k, v]) => `${names[k]}=${Number(v).toFixed(2)}`).join(" ");
  }

  function facts(s) {
    $("f-tick").textContent = s.tick;
    $("f-time").textContent = Live.seconds(s.time);
    $("f-root").textContent = s.finished ? `${s.finished.status} (ended)` : (s.root || "–");
    $("f-present").textContent = s.human_present === true ? "present" : s.human_present === false ? "absent" : "–";
    $("f-weights").textContent = weightsText(s.weights);
    const r = s.robot || {};
    $("f-robot").textContent = r.carrying ? `carrying ${r.carrying}` : (r.task || "idle");
    $("f-plan").textContent = s.plan && s.plan.length ? s.plan.join(" → ") : "–";
    $("title").textContent = `${s.tree} · operator · ${s.backend}`;
    $("over-banner").hidden = !s.over;
    $("over-banner").textContent = Live.endText(s);
    $("task-rows").replaceChildren(...s.tasks.map((t) => {
      const st = t.done ? "done" : t.robot_holds ? "robot carrying" : t.pending ? "claim pending"
        : t.releasing ? "release pending" : "";
      return Live.el("tr", { "data-task": t.id },
        Live.el("td", { text: t.id }),
        Live.el("td", { text: typeof t.cost === "number" ? t.cost.toFixed(3) : "–" }),
        Live.el("td", { text: t.holder || "–" }),
        Live.el("td", { text: st }));
    }));
  }

  function paint(path, status) {
    statuses.set(path, status);
    const g = nodes.get(path);
    if (g) g.setAttribute("data-status", status);
  }

  function traceLine(ev) {
    const { event, tick, time, ...rest } = ev;
    const head = tick !== undefined ? `#${tick} ${Number(time).toFixed(1)}s ` : "";
    const line = Live.el("div", { class: `ev-${event}`, "data-event": event, text: `${head}${event} ${JSON.stringify(rest)}` });
    if (QUIET.has(event) && !$("show-all").checked) line.hidden = true;
    return line;
  }

  function appendTrace(events) {
    const box = $("trace");
    box.append(...events.map(traceLine));
    while (box.childElementCount > MAX_LINES) box.firstElementChild.remove();
    if ($("follow").checked) box.scrollTop = box.scrollHeight;
  }

  $("show-all").addEventListener("change", () => {
    for (const line of $("trace").children) line.hidden = QUIET.has(line.dataset.event) && !$("show-all").checked;
  });

  function onEvents(events, costs) {
    for (const ev of events) {
      if (ev.event === "status") paint(ev.path, ev.to);
      else if (ev.event === "costs") { if (costs) chart.add(ev.time, ev.costs); }
      else if (ev.event === "task" && (ev.phase === "claim" || ev.phase === "start")) {
        if (ev.agent !== "robot" || ev.phase === "start") chart.mark(ev.time, ev.task, ev.agent);
      }
    }
    appendTrace(events);
  }

  async function loadTree() {
    const resp = await fetch(Live.url("/api/tree.svg"));
    if (!resp.ok) {
      let msg = `no diagram (${resp.status})`;
      try { msg = (await resp.json()).message; } catch (e) { /* keep the status */ }
      $("tree").textContent = msg;
      return;
    }
    $("tree").innerHTML = await resp.text();
    for (const g of $("tree").querySelectorAll("g.node[data-path]")) nodes.set(g.dataset.path, g);
    for (const [path, status] of statuses) paint(path, status);
  }

  Live.connect({
    onState: (s) => {
      chart.setTasks(s.tasks.map((t) => t.id));
      chart.reset();
      for (const p of s.cost_history || []) chart.add(p.time, p.costs);
      $("trace").replaceChildren();
      onEvents(s.trace_tail || [], false);
      statuses.clear(); // the snapshot's statuses are newer than its trace tail
      for (const [path, status] of Object.entries(s.statuses || {})) paint(path, status);
      facts(s);
    },
    onBatch: (s, events) => { facts(s); onEvents(events, true); },
    onConn: () => {},
  });
  loadTree();
})();
