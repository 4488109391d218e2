// The dashboard of `ffmpc view STUDY_DIR` (docs/viewer.md): E_λ, E_P and t_break of every run
// against the tilt or a swept key, one series per variant; a point opens its run's replay when
// the run kept its log. window.ffmpc holds the test hooks (ready, points).
"use strict";

(function () {
  var D = window.FFMPC_DATA;
  var hooks = { ready: false, points: [] };
  window.ffmpc = hooks;
  var METRICS = [["E_lambda_N", "E_λ (N)"], ["E_P_mm", "E_P (mm)"], ["t_break_pct", "t_break (%)"]];

  function valueText(v) { return typeof v === "string" ? v : JSON.stringify(v); }

  // "tilt_deg" and every swept key, each with the runs' values on a numeric axis (a key whose
  // values are not numbers is drawn at the index of its sorted values).
  function axes() {
    var keys = ["tilt_deg"];
    D.runs.forEach(function (r) {
      Object.keys(r.sweep || {}).forEach(function (k) { if (keys.indexOf(k) < 0) keys.push(k); });
    });
    return keys.map(function (key) {
      var values = D.runs.map(function (r) { return key === "tilt_deg" ? r.tilt_deg : (r.sweep || {})[key]; });
      var numeric = values.every(function (v) { return typeof v === "number"; });
      var distinct = values.map(valueText).filter(function (v, i, a) { return a.indexOf(v) === i; }).sort();
      return {
        key: key, label: key === "tilt_deg" ? "table tilt (deg)" : key, distinct: distinct.length,
        x: function (r) {
          var v = key === "tilt_deg" ? r.tilt_deg : (r.sweep || {})[key];
          return numeric ? v : distinct.indexOf(valueText(v));
        }
      };
    });
  }

  // The series of a run: its variant, with PID on or off when the study has both, and the swept
  // values that are not on the x axis.
  function seriesOf(r, xKey, bothPid) {
    var name = r.variant;
    Object.keys(r.sweep || {}).forEach(function (k) {
      if (k !== xKey) name += " " + k + "=" + valueText(r.sweep[k]);
    });
    if (bothPid) name += r.pid ? " (PID)" : " (no PID)";
    return name;
  }

  var plots = [];
  function draw(axis) {
    var panels = document.getElementById("panels");
    panels.innerHTML = "";
    plots = [];
    hooks.points = [];
    var bothPid = D.runs.some(function (r) { return r.pid; }) && D.runs.some(function (r) { return !r.pid; });
    var colors = {}, n = 0;
    D.runs.forEach(function (r) {
      var s = seriesOf(r, axis.key, bothPid);
      if (!(s in colors)) colors[s] = ffmpcPlot.palette[n++ % ffmpcPlot.palette.length];
    });
    METRICS.forEach(function (m) {
      var points = [];
      D.runs.forEach(function (r) {
        if (typeof r[m[0]] !== "number") return;
        var p = { run: r.name, series: seriesOf(r, axis.key, bothPid), x: axis.x(r), y: r[m[0]],
                  metric: m[0], href: r.href, label: r.name };
        points.push(p);
        hooks.points.push({ run: p.run, series: p.series, x: p.x, y: p.y, metric: p.metric, href: p.href });
      });
      var canvas = document.createElement("canvas");
      canvas.className = "plot";
      canvas.id = "plot-" + m[0];
      panels.appendChild(canvas);
      var plot = new ffmpcPlot.Scatter(canvas, { title: m[1], xlabel: axis.label, points: points, colors: colors });
      plots.push(plot);
    });
    // Drawn once every panel is in: each canvas takes its bitmap from its box, which the panels
    // added after it still narrow.
    plots.forEach(function (p) { p.draw(); });
  }

  function table() {
    var t = document.createElement("table");
    var head = t.insertRow();
    ["run", "E_λ (N)", "E_P (mm)", "t_break (%)", "λ_max (N)", "replay"].forEach(function (h) {
      var th = document.createElement("th");
      th.textContent = h;
      head.appendChild(th);
    });
    D.runs.forEach(function (r) {
      var row = t.insertRow();
      row.insertCell().textContent = r.name + (r.ok === false ? " (failed)" : "");
      ["E_lambda_N", "E_P_mm", "t_break_pct", "lambda_max_N"].forEach(function (k) {
        row.insertCell().textContent = typeof r[k] === "number" ? r[k].toFixed(3) : "—";
      });
      var cell = row.insertCell();
      if (r.href) {
        var a = document.createElement("a");
        a.href = r.href;
        a.textContent = "replay";
        cell.appendChild(a);
      } else {
        cell.textContent = "no log";
      }
    });
    document.getElementById("runs-table").appendChild(t);
  }

  function start() {
    var s = D.study || {};
    document.getElementById("title").textContent = "ffmpc study: " + (s.config || D.name);
    var replays = D.runs.filter(function (r) { return r.href; }).length;
    document.getElementById("facts").textContent =
      D.runs.length + " runs, " + replays + " with a replay" +
      (replays < D.runs.length ? " (`ffmpc study --keep-logs` keeps every run's log)" : "");
    var all = axes();
    var select = document.getElementById("x-key");
    all.forEach(function (a, i) {
      var o = document.createElement("option");
      o.value = String(i);
      o.textContent = a.label;
      select.appendChild(o);
    });
    // The tilt, unless it has one value and a swept key has more.
    var chosen = 0;
    if (all[0].distinct < 2) {
      for (var i = 1; i < all.length; ++i) if (all[i].distinct > 1) { chosen = i; break; }
    }
    select.value = String(chosen);
    select.addEventListener("change", function () { draw(all[Number(select.value)]); });
    draw(all[chosen]);
    table();
    window.addEventListener("resize", function () { plots.forEach(function (p) { p.draw(); }); });
    hooks.ready = true;
  }

  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", start);
  else start();
})();
