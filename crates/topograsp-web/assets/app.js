// The Grasp Evaluator: the experiment page, progress and the result board. Every action is
// one call of the JSON API (see /api/openapi.json); no framework, no build step.
"use strict";

const $ = (sel, el = document) => el.querySelector(sel);
const $$ = (sel, el = document) => Array.from(el.querySelectorAll(sel));
const esc = (s) => String(s ?? "").replace(/[&<>"']/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" }[c]));
const fmt = (v, d = 4) => (v === null || v === undefined || Number.isNaN(v)) ? "n/a" : Number(v).toFixed(d);

// ---------- API ----------
const TOKEN = (() => {
  const q = new URLSearchParams(location.search).get("token");
  if (q) { sessionStorage.setItem("tg-token", q); }
  return q || sessionStorage.getItem("tg-token") || "";
})();

function withToken(url) {
  if (!TOKEN) return url;
  return url + (url.includes("?") ? "&" : "?") + "token=" + encodeURIComponent(TOKEN);
}

async function api(path, opts = {}) {
  const headers = Object.assign({}, opts.headers || {});
  if (TOKEN) headers["Authorization"] = "Bearer " + TOKEN;
  let body = opts.body;
  if (opts.json !== undefined) { headers["Content-Type"] = "application/json"; body = JSON.stringify(opts.json); }
  const res = await fetch(path, { method: opts.method || (body ? "POST" : "GET"), headers, body });
  const text = await res.text();
  let data = null;
  try { data = text ? JSON.parse(text) : null; } catch (_) { data = text; }
  if (!res.ok) {
    const e = new Error((data && data.detail) || res.statusText);
    e.status = res.status; e.kind = data && data.error; e.detail = data && data.detail;
    throw e;
  }
  return data;
}

const state = { info: null, options: null, learners: [], root: "", run: null, es: null, timer: null };

function rel(p) {
  if (!p) return "";
  const r = state.root;
  if (r && p === r) return ".";
  if (r && p.startsWith(r + "/")) return p.slice(r.length + 1);
  return p;
}

function showMessage(el, text, kind) {
  el.textContent = text || "";
  el.className = "message" + (kind ? " " + kind : "");
}

// ---------- tabs ----------
function showTab(name) {
  $$(".tab").forEach((t) => t.classList.toggle("active", t.dataset.tab === name));
  $$(".page").forEach((p) => p.classList.toggle("hidden", p.id !== "page-" + name));
  if (name === "results") refreshRuns();
  if (name === "grasps" && window.graspPage) window.graspPage.shown();
}

// ---------- folder browser ----------
const browser = { target: null, want: "dir", path: ".", append: false };

async function openBrowser(target, want, append) {
  browser.target = target; browser.want = want; browser.append = append;
  const cur = $("#" + target).value.split(",").pop().trim();
  let start = ".";
  if (cur) start = want === "dir" ? cur : cur.split("/").slice(0, -1).join("/") || ".";
  $("#browser").classList.remove("hidden");
  $("#br-choose").classList.toggle("hidden", want !== "dir");
  try { await browse(start); } catch (_) { await browse("."); }
}

async function browse(path) {
  const d = await api("/api/files?path=" + encodeURIComponent(path));
  browser.path = d.path;
  $("#br-path").textContent = "root/" + (d.path === "." ? "" : d.path);
  $("#br-up").disabled = d.parent === null;
  browser.parent = d.parent;
  const ul = $("#br-list");
  ul.innerHTML = "";
  for (const e of d.entries) {
    const li = document.createElement("li");
    li.innerHTML = `<span>${e.dir ? "📁" : "📄"}</span><span>${esc(e.name)}</span><span class="k">${esc(e.kind)}</span>`;
    li.dataset.path = e.path;
    li.addEventListener("click", () => (e.dir ? browse(e.path) : choose(e.path)));
    if (e.dir) li.addEventListener("dblclick", () => choose(e.path));
    ul.appendChild(li);
  }
  if (!d.entries.length) ul.innerHTML = '<li class="hint">empty folder</li>';
}

function choose(path) {
  const input = $("#" + browser.target);
  if (browser.append && input.value.trim()) input.value = input.value.trim() + "," + path;
  else input.value = path;
  input.dispatchEvent(new Event("change", { bubbles: true }));
  $("#browser").classList.add("hidden");
}

// ---------- learners panel ----------
let learnerSeq = 0;

function addLearner(name, label, params) {
  const info = state.learners.find((l) => l.name === name);
  if (!info) return;
  const id = "l" + (++learnerSeq);
  const box = document.createElement("div");
  box.className = "learner";
  box.dataset.name = name;
  box.id = id;
  const n = info.params.length;
  box.innerHTML = `<div class="learner-head"><span class="title">Configure your learner, ${n} parameter${n === 1 ? "" : "s"}</span>
    <span class="count">${esc(name)}</span>
    <input class="label" placeholder="label (${esc(name)})" title="name in tables and plots">
    <button class="small remove" title="remove this learner">Remove</button></div>
    <div class="summary">${esc(info.summary)}</div><div class="params"></div>`;
  const grid = $(".params", box);
  for (const p of info.params) {
    const f = document.createElement("div");
    f.className = "param";
    f.innerHTML = `<label>${esc(p.name)}<span class="range">${esc(p.range)}</span></label>
      <input data-param="${esc(p.name)}" placeholder="${esc(p.default)}" title="default ${esc(p.default)}">
      <div class="meaning">${esc(p.meaning)} (default ${esc(p.default)})</div><div class="err"></div>`;
    grid.appendChild(f);
  }
  $(".label", box).value = label && label !== name ? label : "";
  for (const [k, v] of params || []) {
    const input = $(`input[data-param="${CSS.escape(k)}"]`, box);
    if (input) input.value = v;
  }
  $(".remove", box).addEventListener("click", () => { box.remove(); formChanged(); });
  let t = null;
  box.addEventListener("input", () => { clearTimeout(t); t = setTimeout(() => checkLearner(box), 250); formChanged(); });
  $("#learners").appendChild(box);
  checkLearner(box);
  formChanged();
}

