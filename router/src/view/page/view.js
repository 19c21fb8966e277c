// tdroute view: draws the network from /api/geometry, colours arcs by the delay factors of the
// chosen slot (/api/delays), follows the push channel (/api/events) and asks routes
// (/api/route). Formats: docs/VIEW.md.
"use strict";

const NO_FACTOR = 255, CODES_PER_UNIT = 32, FADE_MS = 4000, FADE_FRAME_MS = 250, MAX_FADES = 16;
// A replanned route's previous path stays this long: ?fade=SECONDS (0.5 to 600) holds it
// longer, e.g. for a screenshot (launch_scripts/view_screenshot.py --wait-fade).
const PARAMS = new URLSearchParams(location.search);
const FADE_HOLD_MS = Math.min(600, Math.max(0.5, Number(PARAMS.get("fade")) || FADE_MS / 1000)) * 1000;
// Delay factor buckets (upper bounds) and their colours: free flow green to standstill red.
const BUCKETS = [1.1, 1.3, 1.6, 2.0, 3.0, 5.0, Infinity];
const COLOURS = ["#3fb950", "#a3d14b", "#e3c53b", "#f0883e", "#f85149", "#c62c5a", "#8b1a4a"];
const NONE_COLOUR = "#4a5160", BACKGROUND = "#14161a";
const S = {
  geo: null, delays: null, slot: 0, drawnSlot: -1, state: null, fetching: false,
  scale: 1, cx: 0, cy: 0, counted: -1, raf: 0, proj: null, pick: [], route: null, fades: [],
  lastPaths: new Map(), drawn: 0, fadeTimer: 0, drawMs: 0, frameAt: 0,
};
const canvas = document.getElementById("map");
const overlay = document.getElementById("overlay");
const fcanvas = document.getElementById("fades");
const ctx = canvas.getContext("2d");
const octx = overlay.getContext("2d");
const fctx = fcanvas.getContext("2d");
const $ = (id) => document.getElementById(id);

function parseGeometry(buf) {
  const dv = new DataView(buf);
  const magic = new TextDecoder().decode(new Uint8Array(buf, 0, 8));
  if (magic !== "TDVGEO01") throw new Error("geometry: bad magic " + magic);
  const n = dv.getUint32(12, true), m = dv.getUint32(16, true);
  const g = { n, m, kind: dv.getUint32(20, true),
    xy: new Float32Array(buf, 56, 2 * n),
    tail: new Uint32Array(buf, 56 + 8 * n, m),
    head: new Uint32Array(buf, 56 + 8 * n + 4 * m, m) };
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  for (let i = 0; i < n; i++) {
    const x = g.xy[2 * i], y = g.xy[2 * i + 1];
    if (x < x0) x0 = x; if (x > x1) x1 = x; if (y < y0) y0 = y; if (y > y1) y1 = y;
  }
  g.box = n ? [x0, y0, x1, y1] : [-1, -1, 1, 1];
  return g;
}

function fit() {
  const [x0, y0, x1, y1] = S.geo.box;
  const w = canvas.clientWidth, h = canvas.clientHeight;
  S.scale = 0.92 * Math.min(w / Math.max(x1 - x0, 1e-6), h / Math.max(y1 - y0, 1e-6));
  S.cx = (x0 + x1) / 2; S.cy = (y0 + y1) / 2;
}
// World -> CSS pixels of the map. The map's size is read once per resize (S.cw, S.ch): reading
// clientWidth per point (thousands per frame) cost more than drawing the routes.
const sx = (x) => (x - S.cx) * S.scale + S.cw / 2;
const sy = (y) => S.ch / 2 - (y - S.cy) * S.scale;

function resize() {
  const r = window.devicePixelRatio || 1;
  S.cw = canvas.clientWidth; S.ch = canvas.clientHeight;
  for (const c of [canvas, fcanvas, overlay]) {
    c.width = Math.round(canvas.clientWidth * r);
    c.height = Math.round(canvas.clientHeight * r);
  }
  octx.setTransform(r, 0, 0, r, 0, 0);
  fctx.setTransform(r, 0, 0, r, 0, 0);
  requestDraw(true);
}

