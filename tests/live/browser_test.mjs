// End-to-end test of the live view in Debian's headless Chromium (playwright-core).
// usage: node browser_test.mjs [--shot NAME] [--final-stat KEY] ARTIFACT_DIR SERVER_COMMAND...
// Starts the server command (it must print its URL, http://127.0.0.1:PORT/, on stdout), opens the
// page, waits until the map shows known cells and the robot marker moved, checks that deltas
// arrived over /api/events after the snapshot, and saves ARTIFACT_DIR/NAME.png (default NAME
// "live"; and NAME-counts.png with the HIMM counts layer). With --final-stat KEY it then waits for
// the run to end (the statistics table gains KEY, e.g. "coverage", which handymap-sim publishes
// only with its final report) and saves NAME-final.png. Fails (exit 1) on a timeout, a page error
// or a bad API answer. The server gets SIGTERM at the end and is waited for (at most 10 s).
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { chromium } from 'playwright-core';

const argv = process.argv.slice(2);
let shotName = 'live';
let finalStat = '';
while (argv.length && argv[0].startsWith('--')) {
  const flag = argv.shift();
  if (flag === '--shot' && argv.length) shotName = argv.shift();
  else if (flag === '--final-stat' && argv.length) finalStat = argv.shift();
  else { console.error('browser test: unknown option ' + flag); process.exit(2); }
}
const [artifactDir, ...serverCmd] = argv;
if (!artifactDir || serverCmd.length === 0) {
  console.error('usage: node browser_test.mjs [--shot NAME] [--final-stat KEY] ARTIFACT_DIR SERVER_COMMAND...');
  process.exit(2);
}
fs.mkdirSync(artifactDir, { recursive: true });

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
      const m = out.match(/http:\/\/127\.0\.0\.1:\d+\//);
      if (m) { clearTimeout(timer); resolve(m[0]); }
    });
    server.on('exit', code => { clearTimeout(timer); reject(new Error('server exited early, code ' + code)); });
    server.on('error', e => { clearTimeout(timer); reject(e); });
  });
}

async function main() {
  const url = await startServer();
  log('server at', url);

  // The HTTP contract, from outside the page.
  const expectStatus = async (what, init, status) => {
    const r = await fetch(url + what, init);
    if (r.status !== status) throw new Error(`${init?.method || 'GET'} /${what}: ${r.status}, expected ${status}`);
  };
  await expectStatus('', undefined, 200);
  await expectStatus('no/such/page', undefined, 404);
  await expectStatus('api/state', { method: 'POST' }, 405);
  await expectStatus('api/state?bogus=1', undefined, 400);

  context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: process.env.HM_CHROMIUM || '/usr/bin/chromium',
    headless: true,
    viewport: { width: 1280, height: 800 },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
           '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  const page = context.pages()[0] || await context.newPage();
  page.on('pageerror', e => errors.push('page error: ' + e.message));
  page.on('console', m => { if (m.type() === 'error') errors.push('console error: ' + m.text()); });
  page.on('requestfailed', r => { if (!r.url().includes('/api/events')) errors.push('request failed: ' + r.url()); });

  await page.goto(url, { waitUntil: 'load', timeout: 20000 });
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
             stats: Object.keys(s.stats).length, connected: s.connected };
  });
  log('after motion:', JSON.stringify(st));
  const moved = Math.hypot(st.pose.x - first.x, st.pose.y - first.y);
  const fail = [];
  if (!(st.known > first.known)) fail.push('known cells did not grow');
  if (!(st.traj > 2 && st.truthTraj > 2)) fail.push('trajectories missing');
  if (!(st.counted > 0)) fail.push('HIMM counts layer empty');
  if (!(st.stats > 0)) fail.push('statistics table empty');
  if (!st.connected) fail.push('event stream not connected');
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
    if (!(fin.known >= st.known)) fail.push(`final map has ${fin.known} known cells, fewer than ${st.known}`);
    if (!fin.connected) fail.push('event stream not connected after the run');
    const finalShot = path.join(artifactDir, shotName + '-final.png');
    await page.screenshot({ path: finalShot, fullPage: true });
    final = `; final report on the page: ${finalStat} = ${fin.v}, ${fin.known} known cells, ${finalShot}`;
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
