// Running one placement: build, (optionally) noisify, then the original runner loop
// (ORIGINAL-SEMANTICS §5.2, §6): the world clock advances by 0.1 *before* each world step,
// a world step is floor(t / bts) sub-steps of bts plus one of (bts % t) -- the original's
// reversed remainder, which gives 11 x 0.01 s per 0.1 s -- and the goal is checked after each
// world step until it is won or the loop time reaches maxTime.
'use strict';

const sq = (v) => v * v;

const { buildSpace } = require('./space');
const { makeGoal, targetDistance } = require('./goals');
const { checkPlacement, toolPolys } = require('./legality');
const { applyNoise, perturbPositions, gravityFactor } = require('./noise');
const { makeRng } = require('./rng');

const DEFAULTS = {
  maxTime: 20,
  stepTime: 0.1,
  bts: 0.01,
  // Fast path: stop a run whose result is decided. Success stops every run; a run also stops
  // (as a failure) when, for restHold world-seconds, no point of any dynamic body has moved
  // faster than restSpeed px/s between samples (translation plus rotation at the body's rim)
  // and no goal timer runs. Proven on the whole human replay, deterministic and noisy
  // (benchmarks/stop_rule.py, docs/engine.md).
  stopEarly: true,
  restSpeed: 1,
  restHold: 0.6,
  recordPath: false,
  skipLegality: false,
  legality: 'chipmunk7', // the placement rule (legality.js): 'chipmunk7' or 'exact'
};

function worldStep(space, clock, t, bts) {
  clock.time += t;
  const n = Math.floor(t / bts);
  for (let i = 0; i < n; i++) space.step(bts);
  space.step(bts % t);
}

// The largest displacement (px) and rotation (rad) of any dynamic body since the last sample;
// `prev` holds the previous sample's poses and is updated in place.
function motion(dynamic, prev, reach) {
  let move = 0;
  let turn = 0;
  let point = 0;
  for (let i = 0; i < dynamic.length; i++) {
    const b = dynamic[i].body;
    const q = prev[i];
    const d = Math.sqrt(sq(b.p.x - q[0]) + sq(b.p.y - q[1]));
    const a = Math.abs(b.a - q[2]);
    if (d > move) move = d;
    if (a > turn) turn = a;
    // No point of the body moved further than this (translation plus rotation at its rim).
    if (d + a * reach[i] > point) point = d + a * reach[i];
    q[0] = b.p.x;
    q[1] = b.p.y;
    q[2] = b.a;
  }
  return [move, turn, point];
}

// The farthest any point of each body's shapes lies from its centre of mass.
function reaches(dynamic) {
  return dynamic.map((rec) => {
    let r = 0;
    for (const s of rec.shapes) {
      if (s.type === 'circle') r = Math.max(r, Math.sqrt(sq(s.c.x) + sq(s.c.y)) + s.r);
      else if (s.type === 'poly') for (let k = 0; k < s.verts.length; k += 2) r = Math.max(r, Math.sqrt(sq(s.verts[k]) + sq(s.verts[k + 1])));
      else r = Math.max(r, Math.sqrt(sq(s.a.x) + sq(s.a.y)) + s.r, Math.sqrt(sq(s.b.x) + sq(s.b.y)) + s.r);
    }
    return r;
  });
}

function sample(dynamic, frames) {
  for (let i = 0; i < dynamic.length; i++) {
    const b = dynamic[i].body;
    frames[i].push([b.p.x, b.p.y, b.a]);
  }
}

function finalState(dynamic) {
  return dynamic.map((r) => [r.name, r.body.p.x, r.body.p.y, r.body.a]);
}

// The longest run a request may ask for, in world seconds (30 times the game's 20 s): a run
// costs about a millisecond per world second, so this bounds any request's time.
const MAX_TIME = 600;

