// Reading a level in the original JSON format into a prepared form: coerced numbers, flat
// vertex arrays and container geometry, computed once per level and reused by every
// simulation (ORIGINAL-SEMANTICS §2-§3).
'use strict';

const sq = (v) => v * v;

const G = require('./geometry');

const num = (v) => Number(v);

// Container walls (§3.3): one quad per polyline segment. The offset at each point goes to the
// left of the direction of travel; the ends are cut axis-aligned, interior corners take the
// signs of the bisector. Quads come out as [right_i, left_i, left_i+1, right_i+1], which is
// clockwise, and reproduces the worked examples of §3.3 exactly.
function containerWalls(points, r) {
  const n = points.length;
  const off = new Array(n);
  const sign = (v) => (v > 0 ? 1 : v < 0 ? -1 : 0);
  for (let i = 0; i < n; i++) {
    if (i === 0 || i === n - 1) {
      const a = i === 0 ? points[0] : points[n - 2];
      const b = i === 0 ? points[1] : points[n - 1];
      const dx = b[0] - a[0];
      const dy = b[1] - a[1];
      off[i] = Math.abs(dy) >= Math.abs(dx) ? [sign(-dy) * r, 0] : [0, sign(dx) * r];
    } else {
      const p = points[i - 1];
      const q = points[i];
      const s = points[i + 1];
      const l1 = Math.sqrt(sq(q[0] - p[0]) + sq(q[1] - p[1])) || 1;
      const l2 = Math.sqrt(sq(s[0] - q[0]) + sq(s[1] - q[1])) || 1;
      const nx = -(q[1] - p[1]) / l1 - (s[1] - q[1]) / l2;
      const ny = (q[0] - p[0]) / l1 + (s[0] - q[0]) / l2;
      off[i] = [sign(nx) * r, sign(ny) * r];
    }
  }
  const quads = [];
  for (let i = 0; i < n - 1; i++) {
    const a = points[i];
    const b = points[i + 1];
    let quad = [
      a[0] - off[i][0], a[1] - off[i][1],
      a[0] + off[i][0], a[1] + off[i][1],
      b[0] + off[i + 1][0], b[1] + off[i + 1][1],
      b[0] - off[i + 1][0], b[1] - off[i + 1][1],
    ];
    if (G.signedArea(quad) < 0) quad = G.reversePoly(quad);
    quads.push(quad);
  }
  return quads;
}

function containerSensor(points) {
  let flat = G.flatten(points);
  if (G.signedArea(flat) < 0) flat = G.reversePoly(flat);
  return flat;
}

function material(o, defaults, key) {
  return o[key] === undefined || o[key] === null ? num(defaults[key]) : num(o[key]);
}

// One prepared object: everything the builder and the legality check need.
function prepareObject(name, o, defaults) {
  const type = o.type;
  const density = type === 'Goal' ? 0 : material(o, defaults, 'density');
  const p = {
    name,
    type,
    density,
    dynamic: type !== 'Goal' && density !== 0,
    friction: material(o, defaults, 'friction'),
    elasticity: material(o, defaults, 'elasticity'),
    velocity: o.velocity ? [num(o.velocity[0]), num(o.velocity[1])] : null,
  };
  if (type === 'Poly' || type === 'Goal') {
    p.verts = G.flatten(o.vertices);
  } else if (type === 'Ball') {
    p.position = [num(o.position[0]), num(o.position[1])];
    p.radius = num(o.radius);
  } else if (type === 'Segment') {
    p.p1 = [num(o.p1[0]), num(o.p1[1])];
    p.p2 = [num(o.p2[0]), num(o.p2[1])];
    p.radius = num(o.width) / 2;
  } else if (type === 'Compound') {
    p.polys = o.polys.map(G.flatten);
  } else if (type === 'Container') {
    p.points = o.points.map((q) => [num(q[0]), num(q[1])]);
    p.radius = num(o.width) / 2;
    p.walls = containerWalls(p.points, p.radius);
    p.sensor = containerSensor(p.points);
  } else {
    throw new Error(`object ${name}: unknown type ${type}`);
  }
  return p;
}

// Primitives in world coordinates at the initial pose, for the placement test (§4.3).
function primitivesOf(p, category) {
  const poly = (verts, cat) => ({ kind: 'poly', verts, name: p.name, category: cat });
  switch (p.type) {
    case 'Poly':
      return [poly(p.verts, category)];
    case 'Goal':
      return [poly(p.verts, 'goal')];
    case 'Ball':
      return [{ kind: 'circle', c: p.position, r: p.radius, name: p.name, category }];
    case 'Segment':
      return [{ kind: 'segment', ends: [p.p1, p.p2], r: p.radius, name: p.name, category }];
    case 'Compound':
      return p.polys.map((v) => poly(v, category));
    case 'Container':
      return p.walls.map((v) => poly(v, category)).concat([poly(p.sensor, 'goal')]);
    default:
      return [];
  }
}

function prepareLevel(level) {
  if (!level || !level.world) throw new Error('level has no "world"');
  const w = level.world;
  const defaults = Object.assign(
    { density: 1, friction: 0.5, elasticity: 0.5 },
    w.defaults || {},
  );
  const objects = [];
  for (const name of Object.keys(w.objects || {})) {
    objects.push(prepareObject(name, w.objects[name], defaults));
  }
  const blocks = [];
  for (const name of Object.keys(w.blocks || {})) {
    blocks.push({ name, verts: G.flatten(w.blocks[name].vertices) });
  }
  const tools = {};
  for (const name of Object.keys(level.tools || {})) {
    tools[name] = level.tools[name].map(G.flatten);
  }
  const primitives = [];
  for (const p of objects) primitives.push(...primitivesOf(p, 'solid'));
  for (const b of blocks) primitives.push({ kind: 'poly', verts: b.verts, name: b.name, category: 'block' });
  const gcond = w.gcond ? Object.assign({}, w.gcond) : null;
  if (gcond && gcond.duration !== undefined) gcond.duration = num(gcond.duration);
  return {
    dims: (w.dims || [600, 600]).map(num),
    bts: num(w.bts === undefined ? 0.01 : w.bts),
    gravity: num(w.gravity === undefined ? 200 : w.gravity),
    defaults: { density: num(defaults.density), friction: num(defaults.friction), elasticity: num(defaults.elasticity) },
    objects,
    blocks,
    tools,
    primitives,
    gcond,
  };
}

module.exports = { prepareLevel, containerWalls, containerSensor };
