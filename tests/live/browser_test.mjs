// End-to-end test of the live view in Debian's headless Chromium (playwright-core).
// usage: node browser_test.mjs [--shot NAME] [--final-stat KEY] [--token-required]
//        [--report PATH] ARTIFACT_DIR SERVER_COMMAND...
// Starts the server command (it must print its URL, http://ADDR:PORT/ or, with an access token,
// http://ADDR:PORT/?token=TOKEN, on stdout), opens the page, waits until the map shows known cells
// and the robot marker moved, checks that deltas arrived over /api/events after the snapshot, and
// saves ARTIFACT_DIR/NAME.png (default NAME "live"; and NAME-counts.png with the HIMM counts
// layer). With --token-required the printed URL must carry a token: every /api/ request without it
// or with a wrong one must get 401, and the page, opened without the token, must ask for it once
// (NAME-token.png), then work once it is typed in. With --final-stat KEY it then waits for the run
// to end (the statistics table gains KEY, e.g. "stop_reason", which handymap-sim publishes only
// with its final report; coverage is live, since the panels show it) and saves NAME-final.png with
// the link panel's counts opened. With --report PATH (the run's report.json, written after the
// final publication) the headline panels, the link and firmware counts and the last point of each
// time plot must show report.json's figures.
// Fails (exit 1) on a timeout, a page error or a bad API answer. The server gets SIGTERM at the end
// and is waited for (at most 10 s).
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { chromium } from 'playwright-core';

const argv = process.argv.slice(2);
let shotName = 'live';
let finalStat = '';
let tokenRequired = false;
let reportPath = '';
while (argv.length && argv[0].startsWith('--')) {
  const flag = argv.shift();
  if (flag === '--shot' && argv.length) shotName = argv.shift();
  else if (flag === '--final-stat' && argv.length) finalStat = argv.shift();
  else if (flag === '--token-required') tokenRequired = true;
  else if (flag === '--report' && argv.length) reportPath = argv.shift();
  else { console.error('browser test: unknown option ' + flag); process.exit(2); }
}
const [artifactDir, ...serverCmd] = argv;
if (!artifactDir || serverCmd.length === 0) {
  console.error('usage: node browser_test.mjs [--shot NAME] [--final-stat KEY] [--token-required] [--report PATH] ' +
                'ARTIFACT_DIR SERVER_COMMAND...');
  process.exit(2);
}
fs.mkdirSync(artifactDir, { recursive: true });
if (reportPath) fs.rmSync(reportPath, { force: true });  // a previous run's report must not count

const log = (...a) => console.log('browser test:', ...a);
let server = null;
let context = null;
const errors = [];  // page errors, console errors and failed requests
const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'hm-chromium-'));

function startServer() {
  return new Promise((resolve, reject) => {
    server = spawn(serverCmd[0], serverCmd.slice(1), { stdio: ['ignore', 'pipe', 'inherit'] });
    let out = '';
    const timer = setTimeout(() => reject(new Error('server printed no URL within 20 s:\n' + out)), 20000);
    server.stdout.on('data', d => {
      out += d.toString();
      process.stdout.write(d);
      const m = out.match(/live view at (http:\/\/[0-9.]+:\d+\/)(\?token=([A-Za-z0-9._~-]+))?/);
      if (m) { clearTimeout(timer); resolve({ url: m[1], token: m[3] || '' }); }
    });
    server.on('exit', code => { clearTimeout(timer); reject(new Error('server exited early, code ' + code)); });
    server.on('error', e => { clearTimeout(timer); reject(e); });
  });
}

const sleep = ms => new Promise(resolve => setTimeout(resolve, ms));
const close = (a, b) => typeof a === 'number' && typeof b === 'number' && isFinite(a) &&
                        Math.abs(a - b) <= 1e-9 * Math.max(1, Math.abs(b));

/// Every data endpoint refuses a request without the token or with a wrong one (401), and takes
/// the right one as a header or a query; the page's files need none.
async function checkAccess(url, token, fail) {
  const wrong = 'wrong-token-0123456789';
  for (const ep of ['api/state', 'api/health', 'api/events']) {
    for (const [what, query, init] of [['no token', '', undefined],
                                       ['a wrong token', '', { headers: { Authorization: 'Bearer ' + wrong } }],
                                       ['a wrong ?token=', '?token=' + wrong, undefined]]) {
      const r = await fetch(url + ep + query, init);
      await r.text();
      if (r.status !== 401) fail.push(`GET /${ep} with ${what}: ${r.status}, expected 401`);
    }
  }
  const h = await fetch(url + 'api/health', { headers: { Authorization: 'Bearer ' + token } });
  if (h.status !== 200 || !(await h.json()).ok) fail.push('GET /api/health with the token as a header: ' + h.status);
  const q = await fetch(url + 'api/state?token=' + token);
  await q.text();
  if (q.status !== 200) fail.push('GET /api/state?token=TOKEN: ' + q.status);
  for (const file of ['', 'app.js', 'panels.js', 'style.css']) {
    const r = await fetch(url + file);
    await r.text();
    if (r.status !== 200) fail.push(`GET /${file} without a token: ${r.status}, expected 200 (the page asks for it)`);
  }
}

