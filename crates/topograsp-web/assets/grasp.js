// The grasp page: pick or upload a scene, choose a model, set the search, plan, and draw the
// planner's picture description (GraspView, the same one `topograsp grasp --picture` renders)
// on a 2D canvas: a top view is what a top-down two-finger grasp needs (see docs/serve.md).
"use strict";

(function () {
  const $ = (s) => document.querySelector(s);
  const BEST = "rgb(230,20,20)", OTHER = "rgb(0,230,255)";
  let loaded = false, last = null, layout = null;

  async function shown() {
    if (loaded) return;
    loaded = true;
    try {
      const m = await window.tg.api("/api/models");
      $("#g-model").innerHTML = `<option value="builtin">${window.tg.esc(m.builtin.description)}</option>` +
        m.files.map((f) => `<option value="${window.tg.esc(f)}">${window.tg.esc(f)}</option>`).join("");
    } catch (e) { msg(e.detail || e.message, "error"); }
    draw(null);
  }

  function msg(text, kind) {
    const el = $("#g-message");
    el.textContent = text || "";
    el.className = "message" + (kind ? " " + kind : "");
  }

  const num = (id) => { const v = $(id).value.trim(); return v === "" ? null : Number(v); };

  async function upload(ev) {
    const file = ev.target.files[0];
    if (!file) return;
    msg(`uploading ${file.name} …`);
    try {
      const headers = { "Content-Type": "application/octet-stream" };
      const r = await window.tg.api("/api/upload?name=" + encodeURIComponent(file.name), { method: "POST", body: file, headers });
      $("#g-scene").value = r.path;
      msg(`uploaded to ${r.path} (${r.bytes.toLocaleString("en")} bytes)`, "ok");
    } catch (e) { msg(e.detail || e.message, "error"); }
  }

  async function plan() {
    const body = {
      scene: $("#g-scene").value.trim(),
      model: $("#g-model").value || "builtin",
      area_cm: [num("#g-ax") || 18, num("#g-ay") || 30],
      roll_step_deg: num("#g-roll") || 15,
      top: num("#g-top") || 5,
    };
    const cx = num("#g-cx"), cy = num("#g-cy");
    if (cx !== null && cy !== null) body.center = [cx, cy, num("#g-cz") || 0];
    const mo = num("#g-maxopen");
    if (mo !== null) body.max_opening_cm = mo;
    const md = num("#g-mindist");
    if (md !== null) body.min_distance_cm = md;
    msg("searching …");
    $("#g-plan").disabled = true;
    try {
      const r = await window.tg.api("/api/grasp", { json: body });
      last = r;
      $("#g-cx").value = +r.center[0].toFixed(4);
      $("#g-cy").value = +r.center[1].toFixed(4);
      $("#g-cz").value = +r.center[2].toFixed(4);
      draw(r);
      table(r);
      const n = r.grasps.length;
      msg(n ? `${n} grasp${n === 1 ? "" : "s"} in ${(r.seconds * 1000).toFixed(1)} ms` : `no grasp above the threshold ${r.threshold}`, n ? "ok" : "");
    } catch (e) { msg(e.detail || e.message, "error"); }
    $("#g-plan").disabled = false;
  }

  function colour(view, h) {
    if (h === null) return `rgb(${view.no_data.join(",")})`;
    const [lo, hi] = view.range_cm;
    const t = hi > lo ? Math.min(1, Math.max(0, (h - lo) / (hi - lo))) : 0;
    const x = t * (view.palette.length - 1), k = Math.min(view.palette.length - 2, Math.floor(x)), f = x - k;
    const a = view.palette[k], b = view.palette[k + 1];
    return `rgb(${[0, 1, 2].map((i) => Math.round(a[i] + (b[i] - a[i]) * f)).join(",")})`;
  }

  function draw(r) {
    const cv = $("#g-canvas"), g = cv.getContext("2d");
    if (!r) {
      cv.width = 760; cv.height = 200;
      g.fillStyle = "#f3f5f7"; g.fillRect(0, 0, cv.width, cv.height);
      g.fillStyle = "#667085"; g.font = "14px system-ui, sans-serif";
      g.fillText("Pick a scene (PCD or PLY) and press Plan grasps.", 20, 100);
      return;
    }
    const v = r.view;
    const cell = Math.max(6, Math.min(32, Math.floor(760 / Math.max(1, v.cols))));
    const mapW = v.cols * cell, mapH = v.rows * cell, x0 = 10, y0 = 10;
    const barX = x0 + mapW + 18;
    cv.width = barX + 22 + 80; cv.height = y0 + Math.max(mapH, 120) + 44;
    layout = { cell, x0, y0, view: v };
    g.fillStyle = "#fff"; g.fillRect(0, 0, cv.width, cv.height);
    for (let i = 0; i < v.rows; i++) for (let j = 0; j < v.cols; j++) {
      g.fillStyle = colour(v, v.heights_cm[i * v.cols + j]);
      g.fillRect(x0 + j * cell, y0 + i * cell, cell, cell);
    }
    const px = ([row, col]) => [x0 + col * cell, y0 + row * cell];
    const [a, b] = v.search.map(px);
    g.strokeStyle = "#fff"; g.lineWidth = 2; g.setLineDash([6, 4]);
    g.strokeRect(a[0], a[1], b[0] - a[0], b[1] - a[1]);
    g.setLineDash([]);
    const rad = Math.max(3, cell / 3);
    for (const m of [...v.grasps].reverse()) {
      const c = m.rank === 1 ? BEST : OTHER;
      const [p1, p2] = m.fingers.map(px);
      g.lineCap = "round";
      g.strokeStyle = "#000"; g.lineWidth = 6; g.beginPath(); g.moveTo(...p1); g.lineTo(...p2); g.stroke();
      g.strokeStyle = c; g.lineWidth = 3; g.beginPath(); g.moveTo(...p1); g.lineTo(...p2); g.stroke();
      for (const p of [p1, p2]) {
        g.fillStyle = "#000"; g.fillRect(p[0] - rad - 1.5, p[1] - rad - 1.5, 2 * rad + 3, 2 * rad + 3);
        g.fillStyle = c; g.fillRect(p[0] - rad, p[1] - rad, 2 * rad, 2 * rad);
      }
    }
    g.font = "bold 13px system-ui, sans-serif"; g.textBaseline = "middle";
    for (const m of [...v.grasps].reverse()) {
      const [cx, cy] = px(m.centre), label = String(m.rank), w = g.measureText(label).width + 8;
      g.fillStyle = "#000"; g.fillRect(cx + rad + 3, cy - 10, w + 2, 20);
      g.fillStyle = "#fff"; g.fillRect(cx + rad + 4, cy - 9, w, 18);
      g.fillStyle = "#000"; g.fillText(label, cx + rad + 8, cy + 1);
    }
    // Colour bar in cm.
    const barH = Math.max(mapH, 120);
    for (let y = 0; y < barH; y++) {
      const t = 1 - y / (barH - 1);
      g.fillStyle = colour(v, v.range_cm[0] + (v.range_cm[1] - v.range_cm[0]) * t);
      g.fillRect(barX, y0 + y, 22, 1);
    }
    g.font = "12px system-ui, sans-serif"; g.fillStyle = "#1f2328";
    for (let k = 0; k <= 4; k++) {
      const y = y0 + barH - 1 - (barH - 1) * k / 4, h = v.range_cm[0] + (v.range_cm[1] - v.range_cm[0]) * k / 4;
      g.fillRect(barX + 22, y, 4, 1);
      g.fillText(`${h.toFixed(1)} cm`, barX + 29, Math.min(Math.max(y, y0 + 6), y0 + barH - 6));
    }
    // Scale bar: 5 cm.
    const sy = y0 + Math.max(mapH, 120) + 20, five = 5 / v.cell_cm * cell;
    g.fillRect(x0, sy, five, 5); g.fillRect(x0, sy - 5, 2, 15); g.fillRect(x0 + five - 2, sy - 5, 2, 15);
    g.fillText("5 cm", x0 + five + 8, sy + 3);
    g.fillStyle = "#667085";
    g.fillText(`rows = x (down), columns = y (right) · search ${v.search_cm[0]} × ${v.search_cm[1]} cm (dashed) · red = best`, x0 + five + 60, sy + 3);
    $("#g-title").textContent = `${r.scene}: ${r.grasps.length} grasp${r.grasps.length === 1 ? "" : "s"}`;
    $("#g-info").textContent = `${r.points.toLocaleString("en")} points · model ${r.model} (${r.model_description}) · ${r.rolls} rolls of a ${r.grid_side} × ${r.grid_side} grid · ${r.windows_scored.toLocaleString("en")} windows scored · click the map to search around another centre`;
  }

  function at(ev) {
    if (!layout) return null;
    const cv = $("#g-canvas"), rect = cv.getBoundingClientRect();
    const sx = cv.width / rect.width, sy = cv.height / rect.height;
    const x = (ev.clientX - rect.left) * sx, y = (ev.clientY - rect.top) * sy;
    const col = (x - layout.x0) / layout.cell, row = (y - layout.y0) / layout.cell;
    const v = layout.view;
    if (row < 0 || col < 0 || row > v.rows || col > v.cols) return null;
    const [a, b, c] = v.cell_to_input_m;
    const p = [0, 1, 2].map((k) => a[k] + row * b[k] + col * c[k]);
    const h = v.heights_cm[Math.floor(row) * v.cols + Math.floor(col)];
    return { row, col, p, h };
  }

  function click(ev) {
    const hit = at(ev);
    if (!hit) return;
    $("#g-cx").value = +hit.p[0].toFixed(4);
    $("#g-cy").value = +hit.p[1].toFixed(4);
    plan();
  }

  function hover(ev) {
    const hit = at(ev);
    if (!hit || !last) return;
    $("#g-info").textContent = `x ${hit.p[0].toFixed(3)} m, y ${hit.p[1].toFixed(3)} m, height ${hit.h === null || hit.h === undefined ? "no points" : hit.h.toFixed(1) + " cm"} · click to search here`;
  }

  function table(r) {
    const f = (v) => v.map((x) => (x >= 0 ? "+" : "") + x.toFixed(4)).join(", ");
    $("#g-table tbody").innerHTML = r.grasps.map((g, k) => `<tr class="${k === 0 ? "sel" : ""}"><td>${k + 1}</td><td>${g.score.toFixed(4)}</td><td class="mono">${f(g.center)}</td><td>${g.roll_deg.toFixed(0)}</td><td>${(g.opening_m * 100).toFixed(1)}</td><td class="mono">${f(g.finger_points[0])}</td><td class="mono">${f(g.finger_points[1])}</td><td class="mono">${f(g.approach)}</td></tr>`).join("") ||
      `<tr><td colspan="8" class="l hint">no grasp above the threshold ${r.threshold}</td></tr>`;
    $("#g-json").textContent = JSON.stringify({ grasps: r.grasps, seconds: r.seconds }, null, 2);
  }

  window.addEventListener("DOMContentLoaded", () => {
    $("#g-plan").addEventListener("click", plan);
    $("#g-upload").addEventListener("change", upload);
    $("#g-canvas").addEventListener("click", click);
    $("#g-canvas").addEventListener("mousemove", hover);
    $("#g-copy").addEventListener("click", (ev) => {
      ev.preventDefault();
      const text = $("#g-json").textContent;
      if (navigator.clipboard) navigator.clipboard.writeText(text).then(() => msg("JSON copied", "ok"), () => msg("copy failed: select the text instead", "error"));
    });
  });
  window.graspPage = { shown, plan };
})();
