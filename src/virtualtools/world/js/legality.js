// Placement legality (ORIGINAL-SEMANTICS §4.3): the position must lie strictly inside
// (0, 600) on both axes (hard-coded 600, as in the original), and no tool polygon may come
// within EPS of any shape: solids, goal areas and container interiors, and blocks. Touching
// counts as overlap; this tolerance rule is what explains every recorded illegal click
// (ENGINE-FIDELITY §3.5).
'use strict';

const G = require('./geometry');

const EPS = 1e-6;

function toolPolys(level, toolName, x, y) {
  const tool = level.tools[toolName];
  if (!tool) throw new Error(`unknown tool ${toolName}; the level has ${Object.keys(level.tools).join(', ')}`);
  return tool.map((piece) => G.translate(piece, x, y));
}

function checkPlacement(level, toolName, x, y) {
  if (!(x > 0 && x < 600 && y > 0 && y < 600)) {
    return { legal: false, reason: 'outside', object: null };
  }
  const polys = toolPolys(level, toolName, x, y);
  for (const prim of level.primitives) {
    for (const poly of polys) {
      if (G.distanceToPrimitive(poly, prim) <= EPS) {
        const reason = prim.category === 'solid' ? 'overlap' : prim.category;
        return { legal: false, reason, object: prim.name };
      }
    }
  }
  return { legal: true, reason: null, object: null };
}

module.exports = { checkPlacement, toolPolys, EPS };