function simulate(level, toolName, pos, options) {
  const opts = Object.assign({}, DEFAULTS, options || {});
  if (!(opts.maxTime > 0 && opts.maxTime <= MAX_TIME)) {
    throw new Error(`maxTime must be in (0, ${MAX_TIME}] world seconds, got ${opts.maxTime}`);
  }
  let polys = null;
  if (toolName !== null && toolName !== undefined) {
    const x = Number(pos[0]);
    const y = Number(pos[1]);
    if (!opts.skipLegality) {
      const legality = checkPlacement(level, toolName, x, y, opts.legality);
      if (!legality.legal) return { legal: false, reason: legality.reason, blocker: legality.object, success: false };
    }
    polys = toolPolys(level, toolName, x, y);
  }
  let built = { level, toolPolys: polys };
  let rng = null;
  let gFactor = 1;
  if (opts.noise) {
    rng = makeRng(opts.seed || 0);
    gFactor = gravityFactor(opts.noise, rng);
    if (Number(opts.noise.position_static || 0) > 0 || Number(opts.noise.position_moving || 0) > 0) {
      built = perturbPositions(level, polys, opts.noise, rng);
    }
  }
  const world = buildSpace(built.level, built.toolPolys);
  const clock = { time: 0 };
  const goal = makeGoal(world, level.gcond, clock);
  if (opts.noise) applyNoise(world, goal, opts.noise, rng, gFactor);

  const dynamic = world.dynamic;
  const frames = opts.recordPath ? dynamic.map(() => []) : null;
  if (frames) sample(dynamic, frames);
  let minDistance = targetDistance(goal);
  const prev = dynamic.map((r) => [r.body.p.x, r.body.p.y, r.body.a]);
  const reach = reaches(dynamic);
  const trace = opts.trace ? [] : null;
  const restSteps = Math.round(opts.restHold / opts.stepTime);
  let rest = 0;
  let loop = 0;
  let steps = 0;
  let success = false;
  let stoppedEarly = false;
  while (loop < opts.maxTime) {
    worldStep(world.space, clock, opts.stepTime, opts.bts);
    steps++;
    // The host's hook (the node worker checks that its parent is still alive).
    if (opts.poll && (steps & 15) === 0) opts.poll();
    loop += opts.stepTime;
    if (frames) sample(dynamic, frames);
    const d = targetDistance(goal);
    if (d < minDistance) minDistance = d;
    if (goal.won()) {
      success = true;
      break;
    }
    if (opts.stopEarly || trace) {
      const [move, turn, point] = motion(dynamic, prev, reach);
      const still = point < opts.restSpeed * opts.stepTime;
      if (trace) trace.push([move / opts.stepTime, turn / opts.stepTime, goal.running() ? 1 : 0, point / opts.stepTime]);
      rest = still && !goal.running() ? rest + 1 : 0;
    }
    if (opts.stopEarly) {
      if (rest >= restSteps && loop < opts.maxTime) {
        stoppedEarly = true;
        break;
      }
    }
  }
  const result = {
    legal: true,
    reason: null,
    success,
    // A run stopped early is reported at the time-out, as the full run would be.
    time: stoppedEarly ? timeoutTime(opts) : loop,
    min_distance: minDistance,
    steps,
    stopped_early: stoppedEarly,
  };
  if (opts.finalState !== false) result.final = finalState(dynamic);
  if (frames) result.path = { names: dynamic.map((r) => r.name), frames };
  if (trace) result.trace = trace;
  return result;
}

// The loop time the original reports for a run that times out (e.g. 20.000000000000014):
// the loop's own sum, computed once per horizon (maxTime is bounded by the callers).
const timeouts = new Map();
function timeoutTime(opts) {
  const key = `${opts.maxTime} ${opts.stepTime}`;
  let t = timeouts.get(key);
  if (t === undefined) {
    t = 0;
    while (t < opts.maxTime) t += opts.stepTime;
    timeouts.set(key, t);
  }
  return t;
}

// A reference loop for benchmarks: the same scene stepped for the full horizon, no rules.
function bareLoop(level, toolName, pos, options) {
  const opts = Object.assign({}, DEFAULTS, options || {});
  const polys = toolName ? toolPolys(level, toolName, Number(pos[0]), Number(pos[1])) : null;
  const world = buildSpace(level, polys);
  const n = Math.round(opts.maxTime / opts.stepTime) * (Math.floor(opts.stepTime / opts.bts) + 1);
  for (let i = 0; i < n; i++) world.space.step(opts.bts);
  return { steps: n };
}

module.exports = { simulate, bareLoop, DEFAULTS, MAX_TIME };
