// The editor page's files and verdicts: the folder's levels (open, new, save, save as, an A/B
// variant), the validator's verdict after every edit (the server's, what `vtools check` runs
// first), its message shown on the object it concerns, and a fix for the usual mistake.
'use strict';

(() => {
  const S = Editor.S;
  const $ = (id) => document.getElementById(id);
  const App = { verdict: null, saved: null };
  window.vtEditor = App;

  async function api(method, path, body) {
    const r = await fetch(path, { method, headers: { 'Content-Type': 'application/json' }, body: body ? JSON.stringify(body) : undefined });
    const j = await r.json().catch(() => ({ detail: `HTTP ${r.status}` }));
    return { ok: r.ok, status: r.status, body: j };
  }

  async function folder(select) {
    const r = await api('GET', '/api/folder');
    const f = r.body;
    $('folder').textContent = f.folder;
    $('levels').replaceChildren(...f.levels.map((n) => new Option(n, n)));
    if (select) $('levels').value = select;
    $('run-check').disabled = !f.checks.review;
    $('run-ssup').disabled = !f.checks.solvability;
    return f;
  }

  async function openLevel(name) {
    const r = await api('GET', `/api/levels/${encodeURIComponent(name)}`);
    if (!r.ok) return Editor.status(r.body.detail, true);
    Editor.open(r.body.name, r.body.text);
    App.saved = r.body.text;
    $('name').value = r.body.name;
    $('levels').value = r.body.name;
    Editor.status(`opened ${r.body.name}.json`);
  }

  async function save(name, overwrite) {
    const r = await api('PUT', `/api/levels/${encodeURIComponent(name)}`, { text: S.text, overwrite });
    if (!r.ok) return Editor.status(`not saved: ${r.body.detail}`, true), false;
    S.name = r.body.name;
    App.saved = S.text;
    $('name').value = r.body.name;
    await folder(r.body.name);
    Editor.status(`saved ${r.body.name}.json (${r.body.bytes} bytes) in the level folder`);
    return true;
  }

  // A copy of the level under a new name, the two marked as an A/B pair in meta.pair; the
  // copy is saved and opened, to be changed in the one respect the pair tests.
  async function variant() {
    const base = S.name || $('name').value.trim();
    if (!base) return Editor.status('save the level first: a variant pairs two saved levels', true);
    const other = $('name').value.trim() && $('name').value.trim() !== base ? $('name').value.trim() : /_A$/.test(base) ? base.replace(/_A$/, '_B') : `${base}_B`;
    const meta = (d, pair) => (d.meta = Object.assign(d.meta && typeof d.meta === 'object' ? d.meta : {}, { pair }));
    meta(S.doc, other);
    Editor.commit();
    if (!(await save(base, true))) return;
    const copy = VTModel.parse(S.text);
    meta(copy, base);
    const text = VTModel.serialize(copy, S.fmt);
    const r = await api('PUT', `/api/levels/${encodeURIComponent(other)}`, { text, overwrite: false });
    if (!r.ok) return Editor.status(`variant not saved: ${r.body.detail}`, true);
    await folder(other);
    await openLevel(other);
    Editor.status(`made ${other}, the A/B pair of ${base} (meta.pair in both); change it in one respect`);
  }

  // The polygon a validator's field names (world.objects.X.vertices, ...polys.1, tools.obj1.0).
  function polygonAt(fieldPath) {
    let v = S.doc;
    let owner = null;
    let key = null;
    for (const part of fieldPath.split('.')) {
      if (v === null || typeof v !== 'object') return null;
      const k = Array.isArray(v) ? Number(part) : part;
      if (!(k in v)) break;
      owner = v;
      key = k;
      v = v[k];
    }
    return Array.isArray(v) && v.length && Array.isArray(v[0]) && !Array.isArray(v[0][0]) ? { owner, key } : null;
  }

  let pending = null;
  async function validate() {
    const text = S.text;
    const r = await api('POST', '/api/validate', { text });
    if (text !== S.text) return; // an edit came since: its own verdict follows
    const box = $('verdict');
    App.verdict = r.ok ? { valid: true } : { valid: false, ...r.body };
    S.problem = r.ok ? null : r.body.object || null;
    const dirty = S.text !== App.saved;
    $('dirty').textContent = dirty ? '● unsaved changes' : S.name ? 'saved' : '';
    if (r.ok) {
      box.className = 'good';
      box.replaceChildren(`valid: ${r.body.objects} objects, goal ${r.body.goal || 'none'}`);
    } else {
      box.className = 'bad';
      const kids = [document.createTextNode(r.body.detail || 'invalid')];
      if (r.body.object && (r.body.object in S.doc.world.objects || r.body.object in S.doc.world.blocks)) {
        const a = document.createElement('button');
        a.id = 'verdict-select';
        a.textContent = `select ${r.body.object}`;
        a.addEventListener('click', () => Editor.select(r.body.object));
        kids.push(' ', a);
      }
      const poly = r.body.field && /counter-clockwise/.test(r.body.detail) ? polygonAt(r.body.field) : null;
      if (poly) {
        const fix = document.createElement('button');
        fix.id = 'verdict-fix';
        fix.textContent = 'fix: reverse its vertices';
        fix.addEventListener('click', () => ((poly.owner[poly.key] = poly.owner[poly.key].slice().reverse()), Editor.commit()));
        kids.push(' ', fix);
      }
      box.replaceChildren(...kids);
    }
    Editor.draw();
  }

  Editor.onChange(() => {
    clearTimeout(pending);
    App.verdict = null;
    pending = setTimeout(validate, 250);
  });

  App.openLevel = openLevel;
  App.save = save;
  App.validated = () => App.verdict !== null;

  window.addEventListener('DOMContentLoaded', async () => {
    Editor.init($('scene'));
    Panels.init();
    Trial.init();
    $('open').addEventListener('click', () => openLevel($('levels').value));
    $('new').addEventListener('click', () => {
      Editor.open(null, VTModel.serialize(VTModel.newLevel()));
      App.saved = null;
      $('name').value = '';
      Editor.status('a new level: the four walls; draw the rest');
    });
    $('save').addEventListener('click', () => {
      const name = $('name').value.trim();
      if (!name) return Editor.status('give the level a name (the file NAME.json in the level folder)', true);
      save(name, name === S.name);
    });
    $('save-overwrite').addEventListener('click', () => $('name').value.trim() && save($('name').value.trim(), true));
    $('variant').addEventListener('click', variant);
    window.addEventListener('beforeunload', (e) => {
      if (S.text !== App.saved && S.name !== undefined && App.saved !== undefined && S.undo.length) e.preventDefault();
    });
    const f = await folder();
    if (f.start) await openLevel(f.start);
    else $('new').click();
  });
})();
