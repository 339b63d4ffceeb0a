// The explorer page: edits a robot dictionary and a trajectory, asks the server, draws.
// Everything is computed on the server (POST /api/explore); this script only collects the
// inputs, shows the answer (plotly plots, a canvas animation) and the server's messages.
"use strict";

const explorer = {
  robot: null,        // the robot-file dictionary being edited
  answer: null,       // the last good answer
  requests: 0,        // requests sent
  answers: 0,         // answers shown (good or error)
  frame: 0,
  playing: false,
};
window.explorer = explorer;

const $ = (id) => document.getElementById(id);
const COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"];

function setStatus(text) { $("status").textContent = text; }

function showErrors(lines) {
  const box = $("errors");
  if (!lines || lines.length === 0) { box.hidden = true; box.textContent = ""; return; }
  box.hidden = false;
  box.textContent = lines.join("\n");
}

async function getJSON(url) {
  const r = await fetch(url);
  const data = await r.json();
  if (!r.ok) throw new Error((data.errors || [r.statusText]).join("\n"));
  return data;
}

// -- inputs ------------------------------------------------------------------------------

function wheelTable() {
  const body = $("wheels").querySelector("tbody");
  body.textContent = "";
  explorer.robot.wheels.forEach((w, i) => {
    const tr = document.createElement("tr");
    const name = document.createElement("td");
    name.textContent = `${i + 1}`;
    name.title = w.name || "";
    tr.appendChild(name);
    for (const key of ["x_m", "y_m", "radius_m", "roller_angle_deg"]) {
      const td = document.createElement("td");
      const input = document.createElement("input");
      input.value = String(w[key]);
      input.dataset.wheel = String(i);
      input.dataset.key = key;
      input.id = `wheel-${i + 1}-${key}`;
      input.spellcheck = false;
      input.addEventListener("input", schedule);
      td.appendChild(input);
      tr.appendChild(td);
    }
    body.appendChild(tr);
  });
}

// A number typed in a field goes to the server as a number; anything else as the text
// typed, so that the server's message shows what was received.
function fieldValue(text) {
  const trimmed = text.trim();
  if (trimmed !== "" && /^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$/.test(trimmed)) {
    return Number(trimmed);
  }
  return text;
}

function request() {
  const robot = JSON.parse(JSON.stringify(explorer.robot));
  document.querySelectorAll("#wheels input").forEach((input) => {
    robot.wheels[Number(input.dataset.wheel)][input.dataset.key] = fieldValue(input.value);
  });
  return {
    robot,
    trajectory: { x: $("traj-x").value, y: $("traj-y").value, psi: $("traj-psi").value },
    t_end_s: fieldValue($("t-end").value),
    dt_s: fieldValue($("dt").value),
  };
}

let timer = null;
function schedule() {
  clearTimeout(timer);
  timer = setTimeout(update, 250);
}

let latest = 0;
async function update() {
  const id = ++latest;
  explorer.requests += 1;
  setStatus("computing…");
  let r, data;
  try {
    r = await fetch("/api/explore", {
      method: "POST",
      headers: { "Content-Type": "application/json" },
      body: JSON.stringify(request()),
    });
    data = await r.json();
  } catch (err) {
    if (id !== latest) return;
    explorer.answers += 1;
    showErrors([`no answer from the server: ${err}`]);
    setStatus("error");
    return;
  }
  if (id !== latest) return;  // a newer request is on its way
  explorer.answers += 1;
  if (!r.ok) {
    showErrors(data.errors || [`HTTP ${r.status}`]);
    setStatus(`error (HTTP ${r.status}); the plots show the last valid input`);
    return;
  }
  showErrors([]);
  explorer.answer = data;
  $("notes").textContent = data.notes.join("; ");
  draw(data);
  const s = data.summary;
  setStatus(
    `peak wheel rate ${s.peak_wheel_rate_rad_s.toFixed(3)} rad/s` +
    (s.peak_torque_Nm !== undefined ? `, peak torque ${s.peak_torque_Nm.toPrecision(4)} N·m` : "") +
    (s.peak_voltage_V !== undefined ? `, peak voltage ${s.peak_voltage_V.toPrecision(4)} V` : "") +
    ` (${(1000 * data.elapsed_s).toFixed(1)} ms)`
  );
}

