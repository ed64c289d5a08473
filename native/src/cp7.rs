//! Chipmunk 7's verdict for the placement query (the JS core's `cp7collide.js`): the tool piece
//! as a polygon of radius 1e-6 px, shape-queried against the level's shapes at their initial
//! pose: the QuickHull and plane set-up of a poly shape, body transforms at angle 0, bounding
//! boxes and the collision tree's leaf boxes (the prefilter), GJK, EPA, closest points and
//! contact clipping. Written from cp7collide.js (which follows Chipmunk 7.0.3's cpCollision.c,
//! cpPolyShape.c, cpShape.c, chipmunk.c and cpBBTree.c by Scott Lembcke, MIT), routine by
//! routine, with the same floating-point operations in the same order.

const DBL_MIN: f64 = 2.2250738585072014e-308;
const LEAF_COEF: f64 = 0.1f32 as f64; // Math.fround(0.1)
const MAX_GJK_ITERATIONS: u32 = 30;
const MAX_EPA_ITERATIONS: u32 = 30;
pub const QUERY_RADIUS: f64 = 1e-6;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V {
    pub x: f64,
    pub y: f64,
}

const fn v(x: f64, y: f64) -> V {
    V { x, y }
}
fn dot(a: V, b: V) -> f64 {
    a.x * b.x + a.y * b.y
}
fn cross(a: V, b: V) -> f64 {
    a.x * b.y - a.y * b.x
}
fn sub(a: V, b: V) -> V {
    v(a.x - b.x, a.y - b.y)
}
fn add(a: V, b: V) -> V {
    v(a.x + b.x, a.y + b.y)
}
fn mult(a: V, s: f64) -> V {
    v(a.x * s, a.y * s)
}
fn neg(a: V) -> V {
    v(-a.x, -a.y)
}
fn perp(a: V) -> V {
    v(-a.y, a.x)
}
fn rperp(a: V) -> V {
    v(a.y, -a.x)
}
fn length(a: V) -> f64 {
    dot(a, a).sqrt()
}
fn normalize(a: V) -> V {
    mult(a, 1.0 / (length(a) + DBL_MIN))
}
fn lerp(a: V, b: V, t: f64) -> V {
    add(mult(a, 1.0 - t), mult(b, t))
}
fn fmin(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}
fn fmax(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}
fn clamp(f: f64, lo: f64, hi: f64) -> f64 {
    fmin(fmax(f, lo), hi)
}
fn clamp01(f: f64) -> f64 {
    fmax(0.0, fmin(f, 1.0))
}

// ---- QuickHull (cpConvexHull, tolerance 0), in place in one array ----

fn loop_indexes(p: &[V]) -> (usize, usize) {
    let (mut start, mut end) = (0, 0);
    let mut min = p[0];
    let mut max = min;
    for (i, &q) in p.iter().enumerate().skip(1) {
        if q.x < min.x || (q.x == min.x && q.y < min.y) {
            min = q;
            start = i;
        } else if q.x > max.x || (q.x == max.x && q.y > max.y) {
            max = q;
            end = i;
        }
    }
    (start, end)
}

fn hull_partition(arr: &mut [V], off: usize, count: isize, a: V, b: V) -> isize {
    if count == 0 {
        return 0;
    }
    let mut max = 0.0;
    let mut pivot = 0isize;
    let delta = sub(b, a);
    let mut head = 0isize;
    let mut tail = count - 1;
    while head <= tail {
        let value = cross(sub(arr[off + head as usize], a), delta);
        if value > 0.0 {
            if value > max {
                max = value;
                pivot = head;
            }
            head += 1;
        } else {
            arr.swap(off + head as usize, off + tail as usize);
            tail -= 1;
        }
    }
    if pivot != 0 {
        arr.swap(off, off + pivot as usize);
    }
    head
}

