'use strict';
function applyNoise() {
  throw new Error('noise: not built yet');
}
module.exports = { applyNoise };