function learnerParams(box) {
  return $$("input[data-param]", box).filter((i) => i.value.trim() !== "").map((i) => [i.dataset.param, i.value.trim()]);
}

async function checkLearner(box) {
  const r = await api("/api/learners/check", { json: { name: box.dataset.name, params: learnerParams(box) } });
  for (const input of $$("input[data-param]", box)) {
    const err = r.errors[input.dataset.param];
    input.classList.toggle("invalid", !!err);
    input.parentElement.querySelector(".err").textContent = err || "";
  }
  box.classList.toggle("bad", !r.ok);
  return r.ok;
}

// ---------- the form <-> TOML ----------
const mode = () => $("input[name=mode]:checked").value;
const num = (id) => { const v = $("#" + id).value.trim(); return v === "" ? null : Number(v); };
const q = (s) => JSON.stringify(String(s));

function pathFor(p) {
  // Paths are written relative to the root; an experiment file in a sub-folder gets absolute ones.
  p = p.trim();
  const save = $("#save-path").value.trim() || "experiment.toml";
  if (save.includes("/") && !p.startsWith("/")) return state.root + "/" + p;
  return p;
}

function dataToml(m) {
  if (m === "pcd") {
    const cam = ["cam-x", "cam-y", "cam-z"].map((id) => num(id) || 0);
    return `[data]\npositive = ${q(pathFor($("#pcd-positive").value))}\nnegative = ${q(pathFor($("#pcd-negative").value))}\n` +
      `camera = { translation_m = [${cam.join(", ")}], roll_deg = ${num("cam-roll") || 0}, pitch_deg = ${num("cam-pitch") || 0}, yaw_deg = ${num("cam-yaw") || 0} }\n`;
  }
  if (m === "grids") return `[data]\ngrids = ${q(pathFor($("#grids-dir").value))}\n`;
  if (m === "synth" || m === "features") {
    if (m === "features" && state.features_source) return state.features_source;
    if ($("input[name=synth-kind]:checked").value === "folder") return `[data]\ndataset = ${q(pathFor($("#synth-dir").value))}\n`;
    const parts = [`preset = ${q($("#synth-preset").value)}`, `seed = ${num("synth-seed") || 0}`];
    if (num("synth-scenes")) parts.push(`scenes = ${num("synth-scenes")}`);
    if (num("synth-test-scenes")) parts.push(`test_scenes = ${num("synth-test-scenes")}`);
    return `[data]\nsynth = { ${parts.join(", ")} }\n`;
  }
  return "";
}

function buildToml() {
  const m = mode();
  const lines = [];
  lines.push("# Written by the Grasp Evaluator (topograsp serve); `topograsp run` runs it as is.");
  const out = $("#output").value.trim() || "topograsp-out";
  lines.push(`output = ${q(pathFor(m === "features" ? $("#features-out").value || out : out))}`);
  lines.push(`seed = ${num("seed") || 0}`);
  lines.push(`scale = ${q($("#scale").value)}`);
  lines.push("");
  lines.push(dataToml(m === "file" ? state.fileMode || "synth" : m));
  const proto = $("#protocol").value;
  lines.push("[test]");
  lines.push(`protocol = ${q(proto)}`);
  if (takesPortion(proto)) lines.push(`test_portion = ${num("test-portion")}`);
  if (proto === "separate" && state.separateTest) lines.push(state.separateTest);
  lines.push("");
  const size = num("grid-size") || 14;
  lines.push("[grid]", `rows = ${size}`, `cols = ${size}`, `resolution_m = ${(num("grid-res") || 1) / 100}`, "");
  lines.push("[augment]", `flips = ${$("#flips").checked}`, "");
  const sets = $$("#feature-sets input:checked").map((c) => q(c.value));
  for (const f of $("#feature-files").value.split(",").map((s) => s.trim()).filter(Boolean)) sets.push(q(pathFor(f)));
  lines.push("[features]", `sets = [${sets.join(", ")}]`, "");
  for (const box of $$("#learners .learner")) {
    lines.push("[[learner]]", `name = ${q(box.dataset.name)}`);
    const label = $(".label", box).value.trim();
    if (label) lines.push(`label = ${q(label)}`);
    const ps = learnerParams(box);
    if (ps.length) {
      lines.push("[learner.params]");
      for (const [k, v] of ps) lines.push(`${/^[A-Za-z0-9_-]+$/.test(k) ? k : q(k)} = ${q(v)}`);
    }
    lines.push("");
  }
  return lines.join("\n");
}

const takesPortion = (p) => ["holdout", "grouped-holdout", "kfold", "grouped-kfold"].includes(p);

function formChanged() {
  $("#toml").textContent = mode() === "model" ? "(mode 4 tests a saved model: no experiment file)" : buildToml();
  $("#test-portion").disabled = !takesPortion($("#protocol").value);
}

// Each keystroke in the test portion asks the server again; answers can arrive out of order, so
// only the newest question's answer is shown (typing "0.25" must not end on the answer for "0").
let protocolAsked = 0;