/// What the right column shows: panel figures (data-value), link and firmware counts, the plots'
/// last points, and whether the folded parts are folded.
function readPanels() {
  const q = sel => document.querySelector(sel);
  const v = sel => (q(sel).dataset.value === undefined ? null : q(sel).dataset.value);
  const rows = id => Object.fromEntries(Array.from(document.querySelectorAll('#' + id + ' tbody tr'))
                                             .map(tr => [tr.cells[0].textContent, tr.cells[1].textContent]));
  const plot = id => {
    const svg = q('#' + id + ' svg');
    return { key: svg.dataset.key, points: Number(svg.dataset.points),
             last: svg.dataset.last === undefined ? null : Number(svg.dataset.last), hidden: q('#' + id).hidden,
             lines: svg.querySelectorAll('polyline').length };
  };
  return {
    exploreState: q('#pExplore [data-k=state]').textContent, exploreReason: v('#pExplore [data-k=reason]'),
    coverage: Number(v('#pMap [data-k=main]')), accuracy: Number(v('#pMap [data-k=accuracy]')),
    poseError: Number(v('#pPose [data-k=main]')), odometryError: Number(v('#pPose [data-k=odometry]')),
    linkState: q('#pLink [data-k=state]').textContent, linkReason: q('#pLink [data-k=reason]').textContent,
    linkOpen: q('#pLink details').open, linkRows: rows('pLink'),
    firmwareState: q('#pFirmware [data-k=state]').textContent, firmwareRows: rows('pFirmware'),
    rawOpen: q('#raw').open, rawCount: Number(q('#rawCount').textContent),
    plots: { map: plot('plotMap'), link: plot('plotLink'), pose: plot('plotPose') },
  };
}

/// Differences between the page (readPanels()) and report.json.
function compareWithReport(p, rep) {
  const bad = [];
  const want = (ok, what) => { if (!ok) bad.push(what); };
  want(p.exploreReason === rep.exploration_reason,
       `exploration reason "${p.exploreReason}", report "${rep.exploration_reason}"`);
  want(p.exploreState === (rep.exploration_done ? 'done' : 'stopped'),
       `exploration state "${p.exploreState}", report exploration_done ${rep.exploration_done}`);
  want(close(p.coverage, rep.coverage), `coverage ${p.coverage}, report ${rep.coverage}`);
  want(close(p.accuracy, rep.accuracy), `accuracy ${p.accuracy}, report ${rep.accuracy}`);
  want(close(p.poseError, rep.estimate_error_m), `pose error ${p.poseError}, report ${rep.estimate_error_m}`);
  want(close(p.odometryError, rep.odometry_error_m),
       `odometry error ${p.odometryError}, report ${rep.odometry_error_m}`);
  want(['ok', 'degraded', 'down'].includes(p.linkState), `link state "${p.linkState}"`);
  const L = rep.link, f = rep.firmware_health;
  for (const [row, value] of [['CRC errors', L.crc_errors], ['frames lost', L.frames_lost],
                              ['resyncs', L.resyncs], ['frames ok', L.frames_ok]]) {
    want(p.linkRows[row] === String(value), `link count "${row}" ${p.linkRows[row]}, report ${value}`);
  }
  for (const [row, value] of [['resets', f.resets], ['loop overruns', f.loop_overruns],
                              ['worst tick (µs)', f.worst_tick_us], ['status reports', f.status_logs]]) {
    want(p.firmwareRows[row] === String(value), `firmware count "${row}" ${p.firmwareRows[row]}, report ${value}`);
  }
  const errors = L.crc_errors + L.frames_lost + L.resyncs;
  const m = p.plots.map, l = p.plots.link, e = p.plots.pose;
  want(m.key === 'coverage' && m.points >= 3 && m.lines === 1 && close(m.last, rep.coverage),
       `coverage plot ${JSON.stringify(m)}, report coverage ${rep.coverage}`);
  want(l.key === 'link_errors' && l.points >= 3 && l.last === errors,
       `link-error plot ${JSON.stringify(l)}, report ${errors}`);
  want(!e.hidden && e.key === 'pose_error_m' && e.points >= 3 && close(e.last, rep.estimate_error_m),
       `pose-error plot ${JSON.stringify(e)}, report ${rep.estimate_error_m}`);
  want(p.rawCount >= 40, `the full report has ${p.rawCount} fields`);
  return bad;
}

