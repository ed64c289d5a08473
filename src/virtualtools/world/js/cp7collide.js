// Chipmunk 7's verdict for the placement query of ENGINE-FIDELITY §3.5: the tool piece as a
// polygon of radius 1e-6 px, shape-queried against the level's space at its initial pose.
// The authors' pipeline decided legality this way, and on collinear edges Chipmunk 7's
// GJK/EPA reports contact where exact geometry finds a gap, so the rule is reproduced
// routine by routine, with the same floating point operations in the same order: the convex
// hull and plane set-up of a poly shape, body transforms at angle 0, bounding boxes and the
// collision tree's leaf boxes (the prefilter), GJK, EPA, closest points and contact clipping.
// Our own JavaScript; it follows Chipmunk 7.0.3's cpCollision.c, cpPolyShape.c, cpShape.c,
// chipmunk.c (QuickHull) and cpBBTree.c as bundled by pymunk 7 (Munk2D), MIT, by Scott
// Lembcke (and Victor Blomqvist for Munk2D). Only what the placement query needs is here.
'use strict';

const DBL_MIN = 2.2250738585072014e-308; // CPFLOAT_MIN: added to divisors against 0
const LEAF_COEF = Math.fround(0.1); // cpBBTree pads dynamic leaves by 0.1f of their size
const MAX_GJK_ITERATIONS = 30;
const MAX_EPA_ITERATIONS = 30;
const QUERY_RADIUS = 1e-6;

const CIRCLE = 0;
const SEGMENT = 1;
const POLY = 2;

const v = (x, y) => ({ x, y });
const dot = (a, b) => a.x * b.x + a.y * b.y;
const cross = (a, b) => a.x * b.y - a.y * b.x;
const sub = (a, b) => v(a.x - b.x, a.y - b.y);
const add = (a, b) => v(a.x + b.x, a.y + b.y);
const mult = (a, s) => v(a.x * s, a.y * s);
const neg = (a) => v(-a.x, -a.y);
const perp = (a) => v(-a.y, a.x);
const rperp = (a) => v(a.y, -a.x);
const length = (a) => Math.sqrt(dot(a, a));
const normalize = (a) => mult(a, 1 / (length(a) + DBL_MIN));
const lerp = (a, b, t) => add(mult(a, 1 - t), mult(b, t));
const fmin = (a, b) => (a < b ? a : b);
const fmax = (a, b) => (a > b ? a : b);
const clamp = (f, lo, hi) => fmin(fmax(f, lo), hi);
const clamp01 = (f) => fmax(0, fmin(f, 1));

// --- Shapes as Chipmunk 7 holds them -------------------------------------------------------

// QuickHull, in place in one array as cpConvexHull does it (tolerance 0): Chipmunk 7 rebuilds
// every polygon this way, which fixes the vertex order and so the support-point ties.
function loopIndexes(p) {
  let start = 0;
  let end = 0;
  let min = p[0];
  let max = min;
  for (let i = 1; i < p.length; i++) {
    const q = p[i];
    if (q.x < min.x || (q.x === min.x && q.y < min.y)) {
      min = q;
      start = i;
    } else if (q.x > max.x || (q.x === max.x && q.y > max.y)) {
      max = q;
      end = i;
    }
  }
  return [start, end];
}

function swap(arr, i, j) {
  const t = arr[i];
  arr[i] = arr[j];
  arr[j] = t;
}

function hullPartition(arr, off, count, a, b) {
  if (count === 0) return 0;
  let max = 0;
  let pivot = 0;
  const delta = sub(b, a);
  let head = 0;
  for (let tail = count - 1; head <= tail; ) {
    const value = cross(sub(arr[off + head], a), delta);
    if (value > 0) {
      if (value > max) {
        max = value;
        pivot = head;
      }
      head++;
    } else {
      swap(arr, off + head, off + tail);
      tail--;
    }
  }
  if (pivot !== 0) swap(arr, off, off + pivot);
  return head;
}

function hullReduce(arr, off, count, a, pivot, b, res) {
  if (count < 0) return 0;
  if (count === 0) {
    arr[res] = pivot;
    return 1;
  }
  const left = hullPartition(arr, off, count, a, pivot);
  let index = hullReduce(arr, off + 1, left - 1, a, arr[off], pivot, res);
  arr[res + index++] = pivot;
  const right = hullPartition(arr, off + left, count - left, pivot, b);
  return index + hullReduce(arr, off + left + 1, right - 1, pivot, arr[off + left], b, res + index);
}

