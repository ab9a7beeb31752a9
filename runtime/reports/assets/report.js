/* sotlang report.html: the run's figures drawn from the JSON in #report-data and the video's
 * frames in #report-media. Written for this page (no library, no network): canvas plots that
 * share one time axis and one cursor. Hover a plot to move the cursor (the readout shows the
 * stack, the phase and every value at that time, and the video its frame); drag to zoom in on
 * a time range, wheel to zoom about the pointer, double-click to see the whole run; click an
 * event (timeline or table) or a key frame to put the cursor at its time. Strings from the run
 * reach the page through textContent only. */
(function () {
  "use strict";

  const data = JSON.parse(document.getElementById("report-data").textContent);
  const media = JSON.parse(document.getElementById("report-media").textContent);
  const COLOURS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b",
    "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"];
  const EVENT_COLOURS = { push: "#2ca02c", pop: "#d62728", "pop best of": "#d62728",
    close: "#9467bd", open: "#9467bd", phase: "#1f77b4", success: "#2ca02c",
    failure: "#d62728", error: "#7f7f7f", interrupted: "#ff7f0e" };
  const FONT = "12px system-ui, sans-serif";
  const M = { left: 64, right: 14, top: 8, bottom: 24 };
  const time = data.time;
  const T0 = data.t0;
  const T1 = data.t1 > data.t0 ? data.t1 : data.t0 + 1;
  const minSpan = Math.max(1e-3, 4 * (time.length > 1 ? time[1] - time[0] : 0.005));
  const state = { x0: T0, x1: T1, cursor: T0, playing: false, current: -1 };
  const panels = [];

  // --- helpers ------------------------------------------------------------------------------

  function el(tag, cls, text) {
    const e = document.createElement(tag);
    if (cls) e.className = cls;
    if (text !== undefined) e.textContent = text;
    return e;
  }

  // A plot's box of the given height (px) with its two canvases: the base (the curves,
  // redrawn when the view changes) and the overlay (the cursor and a drag, on every move).
  function plotCanvases(height) {
    const box = el("div", "plot");
    box.style.height = height + "px";
    const base = el("canvas", "base");
    const overlay = el("canvas", "overlay");
    box.appendChild(base);
    box.appendChild(overlay);
    return { box, base, overlay };
  }

  function fmt(v, digits) {
    if (v === null || v === undefined || !isFinite(v)) return "—";
    const a = Math.abs(v);
    if (a !== 0 && (a < 1e-3 || a >= 1e5)) return v.toExponential(2);
    return String(Number(v.toPrecision(digits || 4)));
  }

  function lowerBound(arr, x) {  // the first index whose value is >= x
    let lo = 0, hi = arr.length;
    while (lo < hi) {
      const mid = (lo + hi) >> 1;
      if (arr[mid] < x) lo = mid + 1; else hi = mid;
    }
    return lo;
  }

  function nearest(arr, x) {
    const i = lowerBound(arr, x);
    if (i <= 0) return 0;
    if (i >= arr.length) return arr.length - 1;
    return x - arr[i - 1] <= arr[i] - x ? i - 1 : i;
  }

  function niceTicks(lo, hi, count) {
    const span = hi - lo;
    if (!(span > 0)) return [lo];
    const raw = span / count;
    const mag = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw) || 10 * mag;
    const out = [];
    for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) {
      out.push(Math.abs(v) < step * 1e-9 ? 0 : v);
    }
    return out;
  }

  function stackAt(t) {  // the stack (highest priority first) in force at t
    const s = data.stacks;
    let k = -1;
    for (let i = 0; i < s.length && s[i][0] <= t + 1e-9; i++) k = i;
    return k >= 0 ? s[k][1] : [];
  }

  function phaseAt(t) {
    let found = null;
    for (const p of data.phases) if (p.t0 <= t + 1e-9) found = p;
    return found;
  }

  function eventText(e) {
    if (e.message) return e.message;
    if (e.why && e.why.length) return e.why.join("; ");
    return [e.action, e.task].filter(Boolean).join(" ");
  }

  // --- a canvas panel on the shared time axis -----------------------------------------------

  class TimePanel {
    constructor(spec, parent, height) {
      this.spec = spec;
      this.hidden = new Set();
      this.section = el("section", "panel");
      this.section.id = "panel-" + spec.id;
      this.section.appendChild(el("h3", null, spec.title + (spec.unit ? " (" + spec.unit + ")" : "")));
      this.legend = el("div", "legend");
      this.section.appendChild(this.legend);
      ({ box: this.box, base: this.base, overlay: this.overlay } = plotCanvases(height));
      this.section.appendChild(this.box);
      parent.appendChild(this.section);
      this.height = height;
      this.drag = null;
      this.bind();
    }

    resize() {
      const ratio = window.devicePixelRatio || 1;
      this.width = Math.max(200, this.box.clientWidth);
      for (const c of [this.base, this.overlay]) {
        c.width = Math.round(this.width * ratio);
        c.height = Math.round(this.height * ratio);
        c.style.width = this.width + "px";
        c.style.height = this.height + "px";
        c.getContext("2d").setTransform(ratio, 0, 0, ratio, 0, 0);
      }
    }

    plotWidth() { return this.width - M.left - M.right; }
    plotHeight() { return this.height - M.top - M.bottom; }
    tx(t) { return M.left + ((t - state.x0) / (state.x1 - state.x0)) * this.plotWidth(); }
    xt(px) { return state.x0 + ((px - M.left) / this.plotWidth()) * (state.x1 - state.x0); }

    frame(ctx) {  // phases behind, the time axis, the events that changed the stack
      const h = this.plotHeight();
      data.phases.forEach((p, k) => {
        const a = Math.max(M.left, this.tx(p.t0));
        const b = Math.min(M.left + this.plotWidth(), this.tx(p.t1));
        if (b > a) {
          ctx.fillStyle = k % 2 ? "#e4e4e4" : "#f0f0f0";
          ctx.fillRect(a, M.top, b - a, h);
          ctx.fillStyle = "#555";
          ctx.font = "11px system-ui, sans-serif";
          ctx.textBaseline = "bottom";
          ctx.fillText(p.name, a + 3, M.top + h - 2);
        }
      });
      ctx.strokeStyle = "#888";
      ctx.lineWidth = 1;
      ctx.strokeRect(M.left + 0.5, M.top + 0.5, this.plotWidth(), h);
      ctx.fillStyle = "#333";
      ctx.font = FONT;
      ctx.textBaseline = "top";
      ctx.textAlign = "center";
      for (const v of niceTicks(state.x0, state.x1, Math.max(2, this.plotWidth() / 90))) {
        const x = this.tx(v);
        ctx.fillRect(x, M.top + h, 1, 4);
        ctx.fillText(fmt(v), x, M.top + h + 6);
      }
      ctx.textAlign = "left";
      ctx.save();
      ctx.setLineDash([4, 3]);
      ctx.strokeStyle = "#999";
      ctx.font = "10px system-ui, sans-serif";
      data.marks.forEach((i, k) => {
        const t = data.events[i].t;
        if (t < state.x0 || t > state.x1) return;
        const x = Math.round(this.tx(t)) + 0.5;
        ctx.beginPath();
        ctx.moveTo(x, M.top);
        ctx.lineTo(x, M.top + h);
        ctx.stroke();
        ctx.fillStyle = "#666";
        ctx.fillText("(" + (k + 1) + ")", x + 2, M.top + 1);
      });
      ctx.restore();
    }

    drawOverlay() {
      const ctx = this.overlay.getContext("2d");
      ctx.clearRect(0, 0, this.width, this.height);
      const h = this.plotHeight();
      if (this.drag && Math.abs(this.drag.x - this.drag.x0) > 2) {
        ctx.fillStyle = "rgba(31, 119, 180, 0.15)";
        const a = Math.min(this.drag.x, this.drag.x0);
        ctx.fillRect(a, M.top, Math.abs(this.drag.x - this.drag.x0), h);
      }
      if (state.cursor >= state.x0 && state.cursor <= state.x1) {
        const x = Math.round(this.tx(state.cursor)) + 0.5;
        ctx.strokeStyle = "#000";
        ctx.lineWidth = 1;
        ctx.beginPath();
        ctx.moveTo(x, M.top);
        ctx.lineTo(x, M.top + h);
        ctx.stroke();
        this.markValues(ctx, x);
      }
    }

    markValues() {}

    bind() {
      const o = this.overlay;
      const local = (ev) => ev.clientX - o.getBoundingClientRect().left;
      o.addEventListener("mousedown", (ev) => {
        this.drag = { x0: local(ev), x: local(ev) };
        ev.preventDefault();
      });
      o.addEventListener("mousemove", (ev) => {
        const x = local(ev);
        if (this.drag) this.drag.x = x;
        setCursor(this.xt(x));
      });
      window.addEventListener("mouseup", () => {
        const d = this.drag;
        this.drag = null;
        if (d && Math.abs(d.x - d.x0) > 4) {
          setView(this.xt(Math.min(d.x, d.x0)), this.xt(Math.max(d.x, d.x0)));
        } else if (d) {
          this.drawOverlay();
        }
      });
      o.addEventListener("wheel", (ev) => {
        ev.preventDefault();
        const t = this.xt(local(ev));
        const k = ev.deltaY > 0 ? 1.25 : 0.8;
        setView(t - (t - state.x0) * k, t + (state.x1 - t) * k);
      }, { passive: false });
      o.addEventListener("dblclick", () => setView(T0, T1));
    }

    addLegend(names) {
      names.forEach((name, k) => {
        const item = el("button", "key");
        item.type = "button";
        const swatch = el("span", "swatch");
        swatch.style.background = COLOURS[k % COLOURS.length];
        item.appendChild(swatch);
        item.appendChild(document.createTextNode(name));
        item.title = "show or hide " + name;
        item.addEventListener("click", () => {
          if (this.hidden.has(k)) this.hidden.delete(k); else this.hidden.add(k);
          item.classList.toggle("off", this.hidden.has(k));
          this.draw();
          this.drawOverlay();
        });
        this.legend.appendChild(item);
      });
    }
  }

  class LinesPanel extends TimePanel {
    constructor(spec, parent) {
      super(spec, parent, 190);
      this.addLegend(spec.series.map((s) => s.name));
    }

    range(i0, i1) {
      let lo = Infinity, hi = -Infinity;
      const scan = (ys, from, to) => {
        for (let i = from; i < to; i++) {
          const v = ys[i];
          if (v !== null) { if (v < lo) lo = v; if (v > hi) hi = v; }
        }
      };
      this.spec.series.forEach((s, k) => { if (!this.hidden.has(k)) scan(s.y, i0, i1); });
      for (const p of this.spec.points || []) {
        if (this.hidden.has(p.of)) continue;
        scan(p.y, lowerBound(p.t, state.x0), lowerBound(p.t, state.x1 + 1e-9));
      }
      if (!isFinite(lo)) return [-1, 1];
      if (hi - lo < 1e-12) { const d = Math.max(Math.abs(lo) * 0.1, 1e-6); return [lo - d, hi + d]; }
      const pad = (hi - lo) * 0.06;
      return [lo - pad, hi + pad];
    }

    ty(v) { return M.top + (1 - (v - this.y0) / (this.y1 - this.y0)) * this.plotHeight(); }

    draw() {
      const ctx = this.base.getContext("2d");
      ctx.clearRect(0, 0, this.width, this.height);
      const i0 = Math.max(0, lowerBound(time, state.x0) - 1);
      const i1 = Math.min(time.length, lowerBound(time, state.x1) + 1);
      [this.y0, this.y1] = this.range(i0, i1);
      this.frame(ctx);
      ctx.fillStyle = "#333";
      ctx.font = FONT;
      ctx.textAlign = "right";
      ctx.textBaseline = "middle";
      for (const v of niceTicks(this.y0, this.y1, 4)) {
        const y = this.ty(v);
        ctx.fillStyle = "#eee";
        ctx.fillRect(M.left + 1, Math.round(y), this.plotWidth() - 1, 1);
        ctx.fillStyle = "#333";
        ctx.fillText(fmt(v), M.left - 6, y);
      }
      ctx.textAlign = "left";
      ctx.save();
      ctx.beginPath();
      ctx.rect(M.left, M.top, this.plotWidth(), this.plotHeight());
      ctx.clip();
      for (const p of this.spec.points || []) {
        if (this.hidden.has(p.of)) continue;
        ctx.fillStyle = COLOURS[p.of % COLOURS.length];
        ctx.globalAlpha = 0.45;
        const a = lowerBound(p.t, state.x0), b = lowerBound(p.t, state.x1 + 1e-9);
        for (let i = a; i < b; i++) {
          if (p.y[i] !== null) ctx.fillRect(this.tx(p.t[i]) - 1.5, this.ty(p.y[i]) - 1.5, 3, 3);
        }
        ctx.globalAlpha = 1;
      }
      ctx.lineWidth = 1.4;
      this.spec.series.forEach((s, k) => {
        if (this.hidden.has(k)) return;
        ctx.strokeStyle = COLOURS[k % COLOURS.length];
        ctx.beginPath();
        let pen = false;
        for (let i = i0; i < i1; i++) {
          const v = s.y[i];
          if (v === null) { pen = false; continue; }
          const x = this.tx(time[i]), y = this.ty(v);
          if (pen) ctx.lineTo(x, y); else ctx.moveTo(x, y);
          pen = true;
        }
        ctx.stroke();
      });
      ctx.restore();
    }

    valuesAt(t) {
      const i = nearest(time, t);
      return this.spec.series.map((s, k) => ({ name: s.name, value: s.y[i], k: k }))
        .filter((v) => !this.hidden.has(v.k));
    }

    markValues(ctx, x) {
      for (const v of this.valuesAt(state.cursor)) {
        if (v.value === null) continue;
        ctx.fillStyle = COLOURS[v.k % COLOURS.length];
        ctx.beginPath();
        ctx.arc(x, this.ty(v.value), 3, 0, 2 * Math.PI);
        ctx.fill();
      }
    }
  }

  class StackPanel extends TimePanel {
    constructor(spec, parent) {
      super(spec, parent, M.top + M.bottom + 22 * Math.max(1, spec.tasks.length));
    }

    draw() {
      const ctx = this.base.getContext("2d");
      ctx.clearRect(0, 0, this.width, this.height);
      this.frame(ctx);
      ctx.save();
      ctx.beginPath();
      ctx.rect(M.left, M.top, this.plotWidth(), this.plotHeight());
      ctx.clip();
      this.spec.tasks.forEach((name, k) => {
        ctx.fillStyle = COLOURS[k % COLOURS.length];
        for (const [a, b] of this.spec.spans[k]) {
          const x0 = this.tx(a), x1 = this.tx(b);
          if (x1 < M.left || x0 > M.left + this.plotWidth()) continue;
          ctx.fillRect(x0, M.top + 22 * k + 4, Math.max(1, x1 - x0), 14);
        }
      });
      ctx.restore();
      ctx.fillStyle = "#333";
      ctx.font = FONT;
      ctx.textAlign = "right";
      ctx.textBaseline = "middle";
      this.spec.tasks.forEach((name, k) => ctx.fillText(name, M.left - 6, M.top + 22 * k + 11));
      ctx.textAlign = "left";
    }

    valuesAt(t) {
      return this.spec.tasks.map((name, k) => ({
        name: name,
        value: this.spec.spans[k].some(([a, b]) => a <= t + 1e-9 && t <= b + 1e-9) ? 1 : 0,
        k: k,
      }));
    }
  }

  class XYPanel {  // not on the time axis: the whole path, the cursor's point marked
    constructor(spec, parent) {
      this.spec = spec;
      this.section = el("section", "panel xy");
      this.section.id = "panel-" + spec.id;
      this.section.appendChild(el("h3", null, spec.title + " (" + spec.unit + ")"));
      this.legend = el("div", "legend");
      spec.series.forEach((s, k) => {
        const item = el("span", "key");
        const swatch = el("span", "swatch");
        swatch.style.background = COLOURS[k % COLOURS.length];
        item.appendChild(swatch);
        item.appendChild(document.createTextNode(s.name));
        this.legend.appendChild(item);
      });
      this.section.appendChild(this.legend);
      this.height = 260;
      ({ box: this.box, base: this.base, overlay: this.overlay } = plotCanvases(this.height));
      this.section.appendChild(this.box);
      parent.appendChild(this.section);
    }

    resize() { TimePanel.prototype.resize.call(this); }

    draw() {
      const ctx = this.base.getContext("2d");
      ctx.clearRect(0, 0, this.width, this.height);
      let xs = [], ys = [];
      for (const s of this.spec.series) {
        xs = xs.concat(s.x.filter((v) => v !== null));
        ys = ys.concat(s.y.filter((v) => v !== null));
      }
      if (!xs.length) return;
      const w = this.width - M.left - M.right, h = this.height - M.top - M.bottom;
      let [x0, x1] = [Math.min(...xs), Math.max(...xs)];
      let [y0, y1] = [Math.min(...ys), Math.max(...ys)];
      const scale = Math.min(w / Math.max(x1 - x0, 1e-6), h / Math.max(y1 - y0, 1e-6)) * 0.92;
      const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
      this.px = (x) => M.left + w / 2 + (x - cx) * scale;
      this.py = (y) => M.top + h / 2 - (y - cy) * scale;
      ctx.strokeStyle = "#888";
      ctx.strokeRect(M.left + 0.5, M.top + 0.5, w, h);
      ctx.fillStyle = "#333";
      ctx.font = FONT;
      ctx.textAlign = "center";
      ctx.textBaseline = "top";
      [x0, x1] = [cx - w / 2 / scale, cx + w / 2 / scale];
      for (const v of niceTicks(x0, x1, 6)) ctx.fillText(fmt(v), this.px(v), M.top + h + 6);
      ctx.textAlign = "right";
      ctx.textBaseline = "middle";
      [y0, y1] = [cy - h / 2 / scale, cy + h / 2 / scale];
      for (const v of niceTicks(y0, y1, 4)) ctx.fillText(fmt(v), M.left - 6, this.py(v));
      ctx.textAlign = "left";
      this.spec.series.forEach((s, k) => {
        ctx.strokeStyle = COLOURS[k % COLOURS.length];
        ctx.lineWidth = 1.4;
        ctx.beginPath();
        let pen = false;
        for (let i = 0; i < s.x.length; i++) {
          if (s.x[i] === null || s.y[i] === null) { pen = false; continue; }
          if (pen) ctx.lineTo(this.px(s.x[i]), this.py(s.y[i]));
          else ctx.moveTo(this.px(s.x[i]), this.py(s.y[i]));
          pen = true;
        }
        ctx.stroke();
      });
    }

    drawOverlay() {
      const ctx = this.overlay.getContext("2d");
      ctx.clearRect(0, 0, this.width, this.height);
      if (!this.px) return;
      const i = nearest(time, state.cursor);
      this.spec.series.forEach((s, k) => {
        if (s.x[i] === null || s.y[i] === null) return;
        ctx.fillStyle = COLOURS[k % COLOURS.length];
        ctx.beginPath();
        ctx.arc(this.px(s.x[i]), this.py(s.y[i]), 4, 0, 2 * Math.PI);
        ctx.fill();
      });
    }

    valuesAt() {
      const i = nearest(time, state.cursor);
      return this.spec.series.map((s, k) => ({
        name: s.name + " (x, y)",
        value: s.x[i],
        text: fmt(s.x[i]) + ", " + fmt(s.y[i]),
        k: k,
      }));
    }
  }

  // --- the shared time: cursor, view, readout, timeline, video ------------------------------

  function redraw() {
    for (const p of panels) { p.draw(); p.drawOverlay(); }
    placeTimeline();
  }

  function setView(x0, x1) {
    let a = Math.max(T0, Math.min(x0, x1)), b = Math.min(T1, Math.max(x0, x1));
    if (b - a < minSpan) {
      const mid = (a + b) / 2;
      a = Math.max(T0, mid - minSpan / 2);
      b = Math.min(T1, a + minSpan);
    }
    state.x0 = a;
    state.x1 = b;
    redraw();
  }

  function setCursor(t, reveal) {
    state.cursor = Math.max(T0, Math.min(T1, t));
    if (reveal && (state.cursor < state.x0 || state.cursor > state.x1)) {
      const w = state.x1 - state.x0;
      const a = Math.max(T0, Math.min(T1 - w, state.cursor - w / 2));
      state.x0 = a;
      state.x1 = a + w;
      redraw();
    } else {
      for (const p of panels) p.drawOverlay();
    }
    readout();
    showFrame();
  }

  function readout() {
    const t = state.cursor;
    document.getElementById("readout-time").textContent = "t = " + t.toFixed(3) + " s";
    const phase = phaseAt(t);
    document.getElementById("readout-phase").textContent = phase ? "phase " + phase.name : "";
    const list = document.getElementById("readout-stack");
    list.replaceChildren(...stackAt(t).map((name) => el("li", null, name)));
    const table = document.getElementById("readout-values");
    const rows = [];
    for (const p of panels) {
      if (p.spec.kind === "stack") continue;
      const head = el("tr", "group");
      const th = el("th", null, p.spec.title);
      th.colSpan = 2;
      head.appendChild(th);
      rows.push(head);
      for (const v of p.valuesAt(t)) {
        const tr = el("tr");
        const name = el("td");
        const swatch = el("span", "swatch");
        swatch.style.background = COLOURS[v.k % COLOURS.length];
        name.appendChild(swatch);
        name.appendChild(document.createTextNode(v.name));
        tr.appendChild(name);
        tr.appendChild(el("td", "num", (v.text || fmt(v.value)) + " " + p.spec.unit));
        rows.push(tr);
      }
    }
    table.replaceChildren(...rows);
  }

  function goToEvent(i) {
    state.current = i;
    document.querySelectorAll("[data-event]").forEach((n) => {
      n.classList.toggle("current", Number(n.dataset.event) === i);
    });
    setCursor(data.events[i].t, true);
  }

  function buildTimeline() {
    const track = document.getElementById("timeline-track");
    track.style.marginLeft = M.left + "px";
    track.style.marginRight = M.right + "px";
    const marked = new Map(data.marks.map((i, k) => [i, k + 1]));
    data.events.forEach((e, i) => {
      const b = el("button", "event", marked.has(i) ? String(marked.get(i)) : "");
      b.type = "button";
      b.dataset.event = String(i);
      b.style.background = EVENT_COLOURS[e.action] || "#bbb";
      b.title = "t = " + fmt(e.t) + " s: " + eventText(e);
      b.addEventListener("click", () => goToEvent(i));
      track.appendChild(b);
    });
    const body = document.getElementById("events-body");
    data.events.forEach((e, i) => {
      const tr = el("tr");
      tr.dataset.event = String(i);
      tr.tabIndex = 0;
      tr.appendChild(el("td", "num", e.t.toFixed(3)));
      tr.appendChild(el("td", null, marked.has(i) ? "(" + marked.get(i) + ")" : ""));
      tr.appendChild(el("td", null, e.action || ""));
      tr.appendChild(el("td", null, e.task || e.phase || ""));
      tr.appendChild(el("td", "num", e.rule === null || e.rule === undefined ? "" : String(e.rule)));
      tr.appendChild(el("td", null, eventText(e)));
      tr.addEventListener("click", () => goToEvent(i));
      tr.addEventListener("keydown", (ev) => { if (ev.key === "Enter") goToEvent(i); });
      body.appendChild(tr);
    });
    if (data.events_left_out) {
      body.appendChild(el("tr", null, "… and " + data.events_left_out + " more (events.jsonl)"));
    }
  }

  function placeTimeline() {
    document.querySelectorAll("#timeline-track .event").forEach((b) => {
      const t = data.events[Number(b.dataset.event)].t;
      const f = (t - state.x0) / (state.x1 - state.x0);
      b.hidden = f < -1e-9 || f > 1 + 1e-9;
      b.style.left = (100 * f) + "%";
    });
  }

  // --- the video's frames and the key frames ------------------------------------------------

  const video = media.video;
  let shown = -1;

  function frameIndex(t) {
    const k = Math.floor((t * video.fps) / video.stride + 1e-6);
    return Math.max(0, Math.min(video.frames.length - 1, k));
  }

  function showFrame() {
    if (!video.frames.length) return;
    const k = frameIndex(state.cursor);
    if (k === shown) return;
    shown = k;
    document.getElementById("video-frame").src = "data:image/jpeg;base64," + video.frames[k];
  }

  function play() {
    const button = document.getElementById("video-play");
    if (state.playing) { state.playing = false; button.textContent = "▶ play"; return; }
    state.playing = true;
    button.textContent = "❚❚ pause";
    if (state.cursor >= T1) setCursor(T0, true);
    let last = performance.now();
    const step = (now) => {
      if (!state.playing) return;
      const speed = Number(document.getElementById("video-speed").value) || 1;
      setCursor(state.cursor + ((now - last) / 1000) * speed, true);
      last = now;
      if (state.cursor >= T1) { state.playing = false; button.textContent = "▶ play"; return; }
      requestAnimationFrame(step);
    };
    requestAnimationFrame(step);
  }

  function buildMedia() {
    if (video.frames.length) {
      document.getElementById("video-play").addEventListener("click", play);
      document.getElementById("video-frame").addEventListener("click", play);
    }
    const gallery = document.getElementById("frames-list");
    for (const f of media.frames) {
      const fig = el("figure", "frame");
      if (f.src) {
        const img = el("img");
        img.src = f.src;
        img.alt = f.path;
        fig.appendChild(img);
      }
      const caption = el("figcaption", null,
        (f.t === null ? "" : "t = " + fmt(f.t) + " s · ") + f.view + " · " + f.label);
      fig.appendChild(caption);
      if (f.t !== null) {
        fig.tabIndex = 0;
        fig.title = "show t = " + fmt(f.t) + " s in the plots";
        fig.addEventListener("click", () => setCursor(f.t, true));
      }
      gallery.appendChild(fig);
    }
  }

  // --- the page -----------------------------------------------------------------------------

  function build() {
    const plots = document.getElementById("plots");
    const measure = document.createElement("canvas").getContext("2d");
    measure.font = FONT;
    for (const spec of data.panels) {
      for (const name of spec.tasks || []) {
        M.left = Math.max(M.left, Math.ceil(measure.measureText(name).width) + 12);
      }
    }
    for (const spec of data.panels) {
      if (spec.kind === "stack") panels.push(new StackPanel(spec, plots));
      else if (spec.kind === "lines") panels.push(new LinesPanel(spec, plots));
      else if (spec.kind === "xy") panels.push(new XYPanel(spec, plots));
    }
    for (const [name, why] of Object.entries(data.skipped)) {
      plots.appendChild(el("p", "skipped", "Not drawn (" + name + "): " + why + "."));
    }
    buildTimeline();
    buildMedia();
    document.getElementById("reset-zoom").addEventListener("click", () => setView(T0, T1));
    const layout = () => { for (const p of panels) p.resize(); redraw(); };
    window.addEventListener("resize", layout);
    layout();
    setCursor(T0);
  }

  build();
  window.sotReport = { state: state, setCursor: setCursor, setView: setView, stackAt: stackAt,
    goToEvent: goToEvent, panels: panels };
  document.documentElement.dataset.ready = String(performance.now());
})();