// Code -> bucket, once for all 256 codes (-1: no factor).
const BUCKET_OF = new Int8Array(256).map((_, code) => {
  if (code === NO_FACTOR) return -1;
  const f = 1 + code / CODES_PER_UNIT;
  for (let b = 0; b < BUCKETS.length; b++) if (f <= BUCKETS[b]) return b;
  return BUCKETS.length - 1;
});
// Colours as canvas pixels (RGBA bytes in memory order, read as one little-endian u32).
const pixel = (hex) => {
  const v = parseInt(hex.slice(1), 16);
  return (0xff000000 | ((v & 0xff) << 16) | (v & 0xff00) | ((v >> 16) & 0xff)) >>> 0;
};
const PIXELS = COLOURS.map(pixel), NONE_PIXEL = pixel(NONE_COLOUR), BG_PIXEL = pixel(BACKGROUND);

// The network layer. Drawing 43k arcs with canvas strokes takes a few hundred ms in a software
// renderer; instead every arc is rasterised here as a line of whole pixels into one image
// (docs/VIEW.md, "The page"). What depends on the view (zoom, pan, size) is computed once per
// view: each visible arc's end points in device pixels, offset to the right of its direction
// so both directions of a road show. A new snapshot only sorts the visible arcs by colour and
// writes their pixels: slower buckets last and wider, so a congested arc shows even among many
// free ones.
function project() {
  const g = S.geo, r = window.devicePixelRatio || 1;
  const W = canvas.width, H = canvas.height, xy = g.xy;
  const off = Math.min(2, Math.max(0.6, S.scale * 4)) * r;
  const base = Math.min(3, Math.max(1, S.scale * 6)) * r;
  const seg = new Float32Array(4 * g.m), arcs = new Uint32Array(g.m);
  const k = S.scale * r, cx = S.cx, cy = S.cy, hw = W / 2, hh = H / 2;
  let n = 0;
  for (let a = 0; a < g.m; a++) {
    const t = g.tail[a], hd = g.head[a];
    if (t >= g.n || hd >= g.n) continue;
    const x0 = (xy[2 * t] - cx) * k + hw, y0 = hh - (xy[2 * t + 1] - cy) * k;
    const x1 = (xy[2 * hd] - cx) * k + hw, y1 = hh - (xy[2 * hd + 1] - cy) * k;
    if ((x0 < 0 && x1 < 0) || (x0 >= W && x1 >= W) || (y0 < 0 && y1 < 0) || (y0 >= H && y1 >= H)) continue;
    const dx = x1 - x0, dy = y1 - y0, len = Math.hypot(dx, dy) || 1;
    const ox = (-dy / len) * off, oy = (dx / len) * off;
    seg[4 * n] = x0 - ox; seg[4 * n + 1] = y0 - oy; seg[4 * n + 2] = x1 - ox; seg[4 * n + 3] = y1 - oy;
    arcs[n++] = a;
  }
  const widths = COLOURS.map((_, i) => Math.max(1, Math.round(base + (i >= 2 ? r : 0) + (i >= 4 ? r : 0))));
  S.proj = { W, H, n, seg, arcs, order: new Uint32Array(n), widths, none: Math.max(1, Math.round(base)),
    image: new ImageData(W, H) };
}

// One line of `wid` pixels across, clipped to the image (Liang-Barsky), stepped along its
// major axis one pixel at a time and widened along the minor one.
function line(buf, W, H, x0, y0, x1, y1, col, wid) {
  let t0 = 0, t1 = 1;
  const dx = x1 - x0, dy = y1 - y0;
  const clip = (p, q) => {
    if (p === 0) return q >= 0;
    const t = q / p;
    if (p < 0) { if (t > t1) return false; if (t > t0) t0 = t; } else { if (t < t0) return false; if (t < t1) t1 = t; }
    return true;
  };
  if (!clip(-dx, x0) || !clip(dx, W - 1e-3 - x0) || !clip(-dy, y0) || !clip(dy, H - 1e-3 - y0)) return;
  const ax = x0 + t0 * dx, ay = y0 + t0 * dy, bx = x0 + t1 * dx, by = y0 + t1 * dy;
  const ex = bx - ax, ey = by - ay, steps = Math.max(1, Math.ceil(Math.max(Math.abs(ex), Math.abs(ey))));
  const stx = ex / steps, sty = ey / steps, half = (wid - 1) / 2;
  let x = ax, y = ay;
  if (Math.abs(ex) >= Math.abs(ey)) {
    for (let i = 0; i <= steps; i++, x += stx, y += sty) {
      const X = x | 0, Y0 = Math.round(y - half);
      for (let j = 0; j < wid; j++) { const Y = Y0 + j; if (Y >= 0 && Y < H) buf[Y * W + X] = col; }
    }
  } else {
    for (let i = 0; i <= steps; i++, x += stx, y += sty) {
      const Y = y | 0, X0 = Math.round(x - half), row = Y * W;
      for (let j = 0; j < wid; j++) { const X = X0 + j; if (X >= 0 && X < W) buf[row + X] = col; }
    }
  }
}

