// Bundles the core and chipmunk-js into one browser- and node-ready file, dist/vtcore.js,
// which defines the global VTCore. `make setup` runs this; the bundles are never committed.
// dist/vtcore.js carries the engine speed patches (enginepatch.mjs) and the deterministic
// trigonometry (mathshim.mjs). dist/vtcore-stock.js is the same core on chipmunk-js exactly as
// published, with the runtime's own Math.sin/cos: the benchmarks' references, and the tests
// showing that in node the patches and the trigonometry change no result.
import { build } from 'esbuild';
import { readFile } from 'node:fs/promises';
import { fileURLToPath } from 'node:url';
import path from 'node:path';
import { PATCHES, patchEngine } from './enginepatch.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));

const patched = {
  name: 'chipmunk-speed-patches',
  setup(b) {
    b.onLoad({ filter: /[\\/]chipmunk[\\/]cp\.js$/ }, async (args) => ({
      contents: patchEngine(await readFile(args.path, 'utf8')),
      loader: 'js',
    }));
  },
};

for (const [file, plugins, patches, inject] of [
  ['vtcore.js', [patched], PATCHES.length, [path.join(here, 'mathshim.mjs')]],
  ['vtcore-stock.js', [], 0, []],
]) {
  await build({
    entryPoints: [path.join(here, 'index.js')],
    outfile: path.join(here, 'dist', file),
    bundle: true,
    format: 'iife',
    globalName: 'VTCore',
    platform: 'browser',
    mainFields: ['main'],
    target: 'es2019',
    legalComments: 'inline',
    inject,
    plugins,
    define: { VT_ENGINE_PATCHES: String(patches) },
    logLevel: 'warning',
  });
}
