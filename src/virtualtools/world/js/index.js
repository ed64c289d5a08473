// The Virtual Tools game core: the original game's rules on chipmunk-js 6.1.1. This one file
// (bundled) runs the browser game and every Python simulation, so people and models see the
// same physics by construction.
'use strict';

const { prepareLevel } = require('./level');
const { checkPlacement } = require('./legality');
const { simulate, bareLoop } = require('./simulate');
const { buildSpace } = require('./space');
const { toolPolys } = require('./legality');
const { startRun, sceneShapes } = require('./stepper');

/* global VT_ENGINE_PATCHES */
// The build defines VT_ENGINE_PATCHES: how many patches (enginepatch.mjs) this bundle's
// chipmunk-js carries; in node they change no result.
const PATCHES = typeof VT_ENGINE_PATCHES === 'number' ? VT_ENGINE_PATCHES : 0;
const ENGINE = PATCHES ? `chipmunk-js 6.1.1 with ${PATCHES} patches (enginepatch.mjs)` : 'chipmunk-js 6.1.1';

// Many placements on one prepared level; jobs are {tool, pos, noise?, seed?}.
function simulateMany(level, jobs, options) {
  return jobs.map((job) =>
    simulate(level, job.tool, job.pos, Object.assign({}, options, job.noise ? { noise: job.noise, seed: job.seed } : {})),
  );
}

// The built bodies and shapes (world coordinates) for inspection and tests.
function describe(level, toolName, pos) {
  const polys = toolName ? toolPolys(level, toolName, Number(pos[0]), Number(pos[1])) : null;
  const world = buildSpace(level, polys);
  const shape = (s) => {
    const out = { sensor: !!s.sensor, type: s.type, collision_type: s.collision_type, friction: s.u, elasticity: s.e };
    if (s.type === 'poly') out.verts = s.verts.slice();
    if (s.type === 'circle') out.center = [s.c.x, s.c.y], out.radius = s.r;
    if (s.type === 'segment') out.ends = [[s.a.x, s.a.y], [s.b.x, s.b.y]], out.radius = s.r;
    return out;
  };
  return world.records.map((r) => ({
    name: r.name,
    dynamic: r.dynamic,
    mass: r.body ? r.body.m : null,
    moment: r.body ? r.body.i : null,
    position: r.body ? [r.body.p.x, r.body.p.y] : null,
    shapes: r.shapes.concat(r.sensorShapes).map(shape),
  }));
}

module.exports = { ENGINE, prepareLevel, checkPlacement, simulate, simulateMany, bareLoop, describe, startRun, sceneShapes };