function renderNetwork() {
  const t = performance.now();
  if (!S.proj || S.proj.W !== canvas.width || S.proj.H !== canvas.height) project();
  const P = S.proj, d = S.delays, nb = COLOURS.length;
  // Visible arcs sorted by bucket (a counting sort): no factor first, then free flow to jam.
  const count = new Uint32Array(nb + 2);
  const bucket = (a) => (d && a < d.length ? BUCKET_OF[d[a]] + 1 : 0);
  for (let i = 0; i < P.n; i++) count[bucket(P.arcs[i]) + 1]++;
  for (let b = 1; b < count.length; b++) count[b] += count[b - 1];
  const start = count.slice();
  for (let i = 0; i < P.n; i++) P.order[count[bucket(P.arcs[i])]++] = i;
  const buf = new Uint32Array(P.image.data.buffer);
  buf.fill(BG_PIXEL);
  const seg = P.seg, W = P.W, H = P.H;
  for (let b = 0; b <= nb; b++) {
    const col = b ? PIXELS[b - 1] : NONE_PIXEL, wid = b ? P.widths[b - 1] : P.none;
    for (let j = start[b]; j < start[b + 1]; j++) {
      const i = P.order[j];
      line(buf, W, H, seg[4 * i], seg[4 * i + 1], seg[4 * i + 2], seg[4 * i + 3], col, wid);
    }
  }
  ctx.putImageData(P.image, 0, 0);
  S.drawMs = performance.now() - t;
  $("draw-ms").textContent = S.drawMs.toFixed(1) + " ms";
}

function tracePath(c, path) {
  const xy = S.geo.xy;
  let first = true;
  for (let i = 0; i < path.length; i++) {
    const u = path[i];
    if (u >= S.geo.n) continue;
    const X = sx(xy[2 * u]), Y = sy(xy[2 * u + 1]);
    if (first) c.moveTo(X, Y); else c.lineTo(X, Y);
    first = false;
  }
}

function drawPath(c, path, colour, width, alpha, dash) {
  if (!path || path.length < 2) return;
  c.save();
  c.globalAlpha = alpha; c.strokeStyle = colour; c.lineWidth = width;
  c.lineJoin = "round"; c.lineCap = "round";
  if (dash) c.setLineDash(dash);
  c.beginPath();
  tracePath(c, path);
  c.stroke();
  c.restore();
}

function marker(u, colour, label) {
  const X = sx(S.geo.xy[2 * u]), Y = sy(S.geo.xy[2 * u + 1]);
  octx.fillStyle = colour; octx.beginPath(); octx.arc(X, Y, 6, 0, 2 * Math.PI); octx.fill();
  octx.fillStyle = "#000"; octx.font = "bold 10px sans-serif"; octx.textAlign = "center";
  octx.fillText(label, X, Y + 3.5);
}

// The routes layer: redrawn when a push frame, a route answer, a pick or the view changes it.
// Other clients' routes (up to 64, thousands of segments in all: canvas strokes took 25 ms for
// measure's) are rasterised like the network, into an image with a transparent background;
// the view's own routes, the answer and the picked points are drawn on top with the canvas.
const OTHER_PIXEL = pixel("#e39cff"), OTHER_DONE_PIXEL = (OTHER_PIXEL & 0x00ffffff | 0x59000000) >>> 0;
function drawRoutes() {
  if (!S.geo) return;
  const r = window.devicePixelRatio || 1, W = overlay.width, H = overlay.height;
  if (!S.routeImage || S.routeImage.width !== W || S.routeImage.height !== H) S.routeImage = new ImageData(W, H);
  const buf = new Uint32Array(S.routeImage.data.buffer);
  buf.fill(0);
  const xy = S.geo.xy, wid = Math.max(1, Math.round(2 * r));
  for (const rt of (S.state && S.state.routes) || []) {
    if (rt.own) continue;
    const col = rt.finished ? OTHER_DONE_PIXEL : OTHER_PIXEL;
    let px = NaN, py = NaN;
    for (const u of rt.path) {
      if (u >= S.geo.n) continue;
      const X = sx(xy[2 * u]) * r, Y = sy(xy[2 * u + 1]) * r;
      if (px === px) line(buf, W, H, px, py, X, Y, col, wid);
      px = X; py = Y;
    }
  }
  octx.putImageData(S.routeImage, 0, 0);
  for (const rt of (S.state && S.state.routes) || []) if (rt.own) drawPath(octx, rt.path, "#5fd7ff", 3.5, rt.finished ? 0.35 : 0.95);
  if (S.route && S.route.path) drawPath(octx, S.route.path, "#ffe066", 5, 0.9);
  S.pick.forEach((u, i) => marker(u, i ? "#ff7b72" : "#7ee787", i ? "B" : "A"));
}