// -- plots -------------------------------------------------------------------------------

function plot(id, title, unit, series, t) {
  const el = $(id);
  const traces = series.map((values, i) => ({
    x: t, y: values, type: "scatter", mode: "lines", name: `wheel ${i + 1}`,
    line: { color: COLORS[i % COLORS.length] },
  }));
  const layout = {
    title: { text: title }, margin: { l: 60, r: 10, t: 40, b: 40 },
    xaxis: { title: { text: "t [s]" } }, yaxis: { title: { text: unit } },
    legend: { orientation: "h" },
  };
  Plotly.react(el, traces, layout, { responsive: true, displaylogo: false });
  el.dataset.revision = String(Number(el.dataset.revision) + 1);
}

function draw(data) {
  plot("plot-rates", "Wheel rates φ̇ᵢ (inverse kinematics)", "rad/s", data.wheel_rates, data.t);
  if (data.torques) {
    plot("plot-torques", "Wheel torques Mᵢ (minimum Σ M²)", "N·m", data.torques, data.t);
  } else {
    Plotly.purge($("plot-torques"));
    $("plot-torques").textContent = "no torques: " + data.notes.join("; ");
  }
  const scrub = $("anim-scrub");
  scrub.max = String(data.t.length - 1);
  explorer.frame = Math.min(explorer.frame, data.t.length - 1);
  scrub.value = String(explorer.frame);
  render();
}

// -- animation ---------------------------------------------------------------------------

function render() {
  const data = explorer.answer;
  const canvas = $("anim-canvas");
  const ctx = canvas.getContext("2d");
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  if (!data) return;
  const k = explorer.frame;
  const xs = data.pose.x, ys = data.pose.y;
  const wheels = data.robot.wheels;
  const reach = Math.max(...wheels.map((w) => Math.hypot(w.x_m, w.y_m) + w.radius_m));
  const xmin = Math.min(...xs) - reach, xmax = Math.max(...xs) + reach;
  const ymin = Math.min(...ys) - reach, ymax = Math.max(...ys) + reach;
  const scale = 0.9 * Math.min(canvas.width / (xmax - xmin), canvas.height / (ymax - ymin));
  const cx = (xmin + xmax) / 2, cy = (ymin + ymax) / 2;
  const px = (x) => canvas.width / 2 + (x - cx) * scale;
  const py = (y) => canvas.height / 2 - (y - cy) * scale;  // y up

  ctx.strokeStyle = "#99a"; ctx.lineWidth = 1; ctx.beginPath();
  xs.forEach((x, i) => (i ? ctx.lineTo(px(x), py(ys[i])) : ctx.moveTo(px(x), py(ys[i]))));
  ctx.stroke();

  const psi = data.pose.psi[k], c = Math.cos(psi), s = Math.sin(psi);
  const world = (bx, by) => [xs[k] + c * bx - s * by, ys[k] + s * bx + c * by];
  // Chassis: the box around the wheel centres.
  const bx = wheels.map((w) => w.x_m), by = wheels.map((w) => w.y_m);
  const corners = [[Math.max(...bx), Math.max(...by)], [Math.min(...bx), Math.max(...by)],
                   [Math.min(...bx), Math.min(...by)], [Math.max(...bx), Math.min(...by)]];
  ctx.fillStyle = "rgba(60, 90, 160, 0.12)"; ctx.strokeStyle = "#3c5aa0"; ctx.lineWidth = 2;
  ctx.beginPath();
  corners.forEach(([a, b], i) => {
    const [wx, wy] = world(a, b);
    i ? ctx.lineTo(px(wx), py(wy)) : ctx.moveTo(px(wx), py(wy));
  });
  ctx.closePath(); ctx.fill(); ctx.stroke();
  // Heading mark.
  const [hx, hy] = world(Math.max(...bx), 0);
  ctx.beginPath(); ctx.moveTo(px(xs[k]), py(ys[k])); ctx.lineTo(px(hx), py(hy)); ctx.stroke();

  const peak = Math.max(1e-12, ...data.wheel_rates.map((r) => Math.max(...r.map(Math.abs))));
  wheels.forEach((w, i) => {
    const h = ((w.heading_deg || 0) * Math.PI) / 180;
    const ex = [Math.cos(h), Math.sin(h)], ey = [-Math.sin(h), Math.cos(h)];  // rolling, axle
    // At least a few pixels, so that the wheels of a small robot on a long path show.
    const R = Math.max(w.radius_m, 6 / scale), half = Math.max(0.35 * w.radius_m, 3 / scale);
    const pt = (a, b) => world(w.x_m + a * ex[0] + b * ey[0], w.y_m + a * ex[1] + b * ey[1]);
    ctx.fillStyle = "#445"; ctx.beginPath();
    [[R, half], [-R, half], [-R, -half], [R, -half]].forEach(([a, b], j) => {
      const [wx, wy] = pt(a, b);
      j ? ctx.lineTo(px(wx), py(wy)) : ctx.moveTo(px(wx), py(wy));
    });
    ctx.closePath(); ctx.fill();
    // Roller direction: the axis of the roller in ground contact, at δ from the axle,
    // s = sin δ · e1 − cos δ · e2 (docs/conventions.md; mecanum.plotting.robot_outline).
    const d = (w.roller_angle_deg * Math.PI) / 180;
    const ra = Math.sin(d), rb = -Math.cos(d);  // s in (rolling e1, axle e2) axes
    const L = 0.9 * Math.min(R / Math.max(Math.abs(ra), 1e-9), half / Math.max(Math.abs(rb), 1e-9));
    const [r0x, r0y] = pt(-L * ra, -L * rb);
    const [r1x, r1y] = pt(L * ra, L * rb);
    ctx.strokeStyle = "#eee"; ctx.lineWidth = 1.5;
    ctx.beginPath(); ctx.moveTo(px(r0x), py(r0y)); ctx.lineTo(px(r1x), py(r1y)); ctx.stroke();
    // Wheel-rate arrow along the rolling direction, length by |rate| / peak.
    const rate = data.wheel_rates[i][k];
    const len = (2.5 * R * rate) / peak;
    const [ax, ay] = pt(0, 0), [bx2, by2] = pt(len, 0);
    ctx.strokeStyle = COLORS[i % COLORS.length]; ctx.lineWidth = 3;
    ctx.beginPath(); ctx.moveTo(px(ax), py(ay)); ctx.lineTo(px(bx2), py(by2)); ctx.stroke();
  });
  $("anim-time").textContent = `t = ${data.t[k].toFixed(3)} s`;
}

