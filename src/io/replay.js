// the replay page's script (src/io/replay.rs): draws the ego, the trail and the moving or
// late-appearing obstacles into the scene's map group at the current tick, moves the cursor
// of the time plots, plays, seeks. Names are set with textContent only (never markup).
(function () {
  "use strict";
  var D = JSON.parse(document.getElementById("replay-data").textContent);
  var NS = "http://www.w3.org/2000/svg";
  var map = document.querySelector("#scene svg #map");
  var slider = document.getElementById("time");
  var play = document.getElementById("play");
  var rate = document.getElementById("rate");
  var readout = document.getElementById("readout");
  var plots = document.getElementById("plots-svg");
  var cursor = document.getElementById("plot-cursor");
  var n = D.ticks.length;
  var times = D.ticks.map(function (r) { return r[0]; });
  // as many decimals as the tick needs (0.1 s: one)
  var dec = Math.max(1, Math.min(3, Math.ceil(-Math.log10(D.dt) - 1e-9)));
  slider.max = Math.max(0, n - 1);
  var layer = document.createElementNS(NS, "g");
  layer.setAttribute("id", "replay-layer");
  map.appendChild(layer);
  function el(name, attrs) {
    var e = document.createElementNS(NS, name);
    for (var k in attrs) { e.setAttribute(k, attrs[k]); }
    return e;
  }
  function centre(s) {
    if (!s) { return null; }
    if (s.c) { return [s.c[0], s.c[1]]; }
    var x = 0, y = 0;
    s.p.forEach(function (p) { x += p[0]; y += p[1]; });
    return [x / s.p.length, y / s.p.length];
  }
  var trail = el("polyline", { id: "replay-trail", fill: "none", stroke: "#6a1b9a",
    "stroke-width": 0.25, "stroke-linejoin": "round", opacity: 0.8 });
  layer.appendChild(trail);
  // label size: the scene's label size in pixels, in metres
  var fontM = 11 / D.px_per_m;
  var dyn = D.dynamic.map(function (o) {
    // the track of a moving obstacle over the episode, faint
    if (o.moving) {
      var pts = o.frames.map(centre).filter(function (c) { return c; })
        .map(function (c) { return c[0] + "," + c[1]; });
      layer.appendChild(el("polyline", { "class": "replay-track", points: pts.join(" "),
        fill: "none", stroke: "#bf360c", "stroke-width": 0.12, "stroke-dasharray": "0.6 0.4",
        opacity: 0.5 }));
    }
    var g = el("g", { "class": "replay-obstacle", "data-name": o.name });
    var shape = el("g", {});
    g.appendChild(shape);
    var text = null;
    if (o.moving) {
      text = el("text", { "font-size": fontM.toFixed(3), "text-anchor": "middle",
        fill: "#111111" });
      text.textContent = o.name;
      g.appendChild(text);
    }
    layer.appendChild(g);
    return { o: o, g: g, shape: shape, text: text };
  });
  var ego = el("polygon", { id: "replay-ego", fill: "#43a047", "fill-opacity": 0.85,
    stroke: "#1b5e20", "stroke-width": 0.08 });
  var nose = el("circle", { id: "replay-nose", r: 0.3, fill: "#ffffff" });
  layer.appendChild(ego);
  layer.appendChild(nose);
  function corners(x, y, h) {
    var L = D.ego.length, W = D.ego.width / 2, ro = D.ego.rear_overhang;
    var c = Math.cos(h), s = Math.sin(h);
    var pts = [[-ro, W], [-ro, -W], [L - ro, -W], [L - ro, W]];
    return pts.map(function (p) {
      return (x + p[0] * c - p[1] * s).toFixed(3) + "," + (y + p[0] * s + p[1] * c).toFixed(3);
    }).join(" ");
  }
  function drawShape(d, s) {
    var g = d.shape;
    while (g.firstChild) { g.removeChild(g.firstChild); }
    if (d.text) { d.text.setAttribute("visibility", s ? "visible" : "hidden"); }
    if (!s) { return; }
    var style = { fill: "#ff7043", "fill-opacity": 0.75, stroke: "#bf360c", "stroke-width": 0.08 };
    var e, top;
    if (s.c) {
      e = el("circle", Object.assign({ cx: s.c[0], cy: s.c[1], r: s.c[2] }, style));
      top = s.c[1] + s.c[2];
    } else {
      e = el("polygon", Object.assign({ points: s.p.map(function (p) { return p[0] + "," + p[1]; }).join(" ") }, style));
      top = Math.max.apply(null, s.p.map(function (p) { return p[1]; }));
    }
    g.appendChild(e);
    if (d.text) {
      // the map flips y: flip the label back, just above the shape
      var c = centre(s);
      d.text.setAttribute("transform", "translate(" + c[0].toFixed(3) + " " +
        (top + 0.4 * fontM).toFixed(3) + ") scale(1 -1)");
    }
  }
  // the time plots: cursor and current-value dots
  var X0 = parseFloat(plots.getAttribute("data-x0"));
  var X1 = parseFloat(plots.getAttribute("data-x1"));
  var T1 = parseFloat(plots.getAttribute("data-t1"));
  var COL = { speed: 4, steer: 5, xte: 6 };
  var panels = Array.prototype.map.call(plots.querySelectorAll(".plot-panel"), function (p) {
    return { col: COL[p.id.replace("plot-", "")], dot: p.querySelector(".plot-dot"),
      v0: parseFloat(p.getAttribute("data-v0")), v1: parseFloat(p.getAttribute("data-v1")),
      y0: parseFloat(p.getAttribute("data-y0")), y1: parseFloat(p.getAttribute("data-y1")) };
  });
  function tx(t) { return X0 + Math.max(0, Math.min(1, t / T1)) * (X1 - X0); }
  // the tick nearest to time t [s] (binary search over the recorded times)
  function tickAt(t) {
    if (!(n > 0) || !isFinite(t)) { return 0; }
    var lo = 0, hi = n - 1;
    while (hi - lo > 1) {
      var mid = (lo + hi) >> 1;
      if (times[mid] <= t) { lo = mid; } else { hi = mid; }
    }
    return Math.abs(times[hi] - t) < Math.abs(t - times[lo]) ? hi : lo;
  }
  // the last plan made at or before time t
  function planAt(t) {
    var k = -1;
    D.plans.forEach(function (p, i) { if (p.t <= t + 1e-9) { k = i; } });
    return k;
  }
  var replans = document.getElementById("replans");
  replans.textContent = D.plans.length <= 1 ? "no replans" :
    D.plans.slice(1).map(function (p, i) {
      return "plan " + (i + 1) + "  t " + p.t.toFixed(dec) + " s  " + p.status +
        (p.cause ? "  (" + p.cause + ")" : "");
    }).join("\n");
  var current = 0;
  function show(k) {
    if (n === 0) {
      readout.textContent = "no ticks recorded (outcome " + D.outcome + ")";
      ego.setAttribute("points", corners(D.start[0], D.start[1], D.start[2]));
      return;
    }
    k = Math.max(0, Math.min(n - 1, k | 0));
    current = k;
    var r = D.ticks[k];
    ego.setAttribute("points", corners(r[1], r[2], r[3]));
    var fx = r[1] + (D.ego.length - D.ego.rear_overhang - 0.5) * Math.cos(r[3]);
    var fy = r[2] + (D.ego.length - D.ego.rear_overhang - 0.5) * Math.sin(r[3]);
    nose.setAttribute("cx", fx.toFixed(3));
    nose.setAttribute("cy", fy.toFixed(3));
    var pts = [];
    for (var i = 0; i <= k; i++) { pts.push(D.ticks[i][1] + "," + D.ticks[i][2]); }
    trail.setAttribute("points", pts.join(" "));
    dyn.forEach(function (d) { drawShape(d, d.o.frames[k]); });
    slider.value = k;
    var x = tx(r[0]).toFixed(2);
    cursor.setAttribute("x1", x);
    cursor.setAttribute("x2", x);
    cursor.setAttribute("data-t", r[0].toFixed(dec));
    panels.forEach(function (p) {
      var v = Math.max(p.v0, Math.min(p.v1, r[p.col]));
      p.dot.setAttribute("cx", x);
      p.dot.setAttribute("cy", (p.y0 + (v - p.v0) / (p.v1 - p.v0) * (p.y1 - p.y0)).toFixed(2));
    });
    var inc = D.incidents.filter(function (i) { return i.t <= r[0] + 1e-9; })
      .map(function (i) { return i.label; }).join(", ");
    var pk = planAt(r[0]);
    var pl = D.plans[pk];
    var plan = pk < 0 ? "-" : pk + " at " + pl.t.toFixed(dec) + " s" +
      (pl.status !== "solved" ? " " + pl.status : "") + (pl.cause ? " (" + pl.cause + ")" : "");
    // a value that rounds to zero has no sign ("-0.00" reads as a measured negative)
    function nosign(v, d) { var s = v.toFixed(d); return /^-0\.?0*$/.test(s) ? s.slice(1) : s; }
    readout.textContent =
      "t " + r[0].toFixed(dec) + " s\nspeed       " + nosign(r[4], 2) + " m/s\nsteer       " +
      nosign(r[5], 3) + " rad\ncross-track " + nosign(r[6], 2) + " m\nclearance   " +
      (r[7] < 0 ? "-" : nosign(r[7], 2) + " m") + "\nplan        " + plan +
      (k === n - 1 ? "\noutcome     " + D.outcome : "") + (inc ? "\nincident    " + inc : "");
  }
  var timer = null, last = null, acc = 0;
  function frame(ts) {
    if (timer === null) { return; }
    if (last !== null) { acc += (ts - last) / 1000 * parseFloat(rate.value); }
    last = ts;
    var steps = Math.floor(acc / D.dt);
    if (steps > 0) {
      acc -= steps * D.dt;
      if (current + steps >= n - 1) { show(n - 1); stop(); return; }
      show(current + steps);
    }
    timer = requestAnimationFrame(frame);
  }
  function start() {
    if (current >= n - 1) { show(0); }
    last = null; acc = 0;
    play.textContent = "Pause";
    timer = requestAnimationFrame(frame);
  }
  function stop() {
    if (timer !== null) { cancelAnimationFrame(timer); }
    timer = null;
    play.textContent = "Play";
  }
  function seek(t) { stop(); show(tickAt(t)); }
  play.addEventListener("click", function () { if (timer === null) { start(); } else { stop(); } });
  slider.addEventListener("input", function () { stop(); show(parseInt(slider.value, 10)); });
  // click or drag on the plots: seek to the time under the pointer
  function plotTime(e) {
    var m = plots.getScreenCTM();
    if (!m) { return NaN; }
    var p = plots.createSVGPoint();
    p.x = e.clientX; p.y = e.clientY;
    var q = p.matrixTransform(m.inverse());
    return (q.x - X0) / (X1 - X0) * T1;
  }
  var dragging = false;
  plots.addEventListener("pointerdown", function (e) {
    dragging = true;
    // keep the drag when the pointer leaves the plots (no capture for a synthetic pointer)
    try { plots.setPointerCapture(e.pointerId); } catch (err) { /* drag within the plots */ }
    seek(plotTime(e));
  });
  plots.addEventListener("pointermove", function (e) { if (dragging) { seek(plotTime(e)); } });
  plots.addEventListener("pointerup", function () { dragging = false; });
  plots.addEventListener("pointercancel", function () { dragging = false; });
  document.addEventListener("keydown", function (e) {
    if (e.key === " ") { e.preventDefault(); play.click(); }
    else if (e.key === "ArrowRight") { stop(); show(current + 1); }
    else if (e.key === "ArrowLeft") { stop(); show(current - 1); }
  });
  window.prrtcReplay = { show: show, seek: seek, tickAt: tickAt, ticks: n, play: start, pause: stop };
  var at = new URLSearchParams(window.location.search).get("t");
  show(at !== null ? tickAt(parseFloat(at)) : 0);
  // what the page's checks read: its scroll size, the window's size, and which of the
  // main boxes overflow (none should, at 1400 x 900 and larger)
  function fit() {
    var de = document.documentElement, b = document.body;
    b.setAttribute("data-page-size", de.scrollWidth + "x" + de.scrollHeight);
    b.setAttribute("data-window-size", window.innerWidth + "x" + window.innerHeight);
    b.setAttribute("data-overflow", ["main", "panel", "plots"].filter(function (id) {
      var e = document.getElementById(id);
      return e.scrollHeight > e.clientHeight + 1 || e.scrollWidth > e.clientWidth + 1;
    }).join(" "));
  }
  fit();
  window.addEventListener("resize", fit);
  document.body.setAttribute("data-replay-ready", "true");
})();