async function protocolChanged() {
  const asked = ++protocolAsked;
  const name = $("#protocol").value;
  const p = takesPortion(name) ? num("test-portion") : null;
  let shown;
  try {
    const r = await api("/api/protocol?name=" + encodeURIComponent(name) + (p !== null ? "&test_portion=" + p : ""));
    shown = [`${r.describe}: ${r.folds_text}`, "hint"];
  } catch (e) {
    shown = [e.detail || e.message, "error"];
  }
  if (asked === protocolAsked) {
    showMessage($("#protocol-info"), shown[0], shown[1] === "error" ? "error" : undefined);
    if (shown[1] === "hint") $("#protocol-info").className = "hint";
  }
  formChanged();
}

const MODE_HINTS = {
  pcd: "Every stage: point clouds → height grids → features → models → results (cached: a rerun reuses what is valid).",
  grids: "Start from a saved grid dataset: the point clouds are not read.",
  features: "Start from the feature vectors an earlier run saved in its output folder.",
  model: "Load a saved model and a test set, and score it (nothing is trained).",
  synth: "A simulated Kinect dataset generated into the cache (small: seconds; thesis: the thesis's size).",
  file: "Load an experiment file into the form; Save writes the form back.",
};
const MODE_TITLES = { pcd: "From PCD files", grids: "From height grids", features: "From learning feature value vectors", model: "Test a created model", synth: "From a simulated dataset", file: "From an experiment file" };

function modeChanged() {
  const m = mode();
  $$(".mode-pane").forEach((p) => p.classList.toggle("hidden", p.dataset.mode !== m));
  $$(".not-m4").forEach((p) => p.classList.toggle("hidden", m === "model"));
  $("#data-title").textContent = MODE_TITLES[m];
  $("#mode-hint").textContent = MODE_HINTS[m];
  formChanged();
}

// Fills the form from a checked experiment (the answer of /api/experiments/check).
function fillForm(r, keepMode) {
  const e = r.experiment;
  state.separateTest = null;
  $("#output").value = rel(e.output);
  $("#seed").value = e.seed;
  $("#scale").value = r.scale;
  $("#protocol").value = r.protocol.name;
  if (r.protocol.test_portion !== null) $("#test-portion").value = +Number(r.protocol.test_portion).toFixed(4);
  $("#grid-size").value = e.grid_rows;
  $("#grid-res").value = +(e.grid_resolution_m * 100).toFixed(4);
  $("#flips").checked = e.augment_flips;
  const builtins = state.options.feature_sets;
  $$("#feature-sets input").forEach((c) => (c.checked = false));
  const files = [];
  for (const s of e.feature_sets) {
    if (builtins.includes(s.spec)) { const c = $(`#feature-sets input[value="${s.spec}"]`); if (c) c.checked = true; }
    else files.push(...s.spec.split(",").map((x) => (builtins.includes(x) ? x : rel(x))));
  }
  $("#feature-files").value = files.join(",");
  $("#learners").innerHTML = "";
  for (const l of e.learners) addLearner(l.name, l.label, l.params);
  const d = e.data;
  let m = "synth";
  if (d.kind === "folders") {
    m = "pcd";
    $("#pcd-positive").value = rel(d.positive); $("#pcd-negative").value = rel(d.negative);
    const c = d.camera, deg = (x) => +(x * 180 / Math.PI).toFixed(6);
    ["cam-x", "cam-y", "cam-z"].forEach((id, k) => ($("#" + id).value = c.translation_m[k]));
    $("#cam-roll").value = deg(c.roll_rad); $("#cam-pitch").value = deg(c.pitch_rad); $("#cam-yaw").value = deg(c.yaw_rad);
  } else if (d.kind === "grids") {
    m = "grids"; $("#grids-dir").value = rel(d.dir);
  } else if (d.kind === "manifest") {
    $("input[name=synth-kind][value=folder]").checked = true; $("#synth-dir").value = rel(d.dir);
  } else {
    $("input[name=synth-kind][value=preset]").checked = true;
    $("#synth-preset").value = d.preset; $("#synth-seed").value = d.seed;
    $("#synth-scenes").value = d.scenes ?? ""; $("#synth-test-scenes").value = d.test_scenes ?? "";
  }
  if (e.test && d.kind !== "synth") {
    const t = e.test;
    if (t.kind === "grids") state.separateTest = `grids = ${q(t.dir)}`;
    else if (t.kind === "manifest") state.separateTest = `dataset = ${q(t.dir)}`;
    else if (t.kind === "folders") state.separateTest = `positive = ${q(t.positive)}\nnegative = ${q(t.negative)}\ncamera = { translation_m = [${t.camera.translation_m.join(", ")}], roll_deg = ${t.camera.roll_rad * 180 / Math.PI}, pitch_deg = ${t.camera.pitch_rad * 180 / Math.PI}, yaw_deg = ${t.camera.yaw_rad * 180 / Math.PI} }`;
  }
  if (!keepMode) { $(`input[name=mode][value=${m}]`).checked = true; }
  state.fileMode = m;
  modeChanged();
  protocolChanged();
}

async function loadFile() {
  const path = $("#file-path").value.trim();
  const msg = $("#message");
  try {
    const text = await api("/api/file?inline=true&path=" + encodeURIComponent(path));
    const r = await api("/api/experiments/check", { json: { toml: typeof text === "string" ? text : JSON.stringify(text), path } });
    $("#save-path").value = path;
    fillForm(r, false);
    showMessage(msg, `Loaded ${path}: ${r.runs} run(s), ${r.protocol.describe}.`, "ok");
  } catch (e) { showMessage(msg, e.detail || e.message, "error"); }
}

