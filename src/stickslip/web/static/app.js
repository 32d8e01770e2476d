// The stickslip workbench page: a form over the server's JSON API (stickslip/web/app.py).
"use strict";

const state = { session: null, signals: {}, runs: [], limits: {}, checkTimer: null, checkSeq: 0 };
const $ = (id) => document.getElementById(id);
const POLL_MS = 150;
const DRIVE_COMMON = ["frequency", "amplitude", "dead_time", "direction"];
const DRIVE_UNITS = { frequency: "Hz", amplitude: "V", dead_time: "s", direction: "±1" };
const SUMMARY = [  // metric, label, display unit, scale from SI
  ["mean_speed", "mean speed", "mm/s", 1e3],
  ["step_size", "step size", "µm", 1e6],
  ["free_oscillation_frequency", "free oscillation", "Hz", 1],
  ["peak_current", "peak current", "mA", 1e3],
  ["steady_from_period", "steady from period", "", 1],
];

async function api(path, body, method = "POST") {
  const options = method === "POST"
    ? { method, headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) }
    : { method };
  let response;
  try {
    response = await fetch(path, options);
  } catch (error) {
    return { ok: false, data: { error: "the server does not answer (" + error.message + ")" } };
  }
  let data;
  try { data = await response.json(); } catch (error) {
    data = { error: "unexpected answer from the server (HTTP " + response.status + ")" };
  }
  return { ok: response.ok, data };
}

function setStatus(text) { $("status").textContent = text; }
function cssId(path) { return path.replace(/[^A-Za-z0-9_-]/g, "_"); }

// -- the motor form -------------------------------------------------------------------------
function renderForm(form) {
  const host = $("motor-form");
  host.innerHTML = "";
  const sections = new Map();
  for (const field of form.fields) {
    const section = field.section || "motor";
    if (!sections.has(section)) {
      const set = document.createElement("fieldset");
      const legend = document.createElement("legend");
      legend.textContent = "[" + section + "]";
      set.appendChild(legend);
      host.appendChild(set);
      sections.set(section, set);
    }
    sections.get(section).appendChild(fieldRow(field.path, field.key, field.value,
                                               field.unit, field.source, "motor"));
  }
  renderDrive(form.drive);
  clearErrors();
  if (form.error) showError(form.error, $("form-error"));
}

function fieldRow(path, key, value, unit, source, kind) {
  const row = document.createElement("div");
  row.className = "field";
  const label = document.createElement("label");
  label.textContent = key;
  label.htmlFor = "f-" + cssId(path);
  if (source) label.title = "source: " + source;
  const input = document.createElement("input");
  input.id = "f-" + cssId(path);
  input.value = value;
  input.dataset.path = path;
  input.dataset.kind = kind;
  input.addEventListener("input", scheduleCheck);
  const units = document.createElement("span");
  units.className = "unit";
  units.textContent = unit === null || unit === undefined ? "" : (unit === "" ? "–" : unit);
  const error = document.createElement("div");
  error.className = "error";
  error.id = "e-" + cssId(path);
  row.append(label, input, units, error);
  return row;
}

function renderDrive(drive) {
  const host = $("drive-form");
  host.innerHTML = "";
  const row = document.createElement("div");
  row.className = "field";
  const label = document.createElement("label");
  label.textContent = "signal";
  label.htmlFor = "f-drive_signal";
  const select = document.createElement("select");
  select.id = "f-drive_signal";
  select.dataset.path = "drive.signal";
  for (const name of Object.keys(state.signals).sort()) {
    const option = document.createElement("option");
    option.value = option.textContent = name;
    select.appendChild(option);
  }
  select.value = drive.signal;
  select.addEventListener("change", () => {
    const current = collectDrive();
    const next = { signal: select.value };
    for (const key of DRIVE_COMMON) if (key in current) next[key] = current[key];
    for (const [key, value] of Object.entries(state.signals[select.value] || {})) next[key] = value;
    renderDrive(next);
    scheduleCheck();
  });
  const error = document.createElement("div");
  error.className = "error";
  error.id = "e-drive_signal";
  row.append(label, select, document.createElement("span"), error);
  host.appendChild(row);
  const keys = [...DRIVE_COMMON, ...Object.keys(state.signals[drive.signal] || {})];
  for (const key of keys) {
    const value = key in drive ? drive[key] : (key === "direction" ? "1" : "");
    const unit = DRIVE_UNITS[key] || (key === "phases" ? "rad" : "–");
    host.appendChild(fieldRow("drive." + key, key, value, unit, "", "drive"));
  }
  for (const key of Object.keys(drive)) {  // keys the registry does not list (kept as given)
    if (key !== "signal" && !keys.includes(key)) {
      host.appendChild(fieldRow("drive." + key, key, drive[key], "", "", "drive"));
    }
  }
}

