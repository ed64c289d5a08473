// The replay viewer: plays back recorded placements (this server's, with ?token=ADMIN; a
// published-format CSV or an export; a model run's JSON) with the same core and drawing as
// the game. ?level=NAME&tool=obj1&x=..&y=.. plays one placement directly.
//
// Published data (a CSV without this server's session_id column) is replayed with the release's
// Launch swap by default: its trial Launch_A was played on Launch_B.json, and the other way
// round (ENGINE-FIDELITY 3.2; the rule world/files.py applies in Python).
'use strict';

const q = new URLSearchParams(location.search);
const viewer = { game: null, items: [], outcome: null };
window.vtReplay = viewer;
const LAUNCH_SWAP = { Launch_A: 'Launch_B', Launch_B: 'Launch_A' };

// The level file a placement was played on.
function fileOf(p) {
  const swap = document.getElementById('swap').checked;
  return p.published && swap && LAUNCH_SWAP[p.level] ? LAUNCH_SWAP[p.level] : p.level;
}

function error(text) {
  if (viewer.game) viewer.game.destroy(), (viewer.game = null);
  document.getElementById('holder').replaceChildren();
  document.getElementById('what').textContent = '';
  const outcome = document.getElementById('outcome');
  outcome.className = 'error';
  outcome.textContent = text;
}

function parseCsv(text) {
  const lines = text.trim().split(/\r?\n/);
  const head = lines[0].split(',');
  const col = (n) => head.indexOf(n);
  const [t, tool, x, y] = ['Trial', 'Tool', 'PosX', 'PosY'].map(col);
  if (t < 0 || tool < 0 || x < 0 || y < 0) throw new Error('the CSV needs the columns Trial, Tool, PosX and PosY');
  const id = col('ID');
  const published = col('session_id') < 0; // this server's exports name their session
  return lines.slice(1).filter((l) => l.trim()).map((l) => {
    const c = l.split(',');
    return { level: c[t], tool: c[tool], x: Number(c[x]), y: Number(c[y]), who: id >= 0 ? c[id] : '', published };
  });
}

function show(items) {
  viewer.items = items;
  const list = document.getElementById('list');
  list.replaceChildren(
    ...items.map((p, i) => {
      const o = document.createElement('option');
      o.value = String(i);
      o.textContent = `${p.who || ''} ${p.level}: ${p.tool} at (${p.x}, ${p.y})`;
      return o;
    }),
  );
}

async function play(p) {
  const file = fileOf(p);
  const r = await fetch(`/api/levels/${encodeURIComponent(file)}`);
  const level = await r.json().catch(() => ({}));
  const outcome = document.getElementById('outcome');
  if (!r.ok) {
    error(level.detail || `HTTP ${r.status}`);
    return;
  }
  if (viewer.game) viewer.game.destroy();
  const on = file === p.level ? '' : `, played on ${file}.json`;
  document.getElementById('what').textContent = `${p.level}${on}: ${p.tool} at (${p.x}, ${p.y})`;
  outcome.className = 'note';
  outcome.textContent = '';
  viewer.outcome = null;
  viewer.game = new Game(document.getElementById('holder'), {
    level,
    speed: q.get('speed'),
    below: 24,
    pointerTypes: [],
    onPlace: (tool, x, y, success) => (viewer.outcome = success),
    onSuccess: () => ((outcome.className = 'note success'), (outcome.textContent = 'Success')),
    onIllegal: (tool, x, y, reason) => (outcome.textContent = `illegal placement (${reason})`),
  });
  viewer.game.place(p.tool, p.x, p.y);
}

document.getElementById('list').addEventListener('change', (e) => play(viewer.items[Number(e.target.value)]));
document.getElementById('file').addEventListener('change', async (e) => {
  const f = e.target.files[0];
  const text = await f.text();
  try {
    show(f.name.endsWith('.json') ? JSON.parse(text) : parseCsv(text));
  } catch (err) {
    show([]);
    error(`${f.name}: ${err.message || err}`);
  }
});

(async () => {
  if (q.get('token')) {
    const r = await fetch('/admin/placements.json', { headers: { Authorization: `Bearer ${q.get('token')}` } });
    if (r.ok) show((await r.json()).map((p) => ({ level: p.Trial, tool: p.Tool, x: p.PosX, y: p.PosY, who: p.ID })));
  }
  if (q.get('level')) play({ level: q.get('level'), tool: q.get('tool'), x: Number(q.get('x')), y: Number(q.get('y')) });
})();
