// The view's page: a Foxglove WebSocket protocol client (subprotocol foxglove.websocket.v1) of
// the server that served it, drawing the formation, the pair errors, the shared medium and the
// events (docs/view/README.md "The page"). No library: plain DOM and canvas.
"use strict";

const TOPICS = ["/status", "/vehicles", "/formation/pairs", "/links", "/medium/frames",
                "/events", "/playback"];
const TRAIL = 600;           // points kept per vehicle
const ERROR_POINTS = 3000;   // points kept per pair
const ERROR_WINDOW_S = 120;  // s of pair error shown
const MEDIUM_WINDOW_S = 60;  // s of the medium shown
const MAX_FRAMES = 20000;
const MAX_EVENTS = 500;
const MANY = 12;             // from this many followers on, the error plot shows an envelope

const state = {
  mode: "live",
  channels: new Map(),    // channel id -> topic
  subs: new Map(),        // subscription id -> topic
  t: 0,
  vehicles: new Map(),    // id -> {v: newest state, trail: [[x, y], ...]}
  pairs: new Map(),       // follower -> [[t, error], ...]
  frames: [],             // newest last
  events: [],             // newest last
  status: null,
  playback: null,
  dirtyEvents: false,
};

const el = (id) => document.getElementById(id);

function connect() {
  const ws = new WebSocket(`ws://${location.host}/`, ["foxglove.websocket.v1"]);
  ws.binaryType = "arraybuffer";
  state.ws = ws;
  ws.onopen = () => setConn(true, "connected");
  ws.onclose = () => {
    setConn(false, state.mode === "live" ? "disconnected (the run ended or the view stopped)"
                                         : "disconnected");
    setTimeout(connect, 2000);
  };
  ws.onmessage = (ev) => {
    if (typeof ev.data === "string") onText(ws, JSON.parse(ev.data));
    else onBinary(new DataView(ev.data));
  };
}

function setConn(ok, text) {
  const c = el("conn");
  c.textContent = text;
  c.className = ok ? "ok" : "bad";
}

function onText(ws, msg) {
  if (msg.op === "serverInfo") {
    state.mode = (msg.metadata && msg.metadata.mode) || "live";
    el("title").textContent = msg.name || "auvsim view";
    el("replay").hidden = state.mode !== "replay";
  } else if (msg.op === "advertise") {
    const subscriptions = [];
    for (const ch of msg.channels) {
      state.channels.set(ch.id, ch.topic);
      if (TOPICS.includes(ch.topic)) {
        const id = subscriptions.length + state.subs.size + 1;
        state.subs.set(id, ch.topic);
        subscriptions.push({id: id, channelId: ch.id});
      }
    }
    if (subscriptions.length) ws.send(JSON.stringify({op: "subscribe", subscriptions}));
  } else if (msg.op === "status" && msg.level >= 2) {
    addEvent({t: state.t, name: "view", message: msg.message, level: 4});
  }
}

function onBinary(dv) {
  const op = dv.getUint8(0);
  if (op === 2) {  // time
    state.t = Number(dv.getBigUint64(1, true)) / 1e9;
    return;
  }
  if (op !== 1) return;
  const topic = state.subs.get(dv.getUint32(1, true));
  if (!topic) return;
  const text = new TextDecoder().decode(new Uint8Array(dv.buffer, dv.byteOffset + 13));
  const m = JSON.parse(text);
  switch (topic) {
    case "/vehicles": onVehicles(m); break;
    case "/formation/pairs": onPairs(m); break;
    case "/medium/frames": onFrame(m); break;
    case "/events": addEvent({t: m.timestamp.sec + m.timestamp.nsec / 1e9, name: m.name,
                              message: m.message, level: m.level}); break;
    case "/status": state.status = m; break;
    case "/playback": onPlayback(m); break;
    default: break;
  }
}

function onVehicles(m) {
  state.t = Math.max(state.t, m.t);
  for (const v of m.vehicles) {
    let entry = state.vehicles.get(v.id);
    if (!entry) state.vehicles.set(v.id, entry = {v, trail: []});
    entry.v = v;
    entry.trail.push([v.x, v.y]);
    if (entry.trail.length > TRAIL) entry.trail.splice(0, entry.trail.length - TRAIL);
  }
  writePositions(m);
}

/// The hidden table the tests read: the newest /vehicles message, as received.
function writePositions(m) {
  const table = el("positions");
  const body = table.tBodies[0];
  const rows = [];
  for (const v of m.vehicles) {
    const tr = document.createElement("tr");
    tr.dataset.id = String(v.id);
    tr.dataset.x = String(v.x);
    tr.dataset.y = String(v.y);
    tr.dataset.z = String(v.z);
    rows.push(tr);
  }
  body.replaceChildren(...rows);
  table.dataset.count = String(m.vehicles.length);
  table.dataset.simTime = String(m.t);
}

