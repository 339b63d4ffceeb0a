/* mecanum report: the robot (and trailer) driving its path, drawn on a canvas.
 *
 * Written for mecanum (MIT licence); no library. Each div.anim has the id of its JSON data in
 * data-scene (mecanum.report.interactive.scene_json): the result's columns at the frames
 * (t_s, x_m, y_m, psi_rad, phidot{i}_rad_s, ..., xT_m, yT_m, theta_rad), the robot's outline in
 * its body frame (mecanum.plotting.robot_outline), the wheels, per-frame highlight flags and
 * the trailer's outline. Play, pause, a scrub slider and a speed selector drive it; the
 * current frame index is kept in the div's data-frame attribute.
 */
(function () {
  "use strict";

  var COLORS = {
    path: "#c8c8c8",
    done: "#1f77b4",
    body: "#333333",
    wheel: "#404040",
    slip: "#d62728",
    limit: "#ff7f0e",
    roller: "#ff9f40",
    arrow: "#2ca02c",
    trailer: "#9467bd",
    trailerPath: "#e7a8e0",
    rod: "#555555",
    grid: "#eeeeee",
  };

  function world(pts, x, y, a) {
    var c = Math.cos(a), s = Math.sin(a);
    return pts.map(function (p) {
      return [x + c * p[0] - s * p[1], y + s * p[0] + c * p[1]];
    });
  }

  function finite(v) {
    return typeof v === "number" && isFinite(v);
  }

  function Scene(root) {
    this.root = root;
    this.spec = JSON.parse(document.getElementById(root.getAttribute("data-scene")).textContent);
    var cols = this.spec.columns;
    this.t = cols.t_s;
    this.n = this.t.length;
    this.canvas = root.querySelector("canvas");
    this.ctx = this.canvas.getContext("2d");
    this.play = root.querySelector(".anim-play");
    this.scrub = root.querySelector(".anim-scrub");
    this.speed = root.querySelector(".anim-speed");
    this.time = root.querySelector(".anim-time");
    this.status = root.querySelector(".anim-status");
    this.follow = root.querySelector(".anim-follow");
    this.frame = 0;
    this.playing = false;
    this.simTime = this.t[0];
    this.last = null;
    this.wheels = this.spec.wheels;
    this.rates = this.wheels.map(function (w, i) {
      return cols["phidot" + (i + 1) + "_rad_s"] || null;
    });
    this.bounds();
    this.arrowScale();
    this.bind();
    this.draw();
  }

  Scene.prototype.pose = function (k) {
    var c = this.spec.columns;
    return [c.x_m[k], c.y_m[k], c.psi_rad[k]];
  };

  Scene.prototype.rodEnds = function (k) {
    var tr = this.spec.trailer, c = this.spec.columns, p = this.pose(k);
    var h = world([tr.robot_hitch], p[0], p[1], p[2])[0];
    var th = c.theta_rad[k];
    var j = [c.xT_m[k] + tr.trailer_hitch * Math.cos(th), c.yT_m[k] + tr.trailer_hitch * Math.sin(th)];
    return [h, j];
  };

  function reach(outline) {
    var r = 0;
    outline.forEach(function (poly) {
      poly.forEach(function (p) {
        r = Math.max(r, Math.hypot(p[0], p[1]));
      });
    });
    return r;
  }

  Scene.prototype.bounds = function () {
    var c = this.spec.columns, xs = [], ys = [], k;
    var r = Math.max(reach(this.spec.outline.wheels), reach([this.spec.outline.body]));
    for (k = 0; k < this.n; k++) {
      if (finite(c.x_m[k]) && finite(c.y_m[k])) {
        xs.push(c.x_m[k]);
        ys.push(c.y_m[k]);
      }
      if (this.spec.trailer && finite(c.xT_m[k]) && finite(c.yT_m[k])) {
        xs.push(c.xT_m[k]);
        ys.push(c.yT_m[k]);
      }
    }
    if (this.spec.trailer) r = Math.max(r, reach(this.spec.trailer.outline.wheels));
    if (!xs.length) {
      xs.push(0);
      ys.push(0);
    }
    r = r > 0 ? r : 0.1;
    this.box = {
      x0: Math.min.apply(null, xs) - 1.4 * r,
      x1: Math.max.apply(null, xs) + 1.4 * r,
      y0: Math.min.apply(null, ys) - 1.4 * r,
      y1: Math.max.apply(null, ys) + 1.4 * r,
    };
    this.size = r;
  };

  // Metres of arrow per m/s of wheel ground speed: the run's largest arrow is the robot's
  // size, or a tenth of the view when the robot is small against its path.
  Scene.prototype.arrowScale = function () {
    var peak = 0, self = this, b = this.box;
    this.rates.forEach(function (col, i) {
      if (!col) return;
      col.forEach(function (v) {
        if (finite(v)) peak = Math.max(peak, Math.abs(v) * self.wheels[i].radius);
      });
    });
    var span = Math.min(b.x1 - b.x0, b.y1 - b.y0);
    this.scale = peak > 0 ? Math.max(0.9 * this.size, 0.1 * span) / peak : 0;
    this.followScale = peak > 0 ? (0.9 * this.size) / peak : 0;
  };

  // The view: the whole run, or (follow) a window of 8 robot sizes around G.
  Scene.prototype.view = function (p) {
    if (this.follow && this.follow.checked && finite(p[0]) && finite(p[1])) {
      var r = 4 * this.size;
      return { x0: p[0] - r, x1: p[0] + r, y0: p[1] - r, y1: p[1] + r };
    }
    return this.box;
  };

  Scene.prototype.bind = function () {
    var self = this;
    this.play.addEventListener("click", function () {
      if (self.playing) self.pause();
      else self.start();
    });
    this.scrub.addEventListener("input", function () {
      self.pause();
      self.setFrame(parseInt(self.scrub.value, 10));
    });
    if (this.follow) {
      this.follow.addEventListener("change", function () {
        self.draw();
      });
    }
    window.addEventListener("resize", function () {
      self.draw();
    });
  };

  Scene.prototype.start = function () {
    var self = this;
    if (this.n < 2) return;
    if (this.frame >= this.n - 1) this.setFrame(0);
    this.simTime = this.t[this.frame];
    this.playing = true;
    this.last = null;
    this.play.textContent = "❚❚ pause";
    this.root.setAttribute("data-playing", "true");
    function tick(now) {
      if (!self.playing) return;
      if (self.last !== null) {
        self.simTime += ((now - self.last) / 1000) * parseFloat(self.speed.value || "1");
      }
      self.last = now;
      var k = self.frame;
      while (k < self.n - 1 && self.t[k + 1] <= self.simTime) k++;
      self.setFrame(k);
      if (k >= self.n - 1) self.pause();
      else window.requestAnimationFrame(tick);
    }
    window.requestAnimationFrame(tick);
  };

  Scene.prototype.pause = function () {
    this.playing = false;
    this.play.textContent = "▶ play";
    this.root.setAttribute("data-playing", "false");
  };

  Scene.prototype.setFrame = function (k) {
    this.frame = Math.max(0, Math.min(this.n - 1, k | 0));
    this.scrub.value = String(this.frame);
    this.root.setAttribute("data-frame", String(this.frame));
    this.draw();
  };

  Scene.prototype.flag = function (kind, k, i) {
    var f = this.spec.flags[kind];
    return f ? f[k][i] === 1 : false;
  };

  Scene.prototype.draw = function () {
    var cv = this.canvas, ctx = this.ctx, self = this;
    var following = !!(this.follow && this.follow.checked);
    var b = this.view(this.pose(this.frame));
    var arrowScale = following ? this.followScale : this.scale;
    var dpr = window.devicePixelRatio || 1;
    var w = cv.clientWidth || 900, h = cv.clientHeight || 520;
    if (cv.width !== Math.round(w * dpr) || cv.height !== Math.round(h * dpr)) {
      cv.width = Math.round(w * dpr);
      cv.height = Math.round(h * dpr);
    }
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = "#ffffff";
    ctx.fillRect(0, 0, w, h);
    var s = Math.min((w - 20) / (b.x1 - b.x0), (h - 20) / (b.y1 - b.y0));
    var ox = (w - s * (b.x1 - b.x0)) / 2, oy = (h - s * (b.y1 - b.y0)) / 2;
    function px(p) {
      return [ox + s * (p[0] - b.x0), h - oy - s * (p[1] - b.y0)];
    }
    function line(pts, color, width) {
      ctx.beginPath();
      var started = false;
      pts.forEach(function (p) {
        if (!finite(p[0]) || !finite(p[1])) {
          started = false;
          return;
        }
        var q = px(p);
        if (started) ctx.lineTo(q[0], q[1]);
        else ctx.moveTo(q[0], q[1]);
        started = true;
      });
      ctx.strokeStyle = color;
      ctx.lineWidth = width;
      ctx.stroke();
    }
    function fill(pts, color) {
      ctx.beginPath();
      pts.forEach(function (p, i) {
        var q = px(p);
        if (i) ctx.lineTo(q[0], q[1]);
        else ctx.moveTo(q[0], q[1]);
      });
      ctx.closePath();
      ctx.fillStyle = color;
      ctx.fill();
    }
    this.scaleBar(ctx, s, w, h);
    var c = this.spec.columns, k = this.frame, i;
    var path = [], done = [], tpath = [];
    for (i = 0; i < this.n; i++) {
      path.push([c.x_m[i], c.y_m[i]]);
      if (this.spec.trailer) tpath.push([c.xT_m[i], c.yT_m[i]]);
    }
    done = path.slice(0, k + 1);
    line(path, COLORS.path, 1.5);
    if (this.spec.trailer) line(tpath, COLORS.trailerPath, 1.5);
    line(done, COLORS.done, 2);
    var p = this.pose(k);
    if (!finite(p[0]) || !finite(p[1]) || !finite(p[2])) {
      this.readout();
      return;
    }
    if (this.spec.trailer) {
      var tr = this.spec.trailer;
      var T = [c.xT_m[k], c.yT_m[k]], th = c.theta_rad[k];
      if (finite(T[0]) && finite(T[1]) && finite(th)) {
        line(this.rodEnds(k), COLORS.rod, 2);
        tr.outline.wheels.forEach(function (poly) {
          fill(world(poly, T[0], T[1], th), COLORS.wheel);
        });
        line(world(tr.outline.axle, T[0], T[1], th), COLORS.trailer, 3);
        // The trailer's tongue: its drawbar from T to the joint J, trailer_hitch ahead.
        if (tr.outline.tongue && tr.trailer_hitch !== 0) {
          line(world(tr.outline.tongue, T[0], T[1], th), COLORS.trailer, 3);
        }
        tr.outline.rollers.forEach(function (seg) {
          line(world(seg, T[0], T[1], th), COLORS.roller, 1.5);
        });
      }
    }
    var out = this.spec.outline;
    line(world(out.body, p[0], p[1], p[2]), COLORS.body, 2);
    out.wheels.forEach(function (poly, j) {
      var color = self.flag("slip", k, j)
        ? COLORS.slip
        : self.flag("voltage", k, j) || self.flag("current", k, j)
          ? COLORS.limit
          : COLORS.wheel;
      fill(world(poly, p[0], p[1], p[2]), color);
      if (color !== COLORS.wheel) {
        // A ring that stays visible when the robot is drawn small.
        var wc = px(world([[self.wheels[j].x, self.wheels[j].y]], p[0], p[1], p[2])[0]);
        ctx.beginPath();
        ctx.arc(wc[0], wc[1], Math.max(7, s * self.wheels[j].radius * 1.3), 0, 2 * Math.PI);
        ctx.strokeStyle = color;
        ctx.lineWidth = 2.5;
        ctx.stroke();
      }
    });
    out.rollers.forEach(function (seg) {
      line(world(seg, p[0], p[1], p[2]), COLORS.roller, 1.5);
    });
    if (arrowScale > 0) {
      this.wheels.forEach(function (wh, j) {
        var col = self.rates[j];
        if (!col || !finite(col[k])) return;
        var len = arrowScale * col[k] * wh.radius, a = p[2] + wh.heading;
        var c0 = world([[wh.x, wh.y]], p[0], p[1], p[2])[0];
        self.arrow(px(c0), px([c0[0] + len * Math.cos(a), c0[1] + len * Math.sin(a)]));
      });
    }
    var g = px([p[0], p[1]]);
    ctx.beginPath();
    ctx.arc(g[0], g[1], 3, 0, 2 * Math.PI);
    ctx.fillStyle = COLORS.done;
    ctx.fill();
    this.readout();
  };

  Scene.prototype.arrow = function (a, b) {
    var ctx = this.ctx, dx = b[0] - a[0], dy = b[1] - a[1], L = Math.hypot(dx, dy);
    if (L < 1) return;
    var head = Math.min(8, 0.4 * L), ang = Math.atan2(dy, dx);
    ctx.beginPath();
    ctx.moveTo(a[0], a[1]);
    ctx.lineTo(b[0], b[1]);
    ctx.strokeStyle = COLORS.arrow;
    ctx.lineWidth = 2.5;
    ctx.stroke();
    ctx.beginPath();
    ctx.moveTo(b[0], b[1]);
    ctx.lineTo(b[0] - head * Math.cos(ang - 0.45), b[1] - head * Math.sin(ang - 0.45));
    ctx.lineTo(b[0] - head * Math.cos(ang + 0.45), b[1] - head * Math.sin(ang + 0.45));
    ctx.closePath();
    ctx.fillStyle = COLORS.arrow;
    ctx.fill();
  };

  Scene.prototype.scaleBar = function (ctx, s, w, h) {
    var span = (w * 0.2) / s, p = Math.pow(10, Math.floor(Math.log10(span)));
    var len = [5, 2, 1].map(function (m) { return m * p; }).find(function (v) { return v <= span; }) || p;
    ctx.strokeStyle = "#000000";
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.moveTo(12, h - 14);
    ctx.lineTo(12 + len * s, h - 14);
    ctx.stroke();
    ctx.fillStyle = "#000000";
    ctx.font = "12px sans-serif";
    ctx.fillText(len.toPrecision(1) + " m", 12, h - 20);
  };

  Scene.prototype.readout = function () {
    var k = this.frame, self = this, msgs = [];
    var tk = this.t[k];
    this.time.textContent =
      "t = " + (finite(tk) ? tk.toFixed(3) : "?") + " s · frame " + (k + 1) + " / " + this.n;
    this.wheels.forEach(function (wh, j) {
      var why = [];
      if (self.flag("slip", k, j)) why.push("slips");
      if (self.flag("voltage", k, j)) why.push("voltage at its limit");
      if (self.flag("current", k, j)) why.push("current above its limit");
      if (why.length) msgs.push("wheel " + (j + 1) + " (" + wh.name + "): " + why.join(", "));
    });
    var checked = ["slip", "voltage", "current"].filter(function (kind) {
      return self.spec.flags[kind] !== null;
    });
    if (msgs.length) this.status.textContent = msgs.join(" · ");
    else if (checked.length)
      this.status.textContent = "no wheel at a highlight (checked: " + checked.join(", ") + ")";
    else this.status.textContent = "slip and motor limits: this result has no columns to check";
  };

  function setup() {
    document.querySelectorAll("div.anim[data-scene]").forEach(function (root) {
      root.mecanumScene = new Scene(root);
    });
  }

  if (document.readyState === "loading") {
    document.addEventListener("DOMContentLoaded", setup);
  } else {
    setup();
  }
})();