function convexHull(points) {
  const arr = points.slice();
  const [start, end] = loopIndexes(arr);
  if (start === end) return arr.slice(0, 1);
  swap(arr, 0, start);
  swap(arr, 1, end === 0 ? start : end);
  const a = arr[0];
  const b = arr[1];
  const n = hullReduce(arr, 2, arr.length - 2, a, b, a, 1) + 1;
  return arr.slice(0, n);
}

// A body transform at angle 0 is [1, 0, -0, 1, tx, ty] (cpTransformRigid); a static body's
// is the identity. Applying it is an exact no-op apart from the translation's rounding.
function transformPoint(t, p) {
  return v(t[0] * p.x + t[2] * p.y + t[4], t[1] * p.x + t[3] * p.y + t[5]);
}
function transformVect(t, p) {
  return v(t[0] * p.x + t[2] * p.y, t[1] * p.x + t[3] * p.y);
}
const IDENTITY = [1, 0, 0, 1, 0, 0];
const bodyTransform = (p) => (p ? [1, 0, -0, 1, p.x, p.y] : [1, 0, -0, 1, 0, 0]);

// cpPolyShapeNew (hull, then one plane per vertex: the vertex and the normal of the edge
// ending there) followed by cpShapeUpdate with the body's transform.
function makePoly(flat, transform, radius, hullTransform) {
  const raw = [];
  for (let i = 0; i < flat.length; i += 2) raw.push(transformPoint(hullTransform || IDENTITY, v(flat[i], flat[i + 1])));
  const hull = convexHull(raw);
  const count = hull.length;
  const verts = new Array(count);
  const normals = new Array(count);
  let l = Infinity;
  let r = -Infinity;
  let b = Infinity;
  let t = -Infinity;
  for (let i = 0; i < count; i++) {
    const n = normalize(rperp(sub(hull[i], hull[(i - 1 + count) % count])));
    const w = transformPoint(transform, hull[i]);
    verts[i] = w;
    normals[i] = transformVect(transform, n);
    l = fmin(l, w.x);
    r = fmax(r, w.x);
    b = fmin(b, w.y);
    t = fmax(t, w.y);
  }
  return { type: POLY, count, verts, normals, r: radius, bb: [l - radius, b - radius, r + radius, t + radius] };
}

function makeCircle(center, radius, transform) {
  const c = transformPoint(transform, center);
  return { type: CIRCLE, c, r: radius, bb: [c.x - radius, c.y - radius, c.x + radius, c.y + radius] };
}

function makeSegment(a, b, radius, transform) {
  const ta = transformPoint(transform, a);
  const tb = transformPoint(transform, b);
  const tn = transformVect(transform, rperp(normalize(sub(b, a))));
  const [l, r] = ta.x < tb.x ? [ta.x, tb.x] : [tb.x, ta.x];
  const [lo, hi] = ta.y < tb.y ? [ta.y, tb.y] : [tb.y, ta.y];
  return { type: SEGMENT, a: ta, b: tb, n: tn, r: radius, bb: [l - radius, lo - radius, r + radius, hi + radius] };
}

// The collision tree's box for a shape: exact for static shapes; a dynamic shape's leaf is
// padded by a tenth of its size (its body's velocity is zero when the level is built).
function leafBox(bb, dynamic) {
  if (!dynamic) return bb;
  const x = (bb[2] - bb[0]) * LEAF_COEF;
  const y = (bb[3] - bb[1]) * LEAF_COEF;
  const vel = 0 * LEAF_COEF;
  return [bb[0] + fmin(-x, vel), bb[1] + fmin(-y, vel), bb[2] + fmax(x, vel), bb[3] + fmax(y, vel)];
}

const bbIntersects = (a, b) => a[0] <= b[2] && b[0] <= a[2] && a[1] <= b[3] && b[1] <= a[3];
const bbCenter = (bb) => lerp(v(bb[0], bb[1]), v(bb[2], bb[3]), 0.5);

// --- GJK / EPA on the Minkowski difference (shape2 - shape1) -------------------------------

function polySupportIndex(poly, n) {
  const verts = poly.verts;
  let max = dot(verts[0], n);
  let index = 0;
  for (let i = 1; i < poly.count; i++) {
    const d = dot(verts[i], n);
    if (d > max) {
      max = d;
      index = i;
    }
  }
  return index;
}

function supportPoint(shape, n) {
  if (shape.type === POLY) {
    const i = polySupportIndex(shape, n);
    return [shape.verts[i], i];
  }
  if (shape.type === CIRCLE) return [shape.c, 0];
  return dot(shape.a, n) > dot(shape.b, n) ? [shape.a, 0] : [shape.b, 1];
}

