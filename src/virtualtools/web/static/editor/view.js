// Drawing the level being edited, as the game draws it (game.js: black static, blue dynamic,
// red target, green goal areas, grey no-placement blocks), from the core's own prepared
// geometry (container walls included); over it the editor's marks: the selection and its
// handles, the shape being drawn, the grid, problems in red, the try-it ghost and a heat map.
'use strict';

const VTView = (() => {
  const W = VTModel.WORLD;
  const COLORS = { black: '#000', blue: '#1f4fe0', red: '#e01f1f', green: '#2bb24c', grey: '#bbb', gray: '#bbb' };
  const cssColor = (c, fallback) => {
    if (Array.isArray(c)) return `rgba(${c[0]},${c[1]},${c[2]},${c.length > 3 ? c[3] / 255 : 1})`;
    return COLORS[c] || c || fallback;
  };

  // The core's primitives of every object, prepared one object at a time, so one object that
  // cannot be prepared (a field missing while being typed) is drawn as an outline instead.
  const cache = new Map();
  function primitives(doc) {
    const out = [];
    const w = doc.world || {};
    const defaults = w.defaults || {};
    for (const [name, o] of Object.entries(w.objects || {})) {
      const key = JSON.stringify([name, o, defaults]);
      if (!cache.has(key)) {
        let prims = null;
        try {
          prims = VTCore.prepareLevel({ world: { defaults, objects: { [name]: o }, blocks: {} }, tools: {} }).primitives;
        } catch (e) {
          prims = null;
        }
        if (cache.size > 5000) cache.clear();
        cache.set(key, prims);
      }
      out.push({ name, o, prims: cache.get(key), block: false });
    }
    for (const [name, b] of Object.entries(w.blocks || {})) {
      const verts = (b.vertices || []).flat().map(Number);
      out.push({ name, o: b, prims: [{ kind: 'poly', verts, name, category: 'block' }], block: true });
    }
    return out;
  }

  class View {
    constructor(canvas) {
      this.canvas = canvas;
      this.ctx = canvas.getContext('2d');
      this.fit();
    }

    fit() {
      const dpr = window.devicePixelRatio || 1;
      const css = this.canvas.getBoundingClientRect().width || W;
      this.scale = css / W;
      this.canvas.width = Math.round(W * this.scale * dpr);
      this.canvas.height = Math.round(W * this.scale * dpr);
      this.ctx.setTransform(this.scale * dpr, 0, 0, this.scale * dpr, 0, 0);
    }

    // Client pixel -> world point (y up), and back.
    toWorld(e) {
      const r = this.canvas.getBoundingClientRect();
      return [((e.clientX - r.left) / r.width) * W, W - ((e.clientY - r.top) / r.height) * W];
    }

    clientPoint(x, y) {
      const r = this.canvas.getBoundingClientRect();
      return [r.left + (x / W) * r.width, r.top + ((W - y) / W) * r.height];
    }

    path(flat) {
      const c = this.ctx;
      c.beginPath();
      c.moveTo(flat[0], W - flat[1]);
      for (let k = 2; k < flat.length; k += 2) c.lineTo(flat[k], W - flat[k + 1]);
      c.closePath();
    }

    prim(p, color, alpha) {
      const c = this.ctx;
      c.globalAlpha = alpha;
      c.fillStyle = color;
      c.strokeStyle = color;
      if (p.kind === 'poly') {
        this.path(p.verts);
        c.fill();
      } else if (p.kind === 'circle') {
        c.beginPath();
        c.arc(p.c[0], W - p.c[1], p.r, 0, 2 * Math.PI);
        c.fill();
      } else {
        c.lineWidth = 2 * p.r;
        c.lineCap = 'round';
        c.beginPath();
        c.moveTo(p.ends[0][0], W - p.ends[0][1]);
        c.lineTo(p.ends[1][0], W - p.ends[1][1]);
        c.stroke();
      }
      c.globalAlpha = 1;
    }

    outline(points, color, width, closed, dash) {
      const c = this.ctx;
      if (!points.length) return;
      c.strokeStyle = color;
      c.lineWidth = width;
      c.setLineDash(dash || []);
      c.beginPath();
      points.forEach(([x, y], i) => (i ? c.lineTo(x, W - y) : c.moveTo(x, W - y)));
      if (closed) c.closePath();
      c.stroke();
      c.setLineDash([]);
    }

    // state: {doc, selected, problem, grid, drawing, ghost, run, heat}
    draw(state) {
      const c = this.ctx;
      c.clearRect(0, 0, W, W);
      c.fillStyle = '#fff';
      c.fillRect(0, 0, W, W);
      if (state.grid) {
        c.strokeStyle = '#eef';
        c.lineWidth = 1;
        for (let v = state.grid; v < W; v += state.grid) {
          c.beginPath();
          c.moveTo(v, 0), c.lineTo(v, W), c.moveTo(0, v), c.lineTo(W, v);
          c.stroke();
        }
      }
      const objs = state.run ? null : primitives(state.doc);
      if (state.run) this.drawRun(state);
      else {
        const dflt = (state.doc.world.defaults || {}).density;
        for (const it of objs) {
          for (const p of it.prims || []) if (p.category !== 'solid') this.prim(p, p.category === 'block' ? COLORS.grey : COLORS.green, p.category === 'block' ? 0.8 : 0.55);
        }
        for (const it of objs) {
          const dynamic = it.o.type !== 'Goal' && Number(it.o.density === undefined ? dflt : it.o.density) !== 0;
          const color = cssColor(it.o.color, dynamic ? COLORS.blue : COLORS.black);
          if (!it.prims) this.outline(VTModel.pointRefs(it.o).map(([a, i]) => VTModel.pt(a[i])), '#e01f1f', 2, true, [4, 3]);
          for (const p of it.prims || []) if (p.category === 'solid') this.prim(p, color, 1);
        }
      }
      if (state.heat) this.drawHeat(state.heat);
      if (state.problem) {
        const o = state.doc.world.objects[state.problem] || state.doc.world.blocks[state.problem];
        if (o) this.box(o, '#e01f1f', [6, 3]);
      }
      if (state.selected && !state.run) this.handles(state.selected);
      if (state.drawing && state.drawing.points.length) {
        const d = state.drawing;
        const pts = d.points.concat(d.hover ? [d.hover] : []);
        this.outline(pts, d.refused ? '#e01f1f' : '#e0a000', 2, false);
        for (const [x, y] of d.points) c.fillStyle = '#e0a000', c.fillRect(x - 3, W - y - 3, 6, 6);
      }
      if (state.ghost) this.drawGhost(state.ghost);
    }

    drawRun(state) {
      const names = state.doc.world.objects;
      for (const s of state.run.shapes()) if (s.sensor) this.prim(asPrim(s), s.type === 'Block' ? COLORS.grey : COLORS.green, s.type === 'Block' ? 0.8 : 0.55);
      for (const s of state.run.shapes()) {
        if (s.sensor) continue;
        const o = names[s.name];
        const color = s.name === 'PLACED' ? COLORS.blue : cssColor(o && o.color, s.dynamic ? COLORS.blue : COLORS.black);
        this.prim(asPrim(s), color, 1);
      }
    }

    drawGhost(g) {
      for (const piece of g.polys) {
        const flat = [];
        for (const [x, y] of piece) flat.push(g.x + Number(x), g.y + Number(y));
        this.prim({ kind: 'poly', verts: flat }, g.legal ? COLORS.blue : COLORS.red, 0.5);
      }
    }

    // heat: {points, cells (0 illegal, 1 fails, 2 solves), step}
    drawHeat(h) {
      const c = this.ctx;
      const half = h.step / 2;
      h.points.forEach(([x, y], i) => {
        const v = h.cells[i];
        c.fillStyle = v === 2 ? 'rgba(0,170,60,0.75)' : v === 1 ? 'rgba(120,120,120,0.18)' : 'rgba(224,31,31,0.22)';
        c.fillRect(x - half + 1, W - y - half + 1, h.step - 2, h.step - 2);
      });
    }

    box(o, color, dash) {
      const [x0, y0, x1, y1] = VTModel.bbox(o);
      this.outline(VTModel.rect(x0 - 3, y0 - 3, x1 + 3, y1 + 3), color, 2, true, dash);
    }

    // The selection's box, its resize corners, its rotation knob and its vertices.
    handles(sel) {
      const c = this.ctx;
      this.box(sel.obj, '#e0a000', [5, 3]);
      for (const h of this.handlePoints(sel.obj)) {
        c.fillStyle = h.kind === 'rotate' ? '#e0a000' : '#fff';
        c.strokeStyle = '#a07000';
        c.lineWidth = 1.5;
        c.beginPath();
        if (h.kind === 'rotate') c.arc(h.x, W - h.y, 6, 0, 2 * Math.PI);
        else c.rect(h.x - 4, W - h.y - 4, 8, 8);
        c.fill();
        c.stroke();
      }
      for (const [arr, i] of VTModel.pointRefs(sel.obj)) {
        const [x, y] = VTModel.pt(arr[i]);
        c.fillStyle = '#a07000';
        c.beginPath();
        c.arc(x, W - y, 3, 0, 2 * Math.PI);
        c.fill();
      }
    }

    // Where the handles of object o are (world units): four corners, one rotation knob.
    handlePoints(o) {
      const [x0, y0, x1, y1] = VTModel.bbox(o);
      const out = [
        { kind: 'corner', x: x0 - 3, y: y0 - 3, anchor: [x1, y1] },
        { kind: 'corner', x: x1 + 3, y: y0 - 3, anchor: [x0, y1] },
        { kind: 'corner', x: x0 - 3, y: y1 + 3, anchor: [x1, y0] },
        { kind: 'corner', x: x1 + 3, y: y1 + 3, anchor: [x0, y0] },
      ];
      if (o.type !== 'Ball') out.push({ kind: 'rotate', x: (x0 + x1) / 2, y: y1 + 22 });
      return out;
    }
  }

  function asPrim(s) {
    if (s.kind === 'poly') return { kind: 'poly', verts: s.verts };
    if (s.kind === 'circle') return { kind: 'circle', c: s.c, r: s.r };
    return { kind: 'segment', ends: [s.a, s.b], r: s.r };
  }

  // A tool in its 90 x 90 box, drawn on its own small canvas (the placement point in the middle).
  function drawTool(canvas, polys, opts) {
    const o = opts || {};
    const dpr = window.devicePixelRatio || 1;
    const size = canvas.getBoundingClientRect().width || 180;
    const k = size / VTModel.TOOL_BOX;
    canvas.width = Math.round(size * dpr);
    canvas.height = Math.round(size * dpr);
    const c = canvas.getContext('2d');
    c.setTransform(k * dpr, 0, 0, k * dpr, 0, 0);
    const B = VTModel.TOOL_BOX;
    c.fillStyle = '#fff';
    c.fillRect(0, 0, B, B);
    c.strokeStyle = '#eef';
    c.lineWidth = 1 / k;
    for (let v = 5; v < B; v += 5) c.beginPath(), c.moveTo(v, 0), c.lineTo(v, B), c.moveTo(0, v), c.lineTo(B, v), c.stroke();
    c.strokeStyle = '#bbb';
    c.beginPath(), c.moveTo(B / 2, 0), c.lineTo(B / 2, B), c.moveTo(0, B / 2), c.lineTo(B, B / 2), c.stroke();
    for (const piece of polys || []) {
      c.beginPath();
      piece.forEach(([x, y], i) => (i ? c.lineTo(B / 2 + Number(x), B / 2 - Number(y)) : c.moveTo(B / 2 + Number(x), B / 2 - Number(y))));
      c.closePath();
      c.fillStyle = o.bad ? COLORS.red : COLORS.blue;
      c.fill();
    }
    if (o.drawing && o.drawing.length) {
      c.strokeStyle = '#e0a000';
      c.lineWidth = 2 / k;
      c.beginPath();
      o.drawing.forEach(([x, y], i) => (i ? c.lineTo(B / 2 + x, B / 2 - y) : c.moveTo(B / 2 + x, B / 2 - y)));
      c.stroke();
    }
    if (o.selected) {
      c.strokeStyle = '#e0a000';
      c.lineWidth = 4 / k;
      c.strokeRect(0, 0, B, B);
    }
  }

  return { View, drawTool, cssColor };
})();