#[allow(clippy::too_many_arguments)]
fn hull_reduce(arr: &mut [V], off: usize, count: isize, a: V, pivot: V, b: V, res: usize) -> usize {
    if count < 0 {
        return 0;
    }
    if count == 0 {
        arr[res] = pivot;
        return 1;
    }
    let left = hull_partition(arr, off, count, a, pivot);
    // (JS reads past the end as undefined when the next call will not use it)
    let first = arr.get(off).copied().unwrap_or(v(f64::NAN, f64::NAN));
    let mut index = hull_reduce(arr, off + 1, left - 1, a, first, pivot, res);
    arr[res + index] = pivot;
    index += 1;
    let right = hull_partition(arr, off + left as usize, count - left, pivot, b);
    let second = arr.get(off + left as usize).copied().unwrap_or(v(f64::NAN, f64::NAN));
    index + hull_reduce(arr, off + left as usize + 1, right - 1, pivot, second, b, res + index)
}

pub fn convex_hull(points: &[V]) -> Vec<V> {
    let mut arr = points.to_vec();
    let (start, end) = loop_indexes(&arr);
    if start == end {
        arr.truncate(1);
        return arr;
    }
    arr.swap(0, start);
    arr.swap(1, if end == 0 { start } else { end });
    let (a, b) = (arr[0], arr[1]);
    let count = arr.len() as isize - 2;
    let n = hull_reduce(&mut arr, 2, count, a, b, a, 1) + 1;
    arr.truncate(n);
    arr
}

// ---- shapes as Chipmunk 7 holds them ----

type Transform = [f64; 6];
const IDENTITY: Transform = [1.0, 0.0, 0.0, 1.0, 0.0, 0.0];

/// A body transform at angle 0 (cpTransformRigid): [1, 0, -0, 1, tx, ty].
pub fn body_transform(p: Option<(f64, f64)>) -> Transform {
    let (x, y) = p.unwrap_or((0.0, 0.0));
    [1.0, 0.0, -0.0, 1.0, x, y]
}

fn transform_point(t: &Transform, p: V) -> V {
    v(t[0] * p.x + t[2] * p.y + t[4], t[1] * p.x + t[3] * p.y + t[5])
}
fn transform_vect(t: &Transform, p: V) -> V {
    v(t[0] * p.x + t[2] * p.y, t[1] * p.x + t[3] * p.y)
}

#[derive(Clone, Debug)]
pub enum Geom7 {
    Poly { verts: Vec<V>, normals: Vec<V> },
    Circle { c: V },
    Segment { a: V, b: V, n: V },
}

#[derive(Clone, Debug)]
pub struct Shape7 {
    pub geom: Geom7,
    pub r: f64,
    pub bb: [f64; 4],
    pub leaf: [f64; 4],
}

/// cpPolyShapeNew (the hull, one plane per vertex) and cpShapeUpdate with `transform`.
pub fn make_poly(flat: &[f64], transform: &Transform, radius: f64) -> Shape7 {
    let mut raw = Vec::with_capacity(flat.len() / 2);
    let mut i = 0;
    while i < flat.len() {
        raw.push(transform_point(&IDENTITY, v(flat[i], flat[i + 1])));
        i += 2;
    }
    let hull = convex_hull(&raw);
    let count = hull.len();
    let mut verts = Vec::with_capacity(count);
    let mut normals = Vec::with_capacity(count);
    let (mut l, mut r, mut b, mut t) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..count {
        let n = normalize(rperp(sub(hull[i], hull[(i + count - 1) % count])));
        let w = transform_point(transform, hull[i]);
        verts.push(w);
        normals.push(transform_vect(transform, n));
        l = fmin(l, w.x);
        r = fmax(r, w.x);
        b = fmin(b, w.y);
        t = fmax(t, w.y);
    }
    let bb = [l - radius, b - radius, r + radius, t + radius];
    Shape7 { geom: Geom7::Poly { verts, normals }, r: radius, bb, leaf: bb }
}