function support(s1, s2, n) {
  const [a, ia] = supportPoint(s1, neg(n));
  const [b, ib] = supportPoint(s2, n);
  return { a, b, ab: sub(b, a), id: ((ia & 0xff) << 8) | (ib & 0xff) };
}

function closestT(a, b) {
  const delta = sub(b, a);
  const d2 = dot(delta, delta);
  return d2 ? -clamp(dot(delta, add(a, b)) / d2, -1, 1) : 0;
}

function lerpT(a, b, t) {
  const ht = 0.5 * t;
  return add(mult(a, 0.5 - ht), mult(b, 0.5 + ht));
}

const closestDist = (v0, v1) => {
  const p = lerpT(v0, v1, closestT(v0, v1));
  return dot(p, p);
};

// cpRobust: c lies to the left of (a, b); p is not beyond v0 or v1 along n.
const pointGreater = (a, b, c) => (b.y - a.y) * (a.x + b.x - 2 * c.x) > (b.x - a.x) * (a.y + b.y - 2 * c.y);
const checkAxis = (v0, v1, p, n) => dot(p, n) <= fmax(dot(v0, n), dot(v1, n));

function closestPoints(v0, v1) {
  const t = closestT(v0.ab, v1.ab);
  const p = lerpT(v0.ab, v1.ab, t);
  const pa = lerpT(v0.a, v1.a, t);
  const pb = lerpT(v0.b, v1.b, t);
  const n = normalize(rperp(sub(v1.ab, v0.ab)));
  const d = dot(n, p);
  if (d <= 0 || (-1 < t && t < 1)) return { a: pa, b: pb, n, d };
  const d2 = length(p);
  return { a: pa, b: pb, n: mult(p, 1 / (d2 + DBL_MIN)), d: d2 };
}

function epa(s1, s2, hull, iteration) {
  const count = hull.length;
  let mini = 0;
  let minDist = Infinity;
  for (let j = 0, i = count - 1; j < count; i = j, j++) {
    const d = closestDist(hull[i].ab, hull[j].ab);
    if (d < minDist) {
      minDist = d;
      mini = i;
    }
  }
  const v0 = hull[mini];
  const v1 = hull[(mini + 1) % count];
  const p = support(s1, s2, perp(sub(v1.ab, v0.ab)));
  const duplicate = p.id === v0.id || p.id === v1.id;
  if (!duplicate && pointGreater(v0.ab, v1.ab, p.ab) && iteration < MAX_EPA_ITERATIONS) {
    const hull2 = [p];
    for (let i = 0; i < count; i++) {
      const index = (mini + 1 + i) % count;
      const h0 = hull2[hull2.length - 1].ab;
      const h1 = hull[index].ab;
      const h2 = (i + 1 < count ? hull[(index + 1) % count] : p).ab;
      if (pointGreater(h0, h2, h1)) hull2.push(hull[index]);
    }
    return epa(s1, s2, hull2, iteration + 1);
  }
  return closestPoints(v0, v1);
}

function gjkRecurse(s1, s2, v0, v1, iteration) {
  for (;;) {
    if (iteration > MAX_GJK_ITERATIONS) return closestPoints(v0, v1);
    if (pointGreater(v1.ab, v0.ab, v(0, 0))) {
      const t = v0; // the origin is behind the axis: flip and try again
      v0 = v1;
      v1 = t;
      continue;
    }
    const t = closestT(v0.ab, v1.ab);
    const n = -1 < t && t < 1 ? perp(sub(v1.ab, v0.ab)) : neg(lerpT(v0.ab, v1.ab, t));
    const p = support(s1, s2, n);
    if (pointGreater(p.ab, v0.ab, v(0, 0)) && pointGreater(v1.ab, p.ab, v(0, 0))) {
      return epa(s1, s2, [v0, p, v1], 1);
    }
    if (checkAxis(v0.ab, v1.ab, p.ab, n)) return closestPoints(v0, v1);
    if (closestDist(v0.ab, p.ab) < closestDist(p.ab, v1.ab)) v1 = p;
    else v0 = p;
    iteration++;
  }
}

function gjk(s1, s2) {
  const axis = perp(sub(bbCenter(s1.bb), bbCenter(s2.bb)));
  return gjkRecurse(s1, s2, support(s1, s2, axis), support(s1, s2, neg(axis)), 1);
}

// --- Contacts: the shapes collide when at least one contact survives -----------------------

