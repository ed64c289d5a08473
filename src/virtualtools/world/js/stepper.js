// A placement run advanced one world step at a time, for the game page's animation. It is
// simulate.js's loop, unrolled: the same build, the same world step (the clock advances by
// stepTime before floor(t / bts) sub-steps of bts plus one of bts % t) and the goal checked
// after each world step, so the page announces success at exactly the step simulate() does.
// No noise, no early stop: a person watches the whole run.
'use strict';

const { buildSpace } = require('./space');
const { makeGoal } = require('./goals');
const { checkPlacement, toolPolys } = require('./legality');

// simulate()'s defaults (simulate.js DEFAULTS): every run uses them, whatever the level's bts.
const STEP = 0.1;
const BTS = 0.01;

function worldStep(space, clock, t, bts) {
  clock.time += t;
  const n = Math.floor(t / bts);
  for (let i = 0; i < n; i++) space.step(bts);
  space.step(bts % t);
}

// Every solid and sensor shape in world coordinates, for drawing: {name, kind, sensor, verts
// (flat [x0, y0, ...]) | c + r | a + b + r}.
function shapesOf(world) {
  const out = [];
  for (const rec of world.records) {
    for (const s of rec.shapes.concat(rec.sensorShapes)) {
      const d = { name: rec.name, type: rec.type, dynamic: rec.dynamic, sensor: !!s.sensor, kind: s.type };
      if (s.type === 'poly') d.verts = Array.from(s.tVerts || s.verts);
      else if (s.type === 'circle') (d.c = [s.tc.x, s.tc.y]), (d.r = s.r);
      else (d.a = [s.ta.x, s.ta.y]), (d.b = [s.tb.x, s.tb.y]), (d.r = s.r);
      out.push(d);
    }
  }
  return out;
}

// Start a run: toolName null for the scene as it is (the playground's and the first frame's).
// Returns {legal, reason, step(), shapes(), time, won}; step() advances one world step and
// returns {time, won}; after a win or maxTime it does nothing.
function startRun(level, toolName, pos, options) {
  const maxTime = (options && options.maxTime) || 20;
  let polys = null;
  if (toolName !== null && toolName !== undefined) {
    const x = Number(pos[0]);
    const y = Number(pos[1]);
    const legality = checkPlacement(level, toolName, x, y);
    if (!legality.legal) return { legal: false, reason: legality.reason, blocker: legality.object };
    polys = toolPolys(level, toolName, x, y);
  }
  const world = buildSpace(level, polys);
  const clock = { time: 0 };
  const goal = makeGoal(world, level.gcond, clock);
  const run = {
    legal: true,
    reason: null,
    time: 0,
    won: false,
    done: false,
    steps: 0,
    step() {
      if (run.done) return { time: run.time, won: run.won };
      worldStep(world.space, clock, STEP, BTS);
      run.steps++;
      run.time += STEP;
      if (goal.won()) run.won = true;
      if (run.won || run.time >= maxTime) run.done = true;
      return { time: run.time, won: run.won };
    },
    shapes: () => shapesOf(world),
  };
  return run;
}

// The level's shapes before anything moves (the freeze-frame).
function sceneShapes(level) {
  return shapesOf(buildSpace(level, null));
}

module.exports = { startRun, sceneShapes, STEP };
