//! Plain geometry on flat vertex arrays [x0, y0, x1, y1, ...] (y up, clockwise polygons), as the
//! JS core's `geometry.js` computes it (placement legality's exact rule, position noise).
//! Written from geometry.js, operation by operation; `Math.min`/`Math.max` are JavaScript's.

use crate::rules::{js_max, js_min};

/// A level primitive at its initial pose (level.js `primitivesOf`).
#[derive(Clone, Debug)]
pub enum Prim {
    Poly(Vec<f64>),
    Circle { c: [f64; 2], r: f64 },
    Segment { a: [f64; 2], b: [f64; 2], r: f64 },
}

pub fn translate(flat: &[f64], dx: f64, dy: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(flat.len());
    let mut i = 0;
    while i < flat.len() {
        out.push(flat[i] + dx);
        out.push(flat[i + 1] + dy);
        i += 2;
    }
    out
}

pub fn point_segment_distance(px: f64, py: f64, ax: f64, ay: f64, bx: f64, by: f64) -> f64 {
    let dx = bx - ax;
    let dy = by - ay;
    let len2 = dx * dx + dy * dy;
    let mut t = if len2 > 0.0 { ((px - ax) * dx + (py - ay) * dy) / len2 } else { 0.0 };
    #[allow(clippy::manual_clamp)] // NaN stays NaN, in JS and here
    if t < 0.0 {
        t = 0.0;
    } else if t > 1.0 {
        t = 1.0;
    }
    let qx = ax + t * dx - px;
    let qy = ay + t * dy - py;
    (qx * qx + qy * qy).sqrt()
}

/// Point strictly inside a convex polygon of either winding.
pub fn point_in_convex(flat: &[f64], px: f64, py: f64) -> bool {
    let n = flat.len();
    let mut sign = 0;
    let mut i = 0;
    while i < n {
        let j = (i + 2) % n;
        let c = (flat[j] - flat[i]) * (py - flat[i + 1]) - (flat[j + 1] - flat[i + 1]) * (px - flat[i]);
        if c == 0.0 {
            return false;
        }
        let s = if c > 0.0 { 1 } else { -1 };
        if sign == 0 {
            sign = s;
        } else if s != sign {
            return false;
        }
        i += 2;
    }
    true
}

/// Distance from a point to a convex polygon's boundary, negative inside.
pub fn signed_distance_to_poly(flat: &[f64], px: f64, py: f64) -> f64 {
    let mut d = f64::INFINITY;
    let n = flat.len();
    let mut i = 0;
    while i < n {
        let j = (i + 2) % n;
        let e = point_segment_distance(px, py, flat[i], flat[i + 1], flat[j], flat[j + 1]);
        if e < d {
            d = e;
        }
        i += 2;
    }
    if point_in_convex(flat, px, py) {
        -d
    } else {
        d
    }
}

fn project_range(flat: &[f64], nx: f64, ny: f64) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    let mut i = 0;
    while i < flat.len() {
        let p = flat[i] * nx + flat[i + 1] * ny;
        if p < lo {
            lo = p;
        }
        if p > hi {
            hi = p;
        }
        i += 2;
    }
    (lo, hi)
}

/// The smallest overlap of the two polygons' projections over every edge normal of either.
pub fn min_overlap(a: &[f64], b: &[f64], unit: bool) -> f64 {
    let mut least = f64::INFINITY;
    for poly in [a, b] {
        let n = poly.len();
        let mut i = 0;
        while i < n {
            let j = (i + 2) % n;
            let mut nx = poly[j + 1] - poly[i + 1];
            let mut ny = poly[i] - poly[j];
            if unit {
                let len = (nx * nx + ny * ny).sqrt();
                nx /= len;
                ny /= len;
            }
            let ra = project_range(a, nx, ny);
            let rb = project_range(b, nx, ny);
            least = js_min(js_min(least, ra.1 - rb.0), rb.1 - ra.0);
            i += 2;
        }
    }
    least
}

fn poly_poly_distance(a: &[f64], b: &[f64]) -> f64 {
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(min_overlap(a, b, false) < 0.0) {
        return 0.0; // not separated
    }
    let mut d = f64::INFINITY;
    for (p, q) in [(a, b), (b, a)] {
        let m = q.len();
        let mut i = 0;
        while i < p.len() {
            let mut k = 0;
            while k < m {
                let l = (k + 2) % m;
                let e = point_segment_distance(p[i], p[i + 1], q[k], q[k + 1], q[l], q[l + 1]);
                if e < d {
                    d = e;
                }
                k += 2;
            }
            i += 2;
        }
    }
    d
}

fn poly_point_distance(poly: &[f64], px: f64, py: f64) -> f64 {
    let d = signed_distance_to_poly(poly, px, py);
    if d < 0.0 {
        0.0
    } else {
        d
    }
}

fn orient(ax: f64, ay: f64, bx: f64, by: f64, cx: f64, cy: f64) -> f64 {
    (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
}

#[allow(clippy::too_many_arguments)]
fn segment_segment_distance(ax: f64, ay: f64, bx: f64, by: f64, cx: f64, cy: f64, dx: f64, dy: f64) -> f64 {
    let o1 = orient(ax, ay, bx, by, cx, cy);
    let o2 = orient(ax, ay, bx, by, dx, dy);
    let o3 = orient(cx, cy, dx, dy, ax, ay);
    let o4 = orient(cx, cy, dx, dy, bx, by);
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return 0.0;
    }
    js_min(
        js_min(
            js_min(point_segment_distance(ax, ay, cx, cy, dx, dy), point_segment_distance(bx, by, cx, cy, dx, dy)),
            point_segment_distance(cx, cy, ax, ay, bx, by),
        ),
        point_segment_distance(dx, dy, ax, ay, bx, by),
    )
}

fn poly_segment_distance(poly: &[f64], ax: f64, ay: f64, bx: f64, by: f64) -> f64 {
    if point_in_convex(poly, ax, ay) || point_in_convex(poly, bx, by) {
        return 0.0;
    }
    let mut d = f64::INFINITY;
    let n = poly.len();
    let mut i = 0;
    while i < n {
        let j = (i + 2) % n;
        let e = segment_segment_distance(poly[i], poly[i + 1], poly[j], poly[j + 1], ax, ay, bx, by);
        if e < d {
            d = e;
        }
        i += 2;
    }
    d
}

/// Distance from a convex polygon to a primitive (geometry.js `distanceToPrimitive`).
pub fn distance_to_primitive(poly: &[f64], prim: &Prim) -> f64 {
    match prim {
        Prim::Poly(v) => poly_poly_distance(poly, v),
        Prim::Circle { c, r } => js_max(0.0, poly_point_distance(poly, c[0], c[1]) - r),
        Prim::Segment { a, b, r } => js_max(0.0, poly_segment_distance(poly, a[0], a[1], b[0], b[1]) - r),
    }
}