async function loadEarlierRun() {
  // Mode 3: the data and feature sets of an earlier run, from its results.json.
  const dir = $("#features-out").value.trim();
  state.features_source = null;
  if (!dir) return;
  try {
    const r = await api("/api/results?dir=" + encodeURIComponent(dir));
    const d = r.results.experiment.data;
    let t = "[data]\n";
    if (d.kind === "synth") {
      t += `synth = { preset = ${q(d.preset)}, seed = ${d.seed}${d.scenes ? ", scenes = " + d.scenes : ""}${d.test_scenes ? ", test_scenes = " + d.test_scenes : ""} }\n`;
    } else if (d.kind === "grids") t += `grids = ${q(d.dir)}\n`;
    else if (d.kind === "manifest") t += `dataset = ${q(d.dir)}\n`;
    else t += `positive = ${q(d.positive)}\nnegative = ${q(d.negative)}\ncamera = { translation_m = [${d.camera.translation_m.join(", ")}], roll_deg = ${d.camera.roll_rad * 180 / Math.PI}, pitch_deg = ${d.camera.pitch_rad * 180 / Math.PI}, yaw_deg = ${d.camera.yaw_rad * 180 / Math.PI} }\n`;
    state.features_source = t;
    const e = r.results.experiment;
    $$("#feature-sets input").forEach((c) => (c.checked = e.feature_sets.some((s) => s.spec === c.value)));
    $("#feature-files").value = e.feature_sets.filter((s) => !state.options.feature_sets.includes(s.spec)).map((s) => rel(s.spec)).join(",");
    $("#grid-size").value = e.grid_rows; $("#grid-res").value = +(e.grid_resolution_m * 100).toFixed(4); $("#flips").checked = e.augment_flips;
    showMessage($("#message"), `Earlier run ${dir}: ${r.results.runs.length} run(s) of ${r.results.train.instances} instances; its saved features are reused.`, "ok");
  } catch (e) { showMessage($("#message"), e.detail || e.message, "error"); }
  formChanged();
}

// A page that reattaches to a run shows that run's experiment in the form.
async function restoreForm(info) {
  if (!info.toml) return;
  try {
    const r = await api("/api/experiments/check", { json: { toml: info.toml, path: info.path } });
    $("#save-path").value = info.path;
    fillForm(r, false);
    if (info.from === "features") {
      $("input[name=mode][value=features]").checked = true;
      $("#features-out").value = info.output;
      modeChanged();
      await loadEarlierRun();
    }
  } catch (_) { /* the form keeps its defaults */ }
}

// ---------- checking and running ----------
function experimentBody() {
  const m = mode();
  return { toml: buildToml(), path: $("#save-path").value.trim() || "experiment.toml", from: m === "features" ? "features" : "pcd" };
}

async function check() {
  const msg = $("#message");
  try {
    const b = experimentBody();
    const r = await api("/api/experiments/check", { json: { toml: b.toml, path: b.path } });
    showMessage(msg, `The experiment is valid: ${r.runs} run(s), protocol ${r.protocol.describe} (${r.protocol.folds_text}), output ${r.output}.`, "ok");
    return true;
  } catch (e) { showMessage(msg, e.detail || e.message, "error"); return false; }
}

async function start() {
  const msg = $("#message");
  if (mode() === "model") return evaluateModel();
  try {
    const info = await api("/api/runs", { json: experimentBody() });
    const how = info.status === "queued" ? `queued (${info.item})` : "started";
    showMessage(msg, `Run ${info.id} ${how}: output ${info.output}.`, "ok");
    sessionStorage.setItem("tg-run", info.id);
    attach(info.id);
  } catch (e) { showMessage(msg, e.detail || e.message, "error"); }
}

async function evaluateModel() {
  const msg = $("#message");
  const t0 = Date.now();
  setWatch(t0, null);
  $("#operation").textContent = "scoring the model on the test set";
  try {
    const r = await api("/api/evaluate", { json: { model: $("#m4-model").value.trim(), features: $("#m4-test").value.trim() } });
    setWatch(t0, Date.now());
    setBar(100); $("#operation").textContent = "done";
    showMessage(msg, `Tested ${r.model_file} on ${r.test_set}: accuracy ${fmt(r.accuracy)}.`, "ok");
    renderEvaluation(r);
    showTab("results");
  } catch (e) {
    setWatch(t0, Date.now());
    $("#operation").textContent = "failed";
    showMessage(msg, e.detail || e.message, "error");
  }
}

const clock = (ms) => {
  if (!ms) return "00:00:00.000";
  const d = new Date(ms);
  const p = (n, w = 2) => String(n).padStart(w, "0");
  return `${p(d.getHours())}:${p(d.getMinutes())}:${p(d.getSeconds())}.${p(d.getMilliseconds(), 3)}`;
};
const duration = (ms) => {
  const p = (n, w = 2) => String(Math.floor(n)).padStart(w, "0");
  return `${p(ms / 3600000)}:${p((ms / 60000) % 60)}:${p((ms / 1000) % 60)}.${p(ms % 1000, 3)}`;
};

function setWatch(started, ended) {
  clearInterval(state.timer);
  $("#t-start").textContent = clock(started);
  $("#t-end").textContent = clock(ended);
  const tick = () => ($("#t-timer").textContent = started ? duration((ended || Date.now()) - started) : "00:00:00.000");
  tick();
  if (started && !ended) state.timer = setInterval(tick, 47);
}

function setBar(pct) {
  $("#bar").style.width = pct + "%";
  $("#percent").textContent = `${pct.toFixed(1)} %`;
}

function renderStages(info) {
  const ol = $("#stages");
  ol.innerHTML = "";
  state.options.stages.forEach((s, k) => {
    const li = document.createElement("li");
    li.textContent = s;
    if (info.status === "done" || k + 1 < info.stage_number) li.className = "done";
    else if (k + 1 === info.stage_number) li.className = info.status === "running" ? "now" : "";
    ol.appendChild(li);
  });
}