// The fades layer (under the routes): replanned routes' previous paths, dashed, fading; redrawn
// alone every FADE_FRAME_MS while something fades (not every animation frame).
function drawFades() {
  fctx.clearRect(0, 0, S.cw, S.ch);
  if (!S.geo) return;
  const now = performance.now();
  S.fades = S.fades.filter((f) => f.until > now);
  for (const f of S.fades) drawPath(fctx, f.path, "#ffffff", 3, 0.15 + 0.7 * Math.min(1, (f.until - now) / FADE_MS), [6, 5]);
  $("fading").textContent = S.fades.length;
  if (S.fades.length && !S.fadeTimer) {
    S.fadeTimer = setTimeout(() => { S.fadeTimer = 0; requestDraw(false, false, true); }, FADE_FRAME_MS);
  }
}

function draw(network, routes = true) {
  if (!S.geo) {
    ctx.fillStyle = BACKGROUND; ctx.fillRect(0, 0, canvas.width, canvas.height);
    return;
  }
  if (network) renderNetwork();
  if (routes) drawRoutes();
  drawFades();
}

// At most one draw per animation frame, however many changes arrive. `view`: zoom, pan or
// size changed (the arcs are projected again); `network`: the delays changed; `fadesOnly`:
// only the fading paths moved on (the routes layer stays as it is).
function requestDraw(view, network, fadesOnly) {
  if (view) S.proj = null;
  S.wantNetwork = S.wantNetwork || !!view || !!network;
  S.wantRoutes = S.wantRoutes || !fadesOnly;
  if (!S.raf) {
    S.raf = requestAnimationFrame(() => {
      S.raf = 0;
      const n = S.wantNetwork, r = S.wantRoutes;
      S.wantNetwork = false; S.wantRoutes = false;
      draw(n, r);
    });
  }
}

// The (snapshot, slot) the map should show: the newest snapshot, the slider's slot.
function wanted() {
  const st = S.state && S.state.snapshot;
  return st ? [st.sequence, Math.min(S.slot, st.n_slots - 1)] : null;
}

// Fetches and draws the delays of wanted(), one fetch at a time; when it ends, fetches again
// if what is wanted changed meanwhile (a newer snapshot, the slider moved), and only then (a
// failed fetch is retried by the next push frame, not in a loop).
async function fetchDelays() {
  const want = wanted();
  if (!want || S.fetching) return;
  S.fetching = true;
  const [seq, slot] = want;
  try {
    const r = await fetch(`/api/delays?seq=${seq}&slot=${slot}`);
    if (r.ok) {
      const buf = await r.arrayBuffer();
      const dv = new DataView(buf);
      const gotSeq = Number(dv.getBigUint64(0, true));
      S.delays = new Uint8Array(buf, 16, dv.getUint32(12, true));
      const fresh = gotSeq !== S.counted;
      S.counted = gotSeq;
      S.drawnSlot = slot;
      draw(true); // now, so the counter below never runs ahead of the pixels
      if (fresh) {
        S.drawn += 1;
        $("snapshot-count").textContent = S.drawn;
        $("snapshot-count").dataset.seq = gotSeq;
        // For the latency bench: the network layer's own draw time, and the time from the
        // push frame that announced the snapshot to its pixels (the delay fetch included).
        const pageMs = S.frameSeq === gotSeq ? performance.now() - S.frameAt : null;
        fetch("/api/shown", { method: "POST", headers: { "Content-Type": "application/json" },
          body: JSON.stringify({ seq: gotSeq, draw_ms: S.drawMs, page_ms: pageMs }) }).catch(() => {});
      }
    }
  } catch (e) { console.warn("delays", e); }
  S.fetching = false;
  const now = wanted();
  if (now && (now[0] !== seq || now[1] !== slot)) fetchDelays();
}

