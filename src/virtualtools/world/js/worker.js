// A persistent node process that serves the core to Python: one JSON request per line on stdin,
// one JSON reply per line on stdout. Levels are prepared once and kept by key, so a batch of
// simulations crosses the process boundary once.
'use strict';

const fs = require('fs');
const path = require('path');
const { StringDecoder } = require('string_decoder');

const bundle = process.argv[2] || path.join(__dirname, 'dist', 'vtcore.js');
// The Python process this worker serves. The worker exits as soon as it has died: between
// requests stdin closes; while computing, the parent is checked every WATCH_MS (a dead parent's
// children are reparented), so a batch never outlives the Python that asked for it.
const parent = process.ppid;
const WATCH_MS = 200;
let lastWatch = Date.now();

function watch() {
  const now = Date.now();
  if (now - lastWatch < WATCH_MS) return;
  lastWatch = now;
  if (process.ppid !== parent) process.exit(3);
}
// Evaluated in this context, not a vm context: global lookups (Math.*) through a vm context's
// interceptors made every simulation twice as slow.
const VT = new Function(`${fs.readFileSync(bundle, 'utf8')}\n;return VTCore;`)();

const levels = new Map();

function handle(req) {
  switch (req.op) {
    case 'hello':
      return { engine: VT.ENGINE, node: process.version };
    case 'load':
      levels.set(req.key, VT.prepareLevel(req.level));
      return {};
    case 'forget':
      levels.delete(req.key);
      return {};
    case 'legal':
      return {
        results: eachJob(req.jobs, (j) => VT.checkPlacement(level(req.key), j.tool, Number(j.pos[0]), Number(j.pos[1]), req.rule)),
      };
    case 'describe':
      return { bodies: VT.describe(level(req.key), req.tool, req.pos) };
    case 'simulate':
      return { results: simulateAll(level(req.key), req.jobs, Object.assign({}, req.options, { poll: watch })) };
    case 'bare': {
      const t0 = process.hrtime.bigint();
      for (const j of req.jobs) VT.bareLoop(level(req.key), j.tool, j.pos, req.options || {});
      return { seconds: Number(process.hrtime.bigint() - t0) / 1e9 };
    }
    default:
      throw new Error(`unknown op ${req.op}`);
  }
}

// Errors name the placement they came from.
function eachJob(jobs, fn) {
  return jobs.map((j, i) => {
    watch();
    try {
      return fn(j);
    } catch (err) {
      const what = j.tool === null || j.tool === undefined ? 'no action' : `${j.tool} at (${j.pos})`;
      throw new Error(`placement ${i} (${what}): ${err && err.message ? err.message : err}`);
    }
  });
}

function simulateAll(lvl, jobs, options) {
  return eachJob(jobs, (j) => VT.simulateMany(lvl, [j], options)[0]);
}

function level(key) {
  const l = levels.get(key);
  if (!l) throw new Error(`level ${key} is not loaded`);
  return l;
}

function reply(line) {
  let req = {};
  let out;
  try {
    req = JSON.parse(line);
    out = Object.assign({ id: req.id, ok: true }, handle(req));
  } catch (err) {
    out = { id: req.id, ok: false, error: String(err && err.message ? err.message : err) };
  }
  writeAll(JSON.stringify(out) + '\n');
}

function writeAll(text) {
  const buf = Buffer.from(text, 'utf8');
  for (let off = 0; off < buf.length; ) off += fs.writeSync(1, buf, off);
}

// A blocking read loop rather than readline events: a request is served as soon as the read
// returns, which saves tens of microseconds per request over the event loop (measured).
const buf = Buffer.alloc(1 << 20);
const text = new StringDecoder('utf8'); // a read may end inside a multi-byte character
const idle = new Int32Array(new SharedArrayBuffer(4));
let pending = '';
for (;;) {
  let n;
  try {
    n = fs.readSync(0, buf, 0, buf.length, null);
  } catch (err) {
    if (err.code === 'EAGAIN') {
      Atomics.wait(idle, 0, 0, 1); // a non-blocking stdin: wait 1 ms, then read again
      continue;
    }
    if (err.code === 'EOF') break;
    throw err;
  }
  if (n === 0) break;
  pending += text.write(buf.subarray(0, n));
  let nl;
  while ((nl = pending.indexOf('\n')) >= 0) {
    const line = pending.slice(0, nl);
    pending = pending.slice(nl + 1);
    if (line.trim()) reply(line);
  }
}
