// Goal conditions (ORIGINAL-SEMANTICS §6), with the intended (JS) exit rule. Each condition
// keeps an entry time on the world clock; it is won once an entry is registered and
// world.time - entry >= duration, checked by the runner after every 0.1 s world step.
'use strict';

const sq = (v) => v * v;

const { SOLID, SENSOR, ownerOf } = require('./space');

function insideSensor(goalRec, body) {
  // chipmunk-js pointQuery returns info only when the point is strictly inside.
  return !!goalRec.sensor.pointQuery(body.p);
}

const NEVER = { won: () => false, running: () => false, targets: [], goal: null, type: null };

function makeGoal(world, gcond, clock) {
  if (!gcond) return NEVER;
  // The object a goal names. PLACED with nothing placed (the no-action run of a level whose
  // target is the tool) is null: a goal about it cannot be met and has no target to measure.
  const lookup = (name, field) => {
    const rec = world.byName[name];
    if (rec || name === 'PLACED') return rec || null;
    throw new Error(`gcond.${field}: no object named ${name}`);
  };
  const type = gcond.type;
  const duration = Number(gcond.duration || 0);
  const goalRec = lookup(gcond.goal, 'goal');
  if (!goalRec) return NEVER;
  let entry = null;
  const state = {
    type,
    duration,
    goal: goalRec,
    targets: [],
    won: () => entry !== null && clock.time - entry >= duration,
    running: () => entry !== null,
  };
  const objOf = ownerOf;
  const space = world.space;

  if (type === 'SpecificInGoal') {
    const target = lookup(gcond.obj, 'obj');
    if (!target) return NEVER;
    state.targets = [target];
    space.addCollisionHandler(
      SOLID,
      SENSOR,
      (arb) => {
        const [a, b] = arb.getShapes();
        if (objOf(a) === target && objOf(b) === goalRec) entry = clock.time;
        return false;
      },
      null,
      null,
      (arb) => {
        const [a, b] = arb.getShapes();
        if (objOf(a) === target && objOf(b) === goalRec && !insideSensor(goalRec, target.body)) entry = null;
      },
    );
  } else if (type === 'ManyInGoal') {
    const members = new Set();
    const listed = new Set();
    for (const n of gcond.objlist || []) {
      const rec = lookup(n, 'objlist');
      if (!rec) continue;
      listed.add(rec);
      state.targets.push(rec);
    }
    space.addCollisionHandler(
      SOLID,
      SENSOR,
      (arb) => {
        const [a, b] = arb.getShapes();
        const o = objOf(a);
        if (objOf(b) === goalRec && listed.has(o)) {
          if (members.size === 0) entry = clock.time;
          members.add(o);
        }
        return false;
      },
      null,
      null,
      (arb) => {
        const [a, b] = arb.getShapes();
        const o = objOf(a);
        // No centre test on exit, as in the original (§6).
        if (objOf(b) === goalRec && members.has(o)) {
          members.delete(o);
          if (members.size === 0) entry = null;
        }
      },
    );
  } else if (type === 'AnyInGoal') {
    const excluded = new Set(gcond.exclusions || []);
    const entries = new Map();
    state.targets = world.dynamic.filter((r) => !excluded.has(r.name) && r !== goalRec);
    const earliest = () => {
      let e = null;
      for (const t of entries.values()) if (e === null || t < e) e = t;
      return e;
    };
    space.addCollisionHandler(
      SOLID,
      SENSOR,
      (arb) => {
        const [a, b] = arb.getShapes();
        const o = objOf(a);
        if (objOf(b) === goalRec && o.dynamic && !excluded.has(o.name) && !entries.has(o)) {
          entries.set(o, clock.time);
          entry = earliest();
        }
        return false;
      },
      null,
      null,
      (arb) => {
        const [a, b] = arb.getShapes();
        const o = objOf(a);
        if (objOf(b) === goalRec && entries.has(o) && !insideSensor(goalRec, o.body)) {
          entries.delete(o);
          entry = earliest();
        }
      },
    );
  } else if (type === 'SpecificTouch' || type === 'AnyTouch') {
    const other = type === 'SpecificTouch' ? lookup(gcond.obj, 'obj') : null;
    if (type === 'SpecificTouch' && !other) return NEVER;
    const pair = (arb) => {
      const [a, b] = arb.getShapes();
      const oa = objOf(a);
      const ob = objOf(b);
      if (other) return (oa === goalRec && ob === other) || (oa === other && ob === goalRec);
      return oa === goalRec || ob === goalRec;
    };
    state.targets = other ? [other] : [goalRec];
    state.touch = true;
    state.beginHandler = (arb) => {
      if (pair(arb)) entry = clock.time;
      return true;
    };
    space.addCollisionHandler(SOLID, SOLID, state.beginHandler, null, null, (arb) => {
      if (pair(arb)) entry = null;
    });
  } else {
    throw new Error(`gcond.type: unknown goal condition ${type}`);
  }
  return state;
}

// Distance of a point to the goal (§10): for a container, 0 inside its sensor, else the distance
// to its opening (in world space, also for a moving container); for a goal region, the
// clamped distance to its polygon. For touch goals the original's helper is meaningless, so we
// use the distance from the target's centre to the nearest surface of the other object.
function distanceToGoal(goalState, px, py) {
  const g = goalState.goal;
  const p = { x: px, y: py };
  if (goalState.touch) {
    const ref = goalState.targets[0] === g ? null : g;
    if (!ref) return 0;
    let d = Infinity;
    for (const s of ref.shapes) d = Math.min(d, s.nearestPointQuery(p).d);
    return Math.max(0, d);
  }
  if (g.type === 'Container') {
    if (g.sensor.pointQuery(p)) return 0;
    let [a, b] = g.opening;
    if (g.openingLocal) {
      a = g.body.local2World(a);
      b = g.body.local2World(b);
    }
    const dx = b.x - a.x;
    const dy = b.y - a.y;
    const len2 = dx * dx + dy * dy;
    let t = len2 > 0 ? ((px - a.x) * dx + (py - a.y) * dy) / len2 : 0;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return Math.sqrt(sq(a.x + t * dx - px) + sq(a.y + t * dy - py));
  }
  return Math.max(0, g.sensor ? g.sensor.nearestPointQuery(p).d : Infinity);
}

function targetDistance(goalState) {
  let d = Infinity;
  for (const t of goalState.targets) {
    if (!t.body) continue;
    const e = distanceToGoal(goalState, t.body.p.x, t.body.p.y);
    if (e < d) d = e;
  }
  return d;
}

module.exports = { makeGoal, targetDistance };
