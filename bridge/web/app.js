// HandyMap live view: keeps a copy of the bridge's published state (LiveView, see
// bridge/include/hm/bridge/live/live_view.hpp for the message format) from the /api/events stream
// and draws it on a canvas. The stream starts with a full snapshot, then sends deltas numbered
// seq + 1, seq + 2, ...; a missing number means a gap, and the page reconnects for a new snapshot.
// The state is exposed as window.hmState (the browser test reads it).
// Access: on an address other than 127.0.0.1 the server wants an access token on every /api/
// request. The page takes it from its URL (?token=..., then removed from the address bar) or asks
// for it once, keeps it in sessionStorage (this tab only), and sends it as "Authorization: Bearer"
// and, for the event stream (EventSource sends no headers), as ?token=.
// The right column (headline panels, time plots, the full report folded away) is drawn by
// panels.js from the same state.
'use strict';

(function () {
  const CLASS_UNKNOWN = 0, CLASS_FREE = 1, CLASS_OCC = 2;
  const COLORS = {
    unknown: [138, 143, 152], free: [244, 244, 240], occ: [27, 27, 27],
    frontier: '#2f6fff', path: '#d400d4', est: '#e0301e', truth: '#18a33a',
  };

  const st = {
    connected: false, seq: 0, snapshots: 0, deltas: 0, gaps: 0, lastEventMs: 0,
    res: 0.05, ox: 0, oy: 0, w: 0, h: 0, cells: new Uint8Array(0),
    knownCells: 0, countedCells: 0, poseUpdates: 0,
    pose: null, truth: null, traj: [], truthTraj: [],
    frontierCells: [], frontierCount: 0, path: [], stats: {}, series: [],
    bounds: null,  // [minx, miny, maxx, maxy] of known cells (global cells)
    tokenPrompts: 0, accessDenied: false,
    link: { state: 'unknown', reason: '' }, firmware: { state: 'unknown', reason: '' },
  };
  window.hmState = st;

  const canvas = document.getElementById('map');
  const ctx = canvas.getContext('2d');
  const statusEl = document.getElementById('status');
  let layer = 'occupancy';
  let dirty = true;
  let source = null;

  // ---- state updates ----
  function decodeBase64(s) {
    const bin = atob(s);
    const out = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; ++i) out[i] = bin.charCodeAt(i);
    return out;
  }

  function growBounds(x, y) {
    if (!st.bounds) { st.bounds = [x, y, x, y]; return; }
    const b = st.bounds;
    if (x < b[0]) b[0] = x; if (y < b[1]) b[1] = y;
    if (x > b[2]) b[2] = x; if (y > b[3]) b[3] = y;
  }

  function recount() {
    st.knownCells = 0; st.countedCells = 0; st.bounds = null;
    for (let i = 0; i < st.cells.length; ++i) {
      const v = st.cells[i];
      if ((v & 3) !== CLASS_UNKNOWN) {
        st.knownCells++;
        growBounds(st.ox + (i % st.w), st.oy + Math.floor(i / st.w));
      }
      if ((v >> 2) !== 0) st.countedCells++;
    }
  }

  function setGeometry(g) {
    if (g.ox === st.ox && g.oy === st.oy && g.w === st.w && g.h === st.h) return;
    const cells = new Uint8Array(g.w * g.h);
    for (let y = 0; y < st.h; ++y) {
      const gy = st.oy + y - g.oy;
      if (gy < 0 || gy >= g.h) continue;
      for (let x = 0; x < st.w; ++x) {
        const gx = st.ox + x - g.ox;
        if (gx < 0 || gx >= g.w) continue;
        cells[gy * g.w + gx] = st.cells[y * st.w + x];
      }
    }
    st.ox = g.ox; st.oy = g.oy; st.w = g.w; st.h = g.h; st.cells = cells;
  }

  function setFrontiers(f) {
    st.frontierCells = f.cells || [];
    st.frontierCount = (f.centroids || []).length / 3;
  }

  function setPose(msg) {
    if (msg.pose !== undefined) {
      const moved = !st.pose || !msg.pose || st.pose.x !== msg.pose.x || st.pose.y !== msg.pose.y ||
                    st.pose.th !== msg.pose.th;
      st.pose = msg.pose;
      if (moved) st.poseUpdates++;
    }
    if (msg.truth !== undefined) st.truth = msg.truth;
  }

  function applySnapshot(m) {
    st.seq = m.seq; st.snapshots++;
    st.res = m.map.res_m; st.ox = m.map.ox; st.oy = m.map.oy; st.w = m.map.w; st.h = m.map.h;
    st.cells = decodeBase64(m.map.cells);
    if (st.cells.length !== st.w * st.h) st.cells = new Uint8Array(st.w * st.h);
    recount();
    setPose(m);
    st.traj = m.traj || []; st.truthTraj = m.truth_traj || [];
    setFrontiers(m.frontiers || {});
    st.path = m.path || []; st.stats = m.stats || {};
    st.series = m.series || [];
    onStats();
  }

  function applyDelta(m) {
    st.seq = m.seq; st.deltas++;
    if (m.geom) setGeometry(m.geom);
    const c = m.cells || [];
    for (let i = 0; i + 2 < c.length; i += 3) {
      const x = c[i] - st.ox, y = c[i + 1] - st.oy, v = c[i + 2];
      if (x < 0 || y < 0 || x >= st.w || y >= st.h) continue;
      const k = y * st.w + x, before = st.cells[k];
      st.knownCells += ((v & 3) !== 0) - ((before & 3) !== 0);
      st.countedCells += ((v >> 2) !== 0) - ((before >> 2) !== 0);
      if ((v & 3) !== 0) growBounds(c[i], c[i + 1]);
      st.cells[k] = v;
    }
    setPose(m);
    if (m.traj_add) st.traj = st.traj.concat(m.traj_add);
    if (m.truth_traj_add) st.truthTraj = st.truthTraj.concat(m.truth_traj_add);
    if (m.frontiers) setFrontiers(m.frontiers);
    if (m.path) st.path = m.path;
    if (m.stats) st.stats = m.stats;
    if (m.series_tail) {
      st.series.length = Math.min(st.series.length, m.series_tail.from);
      for (const p of m.series_tail.points) st.series.push(p);
    }
    onStats();
  }

  function onMessage(ev) {
    let m;
    try { m = JSON.parse(ev.data); } catch (e) { return; }
    st.lastEventMs = Date.now();
    if (m.type === 'snapshot') {
      applySnapshot(m);
    } else if (m.type === 'delta') {
      if (m.seq !== st.seq + 1) {  // gap: start over from a fresh snapshot
        st.gaps++;
        reconnect();
        return;
      }
      applyDelta(m);
    }
    dirty = true;
  }

  function setStatus(on, text) {
    st.connected = on;
    statusEl.textContent = text;
    statusEl.className = 'status ' + (on ? 'on' : 'off');
  }

  // ---- access token ----
  const TOKEN_KEY = 'hmLiveToken';
  const tokenForm = document.getElementById('tokenForm');
  const tokenInput = document.getElementById('tokenInput');
  let token = null;

  function takeTokenFromUrl() {
    const u = new URL(window.location.href);
    const t = u.searchParams.get('token');
    if (t) {
      sessionStorage.setItem(TOKEN_KEY, t);
      u.searchParams.delete('token');
      history.replaceState(null, '', u.pathname + u.search + u.hash);  // not left on screen
    }
    token = sessionStorage.getItem(TOKEN_KEY);
  }

  function authHeaders() { return token ? { Authorization: 'Bearer ' + token } : {}; }

  function askForToken(why) {
    st.tokenPrompts++;
    st.accessDenied = true;
    document.getElementById('tokenWhy').textContent = why;
    tokenForm.hidden = false;
    setStatus(false, 'access token needed');
    tokenInput.focus();
  }

  tokenForm.addEventListener('submit', ev => {
    ev.preventDefault();
    const t = tokenInput.value.trim();
    if (!t) return;
    token = t;
    sessionStorage.setItem(TOKEN_KEY, t);
    tokenInput.value = '';
    tokenForm.hidden = true;
    start();
  });

  // One plain request decides whether the stream may be opened: 401 asks for the token.
  async function start() {
    let r;
    try {
      r = await fetch('api/health', { headers: authHeaders(), cache: 'no-store' });
    } catch (e) {
      setStatus(false, 'server unreachable, retrying…');
      setTimeout(start, 2000);
      return;
    }
    if (r.status === 401) {
      if (token) sessionStorage.removeItem(TOKEN_KEY);
      askForToken(token ? 'The access token was refused; enter it again.'
                        : 'This live view needs its access token.');
      token = null;
      return;
    }
    st.accessDenied = false;
    connect();
  }

  function connect() {
    source = new EventSource('api/events' + (token ? '?token=' + encodeURIComponent(token) : ''));
    source.onopen = () => setStatus(true, 'live');
    source.onmessage = onMessage;
    source.onerror = () => {
      setStatus(false, 'disconnected, retrying…');
      if (source.readyState === EventSource.CLOSED) {  // refused (401, 503): ask again
        source.close();
        setTimeout(start, 1000);
      }
    };
  }

  function reconnect() {
    if (source) source.close();
    setStatus(false, 'resynchronising…');
    setTimeout(connect, 200);
  }

  // ---- panels, plots and the full report (panels.js) ----
  const panels = window.hmPanels(st);
  const onStats = panels.onStats;

  // ---- drawing ----
  const off = document.createElement('canvas');
  const offCtx = off.getContext('2d');

  function countColor(code) {  // HIMM count k = code - 1 in 0..14: white (0) to black (14)
    const g = Math.round(254 - (code - 1) * 254 / 14);
    return [g, g, Math.min(255, g + 30)];
  }

  function drawCells() {
    if (off.width !== st.w || off.height !== st.h) { off.width = st.w; off.height = st.h; }
    if (st.w === 0 || st.h === 0) return;
    const img = offCtx.createImageData(st.w, st.h);
    const d = img.data;
    for (let y = 0; y < st.h; ++y) {
      const row = (st.h - 1 - y) * st.w;  // image row 0 = top = largest y
      for (let x = 0; x < st.w; ++x) {
        const v = st.cells[y * st.w + x];
        let c;
        if (layer === 'counts') {
          const code = v >> 2;
          c = code === 0 ? COLORS.unknown : countColor(code);
        } else {
          const k = v & 3;
          c = k === CLASS_FREE ? COLORS.free : k === CLASS_OCC ? COLORS.occ : COLORS.unknown;
        }
        const o = (row + x) * 4;
        d[o] = c[0]; d[o + 1] = c[1]; d[o + 2] = c[2]; d[o + 3] = 255;
      }
    }
    offCtx.putImageData(img, 0, 0);
  }

  // View: a rectangle of global cells [vx0, vx0 + vw) x [vy0, vy0 + vh) scaled into the canvas.
  function viewRect() {
    let x0 = st.ox, y0 = st.oy, x1 = st.ox + st.w, y1 = st.oy + st.h;
    if (document.getElementById('follow').checked && st.bounds) {
      x0 = st.bounds[0]; y0 = st.bounds[1]; x1 = st.bounds[2] + 1; y1 = st.bounds[3] + 1;
      const pts = [st.pose, st.truth].filter(Boolean);
      for (const p of pts) {
        const cx = Math.floor(p.x / st.res), cy = Math.floor(p.y / st.res);
        x0 = Math.min(x0, cx); y0 = Math.min(y0, cy); x1 = Math.max(x1, cx + 1); y1 = Math.max(y1, cy + 1);
      }
      const m = 4;
      x0 -= m; y0 -= m; x1 += m; y1 += m;
    }
    if (x1 - x0 < 20) { const c = (x0 + x1) / 2; x0 = c - 10; x1 = c + 10; }
    if (y1 - y0 < 20) { const c = (y0 + y1) / 2; y0 = c - 10; y1 = c + 10; }
    return { x0, y0, w: x1 - x0, h: y1 - y0 };
  }

  function render() {
    const rect = canvas.getBoundingClientRect();
    const cssW = Math.max(200, Math.floor(rect.width));
    const v = viewRect();
    const cssH = Math.max(200, Math.min(Math.floor(window.innerHeight - 150), Math.round(cssW * v.h / v.w)));
    if (canvas.width !== cssW || canvas.height !== cssH) { canvas.width = cssW; canvas.height = cssH; }
    const scale = Math.min(canvas.width / v.w, canvas.height / v.h);
    const padX = (canvas.width - v.w * scale) / 2, padY = (canvas.height - v.h * scale) / 2;
    // global cell coordinate (may be fractional) -> canvas pixel
    const px = cx => padX + (cx - v.x0) * scale;
    const py = cy => canvas.height - padY - (cy - v.y0) * scale;
    const wx = xm => px(xm / st.res), wy = ym => py(ym / st.res);

    ctx.imageSmoothingEnabled = false;
    ctx.fillStyle = 'rgb(' + COLORS.unknown.join(',') + ')';
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    drawCells();
    if (st.w > 0) {
      ctx.drawImage(off, px(st.ox), py(st.oy + st.h), st.w * scale, st.h * scale);
    }
    if (document.getElementById('showFrontiers').checked) {
      ctx.fillStyle = COLORS.frontier;
      const f = st.frontierCells, s = Math.max(1, scale);
      for (let i = 0; i + 1 < f.length; i += 2) ctx.fillRect(px(f[i]), py(f[i + 1] + 1), s, s);
    }
    if (document.getElementById('showTraj').checked) {
      polyline(st.truthTraj, COLORS.truth, 2, wx, wy, []);
      polyline(st.traj, COLORS.est, 2, wx, wy, []);
    }
    if (document.getElementById('showPath').checked && st.path.length) {
      const pts = st.pose ? [[st.pose.x, st.pose.y]].concat(st.path) : st.path;
      polyline(pts, COLORS.path, 2, wx, wy, [6, 4]);
      ctx.fillStyle = COLORS.path;
      for (const p of st.path) ctx.fillRect(wx(p[0]) - 3, wy(p[1]) - 3, 6, 6);
    }
    const r = Math.max(7, 0.12 / st.res * scale);  // robot marker: about the robot's radius
    if (st.truth) robot(st.truth, COLORS.truth, r, wx, wy, false);
    if (st.pose) robot(st.pose, COLORS.est, r, wx, wy, true);
  }

  function polyline(pts, color, width, wx, wy, dash) {
    if (pts.length < 2) return;
    ctx.strokeStyle = color; ctx.lineWidth = width; ctx.setLineDash(dash);
    ctx.beginPath();
    ctx.moveTo(wx(pts[0][0]), wy(pts[0][1]));
    for (let i = 1; i < pts.length; ++i) ctx.lineTo(wx(pts[i][0]), wy(pts[i][1]));
    ctx.stroke();
    ctx.setLineDash([]);
  }

  function robot(p, color, r, wx, wy, filled) {
    const x = wx(p.x), y = wy(p.y);
    ctx.beginPath();
    ctx.arc(x, y, r, 0, 2 * Math.PI);
    ctx.lineWidth = 2; ctx.strokeStyle = color;
    if (filled) { ctx.fillStyle = color; ctx.globalAlpha = 0.6; ctx.fill(); ctx.globalAlpha = 1; }
    ctx.stroke();
    ctx.beginPath();
    ctx.moveTo(x, y);
    ctx.lineTo(x + Math.cos(p.th) * r * 1.8, y - Math.sin(p.th) * r * 1.8);
    ctx.strokeStyle = filled ? '#000' : color; ctx.stroke();
  }

  function frame() {
    if (dirty) { dirty = false; render(); }
    requestAnimationFrame(frame);
  }

  for (const el of document.querySelectorAll('input[name=layer]')) {
    el.addEventListener('change', () => { layer = el.value; dirty = true; });
  }
  for (const id of ['showTraj', 'showFrontiers', 'showPath', 'follow']) {
    document.getElementById(id).addEventListener('change', () => { dirty = true; });
  }
  window.addEventListener('resize', () => { dirty = true; panels.renderPlots(); });
  window.hmSetLayer = name => { layer = name; dirty = true; };
  setInterval(panels.renderPanels, 1000);  // the link's staleness moves on without messages

  takeTokenFromUrl();
  panels.renderTables();
  start();
  requestAnimationFrame(frame);
})();
