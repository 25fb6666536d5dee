// The vcz replay page for a multi-body run: every body, zone, trail and target in the body's
// own colour (the figures' colours), the shared obstacles in theirs. Plain JS, no network.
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

  let frame = 0, playing = false, simTime = 0, lastWall = null;
  const num = (v, d) => (v === null || v === undefined || !isFinite(v) ? "–" : v.toFixed(d));
  function rgba(hex, a) {
    const n = parseInt(hex.slice(1), 16);
    return "rgba(" + ((n >> 16) & 255) + "," + ((n >> 8) & 255) + "," + (n & 255) + "," + a + ")";
  }
  function escapeHtml(s) {
    return String(s).replace(/[&<>"']/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" })[c]);
  }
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

  function shapePath(s, x, y, a) {
    ctx.save();
    ctx.translate(sx(x), sy(y));
    ctx.rotate(-a);
    ctx.scale(scale, -scale);
    ctx.beginPath();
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

  function draw() {
    const k = frame, t = F.t[k];
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = "#ffffff";
    ctx.fillRect(0, 0, cssW, cssH);

    D.bodies.forEach((b) => {
      circle(b.target.c[0], b.target.c[1], b.target.r);
      ctx.fillStyle = rgba(b.color, 0.12); ctx.fill();
      ctx.strokeStyle = b.color; ctx.lineWidth = 1.5; ctx.setLineDash([]); ctx.stroke();
    });
    D.obstacles.forEach((o, j) => {
      const p = F.o[j];
      if (p[0][k] === null) return;
      const col = C.obstacles[j % C.obstacles.length];
      shapePath(o.shape, p[0][k], p[1][k], p[2][k]);
      ctx.fillStyle = rgba(col, 0.4); ctx.fill();
      ctx.strokeStyle = col; ctx.lineWidth = 2; ctx.stroke();
    });
    D.bodies.forEach((b, i) => {
      const f = F.b[i];
      ctx.beginPath();
      let pen = false;
      for (let r = 0; r <= k; r++) {
        if (f.x[r] === null || f.y[r] === null) { pen = false; continue; }
        if (pen) ctx.lineTo(sx(f.x[r]), sy(f.y[r])); else ctx.moveTo(sx(f.x[r]), sy(f.y[r]));
        pen = true;
      }
      ctx.strokeStyle = rgba(b.color, 0.55); ctx.lineWidth = 2; ctx.stroke();
      if (f.cx[k] !== null) {
        circle(f.cx[k], f.cy[k], b.rc);
        ctx.strokeStyle = b.color; ctx.lineWidth = 1.5; ctx.setLineDash([6, 4]); ctx.stroke();
        ctx.setLineDash([]);
      }
      if (f.x[k] !== null) {
        if (b.shape) {
          shapePath(b.shape, f.x[k], f.y[k], f.a[k] || 0);
          ctx.fillStyle = b.color; ctx.fill();
        } else {
          ctx.beginPath(); ctx.arc(sx(f.x[k]), sy(f.y[k]), 5, 0, 2 * Math.PI);
          ctx.fillStyle = b.color; ctx.fill();
        }
        if (D.bodies.length <= 16) {
          ctx.fillStyle = "#222"; ctx.font = "12px sans-serif";
          ctx.fillText(b.label, sx(f.x[k]) + 8, sy(f.y[k]) - 8);
        }
      }
    });
    ctx.fillStyle = "rgba(255,255,255,0.85)"; ctx.fillRect(6, 4, 120, 24);
    ctx.fillStyle = "#222"; ctx.font = "15px sans-serif";
    ctx.fillText("t = " + t.toFixed(3) + " s", 12, 22);
    updateReadout(k);
  }

  // The readout: t, then the two closest zones now (centre distance less both radii).
  function updateReadout(k) {
    let best = Infinity, pair = null;
    for (let i = 0; i < D.bodies.length; i++) {
      for (let j = i + 1; j < D.bodies.length; j++) {
        const a = F.b[i], b = F.b[j];
        if (a.cx[k] === null || b.cx[k] === null) continue;
        const g = Math.hypot(a.cx[k] - b.cx[k], a.cy[k] - b.cy[k]) - D.bodies[i].rc - D.bodies[j].rc;
        if (g < best) { best = g; pair = [i, j]; }
      }
    }
    const rows = [["t", num(F.t[k], 3) + " s"]];
    if (pair) {
      rows.push(["closest zones now: " + escapeHtml(D.bodies[pair[0]].label) + " & " +
        escapeHtml(D.bodies[pair[1]].label), num(best, 3) + " m"]);
    }
    readout.innerHTML = rows.map((r) => "<tr><td>" + r[0] + "</td><td class=num>" + r[1] + "</td></tr>").join("");
    slider.value = String(k);
  }

  function legend() {
    const items = D.bodies.slice(0, 16).map((b) => "<span class=sw style='background:" +
      rgba(b.color, 0.6) + "'></span>body " + escapeHtml(b.label) + ": shape, trail, zone (r_c = " + b.rc + "), target");
    if (D.bodies.length > 16) items.push("... and " + (D.bodies.length - 16) + " more bodies, one colour each");
    D.obstacles.forEach((o, j) => items.push("<span class=sw style='background:" +
      rgba(C.obstacles[j % C.obstacles.length], 0.5) + "'></span>obstacle " + escapeHtml(o.label)));
    D.notes.forEach((n) => items.push(escapeHtml(n)));
    document.getElementById("legend").innerHTML = items.map((i) => "<div>" + i + "</div>").join("");
  }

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
    if (lastWall !== null) simTime += ((now - lastWall) / 1000) * parseFloat(speedSel.value);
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
  document.getElementById("subtitle").textContent = D.bodies.length + " bodies, communication " +
    D.communication + ", verdict " + D.verdict + ", t_f = " + D.horizon + " s";
  slider.max = String(N - 1);
  legend();
  layout();
  if (!fromUrl()) { setFrame(0); setPlaying(true); }
})();