function supportEdgeForPoly(poly, n) {
  const count = poly.count;
  const i1 = polySupportIndex(poly, n);
  const i0 = (i1 - 1 + count) % count;
  const i2 = (i1 + 1) % count;
  if (dot(n, poly.normals[i1]) > dot(n, poly.normals[i2])) return { a: poly.verts[i0], b: poly.verts[i1], r: poly.r };
  return { a: poly.verts[i1], b: poly.verts[i2], r: poly.r };
}

function supportEdgeForSegment(seg, n) {
  if (dot(seg.n, n) > 0) return { a: seg.a, b: seg.b, r: seg.r };
  return { a: seg.b, b: seg.a, r: seg.r };
}

function anyContact(e1, e2, points) {
  if (!(points.d <= e1.r + e2.r)) return false;
  const n = points.n;
  const d1a = cross(e1.a, n);
  const d1b = cross(e1.b, n);
  const d2a = cross(e2.a, n);
  const d2b = cross(e2.b, n);
  const denom1 = 1 / (d1b - d1a + DBL_MIN);
  const denom2 = 1 / (d2b - d2a + DBL_MIN);
  {
    const p1 = add(mult(n, e1.r), lerp(e1.a, e1.b, clamp01((d2b - d1a) * denom1)));
    const p2 = add(mult(n, -e2.r), lerp(e2.a, e2.b, clamp01((d1a - d2a) * denom2)));
    if (dot(sub(p2, p1), n) <= 0) return true;
  }
  const p1 = add(mult(n, e1.r), lerp(e1.a, e1.b, clamp01((d2a - d1a) * denom1)));
  const p2 = add(mult(n, -e2.r), lerp(e2.a, e2.b, clamp01((d1b - d2a) * denom2)));
  return dot(sub(p2, p1), n) <= 0;
}

// cpCollide for a poly query against one shape: the pair is sorted by type first, so a
// circle or segment is shape 1 and the query poly shape 2.
function collides(query, shape) {
  if (shape.type === POLY) {
    const points = gjk(query, shape);
    if (!(points.d - query.r - shape.r <= 0)) return false;
    return anyContact(supportEdgeForPoly(query, points.n), supportEdgeForPoly(shape, neg(points.n)), points);
  }
  if (shape.type === CIRCLE) return gjk(shape, query).d <= shape.r + query.r;
  const points = gjk(shape, query);
  // Segments of a level have no neighbours, so the end-cap tangent test always passes.
  if (!(points.d - shape.r - query.r <= 0)) return false;
  return anyContact(supportEdgeForSegment(shape, points.n), supportEdgeForPoly(query, neg(points.n)), points);
}

// --- The level's space -------------------------------------------------------------------

// Every shape of the level's space (solids, goal and container sensors, blocks) in Chipmunk 7's
// form, in build order, with the object it belongs to and its legality category. `built` is
// the engine's own space (space.js), so bodies sit exactly where the simulation starts them.
function spaceShapes(level, built) {
  const out = [];
  const push = (s, isStatic, name, category) => {
    const t = bodyTransform(isStatic ? null : s.body.p);
    let shape;
    if (s.type === 'poly') shape = makePoly(s.verts, t, 0);
    else if (s.type === 'circle') shape = makeCircle(v(s.c.x, s.c.y), s.r, t);
    else shape = makeSegment(v(s.a.x, s.a.y), v(s.b.x, s.b.y), s.r, t);
    shape.leaf = leafBox(shape.bb, !isStatic);
    shape.name = name;
    shape.category = category;
    out.push(shape);
  };
  for (const rec of built.records) {
    for (const s of rec.shapes) push(s, !rec.dynamic, rec.name, 'solid');
    for (const s of rec.sensorShapes) push(s, !rec.dynamic, rec.name, 'goal');
  }
  for (const b of level.blocks) push({ type: 'poly', verts: b.verts }, true, b.name, 'block');
  return out;
}

// The query shape for one tool piece at its world position (pymunk.Poly(None, verts, radius)).
const queryPoly = (flatWorld) => makePoly(flatWorld, IDENTITY, QUERY_RADIUS);

// The first shape (in build order) the query touches, or null: the bounding-box prefilter of
// the collision tree first, then the narrow phase.
function firstHit(shapes, query) {
  const qbb = query.bb;
  for (const s of shapes) {
    if (bbIntersects(s.leaf, qbb) && collides(query, s)) return s;
  }
  return null;
}

module.exports = { spaceShapes, queryPoly, firstHit, convexHull, QUERY_RADIUS };