function onPairs(m) {
  for (const p of m.pairs) {
    let series = state.pairs.get(p.follower);
    if (!series) state.pairs.set(p.follower, series = []);
    series.push([m.t, p.error_m]);
    if (series.length > ERROR_POINTS) series.splice(0, series.length - ERROR_POINTS);
  }
}

function onFrame(f) {
  state.frames.push(f);
  if (state.frames.length > MAX_FRAMES) state.frames.splice(0, state.frames.length - MAX_FRAMES);
}

function addEvent(e) {
  state.events.push(e);
  if (state.events.length > MAX_EVENTS) state.events.splice(0, state.events.length - MAX_EVENTS);
  state.dirtyEvents = true;
}

function onPlayback(p) {
  const first = state.playback === null;
  state.playback = p;
  state.t = p.t;
  const seek = el("seek");
  seek.min = String(p.t_start);
  seek.max = String(p.t_end);
  if (first || !seek.matches(":active")) seek.value = String(p.t);
  el("playhead").textContent = `t = ${p.t.toFixed(1)} / ${p.t_end.toFixed(1)} s`;
  el("play").textContent = p.playing ? "pause" : (p.ended ? "replay" : "play");
  const speed = el("speed");
  if (document.activeElement !== speed &&
      [...speed.options].some((o) => Number(o.value) === p.speed)) {
    speed.value = String(p.speed);
  }
}

function playback(action, extra) {
  if (state.ws && state.ws.readyState === WebSocket.OPEN) {
    state.ws.send(JSON.stringify(Object.assign({op: "auvsim.playback", action}, extra || {})));
  }
}

function resetForSeek() {
  state.vehicles.clear();
  state.pairs.clear();
  state.frames = [];
  state.events = [];
  state.dirtyEvents = true;
}

el("play").addEventListener("click", () => {
  playback(state.playback && state.playback.playing ? "pause" : "play",
           {speed: Number(el("speed").value)});
});
el("speed").addEventListener("change", () => playback("speed", {speed: Number(el("speed").value)}));
el("seek").addEventListener("change", () => {
  resetForSeek();
  playback("seek", {t: Number(el("seek").value)});
});

// --- drawing --------------------------------------------------------------------------------

function canvas2d(id) {
  const c = el(id);
  const ratio = window.devicePixelRatio || 1;
  const w = c.clientWidth, h = c.clientHeight;
  if (c.width !== Math.round(w * ratio) || c.height !== Math.round(h * ratio)) {
    c.width = Math.round(w * ratio);
    c.height = Math.round(h * ratio);
  }
  const g = c.getContext("2d");
  g.setTransform(ratio, 0, 0, ratio, 0, 0);
  g.clearRect(0, 0, w, h);
  return {g, w, h};
}

function ageColor(age) {
  if (age === null || age === undefined) return "#999";
  if (age < 0.5) return "#1bbf33";
  if (age < 2) return "#d9cc1a";
  if (age < 5) return "#f2801a";
  return "#e61a1a";
}

