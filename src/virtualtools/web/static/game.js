// The game component: one level on a canvas, drawn as in the paper (black static, blue dynamic,
// red target, green goal, grey no-placement blocks), the three tools in boxes on the right.
// Pick a tool, a ghost follows the pointer (red where the placement is illegal), click to place:
// the core (VTCore, the same bundle the server simulates with) runs the physics, stepped at the
// world clock with a fixed-step accumulator, so the outcome never depends on the frame rate.
'use strict';

const WORLD = 600; // world units (the game's pixels), y up
const PANEL = 200; // the tool panel to the right of the scene
const COLORS = { black: '#000', blue: '#1f4fe0', red: '#e01f1f', green: '#2bb24c', grey: '#bbb', gray: '#bbb' };

class Game {
  // opts: {level (the level's JSON), onPlace(tool, x, y, success), onIllegal(tool, x, y, reason),
  //        onReset(), onSuccess(), pointerTypes: ['mouse', 'pen'] (add 'touch' to opt in),
  //        below: px the page keeps under the scene (its buttons; 110 by default)}
  constructor(container, opts) {
    this.opts = opts;
    this.container = container;
    this.levelJson = opts.level;
    this.level = VTCore.prepareLevel(opts.level);
    this.tools = Object.keys(this.level.tools);
    this.objColor = {};
    for (const [name, o] of Object.entries(opts.level.world.objects || {})) this.objColor[name] = o.color;
    this.canvas = document.createElement('canvas');
    this.canvas.id = 'scene';
    container.appendChild(this.canvas);
    this.ctx = this.canvas.getContext('2d');
    this.selected = null;
    this.pointer = null;
    this.run = null;
    this.acc = 0;
    this.last = null;
    this.placed = null;
    this.scene = VTCore.sceneShapes(this.level);
    this.pointerTypes = opts.pointerTypes || ['mouse', 'pen'];
    this.speed = Math.min(20, Math.max(1, Number(opts.speed) || 1));
    this.canvas.addEventListener('pointermove', (e) => this.move(e));
    this.canvas.addEventListener('pointerleave', () => ((this.pointer = null), this.draw()));
    this.canvas.addEventListener('pointerdown', (e) => this.click(e));
    this.resize = () => this.fit();
    window.addEventListener('resize', this.resize);
    this.fit();
    this.frame = requestAnimationFrame((t) => this.tick(t));
  }

  // Freeze the scene: no more steps, callbacks or clicks. The page calls this as soon as the
  // participant moves on, so a run still playing cannot report (say) a success for a level
  // the server has already left while the next one loads.
  stop() {
    this.stopped = true;
    cancelAnimationFrame(this.frame);
  }

  destroy() {
    this.stop();
    window.removeEventListener('resize', this.resize);
    this.canvas.remove();
  }

  // Scale to the window, keeping world coordinates exact: the backing store is in device
  // pixels (devicePixelRatio), drawing is in logical units (the scene's 600 plus the panel).
  // The scene fills what is left of the window from where the page put it.
  fit() {
    const w = WORLD + PANEL;
    const r = this.container.getBoundingClientRect();
    const below = this.opts.below === undefined ? 110 : this.opts.below;
    const availW = Math.max(320, window.innerWidth - Math.max(r.left, 0) - 24);
    const availH = Math.max(240, window.innerHeight - Math.max(r.top, 0) - below);
    this.scale = Math.min(availW / w, availH / WORLD, 1.5);
    const dpr = window.devicePixelRatio || 1;
    this.canvas.style.width = `${w * this.scale}px`;
    this.canvas.style.height = `${WORLD * this.scale}px`;
    this.canvas.width = Math.round(w * this.scale * dpr);
    this.canvas.height = Math.round(WORLD * this.scale * dpr);
    this.ctx.setTransform(this.scale * dpr, 0, 0, this.scale * dpr, 0, 0);
    this.draw();
  }

  // Pointer to logical canvas units; the world position is rounded to whole units, as the
  // original game recorded it.
  logical(e) {
    const r = this.canvas.getBoundingClientRect();
    return [((e.clientX - r.left) / r.width) * (WORLD + PANEL), ((e.clientY - r.top) / r.height) * WORLD];
  }

  toWorld(lx, ly) {
    return [Math.round(lx), Math.round(WORLD - ly)];
  }

  // Where the pointer must be for world position (x, y), in client pixels (for tests and replays).
  clientPoint(x, y) {
    const r = this.canvas.getBoundingClientRect();
    return [r.left + (x / (WORLD + PANEL)) * r.width, r.top + ((WORLD - y) / WORLD) * r.height];
  }

  // The client pixel at the centre of tool i's box (for tests).
  toolPoint(i) {
    const [bx, by, bw, bh] = this.toolBox(i);
    const r = this.canvas.getBoundingClientRect();
    return [r.left + ((bx + bw / 2) / (WORLD + PANEL)) * r.width, r.top + ((by + bh / 2) / WORLD) * r.height];
  }

  toolBox(i) {
    const size = 170;
    return [WORLD + (PANEL - size) / 2, 20 + i * (size + 25), size, size];
  }

  move(e) {
    if (!this.pointerTypes.includes(e.pointerType)) return;
    this.pointer = this.logical(e);
    this.draw();
  }