function showProgress(info) {
  state.run = info;
  renderStages(info);
  setWatch(info.started_unix_ms, info.ended_unix_ms);
  const what = info.status === "queued" ? `queued: ${info.item}` : info.item;
  $("#operation").textContent = (info.stage && info.status === "running" ? `[${info.stage_number}/${info.stages}] ` : "") + what;
  setBar(info.status === "done" ? 100 : info.percent || 0);
  $("#eta").textContent = info.status === "running" && info.eta_seconds !== null && info.eta_seconds !== undefined
    ? `${info.stage}: ${info.done.toLocaleString("en")} / ${info.total.toLocaleString("en")}, about ${Math.ceil(info.eta_seconds)} s left in this stage`
    : (info.status === "running" ? "" : info.status);
  const running = info.status === "running" || info.status === "queued";
  $("#cancel").disabled = !running;
  $("#start").disabled = running;
  const ul = $("#warnings");
  ul.innerHTML = info.warnings.map((w) => `<li>${esc(w)}</li>`).join("") + (info.warning_count > info.warnings.length ? `<li>… ${info.warning_count - info.warnings.length} more</li>` : "");
  const msg = $("#message");
  if (info.status === "done") {
    msg.innerHTML = `Run ${info.id} is done. <a href="#" id="open-board">Open the result board of ${esc(info.output)}</a>`;
    msg.className = "message ok";
    $("#open-board").addEventListener("click", (ev) => { ev.preventDefault(); showTab("results"); openBoard(info.output); });
  } else if (info.status === "failed") {
    showMessage(msg, (info.error && info.error.detail) || "the run failed", "error");
  } else if (info.status === "cancelled") {
    showMessage(msg, `Run ${info.id} was cancelled; what it finished is cached, so starting it again resumes there.`, "");
  }
}

function attach(id) {
  if (state.es) state.es.close();
  const es = new EventSource(withToken(`/api/runs/${id}/events`));
  state.es = es;
  es.addEventListener("progress", (ev) => {
    const info = JSON.parse(ev.data);
    showProgress(info);
    if (["done", "failed", "cancelled"].includes(info.status)) { es.close(); state.es = null; }
  });
  es.onerror = () => {
    // The server closes the stream after the last event; reconnect only while running.
    if (state.run && ["running", "queued"].includes(state.run.status)) return;
    es.close();
  };
}

async function cancel() {
  if (!state.run) return;
  try { showProgress(await api(`/api/runs/${state.run.id}/cancel`, { method: "POST" })); } catch (e) { showMessage($("#message"), e.detail || e.message, "error"); }
}

async function save() {
  const path = $("#save-path").value.trim();
  try {
    const r = await api("/api/file?path=" + encodeURIComponent(path), { method: "PUT", body: buildToml(), headers: { "Content-Type": "text/plain; charset=utf-8" } });
    showMessage($("#message"), `Saved ${r.path} (${r.bytes} bytes): run it with  topograsp run ${r.path}`, "ok");
  } catch (e) { showMessage($("#message"), e.detail || e.message, "error"); }
}

// ---------- result board ----------
async function refreshRuns() {
  const ul = $("#past-runs");
  let live = [], past = [];
  try { [live, past] = await Promise.all([api("/api/runs"), api("/api/past-runs")]); } catch (e) { ul.innerHTML = `<li class="hint">${esc(e.detail || e.message)}</li>`; return; }
  const items = [];
  for (const r of live.filter((r) => r.status !== "done")) {
    items.push(`<li data-run="${r.id}"><div class="dir">${esc(r.output)} <span class="badge ${r.status}">${r.status}</span></div><div class="sub">run ${r.id}, ${r.matrix} run(s), from ${esc(r.from)}</div></li>`);
  }
  for (const p of past) {
    const when = new Date(p.modified_unix_s * 1000).toLocaleString();
    items.push(`<li data-dir="${esc(p.dir)}"><div class="dir">${esc(p.dir)}</div><div class="sub">${p.runs} run(s) · ${esc(p.protocol)} · ${when}${p.best ? `<br>best ${esc(p.best)} (A ${fmt(p.best_accuracy, 3)})` : ""}</div></li>`);
  }
  ul.innerHTML = items.join("") || '<li class="hint">No runs under the root yet.</li>';
  $$("li[data-dir]", ul).forEach((li) => li.addEventListener("click", () => openBoard(li.dataset.dir)));
  $$("li[data-run]", ul).forEach((li) => li.addEventListener("click", () => { showTab("experiment"); attach(+li.dataset.run); }));
  if (state.boardDir) $$("li[data-dir]", ul).forEach((li) => li.classList.toggle("sel", li.dataset.dir === state.boardDir));
}

const COLS = [
  { key: "feature_set", label: "FD", l: true }, { key: "n_features", label: "#At" }, { key: "label", label: "CLS", l: true },
  { key: "precision", label: "P", metric: true }, { key: "recall", label: "R", metric: true }, { key: "f1", label: "F1", metric: true },
  { key: "accuracy", label: "A", metric: true }, { key: "auroc", label: "AUROC", metric: true },
  { key: "build_seconds", label: "build (s)" }, { key: "predict_seconds", label: "predict (s)" },
];
const val = (r, k) => (["precision", "recall", "f1", "accuracy", "auroc"].includes(k) ? r.scores[k] : r[k]);

function plotUrl(dir, name) { return withToken(`/api/plot?dir=${encodeURIComponent(dir)}&name=${encodeURIComponent(name)}`); }
function fileUrl(path) { return withToken(`/api/file?path=${encodeURIComponent(path)}`); }

