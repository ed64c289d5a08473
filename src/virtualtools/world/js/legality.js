// Placement legality (ORIGINAL-SEMANTICS §4.3): the position must lie strictly inside
// (0, 600) on both axes (hard-coded 600, as in the original), and no tool polygon may touch
// any shape: solids, goal areas and container interiors, and blocks.
//
// Two rules decide "touch":
// * 'chipmunk7' (the default): Chipmunk 7's shape query with each tool piece as a polygon of
//   radius 1e-6 px (cp7collide.js), the rule of the authors' pipeline. It reproduces every
//   recorded human outcome, including the collinear-edge contacts that Chipmunk 7 reports
//   across a gap of a few pixels (ENGINE-FIDELITY §3.5).
// * 'exact': exact geometry, no tool polygon within EPS of any primitive. It differs from the
//   recorded data on one human placement (Prevention_B obj1 at (455, 358)).
'use strict';

const G = require('./geometry');
const CP7 = require('./cp7collide');
const { buildSpace } = require('./space');

const EPS = 1e-6;
const RULES = ['chipmunk7', 'exact'];

function toolPolys(level, toolName, x, y) {
  const tool = level.tools[toolName];
  if (!tool) throw new Error(`unknown tool ${toolName}; the level has ${Object.keys(level.tools).join(', ')}`);
  return tool.map((piece) => G.translate(piece, x, y));
}

// The level's shapes in Chipmunk 7's form, built once per prepared level.
const cp7Shapes = new WeakMap();
function shapesOf(level) {
  let shapes = cp7Shapes.get(level);
  if (!shapes) {
    shapes = CP7.spaceShapes(level, buildSpace(level, null));
    cp7Shapes.set(level, shapes);
  }
  return shapes;
}

const reasonOf = (category) => (category === 'solid' ? 'overlap' : category);

function checkExact(level, polys) {
  for (const prim of level.primitives) {
    for (const poly of polys) {
      if (G.distanceToPrimitive(poly, prim) <= EPS) return { legal: false, reason: reasonOf(prim.category), object: prim.name };
    }
  }
  return null;
}

// The first shape in build order that any piece touches names the reason, as in the exact rule.
function checkChipmunk7(level, polys) {
  const shapes = shapesOf(level);
  let first = -1;
  for (const poly of polys) {
    const hit = CP7.firstHit(shapes, CP7.queryPoly(poly));
    if (hit) {
      const i = shapes.indexOf(hit);
      if (first < 0 || i < first) first = i;
    }
  }
  if (first < 0) return null;
  const s = shapes[first];
  return { legal: false, reason: reasonOf(s.category), object: s.name };
}

function checkPlacement(level, toolName, x, y, rule) {
  const r = rule === undefined || rule === null ? 'chipmunk7' : rule;
  if (!RULES.includes(r)) throw new Error(`unknown legality rule ${JSON.stringify(rule)}; the rules are ${RULES.join(', ')}`);
  if (!(x > 0 && x < 600 && y > 0 && y < 600)) {
    return { legal: false, reason: 'outside', object: null };
  }
  const polys = toolPolys(level, toolName, x, y);
  const illegal = r === 'exact' ? checkExact(level, polys) : checkChipmunk7(level, polys);
  return illegal || { legal: true, reason: null, object: null };
}

module.exports = { checkPlacement, toolPolys, EPS, RULES };