  click(e) {
    if (this.stopped || !this.pointerTypes.includes(e.pointerType)) return;
    const [lx, ly] = this.logical(e);
    if (lx >= WORLD) {
      for (let i = 0; i < this.tools.length; i++) {
        const [bx, by, bw, bh] = this.toolBox(i);
        if (lx >= bx && lx <= bx + bw && ly >= by && ly <= by + bh && !this.run) this.selected = this.tools[i];
      }
      this.draw();
      return;
    }
    if (!this.selected || this.run) return;
    const [x, y] = this.toWorld(lx, ly);
    this.place(this.selected, x, y);
  }

  // Place a tool at a world position (what a click does); true if it was legal.
  place(tool, x, y) {
    const legality = VTCore.checkPlacement(this.level, tool, x, y);
    if (!legality.legal) {
      this.opts.onIllegal && this.opts.onIllegal(tool, x, y, legality.reason);
      return false;
    }
    // The outcome of the full run, computed now so the event carries it at once (a crash
    // later loses nothing); the animation below reaches the same end, step by step.
    const outcome = VTCore.simulate(this.level, tool, [x, y], { finalState: false });
    this.run = VTCore.startRun(this.level, tool, [x, y]);
    this.placed = { tool, x, y };
    this.selected = null;
    this.acc = 0;
    this.last = null;
    this.opts.onPlace && this.opts.onPlace(tool, x, y, outcome.success);
    return true;
  }

  reset() {
    if (this.stopped) return;
    this.run = null;
    this.placed = null;
    this.draw();
    this.opts.onReset && this.opts.onReset();
  }

  tick(t) {
    if (this.stopped) return;
    if (this.run && !this.run.done) {
      // speed: a piloting aid (?speed=N in the URL, at most 20); 1 is the world clock.
      if (this.last !== null) this.acc += Math.min((t - this.last) / 1000, 0.5) * this.speed;
      this.last = t;
      // One world step per 0.1 s of real time, whatever the refresh rate.
      while (this.acc >= 0.1 && !this.run.done) {
        this.acc -= 0.1;
        this.run.step();
        if (this.run.won) this.opts.onSuccess && this.opts.onSuccess();
      }
      this.draw();
    }
    this.frame = requestAnimationFrame((tt) => this.tick(tt));
  }

  colorOf(s) {
    if (s.type === 'Block') return COLORS.grey;
    if (s.name === 'PLACED') return COLORS.blue;
    const c = this.objColor[s.name];
    return COLORS[c] || c || (s.dynamic ? COLORS.blue : COLORS.black);
  }

  path(verts) {
    const c = this.ctx;
    c.beginPath();
    c.moveTo(verts[0], WORLD - verts[1]);
    for (let k = 2; k < verts.length; k += 2) c.lineTo(verts[k], WORLD - verts[k + 1]);
    c.closePath();
  }

  drawShape(s, color, alpha) {
    const c = this.ctx;
    c.globalAlpha = alpha;
    c.fillStyle = color;
    c.strokeStyle = color;
    if (s.kind === 'poly') {
      this.path(s.verts);
      c.fill();
    } else if (s.kind === 'circle') {
      c.beginPath();
      c.arc(s.c[0], WORLD - s.c[1], s.r, 0, 2 * Math.PI);
      c.fill();
    } else {
      c.lineWidth = 2 * s.r;
      c.lineCap = 'round';
      c.beginPath();
      c.moveTo(s.a[0], WORLD - s.a[1]);
      c.lineTo(s.b[0], WORLD - s.b[1]);
      c.stroke();
    }
    c.globalAlpha = 1;
  }

  drawTool(tool, ox, oy, color, alpha, scale) {
    for (const piece of this.level.tools[tool]) {
      const v = [];
      for (let k = 0; k < piece.length; k += 2) v.push(ox + piece[k] * scale, oy + piece[k + 1] * scale);
      this.drawShape({ kind: 'poly', verts: v }, color, alpha);
    }
  }

  draw() {
    const c = this.ctx;
    c.clearRect(0, 0, WORLD + PANEL, WORLD);
    c.fillStyle = '#fff';
    c.fillRect(0, 0, WORLD, WORLD);
    const shapes = this.run ? this.run.shapes() : this.scene;
    // Goals and blocks under the solids.
    for (const s of shapes) if (s.sensor) this.drawShape(s, s.type === 'Block' ? COLORS.grey : COLORS.green, s.type === 'Block' ? 0.8 : 0.55);
    for (const s of shapes) if (!s.sensor) this.drawShape(s, this.colorOf(s), 1);
    // The panel: three tools, each drawn to fit its box.
    c.fillStyle = '#eee';
    c.fillRect(WORLD, 0, PANEL, WORLD);
    this.tools.forEach((tool, i) => {
      const [bx, by, bw, bh] = this.toolBox(i);
      c.fillStyle = '#fff';
      c.fillRect(bx, by, bw, bh);
      c.lineWidth = this.selected === tool ? 4 : 1;
      c.strokeStyle = this.selected === tool ? '#e0a000' : '#888';
      c.strokeRect(bx, by, bw, bh);
      let ext = 1;
      for (const piece of this.level.tools[tool]) for (const v of piece) ext = Math.max(ext, Math.abs(v));
      const k = Math.min(1, (bw / 2 - 12) / ext);
      this.drawTool(tool, bx + bw / 2, WORLD - (by + bh / 2), COLORS.blue, 1, k);
    });
    // The ghost.
    if (this.selected && !this.run && this.pointer && this.pointer[0] < WORLD) {
      const [x, y] = this.toWorld(this.pointer[0], this.pointer[1]);
      const legal = VTCore.checkPlacement(this.level, this.selected, x, y).legal;
      this.drawTool(this.selected, x, y, legal ? COLORS.blue : COLORS.red, 0.5, 1);
    }
  }
}

window.Game = Game;