pub fn make_circle(center: V, radius: f64, transform: &Transform) -> Shape7 {
    let c = transform_point(transform, center);
    let bb = [c.x - radius, c.y - radius, c.x + radius, c.y + radius];
    Shape7 { geom: Geom7::Circle { c }, r: radius, bb, leaf: bb }
}

/// cpSegmentShapeNew and cpShapeUpdate with `transform`.
pub fn make_segment(a: V, b: V, radius: f64, transform: &Transform) -> Shape7 {
    let ta = transform_point(transform, a);
    let tb = transform_point(transform, b);
    let tn = transform_vect(transform, rperp(normalize(sub(b, a))));
    let (l, r) = if ta.x < tb.x { (ta.x, tb.x) } else { (tb.x, ta.x) };
    let (lo, hi) = if ta.y < tb.y { (ta.y, tb.y) } else { (tb.y, ta.y) };
    let bb = [l - radius, lo - radius, r + radius, hi + radius];
    Shape7 { geom: Geom7::Segment { a: ta, b: tb, n: tn }, r: radius, bb, leaf: bb }
}

/// The collision tree's box: a dynamic shape's leaf is padded by a tenth of its size.
pub fn leaf_box(bb: [f64; 4], dynamic: bool) -> [f64; 4] {
    if !dynamic {
        return bb;
    }
    let x = (bb[2] - bb[0]) * LEAF_COEF;
    let y = (bb[3] - bb[1]) * LEAF_COEF;
    let vel = 0.0 * LEAF_COEF;
    [bb[0] + fmin(-x, vel), bb[1] + fmin(-y, vel), bb[2] + fmax(x, vel), bb[3] + fmax(y, vel)]
}

pub fn bb_intersects(a: &[f64; 4], b: &[f64; 4]) -> bool {
    a[0] <= b[2] && b[0] <= a[2] && a[1] <= b[3] && b[1] <= a[3]
}

fn bb_center(bb: &[f64; 4]) -> V {
    lerp(v(bb[0], bb[1]), v(bb[2], bb[3]), 0.5)
}

// ---- GJK / EPA on the Minkowski difference (shape2 - shape1) ----

#[derive(Clone, Copy, Debug)]
struct MinkowskiPoint {
    ab: V,
    id: u32,
}

struct ClosestPoints {
    n: V,
    d: f64,
}

fn poly_support_index(verts: &[V], n: V) -> usize {
    let mut max = dot(verts[0], n);
    let mut index = 0;
    for (i, &p) in verts.iter().enumerate().skip(1) {
        let d = dot(p, n);
        if d > max {
            max = d;
            index = i;
        }
    }
    index
}

fn support_point(s: &Shape7, n: V) -> (V, u32) {
    match &s.geom {
        Geom7::Poly { verts, .. } => {
            let i = poly_support_index(verts, n);
            (verts[i], i as u32)
        }
        Geom7::Circle { c } => (*c, 0),
        Geom7::Segment { a, b, .. } => {
            if dot(*a, n) > dot(*b, n) {
                (*a, 0)
            } else {
                (*b, 1)
            }
        }
    }
}

fn support(s1: &Shape7, s2: &Shape7, n: V) -> MinkowskiPoint {
    let (a, ia) = support_point(s1, neg(n));
    let (b, ib) = support_point(s2, n);
    MinkowskiPoint { ab: sub(b, a), id: ((ia & 0xff) << 8) | (ib & 0xff) }
}

fn closest_t(a: V, b: V) -> f64 {
    let delta = sub(b, a);
    let d2 = dot(delta, delta);
    if d2 != 0.0 && !d2.is_nan() {
        -clamp(dot(delta, add(a, b)) / d2, -1.0, 1.0)
    } else {
        0.0
    }
}

fn lerp_t(a: V, b: V, t: f64) -> V {
    let ht = 0.5 * t;
    add(mult(a, 0.5 - ht), mult(b, 0.5 + ht))
}

