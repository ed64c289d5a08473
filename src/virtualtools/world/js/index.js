// The Virtual Tools game core: the original game's rules on chipmunk-js 6.1.1. This one file
// (bundled) runs the browser game and every Python simulation, so people and models see the
// same physics by construction.
'use strict';

const { prepareLevel } = require('./level');
const { checkPlacement } = require('./legality');
const { simulate, bareLoop } = require('./simulate');

const ENGINE = 'chipmunk-js 6.1.1';

// Many placements on one prepared level; jobs are {tool, pos, noise?, seed?}.
function simulateMany(level, jobs, options) {
  return jobs.map((job) =>
    simulate(level, job.tool, job.pos, Object.assign({}, options, job.noise ? { noise: job.noise, seed: job.seed } : {})),
  );
}

module.exports = { ENGINE, prepareLevel, checkPlacement, simulate, simulateMany, bareLoop };