async function openBoard(dir) {
  state.boardDir = dir;
  const board = $("#board");
  board.innerHTML = '<p class="hint">loading…</p>';
  let d;
  try { d = await api("/api/results?dir=" + encodeURIComponent(dir)); } catch (e) { board.innerHTML = `<div class="message error">${esc(e.detail || e.message)}</div>`; return; }
  state.board = d;
  state.sort = state.sort || { key: "accuracy", desc: true };
  const r = d.results;
  const proto = r.runs.length ? r.runs[0].protocol : "";
  const test = r.test ? `${r.test.instances.toLocaleString("en")} (${r.test.positives} positive, ${r.test.negatives} negative)` : "split from the data by the protocol";
  board.innerHTML = `
    <section class="card"><h2>Result sheet: ${esc(d.dir)}</h2>
      <table class="kv">
        <tr><th># Instances</th><td>${r.train.instances.toLocaleString("en")} (${r.train.positives} positive, ${r.train.negatives} negative, ${r.train.groups} scenes${r.train.skipped ? `, ${r.train.skipped} files skipped` : ""})</td></tr>
        <tr><th>Test set</th><td>${test}</td></tr>
        <tr><th>Protocol</th><td>${esc(proto)}</td></tr>
        <tr><th>Entry point</th><td>${esc(r.from)} · ${r.runs.length} run(s) · ${fmt(r.total_seconds, 1)} s</td></tr>
      </table>
      ${r.planner_pick ? `<div class="pick-line">Planner pick: <b>${esc(r.planner_pick.id || "")}</b> ${esc(r.planner_pick.reason || "")}</div>` : ""}
    </section>
    <section class="card"><h2>Runs</h2>
      <div class="filter"><input id="res-filter" placeholder="filter by feature set or learner"><span class="hint">click a column to sort, a row for its details</span></div>
      <div id="res-table"></div>
    </section>
    <section class="card hidden" id="run-detail"></section>
    <section class="card"><h2>Across runs</h2><div class="plots" id="plots"></div></section>
    <section class="card"><h2>McNemar's test against the best run</h2><div id="mcnemar"></div></section>
    <section class="card downloads"><h2>Downloads</h2>${d.files.map((f) => `<a href="${fileUrl(f.path)}" download>${esc(f.name)}</a>`).join("")}
      ${d.files.some((f) => f.name === "report.html") ? `<a href="${withToken(`/api/file?inline=true&path=${encodeURIComponent(d.dir + "/report.html")}`)}" target="_blank" rel="noopener">open report.html</a>` : ""}
      ${d.models.length ? `<details><summary>${d.models.length} model file(s)</summary>${d.models.map((m) => `<a href="${fileUrl(m.path)}" download="${esc(m.name)}">${esc(m.name)}</a>`).join("")}</details>` : ""}
    </section>`;
  if (r.planner_pick) {
    const pp = r.planner_pick;
    $(".pick-line", board).innerHTML = `Planner pick: <b>${esc(pp.run)}</b> (AUROC ${fmt(pp.auroc, 3)}, F1 ${fmt(pp.f1, 3)}, ${fmt(pp.cost_per_window_seconds * 1e6, 1)} µs per window)` + (pp.model_file ? ` → <code>${esc(pp.model_file)}</code>` : "") + (pp.rule ? `<div class="hint">${esc(pp.rule)}</div>` : "");
  }
  $("#res-filter").addEventListener("input", renderTable);
  renderTable();
  $("#plots").innerHTML = d.plots.map((p) => `<img alt="${esc(p)}" src="${plotUrl(d.dir, p)}">`).join("");
  const m = r.mcnemar;
  $("#mcnemar").innerHTML = m && m.rows.length
    ? `<p>Best run: <b>${esc(m.best)}</b> (highest accuracy). b = right only by the best run, c = right only by the other.</p>
       <table class="grid-table"><thead><tr><th class="l">run</th><th>b</th><th>c</th><th>p-value</th></tr></thead><tbody>${m.rows.map((x) => `<tr><td class="l">${esc(x.other)}</td><td>${x.best_only_right}</td><td>${x.other_only_right}</td><td${x.p_value < 0.05 ? ' class="best"' : ""}>${x.p_value < 1e-4 ? x.p_value.toExponential(2) : fmt(x.p_value)}</td></tr>`).join("")}</tbody></table>`
    : '<p class="hint">Only one run: nothing to compare.</p>';
  refreshRuns();
}

function renderTable() {
  const d = state.board;
  const f = ($("#res-filter").value || "").toLowerCase();
  const runs = d.results.runs.filter((r) => !f || (r.feature_set + " " + r.label + " " + r.learner).toLowerCase().includes(f));
  const { key, desc } = state.sort;
  runs.sort((a, b) => {
    const x = val(a, key), y = val(b, key);
    const c = typeof x === "string" ? x.localeCompare(y) : (x ?? -1) - (y ?? -1);
    return desc ? -c : c;
  });
  const best = {};
  for (const c of COLS.filter((c) => c.metric)) best[c.key] = Math.max(...d.results.runs.map((r) => val(r, c.key) ?? -1));
  const th = COLS.map((c) => `<th class="sortable${c.l ? " l" : ""}" data-key="${c.key}">${c.label}${key === c.key ? (desc ? " ▼" : " ▲") : ""}</th>`).join("");
  const rows = runs.map((r) => `<tr data-id="${esc(r.id)}">${COLS.map((c) => {
    const v = val(r, c.key);
    const text = c.metric ? fmt(v) : (typeof v === "number" && !Number.isInteger(v) ? fmt(v, 3) : esc(v));
    const cls = [c.l ? "l" : "", c.metric && v === best[c.key] ? "best" : ""].filter(Boolean).join(" ");
    return `<td${cls ? ` class="${cls}"` : ""}>${text}</td>`;
  }).join("")}</tr>`).join("");
  $("#res-table").innerHTML = `<table class="grid-table" id="results-table"><thead><tr>${th}</tr></thead><tbody>${rows}</tbody></table>`;
  $$("#results-table th").forEach((h) => h.addEventListener("click", () => {
    state.sort = { key: h.dataset.key, desc: state.sort.key === h.dataset.key ? !state.sort.desc : true };
    renderTable();
  }));
  $$("#results-table tbody tr").forEach((tr) => tr.addEventListener("click", () => showRun(tr.dataset.id)));
}