fn closest_dist(v0: V, v1: V) -> f64 {
    let p = lerp_t(v0, v1, closest_t(v0, v1));
    dot(p, p)
}

fn point_greater(a: V, b: V, c: V) -> bool {
    (b.y - a.y) * (a.x + b.x - 2.0 * c.x) > (b.x - a.x) * (a.y + b.y - 2.0 * c.y)
}

fn check_axis(v0: V, v1: V, p: V, n: V) -> bool {
    dot(p, n) <= fmax(dot(v0, n), dot(v1, n))
}

fn closest_points(v0: &MinkowskiPoint, v1: &MinkowskiPoint) -> ClosestPoints {
    let t = closest_t(v0.ab, v1.ab);
    let p = lerp_t(v0.ab, v1.ab, t);
    let n = normalize(rperp(sub(v1.ab, v0.ab)));
    let d = dot(n, p);
    if d <= 0.0 || (-1.0 < t && t < 1.0) {
        return ClosestPoints { n, d };
    }
    let d2 = length(p);
    ClosestPoints { n: mult(p, 1.0 / (d2 + DBL_MIN)), d: d2 }
}

fn epa(s1: &Shape7, s2: &Shape7, hull: Vec<MinkowskiPoint>, iteration: u32) -> ClosestPoints {
    let count = hull.len();
    let mut mini = 0;
    let mut min_dist = f64::INFINITY;
    let mut i = count - 1;
    for j in 0..count {
        let d = closest_dist(hull[i].ab, hull[j].ab);
        if d < min_dist {
            min_dist = d;
            mini = i;
        }
        i = j;
    }
    let v0 = hull[mini];
    let v1 = hull[(mini + 1) % count];
    let p = support(s1, s2, perp(sub(v1.ab, v0.ab)));
    let duplicate = p.id == v0.id || p.id == v1.id;
    if !duplicate && point_greater(v0.ab, v1.ab, p.ab) && iteration < MAX_EPA_ITERATIONS {
        let mut hull2 = vec![p];
        for i in 0..count {
            let index = (mini + 1 + i) % count;
            let h0 = hull2[hull2.len() - 1].ab;
            let h1 = hull[index].ab;
            let h2 = if i + 1 < count { hull[(index + 1) % count] } else { p }.ab;
            if point_greater(h0, h2, h1) {
                hull2.push(hull[index]);
            }
        }
        return epa(s1, s2, hull2, iteration + 1);
    }
    closest_points(&v0, &v1)
}

fn gjk_recurse(
    s1: &Shape7,
    s2: &Shape7,
    mut v0: MinkowskiPoint,
    mut v1: MinkowskiPoint,
    mut iteration: u32,
) -> ClosestPoints {
    const ZERO: V = v(0.0, 0.0);
    loop {
        if iteration > MAX_GJK_ITERATIONS {
            return closest_points(&v0, &v1);
        }
        if point_greater(v1.ab, v0.ab, ZERO) {
            std::mem::swap(&mut v0, &mut v1); // the origin is behind the axis: flip, try again
            continue;
        }
        let t = closest_t(v0.ab, v1.ab);
        let n = if -1.0 < t && t < 1.0 { perp(sub(v1.ab, v0.ab)) } else { neg(lerp_t(v0.ab, v1.ab, t)) };
        let p = support(s1, s2, n);
        if point_greater(p.ab, v0.ab, ZERO) && point_greater(v1.ab, p.ab, ZERO) {
            return epa(s1, s2, vec![v0, p, v1], 1);
        }
        if check_axis(v0.ab, v1.ab, p.ab, n) {
            return closest_points(&v0, &v1);
        }
        if closest_dist(v0.ab, p.ab) < closest_dist(p.ab, v1.ab) {
            v1 = p;
        } else {
            v0 = p;
        }
        iteration += 1;
    }
}

