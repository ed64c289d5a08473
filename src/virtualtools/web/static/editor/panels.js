// The editor's side panels: the selected object's fields (exact numbers), the goal condition,
// the three tools in their 90 x 90 boxes, the level's texts and the JSON view, editable both
// ways. Every field writes into the document and makes one undoable edit.
'use strict';

const Panels = (() => {
  const M = VTModel;
  const S = Editor.S;
  const $ = (id) => document.getElementById(id);
  const h = (tag, attrs, ...kids) => {
    const el = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (k.startsWith('on')) el.addEventListener(k.slice(2), v);
      else if (v !== null && v !== undefined) el.setAttribute(k, v);
    }
    el.append(...kids);
    return el;
  };
  const COLORS = ['black', 'blue', 'red', 'green', 'grey'];
  const GOALS = ['SpecificInGoal', 'ManyInGoal', 'AnyInGoal', 'SpecificTouch', 'AnyTouch'];

  const fmtPts = (pts) => pts.map((p) => `${p[0]}, ${p[1]}`).join('\n');
  const fmtPieces = (pieces) => pieces.map(fmtPts).join('\n\n');
  function parsePts(text) {
    return text.trim().split('\n').filter((l) => l.trim()).map((l) => {
      const v = l.split(/[,\s]+/).filter(Boolean).map(Number);
      if (v.length !== 2 || !v.every(Number.isFinite)) throw new Error(`"${l.trim()}" is not "x, y"`);
      return v;
    });
  }
  function parsePieces(text) {
    const pieces = text.trim().split(/\n\s*\n/).map(parsePts);
    if (pieces.some((p) => p.length < 3)) throw new Error('every piece needs at least 3 "x, y" lines');
    return pieces;
  }
  const parseNum = (text) => {
    const v = Number(text);
    if (text.trim() === '' || !Number.isFinite(v)) throw new Error(`"${text}" is not a number`);
    return v;
  };

  // A labelled field that writes with ``set(value)`` on change; an error is said, not applied.
  function field(label, value, set, opts) {
    const o = opts || {};
    const input = o.rows ? h('textarea', { rows: o.rows, spellcheck: 'false' }) : h('input', { type: 'text', list: o.list || null });
    input.value = value === undefined || value === null ? '' : String(value);
    input.id = o.id || null;
    input.addEventListener('change', () => {
      try {
        set(input.value);
        Editor.commit();
      } catch (e) {
        Editor.status(`${label}: ${e.message}`, true);
      }
    });
    return h('label', { class: o.rows ? 'wide' : '' }, h('span', {}, label), input);
  }

  function rename(oldName, newName) {
    const w = S.doc.world;
    const group = S.selected.group;
    if (!newName || newName === oldName) return;
    if (newName in w.objects || newName in w.blocks || newName === 'PLACED') throw new Error(`the name ${newName} is taken`);
    const out = {};
    for (const [k, v] of Object.entries(w[group])) out[k === oldName ? newName : k] = v;
    w[group] = out;
    const g = w.gcond;
    if (g) {
      for (const k of ['goal', 'obj']) if (g[k] === oldName) g[k] = newName;
      for (const k of ['objlist', 'exclusions']) if (Array.isArray(g[k])) g[k] = g[k].map((n) => (n === oldName ? newName : n));
    }
    S.selected = { group, name: newName };
  }

  function properties() {
    const box = $('props');
    const o = Editor.selectedObject();
    if (!o) {
      box.replaceChildren(h('p', { class: 'hint' }, 'Nothing selected: click an object in the scene (or its name in a message).'));
      return;
    }
    const name = S.selected.name;
    const block = S.selected.group === 'blocks';
    const kids = [h('p', { class: 'kind' }, block ? 'no-placement block' : `${o.type}${Number(o.density) === 0 || o.type === 'Goal' ? ' (static)' : ' (dynamic)'}`)];
    kids.push(field('name', name, (v) => rename(name, v.trim()), { id: 'f-name' }));
    kids.push(field('colour', Array.isArray(o.color) ? JSON.stringify(o.color) : o.color, (v) => (o.color = v.trim().startsWith('[') ? JSON.parse(v) : v.trim()), { list: 'colours', id: 'f-color' }));
    if (!block && o.type !== 'Goal') {
      kids.push(field('density (0: static)', o.density, (v) => (o.density = parseNum(v)), { id: 'f-density' }));
      for (const k of ['friction', 'elasticity']) {
        kids.push(field(`${k} (empty: default)`, o[k], (v) => (v.trim() === '' ? delete o[k] : (o[k] = parseNum(v))), { id: `f-${k}` }));
      }
    }
    if (o.vertices) kids.push(field('vertices (x, y per line, clockwise)', fmtPts(o.vertices), (v) => (o.vertices = parsePts(v)), { rows: 6, id: 'f-vertices' }));
    if (o.polys) kids.push(field('pieces (convex, clockwise; a blank line between)', fmtPieces(o.polys), (v) => (o.polys = parsePieces(v)), { rows: 8, id: 'f-polys' }));
    if (o.points) kids.push(field('points (the inside of the wall)', fmtPts(o.points), (v) => (o.points = parsePts(v)), { rows: 5, id: 'f-points' }));
    if (o.position) {
      kids.push(field('position x, y', `${o.position[0]}, ${o.position[1]}`, (v) => (o.position = parsePts(v)[0]), { id: 'f-position' }));
      kids.push(field('radius', o.radius, (v) => (o.radius = parseNum(v)), { id: 'f-radius' }));
    }
    if (o.p1) {
      kids.push(field('end 1 x, y', `${o.p1[0]}, ${o.p1[1]}`, (v) => (o.p1 = parsePts(v)[0]), { id: 'f-p1' }));
      kids.push(field('end 2 x, y', `${o.p2[0]}, ${o.p2[1]}`, (v) => (o.p2 = parsePts(v)[0]), { id: 'f-p2' }));
    }
    if (o.width !== undefined) kids.push(field('width', o.width, (v) => (o.width = parseNum(v)), { id: 'f-width' }));
    const buttons = h('div', { class: 'row' });
    if (o.vertices || o.polys) {
      buttons.append(h('button', { id: 'reverse', title: 'List the vertices in the opposite order (the engine needs clockwise)', onclick: () => {
        if (o.vertices) o.vertices = o.vertices.slice().reverse();
        else o.polys = o.polys.map((p) => p.slice().reverse());
        Editor.commit();
      } }, 'Reverse winding'));
    }
    buttons.append(h('button', { id: 'duplicate', onclick: () => duplicate(o) }, 'Duplicate'));
    kids.push(buttons);
    box.replaceChildren(...kids);
  }

  function duplicate(o) {
    const w = S.doc.world;
    const copy = JSON.parse(JSON.stringify(o));
    M.mapPoints(copy, ([x, y]) => [x + 20, y - 20]);
    const name = M.uniqueName(new Set([...Object.keys(w.objects), ...Object.keys(w.blocks)]), S.selected.name);
    w[S.selected.group][name] = copy;
    S.selected = { group: S.selected.group, name };
    Editor.commit();
  }

  function goal() {
    const w = S.doc.world;
    const g = w.gcond;
    const names = Object.keys(w.objects);
    const options = (list, value) => list.map((n) => h('option', { value: n, ...(n === value ? { selected: '' } : {}) }, n));
    const type = h('select', { id: 'g-type' }, ...options(['none (a playground)', ...GOALS], g ? g.type : 'none (a playground)'));
    type.addEventListener('change', () => {
      if (!GOALS.includes(type.value)) w.gcond = null;
      else {
        const areas = names.filter((n) => ['Goal', 'Container'].includes(w.objects[n].type));
        const next = { type: type.value, goal: (g && g.goal) || areas[0] || names[0] || '' };
        if (type.value.startsWith('Specific')) next.obj = (g && g.obj) || names.find((n) => !n.startsWith('_') && w.objects[n].type === 'Ball') || 'PLACED';
        if (type.value === 'ManyInGoal') next.objlist = (g && g.objlist) || [];
        if (type.value === 'AnyInGoal') next.exclusions = (g && g.exclusions) || [];
        next.duration = g && g.duration !== undefined ? g.duration : 3;
        w.gcond = next;
      }
      Editor.commit();
    });
    const kids = [h('label', {}, h('span', {}, 'goal type'), type)];
    if (g) {
      const pick = (label, key, list, id) => {
        const sel = h('select', { id }, ...options(list, g[key]));
        sel.addEventListener('change', () => ((g[key] = sel.value), Editor.commit()));
        return h('label', {}, h('span', {}, label), sel);
      };
      kids.push(pick(g.type.endsWith('Touch') ? 'goal object' : 'goal area (Goal or Container)', 'goal', names, 'g-goal'));
      if ('obj' in g) kids.push(pick('target object', 'obj', [...names, 'PLACED'], 'g-obj'));
      for (const k of ['objlist', 'exclusions']) {
        if (k in g) kids.push(field(k === 'objlist' ? 'objects (comma-separated)' : 'excluded (comma-separated)', g[k].join(', '), (v) => (g[k] = v.split(',').map((s) => s.trim()).filter(Boolean)), { id: `g-${k}` }));
      }
      kids.push(field('duration (world s)', g.duration, (v) => (g.duration = parseNum(v)), { id: 'g-duration' }));
    }
    $('goal').replaceChildren(...kids);
  }

  function texts() {
    const d = S.doc;
    const meta = d.meta && typeof d.meta === 'object' ? d.meta : null;
    $('level-texts').replaceChildren(
      field('instruction (sucText)', d.sucText, (v) => (d.sucText = v), { id: 't-suc' }),
      field('gravity (px/s²)', d.world.gravity, (v) => (d.world.gravity = parseNum(v)), { id: 't-gravity' }),
      h('p', { class: 'hint', id: 't-pair' }, meta && meta.pair ? `A/B pair of ${meta.pair} (meta.pair)` : 'no A/B pair (meta.pair)'),
    );
  }

  // ----- tools ----------------------------------------------------------------------------------
  let toolDrawing = null; // {tool, points}

  function toolOrder() {
    const d = S.doc;
    return Array.isArray(d.toolNames) && d.toolNames.length ? d.toolNames.filter((n) => n in (d.tools || {})) : Object.keys(d.tools || {});
  }

  function tools() {
    const d = S.doc;
    d.tools = d.tools || {};
    const cards = toolOrder().map((name, i) => {
      const canvas = h('canvas', { class: 'toolbox', id: `tool-${i}`, title: `${name}: click vertices here after "Draw"` });
      const drawing = toolDrawing && toolDrawing.tool === name ? toolDrawing.points : null;
      canvas.addEventListener('pointerdown', (e) => {
        if (!toolDrawing || toolDrawing.tool !== name) return;
        const r = canvas.getBoundingClientRect();
        const B = M.TOOL_BOX;
        const p = [Math.round(((e.clientX - r.left) / r.width) * B - B / 2), Math.round(B / 2 - ((e.clientY - r.top) / r.height) * B)];
        const cand = toolDrawing.points.concat([p]);
        const why = cand.length >= 3 ? M.convexProblem(cand, true) : null;
        if (why) Editor.status(`vertex refused: ${why}; a tool piece must be convex`, true);
        else toolDrawing.points = cand;
        tools();
      });
      const text = field('pieces (x, y from the placement point)', fmtPieces(d.tools[name]), (v) => (d.tools[name] = parsePieces(v)), { rows: 4, id: `tool-${i}-text` });
      const draw = h('button', { id: `tool-${i}-draw`, onclick: () => {
        if (toolDrawing && toolDrawing.tool === name) {
          if (toolDrawing.points.length >= 3) d.tools[name] = [M.clockwise(toolDrawing.points)];
          toolDrawing = null;
          Editor.commit();
        } else (toolDrawing = { tool: name, points: [] }), tools();
      } }, drawing ? 'Done' : 'Draw');
      const drop = h('button', { id: `tool-${i}-delete`, onclick: () => {
        delete d.tools[name];
        if (Array.isArray(d.toolNames)) d.toolNames = d.toolNames.filter((n) => n !== name);
        Editor.commit();
      } }, 'Delete');
      const card = h('div', { class: 'tool' }, h('b', {}, name), canvas, h('div', { class: 'row' }, draw, drop), text);
      requestAnimationFrame(() => VTView.drawTool(canvas, d.tools[name], { drawing, selected: !!drawing }));
      return card;
    });
    const addButton = h('button', { id: 'add-tool', onclick: () => {
      const name = M.uniqueName(new Set(Object.keys(d.tools)), `obj${Object.keys(d.tools).length + 1}`);
      d.tools[name] = [[[-15, -15], [-15, 15], [15, 15], [15, -15]]];
      if (Array.isArray(d.toolNames) || !('toolNames' in d)) d.toolNames = [...(d.toolNames || []), name];
      Editor.commit();
    } }, '+ Add tool');
    if (toolOrder().length >= 3) addButton.disabled = true;
    $('tools').replaceChildren(...cards, addButton);
  }

  // ----- the JSON view ---------------------------------------------------------------------------
  let typing = null;
  function json(source) {
    if (source !== 'json') $('json').value = S.text;
  }

  function init() {
    $('json').addEventListener('input', () => {
      clearTimeout(typing);
      typing = setTimeout(() => Editor.setText($('json').value), 400);
    });
    Editor.onChange((source) => {
      json(source);
      properties();
      if (source !== 'select') goal(), texts(), tools();
    });
  }

  return { init, toolOrder };
})();