function collectFields() {
  const values = {};
  for (const input of $("motor-form").querySelectorAll("input")) values[input.dataset.path] = input.value;
  return values;
}

function collectDrive() {
  const values = {};
  for (const input of $("drive-form").querySelectorAll("input, select")) {
    values[input.dataset.path.slice("drive.".length)] = input.value;
  }
  return values;
}

function motorRequest(extra = {}) {
  return { session: state.session, fields: collectFields(), drive: collectDrive(), ...extra };
}

function clearErrors() {
  for (const element of document.querySelectorAll(".error")) element.textContent = "";
  for (const element of document.querySelectorAll(".invalid")) element.classList.remove("invalid");
}

// An error {error|message, field}: beside its field when it names one, else in `fallback`.
function showError(error, fallback) {
  const message = error.error || error.message || "error";
  const field = error.field;
  if (field) {
    const box = $("e-" + cssId(field));
    const input = $("f-" + cssId(field));
    if (box) {
      box.textContent = message;
      if (input) input.classList.add("invalid");
      return;
    }
  }
  fallback.textContent = message;
}

function scheduleCheck() {
  clearTimeout(state.checkTimer);
  state.checkTimer = setTimeout(check, 250);
}

async function check() {
  const sequence = ++state.checkSeq;
  const { ok, data } = await api("/api/check", motorRequest());
  if (sequence !== state.checkSeq) return;  // a newer edit is being checked
  clearErrors();
  if (!ok) {
    showError(data, data.field && data.field.startsWith("drive.") ? $("drive-error") : $("form-error"));
    if (data.field && data.field.startsWith("drive.")) return;
    const signal = await api("/api/signal", { session: state.session, drive: collectDrive() });
    if (signal.ok) plotSignal(signal.data);
    return;
  }
  plotSignal(data.signal);
}

// -- plots ----------------------------------------------------------------------------------
const LAYOUT = { margin: { l: 60, r: 15, t: 30, b: 45 },
                 legend: { orientation: "h", x: 0, y: 1.0, yanchor: "bottom", xanchor: "left" } };
const CONFIG = { responsive: true, displaylogo: false,
                 toImageButtonOptions: { format: "png", filename: "stickslip" } };

function plotSignal(signal) {
  const ms = signal.time.map((t) => t * 1e3);
  Plotly.react("signal-plot", [{ x: ms, y: signal.voltage, mode: "lines", name: signal.name }],
    { ...LAYOUT, title: { text: signal.name + ": two periods", font: { size: 12 } },
      xaxis: { title: { text: "time [ms]" } }, yaxis: { title: { text: "voltage [V]" } } }, CONFIG);
  Plotly.react("spectrum-plot", [{ x: signal.harmonic_frequency, y: signal.harmonic_amplitude,
    type: "bar", name: "|c_n|" }],
    { ...LAYOUT, title: { text: "spectrum (Eq.6.8–6.9)", font: { size: 12 } },
      xaxis: { title: { text: "frequency [Hz]" } }, yaxis: { title: { text: "amplitude [V]" } } }, CONFIG);
}

function displacementTraces(run, suffix = "") {
  const ms = run.time.map((t) => t * 1e3);
  return [
    { x: ms, y: run.oscillating_displacement.map((x) => x * 1e6), mode: "lines",
      name: "oscillating mass" + suffix },
    { x: ms, y: run.moving_displacement.map((x) => x * 1e6), mode: "lines",
      name: "moving mass" + suffix },
  ];
}

function plotRun(run) {
  Plotly.react("displacement-plot", displacementTraces(run),
    { ...LAYOUT, title: { text: run.label, font: { size: 13 } },
      xaxis: { title: { text: "time [ms]" } }, yaxis: { title: { text: "displacement [µm]" } } }, CONFIG);
}

function formatted(value, scale) {
  if (value === null || value === undefined) return "—";
  if (typeof value === "boolean") return value ? "yes" : "no";
  if (Number.isInteger(value) && scale === 1) return String(value);
  return (value * scale).toPrecision(4);
}