fn gjk(s1: &Shape7, s2: &Shape7) -> ClosestPoints {
    let axis = perp(sub(bb_center(&s1.bb), bb_center(&s2.bb)));
    gjk_recurse(s1, s2, support(s1, s2, axis), support(s1, s2, neg(axis)), 1)
}

// ---- contacts: the shapes collide when at least one contact survives ----

struct Edge {
    a: V,
    b: V,
    r: f64,
}

fn support_edge_for_poly(s: &Shape7, n: V) -> Edge {
    let Geom7::Poly { verts, normals } = &s.geom else { unreachable!("a polygon") };
    let count = verts.len();
    let i1 = poly_support_index(verts, n);
    let i0 = (i1 + count - 1) % count;
    let i2 = (i1 + 1) % count;
    if dot(n, normals[i1]) > dot(n, normals[i2]) {
        Edge { a: verts[i0], b: verts[i1], r: s.r }
    } else {
        Edge { a: verts[i1], b: verts[i2], r: s.r }
    }
}

fn support_edge_for_segment(s: &Shape7, n: V) -> Edge {
    let Geom7::Segment { a, b, n: sn } = &s.geom else { unreachable!("a segment") };
    if dot(*sn, n) > 0.0 {
        Edge { a: *a, b: *b, r: s.r }
    } else {
        Edge { a: *b, b: *a, r: s.r }
    }
}

fn any_contact(e1: &Edge, e2: &Edge, points: &ClosestPoints) -> bool {
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(points.d <= e1.r + e2.r) {
        return false;
    }
    let n = points.n;
    let d1a = cross(e1.a, n);
    let d1b = cross(e1.b, n);
    let d2a = cross(e2.a, n);
    let d2b = cross(e2.b, n);
    let denom1 = 1.0 / (d1b - d1a + DBL_MIN);
    let denom2 = 1.0 / (d2b - d2a + DBL_MIN);
    {
        let p1 = add(mult(n, e1.r), lerp(e1.a, e1.b, clamp01((d2b - d1a) * denom1)));
        let p2 = add(mult(n, -e2.r), lerp(e2.a, e2.b, clamp01((d1a - d2a) * denom2)));
        if dot(sub(p2, p1), n) <= 0.0 {
            return true;
        }
    }
    let p1 = add(mult(n, e1.r), lerp(e1.a, e1.b, clamp01((d2a - d1a) * denom1)));
    let p2 = add(mult(n, -e2.r), lerp(e2.a, e2.b, clamp01((d1b - d2a) * denom2)));
    dot(sub(p2, p1), n) <= 0.0
}

/// cpCollide for a poly query against one shape (a circle or segment is shape 1, the query
/// shape 2).
pub fn collides(query: &Shape7, shape: &Shape7) -> bool {
    match shape.geom {
        Geom7::Poly { .. } => {
            let points = gjk(query, shape);
            #[allow(clippy::neg_cmp_op_on_partial_ord)]
            if !(points.d - query.r - shape.r <= 0.0) {
                return false;
            }
            any_contact(&support_edge_for_poly(query, points.n), &support_edge_for_poly(shape, neg(points.n)), &points)
        }
        Geom7::Circle { .. } => gjk(shape, query).d <= shape.r + query.r,
        Geom7::Segment { .. } => {
            let points = gjk(shape, query);
            // a level's segments have no neighbours, so the end-cap tangent test always passes
            #[allow(clippy::neg_cmp_op_on_partial_ord)]
            if !(points.d - shape.r - query.r <= 0.0) {
                return false;
            }
            any_contact(
                &support_edge_for_segment(shape, points.n),
                &support_edge_for_poly(query, neg(points.n)),
                &points,
            )
        }
    }
}

/// The query shape for one tool piece at its world position.
pub fn query_poly(flat_world: &[f64]) -> Shape7 {
    make_poly(flat_world, &IDENTITY, QUERY_RADIUS)
}
