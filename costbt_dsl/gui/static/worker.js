// costbt serve: the worker's page. One button per task, the presence switch, the robot's task and plan.
"use strict";

(() => {
  const $ = (id) => document.getElementById(id);
  const params = new URLSearchParams(window.location.search);
  const buttons = new Map();
  const sent = new Set(); // claims accepted by the server that the trace has not shown yet
  let worker = params.get("worker") || "";
  let last = null;
  let presenceBusy = false;

  $("operator-link").href = Live.url("/operator");

  function note(text, bad) {
    $("note").textContent = text;
    $("note").className = bad ? "note bad" : "note";
  }

  function taskButton(id) {
    let b = buttons.get(id);
    if (b) return b;
    b = Live.el("button", { class: "task", type: "button", "data-task": id },
      Live.el("span", { class: "label", text: `I'll do the ${id}` }),
      Live.el("span", { class: "state" }));
    b.addEventListener("click", () => claim(id));
    $("tasks").append(b);
    buttons.set(id, b);
    return b;
  }

  async function claim(id) {
    const b = buttons.get(id);
    b.disabled = true;
    b.querySelector(".state").textContent = "sending…";
    const r = await Live.post("/api/claim", { worker, task: id });
    if (r.ok) {
      sent.add(id);
      note(`You took the ${id}. The robot re-plans.`, false);
    }
    else note(r.body.message || `refused (${r.status})`, true);
    if (last) render(last);
  }

  $("presence").addEventListener("change", async (e) => {
    presenceBusy = true;
    const present = e.target.checked;
    $("presence-note").textContent = present ? "telling the robot you are here…" : "telling the robot you left…";
    const r = await Live.post("/api/presence", { worker, present });
    if (!r.ok) {
      presenceBusy = false;
      note(r.body.message || `refused (${r.status})`, true);
      if (last) render(last);
    }
  });

  function render(s) {
    last = s;
    if (!worker && s.workers && s.workers.length) worker = s.workers[0];
    $("title").textContent = `${s.tree} · ${worker || "no worker"}`;
    const robot = s.robot || {};
    let now = "Waiting for a task";
    if (s.over) now = s.root === "FAILURE" ? "Stopped: the tree failed" : "Finished";
    else if (robot.carrying) now = `Carrying the ${robot.carrying} to the box`;
    else if (robot.task) now = `Working on the ${robot.task}`;
    $("robot-now").textContent = now;
    $("robot-sub").textContent = `tick ${s.tick} · ${Live.seconds(s.time)}`;
    // the plan orders every pending task, the one in hand included: show what comes after it
    const current = robot.carrying || robot.task;
    const next = (s.plan || []).filter((t) => t !== current);
    $("plan").replaceChildren(...(next.length
      ? next.map((t) => Live.el("li", { text: t }))
      : [Live.el("li", { class: "empty", text: current ? "nothing after this" : "no task left for the robot" })]));
    const allDone = s.tasks.length > 0 && s.tasks.every((t) => t.done);
    $("done-banner").classList.toggle("on", allDone);

    const present = s.human_present === true;
    if (presenceBusy && $("presence").checked === present) presenceBusy = false;
    const settable = s.presence_settable !== false;
    if (!presenceBusy) {
      $("presence").checked = present;
      $("presence-note").textContent = !settable
        ? "Presence comes from the robot's sensors."
        : present ? "The robot knows you are in the cell." : "The robot works alone.";
    }
    $("presence").disabled = !worker || !!s.over || !settable;

    for (const row of s.tasks) {
      const t = { ...row };
      if (t.holder || t.done) sent.delete(t.id);
      else if (sent.has(t.id)) { t.holder = worker; t.pending = true; }
      const b = taskButton(t.id);
      let state = "";
      let disabled = false;
      b.classList.remove("mine");
      if (t.done) { state = t.holder === worker ? "done by you ✓" : "done ✓"; disabled = true; }
      else if (t.robot_holds) { state = "the robot is carrying it"; disabled = true; }
      else if (t.holder && t.holder !== "robot") {
        state = t.holder === worker ? (t.pending ? "sending…" : "you're on it") : `taken by ${t.holder}`;
        disabled = true;
        if (t.holder === worker) b.classList.add("mine");
      } else if (t.holder === "robot") { state = "the robot is on it"; }
      if (s.over || !worker) disabled = true;
      b.disabled = disabled;
      b.querySelector(".state").textContent = state;
    }
  }

  Live.connect({
    onState: render,
    onBatch: (state) => render(state),
    onConn: (kind) => { $("conn").className = `conn ${kind}`; },
  });
})();
