// The replay viewer: plays back recorded placements (this server's, with ?token=ADMIN; a
// published-format CSV or an export; a model run's JSON) with the same core and drawing as
// the game. ?level=NAME&tool=obj1&x=..&y=.. plays one placement directly.
'use strict';

const q = new URLSearchParams(location.search);
const viewer = { game: null, items: [], outcome: null };
window.vtReplay = viewer;

function parseCsv(text) {
  const lines = text.trim().split(/\r?\n/);
  const head = lines[0].split(',');
  const col = (n) => head.indexOf(n);
  const [t, tool, x, y] = ['Trial', 'Tool', 'PosX', 'PosY'].map(col);
  if (t < 0 || tool < 0 || x < 0 || y < 0) throw new Error('the CSV needs the columns Trial, Tool, PosX and PosY');
  const id = col('ID');
  return lines.slice(1).map((l) => {
    const c = l.split(',');
    return { level: c[t], tool: c[tool], x: Number(c[x]), y: Number(c[y]), who: id >= 0 ? c[id] : '' };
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
  const r = await fetch(`/api/levels/${encodeURIComponent(p.level)}`);
  const level = await r.json();
  const outcome = document.getElementById('outcome');
  if (!r.ok) {
    outcome.textContent = level.detail || `HTTP ${r.status}`;
    return;
  }
  if (viewer.game) viewer.game.destroy();
  document.getElementById('what').textContent = `${p.level}: ${p.tool} at (${p.x}, ${p.y})`;
  outcome.className = 'note';
  outcome.textContent = '';
  viewer.outcome = null;
  viewer.game = new Game(document.getElementById('holder'), {
    level,
    speed: q.get('speed'),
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
    document.getElementById('outcome').textContent = String(err.message || err);
  }
});

(async () => {
  if (q.get('token')) {
    const r = await fetch('/admin/placements.json', { headers: { Authorization: `Bearer ${q.get('token')}` } });
    if (r.ok) show((await r.json()).map((p) => ({ level: p.Trial, tool: p.Tool, x: p.PosX, y: p.PosY, who: p.ID })));
  }
  if (q.get('level')) play({ level: q.get('level'), tool: q.get('tool'), x: Number(q.get('x')), y: Number(q.get('y')) });
})();