const fmtMin = (s) => (s >= 0 ? "+" : "") + (s / 60).toFixed(1) + " min";

function relArrival(arrival) {
  const st = S.state && S.state.snapshot;
  return st ? fmtMin(arrival - st.t0_s) : arrival.toFixed(1) + " s";
}

function onState(st) {
  const prevSeq = S.state && S.state.snapshot ? S.state.snapshot.sequence : -1;
  S.state = st;
  if (st.snapshot && st.snapshot.sequence !== prevSeq) { S.frameSeq = st.snapshot.sequence; S.frameAt = performance.now(); }
  $("network").textContent = `${st.network} (${st.n_nodes} nodes, ${st.n_arcs} arcs)`;
  const snap = st.snapshot;
  if (snap) {
    $("snapshot-seq").textContent = snap.sequence;
    $("snapshot-age").textContent = snap.age_ms.toFixed(0) + " ms";
    const slider = $("slot");
    slider.max = Math.max(0, snap.n_slots - 1);
    S.slotS = snap.slot_s;
    $("slot-label").textContent = S.slot ? fmtMin(S.slot * snap.slot_s) : "now";
  }
  $("snapshot-refused").textContent = st.snapshots_refused;
  const now = performance.now();
  const keys = new Set();
  for (const r of st.routes) {
    keys.add(r.key);
    const last = S.lastPaths.get(r.key);
    if (last && last.join(",") !== r.path.join(",") && last.length > 1) {
      // Replanned: the old remaining path fades out (unless the route only moved on along it).
      const rest = last.indexOf(r.path[0]);
      const prefixOnly = rest >= 0 && last.slice(rest).join(",") === r.path.join(",");
      if (!prefixOnly) {
        S.fades = S.fades.filter((f) => f.key !== r.key).slice(-(MAX_FADES - 1));
        S.fades.push({ key: r.key, path: last, until: now + FADE_HOLD_MS });
      }
    }
    S.lastPaths.set(r.key, r.path);
  }
  for (const k of [...S.lastPaths.keys()]) if (!keys.has(k)) S.lastPaths.delete(k);
  $("route-count").textContent = st.routes.length;
  $("routes").innerHTML = st.routes.map((r) =>
    `<li class="${r.own ? "own" : "other"}">#${r.route_id} ${r.finished ? "arrived" : "arrives " + relArrival(r.arrival_s)}` +
    ` <small>(snapshot ${r.snapshot_sequence}, ${r.path.length} nodes)</small></li>`).join("");
  const rt = st.router;
  if (rt) {
    $("router-summary").innerHTML =
      `snapshot ${rt.snapshot_sequence}${rt.stale ? " <b class=miss>STALE</b>" : ""}, ` +
      `requests ${rt.requests_answered}, active routes ${rt.active_routes}<br>` +
      `deadline ${rt.deadline_ms.toFixed(0)} ms, <span class="${rt.deadline_misses ? "miss" : ""}">misses <b id="deadline-misses">${rt.deadline_misses}</b></span>`;
    $("latency").tBodies[0].innerHTML = Object.entries(rt.latency).filter(([, l]) => l.count > 0)
      .map(([k, l]) => `<tr><td>${k}</td><td>${l.p50_us.toFixed(0)}</td><td>${l.p99_us.toFixed(0)}</td><td>${l.max_us.toFixed(0)}</td></tr>`).join("");
  } else {
    $("router-summary").textContent = "no router answering";
  }
  const want = wanted();
  if (want && (want[0] !== S.counted || want[1] !== S.drawnSlot)) fetchDelays(); else requestDraw();
}

function nearestNode(X, Y) {
  const g = S.geo, wx = (X - canvas.clientWidth / 2) / S.scale + S.cx,
    wy = (canvas.clientHeight / 2 - Y) / S.scale + S.cy;
  let best = -1, bd = Infinity;
  for (let u = 0; u < g.n; u++) {
    const d = (g.xy[2 * u] - wx) ** 2 + (g.xy[2 * u + 1] - wy) ** 2;
    if (d < bd) { bd = d; best = u; }
  }
  return best;
}

