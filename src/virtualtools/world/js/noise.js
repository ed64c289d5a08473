// The noise model (ORIGINAL-SEMANTICS §9) with the intended semantics, every draw from one
// seeded PRNG, in the original's order: gravity, static position, moving position, object
// properties, then collision noise during the run.
//
// Collision noise (the part SSUP uses) is exact JS semantics: once per contact episode, at
// *begin*, every contact normal is rotated by its own N(0, sigma_dir) angle (a wrapped normal:
// rotation is periodic) and the pair's restitution becomes e' ~ N(e, sigma_el) truncated at 0.
// Chipmunk recomputes contacts and e each step, so the impact step is perturbed and later
// resting steps are not. Unlike the original, touch goals keep working under noise (the
// original replaced their begin hook, a bug).
//
// Position noise is done on the level's geometry before the space is built, contact-preserving
// with bounded retries: static objects move with the objects touching them as one group (the
// border walls never move); each dynamic object (the placed tool included) then gets its own
// offset, kept only if it touches exactly the objects it touched before (within TOUCH px).
'use strict';

const sq = (v) => v * v;

const G = require('./geometry');
const { containerWalls, containerSensor } = require('./level');
const { SOLID } = require('./space');

const TOUCH = 0.5;
const RETRIES = 50;

function active(noise, key) {
  return Number(noise[key] || 0) > 0;
}

function shiftObject(p, dx, dy) {
  const q = Object.assign({}, p);
  const sh = (flat) => G.translate(flat, dx, dy);
  if (p.verts) q.verts = sh(p.verts);
  if (p.position) q.position = [p.position[0] + dx, p.position[1] + dy];
  if (p.p1) q.p1 = [p.p1[0] + dx, p.p1[1] + dy];
  if (p.p2) q.p2 = [p.p2[0] + dx, p.p2[1] + dy];
  if (p.polys) q.polys = p.polys.map(sh);
  if (p.points) {
    q.points = p.points.map((pt) => [pt[0] + dx, pt[1] + dy]);
    q.walls = containerWalls(q.points, p.radius);
    q.sensor = containerSensor(q.points);
  }
  return q;
}

// Solid primitives of an object (goal areas and blocks do not count as contacts).
function solids(p) {
  switch (p.type) {
    case 'Poly':
      return [{ kind: 'poly', verts: p.verts }];
    case 'Ball':
      return [{ kind: 'circle', c: p.position, r: p.radius }];
    case 'Segment':
      return [{ kind: 'segment', ends: [p.p1, p.p2], r: p.radius }];
    case 'Compound':
      return p.polys.map((v) => ({ kind: 'poly', verts: v }));
    case 'Container':
      return p.walls.map((v) => ({ kind: 'poly', verts: v }));
    default:
      return [];
  }
}

function primDistance(a, b) {
  if (a.kind === 'poly') return G.distanceToPrimitive(a.verts, b);
  if (b.kind === 'poly') return G.distanceToPrimitive(b.verts, a);
  if (a.kind === 'circle' && b.kind === 'circle') {
    return Math.max(0, Math.sqrt(sq(a.c[0] - b.c[0]) + sq(a.c[1] - b.c[1])) - a.r - b.r);
  }
  // Circle or capsule against a capsule: distance between their core segments or points.
  const seg = (s) => (s.kind === 'segment' ? s.ends : [s.c, s.c]);
  const [p, q] = seg(a);
  const [r, s] = seg(b);
  const d = Math.min(
    G.pointSegmentDistance(p[0], p[1], r[0], r[1], s[0], s[1]),
    G.pointSegmentDistance(q[0], q[1], r[0], r[1], s[0], s[1]),
    G.pointSegmentDistance(r[0], r[1], p[0], p[1], q[0], q[1]),
    G.pointSegmentDistance(s[0], s[1], p[0], p[1], q[0], q[1]),
  );
  return Math.max(0, d - a.r - b.r);
}

// How deep two convex polygons overlap (0 when apart): the smallest separating push.
function polyDepth(a, b) {
  return Math.max(0, G.minOverlap(a, b, true));
}

function penetration(a, b) {
  if (a.kind === 'poly' && b.kind === 'poly') return polyDepth(a.verts, b.verts);
  if (a.kind !== 'poly' && b.kind === 'poly') return penetration(b, a);
  if (a.kind === 'poly' && b.kind === 'circle') return Math.max(0, b.r - G.signedDistanceToPoly(a.verts, b.c[0], b.c[1]));
  if (a.kind === 'poly') return primDistance(a, b) > 0 ? 0 : b.r; // a capsule: a conservative bound
  // Circles and capsules: their radii minus the distance between their cores.
  return Math.max(0, a.r + b.r - primDistance({ ...a, r: 0 }, { ...b, r: 0 }));
}