function showSummary(run) {
  const table = $("summary");
  table.innerHTML = "";
  for (const [key, label, unit, scale] of SUMMARY) {
    const row = table.insertRow();
    row.insertCell().textContent = label;
    const cell = row.insertCell();
    cell.id = "m-" + key;
    cell.dataset.value = run.metrics[key] === null ? "" : String(run.metrics[key]);
    cell.textContent = formatted(run.metrics[key], scale);
    row.insertCell().textContent = unit;
  }
  const links = $("downloads");
  links.innerHTML = "download:";
  for (const what of ["motor.toml", "result.nc", "displacements.png"]) {
    const link = document.createElement("a");
    link.href = "/api/download/" + what + "?session=" + encodeURIComponent(state.session) +
      "&run=" + encodeURIComponent(run.run);
    link.textContent = what;
    link.id = "download-" + what.replace(".", "-");
    links.appendChild(link);
  }
}

// -- jobs -----------------------------------------------------------------------------------
async function follow(job, bar) {
  while (job.status === "queued" || job.status === "running") {
    await new Promise((resolve) => setTimeout(resolve, POLL_MS));
    const { ok, data } = await api("/api/job?session=" + encodeURIComponent(state.session) +
      "&job=" + encodeURIComponent(job.id), null, "GET");
    if (!ok) return { status: "error", message: data.error };
    job = data;
    if (bar) bar.value = job.progress;
  }
  return job;
}

async function startJob(path, body, bar, errorBox, button) {
  errorBox.textContent = "";
  if (button) button.disabled = true;
  try {
    const { ok, data } = await api(path, body);
    if (!ok) {
      clearErrors();
      showError(data, errorBox);
      return null;
    }
    if (bar) bar.value = 0;
    const job = await follow(data, bar);
    if (job.status !== "done") {
      errorBox.textContent = job.message || "failed";
      return null;
    }
    return job.result;
  } finally {
    if (button) button.disabled = false;
  }
}

async function run() {
  setStatus("running…");
  const label = $("run-label").value.trim() || undefined;
  const result = await startJob("/api/run", motorRequest({ periods: $("periods").value, label }),
                                $("run-progress"), $("run-error"), $("run"));
  if (!result) { setStatus("ready"); return; }
  result.label = "#" + (state.runs.length + 1) + " " + result.label + ", F_N = " +
    result.normal_force.toPrecision(3) + " N, " + result.signal + " " +
    result.amplitude.toPrecision(3) + " V";
  state.runs.push(result);
  if (state.runs.length > (state.limits.runs || 12)) state.runs.shift();
  plotRun(result);
  showSummary(result);
  updateCompare();
  setStatus("ready: " + state.runs.length + " run(s)");
}

async function experiment(kind) {
  const result = await startJob("/api/experiment", motorRequest({ kind }), $("more-progress"),
                                $("more-error"), $(kind));
  if (!result) return;
  const note = $("more-summary");
  if (kind === "loadcurve") {
    Plotly.react("more-plot", [{ x: result.force, y: result.speed.map((v) => v * 1e3),
      mode: "lines", name: "speed" }, { x: result.force,
      y: result.power.map((p) => p * 1e3), mode: "lines", name: "power [mW]", yaxis: "y2" }],
      { ...LAYOUT, margin: { ...LAYOUT.margin, r: 60 }, title: { text: "load curve, hanging mode (Fig.2.15, Fig.6.12)" },
        xaxis: { title: { text: "force [N]" } }, yaxis: { title: { text: "speed [mm/s]" } },
        yaxis2: { title: { text: "power [mW]" }, overlaying: "y", side: "right" } }, CONFIG);
    note.textContent = "blocked force " + formatted(result.blocked_force, 1) +
      " N, no-load speed " + formatted(result.no_load_speed, 1e3) + " mm/s, max power " +
      formatted(result.max_power, 1e3) + " mW; spring " + formatted(result.spring_stiffness, 1) +
      " N/m, " + result.periods + " periods";
  } else if (kind === "frf") {
    Plotly.react("more-plot", [{ x: result.frequency, y: result.magnitude, mode: "lines",
      name: "|v/V|" }], { ...LAYOUT, title: { text: "FRF, contact stuck (Fig.5.7)" },
      xaxis: { title: { text: "frequency [Hz]" }, type: "log" },
      yaxis: { title: { text: "velocity per volt [m/s/V]" }, type: "log" } }, CONFIG);
    note.textContent = "resonances: " + result.resonances.map((f) => f.toFixed(0)).join(", ") + " Hz";
  } else {
    Plotly.react("more-plot", [{ x: result.frequency, y: result.pressure, type: "bar",
      name: "pressure" }], { ...LAYOUT, title: { text: "sound spectrum" },
      xaxis: { title: { text: "frequency [Hz]" }, type: "log" },
      yaxis: { title: { text: "pressure (" + result.unit + " scale)" }, type: "log" } }, CONFIG);
    note.textContent = "level " + formatted(result.dba, 1) + " " + result.unit +
      ", acoustic fundamental " + formatted(result.acoustic_fundamental, 1) + " Hz";
  }
}

