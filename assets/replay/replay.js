// The vcz replay page: draws one run frame by frame on a canvas. Plain JS, no network.
// The run's data is the JSON in <script id="vcz-data">, written by `vcz replay DIR`.
"use strict";
(function () {
  const D = JSON.parse(document.getElementById("vcz-data").textContent);
  const F = D.frames;
  const N = F.t.length;
  const C = D.colors;
  const canvas = document.getElementById("view");
  const ctx = canvas.getContext("2d");
  const slider = document.getElementById("slider");
  const playBtn = document.getElementById("play");
  const speedSel = document.getElementById("speed");
  const readout = document.getElementById("readout");

  let frame = 0;
  let playing = false;
  let simTime = 0;
  let lastWall = null;

  const short = (v) => String(+(+v).toFixed(3));
  const num = (v, d) => (v === null || v === undefined || !isFinite(v) ? "–" : v.toFixed(d));

  function rgba(hex, a) {
    const n = parseInt(hex.slice(1), 16);
    return "rgba(" + ((n >> 16) & 255) + "," + ((n >> 8) & 255) + "," + (n & 255) + "," + a + ")";
  }

  // Frame at or just before time t (binary search on the sorted times).
  function frameAt(t) {
    let lo = 0, hi = N - 1;
    if (!(t > F.t[0])) return 0;
    if (t >= F.t[hi]) return hi;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (F.t[mid] <= t + 1e-9) lo = mid; else hi = mid;
    }
    return lo;
  }

  // ---- view transform: one scale on both axes, the run's bounds fitted with a margin ----
  let scale = 1, ox = 0, oy = 0, dpr = 1, cssW = 0, cssH = 0;
  function layout() {
    dpr = window.devicePixelRatio || 1;
    const r = canvas.getBoundingClientRect();
    cssW = Math.max(50, r.width);
    cssH = Math.max(50, r.height);
    canvas.width = Math.round(cssW * dpr);
    canvas.height = Math.round(cssH * dpr);
    const [x0, x1, y0, y1] = D.bounds;
    const pad = 36;
    scale = Math.min((cssW - 2 * pad) / (x1 - x0), (cssH - 2 * pad) / (y1 - y0));
    ox = cssW / 2 - scale * (x0 + x1) / 2;
    oy = cssH / 2 + scale * (y0 + y1) / 2;
  }
  const sx = (x) => ox + scale * x;
  const sy = (y) => oy - scale * y;

  // ---- shapes: the world's true shapes in their local frames, as outlines ----
  function shapePath(s, x, y, a) {
    ctx.save();
    ctx.translate(sx(x), sy(y));
    ctx.rotate(-a);
    ctx.scale(scale, -scale);
    ctx.beginPath();
    // One closed outline per convex part, drawn by the world's shape module.
    s.parts.forEach((part) => {
      part.forEach((p, i) => (i ? ctx.lineTo(p[0], p[1]) : ctx.moveTo(p[0], p[1])));
      ctx.closePath();
    });
    ctx.restore();
  }

  function circle(x, y, r) {
    ctx.beginPath();
    ctx.arc(sx(x), sy(y), Math.max(0, r * scale), 0, 2 * Math.PI);
  }

  function niceStep(span, count) {
    const raw = span / count, p = Math.pow(10, Math.floor(Math.log10(raw))), f = raw / p;
    return p * (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10);
  }

  function grid() {
    const x0 = (0 - ox) / scale, x1 = (cssW - ox) / scale;
    const y1 = oy / scale, y0 = (oy - cssH) / scale;
    const step = niceStep(Math.max(x1 - x0, y1 - y0), 10);
    ctx.lineWidth = 1;
    ctx.strokeStyle = "#e8e8e8";
    ctx.fillStyle = "#888";
    ctx.font = "11px sans-serif";
    for (let x = Math.ceil(x0 / step) * step; x <= x1; x += step) {
      ctx.beginPath(); ctx.moveTo(sx(x), 0); ctx.lineTo(sx(x), cssH); ctx.stroke();
      ctx.fillText(+x.toFixed(6) + "", sx(x) + 2, cssH - 4);
    }
    for (let y = Math.ceil(y0 / step) * step; y <= y1; y += step) {
      ctx.beginPath(); ctx.moveTo(0, sy(y)); ctx.lineTo(cssW, sy(y)); ctx.stroke();
      ctx.fillText(+y.toFixed(6) + "", 3, sy(y) - 3);
    }
    ctx.fillText("x1 [m] →, x2 [m] ↑", cssW - 120, 14);
  }

  function reachRadius(t) {
    const a = Math.min(1, Math.max(0, t / D.horizon));
    return D.reach.start + (D.reach.end - D.reach.start) * a;
  }

  // ---- one frame ----
  function draw() {
    const k = frame, t = F.t[k];
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = "#ffffff";
    ctx.fillRect(0, 0, cssW, cssH);
    grid();

    // Target and the shrinking reach ball.
    circle(D.target.c[0], D.target.c[1], D.target.r);
    ctx.fillStyle = rgba(C.target, 0.18); ctx.fill();
    ctx.strokeStyle = C.target; ctx.lineWidth = 2; ctx.setLineDash([]); ctx.stroke();
    circle(D.target.c[0], D.target.c[1], reachRadius(t));
    ctx.strokeStyle = C.reach; ctx.lineWidth = 1.5; ctx.setLineDash([8, 6]); ctx.stroke();
    ctx.setLineDash([]);

    // Obstacles and debris, true shapes at their poses.
    D.obstacles.forEach((o, j) => {
      const p = F.o[j];
      if (p[0][k] === null) return;
      shapePath(o.shape, p[0][k], p[1][k], p[2][k]);
      ctx.fillStyle = rgba(C.obstacles[j % C.obstacles.length], 0.4); ctx.fill();
      ctx.strokeStyle = C.obstacles[j % C.obstacles.length]; ctx.lineWidth = 2; ctx.stroke();
      ctx.fillStyle = "#333"; ctx.font = "12px sans-serif";
      ctx.fillText(o.label, sx(p[0][k]) - 12, sy(p[1][k]) + 4);
    });
    D.debris.forEach((o, j) => {
      const p = F.p[j];
      if (p[0][k] === null) return;
      shapePath(o.shape, p[0][k], p[1][k], p[2][k]);
      ctx.fillStyle = rgba(C.debris, 0.45); ctx.fill();
      ctx.strokeStyle = C.debris; ctx.lineWidth = 1.5; ctx.stroke();
    });

    // Trail of the body up to now.
    ctx.beginPath();
    let pen = false;
    for (let i = 0; i <= k; i++) {
      const x = F.x[i], y = F.y[i];
      if (x === null || y === null) { pen = false; continue; }
      if (pen) ctx.lineTo(sx(x), sy(y)); else ctx.moveTo(sx(x), sy(y));
      pen = true;
    }
    ctx.strokeStyle = C.trail; ctx.lineWidth = 2; ctx.stroke();

    // The zone B(c, r_c) and its center.
    if (F.cx[k] !== null) {
      circle(F.cx[k], F.cy[k], D.rc);
      ctx.strokeStyle = C.zone; ctx.lineWidth = 2; ctx.setLineDash([6, 4]); ctx.stroke();
      ctx.setLineDash([]);
      ctx.beginPath(); ctx.arc(sx(F.cx[k]), sy(F.cy[k]), 3, 0, 2 * Math.PI);
      ctx.fillStyle = C.zone; ctx.fill();
    }

    // The body: its true shape, or a dot for the paper's point system.
    if (F.x[k] !== null) {
      if (D.body) {
        shapePath(D.body, F.x[k], F.y[k], F.a[k] || 0);
        ctx.fillStyle = C.body; ctx.fill();
        const r = D.bodyRadius * scale, a = F.a[k] || 0;
        ctx.beginPath();
        ctx.moveTo(sx(F.x[k]), sy(F.y[k]));
        ctx.lineTo(sx(F.x[k]) + r * Math.cos(a), sy(F.y[k]) - r * Math.sin(a));
        ctx.strokeStyle = "#ffffff"; ctx.lineWidth = 2; ctx.stroke();
      } else {
        ctx.beginPath(); ctx.arc(sx(F.x[k]), sy(F.y[k]), 7, 0, 2 * Math.PI);
        ctx.fillStyle = C.body; ctx.fill();
      }
    }
    ctx.fillStyle = "#222"; ctx.font = "15px sans-serif";
    ctx.fillStyle = "rgba(255,255,255,0.85)"; ctx.fillRect(6, 4, 120, 24);
    ctx.fillStyle = "#222";
    ctx.fillText("t = " + t.toFixed(3) + " s", 12, 22);
    updateReadout(k);
  }

  function updateReadout(k) {
    const rows = [["t", num(F.t[k], 3) + " s"], ["xi1 = |x - c| / r_c", num(F.xi[k], 3)]];
    if (F.xi2) rows.push(["xi2 = |v - v_d| / rho", num(F.xi2[k], 3)]);
    let html = rows.map((r) => "<tr><td>" + r[0] + "</td><td class=num>" + r[1] + "</td></tr>").join("");
    let min = Infinity;
    D.obstacles.forEach((o, j) => {
      const d = F.d[j][k];
      if (d !== null && d < min) min = d;
      const col = C.obstacles[j % C.obstacles.length];
      const cls = d !== null && d <= 0 ? " bad" : "";
      html += "<tr><td><span class=sw style='background:" + rgba(col, 0.5) + "'></span>clearance " +
        escapeHtml(o.label) + "</td><td class='num" + cls + "'>" + num(d, 3) + " m</td></tr>";
    });
    if (D.obstacles.length) html += "<tr><td>min clearance now</td><td class=num>" + num(min, 3) + " m</td></tr>";
    readout.innerHTML = html;
    slider.value = String(k);
  }

  function escapeHtml(s) {
    return String(s).replace(/[&<>"']/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" })[c]);
  }

  function legend() {
    const items = [
      ["<span class=sw style='background:" + rgba(C.body, 0.6) + "'></span>body (true shape)"],
      ["<span class=sw style='background:" + C.trail + "'></span>trail x(t)"],
      ["<span class=ring style='border-color:" + C.zone + "'></span>zone B(c, r_c), r_c = " + D.rc],
      ["<span class=sw style='background:" + rgba(C.target, 0.3) + "'></span>target B(b_R, " + D.target.r + ")"],
      ["<span class=ring style='border-color:" + C.reach + "'></span>reach ball r_r(t): " + short(D.reach.start) + " → " + short(D.reach.end) + " m"],
    ];
    D.obstacles.forEach((o, j) => items.push(["<span class=sw style='background:" +
      rgba(C.obstacles[j % C.obstacles.length], 0.5) + "'></span>obstacle " + escapeHtml(o.label)]));
    if (D.debris.length) items.push(["<span class=sw style='background:" + rgba(C.debris, 0.5) + "'></span>debris"]);
    document.getElementById("legend").innerHTML = items.map((i) => "<div>" + i[0] + "</div>").join("");
  }

  // ---- playback ----
  function setFrame(k) {
    frame = Math.max(0, Math.min(N - 1, k));
    simTime = F.t[frame];
    draw();
  }
  function setPlaying(p) {
    playing = p;
    playBtn.textContent = p ? "pause" : "play";
    lastWall = null;
    if (p) requestAnimationFrame(tick);
  }
  function tick(now) {
    if (!playing) return;
    if (lastWall !== null) {
      simTime += ((now - lastWall) / 1000) * parseFloat(speedSel.value);
    }
    lastWall = now;
    const k = frameAt(simTime);
    if (k !== frame) { frame = k; draw(); }
    if (simTime >= F.t[N - 1]) { setPlaying(false); return; }
    requestAnimationFrame(tick);
  }

  playBtn.addEventListener("click", () => {
    if (!playing && frame >= N - 1) setFrame(0);
    setPlaying(!playing);
  });
  slider.addEventListener("input", () => setFrame(parseInt(slider.value, 10)));
  window.addEventListener("keydown", (e) => {
    if (e.key === " ") { e.preventDefault(); playBtn.click(); }
    if (e.key === "ArrowRight") setFrame(frame + 1);
    if (e.key === "ArrowLeft") setFrame(frame - 1);
  });
  window.addEventListener("resize", () => { layout(); draw(); });

  // `#t=3.5` (or `?t=3.5`) opens paused at that time; `speed=` sets the speed.
  function params() {
    const out = {};
    (location.search.slice(1) + "&" + location.hash.slice(1)).split("&").forEach((kv) => {
      const i = kv.indexOf("=");
      if (i > 0) out[decodeURIComponent(kv.slice(0, i))] = decodeURIComponent(kv.slice(i + 1));
    });
    return out;
  }
  function fromUrl() {
    const p = params();
    if (p.speed) speedSel.value = p.speed;
    if (p.t !== undefined && isFinite(parseFloat(p.t))) {
      setPlaying(false);
      setFrame(frameAt(parseFloat(p.t)));
      return true;
    }
    return false;
  }
  window.addEventListener("hashchange", fromUrl);

  document.getElementById("title").textContent = "replay: " + D.world;
  document.getElementById("subtitle").textContent =
    "verdict " + D.verdict + ", guarantee " + D.guarantee + ", min clearance " + num(D.minClearance, 4) + " m, t_f = " + D.horizon + " s";
  slider.max = String(N - 1);
  legend();
  layout();
  if (!fromUrl()) { setFrame(0); setPlaying(true); }
})();