let last = null;
function tick(now) {
  if (!explorer.playing || !explorer.answer) return;
  const t = explorer.answer.t;
  if (last !== null) {
    // Real time: advance by the frames that fit the elapsed wall time.
    const dt = t.length > 1 ? t[1] - t[0] : 1;
    const steps = Math.max(1, Math.round((now - last) / 1000 / dt));
    explorer.frame = (explorer.frame + steps) % t.length;
    $("anim-scrub").value = String(explorer.frame);
    render();
  }
  last = now;
  requestAnimationFrame(tick);
}

function togglePlay() {
  explorer.playing = !explorer.playing;
  $("anim-play").textContent = explorer.playing ? "pause" : "play";
  last = null;
  if (explorer.playing) requestAnimationFrame(tick);
}

// -- start -------------------------------------------------------------------------------

async function choosePreset(name) {
  explorer.robot = await getJSON(`/api/preset?name=${encodeURIComponent(name)}`);
  wheelTable();
  await update();
}

async function start() {
  const { presets } = await getJSON("/api/presets");
  const select = $("preset");
  presets.forEach((p) => {
    const o = document.createElement("option");
    o.value = p; o.textContent = p;
    select.appendChild(o);
  });
  select.addEventListener("change", () => choosePreset(select.value));
  for (const id of ["traj-x", "traj-y", "traj-psi", "t-end", "dt"]) {
    $(id).addEventListener("input", schedule);
  }
  $("anim-play").addEventListener("click", togglePlay);
  $("anim-scrub").addEventListener("input", (e) => {
    explorer.frame = Number(e.target.value);
    render();
  });
  await choosePreset(presets[0]);
}

start().catch((err) => { showErrors([String(err)]); setStatus("error"); });