function drawTop() {
  const {g, w, h} = canvas2d("topview");
  if (state.vehicles.size === 0) {
    g.fillStyle = "#8c99a6";
    g.fillText("no vehicle yet", 12, 20);
    return;
  }
  // Fit the vehicles and their desired positions (east right, north up), equal scales.
  let xmin = Infinity, xmax = -Infinity, ymin = Infinity, ymax = -Infinity;
  for (const {v} of state.vehicles.values()) {
    for (const [x, y] of [[v.x, v.y], [v.xd, v.yd]]) {
      xmin = Math.min(xmin, x); xmax = Math.max(xmax, x);
      ymin = Math.min(ymin, y); ymax = Math.max(ymax, y);
    }
  }
  const margin = 6;
  const span = Math.max(xmax - xmin, ymax - ymin, 10) + 2 * margin;
  const scale = Math.min(w, h) / span;
  const cx = (xmin + xmax) / 2, cy = (ymin + ymax) / 2;
  const sx = (y) => w / 2 + (y - cy) * scale;  // east -> right
  const sy = (x) => h / 2 - (x - cx) * scale;  // north -> up
  const many = state.vehicles.size > 30;
  g.lineWidth = 1;
  for (const {v, trail} of state.vehicles.values()) {
    g.strokeStyle = v.leader === 0 ? "rgba(217,38,38,0.35)" : "rgba(38,102,230,0.35)";
    g.beginPath();
    trail.forEach(([x, y], i) => (i ? g.lineTo(sx(y), sy(x)) : g.moveTo(sx(y), sy(x))));
    g.stroke();
  }
  g.lineWidth = 2;
  for (const {v} of state.vehicles.values()) {
    const l = state.vehicles.get(v.leader);
    if (!l) continue;
    g.strokeStyle = ageColor(v.info_age_s);
    g.beginPath();
    g.moveTo(sx(l.v.y), sy(l.v.x));
    g.lineTo(sx(v.y), sy(v.x));
    g.stroke();
  }
  const r = many ? 3 : 6;
  for (const {v} of state.vehicles.values()) {
    g.strokeStyle = "#33b34d";
    g.lineWidth = 1.5;
    g.strokeRect(sx(v.yd) - r, sy(v.xd) - r, 2 * r, 2 * r);
    g.strokeStyle = "#f29a1a";
    g.beginPath();
    g.moveTo(sx(v.ye) - r / 2, sy(v.xe)); g.lineTo(sx(v.ye) + r / 2, sy(v.xe));
    g.moveTo(sx(v.ye), sy(v.xe) - r / 2); g.lineTo(sx(v.ye), sy(v.xe) + r / 2);
    g.stroke();
    g.fillStyle = v.leader === 0 ? "#d92626" : "#2666e6";
    g.beginPath();
    g.arc(sx(v.y), sy(v.x), r, 0, 2 * Math.PI);
    g.fill();
    // Heading: psi from north, clockwise (NED).
    g.strokeStyle = "#fff";
    g.beginPath();
    g.moveTo(sx(v.y), sy(v.x));
    g.lineTo(sx(v.y) + 2 * r * Math.sin(v.psi), sy(v.x) - 2 * r * Math.cos(v.psi));
    g.stroke();
    if (!many) {
      g.fillStyle = "#dde3ea";
      g.fillText(String(v.id), sx(v.y) + r + 2, sy(v.x) - r);
    }
  }
  // Scale bar.
  const metres = [1, 2, 5, 10, 20, 50, 100, 200, 500, 1000].find((m) => m * scale > 60) || 1000;
  g.strokeStyle = "#dde3ea";
  g.fillStyle = "#dde3ea";
  g.beginPath();
  g.moveTo(12, h - 14); g.lineTo(12 + metres * scale, h - 14);
  g.stroke();
  g.fillText(`${metres} m`, 12, h - 20);
}

function axes(g, w, h, pad, t0, t1, ymax, ylabel) {
  g.strokeStyle = "#3a4654";
  g.fillStyle = "#8c99a6";
  g.lineWidth = 1;
  g.strokeRect(pad.l, pad.t, w - pad.l - pad.r, h - pad.t - pad.b);
  for (let i = 0; i <= 4; i++) {
    const y = pad.t + (h - pad.t - pad.b) * (1 - i / 4);
    g.fillText(ylabel(ymax * i / 4), 4, y + 4);
  }
  g.fillText(`${t0.toFixed(0)} s`, pad.l, h - 4);
  g.fillText(`${t1.toFixed(0)} s`, w - pad.r - 40, h - 4);
}

function drawErrors() {
  const {g, w, h} = canvas2d("errors");
  const pad = {l: 44, r: 8, t: 8, b: 18};
  const t1 = Math.max(state.t, ERROR_WINDOW_S), t0 = t1 - ERROR_WINDOW_S;
  let series = [...state.pairs.entries()].sort((a, b) => a[0] - b[0]);
  let names = series.map(([id]) => `${id}`);
  if (series.length > MANY) {  // envelope: max, median, min over the pairs at each tick
    const byT = new Map();
    for (const [, s] of series) for (const [t, e] of s) (byT.get(t) || byT.set(t, []).get(t)).push(e);
    const ts = [...byT.keys()].sort((a, b) => a - b);
    const pick = (f) => ts.map((t) => { const v = byT.get(t).sort((a, b) => a - b); return [t, f(v)]; });
    series = [["max", pick((v) => v[v.length - 1])], ["median", pick((v) => v[v.length >> 1])],
              ["min", pick((v) => v[0])]];
    names = series.map(([n]) => n);
  }
  let ymax = 0.5;
  for (const [, s] of series) for (const [t, e] of s) if (t >= t0) ymax = Math.max(ymax, e);
  ymax *= 1.1;
  axes(g, w, h, pad, t0, t1, ymax, (v) => v.toFixed(2));
  const px = (t) => pad.l + (t - t0) / (t1 - t0) * (w - pad.l - pad.r);
  const py = (e) => pad.t + (1 - e / ymax) * (h - pad.t - pad.b);
  const colours = ["#4e9cff", "#ff7b54", "#55d68a", "#e8c547", "#c77dff", "#4dd0e1", "#ff5c8a",
                   "#a3e635", "#f59e0b", "#94a3b8", "#f472b6", "#22d3ee"];
  series.forEach(([, s], i) => {
    g.strokeStyle = colours[i % colours.length];
    g.lineWidth = 1.5;
    g.beginPath();
    let started = false;
    for (const [t, e] of s) {
      if (t < t0) continue;
      if (started) g.lineTo(px(t), py(e)); else { g.moveTo(px(t), py(e)); started = true; }
    }
    g.stroke();
  });
  const legend = series.map(([key], i) =>
      `<span><i class="bar" style="background:${colours[i % colours.length]}"></i>` +
      (series.length > MANY || typeof key === "string" ? key : `follower ${names[i]}`) + "</span>");
  const box = el("errors-legend");
  const html = legend.join("");
  if (box.innerHTML !== html) box.innerHTML = html;
}

