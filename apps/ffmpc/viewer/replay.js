// The replay page of `ffmpc view RUN_DIR` (docs/viewer.md): the robot posed from the run's
// joint positions, the table, the reference path, the measured trail, the contact force and the
// MPC's plan at the replay time, and plots of the whole run with a cursor at that time.
// window.ffmpc holds the test hooks (ready, frames, time, setTime, scene, THREE).
"use strict";

(function () {
  var D = window.FFMPC_DATA;
  var hooks = { ready: false, frames: 0, time: 0, scene: null, THREE: window.THREE };
  window.ffmpc = hooks;

  var FORCE_SCALE = 0.002;  // m of arrow per N: 50 N is 10 cm
  var log = D.log;
  var t0 = log.t[0], t1 = log.t[log.t.length - 1];

  // The last row at or before t (log.csv's rows are the plant's state after each cycle).
  function rowAt(t) {
    return Math.max(0, ffmpcPlot.lowerBound(log.t, t + 1e-12) - 1);
  }

  function facts() {
    var s = D.summary || {};
    var items = [D.formulation || "", D.robot.drawing];
    function metric(key, label, unit) {
      if (typeof s[key] === "number") items.push(label + " " + s[key].toFixed(3) + " " + unit);
    }
    metric("E_P_mm", "E_P", "mm");
    metric("E_lambda_N", "E_λ", "N");
    metric("lambda_max_N", "λ_max", "N");
    metric("t_break_pct", "t_break", "%");
    items.push(log.t.length + " rows, every " + D.frames.stride + " posed in 3D");
    if (D.plans) {
      items.push(D.plans.records + " plans" + (D.plans.every > 1 ? ", every " + D.plans.every + " drawn" : ""));
    } else {
      items.push("no plans.bin ([log] plans = true logs them)");
    }
    if (!D.summary) items.push("no summary.json: the run did not finish");
    document.getElementById("title").textContent = "ffmpc replay: " + D.name;
    var box = document.getElementById("facts");
    items.forEach(function (text) {
      if (!text) return;
      var span = document.createElement("span");
      span.textContent = text;
      box.appendChild(span);
    });
  }

  // ---- Plots ------------------------------------------------------------------------------
  var group = null;
  function buildPlots() {
    group = new ffmpcPlot.TimeGroup([t0, t1], function (t) { setTime(t); });
    group.add(document.getElementById("plot-force"), {
      title: "normal force", unit: "N",
      series: [
        { name: "measured", t: log.t, y: log.lambda_meas_z, color: "#bbbbbb" },
        { name: "true", t: log.t, y: log.lambda_true_z, color: "#1f77b4" },
        { name: "reference", t: log.t, y: log.lambda_ref_z, color: "#2ca02c" }
      ]
    });
    var ex = [], ey = [], e = [];
    for (var i = 0; i < log.t.length; ++i) {
      ex.push((log.p_x[i] - log.pref_x[i]) * 1e3);
      ey.push((log.p_y[i] - log.pref_y[i]) * 1e3);
      e.push(Math.hypot(ex[i], ey[i]));
    }
    group.add(document.getElementById("plot-error"), {
      title: "position error p − p_ref", unit: "mm",
      series: [
        { name: "x", t: log.t, y: ex, color: "#ff7f0e" },
        { name: "y", t: log.t, y: ey, color: "#9467bd" },
        { name: "|xy|", t: log.t, y: e, color: "#d62728" }
      ]
    });
    group.add(document.getElementById("plot-solve"), {
      title: "solve time", unit: "ms", empty: "no timing.csv",
      series: D.timing ? [{ name: "solve", t: D.timing.t, y: D.timing.solve_ms, color: "#8c564b" }] : []
    });
    window.addEventListener("resize", function () { group.draw(); });
  }

  // ---- 3D scene ---------------------------------------------------------------------------
  var THREE = window.THREE;
  var renderer = null, camera = null, controls = null, scene = null;
  var links = [], marker = null, forceArrow = null, trail = null, planLine = null;
  var planArrows = [];
  var tmpQa = null, tmpQb = null;

  function material(color, opacity) {
    return new THREE.MeshStandardMaterial({
      color: color, roughness: 0.6, metalness: 0.1,
      transparent: opacity < 1, opacity: opacity
    });
  }

  function decode(base64) {
    var text = atob(base64);
    var bytes = new Uint8Array(text.length);
    for (var i = 0; i < text.length; ++i) bytes[i] = text.charCodeAt(i);
    return bytes;
  }

  function placed(object, origin) {
    object.position.set(origin[0], origin[1], origin[2]);
    object.quaternion.set(origin[3], origin[4], origin[5], origin[6]);
    return object;
  }

  // A capsule along z (three.js r111 has no CapsuleGeometry): a cylinder and two spheres.
  function capsule(radius, length, mat) {
    var g = new THREE.Group();
    var c = new THREE.Mesh(new THREE.CylinderGeometry(radius, radius, length, 24), mat);
    c.rotation.x = Math.PI / 2;
    g.add(c);
    [-length / 2, length / 2].forEach(function (z) {
      var s = new THREE.Mesh(new THREE.SphereGeometry(radius, 24, 12), mat);
      s.position.z = z;
      g.add(s);
    });
    return g;
  }

  function shapeObject(shape, mat, meshes) {
    switch (shape.type) {
      case "box":
        return placed(new THREE.Mesh(new THREE.BoxGeometry(shape.size[0], shape.size[1], shape.size[2]), mat), shape.origin);
      case "sphere":
        return placed(new THREE.Mesh(new THREE.SphereGeometry(shape.radius, 24, 16), mat), shape.origin);
      case "cylinder":
        return placed(capsule(shape.radius, shape.length, mat), shape.origin);
      case "segment": {
        var a = new THREE.Vector3().fromArray(shape.from), b = new THREE.Vector3().fromArray(shape.to);
        var length = a.distanceTo(b);
        var g = capsule(shape.radius, length, mat);
        g.position.copy(a).add(b).multiplyScalar(0.5);
        if (length > 0) {
          g.quaternion.setFromUnitVectors(new THREE.Vector3(0, 0, 1), b.clone().sub(a).normalize());
        }
        return g;
      }
      case "mesh": {
        var m = meshes[shape.mesh], object;
        if (m.format === "stl") {
          object = new THREE.Mesh(new THREE.STLLoader().parse(decode(m.base64).buffer), mat);
        } else {
          var scene = new THREE.ColladaLoader().parse(new TextDecoder().decode(decode(m.base64)), "").scene;
          // URDF meshes are in the link's frame, z up: undo the loader's Z_UP to Y_UP turn.
          scene.rotation.set(0, 0, 0);
          object = scene;
        }
        object.scale.set(shape.scale[0], shape.scale[1], shape.scale[2]);
        return placed(object, shape.origin);
      }
    }
    return new THREE.Group();
  }

  function buildRobot() {
    var colors = { visual: 0xb8b8c0, collision: 0xe8a33c, inertial: 0x5b8fd6 };
    D.robot.links.forEach(function (link) {
      var g = new THREE.Group();
      g.name = "link:" + link.name;
      var mat = material(colors[link.source] || 0xaaaaaa, 1);
      link.shapes.forEach(function (shape) { g.add(shapeObject(shape, mat, D.robot.meshes)); });
      scene.add(g);
      links.push(g);
    });
  }

  function buildTable() {
    if (!D.table) return;
    var tilt = D.table.tilt_deg * Math.PI / 180, thickness = 0.02;
    var top = new THREE.Mesh(new THREE.BoxGeometry(0.9, 0.9, thickness), material(0xc9b28f, 0.8));
    var normal = new THREE.Vector3(0, -Math.sin(tilt), Math.cos(tilt));
    top.position.fromArray(D.table.position).addScaledVector(normal, -thickness / 2);
    top.rotation.x = tilt;
    top.name = "table";
    scene.add(top);
  }

  function line(points, color, dashed) {
    var geometry = new THREE.BufferGeometry();
    geometry.setAttribute("position", new THREE.Float32BufferAttribute(points, 3));
    var mat = dashed ? new THREE.LineDashedMaterial({ color: color, dashSize: 0.01, gapSize: 0.006 })
                     : new THREE.LineBasicMaterial({ color: color });
    var l = new THREE.Line(geometry, mat);
    if (dashed) l.computeLineDistances();
    scene.add(l);
    return l;
  }

  function buildPaths() {
    var stride = D.frames.stride, reference = [], measured = [];
    for (var i = 0; i < log.t.length; i += stride) {
      reference.push(log.pref_x[i], log.pref_y[i], log.pref_z[i]);
      measured.push(log.p_x[i], log.p_y[i], log.p_z[i]);
    }
    onTop(line(reference, 0x2ca02c, true)).name = "reference";
    trail = onTop(line(measured, 0x1f77b4, false));
    trail.name = "trail";
    marker = new THREE.Mesh(new THREE.SphereGeometry(0.008, 20, 12),
                            new THREE.MeshBasicMaterial({ color: 0xd62728 }));
    marker.name = "end_effector";
    scene.add(onTop(marker));
    forceArrow = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), 0.1, 0xd62728, 0.02, 0.012);
    forceArrow.name = "contact_force";
    scene.add(onTop(forceArrow));
    if (D.plans) {
      var nodes = D.plans.nodes;
      planLine = onTop(line(new Array(nodes * 3).fill(0), 0xff7f0e, false));
      planLine.name = "plan";
      for (var k = 0; k < nodes; ++k) {
        var a = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), 0.1, 0xff7f0e, 0.012, 0.008);
        a.name = "plan_force_" + k;
        scene.add(onTop(a));
        planArrows.push(a);
      }
    }
  }

  function legend() {
    var rows = [["#d62728", "end effector, true contact force (" + FORCE_SCALE * 1e3 + " mm/N)"],
                ["#1f77b4", "measured trail"], ["#2ca02c", "reference"]];
    if (D.plans) rows.push(["#ff7f0e", "MPC plan: predicted path and force"]);
    var box = document.getElementById("legend");
    rows.forEach(function (r) {
      var div = document.createElement("div");
      var i = document.createElement("i");
      i.style.background = r[0];
      div.appendChild(i);
      div.appendChild(document.createTextNode(r[1]));
      box.appendChild(div);
    });
  }

  // Markers, arrows and paths are drawn over the robot and the table (the contact point is
  // inside the tool's collision sphere).
  function onTop(object) {
    object.renderOrder = 10;
    object.traverse(function (o) {
      if (o.material) { o.material.depthTest = false; o.material.transparent = true; }
    });
    return object;
  }

  function setArrow(arrow, origin, force) {
    var length = force.length() * FORCE_SCALE;
    arrow.visible = length > 1e-4;
    if (!arrow.visible) return;
    arrow.position.copy(origin);
    arrow.setDirection(force.clone().normalize());
    arrow.setLength(length, Math.min(0.02, length * 0.4), Math.min(0.012, length * 0.25));
  }

  function poseRobot(t) {
    var ft = D.frames.t, poses = D.frames.poses;
    var i = Math.min(ft.length - 1, Math.max(0, ffmpcPlot.lowerBound(ft, t) - 1));
    var j = Math.min(ft.length - 1, i + 1);
    var w = j > i && t > ft[i] ? Math.min(1, (t - ft[i]) / (ft[j] - ft[i])) : 0;
    links.forEach(function (g, k) {
      var a = poses[i][k], b = poses[j][k];
      g.position.set(a[0] + (b[0] - a[0]) * w, a[1] + (b[1] - a[1]) * w, a[2] + (b[2] - a[2]) * w);
      tmpQa.set(a[3], a[4], a[5], a[6]);
      tmpQb.set(b[3], b[4], b[5], b[6]);
      THREE.Quaternion.slerp(tmpQa, tmpQb, g.quaternion, w);
    });
  }

  function poseScene(t) {
    poseRobot(t);
    var r = rowAt(t);
    var p = new THREE.Vector3(log.p_x[r], log.p_y[r], log.p_z[r]);
    marker.position.copy(p);
    setArrow(forceArrow, p, new THREE.Vector3(0, 0, log.lambda_true_z[r]));
    trail.geometry.setDrawRange(0, Math.floor(r / D.frames.stride) + 1);
    if (D.plans) {
      var n = D.plans.nodes;
      var k = Math.max(0, ffmpcPlot.lowerBound(D.plans.t, t + 1e-12) - 1);
      var visible = D.plans.t.length > 0 && D.plans.t[k] <= t + 1e-12;
      var pos = planLine.geometry.attributes.position;
      for (var m = 0; m < n; ++m) {
        var o = (k * n + m) * 3;
        pos.setXYZ(m, D.plans.p[o], D.plans.p[o + 1], D.plans.p[o + 2]);
        setArrow(planArrows[m], new THREE.Vector3(D.plans.p[o], D.plans.p[o + 1], D.plans.p[o + 2]),
                 new THREE.Vector3(D.plans.lambda[o], D.plans.lambda[o + 1], D.plans.lambda[o + 2]));
        planArrows[m].visible = planArrows[m].visible && visible;
      }
      pos.needsUpdate = true;
      planLine.geometry.computeBoundingSphere();
      planLine.visible = visible;
    }
  }

  function buildScene() {
    var container = document.getElementById("scene");
    try {
      renderer = new THREE.WebGLRenderer({ antialias: true });
    } catch (e) {
      var message = document.createElement("p");
      message.className = "message";
      message.textContent = "No WebGL in this browser: the 3D replay is off (" + e.message + ").";
      container.appendChild(message);
      return false;
    }
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    container.appendChild(renderer.domElement);
    scene = new THREE.Scene();
    scene.background = new THREE.Color(0xf0f0ee);
    hooks.scene = scene;
    camera = new THREE.PerspectiveCamera(40, 1, 0.01, 20);
    camera.up.set(0, 0, 1);
    var focus = D.table ? new THREE.Vector3().fromArray(D.table.position) : new THREE.Vector3(0.4, 0, 0.3);
    focus.x -= 0.2;
    focus.z += 0.2;
    camera.position.set(focus.x + 0.8, focus.y - 1.2, focus.z + 0.55);
    controls = new THREE.OrbitControls(camera, renderer.domElement);
    controls.target.copy(focus);
    controls.update();
    scene.add(new THREE.HemisphereLight(0xffffff, 0x888877, 0.75));
    var sun = new THREE.DirectionalLight(0xffffff, 0.6);
    sun.position.set(1, -1, 2);
    scene.add(sun);
    var grid = new THREE.GridHelper(2, 20, 0xbbbbbb, 0xdddddd);
    grid.rotation.x = Math.PI / 2;
    scene.add(grid);
    scene.add(new THREE.AxesHelper(0.2));
    tmpQa = new THREE.Quaternion();
    tmpQb = new THREE.Quaternion();
    buildTable();
    buildRobot();
    buildPaths();
    legend();
    return true;
  }

  function resize() {
    if (!renderer) return;
    var c = document.getElementById("scene");
    renderer.setSize(c.clientWidth, c.clientHeight);
    camera.aspect = c.clientWidth / Math.max(1, c.clientHeight);
    camera.updateProjectionMatrix();
  }

  // ---- Time -------------------------------------------------------------------------------
  var slider = null, label = null, playing = false, speed = 1, last = null;

  function setTime(t) {
    t = Math.min(t1, Math.max(t0, Number(t)));
    hooks.time = t;
    if (Number(slider.value) !== t) slider.value = String(t);
    label.textContent = t.toFixed(3) + " s";
    if (scene) poseScene(t);
    group.setCursor(t);
  }
  hooks.setTime = setTime;

  function tick(now) {
    if (playing && last !== null) {
      var t = hooks.time + ((now - last) / 1000) * speed;
      if (t >= t1) { t = t1; setPlaying(false); }
      setTime(t);
    }
    last = now;
    if (renderer) {
      renderer.render(scene, camera);
      hooks.frames += 1;
      hooks.ready = true;
    }
    requestAnimationFrame(tick);
  }

  function setPlaying(on) {
    playing = on;
    document.getElementById("play").textContent = on ? "Pause" : "Play";
  }

  function start() {
    facts();
    buildPlots();
    slider = document.getElementById("time-slider");
    label = document.getElementById("time-label");
    slider.min = String(t0);
    slider.max = String(t1);
    slider.addEventListener("input", function () { setTime(Number(slider.value)); });
    document.getElementById("play").addEventListener("click", function () {
      if (!playing && hooks.time >= t1) setTime(t0);
      setPlaying(!playing);
    });
    document.getElementById("speed").addEventListener("change", function (e) {
      speed = Number(e.target.value);
    });
    document.addEventListener("keydown", function (e) {
      if (e.key === " " && e.target.tagName !== "SELECT") { e.preventDefault(); document.getElementById("play").click(); }
    });
    buildScene();
    resize();
    window.addEventListener("resize", resize);
    // index.html#t=2.5 opens the replay at 2.5 s.
    var hash = /(?:^#|&)t=([0-9.eE+-]+)/.exec(window.location.hash);
    setTime(hash ? Number(hash[1]) : t0);
    requestAnimationFrame(tick);
  }

  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", start);
  else start();
})();
