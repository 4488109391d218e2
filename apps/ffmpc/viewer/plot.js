// Plots drawn on a <canvas> by the pages of `ffmpc view` (no plotting library): time series with
// a cursor (the replay page) and scatter plots (the study page).
"use strict";

var ffmpcPlot = (function () {
  var PAD = { left: 58, right: 12, top: 22, bottom: 30 };

  function niceTicks(lo, hi, count) {
    var span = hi - lo;
    if (!(span > 0)) return [lo];
    var step = Math.pow(10, Math.floor(Math.log10(span / count)));
    var err = (count * step) / span;
    if (err <= 0.15) step *= 10;
    else if (err <= 0.35) step *= 5;
    else if (err <= 0.75) step *= 2;
    var ticks = [];
    for (var v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) ticks.push(v);
    return ticks;
  }

  function formatTick(v) {
    var a = Math.abs(v);
    if (a !== 0 && (a < 1e-3 || a >= 1e5)) return v.toExponential(1);
    return String(Math.round(v * 1e6) / 1e6);
  }

  // The first index i with t[i] >= x (t sorted), in [0, t.length].
  function lowerBound(t, x) {
    var lo = 0, hi = t.length;
    while (lo < hi) {
      var mid = (lo + hi) >> 1;
      if (t[mid] < x) lo = mid + 1; else hi = mid;
    }
    return lo;
  }

  // Sizes the canvas's bitmap to its box on screen; returns its 2D context in CSS pixels.
  function prepare(canvas) {
    var ratio = window.devicePixelRatio || 1;
    var w = Math.max(1, canvas.clientWidth), h = Math.max(1, canvas.clientHeight);
    if (canvas.width !== Math.round(w * ratio) || canvas.height !== Math.round(h * ratio)) {
      canvas.width = Math.round(w * ratio);
      canvas.height = Math.round(h * ratio);
    }
    var ctx = canvas.getContext("2d");
    ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
    ctx.clearRect(0, 0, w, h);
    return { ctx: ctx, w: w, h: h };
  }

  function drawAxes(ctx, box, xr, yr, title, xlabel) {
    ctx.strokeStyle = "#ccc";
    ctx.fillStyle = "#555";
    ctx.lineWidth = 1;
    ctx.font = "11px system-ui, sans-serif";
    ctx.textAlign = "right";
    ctx.textBaseline = "middle";
    niceTicks(yr[0], yr[1], 5).forEach(function (v) {
      var y = box.y(v);
      ctx.beginPath(); ctx.moveTo(PAD.left, y); ctx.lineTo(box.w - PAD.right, y); ctx.stroke();
      ctx.fillText(formatTick(v), PAD.left - 4, y);
    });
    ctx.textAlign = "center";
    ctx.textBaseline = "top";
    niceTicks(xr[0], xr[1], Math.max(2, Math.floor((box.w - PAD.left) / 80))).forEach(function (v) {
      var x = box.x(v);
      ctx.beginPath(); ctx.moveTo(x, PAD.top); ctx.lineTo(x, box.h - PAD.bottom); ctx.stroke();
      ctx.fillText(formatTick(v), x, box.h - PAD.bottom + 3);
    });
    ctx.fillStyle = "#222";
    ctx.textAlign = "left";
    ctx.font = "12px system-ui, sans-serif";
    ctx.fillText(title, PAD.left, 4);
    if (xlabel) {
      ctx.textAlign = "right";
      ctx.fillStyle = "#555";
      ctx.fillText(xlabel, box.w - PAD.right, box.h - 14);
    }
  }

  function frame(w, h, xr, yr) {
    var iw = Math.max(1, w - PAD.left - PAD.right), ih = Math.max(1, h - PAD.top - PAD.bottom);
    return {
      w: w, h: h,
      x: function (v) { return PAD.left + ((v - xr[0]) / (xr[1] - xr[0])) * iw; },
      y: function (v) { return PAD.top + (1 - (v - yr[0]) / (yr[1] - yr[0])) * ih; },
      tAt: function (px) { return xr[0] + ((px - PAD.left) / iw) * (xr[1] - xr[0]); }
    };
  }

  function padRange(lo, hi) {
    if (!isFinite(lo) || !isFinite(hi)) return [0, 1];
    if (hi - lo < 1e-12) { var m = Math.abs(lo) * 0.05 + 1e-3; return [lo - m, hi + m]; }
    var p = (hi - lo) * 0.06;
    return [lo - p, hi + p];
  }

  // Time-series plots sharing one time window and one cursor. Each series keeps every sample:
  // where more than two fall in a pixel column, the column's minimum and maximum are drawn.
  function TimeGroup(range, onPick) {
    this.full = range.slice();
    this.view = range.slice();
    this.cursor = range[0];
    this.plots = [];
    this.onPick = onPick;
  }
  TimeGroup.prototype.add = function (canvas, options) {
    var plot = new TimePlot(this, canvas, options);
    this.plots.push(plot);
    return plot;
  };
  TimeGroup.prototype.draw = function () { this.plots.forEach(function (p) { p.draw(); }); };
  TimeGroup.prototype.setCursor = function (t) { this.cursor = t; this.draw(); };
  TimeGroup.prototype.setView = function (lo, hi) {
    var span = this.full[1] - this.full[0];
    var w = Math.min(span, Math.max(hi - lo, span * 1e-5));
    lo = Math.max(this.full[0], Math.min(lo, this.full[1] - w));
    this.view = [lo, lo + w];
    this.draw();
  };

  function TimePlot(group, canvas, options) {
    this.group = group;
    this.canvas = canvas;
    this.title = options.title;
    this.unit = options.unit || "";
    this.series = options.series;  // [{name, t, y, color}]
    this.empty = options.empty || "no data";
    var self = this, drag = null;
    canvas.addEventListener("wheel", function (e) {
      e.preventDefault();
      var b = self.box, v = group.view;
      if (!b) return;
      var at = b.tAt(e.offsetX), k = Math.exp(e.deltaY * 0.002);
      group.setView(at - (at - v[0]) * k, at + (v[1] - at) * k);
    }, { passive: false });
    canvas.addEventListener("mousedown", function (e) {
      drag = { x: e.offsetX, view: group.view.slice(), moved: false };
    });
    canvas.addEventListener("mousemove", function (e) {
      if (!drag || !self.box) return;
      var dt = self.box.tAt(drag.x) - self.box.tAt(e.offsetX);
      if (Math.abs(e.offsetX - drag.x) > 3) drag.moved = true;
      if (drag.moved) group.setView(drag.view[0] + dt, drag.view[1] + dt);
    });
    window.addEventListener("mouseup", function (e) {
      if (drag && !drag.moved && e.target === canvas && self.box) {
        group.onPick(self.box.tAt(e.offsetX));
      }
      drag = null;
    });
    canvas.addEventListener("dblclick", function () {
      group.setView(group.full[0], group.full[1]);
    });
  }

  TimePlot.prototype.draw = function () {
    var g = this.group, v = g.view, p = prepare(this.canvas), ctx = p.ctx;
    var lo = Infinity, hi = -Infinity, ranges = [];
    this.series.forEach(function (s) {
      var a = Math.max(0, lowerBound(s.t, v[0]) - 1), b = Math.min(s.t.length, lowerBound(s.t, v[1]) + 1);
      ranges.push([a, b]);
      for (var i = a; i < b; ++i) {
        var y = s.y[i];
        if (y === null || !isFinite(y)) continue;
        if (y < lo) lo = y;
        if (y > hi) hi = y;
      }
    });
    var yr = padRange(lo, hi);
    var box = frame(p.w, p.h, v, yr);
    this.box = box;
    drawAxes(ctx, box, v, yr, this.title + (this.unit ? " (" + this.unit + ")" : ""), "t (s)");
    if (!this.series.length || !isFinite(lo)) {
      ctx.fillStyle = "#999";
      ctx.textAlign = "center";
      ctx.fillText(this.empty, p.w / 2, p.h / 2);
    }
    ctx.save();
    ctx.beginPath();
    ctx.rect(PAD.left, PAD.top, p.w - PAD.left - PAD.right, p.h - PAD.top - PAD.bottom);
    ctx.clip();
    var legendX = p.w - PAD.right;
    // The first series at the bottom, the last on top.
    for (var k = 0; k < this.series.length; ++k) {
      var s = this.series[k], r = ranges[k];
      ctx.strokeStyle = s.color;
      ctx.lineWidth = 1.25;
      ctx.beginPath();
      var column = null, cmin = 0, cmax = 0, first = true;
      var flush = function () {
        if (column === null) return;
        if (first) { ctx.moveTo(column, box.y(cmin)); first = false; }
        ctx.lineTo(column, box.y(cmin));
        if (cmax !== cmin) ctx.lineTo(column, box.y(cmax));
      };
      for (var i = r[0]; i < r[1]; ++i) {
        var y = s.y[i];
        if (y === null || !isFinite(y)) continue;
        var x = Math.round(box.x(s.t[i]));
        if (x !== column) { flush(); column = x; cmin = y; cmax = y; }
        else { if (y < cmin) cmin = y; if (y > cmax) cmax = y; }
      }
      flush();
      ctx.stroke();
    }
    ctx.restore();
    ctx.font = "11px system-ui, sans-serif";
    ctx.textAlign = "right";
    ctx.textBaseline = "top";
    for (var j = this.series.length - 1; j >= 0; --j) {
      var name = this.series[j].name;
      ctx.fillStyle = this.series[j].color;
      ctx.fillText(name, legendX, 5);
      legendX -= ctx.measureText(name).width + 12;
    }
    var cx = box.x(g.cursor);
    if (cx >= PAD.left - 0.5 && cx <= p.w - PAD.right + 0.5) {
      ctx.strokeStyle = "#d22";
      ctx.lineWidth = 1;
      ctx.beginPath(); ctx.moveTo(cx, PAD.top); ctx.lineTo(cx, p.h - PAD.bottom); ctx.stroke();
    }
    this.canvas.setAttribute("data-cursor-time", String(g.cursor));
  };

  // A scatter plot of points {x, y, series, label, href}: one colour per series, the series'
  // means joined by a line, a point's run named on hover and opened on click.
  function Scatter(canvas, options) {
    this.canvas = canvas;
    this.title = options.title;
    this.xlabel = options.xlabel;
    this.points = options.points;
    this.colors = options.colors;
    this.hover = null;
    var self = this;
    canvas.addEventListener("mousemove", function (e) {
      var best = null, bestD = 64;
      self.points.forEach(function (pt) {
        if (!self.box) return;
        var dx = self.box.x(pt.x) - e.offsetX, dy = self.box.y(pt.y) - e.offsetY;
        if (dx * dx + dy * dy < bestD) { bestD = dx * dx + dy * dy; best = pt; }
      });
      if (best !== self.hover) { self.hover = best; self.draw(); }
      canvas.style.cursor = best && best.href ? "pointer" : "default";
    });
    canvas.addEventListener("click", function () {
      if (self.hover && self.hover.href) window.location.href = self.hover.href;
    });
  }
  Scatter.prototype.draw = function () {
    var p = prepare(this.canvas), ctx = p.ctx, self = this;
    var xs = this.points.map(function (q) { return q.x; });
    var ys = this.points.map(function (q) { return q.y; });
    var xr = padRange(Math.min.apply(null, xs), Math.max.apply(null, xs));
    var yr = padRange(Math.min.apply(null, ys), Math.max.apply(null, ys));
    var box = frame(p.w, p.h, xr, yr);
    this.box = box;
    drawAxes(ctx, box, xr, yr, this.title, this.xlabel);
    var series = {};
    this.points.forEach(function (q) { (series[q.series] = series[q.series] || []).push(q); });
    var names = Object.keys(series);
    names.forEach(function (name) {
      var byX = {};
      series[name].forEach(function (q) { (byX[q.x] = byX[q.x] || []).push(q.y); });
      var mx = Object.keys(byX).map(Number).sort(function (a, b) { return a - b; });
      ctx.strokeStyle = self.colors[name];
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      mx.forEach(function (x, i) {
        var m = byX[x].reduce(function (a, b) { return a + b; }, 0) / byX[x].length;
        if (i === 0) ctx.moveTo(box.x(x), box.y(m)); else ctx.lineTo(box.x(x), box.y(m));
      });
      ctx.stroke();
      series[name].forEach(function (q) {
        ctx.fillStyle = self.colors[name];
        ctx.beginPath();
        ctx.arc(box.x(q.x), box.y(q.y), q === self.hover ? 5 : 3.5, 0, 2 * Math.PI);
        ctx.fill();
        if (q.href) {
          ctx.strokeStyle = "#222";
          ctx.lineWidth = 0.8;
          ctx.stroke();
        }
      });
    });
    ctx.font = "11px system-ui, sans-serif";
    ctx.textBaseline = "top";
    ctx.textAlign = "left";
    names.forEach(function (name, i) {
      ctx.fillStyle = self.colors[name];
      ctx.fillText("● " + name, PAD.left + 6, PAD.top + 4 + 14 * i);
    });
    if (this.hover) {
      var h = this.hover;
      ctx.fillStyle = "#222";
      ctx.textAlign = "right";
      ctx.fillText(h.label + (h.href ? " (click: replay)" : ""), p.w - PAD.right, PAD.top + 4);
    }
  };

  var palette = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2",
                 "#17becf", "#7f7f7f", "#bcbd22"];

  return { TimeGroup: TimeGroup, Scatter: Scatter, lowerBound: lowerBound, palette: palette };
})();
