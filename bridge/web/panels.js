// HandyMap live view, right column: the headline panels (exploration, map, pose, link health,
// firmware health), the small time plots (plain SVG) and the full report folded away below, all
// drawn from the state app.js keeps (window.hmState). Loaded before app.js, which calls
// hmPanels(st) once and then onStats() on every message. Each panel's figure also sits in its
// element's data-value (raw, unformatted) and each plot's last value in its svg's data-last, for
// the browser test (tests/live/browser_test.mjs) to compare with report.json.
'use strict';

window.hmPanels = function (st) {
  const LINK_WINDOW_S = 30;        // errors this recent make the link "degraded"
  const LINK_RTT_DEGRADED_S = 0.25;
  const LINK_STALE_MS = 5000;      // no new frame for this long while the run goes on: "down"
  const LINK_BAD_FRACTION = 0.01;  // more bad frames than this over the run: "degraded"
  const STACK_LOW_BYTES = 128;
  let framesOk = -1, framesChangedMs = Date.now();

  const num = v => typeof v === 'number' && isFinite(v);
  const pct = v => (v * 100).toFixed(1) + ' %';
  const metres = v => v.toFixed(3) + ' m';
  const linkErrors = L => (L.crc_errors || 0) + (L.frames_lost || 0) + (L.resyncs || 0);

  function flatten(obj, prefix, rows) {
    for (const k of Object.keys(obj)) {
      const v = obj[k], key = prefix ? prefix + '.' + k : k;
      if (v !== null && typeof v === 'object' && !Array.isArray(v)) flatten(v, key, rows);
      else rows.push([key, Array.isArray(v) ? '[' + v.length + ']' : fmt(v)]);
    }
    return rows;
  }

  function fmt(v) {
    if (typeof v === 'number') return Number.isInteger(v) ? String(v) : v.toFixed(3);
    return String(v);
  }

  function fillTable(body, rows) {
    const same = body.rows.length === rows.length &&
                 Array.from(body.rows).every(tr => tr.cells.length === 2);
    if (!same) body.innerHTML = rows.map(() => '<tr><td></td><td></td></tr>').join('');
    rows.forEach((r, i) => {
      body.rows[i].cells[0].textContent = r[0];
      body.rows[i].cells[1].textContent = r[1];
    });
  }

  /// Sets panel id's field k to text, with the raw value in data-value (the browser test reads it).
  function put(id, k, text, value) {
    const el = document.querySelector('#' + id + ' [data-k="' + k + '"]');
    el.textContent = text;
    if (value === undefined) delete el.dataset.value; else el.dataset.value = String(value);
  }

  function setPanelState(id, state) {
    document.getElementById(id).className = 'panel ' + state;
  }

  function onStats() {
    const L = st.stats.link;
    if (L && L.frames_ok !== framesOk) { framesOk = L.frames_ok; framesChangedMs = Date.now(); }
    renderTables();
  }

  /// ok / degraded / down and why, from the counters and their recent history (st.series).
  function linkHealth(s) {
    const L = s.link;
    if (!L) return { state: 'unknown', reason: 'no link statistics' };
    if (s.linked === false) {
      return { state: 'down', reason: s.handshake_error ? 'refused: ' + s.handshake_error : 'no handshake with the board' };
    }
    const runOver = 'stop_reason' in s;
    const staleMs = Date.now() - framesChangedMs;
    if (!runOver && staleMs >= LINK_STALE_MS) {
      return { state: 'down', reason: 'no frames for ' + Math.round(staleMs / 1000) + ' s' };
    }
    const errors = linkErrors(L);
    const ser = st.series;
    let recent = 0;
    if (ser.length > 0 && num(ser[ser.length - 1].link_errors)) {
      const last = ser[ser.length - 1];
      let base = ser[0];
      for (const p of ser) if (p.t <= last.t - LINK_WINDOW_S) base = p;
      recent = last.link_errors - (num(base.link_errors) ? base.link_errors : 0);
    }
    const rtt = L.last_rtt_s;
    if (recent > 0) return { state: 'degraded', reason: recent + ' errors in the last ' + LINK_WINDOW_S + ' s' };
    if (num(rtt) && rtt > LINK_RTT_DEGRADED_S) return { state: 'degraded', reason: 'RTT ' + Math.round(rtt * 1000) + ' ms' };
    if (L.frames_ok > 0 && errors / (L.frames_ok + errors) > LINK_BAD_FRACTION) {
      return { state: 'degraded', reason: pct(errors / (L.frames_ok + errors)) + ' of frames bad' };
    }
    return { state: 'ok', reason: errors + ' errors in ' + (L.frames_ok || 0) + ' frames' +
                                  (num(rtt) && rtt > 0 ? ', RTT ' + Math.round(rtt * 1000) + ' ms' : '') };
  }

  function firmwareHealth(s) {
    const f = s.firmware_health;
    if (!f) return { state: 'unknown', text: '–', reason: 'no firmware reports' };
    const stack = f.min_free_stack_bytes;
    const reason = 'resets ' + f.resets + ' · overruns ' + f.loop_overruns +
                   (num(stack) ? ' · stack ' + stack + ' B free' : '');
    if (f.resets > 0) return { state: 'degraded', text: f.resets + (f.resets === 1 ? ' reset' : ' resets'), reason };
    if (num(stack) && stack < STACK_LOW_BYTES) return { state: 'degraded', text: 'stack low', reason };
    if (f.loop_overruns > 0) return { state: 'degraded', text: f.loop_overruns + ' overruns', reason };
    if (!f.status_logs) return { state: 'unknown', text: 'no reports yet', reason };
    return { state: 'ok', text: 'ok', reason };
  }

  function renderPanels() {
    const s = st.stats;
    // exploration
    const over = 'stop_reason' in s;
    let state = s.exploration_done ? 'done' : over ? 'stopped' : 'exploring';
    if (s.linked === false) state = 'waiting for the board';
    if (!('explore' in s) && !('exploration_done' in s)) state = '–';
    put('pExplore', 'state', state);
    put('pExplore', 'reason', s.exploration_reason || (over ? s.stop_reason : ''), s.exploration_reason);
    const bits = [];
    if (s.explore) bits.push(s.explore);
    bits.push(st.frontierCount + ' frontiers');
    if (num(s.distance_m)) bits.push(s.distance_m.toFixed(1) + ' m driven');
    if (num(s.sim_time_s)) bits.push(s.sim_time_s.toFixed(0) + ' s simulated');
    put('pExplore', 'detail', bits.join(' · '));
    // map
    const areaM2 = st.knownCells * st.res * st.res;
    if (num(s.coverage)) put('pMap', 'main', pct(s.coverage) + ' covered', s.coverage);
    else put('pMap', 'main', st.knownCells + ' cells', st.knownCells);
    if (num(s.accuracy)) {
      put('pMap', 'accuracy', 'accuracy ' + pct(s.accuracy) +
          (num(s.occupied_recall) ? ' · walls found ' + pct(s.occupied_recall) : ''), s.accuracy);
    } else {
      put('pMap', 'accuracy', '');
    }
    put('pMap', 'detail', st.knownCells + ' known cells · ' + areaM2.toFixed(1) + ' m²');
    // pose
    const p = st.pose;
    const where = p ? 'x ' + p.x.toFixed(2) + ', y ' + p.y.toFixed(2) + ' m · ' +
                      (p.th * 180 / Math.PI).toFixed(0) + '°' : '';
    if (num(s.estimate_error_m)) {
      put('pPose', 'main', metres(s.estimate_error_m) + ' error', s.estimate_error_m);
      put('pPose', 'odometry', num(s.odometry_error_m) ? 'odometry alone ' + metres(s.odometry_error_m) : '',
          s.odometry_error_m);
      put('pPose', 'detail', where);
    } else {
      put('pPose', 'main', p ? p.x.toFixed(2) + ', ' + p.y.toFixed(2) + ' m' : '–');
      put('pPose', 'odometry', p ? 'heading ' + (p.th * 180 / Math.PI).toFixed(0) + '°' : '');
      put('pPose', 'detail', '');
    }
    // link
    st.link = linkHealth(s);
    setPanelState('pLink', st.link.state);
    put('pLink', 'state', st.link.state);
    put('pLink', 'reason', st.link.reason);
    const L = s.link || {};
    const rows = [['CRC errors', L.crc_errors], ['frames lost', L.frames_lost], ['resyncs', L.resyncs],
                  ['sequence gaps', L.seq_gaps], ['framing errors', L.framing_errors],
                  ['frames ok', L.frames_ok],
                  ['RTT (ms)', num(L.last_rtt_s) ? Math.round(L.last_rtt_s * 1000) : undefined],
                  ['board resets', L.board_resets], ['port reopens', L.transport_reopens]];
    fillTable(document.querySelector('#pLink tbody'),
              rows.filter(r => r[1] !== undefined).map(r => [r[0], String(r[1])]));
    // firmware
    const fw = firmwareHealth(s);
    st.firmware = fw;
    setPanelState('pFirmware', fw.state);
    put('pFirmware', 'state', fw.text);
    put('pFirmware', 'reason', fw.reason);
    const f = s.firmware_health || {}, b = s.firmware || {};
    const frows = [['resets', f.resets], ['loop overruns', f.loop_overruns], ['worst tick (µs)', f.worst_tick_us],
                   ['min free stack (B)', f.min_free_stack_bytes === null ? '–' : f.min_free_stack_bytes],
                   ['status reports', f.status_logs],
                   ['reset cause', num(f.reset_cause_flags) ? '0x' + f.reset_cause_flags.toString(16) : undefined],
                   ['last assert id', f.last_assert_id], ['board', b.board], ['build', b.build_id]];
    fillTable(document.querySelector('#pFirmware tbody'),
              frows.filter(r => r[1] !== undefined && r[1] !== '').map(r => [r[0], String(r[1])]));
  }

  // A small SVG line plot of series key over t: 0 at the bottom, the largest value at the top.
  const SVG_NS = 'http://www.w3.org/2000/svg';
  function svgEl(name, attrs, text) {
    const e = document.createElementNS(SVG_NS, name);
    for (const k of Object.keys(attrs)) e.setAttribute(k, attrs[k]);
    if (text !== undefined) e.textContent = text;
    return e;
  }

  function renderPlot(id, caption, key, format) {
    const fig = document.getElementById(id);
    const svg = fig.querySelector('svg');
    const pts = st.series.filter(p => num(p[key]));
    fig.querySelector('figcaption').textContent = caption;
    fig.classList.toggle('empty', pts.length === 0);
    svg.dataset.key = key;
    svg.dataset.points = String(pts.length);
    if (pts.length) svg.dataset.last = String(pts[pts.length - 1][key]); else delete svg.dataset.last;
    const W = Math.max(120, Math.round(svg.getBoundingClientRect().width) || 360);
    const H = pts.length ? 64 : 22;
    svg.setAttribute('viewBox', '0 0 ' + W + ' ' + H);
    while (svg.firstChild) svg.removeChild(svg.firstChild);
    if (!pts.length) {
      svg.appendChild(svgEl('text', { x: 4, y: 15, class: 'axis' }, 'no data yet'));
      return;
    }
    const t0 = pts[0].t, t1 = Math.max(pts[pts.length - 1].t, t0 + 1e-9);
    let top = 0;  // the largest value (labelled); the scale's top is 1 when all are 0
    for (const p of pts) top = Math.max(top, p[key]);
    const vmax = top > 0 ? top : 1;
    const L = 4, R = W - 4, T = 14, B = H - 12;
    const x = t => L + (t - t0) / (t1 - t0) * (R - L);
    const y = v => B - v / vmax * (B - T);
    svg.appendChild(svgEl('line', { x1: L, x2: R, y1: B, y2: B, class: 'grid' }));
    svg.appendChild(svgEl('line', { x1: L, x2: R, y1: T, y2: T, class: 'grid' }));
    svg.appendChild(svgEl('polyline', {
      class: 'line', points: pts.map(p => x(p.t).toFixed(1) + ',' + y(p[key]).toFixed(1)).join(' ') }));
    svg.appendChild(svgEl('text', { x: L, y: 10, class: 'axis' }, 'max ' + format(top)));
    svg.appendChild(svgEl('text', { x: R, y: 10, class: 'axis', 'text-anchor': 'end' },
                          'now ' + format(pts[pts.length - 1][key])));
    svg.appendChild(svgEl('text', { x: L, y: H - 2, class: 'axis' }, t0.toFixed(0) + ' s'));
    svg.appendChild(svgEl('text', { x: R, y: H - 2, class: 'axis', 'text-anchor': 'end' }, t1.toFixed(0) + ' s'));
  }

  function renderPlots() {
    const cov = st.series.some(p => num(p.coverage));
    renderPlot('plotMap', cov ? 'Coverage over time' : 'Known cells over time', cov ? 'coverage' : 'known_cells',
               cov ? v => (v * 100).toFixed(0) + ' %' : v => String(Math.round(v)));
    renderPlot('plotLink', 'Link errors (CRC + lost + resyncs)', 'link_errors', v => String(Math.round(v)));
    const pose = st.series.some(p => num(p.pose_error_m));
    document.getElementById('plotPose').hidden = !pose;  // simulation only: a robot has no truth
    if (pose) renderPlot('plotPose', 'Pose error (m)', 'pose_error_m', v => v.toFixed(2));
  }

  function renderTables() {
    const p = st.pose;
    fillTable(document.querySelector('#summary tbody'), [
      ['sequence', st.seq], ['known cells', st.knownCells], ['HIMM cells', st.countedCells],
      ['map (cells)', st.w + ' x ' + st.h], ['resolution (m)', st.res],
      ['pose x, y (m)', p ? p.x.toFixed(2) + ', ' + p.y.toFixed(2) : '-'],
      ['heading (deg)', p ? (p.th * 180 / Math.PI).toFixed(1) : '-'],
      ['frontiers', st.frontierCount], ['path points', st.path.length],
      ['snapshots / gaps', st.snapshots + ' / ' + st.gaps],
    ].map(r => [r[0], String(r[1])]));
    const rows = flatten(st.stats, '', []);
    document.getElementById('rawCount').textContent = String(rows.length);
    fillTable(document.querySelector('#stats tbody'), rows.length ? rows : [['(no statistics yet)', '']]);
    renderPanels();
    renderPlots();
  }

  return { onStats, renderTables, renderPanels, renderPlots };
};
