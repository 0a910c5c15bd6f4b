// costbt serve: the worker's page. One button per task, the presence switch, the robot's task and plan.
//
// What a tap does is always said on the button before it is done:
// - a free task: one tap claims it ("I'll do the rotor");
// - the task the robot is working on: the first tap only arms the button ("tap again to take it
//   from the robot"), the second takes it (the robot stops and re-plans);
// - a task of yours: the first tap arms ("tap again to give it back"), the second gives it back;
//   right after a claim, "Undo" in the note gives it back at once (a mis-tap).
// Nothing can be tapped while the connection is lost, after the run ended, or while the worker is
// outside the cell (a claim from outside would leave the task to nobody: the server refuses it).
"use strict";

(() => {
  const $ = (id) => document.getElementById(id);
  const params = new URLSearchParams(window.location.search);
  const buttons = new Map();
  const sent = new Set(); // claims accepted by the server that the trace has not shown yet
  const ARM_MS = 4000; // an armed button falls back after this long
  const UNDO_MS = 10000; // how long "Undo" stays after a claim
  let worker = params.get("worker") || "";
  let last = null;
  let presenceBusy = false;
  let armed = null; // {task, kind: "take" | "release", timer}
  let undoTimer = null;

  $("operator-link").href = Live.url("/operator");

  function note(text, bad, undoTask) {
    $("note-text").textContent = text;
    $("note").className = bad ? "note bad" : "note";
    const undo = $("undo");
    clearTimeout(undoTimer);
    if (undoTask) {
      undo.hidden = false;
      undo.dataset.task = undoTask;
      undo.textContent = `Undo: give the ${undoTask} back`;
      undoTimer = setTimeout(() => { undo.hidden = true; }, UNDO_MS);
    } else {
      undo.hidden = true;
    }
  }

  function taskButton(id) {
    let b = buttons.get(id);
    if (b) return b;
    b = Live.el("button", { class: "task", type: "button", "data-task": id },
      Live.el("span", { class: "label", text: `I'll do the ${id}` }),
      Live.el("span", { class: "state" }));
    b.addEventListener("click", () => tap(id));
    $("tasks").append(b);
    buttons.set(id, b);
    return b;
  }

  function row(id) {
    return last ? last.tasks.find((t) => t.id === id) : null;
  }

  function disarm() {
    if (armed) clearTimeout(armed.timer);
    armed = null;
  }

  function arm(task, kind) {
    disarm();
    armed = { task, kind, timer: setTimeout(() => { armed = null; if (last) render(last); }, ARM_MS) };
    if (last) render(last);
  }

  function tap(id) {
    const t = row(id);
    if (!t || !last) return;
    const mine = t.holder === worker || sent.has(id);
    if (mine) {
      if (armed && armed.task === id && armed.kind === "release") { disarm(); release(id); } else arm(id, "release");
      return;
    }
    if (t.holder === "robot") {
      if (armed && armed.task === id && armed.kind === "take") { disarm(); claim(id, true); } else arm(id, "take");
      return;
    }
    disarm();
    claim(id, false);
  }

  async function claim(id, fromRobot) {
    const b = buttons.get(id);
    b.disabled = true;
    b.querySelector(".state").textContent = "sending…";
    const r = await Live.post("/api/claim", { worker, task: id });
    if (r.ok) {
      sent.add(id);
      const undo = last && last.releasable !== false ? id : null;
      note(fromRobot
        ? `You took the ${id} from the robot: it stops, leaves it where it is and re-plans.`
        : `You took the ${id}. The robot re-plans.`, false, undo);
    } else note(r.body.message || `refused (${r.status})`, true);
    if (last) render(last);
  }

  async function release(id) {
    const b = buttons.get(id);
    if (b) { b.disabled = true; b.querySelector(".state").textContent = "giving it back…"; }
    const r = await Live.post("/api/release", { worker, task: id });
    if (r.ok) {
      sent.delete(id);
      note(`You gave the ${id} back. The robot may take it again.`, false);
    } else note(r.body.message || `refused (${r.status})`, true);
    if (last) render(last);
  }

  $("undo").addEventListener("click", () => {
    const id = $("undo").dataset.task;
    $("undo").hidden = true;
    if (id) release(id);
  });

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
    const live = Live.isConnected();
    $("title").textContent = `${s.tree} · ${worker || "no worker"}`;
    const robot = s.robot || {};
    let now = "Waiting for a task";
    if (s.over) now = s.root === "FAILURE" ? "Stopped: the tree failed" : s.root === "SUCCESS" ? "Finished" : "The run has ended";
    else if (robot.carrying) now = `Carrying the ${robot.carrying} to the box`;
    else if (robot.task) now = `Working on the ${robot.task}`;
    $("robot-now").textContent = now;
    $("robot-sub").textContent = `tick ${s.tick} · ${Live.seconds(s.time)}`;
    $("over-banner").hidden = !s.over;
    $("over-banner").textContent = Live.endText(s);
    // the plan orders every pending task, the one in hand included: show what comes after it
    const current = robot.carrying || robot.task;
    const next = (s.plan || []).filter((t) => t !== current);
    $("plan").replaceChildren(...(next.length
      ? next.map((t) => Live.el("li", { text: t }))
      : [Live.el("li", { class: "empty", text: current ? "nothing after this" : "no task left for the robot" })]));
    const allDone = s.tasks.length > 0 && s.tasks.every((t) => t.done);
    $("done-banner").classList.toggle("on", allDone);

    const present = s.human_present === true;
    const inside = s.present && worker in s.present ? s.present[worker] === true : present;
    if (presenceBusy && $("presence").checked === inside) presenceBusy = false;
    const settable = s.presence_settable !== false;
    const releasable = s.releasable !== false;
    if (!presenceBusy) {
      $("presence").checked = inside;
      $("presence-note").textContent = !settable
        ? "Presence comes from the robot's sensors."
        : inside ? "The robot knows you are in the cell." : "The robot works alone.";
    }
    $("presence").disabled = !worker || !!s.over || !settable || !live;
    let hint = "";
    if (!live) hint = "Not connected: the buttons are off until the page reconnects.";
    else if (s.over) hint = "The run has ended: there is nothing left to take.";
    else if (!inside) {
      hint = settable
        ? "Switch on \"I'm in the cell\" to take a task: a task taken from outside would be done by nobody."
        : "The robot's sensors do not see you in the cell: step in to take a task.";
    }
    $("tasks-hint").textContent = hint;

    for (const r of s.tasks) {
      const t = { ...r };
      if (t.holder || t.done) sent.delete(t.id);
      else if (sent.has(t.id)) { t.holder = worker; t.pending = true; }
      const b = taskButton(t.id);
      let state = "";
      let disabled = false;
      const isArmed = armed && armed.task === t.id;
      b.classList.remove("mine", "armed", "robot");
      if (t.done) { state = t.holder === worker ? "done by you ✓" : "done ✓"; disabled = true; }
      else if (t.robot_holds) { state = "the robot is carrying it"; disabled = true; }
      else if (t.holder === worker) {
        b.classList.add("mine");
        if (t.releasing) { state = "giving it back…"; disabled = true; }
        else if (t.pending) { state = "sending…"; disabled = true; }
        else if (!releasable) { state = "you're on it"; disabled = true; }
        else if (isArmed && armed.kind === "release") { state = "tap again to give it back"; b.classList.add("armed"); }
        else state = "you're on it · tap to give it back";
      } else if (t.holder && t.holder !== "robot") { state = `taken by ${t.holder}`; disabled = true; }
      else if (t.holder === "robot") {
        b.classList.add("robot");
        if (isArmed && armed.kind === "take") { state = "tap again to take it from the robot"; b.classList.add("armed"); }
        else state = "the robot is on it · tap twice to take it over";
        if (!inside) disabled = true;
      } else if (!inside) { state = "step into the cell first"; disabled = true; }
      if (s.over || !worker || !live) disabled = true;
      if (disabled && isArmed) disarm();
      b.disabled = disabled;
      b.querySelector(".state").textContent = state;
    }
    if (!live || s.over) $("undo").hidden = true;
  }

  Live.connect({
    onState: render,
    onBatch: (state) => render(state),
    onConn: () => { if (last) render(last); },
  });
})();