async function askRoute(track) {
  const [from, to] = S.pick;
  const box = $("route-result");
  box.dataset.status = "pending";
  box.textContent = track ? "tracking..." : "asking...";
  try {
    const r = await fetch("/api/route", { method: "POST", headers: { "Content-Type": "application/json" },
      body: JSON.stringify({ from, to, track }) });
    const a = await r.json();
    if (!r.ok || a.status !== "ok") {
      box.dataset.status = a.status || "error";
      box.textContent = a.error || a.status;
      return;
    }
    // A tracked route is drawn from the push channel's state from now on (with its replans);
    // the answer's path would hide them.
    S.route = a.tracked ? null : a;
    Object.assign(box.dataset, { status: "ok", from: a.from, to: a.to, seq: a.snapshot_sequence,
      depart: a.departure_s, arrival: a.arrival_s, travelTime: a.travel_time_s, tracked: a.tracked });
    box.innerHTML = `${a.from} &rarr; ${a.to}: arrives <b>${relArrival(a.arrival_s)}</b> ` +
      `(${(a.travel_time_s / 60).toFixed(1)} min, ${a.path.length} nodes, snapshot ${a.snapshot_sequence})` +
      (a.tracked ? `<br>tracked as route #${a.route_id}` : "");
    $("track").disabled = a.tracked;
  } catch (e) {
    box.dataset.status = "error";
    box.textContent = String(e);
  }
  requestDraw();
}

function setupInput() {
  let drag = null;
  canvas.addEventListener("mousedown", (e) => { drag = { x: e.offsetX, y: e.offsetY, moved: false }; });
  canvas.addEventListener("mousemove", (e) => {
    if (!drag) return;
    const dx = e.offsetX - drag.x, dy = e.offsetY - drag.y;
    if (drag.moved || Math.hypot(dx, dy) > 4) {
      drag.moved = true;
      S.cx -= dx / S.scale; S.cy += dy / S.scale;
      drag.x = e.offsetX; drag.y = e.offsetY;
      requestDraw(true);
    }
  });
  canvas.addEventListener("mouseup", (e) => {
    const click = drag && !drag.moved;
    drag = null;
    if (!click || !S.geo || !S.geo.n) return;
    const u = nearestNode(e.offsetX, e.offsetY);
    if (S.pick.length >= 2) { S.pick = []; S.route = null; $("track").disabled = true; }
    S.pick.push(u);
    if (S.pick.length === 2) askRoute(false);
    else { $("route-result").dataset.status = "none"; $("route-result").textContent = `from node ${u}: click a destination`; }
    requestDraw();
  });
  canvas.addEventListener("wheel", (e) => {
    e.preventDefault();
    const k = Math.exp(-e.deltaY * 0.0015);
    const wx = (e.offsetX - canvas.clientWidth / 2) / S.scale + S.cx;
    const wy = (canvas.clientHeight / 2 - e.offsetY) / S.scale + S.cy;
    S.scale *= k;
    S.cx = wx - (e.offsetX - canvas.clientWidth / 2) / S.scale;
    S.cy = wy - (canvas.clientHeight / 2 - e.offsetY) / S.scale;
    requestDraw(true);
  }, { passive: false });
  $("slot").addEventListener("input", (e) => {
    S.slot = Number(e.target.value);
    $("slot-label").textContent = S.slot && S.slotS ? fmtMin(S.slot * S.slotS) : "now";
    fetchDelays(); // the same snapshot, another slot: not counted as a new snapshot
  });
  $("track").addEventListener("click", () => { if (S.pick.length === 2) askRoute(true); });
  $("clear").addEventListener("click", () => { S.pick = []; S.route = null; $("track").disabled = true;
    $("route-result").dataset.status = "none"; $("route-result").textContent = "click an origin on the map"; requestDraw(); });
  window.addEventListener("resize", resize);
}

function legend() {
  $("legend").innerHTML = COLOURS.map((c) => `<span style="background:${c}"></span>`).join("");
  $("legend").insertAdjacentHTML("afterend", `<div id="legend-labels"><span>free flow</span><span>x1.6</span><span>x3</span><span>x5+</span></div>`);
}

async function main() {
  legend();
  setupInput();
  const r = await fetch("/api/geometry");
  S.geo = parseGeometry(await r.arrayBuffer());
  resize();
  fit();
  draw(true);
  document.body.dataset.ready = "1";
  const es = new EventSource("/api/events");
  es.addEventListener("state", (e) => onState(JSON.parse(e.data)));
}
main().catch((e) => { document.body.dataset.error = String(e); console.error(e); });