async function main() {
  const { url, token } = await startServer();
  log('server at', url, token ? '(with an access token)' : '(no token)');
  const fail = [];
  if (tokenRequired && !token) throw new Error('the server printed no ?token= with its URL');
  const auth = token ? { Authorization: 'Bearer ' + token } : {};

  // The HTTP contract, from outside the page.
  const expectStatus = async (what, init, status) => {
    const r = await fetch(url + what, init);
    await r.text();
    if (r.status !== status) throw new Error(`${init?.method || 'GET'} /${what}: ${r.status}, expected ${status}`);
  };
  await expectStatus('', undefined, 200);
  await expectStatus('no/such/page', undefined, 404);
  await expectStatus('api/state', { method: 'POST', headers: auth }, 405);
  await expectStatus('api/state?bogus=1', { headers: auth }, 400);
  if (tokenRequired) await checkAccess(url, token, fail);

  context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: process.env.HM_CHROMIUM || '/usr/bin/chromium',
    headless: true,
    viewport: { width: 1280, height: 800 },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
           '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  const page = context.pages()[0] || await context.newPage();
  page.on('pageerror', e => errors.push('page error: ' + e.message));
  page.on('console', m => {
    // (the page's first request is refused until the token is typed in: that 401 is expected)
    if (m.type() === 'error' && !(tokenRequired && /status of 401/.test(m.text()))) {
      errors.push('console error: ' + m.text());
    }
  });
  page.on('requestfailed', r => { if (!r.url().includes('/api/events')) errors.push('request failed: ' + r.url()); });

  // Opened without the token (as from a bookmark): the page must ask for it once.
  await page.goto(url, { waitUntil: 'load', timeout: 20000 });
  if (tokenRequired) {
    await page.waitForSelector('#tokenForm:not([hidden])', { timeout: 10000 });
    await page.waitForTimeout(1500);  // nothing may arrive, and the page must not ask again
    const asked = await page.evaluate(() => ({ prompts: window.hmState.tokenPrompts,
                                               snapshots: window.hmState.snapshots }));
    if (asked.prompts !== 1) fail.push(`the page asked for the token ${asked.prompts} times, expected once`);
    if (asked.snapshots !== 0) fail.push('the page got data without the token');
    await page.screenshot({ path: path.join(artifactDir, shotName + '-token.png'), fullPage: true });
    await page.fill('#tokenInput', token);
    await page.click('#tokenForm button[type=submit]');
    log('refused without the token and asked for it once; token typed in');
  }
  await page.waitForFunction(() => window.hmState && window.hmState.snapshots >= 1 &&
                             window.hmState.knownCells > 200 && window.hmState.pose,
                             null, { timeout: 30000, polling: 100 });
  const first = await page.evaluate(() => ({ ...window.hmState.pose, known: window.hmState.knownCells,
                                             seq: window.hmState.seq }));
  log('snapshot received:', JSON.stringify(first));
  await page.waitForFunction(p0 => {
    const s = window.hmState, p = s.pose;
    return s.deltas > 0 && p && Math.hypot(p.x - p0.x, p.y - p0.y) > 0.15;
  }, first, { timeout: 30000, polling: 100 });
  await page.waitForTimeout(1500);
  const st = await page.evaluate(() => {
    const s = window.hmState;
    return { seq: s.seq, deltas: s.deltas, snapshots: s.snapshots, gaps: s.gaps, known: s.knownCells,
             counted: s.countedCells, pose: s.pose, truth: s.truth, traj: s.traj.length,
             truthTraj: s.truthTraj.length, frontierCells: s.frontierCells.length / 2,
             stats: Object.keys(s.stats).length, series: s.series.length, connected: s.connected,
             prompts: s.tokenPrompts, formHidden: document.getElementById('tokenForm').hidden };
  });
  log('after motion:', JSON.stringify(st));
  const moved = Math.hypot(st.pose.x - first.x, st.pose.y - first.y);
  // (The map may be nearly complete when a loaded machine's page comes up: the count then moves
  // either way as cells gain or lose evidence; it must follow the deltas.)
  if (st.known === first.known) fail.push('known cells did not change with the deltas');
  if (!(st.traj > 2 && st.truthTraj > 2)) fail.push('trajectories missing');
  if (!(st.counted > 0)) fail.push('HIMM counts layer empty');
  if (!(st.stats > 0)) fail.push('statistics table empty');
  if (!(st.series > 0)) fail.push('no time-series points');
  if (!st.connected) fail.push('event stream not connected');
  if (tokenRequired && (st.prompts !== 1 || !st.formHidden)) {
    fail.push(`after the token: ${st.prompts} prompts, form hidden ${st.formHidden}`);
  }
  const during = await page.evaluate(readPanels);
  if (during.linkOpen || during.rawOpen) fail.push('the link counts or the full report are not folded away');
  const tableRows = await page.locator('#stats tbody tr').count();
  if (tableRows < 3) fail.push('statistics table has ' + tableRows + ' rows');

  const shot = path.join(artifactDir, shotName + '.png');
  await page.screenshot({ path: shot, fullPage: true });
  await page.check('input[name=layer][value=counts]');
  await page.waitForTimeout(400);
  await page.screenshot({ path: path.join(artifactDir, shotName + '-counts.png'), fullPage: true });
  let final = '';
  if (finalStat) {
    await page.check('input[name=layer][value=occupancy]');
    await page.waitForFunction(k => window.hmState.stats && k in window.hmState.stats, finalStat,
                               { timeout: 40000, polling: 200 });
    await page.waitForTimeout(500);
    const fin = await page.evaluate(k => ({ v: window.hmState.stats[k], known: window.hmState.knownCells,
                                            connected: window.hmState.connected, gaps: window.hmState.gaps }),
                                    finalStat);
    // (a few cells may go back to unknown when their evidence cancels out, but the map must not shrink)
    if (!(fin.known >= 0.98 * st.known)) fail.push(`final map has ${fin.known} known cells, far fewer than ${st.known}`);
    if (!fin.connected) fail.push('event stream not connected after the run');
    await page.click('#pLink summary');  // the link's counts are one click away
    final = `; final report on the page: ${finalStat} = ${fin.v}, ${fin.known} known cells`;
    if (reportPath) {
      let rep = null;  // written just after the final publication
      for (let i = 0; i < 100 && !rep; ++i) {
        try { rep = JSON.parse(fs.readFileSync(reportPath, 'utf8')); } catch (_) { await sleep(200); }
      }
      if (!rep) throw new Error('no readable ' + reportPath);
      let p = null, bad = [];
      for (let i = 0; i < 20; ++i) {  // the last delta may still be on its way
        p = await page.evaluate(readPanels);
        bad = compareWithReport(p, rep);
        if (!bad.length) break;
        await sleep(250);
      }
      if (!p.linkOpen) bad.push('a click on the link status does not show its counts');
      fail.push(...bad.map(b => 'against report.json: ' + b));
      log('panels:', JSON.stringify({ explore: [p.exploreState, p.exploreReason], coverage: p.coverage,
                                     accuracy: p.accuracy, poseError: p.poseError, link: [p.linkState, p.linkReason],
                                     firmware: p.firmwareState, plots: p.plots }));
      final += `; panels and plots match ${reportPath}`;
    }
    const finalShot = path.join(artifactDir, shotName + '-final.png');
    await page.waitForTimeout(300);
    await page.screenshot({ path: finalShot, fullPage: true });
    final += `, ${finalShot}`;
  }
  fail.push(...errors);
  if (fail.length) throw new Error(fail.join('; '));
  log(`passed: ${st.known} known cells, robot moved ${moved.toFixed(2)} m, ${st.deltas} deltas ` +
      `after the snapshot, screenshot ${shot}${final}`);
}

/// SIGTERM to the server, then wait for it (SIGKILL after 10 s) so that it never outlives the test.
async function stopServer() {
  if (!server || server.exitCode !== null || server.signalCode !== null) return;
  const exited = new Promise(resolve => server.once('exit', resolve));
  server.kill('SIGTERM');
  const timer = setTimeout(() => server.kill('SIGKILL'), 10000);
  await exited;
  clearTimeout(timer);
}

let code = 0;
try {
  await main();
} catch (e) {
  code = 1;
  console.error('browser test: FAILED:', e.message);
  for (const line of errors) console.error('browser test:   ' + line);
  try {
    const page = context && context.pages()[0];
    if (page) await page.screenshot({ path: path.join(artifactDir, 'live-failed.png') });
  } catch (_) { /* no screenshot */ }
} finally {
  if (context) await context.close().catch(() => {});
  await stopServer().catch(() => {});
  fs.rmSync(userDataDir, { recursive: true, force: true });
}
process.exit(code);