// The objects an object touches (within TOUCH px), or null when it sinks into one of them
// deeper than TOUCH: a jitter that would make the engine pop objects apart is rejected.
function touchSet(objs, i) {
  const out = [];
  for (let j = 0; j < objs.length; j++) {
    if (j === i) continue;
    let touches = false;
    for (const x of solids(objs[i])) {
      for (const y of solids(objs[j])) {
        if (primDistance(x, y) > TOUCH) continue;
        touches = true;
        if (penetration(x, y) > TOUCH) return null;
      }
    }
    if (touches) out.push(j);
  }
  return out.join(',');
}

function touching(a, b) {
  for (const x of solids(a)) for (const y of solids(b)) if (primDistance(x, y) <= TOUCH) return true;
  return false;
}

const isWall = (p) => p.name.charAt(0) === '_';

// Returns a perturbed copy of the level's objects and of the tool's polygons.
function perturbPositions(level, toolPolys, noise, rng) {
  const objs = level.objects.slice();
  if (toolPolys) objs.push({ name: 'PLACED', type: 'Compound', dynamic: true, polys: toolPolys });
  if (active(noise, 'position_static')) {
    const sd = Number(noise.position_static);
    const group = objs.map((_, i) => i);
    const find = (i) => (group[i] === i ? i : (group[i] = find(group[i])));
    for (let i = 0; i < objs.length; i++) {
      for (let j = i + 1; j < objs.length; j++) {
        if (!isWall(objs[i]) && !isWall(objs[j]) && touching(objs[i], objs[j])) group[find(i)] = find(j);
      }
    }
    const offsets = new Map();
    for (let i = 0; i < objs.length; i++) {
      const root = find(i);
      const hasStatic = objs.some((o, k) => find(k) === root && !o.dynamic);
      if (isWall(objs[i]) || !hasStatic) continue;
      if (!offsets.has(root)) offsets.set(root, [rng.normal(0, sd), rng.normal(0, sd)]);
      const [dx, dy] = offsets.get(root);
      objs[i] = shiftObject(objs[i], dx, dy);
    }
  }
  if (active(noise, 'position_moving')) {
    const sd = Number(noise.position_moving);
    for (let i = 0; i < objs.length; i++) {
      if (!objs[i].dynamic) continue;
      const before = touchSet(objs, i);
      const original = objs[i];
      for (let k = 0; k < RETRIES; k++) {
        objs[i] = shiftObject(original, rng.normal(0, sd), rng.normal(0, sd));
        const after = touchSet(objs, i);
        if (after !== null && after === before) break;
        objs[i] = original;
      }
    }
  }
  const out = Object.assign({}, level, { objects: toolPolys ? objs.slice(0, -1) : objs });
  return { level: out, toolPolys: toolPolys ? objs[objs.length - 1].polys : null };
}

function rotate(n, angle) {
  const c = Math.cos(angle);
  const s = Math.sin(angle);
  return { x: n.x * c - n.y * s, y: n.x * s + n.y * c };
}

// Gravity, object properties and collision noise on a built world.
function applyNoise(world, goal, noise, rng, gravityFactor) {
  const space = world.space;
  if (gravityFactor !== 1) space.gravity = { x: space.gravity.x * gravityFactor, y: space.gravity.y * gravityFactor };
  const props = ['object_density', 'object_friction', 'object_elasticity'];
  if (props.some((k) => active(noise, k))) {
    for (const rec of world.dynamic) {
      const k = (key) => (active(noise, key) ? rng.truncNormalAbove(1, Number(noise[key]), 1e-4) : 1);
      const kd = k('object_density');
      const kf = k('object_friction');
      const ke = k('object_elasticity');
      // Mass changes, the moment does not (as in the original).
      rec.body.setMass(rec.body.m * kd);
      for (const s of rec.shapes) {
        s.setFriction(s.u * kf);
        s.setElasticity(s.e * ke);
      }
    }
  }
  const sdDir = Number(noise.collision_direction || 0);
  const sdEl = Number(noise.collision_elasticity || 0);
  if (sdDir > 0 || sdEl > 0) {
    const touchBegin = goal.beginHandler || null;
    const handler = space.lookupHandler(SOLID, SOLID);
    const separate = handler && handler.a === SOLID ? handler.separate : null;
    const begin = (arb, sp) => {
      if (sdDir > 0) {
        for (const c of arb.contacts) {
          const n = rotate(c.n, rng.normal(0, sdDir));
          c.n = new c.n.constructor(n.x, n.y);
        }
      }
      if (sdEl > 0) arb.e = rng.truncNormalAbove(arb.e, sdEl, 0);
      return touchBegin ? touchBegin(arb, sp) : true;
    };
    space.addCollisionHandler(SOLID, SOLID, begin, null, null, separate);
  }
}

// The gravity factor is the first draw, as in the original.
function gravityFactor(noise, rng) {
  return active(noise, 'gravity') ? rng.truncNormalAbove(1, Number(noise.gravity), 0) : 1;
}

module.exports = { perturbPositions, applyNoise, gravityFactor, TOUCH };
