// Bundles the core and chipmunk-js into one browser- and node-ready file, dist/vtcore.js,
// which defines the global VTCore. `make setup` runs this; the bundle is never committed.
import { build } from 'esbuild';
import { fileURLToPath } from 'node:url';
import path from 'node:path';

const here = path.dirname(fileURLToPath(import.meta.url));
await build({
  entryPoints: [path.join(here, 'index.js')],
  outfile: path.join(here, 'dist', 'vtcore.js'),
  bundle: true,
  format: 'iife',
  globalName: 'VTCore',
  platform: 'browser',
  mainFields: ['main'],
  target: 'es2019',
  legalComments: 'inline',
  inject: [path.join(here, 'mathshim.mjs')],
  logLevel: 'warning',
});
