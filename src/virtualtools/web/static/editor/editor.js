// The level editor's state and the scene's mouse and keyboard: select, move, resize, rotate and
// delete objects, draw new ones (polygons vertex by vertex, kept convex and clockwise; concave
// outlines split into a compound), undo and redo. The level is held as its text: opened and
// saved unchanged, it is the file's text byte for byte; an edit writes it again in the file's
// own layout, numbers that were not touched as they were written (VTModel.serialize).
'use strict';

const Editor = (() => {
  const M = VTModel;
  const S = {
    name: null, // the level's name in the folder (null: a new level, not saved yet)
    text: '',
    doc: null,
    fmt: null,
    undo: [],
    redo: [],
    mode: 'select',
    selected: null, // {group: 'objects' | 'blocks', name}
    drawing: null, // {points, hover, refused}
    grid: 10, // snapping step, px (0: off)
    problem: null, // the object the validator's message concerns
    listeners: [],
  };
  let view = null;
  let drag = null;

  const $ = (id) => document.getElementById(id);
  const clone = (v) => JSON.parse(JSON.stringify(v));
  const snap = (v) => (S.grid ? Math.round(v / S.grid) * S.grid : M.round(v));
  const snapPt = ([x, y]) => [snap(x), snap(y)];

  function status(text, bad) {
    const el = $('status');
    el.textContent = text;
    el.className = bad ? 'bad' : '';
  }

  function onChange(f) {
    S.listeners.push(f);
  }

  function changed(source) {
    for (const f of S.listeners) f(source);
    draw();
  }

  // Open a level from its text (a file's, or a new one's).
  function open(name, text) {
    S.name = name;
    S.text = text;
    S.doc = M.parse(text);
    S.fmt = M.textFormat(text);
    S.undo = [];
    S.redo = [];
    S.selected = null;
    S.drawing = null;
    changed('open');
  }

  // After S.doc was changed in place: the new text, one step to undo.
  function commit() {
    const text = M.serialize(S.doc, S.fmt);
    if (text === S.text) return;
    S.undo.push(S.text);
    S.redo = [];
    S.text = text;
    changed('edit');
  }

  // The JSON view's text, taken as it is typed (kept verbatim: the view edits the file).
  function setText(text) {
    let doc;
    try {
      doc = M.parse(text);
    } catch (e) {
      status(`JSON: ${e.message}`, true);
      return false;
    }
    if (!doc || typeof doc !== 'object' || !doc.world || typeof doc.world !== 'object') {
      status('JSON: a level is an object with a "world"', true);
      return false;
    }
    for (const k of ['objects', 'blocks']) if (!doc.world[k] || typeof doc.world[k] !== 'object') doc.world[k] = {};
    S.undo.push(S.text);
    S.redo = [];
    S.text = text;
    S.doc = doc;
    if (S.selected && !objectOf(S.selected)) S.selected = null;
    changed('json');
    return true;
  }

  function step(from, to) {
    if (!from.length) return;
    to.push(S.text);
    S.text = from.pop();
    S.doc = M.parse(S.text);
    if (S.selected && !objectOf(S.selected)) S.selected = null;
    changed('undo');
  }

  const objectOf = (sel) => sel && S.doc.world[sel.group] && S.doc.world[sel.group][sel.name];
  const selectedObject = () => objectOf(S.selected);

  function select(name) {
    const w = S.doc.world;
    S.selected = name in w.objects ? { group: 'objects', name } : name in w.blocks ? { group: 'blocks', name } : null;
    changed('select');
  }

  function draw() {
    if (!view || !S.doc) return;
    const sel = selectedObject();
    view.draw({
      doc: S.doc,
      grid: S.grid,
      selected: sel && !(typeof Trial !== 'undefined' && Trial.active()) ? { obj: sel } : null,
      drawing: S.drawing,
      problem: S.problem,
      run: typeof Trial !== 'undefined' && Trial.run(),
      ghost: typeof Trial !== 'undefined' && Trial.ghost(),
      heat: typeof Trial !== 'undefined' && Trial.heat(),
    });
  }

  // ----- adding objects -------------------------------------------------------------------------
  const NAMES = { poly: 'Poly', goal: 'Goal', block: 'Block', compound: 'Compound', container: 'Container', ball: 'Ball', segment: 'Segment' };

  function add(kind, obj) {
    const w = S.doc.world;
    const taken = new Set([...Object.keys(w.objects), ...Object.keys(w.blocks), 'PLACED']);
    const name = M.uniqueName(taken, NAMES[kind]);
    if (kind === 'block') w.blocks[name] = obj;
    else w.objects[name] = obj;
    S.selected = { group: kind === 'block' ? 'blocks' : 'objects', name };
    commit();
    status(`added ${name}`);
  }

  function fromOutline(kind, pts) {
    if (kind === 'poly') return { type: 'Poly', color: 'black', density: 0, vertices: M.clockwise(pts) };
    if (kind === 'goal') return { type: 'Goal', color: 'green', density: 0, vertices: M.clockwise(pts) };
    if (kind === 'block') return { color: 'grey', vertices: M.clockwise(pts) };
    if (kind === 'compound') return { type: 'Compound', color: 'blue', density: 1, polys: M.convexPieces(pts).map((p) => p.map(([x, y]) => [M.round(x), M.round(y)])) };
    return { type: 'Container', color: 'black', density: 0, points: pts, width: 10, innerColor: 'green', outerColor: 'black' };
  }

  // A click while drawing: the next vertex, refused (and said why) where it would break the rule.
  function addVertex(p) {
    const d = S.drawing;
    const pts = d.points;
    if (pts.length >= 3 && Math.hypot(p[0] - pts[0][0], p[1] - pts[0][1]) < 6 && S.mode !== 'container') return finish();
    if (pts.some((q) => q[0] === p[0] && q[1] === p[1])) return;
    const cand = pts.concat([p]);
    let why = null;
    if (S.mode === 'compound') why = cand.length > 3 && M.selfIntersects(cand) ? 'the outline would cross itself' : null;
    else if (cand.length >= 3) why = M.convexProblem(cand, true);
    if (why) {
      d.refused = true;
      status(`vertex refused: ${why}; a ${S.mode === 'compound' ? 'compound' : 'polygon'} must stay ${S.mode === 'compound' ? 'simple' : 'convex (draw a concave shape as a Compound)'}`, true);
    } else {
      d.refused = false;
      pts.push(p);
      status(`${pts.length} vertices; Enter or a click on the first vertex closes the shape, Esc cancels`);
    }
    draw();
  }

  function finish() {
    const d = S.drawing;
    S.drawing = null;
    if (!d) return;
    if (d.points.length < 3) {
      status('a shape needs at least 3 vertices', true);
      return draw();
    }
    add(S.mode, fromOutline(S.mode, d.points));
  }

  function setMode(mode) {
    S.mode = mode;
    S.drawing = null;
    document.querySelectorAll('#modes button').forEach((b) => b.classList.toggle('on', b.dataset.mode === mode));
    const hints = {
      select: 'Select: click an object; drag it, its corners (resize) or its knob (rotate); Delete removes it',
      poly: 'Polygon: click vertices (kept convex, made clockwise) or drag a rectangle',
      compound: 'Compound: click the vertices of any simple outline; it is split into convex pieces',
      ball: 'Ball: click its centre (drag for the radius)',
      segment: 'Segment: drag from one end to the other',
      container: 'Container: drag a cup, or click its points (an open polyline) and press Enter',
      goal: 'Goal area: click vertices or drag a rectangle',
      block: 'No-placement block: click vertices or drag a rectangle',
    };
    status(hints[mode] || '');
    draw();
  }

  // ----- the mouse ---------------------------------------------------------------------------
  function hitTest(p) {
    const w = S.doc.world;
    const slack = 3 / (view.scale || 1);
    // Solids over goals over blocks, later objects over earlier ones: as they are drawn.
    const objs = Object.keys(w.objects).reverse();
    const solid = objs.filter((n) => w.objects[n].type !== 'Goal' && w.objects[n].type !== 'Container');
    const rest = objs.filter((n) => !solid.includes(n));
    for (const n of solid.concat(rest)) if (M.hits(w.objects[n], p, slack)) return { group: 'objects', name: n };
    for (const n of Object.keys(w.blocks).reverse()) if (M.hits(w.blocks[n], p, slack)) return { group: 'blocks', name: n };
    return null;
  }

  function down(e) {
    if (typeof Trial !== 'undefined' && Trial.active()) return Trial.click(view.toWorld(e));
    const p = view.toWorld(e);
    const tol = 7 / view.scale;
    if (S.mode === 'select') {
      const o = selectedObject();
      if (o) {
        const h = view.handlePoints(o).find((q) => Math.hypot(q.x - p[0], q.y - p[1]) < tol);
        const v = M.pointRefs(o).find(([a, i]) => Math.hypot(M.pt(a[i])[0] - p[0], M.pt(a[i])[1] - p[1]) < tol * 0.8);
        if (h || v) return (drag = { kind: h ? h.kind : 'vertex', handle: h, ref: v, start: p, orig: clone(o) });
      }
      S.selected = hitTest(p);
      changed('select');
      if (S.selected) drag = { kind: 'move', start: p, orig: clone(selectedObject()) };
      return;
    }
    drag = { kind: 'draw', start: p, moved: false };
  }

  function move(e) {
    const p = view.toWorld(e);
    $('cursor').textContent = `x ${Math.round(p[0])}, y ${Math.round(p[1])}`;
    if (typeof Trial !== 'undefined' && Trial.active()) return Trial.hover(p);
    if (!drag) {
      if (S.drawing) (S.drawing.hover = snapPt(p)), draw();
      return;
    }
    const o = selectedObject();
    if (drag.kind === 'draw') {
      drag.moved = drag.moved || Math.hypot(p[0] - drag.start[0], p[1] - drag.start[1]) > 6 / view.scale;
      drag.now = p;
      if (drag.moved && S.mode !== 'ball') S.drawing = { points: rubber(drag.start, p), hover: null };
      return draw();
    }
    const fresh = clone(drag.orig);
    if (drag.kind === 'move') {
      const [dx, dy] = [snap(p[0] - drag.start[0]), snap(p[1] - drag.start[1])];
      M.mapPoints(fresh, ([x, y]) => [x + dx, y + dy]);
    } else if (drag.kind === 'vertex') {
      const idx = M.pointRefs(o).findIndex(([a, i]) => a === drag.ref[0] && i === drag.ref[1]);
      const [arr, i] = M.pointRefs(fresh)[idx];
      arr[i] = snapPt(p);
    } else if (drag.kind === 'corner') {
      const [ax, ay] = drag.handle.anchor;
      const [x0, y0, x1, y1] = M.bbox(drag.orig);
      const q = snapPt(p);
      const sx = Math.max(0.05, Math.abs(q[0] - ax) / Math.max(1e-6, x1 - x0));
      const sy = Math.max(0.05, Math.abs(q[1] - ay) / Math.max(1e-6, y1 - y0));
      M.scale(fresh, sx, sy, [ax, ay]);
    } else if (drag.kind === 'rotate') {
      const [x0, y0, x1, y1] = M.bbox(drag.orig);
      const c = [(x0 + x1) / 2, (y0 + y1) / 2];
      let a = Math.atan2(p[1] - c[1], p[0] - c[0]) - Math.PI / 2;
      if (S.grid) a = Math.round(a / (Math.PI / 36)) * (Math.PI / 36); // 5 degree steps
      M.rotate(fresh, a, c);
    }
    // Into the live object, so the numbers the drag does not change keep their text.
    if (!M.assignGeometry(o, fresh)) S.doc.world[S.selected.group][S.selected.name] = fresh;
    draw();
  }

  // The outline a drag draws: a rectangle, or for a container a cup (an open U).
  function rubber(a, b) {
    const [p, q] = [snapPt(a), snapPt(b)];
    const [x0, x1, y0, y1] = [Math.min(p[0], q[0]), Math.max(p[0], q[0]), Math.min(p[1], q[1]), Math.max(p[1], q[1])];
    if (S.mode === 'container') return [[x0, y1], [x0, y0], [x1, y0], [x1, y1]];
    if (S.mode === 'segment') return [p, q];
    return M.rect(p[0], p[1], q[0], q[1]);
  }

  function up(e) {
    if (!drag) return;
    const d = drag;
    drag = null;
    if (d.kind !== 'draw') return commit();
    const p = view.toWorld(e);
    const a = snapPt(d.start);
    if (S.mode === 'ball') {
      const r = d.moved ? M.round(Math.max(2, Math.hypot(p[0] - d.start[0], p[1] - d.start[1]))) : 15;
      return add('ball', { type: 'Ball', color: 'blue', density: 1, position: a, radius: r });
    }
    if (S.mode === 'segment') {
      S.drawing = null;
      const b = d.moved ? snapPt(p) : [a[0] + 60, a[1]];
      return add('segment', { type: 'Segment', color: 'black', density: 0, p1: a, p2: b, width: 4 });
    }
    if (d.moved) {
      S.drawing = null;
      return add(S.mode, fromOutline(S.mode, rubber(d.start, p)));
    }
    if (!S.drawing) S.drawing = { points: [], hover: null };
    addVertex(a);
  }

  function remove() {
    if (!S.selected) return;
    delete S.doc.world[S.selected.group][S.selected.name];
    status(`deleted ${S.selected.name}`);
    S.selected = null;
    commit();
  }

  function key(e) {
    const typing = ['INPUT', 'TEXTAREA', 'SELECT'].includes(document.activeElement.tagName);
    const ctrl = e.ctrlKey || e.metaKey;
    if (ctrl && e.key.toLowerCase() === 'z' && !typing) return e.preventDefault(), step(e.shiftKey ? S.redo : S.undo, e.shiftKey ? S.undo : S.redo);
    if (ctrl && e.key.toLowerCase() === 'y' && !typing) return e.preventDefault(), step(S.redo, S.undo);
    if (typing || ctrl) return;
    if (e.key === 'Enter' && S.drawing) return finish();
    if (e.key === 'Escape') return (S.drawing = null), setMode('select');
    if ((e.key === 'Delete' || e.key === 'Backspace') && S.selected) return remove();
    const o = selectedObject();
    const arrows = { ArrowLeft: [-1, 0], ArrowRight: [1, 0], ArrowUp: [0, 1], ArrowDown: [0, -1] };
    if (o && arrows[e.key]) {
      e.preventDefault();
      const k = e.shiftKey ? 10 : 1;
      M.mapPoints(o, ([x, y]) => [x + arrows[e.key][0] * k, y + arrows[e.key][1] * k]);
      return commit();
    }
    const modes = { v: 'select', p: 'poly', c: 'compound', b: 'ball', s: 'segment', u: 'container', g: 'goal', k: 'block' };
    if (modes[e.key]) setMode(modes[e.key]);
  }

  function init(canvas) {
    view = new VTView.View(canvas);
    canvas.addEventListener('pointerdown', down);
    window.addEventListener('pointermove', (e) => (e.target === canvas || drag ? move(e) : null));
    window.addEventListener('pointerup', up);
    canvas.addEventListener('dblclick', () => S.drawing && finish());
    window.addEventListener('keydown', key);
    window.addEventListener('resize', () => (view.fit(), draw()));
    document.querySelectorAll('#modes button').forEach((b) => b.addEventListener('click', () => setMode(b.dataset.mode)));
    $('undo').addEventListener('click', () => step(S.undo, S.redo));
    $('redo').addEventListener('click', () => step(S.redo, S.undo));
    $('delete').addEventListener('click', remove);
    $('snap').addEventListener('change', (e) => ((S.grid = Number(e.target.value)), draw()));
  }

  return { S, init, open, commit, setText, select, selectedObject, setMode, status, draw, onChange, clientPoint: (x, y) => view.clientPoint(x, y), view: () => view };
})();
