// The locoman panel client (protocol version 1, docs/panel-protocol.md). Plain browser
// JavaScript, no dependencies: it draws what the server sends and sends the user's commands.
// Text from the server is only ever set as textContent, never parsed as HTML.
"use strict";

const VERSION = 1;
const SVG = "http://www.w3.org/2000/svg";
const state = { plan: null, t: 0, tunables: [], ws: null };
const $ = (id) => document.getElementById(id);

function el(tag, attrs, text) {
  const e = tag.startsWith("svg:") ? document.createElementNS(SVG, tag.slice(4)) : document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

function send(type, fields) {
  if (state.ws && state.ws.readyState === WebSocket.OPEN) {
    state.ws.send(JSON.stringify(Object.assign({ version: VERSION, type }, fields || {})));
  }
}

// Colours per contact, as in the paper's figures: swing (`none`) pale, ground dark,
// each object contact its own hue, in the order the plan first uses them.
const PALETTE = ["#e07b39", "#3a8fd9", "#59a14f", "#b07aa1", "#edc948", "#76b7b2", "#ff9da7", "#9c755f"];
function colours(contacts) {
  const map = {};
  let i = 0;
  for (const c of contacts) {
    if (c === "none") map[c] = "#e6e8ec";
    else if (c === "ground") map[c] = "#4a5160";
    else map[c] = PALETTE[i++ % PALETTE.length];
  }
  return map;
}

function fmt(x, d) { return Number(x).toFixed(d === undefined ? 2 : d); }

function drawTimeline() {
  const svg = $("timeline"), legend = $("legend"), p = state.plan;
  svg.replaceChildren(); legend.replaceChildren();
  if (!p) return;
  svg.setAttribute("data-run", String(p.run));
  if (p.failure) {
    svg.setAttribute("viewBox", "0 0 800 40");
    svg.appendChild(el("svg:text", { x: 10, y: 25, class: "failure" }, "plan #" + p.run + ": " + p.failure));
    return;
  }
  const rowH = 26, left = 110, width = 800, right = 10;
  const T = Math.max(p.duration, 1e-9);
  const h = rowH * p.end_effectors.length + 24;
  svg.setAttribute("viewBox", `0 0 ${width} ${h}`);
  const x = (t) => left + (width - left - right) * t / T;
  const col = colours(p.contacts);
  p.end_effectors.forEach((ee, r) => {
    const y = r * rowH + 2;
    svg.appendChild(el("svg:text", { x: 4, y: y + rowH * 0.62, "font-size": 12 }, ee.name));
    for (const m of ee.modes) {
      const rect = el("svg:rect", {
        x: x(m.t0), y, width: Math.max(x(m.t1) - x(m.t0), 0.5), height: rowH - 6,
        fill: col[m.contact], "data-contact": m.contact, "data-ee": ee.name, "data-t0": fmt(m.t0, 3), "data-t1": fmt(m.t1, 3),
      });
      rect.appendChild(el("svg:title", {}, `${ee.name}: ${m.contact} ${fmt(m.t0)}–${fmt(m.t1)} s`));
      svg.appendChild(rect);
    }
  });
  const axisY = rowH * p.end_effectors.length + 16;
  for (let k = 0; k <= 4; k++) {
    const t = T * k / 4;
    svg.appendChild(el("svg:text", { x: x(t), y: axisY, "font-size": 10, "text-anchor": "middle" }, fmt(t) + " s"));
  }
  svg.appendChild(el("svg:line", { id: "cursor-modes", class: "cursor", x1: x(state.t), x2: x(state.t), y1: 0, y2: axisY - 10, stroke: "#c0392b" }));
  for (const c of p.contacts) {
    const s = el("span", { style: "--c:" + col[c] }, c);
    legend.appendChild(s);
  }
}

function drawForces() {
  const svg = $("forces"), p = state.plan;
  svg.replaceChildren();
  if (!p || p.failure || !p.end_effectors.length) return;
  const width = 800, rowH = 70, left = 110, right = 10;
  const T = Math.max(p.duration, 1e-9);
  svg.setAttribute("viewBox", `0 0 ${width} ${rowH * p.end_effectors.length + 10}`);
  const x = (t) => left + (width - left - right) * t / T;
  let fmax = 1;
  for (const ee of p.end_effectors) for (const c of ee.force) for (const f of c) fmax = Math.max(fmax, Math.abs(f));
  const axes = [["x", "#e15759"], ["y", "#59a14f"], ["z", "#4e79a7"]];
  p.end_effectors.forEach((ee, r) => {
    const y0 = r * rowH + rowH / 2 + 4;
    const y = (f) => y0 - (rowH / 2 - 6) * f / fmax;
    svg.appendChild(el("svg:text", { x: 4, y: y0 + 4, "font-size": 12 }, ee.name));
    svg.appendChild(el("svg:line", { x1: left, x2: width - right, y1: y0, y2: y0, stroke: "#d9dde3" }));
    ee.force.forEach((series, k) => {
      const pts = series.map((f, i) => `${fmt(x(ee.t[i]), 1)},${fmt(y(f), 1)}`).join(" ");
      svg.appendChild(el("svg:polyline", { points: pts, fill: "none", stroke: axes[k][1], "stroke-width": 1.2, "data-axis": axes[k][0] }));
    });
  });
  svg.appendChild(el("svg:text", { x: width - right, y: 10, "font-size": 10, "text-anchor": "end" }, `±${fmt(fmax, 0)} N (x red, y green, z blue)`));
  svg.appendChild(el("svg:line", { id: "cursor-forces", class: "cursor", x1: x(state.t), x2: x(state.t), y1: 0, y2: rowH * p.end_effectors.length, stroke: "#c0392b" }));
}

function setCursor(t) {
  state.t = t;
  $("time").textContent = fmt(t);
  const s = $("scrubber");
  if (Math.abs(Number(s.value) - t) > 1e-9) s.value = String(t);
  drawTimeline(); drawForces();
}

function drawTunables(list) {
  state.tunables = list;
  const box = $("tunables");
  box.replaceChildren();
  if (!list.length) { box.appendChild(el("p", { class: "empty" }, "no tunable values in the task file")); return; }
  for (const t of list) {
    const div = el("div", { class: "tunable" + (t.value !== t.file_value ? " overridden" : ""), "data-name": t.name });
    div.appendChild(el("div", { class: "name" }, t.name));
    const row = el("div", { class: "row" });
    const step = (t.hi - t.lo) / 100 || 1;
    const input = el("input", { type: "range", min: t.lo, max: t.hi, step: String(step), value: t.value, "data-name": t.name, "aria-label": t.name });
    const shown = el("span", { class: "value" }, `${t.value} ${t.unit}`);
    input.addEventListener("input", () => { shown.textContent = `${input.value} ${t.unit}`; });
    input.addEventListener("change", () => send("set_parameter", { name: t.name, value: Number(input.value) }));
    const save = el("button", { type: "button", "data-save": t.name }, "Save");
    save.addEventListener("click", () => send("save_parameter", { name: t.name }));
    if (t.fixed) { input.disabled = true; save.disabled = true; }
    row.append(input, shown, save);
    div.appendChild(row);
    div.appendChild(el("div", { class: "where" }, t.fixed ? `${t.location} — ${t.fixed}` : t.location));
    box.appendChild(div);
  }
}

function drawVariants(m) {
  const s = $("variant");
  s.replaceChildren();
  s.appendChild(el("option", { value: "" }, "(base task)"));
  for (const v of m.variants) s.appendChild(el("option", { value: v }, v));
  s.value = m.current || "";
}

function drawDiagnostics(m) {
  const ul = $("diagnostics");
  ul.replaceChildren();
  if (m.failure) ul.appendChild(el("li", { class: "error" }, m.failure));
  for (const d of m.items) {
    const li = el("li", { class: d.severity });
    li.appendChild(el("code", {}, `${d.file}:${d.line}:${d.column} ${d.code} `));
    li.appendChild(document.createTextNode(d.message));
    ul.appendChild(li);
  }
  if (!ul.children.length) ul.appendChild(el("li", { class: "empty" }, "none"));
}

function notice(level, text) {
  const ul = $("notices");
  ul.prepend(el("li", { class: level }, text));
  while (ul.children.length > 20) ul.lastChild.remove();
}

const handlers = {
  hello(m) {
    $("task").textContent = m.task;
    document.title = "locoman · " + m.task;
    if (m.rerun_url) { $("rerun").hidden = false; $("rerun-link").href = m.rerun_url; }
  },
  variants: drawVariants,
  tunables(m) { drawTunables(m.parameters); },
  diagnostics: drawDiagnostics,
  progress(m) {
    const best = m.best_cost === null ? "no solution yet" : "best cost " + fmt(m.best_cost, 3);
    $("progress").textContent = `#${m.run}: ${m.nodes} nodes, ${m.extensions} extensions, ${m.solutions} solutions, ${best}, ${fmt(m.elapsed_s, 1)} s`;
  },
  plan(m) {
    state.plan = m;
    const s = $("scrubber");
    s.max = String(Math.max(m.duration, 0.01));
    s.step = String(Math.max(m.duration / 200, 0.001));
    $("plan-info").textContent = m.failure ? `#${m.run}: no plan` :
      `#${m.run}: ${m.solved ? "solved" : "not solved"}, ${fmt(m.duration)} s, cost ${fmt(m.cost, 3)}, base ends at (${m.base_end.map((v) => fmt(v)).join(", ")})`;
    setCursor(Math.min(state.t, m.duration));
  },
  status(m) { const s = $("status"); s.dataset.state = m.state; s.textContent = m.message; },
  notice(m) { notice(m.level, m.message); },
  seek(m) { setCursor(m.t); },
};

function connect() {
  const ws = new WebSocket(`ws://${location.host}/ws`);
  state.ws = ws;
  ws.onmessage = (e) => {
    let m;
    try { m = JSON.parse(e.data); } catch (_) { return; }
    if (m.version !== VERSION) { notice("error", `server speaks protocol ${m.version}, this page ${VERSION}`); return; }
    const h = handlers[m.type];
    if (h) h(m);
  };
  ws.onclose = () => {
    const s = $("status"); s.dataset.state = "disconnected"; s.textContent = "disconnected; retrying…";
    setTimeout(connect, 1000);
  };
}

$("replan").addEventListener("click", () => send("replan"));
$("cancel").addEventListener("click", () => send("cancel"));
$("pack").addEventListener("click", () => send("compile_pack"));
$("variant").addEventListener("change", (e) => send("choose_variant", { variant: e.target.value || null }));
$("scrubber").addEventListener("input", (e) => { setCursor(Number(e.target.value)); send("seek", { t: Number(e.target.value) }); });
connect();
