// The BoB fleet view: draws the frames and the Xi/Theta series that /events streams (server-sent events).
"use strict";

const COLOURS = { 0: "#1f77b4", 1: "#ff7f0e", dead: "#8c8c8c", target: "#d62728", xi: "#2ca02c", theta: "#9467bd" };
const DEAD = 255;
// The page's state; `paused` freezes the drawing (the series keeps growing underneath).
const state = { info: null, frame: null, series: [], updates: 0, paused: false };
window.bobView = state;

const arena = document.getElementById("arena");
const chart = document.getElementById("chart");
const stats = document.getElementById("stats");

function modeColour(mode) {
  return mode === DEAD ? COLOURS.dead : (COLOURS[mode] || COLOURS.dead);
}

function drawArena() {
  const g = arena.getContext("2d");
  const size = arena.width, pad = 16, L = state.info.arena;
  const scale = (size - 2 * pad) / L;
  const px = (x) => pad + (x + L / 2) * scale;
  const py = (y) => size - pad - (y + L / 2) * scale; // y up
  g.clearRect(0, 0, size, size);
  g.strokeStyle = "#333";
  g.lineWidth = 2;
  g.strokeRect(pad, pad, L * scale, L * scale);
  const f = state.frame;
  if (!f) return;
  const rho = state.info.sensing_radius * scale;
  g.save();
  g.beginPath();
  g.rect(pad, pad, L * scale, L * scale);
  g.clip(); // discs stop at the border
  f.agents.forEach(([x, y], i) => { // sensing discs first, under everything
    g.beginPath();
    g.arc(px(x), py(y), rho, 0, 2 * Math.PI);
    g.fillStyle = modeColour(f.modes[i]) + "26";
    g.fill();
  });
  g.restore();
  f.trails.forEach((trail) => {
    g.beginPath();
    trail.forEach(([x, y], k) => (k ? g.lineTo(px(x), py(y)) : g.moveTo(px(x), py(y))));
    g.strokeStyle = COLOURS.target + "99";
    g.lineWidth = 2;
    g.stroke();
  });
  f.targets.forEach(([x, y]) => {
    g.beginPath();
    g.arc(px(x), py(y), 7, 0, 2 * Math.PI);
    g.fillStyle = COLOURS.target;
    g.fill();
  });
  g.font = "11px 'DejaVu Sans', sans-serif";
  f.agents.forEach(([x, y], i) => { // a triangle along the heading, and the buoy's id
    const h = f.agent_headings[i];
    g.save();
    g.translate(px(x), py(y));
    g.rotate(-h);
    g.beginPath();
    g.moveTo(9, 0);
    g.lineTo(-6, 5);
    g.lineTo(-6, -5);
    g.closePath();
    g.fillStyle = modeColour(f.modes[i]);
    g.fill();
    g.restore();
    g.fillStyle = "#333";
    g.fillText(String(i), px(x) + 8, py(y) - 7);
  });
}

function drawChart() {
  const g = chart.getContext("2d");
  const w = chart.width, h = chart.height, left = 36, bottom = 22, top = 8, right = 8;
  g.clearRect(0, 0, w, h);
  g.strokeStyle = "#999";
  g.lineWidth = 1;
  g.strokeRect(left, top, w - left - right, h - top - bottom);
  g.fillStyle = "#556";
  g.font = "11px 'DejaVu Sans', sans-serif";
  g.fillText("1", left - 12, top + 9);
  g.fillText("0", left - 12, h - bottom);
  const last = state.series.length ? state.series[state.series.length - 1][0] : 1;
  g.fillText(`step ${last}`, w - right - 70, h - 6);
  const sx = (s) => left + (s / Math.max(last, 1)) * (w - left - right);
  const sy = (v) => h - bottom - v * (h - top - bottom);
  [["xi", 1], ["theta", 2]].forEach(([name, column]) => {
    g.beginPath();
    state.series.forEach((p, k) => (k ? g.lineTo(sx(p[0]), sy(p[column])) : g.moveTo(sx(p[0]), sy(p[column]))));
    g.strokeStyle = COLOURS[name];
    g.lineWidth = 2;
    g.stroke();
  });
}

function showStats() {
  const f = state.frame;
  const live = f ? f.modes.filter((m) => m !== DEAD).length : 0;
  const tracking = f ? f.modes.filter((m) => m === 1).length : 0;
  const point = state.series[state.series.length - 1];
  Object.assign(stats.dataset, {
    step: f ? f.step : 0, buoys: f ? f.agents.length : 0, live, tracking,
    targets: f ? f.targets.length : 0, updates: state.updates,
  });
  document.getElementById("step").textContent = f ? f.step : "–";
  document.getElementById("buoys").textContent = f ? `${f.agents.length} (${live} live, ${tracking} tracking)` : "–";
  document.getElementById("targets").textContent = f ? f.targets.length : "–";
  document.getElementById("xi").textContent = point ? point[1].toFixed(4) : "–";
  document.getElementById("theta").textContent = point ? point[2].toFixed(4) : "–";
}

function redraw() {
  drawArena();
  drawChart();
  showStats();
}

const events = new EventSource("events");
events.addEventListener("info", (e) => {
  state.info = JSON.parse(e.data);
  document.getElementById("source").textContent = state.info.title;
  redraw();
});
events.addEventListener("update", (e) => {
  const u = JSON.parse(e.data);
  if (u.reset) state.series = [];
  state.series.push(...u.series);
  if (state.paused) return;
  if (u.frame) state.frame = u.frame;
  state.updates += 1;
  redraw();
});
document.getElementById("pause").addEventListener("click", (e) => {
  state.paused = !state.paused;
  e.target.textContent = state.paused ? "resume" : "pause";
  if (!state.paused) redraw();
});
events.addEventListener("error", () => {
  document.getElementById("source").textContent = (state.info ? state.info.title + ": " : "") + "disconnected";
});