function drawMedium() {
  const {g, w, h} = canvas2d("timeline");
  const note = el("medium-note");
  if (state.frames.length === 0) {
    note.textContent = "No frames: the run is not on a shared medium, or it has no --event-log " +
                       "(the per-frame outcomes come from the emulator's event log).";
    return;
  }
  note.textContent = "";
  const pad = {l: 44, r: 8, t: 8, b: 18};
  const t1 = Math.max(state.t, MEDIUM_WINDOW_S), t0 = t1 - MEDIUM_WINDOW_S;
  const ids = [...state.vehicles.keys()].sort((a, b) => a - b);
  for (const f of state.frames) if (!ids.includes(f.sender)) ids.push(f.sender);
  const rowH = (h - pad.t - pad.b) / Math.max(ids.length, 1);
  g.strokeStyle = "#3a4654";
  g.strokeRect(pad.l, pad.t, w - pad.l - pad.r, h - pad.t - pad.b);
  g.fillStyle = "#8c99a6";
  if (rowH >= 10) ids.forEach((id, i) => g.fillText(String(id), 8, pad.t + (i + 0.7) * rowH));
  g.fillText(`${t0.toFixed(0)} s`, pad.l, h - 4);
  g.fillText(`${t1.toFixed(0)} s`, w - pad.r - 40, h - 4);
  const px = (t) => pad.l + (t - t0) / (t1 - t0) * (w - pad.l - pad.r);
  for (const f of state.frames) {
    const end = f.t_start + f.airtime_s;
    if (end < t0 || f.t_start > t1) continue;
    const outcomes = f.receivers.map((r) => r.outcome);
    const lost = outcomes.filter((o) => !["delivered", "overheard", "out_of_range"].includes(o));
    g.fillStyle = outcomes.includes("collision") ? "#e61a1a" : (lost.length ? "#f2801a" : "#1bbf33");
    const row = ids.indexOf(f.sender);
    const x0 = Math.max(px(f.t_start), pad.l);
    g.fillRect(x0, pad.t + row * rowH + 1, Math.max(px(end) - x0, 1.5), Math.max(rowH - 2, 1));
  }
}

function drawEvents() {
  if (!state.dirtyEvents) return;
  state.dirtyEvents = false;
  const body = el("events").tBodies[0];
  const rows = [];
  for (let i = state.events.length - 1; i >= 0; i--) {
    const e = state.events[i];
    const tr = document.createElement("tr");
    if (e.level >= 4) tr.className = "error"; else if (e.level === 3) tr.className = "warn";
    for (const text of [e.t.toFixed(2), e.name, e.message]) {
      const td = document.createElement("td");
      td.textContent = text;
      tr.appendChild(td);
    }
    rows.push(tr);
  }
  body.replaceChildren(...rows);
}

function drawStatus() {
  const s = state.status;
  if (!s) return;
  const m = (v, d = 3) => (v === null || v === undefined ? "-" : v.toFixed(d));
  const pct = (v) => (v === null || v === undefined ? "-" : (100 * v).toFixed(2) + " %");
  let text = `${s.scenario}  t = ${state.t.toFixed(1)} / ${s.duration_s.toFixed(0)} s` +
             `  leader error ${m(s.leader_error_m)} m  worst pair ${m(s.worst_pair_m)} m` +
             (s.worst_pair_follower ? ` (${s.worst_pair_follower})` : "") +
             `  delivery ${pct(s.delivery_ratio)}  misses ${pct(s.miss_rate)}` +
             (s.slowest_id ? ` (slowest ${s.slowest_id}: ${pct(s.slowest_miss_rate)})` : "") +
             `  vehicles ${s.reporting}/${s.vehicles}`;
  if (s.silent.length) text += `  SILENT: ${s.silent.join(", ")}`;
  el("status").textContent = text;
}

function render() {
  try {
    drawTop();
    drawErrors();
    drawMedium();
    drawEvents();
    drawStatus();
  } catch (err) {
    console.error(err);
  }
}

setInterval(render, 100);
connect();
