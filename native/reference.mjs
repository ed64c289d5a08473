// The JS core's own stepping, for comparison with the native port: the core's space builder
// (space.js), level preparation (level.js) and tool placement (legality.js), bundled here in
// memory exactly as build.mjs bundles dist/vtcore.js (the engine patches of enginepatch.mjs and
// the fdlibm Math.sin/cos of mathshim.mjs), stepped with the original runner's clock and no
// rules, as the native port steps it.
//
//   node native/reference.mjs < request.json > reply.json
//   node native/reference.mjs --serve      (one request per line, one reply per line)
//
// request: {level: <the engine payload>, placements: [[tool, x, y], ...], maxTime: 20,
//           repeats: 1, trace: false}
// reply:   {results: [{final: [[name, x, y, a, vx, vy, w], ...] (each double as 16 hex digits of
//           its bits), seconds: [build + stepping time of each repeat]}], engine}
import { build } from 'esbuild';
import { readFile } from 'node:fs/promises';
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import path from 'node:path';

const here = path.dirname(fileURLToPath(import.meta.url));
const jsDir = path.join(here, '..', 'src', 'virtualtools', 'world', 'js');
const { patchEngine, PATCHES } = await import(path.join(jsDir, 'enginepatch.mjs'));

const entry = `
const { buildSpace } = require('./space');
const { prepareLevel } = require('./level');
const { toolPolys } = require('./legality');
module.exports = { buildSpace, prepareLevel, toolPolys };
`;

const out = await build({
  stdin: { contents: entry, resolveDir: jsDir, loader: 'js' },
  bundle: true,
  write: false,
  format: 'iife',
  globalName: 'VTRef',
  platform: 'browser',
  mainFields: ['main'],
  target: 'es2019',
  inject: [path.join(jsDir, 'mathshim.mjs')],
  plugins: [
    {
      name: 'chipmunk-speed-patches',
      setup(b) {
        b.onLoad({ filter: /[\\/]chipmunk[\\/]cp\.js$/ }, async (args) => ({
          contents: patchEngine(await readFile(args.path, 'utf8')),
          loader: 'js',
        }));
      },
    },
  ],
  logLevel: 'warning',
});
const VT = new Function(`${out.outputFiles[0].text}\n;return VTRef;`)();

const f64 = new Float64Array(1);
const u64 = new BigUint64Array(f64.buffer);
const hex = (x) => {
  f64[0] = x;
  return u64[0].toString(16).padStart(16, '0');
};

function worldStep(space, t, bts) {
  const n = Math.floor(t / bts);
  for (let i = 0; i < n; i++) space.step(bts);
  space.step(bts % t);
}

function state(world) {
  return world.dynamic.map((r) => {
    const b = r.body;
    return [r.name, hex(b.p.x), hex(b.p.y), hex(b.a), hex(b.vx), hex(b.vy), hex(b.w)];
  });
}

// Build and step one placement for maxTime on the original clock (simulate.js's loop, rules off).
function run(level, tool, x, y, maxTime, trace) {
  const polys = tool === null ? null : VT.toolPolys(level, tool, x, y);
  const world = VT.buildSpace(level, polys);
  const frames = trace ? [] : null;
  let loop = 0;
  while (loop < maxTime) {
    worldStep(world.space, 0.1, 0.01);
    loop += 0.1;
    if (frames) frames.push(state(world));
  }
  return { world, frames };
}

function handle(req, levels) {
  if (req.level) levels.set(req.key || '', VT.prepareLevel(req.level));
  const level = levels.get(req.key || '');
  const maxTime = req.maxTime || 20;
  const repeats = req.repeats || 1;
  const results = [];
  for (const [tool, x, y] of req.placements) {
    const seconds = [];
    let last;
    for (let r = 0; r < repeats; r++) {
      const t0 = process.hrtime.bigint();
      last = run(level, tool, Number(x), Number(y), maxTime, false);
      seconds.push(Number(process.hrtime.bigint() - t0) / 1e9);
    }
    const res = { final: state(last.world), seconds };
    if (req.trace) res.trace = run(level, tool, Number(x), Number(y), maxTime, true).frames;
    results.push(res);
  }
  return { results, engine: `chipmunk-js 6.1.1 with ${PATCHES.length} patches` };
}

const levels = new Map();
if (process.argv.includes('--serve')) {
  // one JSON request per line, one reply per line (levels kept by req.key between requests)
  const rl = (await import('node:readline')).createInterface({ input: process.stdin });
  for await (const line of rl) {
    if (line.trim()) process.stdout.write(JSON.stringify(handle(JSON.parse(line), levels)) + '\n');
  }
} else {
  process.stdout.write(JSON.stringify(handle(JSON.parse(readFileSync(0, 'utf8')), levels)));
}