function confusion(cm) {
  const [[tn, fp], [fn, tp]] = cm;
  return `<table class="cm"><tr><th></th><th>predicted −1</th><th>predicted +1</th></tr>
    <tr><th>truth −1</th><td class="tn">${tn} <span class="hint">TN</span></td><td class="fp">${fp} <span class="hint">FP</span></td></tr>
    <tr><th>truth +1</th><td class="fn">${fn} <span class="hint">FN</span></td><td class="tp">${tp} <span class="hint">TP</span></td></tr></table>`;
}

function showRun(id) {
  const d = state.board;
  const r = d.results.runs.find((x) => x.id === id);
  $$("#results-table tbody tr").forEach((tr) => tr.classList.toggle("sel", tr.dataset.id === id));
  const box = $("#run-detail");
  box.classList.remove("hidden");
  const folds = r.folds;
  const fold = folds ? `<tr><th>Folds</th><td>${folds.folds}: accuracy ${fmt(folds.accuracy.mean)} ± ${fmt(folds.accuracy.std)}, F1 ${fmt(folds.f1.mean)} ± ${fmt(folds.f1.std)} <span class="hint">(${esc(folds.std_convention)})</span></td></tr>` : "";
  const e = d.results.experiment;
  const pr = e && e.protocol;
  const portion = !pr ? null : pr.p !== undefined ? `portion of test set ${pr.p}`
    : pr.k ? `${pr.k} folds, portion of test set 1/${pr.k} = ${fmt(1 / pr.k, 3)}` : null;
  const models = d.models.filter((m) => m.run === id);
  box.innerHTML = `<h2>${esc(r.learner)} learner on ${esc(r.feature_set)} <span class="hint">${esc(r.id)}</span></h2>
    <div class="sheet"><div>
      <table class="kv">
        <tr><th># Instances</th><td>${(r.n_train + (d.results.test ? r.n_test : 0)).toLocaleString("en")}</td></tr>
        <tr><th>Protocol</th><td>${esc(r.protocol)}${portion !== null ? ` (${esc(portion)})` : ""}</td></tr>
        <tr><th># Training set</th><td>${r.n_train.toLocaleString("en")}</td></tr>
        <tr><th># Test set</th><td>${r.n_test.toLocaleString("en")}</td></tr>
        <tr><th>Precision</th><td>${fmt(r.scores.precision)}</td></tr>
        <tr><th>Recall</th><td>${fmt(r.scores.recall)}</td></tr>
        <tr><th>F-score</th><td>${fmt(r.scores.f1)}</td></tr>
        <tr><th>Accuracy</th><td>${fmt(r.scores.accuracy)}</td></tr>
        <tr><th>AUROC</th><td>${fmt(r.scores.auroc)}</td></tr>
        ${fold}
        <tr><th>Scaling</th><td>${esc(r.scale)}</td></tr>
        <tr><th>Times</th><td>build ${fmt(r.build_seconds, 3)} s, predict ${fmt(r.predict_seconds, 3)} s</td></tr>
      </table>
      <h3>Confusion matrix${folds ? " (pooled over folds)" : ""}</h3>${confusion(r.scores.confusion_matrix)}
      <h3>Learner parameters</h3><table class="kv">${r.params.map(([k, v]) => `<tr><th>${esc(k)}</th><td>${esc(v)}</td></tr>`).join("")}</table>
      ${models.length ? `<h3>Model files</h3>${models.map((m) => `<a href="${fileUrl(m.path)}" download="${esc(m.name)}">${esc(m.name)}</a>`).join(" ")}` : ""}
    </div><div><img alt="ROC of ${esc(r.id)}" src="${plotUrl(d.dir, "roc-run:" + r.id)}"></div></div>`;
  box.scrollIntoView({ behavior: "smooth", block: "nearest" });
}

function rocSvg(points, title) {
  const W = 360, H = 320, L = 45, T = 25, P = 260;
  const pts = points.map(([x, y]) => `${(L + x * P).toFixed(1)},${(T + P - y * P).toFixed(1)}`).join(" ");
  const ticks = [0, 0.2, 0.4, 0.6, 0.8, 1].map((t) => `<text x="${L + t * P}" y="${T + P + 16}" font-size="11" text-anchor="middle">${t}</text><text x="${L - 6}" y="${T + P - t * P + 4}" font-size="11" text-anchor="end">${t}</text>`).join("");
  return `<svg xmlns="http://www.w3.org/2000/svg" width="${W}" height="${H}" viewBox="0 0 ${W} ${H}"><text x="${L + P / 2}" y="16" font-size="13" text-anchor="middle">${esc(title)}</text>
    <rect x="${L}" y="${T}" width="${P}" height="${P}" fill="none" stroke="#888"/>${ticks}
    <line x1="${L}" y1="${T + P}" x2="${L + P}" y2="${T}" stroke="#bbb" stroke-dasharray="4 3"/>
    <polyline fill="none" stroke="#0072B2" stroke-width="1.8" points="${pts}"/>
    <text x="${L + P / 2}" y="${H - 4}" font-size="11" text-anchor="middle">false positive rate</text></svg>`;
}

