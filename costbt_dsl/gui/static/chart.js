// costbt serve: a small line chart of each task's cost over time, drawn on a canvas (no library).
// Vertical marks: the robot starting a task (dashed) and a worker claiming one (dotted), as in the
// paper's cost plots.
"use strict";

const COLOURS = ["#1f6feb", "#d1242f", "#1a7f37", "#8250df", "#bf8700", "#0a7ea4", "#cf4f99", "#57606a"];

class CostChart {
  /** @param {HTMLCanvasElement} canvas  @param {HTMLElement} legend */
  constructor(canvas, legend) {
    this.canvas = canvas;
    this.legend = legend;
    this.series = new Map(); // task -> [[time, cost], ...]
    this.marks = []; // {time, task, agent}
    this.tasks = [];
    this.pending = false;
    new ResizeObserver(() => this.redraw()).observe(canvas);
  }

  colour(task) {
    const i = this.tasks.indexOf(task);
    return COLOURS[(i < 0 ? 0 : i) % COLOURS.length];
  }

  setTasks(tasks) {
    this.tasks = tasks.slice();
    this.legend.replaceChildren(...tasks.map((t) => {
      const s = document.createElement("span");
      s.textContent = t;
      s.style.setProperty("--c", this.colour(t));
      return s;
    }));
  }

  reset() { this.series.clear(); this.marks = []; this.redraw(); }

  /** Add the costs of one evaluation at `time`. */
  add(time, costs) {
    for (const [task, c] of Object.entries(costs || {})) {
      if (typeof c !== "number" || !isFinite(c)) continue;
      if (!this.series.has(task)) this.series.set(task, []);
      this.series.get(task).push([time, c]);
    }
    this.redraw();
  }

  mark(time, task, agent) { this.marks.push({ time, task, agent }); this.redraw(); }

  /** Schedule one repaint on the next animation frame (many updates, one paint). */
  redraw() {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => { this.pending = false; this.paint(); });
  }

  paint() {
    const cv = this.canvas;
    const dpr = window.devicePixelRatio || 1;
    const w = cv.clientWidth, h = cv.clientHeight;
    if (!w || !h) return;
    cv.width = Math.round(w * dpr); cv.height = Math.round(h * dpr);
    const g = cv.getContext("2d");
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.clearRect(0, 0, w, h);
    const pad = { l: 40, r: 22, t: 8, b: 26 };
    let t0 = Infinity, t1 = -Infinity, cMax = 0;
    for (const pts of this.series.values()) for (const [t, c] of pts) {
      t0 = Math.min(t0, t); t1 = Math.max(t1, t); cMax = Math.max(cMax, c);
    }
    g.font = "11px system-ui, sans-serif";
    g.fillStyle = "#5d6675";
    if (!isFinite(t0)) { g.fillText("no costs yet", pad.l, h / 2); return; }
    if (t1 - t0 < 1e-9) t1 = t0 + 1;
    const step = niceStep((cMax || 1) / 4);
    const lines = Math.max(1, Math.ceil((cMax || 1) / step - 1e-9));
    cMax = lines * step;
    const x = (t) => pad.l + (t - t0) / (t1 - t0) * (w - pad.l - pad.r);
    const y = (c) => h - pad.b - c / cMax * (h - pad.t - pad.b);
    g.strokeStyle = "#e3e6ea"; g.lineWidth = 1; g.textAlign = "right"; g.textBaseline = "middle";
    const digits = step >= 1 ? 0 : step >= 0.1 ? 1 : 2;
    for (let i = 0; i <= lines; i++) {
      const c = step * i;
      g.beginPath(); g.moveTo(pad.l, y(c)); g.lineTo(w - pad.r, y(c)); g.stroke();
      g.fillText(c.toFixed(digits), pad.l - 4, y(c));
    }
    g.textAlign = "center"; g.textBaseline = "top";
    const tStep = niceStep((t1 - t0) / 5);
    const tDigits = tStep >= 1 ? 0 : 1;
    for (let t = Math.ceil(t0 / tStep - 1e-9) * tStep; t <= t1 + 1e-9; t += tStep) {
      g.fillText(`${t.toFixed(tDigits)} s`, x(t), h - pad.b + 6);
    }
    for (const m of this.marks) {
      if (m.time < t0 || m.time > t1) continue;
      g.save();
      g.strokeStyle = this.colour(m.task); g.lineWidth = 1.5;
      g.setLineDash(m.agent === "robot" ? [6, 4] : [2, 3]);
      g.beginPath(); g.moveTo(x(m.time), pad.t); g.lineTo(x(m.time), h - pad.b); g.stroke();
      g.restore();
    }
    for (const [task, pts] of this.series) {
      g.strokeStyle = this.colour(task); g.lineWidth = 2;
      g.beginPath();
      pts.forEach(([t, c], i) => (i ? g.lineTo(x(t), y(c)) : g.moveTo(x(t), y(c))));
      g.stroke();
    }
  }
}

/** The smallest of 1, 2, 2.5, 5 × 10^k that is at least `v`: a grid step people read at a glance. */
function niceStep(v) {
  const p = Math.pow(10, Math.floor(Math.log10(v)));
  for (const m of [1, 2, 2.5, 5, 10]) if (m * p >= v - 1e-12) return m * p;
  return 10 * p;
}
