// Plain geometry on flat vertex arrays [x0, y0, x1, y1, ...] (y up, clockwise polygons).
// Used by placement legality and distance-to-goal; nothing here touches the engine.
'use strict';

function flatten(points) {
  const out = new Array(points.length * 2);
  for (let i = 0; i < points.length; i++) {
    out[2 * i] = Number(points[i][0]);
    out[2 * i + 1] = Number(points[i][1]);
  }
  return out;
}

function translate(flat, dx, dy) {
  const out = new Array(flat.length);
  for (let i = 0; i < flat.length; i += 2) {
    out[i] = flat[i] + dx;
    out[i + 1] = flat[i + 1] + dy;
  }
  return out;
}

// Signed area with the engine's sign convention: clockwise (y up) is positive.
function signedArea(flat) {
  let s = 0;
  const n = flat.length;
  for (let i = 0; i < n; i += 2) {
    const j = (i + 2) % n;
    s += flat[i] * flat[j + 1] - flat[i + 1] * flat[j];
  }
  return -s / 2;
}

function reversePoly(flat) {
  const out = [];
  for (let i = flat.length - 2; i >= 0; i -= 2) out.push(flat[i], flat[i + 1]);
  return out;
}

function pointSegmentDistance(px, py, ax, ay, bx, by) {
  const dx = bx - ax;
  const dy = by - ay;
  const len2 = dx * dx + dy * dy;
  let t = len2 > 0 ? ((px - ax) * dx + (py - ay) * dy) / len2 : 0;
  if (t < 0) t = 0;
  else if (t > 1) t = 1;
  const qx = ax + t * dx - px;
  const qy = ay + t * dy - py;
  return Math.sqrt(qx * qx + qy * qy);
}

// Point strictly inside a convex polygon of either winding.
function pointInConvex(flat, px, py) {
  const n = flat.length;
  let sign = 0;
  for (let i = 0; i < n; i += 2) {
    const j = (i + 2) % n;
    const c = (flat[j] - flat[i]) * (py - flat[i + 1]) - (flat[j + 1] - flat[i + 1]) * (px - flat[i]);
    if (c === 0) return false;
    const s = c > 0 ? 1 : -1;
    if (sign === 0) sign = s;
    else if (s !== sign) return false;
  }
  return true;
}

// Distance from a point to a convex polygon's boundary, negative inside.
function signedDistanceToPoly(flat, px, py) {
  let d = Infinity;
  const n = flat.length;
  for (let i = 0; i < n; i += 2) {
    const j = (i + 2) % n;
    const e = pointSegmentDistance(px, py, flat[i], flat[i + 1], flat[j], flat[j + 1]);
    if (e < d) d = e;
  }
  return pointInConvex(flat, px, py) ? -d : d;
}

function projectRange(flat, nx, ny) {
  let lo = Infinity;
  let hi = -Infinity;
  for (let i = 0; i < flat.length; i += 2) {
    const p = flat[i] * nx + flat[i + 1] * ny;
    if (p < lo) lo = p;
    if (p > hi) hi = p;
  }
  return [lo, hi];
}

// The smallest overlap of the two convex polygons' projections over every edge normal of
// either (negative when some axis separates them); `unit` measures it in px.
function minOverlap(a, b, unit) {
  let least = Infinity;
  for (const poly of [a, b]) {
    const n = poly.length;
    for (let i = 0; i < n; i += 2) {
      const j = (i + 2) % n;
      let nx = poly[j + 1] - poly[i + 1];
      let ny = poly[i] - poly[j];
      if (unit) {
        const len = Math.sqrt(nx * nx + ny * ny);
        nx /= len;
        ny /= len;
      }
      const ra = projectRange(a, nx, ny);
      const rb = projectRange(b, nx, ny);
      least = Math.min(least, ra[1] - rb[0], rb[1] - ra[0]);
    }
  }
  return least;
}

// True when some edge normal of a or b strictly separates the two convex polygons.
function separated(a, b) {
  return minOverlap(a, b, false) < 0;
}

// Distance between two convex polygons (0 when they touch or overlap).
function polyPolyDistance(a, b) {
  if (!separated(a, b)) return 0;
  let d = Infinity;
  for (const [p, q] of [[a, b], [b, a]]) {
    const m = q.length;
    for (let i = 0; i < p.length; i += 2) {
      for (let k = 0; k < m; k += 2) {
        const l = (k + 2) % m;
        const e = pointSegmentDistance(p[i], p[i + 1], q[k], q[k + 1], q[l], q[l + 1]);
        if (e < d) d = e;
      }
    }
  }
  return d;
}

function polyPointDistance(poly, px, py) {
  const d = signedDistanceToPoly(poly, px, py);
  return d < 0 ? 0 : d;
}

function segmentSegmentDistance(ax, ay, bx, by, cx, cy, dx, dy) {
  const o1 = orient(ax, ay, bx, by, cx, cy);
  const o2 = orient(ax, ay, bx, by, dx, dy);
  const o3 = orient(cx, cy, dx, dy, ax, ay);
  const o4 = orient(cx, cy, dx, dy, bx, by);
  if (o1 * o2 < 0 && o3 * o4 < 0) return 0;
  return Math.min(
    pointSegmentDistance(ax, ay, cx, cy, dx, dy),
    pointSegmentDistance(bx, by, cx, cy, dx, dy),
    pointSegmentDistance(cx, cy, ax, ay, bx, by),
    pointSegmentDistance(dx, dy, ax, ay, bx, by),
  );
}

function orient(ax, ay, bx, by, cx, cy) {
  return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
}

// Distance from a convex polygon to a segment (a capsule of radius 0).
function polySegmentDistance(poly, ax, ay, bx, by) {
  if (pointInConvex(poly, ax, ay) || pointInConvex(poly, bx, by)) return 0;
  let d = Infinity;
  const n = poly.length;
  for (let i = 0; i < n; i += 2) {
    const j = (i + 2) % n;
    const e = segmentSegmentDistance(poly[i], poly[i + 1], poly[j], poly[j + 1], ax, ay, bx, by);
    if (e < d) d = e;
  }
  return d;
}

// Distance from a convex polygon to a primitive {kind: 'poly'|'circle'|'segment', ...}.
function distanceToPrimitive(poly, prim) {
  if (prim.kind === 'poly') return polyPolyDistance(poly, prim.verts);
  if (prim.kind === 'circle') return Math.max(0, polyPointDistance(poly, prim.c[0], prim.c[1]) - prim.r);
  const [a, b] = prim.ends;
  return Math.max(0, polySegmentDistance(poly, a[0], a[1], b[0], b[1]) - prim.r);
}

function isConvexClockwise(flat) {
  const n = flat.length;
  if (n < 6) return false;
  for (let i = 0; i < n; i += 2) {
    const j = (i + 2) % n;
    const k = (i + 4) % n;
    const c = orient(flat[i], flat[i + 1], flat[j], flat[j + 1], flat[k], flat[k + 1]);
    if (c > 0) return false;
  }
  return signedArea(flat) > 0;
}

module.exports = {
  flatten,
  translate,
  signedArea,
  reversePoly,
  pointSegmentDistance,
  pointInConvex,
  signedDistanceToPoly,
  polyPolyDistance,
  minOverlap,
  distanceToPrimitive,
  isConvexClockwise,
};