function renderEvaluation(r) {
  state.boardDir = null;
  const params = Object.entries(r.params || {});
  $("#board").innerHTML = `<section class="card" id="eval-board"><h2>${esc(r.learner)} learner: ${esc(r.model_file)} on ${esc(r.test_set)}</h2>
    <div class="sheet"><div><table class="kv">
      <tr><th># Instances</th><td>${r.n_instances.toLocaleString("en")}</td></tr>
      <tr><th># Test set</th><td>${r.n_instances.toLocaleString("en")} (all of ${esc(r.test_set)})</td></tr>
      <tr><th>Features</th><td>${r.n_features} (${esc(r.feature_spec || "spec unknown")})</td></tr>
      <tr><th>Precision</th><td>${fmt(r.precision)}</td></tr><tr><th>Recall</th><td>${fmt(r.recall)}</td></tr>
      <tr><th>F-score</th><td>${fmt(r.f1)}</td></tr><tr><th>Accuracy</th><td id="eval-accuracy">${fmt(r.accuracy)}</td></tr>
      <tr><th>AUROC</th><td>${fmt(r.auroc)}</td></tr><tr><th>Scaling</th><td>${esc(r.scaling)}</td></tr>
      <tr><th>Times</th><td>build ${fmt(r.build_seconds, 3)} s (when trained), predict ${fmt(r.predict_seconds, 4)} s</td></tr>
    </table><h3>Confusion matrix</h3>${confusion(r.confusion_matrix)}
    <h3>Learner parameters</h3><table class="kv">${params.map(([k, v]) => `<tr><th>${esc(k)}</th><td>${esc(v)}</td></tr>`).join("")}</table>
    ${r.warnings.length ? `<ul class="warnings">${r.warnings.map((w) => `<li>${esc(w)}</li>`).join("")}</ul>` : ""}
    </div><div>${rocSvg(r.roc, "ROC: " + r.learner)}</div></div></section>`;
}

// ---------- start-up ----------
async function init() {
  $$(".tab").forEach((t) => t.addEventListener("click", () => showTab(t.dataset.tab)));
  $$(".browse").forEach((b) => b.addEventListener("click", () => openBrowser(b.dataset.target, b.dataset.want, !!b.dataset.append)));
  $("#br-close").addEventListener("click", () => $("#browser").classList.add("hidden"));
  $("#br-up").addEventListener("click", () => browser.parent !== null && browse(browser.parent));
  $("#br-choose").addEventListener("click", () => choose(browser.path));
  try {
    [state.info, state.options, state.learners] = await Promise.all([api("/api/info"), api("/api/options"), api("/api/learners")]);
  } catch (e) {
    document.body.insertAdjacentHTML("afterbegin", `<div class="message error">${esc(e.detail || e.message)}</div>`);
    return;
  }
  state.root = state.info.root;
  $("#server-meta").textContent = `topograsp ${state.info.version} · root ${state.root}`;
  $("#synth-preset").innerHTML = state.options.presets.map((p) => `<option value="${esc(p)}"${p === "small" ? " selected" : ""}>${esc(p)}</option>`).join("");
  $("#feature-sets").innerHTML = state.options.feature_sets.map((s) => `<label class="check"><input type="checkbox" value="${s}"${s === "cf" || s === "bcf" ? " checked" : ""}> ${s.toUpperCase()}</label>`).join("");
  $("#protocol").innerHTML = state.options.protocols.map((p) => `<option value="${esc(p)}"${p === "kfold" ? " selected" : ""}>${esc(p)}</option>`).join("");
  $("#scale").innerHTML = state.options.scalings.map((s) => `<option value="${esc(s)}">${esc(s)}</option>`).join("");
  $("#add-learner").innerHTML = state.learners.map((l) => `<option value="${l.name}">${l.name}: ${esc(l.summary).slice(0, 60)}</option>`).join("");
  $("#add-learner-btn").addEventListener("click", () => addLearner($("#add-learner").value));
  $$("input[name=mode]").forEach((r) => r.addEventListener("change", modeChanged));
  $("#page-experiment").addEventListener("input", formChanged);
  $("#page-experiment").addEventListener("change", formChanged);
  $("#protocol").addEventListener("change", protocolChanged);
  $("#test-portion").addEventListener("input", protocolChanged);
  $("#features-out").addEventListener("change", loadEarlierRun);
  $("#file-load").addEventListener("click", loadFile);
  $("#start").addEventListener("click", start);
  $("#cancel").addEventListener("click", cancel);
  $("#check").addEventListener("click", check);
  $("#save").addEventListener("click", save);
  $("#refresh-runs").addEventListener("click", refreshRuns);
  addLearner("knn");
  renderStages({ status: "", stage_number: 0 });
  modeChanged();
  protocolChanged();
  // A reloaded page reattaches to the run it started (or the newest one still going).
  try {
    const runs = await api("/api/runs");
    const mine = +sessionStorage.getItem("tg-run");
    const live = runs.find((r) => r.id === mine) || runs.find((r) => r.status === "running" || r.status === "queued");
    if (live) {
      await restoreForm(live);
      showProgress(live);
      if (!["done", "failed", "cancelled"].includes(live.status)) attach(live.id);
    }
  } catch (_) { /* the form works without */ }
  document.body.dataset.ready = "1";
}

window.addEventListener("DOMContentLoaded", init);
window.tg = { api, withToken, showTab, esc, fmt, openBoard };
