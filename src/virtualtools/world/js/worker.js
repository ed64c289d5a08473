// A persistent node process that serves the core to Python: one JSON request per line on stdin,
// one JSON reply per line on stdout. Levels are prepared once and kept by key, so a batch of
// simulations crosses the process boundary once.
'use strict';

const fs = require('fs');
const path = require('path');
const readline = require('readline');

const bundle = process.argv[2] || path.join(__dirname, 'dist', 'vtcore.js');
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
      return { results: req.jobs.map((j) => VT.checkPlacement(level(req.key), j.tool, Number(j.pos[0]), Number(j.pos[1]))) };
    case 'describe':
      return { bodies: VT.describe(level(req.key), req.tool, req.pos) };
    case 'simulate':
      return { results: VT.simulateMany(level(req.key), req.jobs, req.options || {}) };
    case 'bare': {
      const t0 = process.hrtime.bigint();
      for (const j of req.jobs) VT.bareLoop(level(req.key), j.tool, j.pos, req.options || {});
      return { seconds: Number(process.hrtime.bigint() - t0) / 1e9 };
    }
    default:
      throw new Error(`unknown op ${req.op}`);
  }
}

function level(key) {
  const l = levels.get(key);
  if (!l) throw new Error(`level ${key} is not loaded`);
  return l;
}

const rl = readline.createInterface({ input: process.stdin, terminal: false });
rl.on('line', (line) => {
  let req = {};
  let reply;
  try {
    req = JSON.parse(line);
    reply = Object.assign({ id: req.id, ok: true }, handle(req));
  } catch (err) {
    reply = { id: req.id, ok: false, error: String(err && err.message ? err.message : err) };
  }
  process.stdout.write(JSON.stringify(reply) + '\n');
});