async function speedMap() {
  const result = await startJob("/api/map", motorRequest({
    frequencies: $("map-frequencies").value, voltages: $("map-voltages").value }),
    $("map-progress"), $("map-error"), $("map"));
  if (!result) return;
  const traces = result.frequency.map((f, i) => ({
    x: result.voltage, y: result.mean_speed[i].map((v) => v === null ? null : v * 1e3),
    mode: "lines+markers", name: f.toPrecision(4) + " Hz" }));
  Plotly.react("map-plot", traces, { ...LAYOUT, title: { text: "steady speed (forward)" },
    xaxis: { title: { text: "voltage [V]" } }, yaxis: { title: { text: "speed [mm/s]" } } }, CONFIG);
}

function updateCompare() {
  for (const id of ["compare-a", "compare-b"]) {
    const select = $(id);
    const chosen = select.value;
    select.innerHTML = "";
    state.runs.forEach((run, index) => {
      const option = document.createElement("option");
      option.value = String(index);
      option.textContent = run.label;
      select.appendChild(option);
    });
    if (chosen && Number(chosen) < state.runs.length) select.value = chosen;
  }
  const count = state.runs.length;
  if (count >= 2) { $("compare-a").value = String(count - 2); $("compare-b").value = String(count - 1); }
}

function compare() {
  const a = state.runs[Number($("compare-a").value)];
  const b = state.runs[Number($("compare-b").value)];
  if (!a || !b) return;
  const traces = [...displacementTraces(a, " (A)"), ...displacementTraces(b, " (B)")];
  traces[2].line = { dash: "dot" };
  traces[3].line = { dash: "dot" };
  Plotly.react("compare-plot", traces, { ...LAYOUT, xaxis: { title: { text: "time [ms]" } },
    yaxis: { title: { text: "displacement [µm]" } } }, CONFIG);
  const table = $("compare-table");
  table.innerHTML = "<tr><th></th><th>A</th><th>B</th><th></th></tr>";
  for (const [key, label, unit, scale] of SUMMARY) {
    const row = table.insertRow();
    row.insertCell().textContent = label;
    row.insertCell().textContent = formatted(a.metrics[key], scale);
    row.insertCell().textContent = formatted(b.metrics[key], scale);
    row.insertCell().textContent = unit;
  }
}

// -- motors -----------------------------------------------------------------------------------
async function choosePreset() {
  const { ok, data } = await api("/api/preset", { session: state.session, preset: $("preset").value });
  if (!ok) { showError(data, $("form-error")); return; }
  renderForm(data);
  check();
}

async function upload() {
  const file = $("upload").files[0];
  if (!file) return;
  $("form-error").textContent = "";
  if (file.size > state.limits.upload_bytes) {
    $("form-error").textContent = file.name + ": " + file.size + " bytes, over the limit of " +
      state.limits.upload_bytes + " bytes for a motor file";
    return;
  }
  let response;
  try {
    response = await fetch("/api/upload?session=" + encodeURIComponent(state.session) +
      "&name=" + encodeURIComponent(file.name), { method: "POST", body: file });
  } catch (error) {
    $("form-error").textContent = "the server does not answer (" + error.message + ")";
    return;
  }
  const data = await response.json();
  $("upload").value = "";
  if (!response.ok) { $("form-error").textContent = data.error; return; }
  renderForm(data);
  check();
}

async function start() {
  const { ok, data } = await api("/api/session", {});
  if (!ok) { setStatus("error: " + data.error); return; }
  state.session = data.session;
  state.signals = data.signals;
  state.limits = data.limits;
  for (const name of data.presets) {
    const option = document.createElement("option");
    option.value = option.textContent = name;
    $("preset").appendChild(option);
  }
  const initial = data.fields.find((f) => f.path === "name");
  if (initial && data.presets.includes(initial.value)) $("preset").value = initial.value;
  renderForm(data);
  $("preset").addEventListener("change", choosePreset);
  $("upload").addEventListener("change", upload);
  $("run").addEventListener("click", run);
  for (const kind of ["loadcurve", "frf", "noise"]) $(kind).addEventListener("click", () => experiment(kind));
  $("map").addEventListener("click", speedMap);
  $("compare").addEventListener("click", compare);
  await check();
  setStatus("ready");
}

window.workbench = state;  // for the tests and the curious
start();
