//! The stepping of chipmunk-js 6.1.1 (Scott Lembcke's Chipmunk, ported to JavaScript by Joseph
//! Gentle; MIT licence, see NOTICE) as the Virtual Tools JS core runs it, written anew in Rust
//! from chipmunk-js's `cp.js`: bodies, circle and polygon shapes, the bounding-box trees (the
//! dynamic tree, the static tree and their pair lists), arbiters with persistent contacts, and
//! the sequential-impulse solver.
//!
//! Bit-identity with the JS core is the whole point, so this follows `cp.js` operation by
//! operation: the same expressions in the same order (f64 arithmetic in Rust never fuses into a
//! multiply-add), chipmunk-js's `min`/`max` ternaries (not `f64::min`, which treats signed
//! zeros and NaN differently), the same traversal orders in the trees, and the game's engine
//! patches where they matter for order (the leaves are visited in ascending shape id, as the
//! patched leaf list and the original `for-in` over integer keys both do). The arbiter cache
//! keeps insertion order (the core's patched `Map`, and the string-keyed object before it):
//! it orders the separate callbacks.
//!
//! Collision handlers are chipmunk-js's, reduced to what the game's rules register: a handler
//! for a pair of collision types whose begin returns a fixed verdict, and whose begin and
//! separate callbacks are recorded as events ([`Event`]) in the order chipmunk-js calls them;
//! the rules (`rules.rs`) replay them after each step. That is exact because the game's
//! callbacks only read positions (which do not change after the position update that opens a
//! step) and the world clock (constant over a world step). The collision-noise begin (noise.js)
//! is the one callback that writes: it runs here, in place, with its generator.
//!
//! Not ported (not reached by the stepping of the levels this serves): segment shapes'
//! collisions, constraints, sleeping and the contact graph (the JS core never enables
//! sleeping; the graph only threads arbiters for `eachArbiter`), queries other than the point
//! queries the goals use.

use crate::rng::Rng;
use crate::trig;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

pub const NIL: u32 = u32::MAX;

// chipmunk-js's min/max outside Firefox (and everywhere with the core's patch).
#[inline(always)]
pub fn mn(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}
#[inline(always)]
pub fn mx(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}
#[inline(always)]
fn clamp(f: f64, lo: f64, hi: f64) -> f64 {
    mn(mx(f, lo), hi)
}
// chipmunk-js's clamp01: max(0, min(f, 1))
#[inline(always)]
fn clamp01(f: f64) -> f64 {
    mx(0.0, mn(f, 1.0))
}

// The core's patched hashPair: lo * 2^21 + hi, equal exactly when chipmunk's "lo hi" strings are.
#[inline(always)]
fn hash_pair(a: u64, b: u64) -> u64 {
    if a < b {
        a * 2097152 + b
    } else {
        b * 2097152 + a
    }
}

#[derive(Default)]
pub struct IdHasher(u64);
impl Hasher for IdHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, _: &[u8]) {
        unreachable!()
    }
    fn write_u64(&mut self, n: u64) {
        self.0 = n.wrapping_mul(0x9E3779B97F4A7C15);
    }
}
type IdMap<V> = HashMap<u64, V, BuildHasherDefault<IdHasher>>;

#[derive(Clone, Debug)]
pub struct Body {
    pub px: f64,
    pub py: f64,
    pub vx: f64,
    pub vy: f64,
    pub fx: f64,
    pub fy: f64,
    pub a: f64,
    pub w: f64,
    pub t: f64,
    pub rotx: f64,
    pub roty: f64,
    pub m: f64,
    pub m_inv: f64,
    pub i: f64,
    pub i_inv: f64,
    pub v_limit: f64,
    pub w_limit: f64,
    pub v_biasx: f64,
    pub v_biasy: f64,
    pub w_bias: f64,
    pub is_static: bool,
}

impl Body {
    pub fn new(m: f64, i: f64) -> Body {
        let mut b = Body {
            px: 0.0,
            py: 0.0,
            vx: 0.0,
            vy: 0.0,
            fx: 0.0,
            fy: 0.0,
            a: 0.0,
            w: 0.0,
            t: 0.0,
            rotx: 0.0,
            roty: 0.0,
            m,
            m_inv: 1.0 / m,
            i,
            i_inv: 1.0 / i,
            v_limit: f64::INFINITY,
            w_limit: f64::INFINITY,
            v_biasx: 0.0,
            v_biasy: 0.0,
            w_bias: 0.0,
            is_static: false,
        };
        b.set_angle(0.0);
        b
    }

    fn set_angle(&mut self, angle: f64) {
        self.a = angle;
        self.rotx = trig::cos(angle);
        self.roty = trig::sin(angle);
    }

    fn position_func(&mut self, dt: f64) {
        self.px += (self.vx + self.v_biasx) * dt;
        self.py += (self.vy + self.v_biasy) * dt;
        self.set_angle(self.a + (self.w + self.w_bias) * dt);
        self.v_biasx = 0.0;
        self.v_biasy = 0.0;
        self.w_bias = 0.0;
    }

    fn velocity_func(&mut self, gx: f64, gy: f64, damping: f64, dt: f64) {
        let vx = self.vx * damping + (gx + self.fx * self.m_inv) * dt;
        let vy = self.vy * damping + (gy + self.fy * self.m_inv) * dt;
        let v_limit = self.v_limit;
        let lensq = vx * vx + vy * vy;
        let scale = if lensq > v_limit * v_limit { v_limit / lensq.sqrt() } else { 1.0 };
        self.vx = vx * scale;
        self.vy = vy * scale;
        let w_limit = self.w_limit;
        self.w = clamp(self.w * damping + self.t * self.i_inv * dt, -w_limit, w_limit);
    }
}

#[derive(Clone, Copy, Debug)]
pub struct Plane {
    pub nx: f64,
    pub ny: f64,
    pub d: f64,
}

#[derive(Clone, Debug)]
pub enum Geom {
    Circle {
        cx: f64,
        cy: f64,
        r: f64,
        tcx: f64,
        tcy: f64,
    },
    Poly {
        verts: Vec<f64>,
        tverts: Vec<f64>,
        planes: Vec<Plane>,
        tplanes: Vec<Plane>,
    },
    /// SegmentShape: the ends a, b and normal n in body coordinates, their transforms, radius
    Segment {
        a: [f64; 2],
        b: [f64; 2],
        n: [f64; 2],
        ta: [f64; 2],
        tb: [f64; 2],
        tn: [f64; 2],
        r: f64,
    },
}

#[derive(Clone, Debug)]
pub struct Shape {
    pub body: usize,
    pub hashid: u64,
    pub sensor: bool,
    pub e: f64,
    pub u: f64,
    pub collision_type: u32,
    pub bb_l: f64,
    pub bb_b: f64,
    pub bb_r: f64,
    pub bb_t: f64,
    pub geom: Geom,
    /// 0 circle, 1 segment, 2 poly (chipmunk's collisionCode)
    pub code: u8,
    /// the scene's record this shape belongs to (the core's `ownerOf`)
    pub owner: u32,
}

impl Shape {
    pub fn circle(body: usize, radius: f64, ox: f64, oy: f64) -> Shape {
        Shape {
            body,
            hashid: 0,
            sensor: false,
            e: 0.0,
            u: 0.0,
            collision_type: 0,
            bb_l: 0.0,
            bb_b: 0.0,
            bb_r: 0.0,
            bb_t: 0.0,
            geom: Geom::Circle { cx: ox, cy: oy, r: radius, tcx: ox, tcy: oy },
            code: 0,
            owner: NIL,
        }
    }

    /// SegmentShape(body, a, b, r): n = vperp(vnormalize(b - a)), vnormalize multiplying by the
    /// reciprocal length as chipmunk-js does.
    pub fn segment(body: usize, ax: f64, ay: f64, bx: f64, by: f64, r: f64) -> Shape {
        let dx = bx - ax;
        let dy = by - ay;
        let inv = 1.0 / (dx * dx + dy * dy).sqrt();
        let n = [-(dy * inv), dx * inv];
        Shape {
            body,
            hashid: 0,
            sensor: false,
            e: 0.0,
            u: 0.0,
            collision_type: 0,
            bb_l: 0.0,
            bb_b: 0.0,
            bb_r: 0.0,
            bb_t: 0.0,
            geom: Geom::Segment { a: [ax, ay], b: [bx, by], n, ta: [0.0; 2], tb: [0.0; 2], tn: [0.0; 2], r },
            code: 1,
            owner: NIL,
        }
    }

    /// PolyShape(body, verts, offset): chipmunk-js's setVerts (no hull: the winding must already
    /// be clockwise and convex, as chipmunk-js asserts).
    pub fn poly(body: usize, verts: &[f64], ox: f64, oy: f64) -> Shape {
        let len = verts.len();
        assert!(len >= 4 && len.is_multiple_of(2), "polygons need at least two vertices");
        assert!(poly_validate(verts), "Polygon is concave or has a reversed winding");
        let mut v = vec![0.0; len];
        let mut planes = Vec::with_capacity(len / 2);
        let mut i = 0;
        while i < len {
            let ax = verts[i] + ox;
            let ay = verts[i + 1] + oy;
            let bx = verts[(i + 2) % len] + ox;
            let by = verts[(i + 3) % len] + oy;
            // vnormalize(vperp(b - a)): a multiply by the reciprocal length
            let px = -(by - ay);
            let py = bx - ax;
            let inv = 1.0 / (px * px + py * py).sqrt();
            let nx = px * inv;
            let ny = py * inv;
            v[i] = ax;
            v[i + 1] = ay;
            planes.push(Plane { nx, ny, d: nx * ax + ny * ay });
            i += 2;
        }
        let n = planes.len();
        Shape {
            body,
            hashid: 0,
            sensor: false,
            e: 0.0,
            u: 0.0,
            collision_type: 0,
            bb_l: 0.0,
            bb_b: 0.0,
            bb_r: 0.0,
            bb_t: 0.0,
            geom: Geom::Poly {
                verts: v,
                tverts: vec![0.0; len],
                planes,
                tplanes: vec![Plane { nx: 0.0, ny: 0.0, d: 0.0 }; n],
            },
            code: 2,
            owner: NIL,
        }
    }

    fn update(&mut self, px: f64, py: f64, rotx: f64, roty: f64) {
        match &mut self.geom {
            Geom::Circle { cx, cy, r, tcx, tcy } => {
                // vrotate(c, rot).add(p)
                let x = *cx * rotx - *cy * roty + px;
                let y = *cx * roty + *cy * rotx + py;
                *tcx = x;
                *tcy = y;
                self.bb_l = x - *r;
                self.bb_b = y - *r;
                self.bb_r = x + *r;
                self.bb_t = y + *r;
            }
            Geom::Segment { a, b, n, ta, tb, tn, r } => {
                // SegmentShape.cacheData: vadd(p, vrotate(a, rot)), vrotate(n, rot)
                *ta = [px + (a[0] * rotx - a[1] * roty), py + (a[0] * roty + a[1] * rotx)];
                *tb = [px + (b[0] * rotx - b[1] * roty), py + (b[0] * roty + b[1] * rotx)];
                *tn = [n[0] * rotx - n[1] * roty, n[0] * roty + n[1] * rotx];
                let (l, rr) = if ta[0] < tb[0] { (ta[0], tb[0]) } else { (tb[0], ta[0]) };
                let (bo, t) = if ta[1] < tb[1] { (ta[1], tb[1]) } else { (tb[1], ta[1]) };
                self.bb_l = l - *r;
                self.bb_b = bo - *r;
                self.bb_r = rr + *r;
                self.bb_t = t + *r;
            }
            Geom::Poly { verts, tverts, planes, tplanes } => {
                // transformAxes
                for (src, dst) in planes.iter().zip(tplanes.iter_mut()) {
                    let nx = src.nx * rotx - src.ny * roty;
                    let ny = src.nx * roty + src.ny * rotx;
                    dst.nx = nx;
                    dst.ny = ny;
                    dst.d = px * nx + py * ny + src.d;
                }
                // transformVerts
                let mut l = f64::INFINITY;
                let mut r = f64::NEG_INFINITY;
                let mut b = f64::INFINITY;
                let mut t = f64::NEG_INFINITY;
                let mut i = 0;
                while i < verts.len() {
                    let x = verts[i];
                    let y = verts[i + 1];
                    let vx = px + x * rotx - y * roty;
                    let vy = py + x * roty + y * rotx;
                    tverts[i] = vx;
                    tverts[i + 1] = vy;
                    l = mn(l, vx);
                    r = mx(r, vx);
                    b = mn(b, vy);
                    t = mx(t, vy);
                    i += 2;
                }
                self.bb_l = l;
                self.bb_b = b;
                self.bb_r = r;
                self.bb_t = t;
            }
        }
    }
}

impl Shape {
    /// `nearestPointQuery(p).d`: the distance from p to the shape's surface, negative inside
    /// (CircleShape's and PolyShape's, on the transformed geometry).
    pub fn nearest_distance(&self, px: f64, py: f64) -> f64 {
        match &self.geom {
            Geom::Circle { tcx, tcy, r, .. } => {
                let dx = px - tcx;
                let dy = py - tcy;
                (dx * dx + dy * dy).sqrt() - r
            }
            Geom::Segment { ta, tb, r, .. } => {
                // closestPointOnSegment(p, ta, tb), then the distance less the radius
                let dx = ta[0] - tb[0];
                let dy = ta[1] - tb[1];
                let t = clamp01((dx * (px - tb[0]) + dy * (py - tb[1])) / (dx * dx + dy * dy));
                let cx = tb[0] + dx * t;
                let cy = tb[1] + dy * t;
                let ex = px - cx;
                let ey = py - cy;
                (ex * ex + ey * ey).sqrt() - r
            }
            Geom::Poly { tverts, tplanes, .. } => {
                let n = tverts.len();
                let mut v0x = tverts[n - 2];
                let mut v0y = tverts[n - 1];
                let mut min_dist = f64::INFINITY;
                let mut outside = false;
                for (i, pl) in tplanes.iter().enumerate() {
                    if pl.nx * px + pl.ny * py - pl.d > 0.0 {
                        outside = true;
                    }
                    let v1x = tverts[i * 2];
                    let v1y = tverts[i * 2 + 1];
                    // closestPointOnSegment2(p, v0, v1)
                    let dx = v0x - v1x;
                    let dy = v0y - v1y;
                    let t = mx(0.0, mn((dx * (px - v1x) + dy * (py - v1y)) / (dx * dx + dy * dy), 1.0));
                    let cx = v1x + dx * t;
                    let cy = v1y + dy * t;
                    let ex = px - cx;
                    let ey = py - cy;
                    let dist = (ex * ex + ey * ey).sqrt();
                    if dist < min_dist {
                        min_dist = dist;
                    }
                    v0x = v1x;
                    v0y = v1y;
                }
                if outside {
                    min_dist
                } else {
                    -min_dist
                }
            }
        }
    }

    /// `pointQuery(p)`: whether p lies strictly inside.
    pub fn point_inside(&self, px: f64, py: f64) -> bool {
        self.nearest_distance(px, py) < 0.0
    }
}

fn poly_validate(verts: &[f64]) -> bool {
    let len = verts.len();
    let mut i = 0;
    while i < len {
        let ax = verts[i];
        let ay = verts[i + 1];
        let bx = verts[(i + 2) % len];
        let by = verts[(i + 3) % len];
        let cx = verts[(i + 4) % len];
        let cy = verts[(i + 5) % len];
        if (bx - ax) * (cy - by) - (by - ay) * (cx - bx) > 0.0 {
            return false;
        }
        i += 2;
    }
    true
}

// ---- mass and area helpers (cp.momentFor*, cp.areaFor*, cp.centroidForPoly) ----

pub fn moment_for_circle(m: f64, r1: f64, r2: f64, ox: f64, oy: f64) -> f64 {
    m * (0.5 * (r1 * r1 + r2 * r2) + (ox * ox + oy * oy))
}

pub fn moment_for_segment(m: f64, ax: f64, ay: f64, bx: f64, by: f64) -> f64 {
    let ox = (ax + bx) * 0.5;
    let oy = (ay + by) * 0.5;
    let dx = bx - ax;
    let dy = by - ay;
    m * ((dx * dx + dy * dy) / 12.0 + (ox * ox + oy * oy))
}

pub fn area_for_segment(ax: f64, ay: f64, bx: f64, by: f64, r: f64) -> f64 {
    let dx = ax - bx;
    let dy = ay - by;
    r * (std::f64::consts::PI * r + 2.0 * (dx * dx + dy * dy).sqrt())
}

pub fn moment_for_poly(m: f64, verts: &[f64], ox: f64, oy: f64) -> f64 {
    let mut sum1 = 0.0;
    let mut sum2 = 0.0;
    let len = verts.len();
    let mut i = 0;
    while i < len {
        let v1x = verts[i] + ox;
        let v1y = verts[i + 1] + oy;
        let v2x = verts[(i + 2) % len] + ox;
        let v2y = verts[(i + 3) % len] + oy;
        let a = v2x * v1y - v2y * v1x;
        let b = (v1x * v1x + v1y * v1y) + (v1x * v2x + v1y * v2y) + (v2x * v2x + v2y * v2y);
        sum1 += a * b;
        sum2 += a;
        i += 2;
    }
    (m * sum1) / (6.0 * sum2)
}

pub fn area_for_poly(verts: &[f64]) -> f64 {
    let mut area = 0.0;
    let len = verts.len();
    let mut i = 0;
    while i < len {
        area += verts[i] * verts[(i + 3) % len] - verts[i + 1] * verts[(i + 2) % len];
        i += 2;
    }
    -area / 2.0
}

pub fn centroid_for_poly(verts: &[f64]) -> (f64, f64) {
    let mut sum = 0.0;
    let mut sx = 0.0;
    let mut sy = 0.0;
    let len = verts.len();
    let mut i = 0;
    while i < len {
        let v1x = verts[i];
        let v1y = verts[i + 1];
        let v2x = verts[(i + 2) % len];
        let v2y = verts[(i + 3) % len];
        let cross = v1x * v2y - v1y * v2x;
        sum += cross;
        sx += (v1x + v2x) * cross;
        sy += (v1y + v2y) * cross;
        i += 2;
    }
    let s = 1.0 / (3.0 * sum);
    (sx * s, sy * s)
}

// ---- contacts and arbiters ----

#[derive(Clone, Copy, Debug, Default)]
pub struct Contact {
    px: f64,
    py: f64,
    nx: f64,
    ny: f64,
    dist: f64,
    r1x: f64,
    r1y: f64,
    r2x: f64,
    r2y: f64,
    n_mass: f64,
    t_mass: f64,
    bounce: f64,
    bias: f64,
    jn_acc: f64,
    jt_acc: f64,
    j_bias: f64,
    hash: u64,
}

impl Contact {
    #[inline]
    fn new(px: f64, py: f64, nx: f64, ny: f64, dist: f64, hash: u64) -> Contact {
        Contact { px, py, nx, ny, dist, hash, ..Default::default() }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum ArbState {
    FirstColl,
    Normal,
    Ignore,
    Cached,
}

struct Arbiter {
    e: f64,
    u: f64,
    surface_vrx: f64,
    surface_vry: f64,
    a: usize,
    b: usize,
    body_a: usize,
    body_b: usize,
    contacts: Vec<Contact>,
    has_contacts: bool,
    stamp: u64,
    state: ArbState,
    swapped: bool,
}

/// A collision handler for the collision types (a, b): its begin returns `begin`; `events`
/// records its begin and separate callbacks; `noise` runs the collision-noise begin first.
#[derive(Clone, Copy, Debug)]
pub struct Handler {
    pub a: u32,
    pub b: u32,
    pub begin: bool,
    pub events: bool,
    pub noise: bool,
}

/// A handler callback, with the arbiter's shapes as `getShapes()` orders them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Event {
    Begin(usize, usize),
    Separate(usize, usize),
}

/// noise.js's collision noise: every contact normal rotated by N(0, dir) at begin, and the
/// pair's elasticity redrawn as N(e, el) truncated at 0.
pub struct CollisionNoise {
    pub rng: Rng,
    pub dir: f64,
    pub el: f64,
}

/// The arbiter cache: chipmunk-js's map from pair hash to arbiter, iterated in insertion order
/// (a deleted key re-inserted goes last), as the core's `Map` iterates.
#[derive(Default)]
struct ArbCache {
    index: IdMap<usize>,
    entries: Vec<(u64, usize)>,
    dead: usize,
}

const DEAD: usize = usize::MAX;

impl ArbCache {
    fn get(&self, hash: u64) -> Option<usize> {
        self.index.get(&hash).map(|&k| self.entries[k].1)
    }
    fn insert(&mut self, hash: u64, arb: usize) {
        self.index.insert(hash, self.entries.len());
        self.entries.push((hash, arb));
    }
    fn compact(&mut self) {
        if self.dead * 2 > self.entries.len() + 16 {
            self.entries.retain(|e| e.1 != DEAD);
            self.index.clear();
            for (k, e) in self.entries.iter().enumerate() {
                self.index.insert(e.0, k);
            }
            self.dead = 0;
        }
    }
}

// ---- the bounding-box tree ----

#[derive(Clone, Debug)]
struct TNode {
    l: f64,
    b: f64,
    r: f64,
    t: f64,
    parent: u32,
    ca: u32,
    cb: u32,
    is_leaf: bool,
    // leaves only
    obj: u32,
    stamp: u64,
    pairs: u32,
}

#[derive(Clone, Copy, Debug)]
struct Pair {
    prev_a: u32,
    leaf_a: u32,
    next_a: u32,
    prev_b: u32,
    leaf_b: u32,
    next_b: u32,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum TreeId {
    Static,
    Dynamic,
}

struct Tree {
    root: u32,
    stamp: u64,
    pooled_nodes: u32,
    /// the leaves in ascending shape id (the core's leaf list; `for-in`'s order)
    leaves: Vec<u32>,
}

pub struct Space {
    pub bodies: Vec<Body>,
    /// dynamic bodies in addBody order (indices into `bodies`; 0 is the static body)
    pub active: Vec<usize>,
    pub shapes: Vec<Shape>,
    pub gravity: (f64, f64),
    pub iterations: usize,
    stamp: u64,
    curr_dt: f64,
    collision_slop: f64,
    collision_bias: f64,
    collision_persistence: u64,
    damping: f64,
    shape_id_counter: u64,
    nodes: Vec<TNode>,
    pairs: Vec<Pair>,
    pooled_pairs: u32,
    stat: Tree,
    dynm: Tree,
    arbs: Vec<Arbiter>,
    free_arbs: Vec<usize>,
    cached: ArbCache,
    arbiters: Vec<usize>,
    /// the registered handlers (at most one per pair of types, as addCollisionHandler keeps)
    pub handlers: Vec<Handler>,
    /// the handlers' begin and separate callbacks since the rules last drained them
    pub events: Vec<Event>,
    pub noise: Option<CollisionNoise>,
    scratch: Vec<Contact>,
    pow_cache: Option<(u64, f64)>,
}

pub const STATIC_BODY: usize = 0;

impl Default for Space {
    fn default() -> Self {
        Self::new()
    }
}

impl Space {
    pub fn new() -> Space {
        let mut sb = Body::new(f64::INFINITY, f64::INFINITY);
        sb.is_static = true;
        Space {
            bodies: vec![sb],
            active: Vec::new(),
            shapes: Vec::new(),
            gravity: (0.0, 0.0),
            iterations: 10,
            stamp: 0,
            curr_dt: 0.0,
            collision_slop: 0.1,
            collision_bias: (1.0f64 - 0.1).powf(60.0),
            collision_persistence: 3,
            damping: 1.0,
            shape_id_counter: 0,
            nodes: Vec::new(),
            pairs: Vec::new(),
            pooled_pairs: NIL,
            stat: Tree { root: NIL, stamp: 0, pooled_nodes: NIL, leaves: Vec::new() },
            dynm: Tree { root: NIL, stamp: 0, pooled_nodes: NIL, leaves: Vec::new() },
            arbs: Vec::new(),
            free_arbs: Vec::new(),
            cached: ArbCache::default(),
            arbiters: Vec::new(),
            handlers: Vec::new(),
            events: Vec::new(),
            noise: None,
            scratch: Vec::new(),
            pow_cache: None,
        }
    }

    /// `new cp.Shape(...)` takes the next id (the core resets the counter for every space).
    pub fn take_id(&mut self, shape: &mut Shape) {
        shape.hashid = self.shape_id_counter;
        self.shape_id_counter += 1;
    }

    pub fn new_body(&mut self, m: f64, i: f64) -> usize {
        self.bodies.push(Body::new(m, i));
        self.bodies.len() - 1
    }

    pub fn add_body(&mut self, body: usize) {
        self.active.push(body);
    }

    pub fn add_shape(&mut self, shape: Shape) -> usize {
        let idx = self.shapes.len();
        let body = &self.bodies[shape.body];
        let (px, py, rx, ry, is_static) = (body.px, body.py, body.rotx, body.roty, body.is_static);
        self.shapes.push(shape);
        self.shapes[idx].update(px, py, rx, ry);
        let tree = if is_static { TreeId::Static } else { TreeId::Dynamic };
        self.insert(tree, idx as u32);
        idx
    }

    fn tree(&mut self, t: TreeId) -> &mut Tree {
        match t {
            TreeId::Static => &mut self.stat,
            TreeId::Dynamic => &mut self.dynm,
        }
    }

    // ---- tree stamps: the static tree reads the dynamic tree's stamp when it is non-zero ----
    fn get_stamp(&self, t: TreeId) -> u64 {
        match t {
            TreeId::Dynamic => self.dynm.stamp,
            TreeId::Static => {
                if self.dynm.stamp != 0 {
                    self.dynm.stamp
                } else {
                    self.stat.stamp
                }
            }
        }
    }

    fn increment_stamp(&mut self, t: TreeId) {
        match t {
            TreeId::Dynamic => self.dynm.stamp += 1,
            TreeId::Static => {
                if self.dynm.stamp != 0 {
                    self.dynm.stamp += 1
                } else {
                    self.stat.stamp += 1
                }
            }
        }
    }

    // ---- nodes and pairs (pooled LIFO, as chipmunk-js pools them) ----
    fn make_node(&mut self, t: TreeId, a: u32, b: u32) -> u32 {
        let (na, nb) = (&self.nodes[a as usize], &self.nodes[b as usize]);
        let node = TNode {
            l: mn(na.l, nb.l),
            b: mn(na.b, nb.b),
            r: mx(na.r, nb.r),
            t: mx(na.t, nb.t),
            parent: NIL,
            ca: a,
            cb: b,
            is_leaf: false,
            obj: NIL,
            stamp: 0,
            pairs: NIL,
        };
        let pooled = self.tree(t).pooled_nodes;
        let idx = if pooled != NIL {
            self.tree(t).pooled_nodes = self.nodes[pooled as usize].parent;
            self.nodes[pooled as usize] = node;
            pooled
        } else {
            self.nodes.push(node);
            (self.nodes.len() - 1) as u32
        };
        self.nodes[a as usize].parent = idx;
        self.nodes[b as usize].parent = idx;
        idx
    }

    fn recycle_node(&mut self, t: TreeId, n: u32) {
        if self.nodes[n as usize].is_leaf {
            return; // chipmunk-js does not recycle leaves
        }
        let head = self.tree(t).pooled_nodes;
        self.nodes[n as usize].parent = head;
        self.tree(t).pooled_nodes = n;
    }

    fn make_pair(&mut self, leaf_a: u32, next_a: u32, leaf_b: u32, next_b: u32) -> u32 {
        let p = Pair { prev_a: NIL, leaf_a, next_a, prev_b: NIL, leaf_b, next_b };
        let pooled = self.pooled_pairs;
        if pooled != NIL {
            self.pooled_pairs = self.pairs[pooled as usize].prev_a;
            self.pairs[pooled as usize] = p;
            pooled
        } else {
            self.pairs.push(p);
            (self.pairs.len() - 1) as u32
        }
    }

    fn recycle_pair(&mut self, p: u32) {
        self.pairs[p as usize].prev_a = self.pooled_pairs;
        self.pooled_pairs = p;
    }

    fn unlink_thread(&mut self, prev: u32, leaf: u32, next: u32) {
        if next != NIL {
            let n = &mut self.pairs[next as usize];
            if n.leaf_a == leaf {
                n.prev_a = prev;
            } else {
                n.prev_b = prev;
            }
        }
        if prev != NIL {
            let p = &mut self.pairs[prev as usize];
            if p.leaf_a == leaf {
                p.next_a = next;
            } else {
                p.next_b = next;
            }
        } else {
            self.nodes[leaf as usize].pairs = next;
        }
    }

    fn clear_pairs(&mut self, leaf: u32) {
        let mut pair = self.nodes[leaf as usize].pairs;
        self.nodes[leaf as usize].pairs = NIL;
        while pair != NIL {
            let p = self.pairs[pair as usize];
            let next;
            if p.leaf_a == leaf {
                next = p.next_a;
                self.unlink_thread(p.prev_b, p.leaf_b, p.next_b);
            } else {
                next = p.next_b;
                self.unlink_thread(p.prev_a, p.leaf_a, p.next_a);
            }
            self.recycle_pair(pair);
            pair = next;
        }
    }

    fn pair_insert(&mut self, a: u32, b: u32) {
        let next_a = self.nodes[a as usize].pairs;
        let next_b = self.nodes[b as usize].pairs;
        let pair = self.make_pair(a, next_a, b, next_b);
        self.nodes[a as usize].pairs = pair;
        self.nodes[b as usize].pairs = pair;
        if next_a != NIL {
            let n = &mut self.pairs[next_a as usize];
            if n.leaf_a == a {
                n.prev_a = pair;
            } else {
                n.prev_b = pair;
            }
        }
        if next_b != NIL {
            let n = &mut self.pairs[next_b as usize];
            if n.leaf_a == b {
                n.prev_a = pair;
            } else {
                n.prev_b = pair;
            }
        }
    }

    // ---- subtrees ----
    fn bb_area(&self, n: u32) -> f64 {
        let n = &self.nodes[n as usize];
        (n.r - n.l) * (n.t - n.b)
    }

    fn merged_area(&self, a: u32, b: u32) -> f64 {
        let (a, b) = (&self.nodes[a as usize], &self.nodes[b as usize]);
        (mx(a.r, b.r) - mn(a.l, b.l)) * (mx(a.t, b.t) - mn(a.b, b.b))
    }

    fn proximity(&self, a: u32, b: u32) -> f64 {
        let (a, b) = (&self.nodes[a as usize], &self.nodes[b as usize]);
        (a.l + a.r - b.l - b.r).abs() + (a.b + a.t - b.b - b.t).abs()
    }

    fn subtree_insert(&mut self, t: TreeId, subtree: u32, leaf: u32) -> u32 {
        if subtree == NIL {
            return leaf;
        }
        if self.nodes[subtree as usize].is_leaf {
            return self.make_node(t, leaf, subtree);
        }
        let (sa, sb) = (self.nodes[subtree as usize].ca, self.nodes[subtree as usize].cb);
        let mut cost_a = self.bb_area(sb) + self.merged_area(sa, leaf);
        let mut cost_b = self.bb_area(sa) + self.merged_area(sb, leaf);
        if cost_a == cost_b {
            cost_a = self.proximity(sa, leaf);
            cost_b = self.proximity(sb, leaf);
        }
        if cost_b < cost_a {
            let nb = self.subtree_insert(t, sb, leaf);
            self.nodes[subtree as usize].cb = nb;
            self.nodes[nb as usize].parent = subtree;
        } else {
            let na = self.subtree_insert(t, sa, leaf);
            self.nodes[subtree as usize].ca = na;
            self.nodes[na as usize].parent = subtree;
        }
        let (ll, lb, lr, lt) = {
            let l = &self.nodes[leaf as usize];
            (l.l, l.b, l.r, l.t)
        };
        let s = &mut self.nodes[subtree as usize];
        s.l = mn(s.l, ll);
        s.b = mn(s.b, lb);
        s.r = mx(s.r, lr);
        s.t = mx(s.t, lt);
        subtree
    }

    fn other_child(&self, node: u32, child: u32) -> u32 {
        let n = &self.nodes[node as usize];
        if n.ca == child {
            n.cb
        } else {
            n.ca
        }
    }

    fn replace_child(&mut self, t: TreeId, node: u32, child: u32, value: u32) {
        if self.nodes[node as usize].ca == child {
            let old = self.nodes[node as usize].ca;
            self.recycle_node(t, old);
            self.nodes[node as usize].ca = value;
        } else {
            let old = self.nodes[node as usize].cb;
            self.recycle_node(t, old);
            self.nodes[node as usize].cb = value;
        }
        self.nodes[value as usize].parent = node;
        let mut n = node;
        while n != NIL {
            let (a, b) = (self.nodes[n as usize].ca, self.nodes[n as usize].cb);
            let (a, b) = (&self.nodes[a as usize], &self.nodes[b as usize]);
            let (l, bo, r, tp) = (mn(a.l, b.l), mn(a.b, b.b), mx(a.r, b.r), mx(a.t, b.t));
            let nn = &mut self.nodes[n as usize];
            nn.l = l;
            nn.b = bo;
            nn.r = r;
            nn.t = tp;
            n = nn.parent;
        }
    }

    fn subtree_remove(&mut self, t: TreeId, subtree: u32, leaf: u32) -> u32 {
        if leaf == subtree {
            return NIL;
        }
        let parent = self.nodes[leaf as usize].parent;
        if parent == subtree {
            let other = self.other_child(subtree, leaf);
            self.nodes[other as usize].parent = self.nodes[subtree as usize].parent;
            self.recycle_node(t, subtree);
            other
        } else {
            let pp = self.nodes[parent as usize].parent;
            let other = self.other_child(parent, leaf);
            self.replace_child(t, pp, parent, other);
            subtree
        }
    }

    #[inline]
    fn intersects(&self, a: u32, b: u32) -> bool {
        let (a, b) = (&self.nodes[a as usize], &self.nodes[b as usize]);
        a.l <= b.r && b.l <= a.r && a.b <= b.t && b.b <= a.t
    }

    /// markLeafQuery on `node` (of either tree) for `leaf`; `func` collides the shapes.
    fn mark_leaf_query(&mut self, node: u32, leaf: u32, left: bool, func: bool) {
        if !self.intersects(leaf, node) {
            return;
        }
        if self.nodes[node as usize].is_leaf {
            if left {
                self.pair_insert(leaf, node);
            } else {
                if self.nodes[node as usize].stamp < self.nodes[leaf as usize].stamp {
                    self.pair_insert(node, leaf);
                }
                if func {
                    let (a, b) = (self.nodes[leaf as usize].obj, self.nodes[node as usize].obj);
                    self.collide(a as usize, b as usize);
                }
            }
        } else {
            let (a, b) = (self.nodes[node as usize].ca, self.nodes[node as usize].cb);
            self.mark_leaf_query(a, leaf, left, func);
            self.mark_leaf_query(b, leaf, left, func);
        }
    }

    /// markSubtree of the dynamic tree (`tree` is always the dynamic tree here).
    fn mark_subtree(&mut self, node: u32, static_root: u32, func: bool) {
        if !self.nodes[node as usize].is_leaf {
            let (a, b) = (self.nodes[node as usize].ca, self.nodes[node as usize].cb);
            self.mark_subtree(a, static_root, func);
            self.mark_subtree(b, static_root, func);
            return;
        }
        let leaf = node;
        if self.nodes[leaf as usize].stamp == self.get_stamp(TreeId::Dynamic) {
            if static_root != NIL {
                self.mark_leaf_query(static_root, leaf, false, func);
            }
            let mut n = leaf;
            loop {
                let parent = self.nodes[n as usize].parent;
                if parent == NIL {
                    break;
                }
                if n == self.nodes[parent as usize].ca {
                    let other = self.nodes[parent as usize].cb;
                    self.mark_leaf_query(other, leaf, true, func);
                } else {
                    let other = self.nodes[parent as usize].ca;
                    self.mark_leaf_query(other, leaf, false, func);
                }
                n = parent;
            }
        } else {
            let mut pair = self.nodes[leaf as usize].pairs;
            while pair != NIL {
                let p = self.pairs[pair as usize];
                if leaf == p.leaf_b {
                    if func {
                        let (a, b) = (self.nodes[p.leaf_a as usize].obj, self.nodes[leaf as usize].obj);
                        self.collide(a as usize, b as usize);
                    }
                    // the callback never touches the pair lists
                    pair = self.pairs[pair as usize].next_b;
                } else {
                    pair = p.next_a;
                }
            }
        }
    }

    fn leaf_bb_from_shape(&mut self, leaf: u32) {
        let s = &self.shapes[self.nodes[leaf as usize].obj as usize];
        let (l, b, r, t) = (s.bb_l, s.bb_b, s.bb_r, s.bb_t);
        let n = &mut self.nodes[leaf as usize];
        n.l = l;
        n.b = b;
        n.r = r;
        n.t = t;
    }

    fn insert(&mut self, t: TreeId, obj: u32) {
        let leaf = TNode {
            l: 0.0,
            b: 0.0,
            r: 0.0,
            t: 0.0,
            parent: NIL,
            ca: NIL,
            cb: NIL,
            is_leaf: true,
            obj,
            stamp: 1,
            pairs: NIL,
        };
        self.nodes.push(leaf);
        let leaf = (self.nodes.len() - 1) as u32;
        self.leaf_bb_from_shape(leaf);
        // shapes are added in ascending id, so pushing keeps the list sorted
        self.tree(t).leaves.push(leaf);
        let root = self.tree(t).root;
        let root = self.subtree_insert(t, root, leaf);
        self.tree(t).root = root;
        self.nodes[leaf as usize].stamp = self.get_stamp(t);
        // addPairs
        match t {
            TreeId::Static => {
                let droot = self.dynm.root;
                if droot != NIL {
                    self.mark_leaf_query(droot, leaf, true, false);
                }
            }
            TreeId::Dynamic => {
                let sroot = self.stat.root;
                self.mark_subtree(leaf, sroot, false);
            }
        }
        self.increment_stamp(t);
    }

    fn leaf_update(&mut self, leaf: u32) {
        let root = self.dynm.root;
        let contains = {
            let n = &self.nodes[leaf as usize];
            let s = &self.shapes[n.obj as usize];
            n.l <= s.bb_l && n.r >= s.bb_r && n.b <= s.bb_b && n.t >= s.bb_t
        };
        if !contains {
            self.leaf_bb_from_shape(leaf);
            let root = self.subtree_remove(TreeId::Dynamic, root, leaf);
            let root = self.subtree_insert(TreeId::Dynamic, root, leaf);
            self.dynm.root = root;
            self.clear_pairs(leaf);
            self.nodes[leaf as usize].stamp = self.get_stamp(TreeId::Dynamic);
        }
    }

    fn reindex_query(&mut self) {
        if self.dynm.root == NIL {
            return;
        }
        for k in 0..self.dynm.leaves.len() {
            let leaf = self.dynm.leaves[k];
            self.leaf_update(leaf);
        }
        let sroot = self.stat.root;
        let root = self.dynm.root;
        self.mark_subtree(root, sroot, true);
        // (with a static tree but no static root chipmunk-js would collideStatic: never here)
        assert!(sroot != NIL, "a level without static shapes is not ported");
        self.increment_stamp(TreeId::Dynamic);
    }

    // ---- narrow phase ----
    fn collide(&mut self, a: usize, b: usize) {
        {
            let (sa, sb) = (&self.shapes[a], &self.shapes[b]);
            if !(sa.bb_l <= sb.bb_r && sb.bb_l <= sa.bb_r && sa.bb_b <= sb.bb_t && sb.bb_b <= sa.bb_t)
                || sa.body == sb.body
            {
                return;
            }
        }
        let handler = self.lookup_handler(self.shapes[a].collision_type, self.shapes[b].collision_type);
        let sensor = self.shapes[a].sensor || self.shapes[b].sensor;
        if sensor && handler.is_none() {
            return; // sensors never collide under the default handler
        }
        let (a, b) = if self.shapes[a].code > self.shapes[b].code { (b, a) } else { (a, b) };
        let mut contacts = std::mem::take(&mut self.scratch);
        contacts.clear();
        collide_shapes(&self.shapes[a], &self.shapes[b], &mut contacts);
        if contacts.is_empty() {
            self.scratch = contacts;
            return;
        }
        let hash = hash_pair(self.shapes[a].hashid, self.shapes[b].hashid);
        let idx = match self.cached.get(hash) {
            Some(i) => i,
            None => {
                let arb = Arbiter {
                    e: 0.0,
                    u: 0.0,
                    surface_vrx: 0.0,
                    surface_vry: 0.0,
                    a,
                    b,
                    body_a: self.shapes[a].body,
                    body_b: self.shapes[b].body,
                    contacts: Vec::new(),
                    has_contacts: false,
                    stamp: 0,
                    state: ArbState::FirstColl,
                    swapped: false,
                };
                let i = if let Some(i) = self.free_arbs.pop() {
                    self.arbs[i] = arb;
                    i
                } else {
                    self.arbs.push(arb);
                    self.arbs.len() - 1
                };
                self.cached.insert(hash, i);
                i
            }
        };
        // Arbiter.update
        let (sa, sb) = (&self.shapes[a], &self.shapes[b]);
        let arb = &mut self.arbs[idx];
        if arb.has_contacts {
            for old in arb.contacts.iter() {
                for new in contacts.iter_mut() {
                    if new.hash == old.hash {
                        new.jn_acc = old.jn_acc;
                        new.jt_acc = old.jt_acc;
                    }
                }
            }
        }
        std::mem::swap(&mut arb.contacts, &mut contacts);
        arb.has_contacts = true;
        arb.e = sa.e * sb.e;
        arb.u = sa.u * sb.u;
        // surface velocities are zero vectors: vsub(a.surface_v, b.surface_v)
        #[allow(clippy::eq_op)]
        {
            arb.surface_vrx = 0.0 - 0.0;
            arb.surface_vry = 0.0 - 0.0;
        }
        // the default handler's collision types are 0 and 0
        arb.swapped = sa.collision_type != handler.map_or(0, |h| h.a);
        arb.a = a;
        arb.body_a = sa.body;
        arb.b = b;
        arb.body_b = sb.body;
        if arb.state == ArbState::Cached {
            arb.state = ArbState::FirstColl;
        }
        self.scratch = contacts;
        if self.arbs[idx].state == ArbState::FirstColl {
            let accept = match handler {
                None => true,
                Some(h) => self.call_begin(h, idx),
            };
            if !accept {
                self.arbs[idx].state = ArbState::Ignore; // ignored until separation
            }
        }
        // every preSolve here accepts; sensors are processed but never solved
        let arb = &mut self.arbs[idx];
        if arb.state != ArbState::Ignore && !sensor {
            self.arbiters.push(idx);
        } else {
            arb.has_contacts = false;
            if arb.state != ArbState::Ignore {
                arb.state = ArbState::Normal;
            }
        }
        arb.stamp = self.stamp;
    }

    /// `lookupHandler(a, b)`: the handler registered for the pair of types (None: the default).
    fn lookup_handler(&self, a: u32, b: u32) -> Option<Handler> {
        let key = hash_pair(a as u64, b as u64);
        self.handlers.iter().find(|h| hash_pair(h.a as u64, h.b as u64) == key).copied()
    }

    /// `addCollisionHandler`: replaces the handler of the same pair of types.
    pub fn add_handler(&mut self, h: Handler) {
        let key = hash_pair(h.a as u64, h.b as u64);
        self.handlers.retain(|o| hash_pair(o.a as u64, o.b as u64) != key);
        self.handlers.push(h);
    }

    fn shapes_of(&self, arb: usize) -> (usize, usize) {
        let arb = &self.arbs[arb];
        if arb.swapped {
            (arb.b, arb.a)
        } else {
            (arb.a, arb.b)
        }
    }

    /// A handler's begin: the collision noise first (noise.js), then the rules' callback.
    fn call_begin(&mut self, h: Handler, idx: usize) -> bool {
        if h.noise {
            if let Some(noise) = self.noise.as_mut() {
                let arb = &mut self.arbs[idx];
                if noise.dir > 0.0 {
                    for c in arb.contacts.iter_mut() {
                        let angle = noise.rng.normal(0.0, noise.dir);
                        let co = trig::cos(angle);
                        let si = trig::sin(angle);
                        let (nx, ny) = (c.nx, c.ny);
                        c.nx = nx * co - ny * si;
                        c.ny = nx * si + ny * co;
                    }
                }
                if noise.el > 0.0 {
                    arb.e = noise.rng.trunc_normal_above(arb.e, noise.el, 0.0);
                }
            }
        }
        if h.events {
            let (a, b) = self.shapes_of(idx);
            self.events.push(Event::Begin(a, b));
        }
        h.begin
    }

    /// `Body.setMass` (the body is awake: the core never sleeps).
    pub fn set_mass(&mut self, body: usize, m: f64) {
        self.bodies[body].m = m;
        self.bodies[body].m_inv = 1.0 / m;
    }

    fn pow_bias(&mut self, dt: f64) -> f64 {
        // Math.pow in V8 and the platform's pow agree on the values the game reaches (dt = 0.01
        // is checked by the tests); cached per dt.
        match self.pow_cache {
            Some((bits, v)) if bits == dt.to_bits() => v,
            _ => {
                let v = self.collision_bias.powf(dt);
                self.pow_cache = Some((dt.to_bits(), v));
                v
            }
        }
    }

    pub fn step(&mut self, dt: f64) {
        if dt == 0.0 {
            return;
        }
        self.stamp += 1;
        let prev_dt = self.curr_dt;
        self.curr_dt = dt;
        for k in 0..self.arbiters.len() {
            let i = self.arbiters[k];
            self.arbs[i].state = ArbState::Normal;
        }
        self.arbiters.clear();

        for k in 0..self.active.len() {
            let bi = self.active[k];
            self.bodies[bi].position_func(dt);
        }
        // activeShapes.each(updateFunc)
        for k in 0..self.dynm.leaves.len() {
            let leaf = self.dynm.leaves[k];
            let si = self.nodes[leaf as usize].obj as usize;
            let b = &self.bodies[self.shapes[si].body];
            let (px, py, rx, ry) = (b.px, b.py, b.rotx, b.roty);
            self.shapes[si].update(px, py, rx, ry);
        }
        self.reindex_query();

        // arbiterSetFilter over the cache, in its insertion order (the separate callbacks')
        let stamp = self.stamp;
        let persistence = self.collision_persistence;
        for k in 0..self.cached.entries.len() {
            let (hash, i) = self.cached.entries[k];
            if i == DEAD {
                continue;
            }
            let arb = &self.arbs[i];
            if self.bodies[arb.body_a].is_static && self.bodies[arb.body_b].is_static {
                continue;
            }
            let ticks = stamp - arb.stamp;
            if ticks >= 1 && arb.state != ArbState::Cached {
                // callSeparate looks the handler up again from the shapes' types
                let (ta, tb) = (self.shapes[arb.a].collision_type, self.shapes[arb.b].collision_type);
                if let Some(h) = self.lookup_handler(ta, tb) {
                    if h.events {
                        let (a, b) = self.shapes_of(i);
                        self.events.push(Event::Separate(a, b));
                    }
                }
                self.arbs[i].state = ArbState::Cached;
            }
            if ticks >= persistence {
                self.arbs[i].has_contacts = false;
                self.free_arbs.push(i);
                self.cached.index.remove(&hash);
                self.cached.entries[k].1 = DEAD;
                self.cached.dead += 1;
            }
        }
        self.cached.compact();

        let slop = self.collision_slop;
        let bias_coef = 1.0 - self.pow_bias(dt);
        for k in 0..self.arbiters.len() {
            let i = self.arbiters[k];
            self.pre_step(i, dt, slop, bias_coef);
        }

        let damping = if self.damping == 1.0 { 1.0 } else { self.damping.powf(dt) };
        let (gx, gy) = self.gravity;
        for k in 0..self.active.len() {
            let bi = self.active[k];
            self.bodies[bi].velocity_func(gx, gy, damping, dt);
        }

        let dt_coef = if prev_dt == 0.0 { 0.0 } else { dt / prev_dt };
        for k in 0..self.arbiters.len() {
            let i = self.arbiters[k];
            self.apply_cached_impulse(i, dt_coef);
        }
        for _ in 0..self.iterations {
            for k in 0..self.arbiters.len() {
                let i = self.arbiters[k];
                self.apply_impulse(i);
            }
        }
    }

    fn two_bodies(&mut self, a: usize, b: usize) -> (&mut Body, &mut Body) {
        assert!(a != b);
        if a < b {
            let (x, y) = self.bodies.split_at_mut(b);
            (&mut x[a], &mut y[0])
        } else {
            let (x, y) = self.bodies.split_at_mut(a);
            (&mut y[0], &mut x[b])
        }
    }

    fn pre_step(&mut self, i: usize, dt: f64, slop: f64, bias: f64) {
        let (ba, bb) = (self.arbs[i].body_a, self.arbs[i].body_b);
        let arb_e = self.arbs[i].e;
        let mut contacts = std::mem::take(&mut self.arbs[i].contacts);
        {
            let (a, b) = self.two_bodies(ba, bb);
            for con in contacts.iter_mut() {
                con.r1x = con.px - a.px;
                con.r1y = con.py - a.py;
                con.r2x = con.px - b.px;
                con.r2y = con.py - b.py;
                con.n_mass = 1.0 / k_scalar(a, b, con.r1x, con.r1y, con.r2x, con.r2y, con.nx, con.ny);
                con.t_mass = 1.0 / k_scalar(a, b, con.r1x, con.r1y, con.r2x, con.r2y, -con.ny, con.nx);
                con.bias = -bias * mn(0.0, con.dist + slop) / dt;
                con.j_bias = 0.0;
                // normal_relative_velocity
                let v1x = a.vx + (-con.r1y) * a.w;
                let v1y = a.vy + (con.r1x) * a.w;
                let v2x = b.vx + (-con.r2y) * b.w;
                let v2y = b.vy + (con.r2x) * b.w;
                con.bounce = ((v2x - v1x) * con.nx + (v2y - v1y) * con.ny) * arb_e;
            }
        }
        self.arbs[i].contacts = contacts;
    }

    fn apply_cached_impulse(&mut self, i: usize, dt_coef: f64) {
        if self.arbs[i].state == ArbState::FirstColl {
            return;
        }
        let (ba, bb) = (self.arbs[i].body_a, self.arbs[i].body_b);
        let contacts = std::mem::take(&mut self.arbs[i].contacts);
        {
            let (a, b) = self.two_bodies(ba, bb);
            for con in contacts.iter() {
                let nx = con.nx;
                let ny = con.ny;
                let jx = nx * con.jn_acc - ny * con.jt_acc;
                let jy = nx * con.jt_acc + ny * con.jn_acc;
                apply_impulses(a, b, con.r1x, con.r1y, con.r2x, con.r2y, jx * dt_coef, jy * dt_coef);
            }
        }
        self.arbs[i].contacts = contacts;
    }

    fn apply_impulse(&mut self, i: usize) {
        let (ba, bb) = (self.arbs[i].body_a, self.arbs[i].body_b);
        let (svx, svy, friction) = (self.arbs[i].surface_vrx, self.arbs[i].surface_vry, self.arbs[i].u);
        let mut contacts = std::mem::take(&mut self.arbs[i].contacts);
        {
            let (a, b) = self.two_bodies(ba, bb);
            for con in contacts.iter_mut() {
                let n_mass = con.n_mass;
                let (nx, ny) = (con.nx, con.ny);
                let (r1x, r1y, r2x, r2y) = (con.r1x, con.r1y, con.r2x, con.r2y);
                let vrx = b.vx - r2y * b.w - (a.vx - r1y * a.w);
                let vry = b.vy + r2x * b.w - (a.vy + r1x * a.w);
                let vbn = nx * (b.v_biasx - r2y * b.w_bias - a.v_biasx + r1y * a.w_bias)
                    + ny * (r2x * b.w_bias + b.v_biasy - r1x * a.w_bias - a.v_biasy);
                let vrn = vrx * nx + vry * ny;
                let vrt = (vrx + svx) * (-ny) + (vry + svy) * nx;
                let jbn = (con.bias - vbn) * n_mass;
                let jbn_old = con.j_bias;
                con.j_bias = mx(jbn_old + jbn, 0.0);
                let jn = -(con.bounce + vrn) * n_mass;
                let jn_old = con.jn_acc;
                con.jn_acc = mx(jn_old + jn, 0.0);
                let jt_max = friction * con.jn_acc;
                let jt = -vrt * con.t_mass;
                let jt_old = con.jt_acc;
                con.jt_acc = clamp(jt_old + jt, -jt_max, jt_max);
                let bias_x = nx * (con.j_bias - jbn_old);
                let bias_y = ny * (con.j_bias - jbn_old);
                apply_bias_impulse(a, -bias_x, -bias_y, r1x, r1y);
                apply_bias_impulse(b, bias_x, bias_y, r2x, r2y);
                let rot_x = con.jn_acc - jn_old;
                let rot_y = con.jt_acc - jt_old;
                apply_impulses(a, b, r1x, r1y, r2x, r2y, nx * rot_x - ny * rot_y, nx * rot_y + ny * rot_x);
            }
        }
        self.arbs[i].contacts = contacts;
    }
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn k_scalar(a: &Body, b: &Body, r1x: f64, r1y: f64, r2x: f64, r2y: f64, nx: f64, ny: f64) -> f64 {
    let rcn1 = r1x * ny - r1y * nx;
    let ka = a.m_inv + a.i_inv * rcn1 * rcn1;
    let rcn2 = r2x * ny - r2y * nx;
    let kb = b.m_inv + b.i_inv * rcn2 * rcn2;
    ka + kb
}

#[inline(always)]
fn apply_impulse(body: &mut Body, jx: f64, jy: f64, rx: f64, ry: f64) {
    body.vx += jx * body.m_inv;
    body.vy += jy * body.m_inv;
    body.w += body.i_inv * (rx * jy - ry * jx);
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn apply_impulses(a: &mut Body, b: &mut Body, r1x: f64, r1y: f64, r2x: f64, r2y: f64, jx: f64, jy: f64) {
    apply_impulse(a, -jx, -jy, r1x, r1y);
    apply_impulse(b, jx, jy, r2x, r2y);
}

#[inline(always)]
fn apply_bias_impulse(body: &mut Body, jx: f64, jy: f64, rx: f64, ry: f64) {
    body.v_biasx += jx * body.m_inv;
    body.v_biasy += jy * body.m_inv;
    body.w_bias += body.i_inv * (rx * jy - ry * jx);
}

// ---- collision functions (circle2circle, circle2segment, circle2poly, seg2poly, poly2poly;
// seg2seg finds nothing in chipmunk-js 6.1.1) ----

fn circle2circle_query(p1x: f64, p1y: f64, p2x: f64, p2y: f64, r1: f64, r2: f64) -> Option<Contact> {
    let mindist = r1 + r2;
    let dx = p2x - p1x;
    let dy = p2y - p1y;
    let distsq = dx * dx + dy * dy;
    if distsq >= mindist * mindist {
        return None;
    }
    let dist = distsq.sqrt();
    let s = 0.5 + (r1 - 0.5 * mindist) / (if dist != 0.0 { dist } else { f64::INFINITY });
    let (nx, ny) = if dist != 0.0 {
        let inv = 1.0 / dist;
        (dx * inv, dy * inv)
    } else {
        (1.0, 0.0)
    };
    Some(Contact::new(p1x + dx * s, p1y + dy * s, nx, ny, dist - mindist, 0))
}

fn collide_shapes(a: &Shape, b: &Shape, out: &mut Vec<Contact>) {
    match (&a.geom, &b.geom) {
        (Geom::Circle { tcx: ax, tcy: ay, r: ar, .. }, Geom::Circle { tcx: bx, tcy: by, r: br, .. }) => {
            if let Some(c) = circle2circle_query(*ax, *ay, *bx, *by, *ar, *br) {
                out.push(c);
            }
        }
        (Geom::Circle { tcx, tcy, r, .. }, Geom::Poly { tverts, tplanes, .. }) => {
            circle2poly(*tcx, *tcy, *r, tverts, tplanes, out)
        }
        (Geom::Circle { tcx, tcy, r, .. }, Geom::Segment { ta, tb, r: sr, .. }) => {
            circle2segment(*tcx, *tcy, *r, ta, tb, *sr, out)
        }
        (Geom::Segment { .. }, Geom::Segment { .. }) => {} // seg2seg: NONE
        (Geom::Segment { ta, tb, tn, r, .. }, Geom::Poly { tverts, tplanes, .. }) => {
            seg2poly(a.hashid, ta, tb, tn, *r, b.hashid, tverts, tplanes, out)
        }
        (Geom::Poly { .. }, Geom::Poly { .. }) => poly2poly(a, b, out),
        _ => unreachable!("shapes are sorted by collision code"),
    }
}

// chipmunk-js's circle2segment. The end-cap test against the tangents never rejects: a
// segment's tangents are vzero (no neighbours are set), and vdot(n, vzero) < 0 is false.
fn circle2segment(cx: f64, cy: f64, cr: f64, ta: &[f64; 2], tb: &[f64; 2], sr: f64, out: &mut Vec<Contact>) {
    let dx = tb[0] - ta[0];
    let dy = tb[1] - ta[1];
    let closest_t = clamp01((dx * (cx - ta[0]) + dy * (cy - ta[1])) / (dx * dx + dy * dy));
    let px = ta[0] + dx * closest_t;
    let py = ta[1] + dy * closest_t;
    if let Some(c) = circle2circle_query(cx, cy, px, py, cr, sr) {
        out.push(c);
    }
}

// chipmunk-js's seg2poly (with segValueOnAxis and findPointsBehindSeg), the segment first.
#[allow(clippy::too_many_arguments)]
fn seg2poly(
    seg_hash: u64,
    ta: &[f64; 2],
    tb: &[f64; 2],
    tn: &[f64; 2],
    r: f64,
    poly_hash: u64,
    verts: &[f64],
    planes: &[Plane],
    out: &mut Vec<Contact>,
) {
    let seg_d = tn[0] * ta[0] + tn[1] * ta[1];
    let min_norm = value_on_axis(verts, tn[0], tn[1], seg_d) - r;
    let min_neg = value_on_axis(verts, -tn[0], -tn[1], -seg_d) - r;
    if min_neg > 0.0 || min_norm > 0.0 {
        return;
    }
    // segValueOnAxis(seg, n, d): min(n.ta - r, n.tb - r) - d
    let seg_value = |p: &Plane| mn(p.nx * ta[0] + p.ny * ta[1] - r, p.nx * tb[0] + p.ny * tb[1] - r) - p.d;
    let mut mini = 0usize;
    let mut poly_min = seg_value(&planes[0]);
    if poly_min > 0.0 {
        return;
    }
    for (i, p) in planes.iter().enumerate() {
        let dist = seg_value(p);
        if dist > 0.0 {
            return;
        } else if dist > poly_min {
            poly_min = dist;
            mini = i;
        }
    }
    let (pnx, pny) = (-planes[mini].nx, -planes[mini].ny);
    let (vax, vay) = (ta[0] + pnx * r, ta[1] + pny * r);
    let (vbx, vby) = (tb[0] + pnx * r, tb[1] + pny * r);
    if contains_vert(planes, vax, vay) {
        out.push(Contact::new(vax, vay, pnx, pny, poly_min, hash_pair(seg_hash, 0)));
    }
    if contains_vert(planes, vbx, vby) {
        out.push(Contact::new(vbx, vby, pnx, pny, poly_min, hash_pair(seg_hash, 1)));
    }
    if min_norm >= poly_min || min_neg >= poly_min {
        let (p_dist, coef) = if min_norm > min_neg { (min_norm, 1.0) } else { (min_neg, -1.0) };
        // findPointsBehindSeg (hashes with the flat vertex index, as chipmunk-js has it)
        let dta = tn[0] * ta[1] - tn[1] * ta[0];
        let dtb = tn[0] * tb[1] - tn[1] * tb[0];
        let (nx, ny) = (tn[0] * coef, tn[1] * coef);
        let mut i = 0;
        while i < verts.len() {
            let (vx, vy) = (verts[i], verts[i + 1]);
            if vx * nx + vy * ny < (tn[0] * ta[0] + tn[1] * ta[1]) * coef + r {
                let dt = tn[0] * vy - tn[1] * vx;
                if dta >= dt && dt >= dtb {
                    out.push(Contact::new(vx, vy, nx, ny, p_dist, hash_pair(poly_hash, i as u64)));
                }
            }
            i += 2;
        }
    }
    if out.is_empty() {
        // the end points against the closest edge's vertices
        let len = verts.len();
        let mini2 = mini * 2;
        let (pax, pay) = (verts[mini2], verts[mini2 + 1]);
        let (pbx, pby) = (verts[(mini2 + 2) % len], verts[(mini2 + 3) % len]);
        for (qx, qy) in [(pax, pay), (pbx, pby)] {
            for e in [ta, tb] {
                if let Some(c) = circle2circle_query(e[0], e[1], qx, qy, r, 0.0) {
                    out.push(c);
                    return;
                }
            }
        }
    }
}

fn circle2poly(tcx: f64, tcy: f64, r: f64, verts: &[f64], planes: &[Plane], out: &mut Vec<Contact>) {
    let mut mini = 0usize;
    let mut min = planes[0].nx * tcx + planes[0].ny * tcy - planes[0].d - r;
    for (i, p) in planes.iter().enumerate() {
        let dist = p.nx * tcx + p.ny * tcy - p.d - r;
        if dist > 0.0 {
            return;
        } else if dist > min {
            min = dist;
            mini = i;
        }
    }
    let (nx, ny) = (planes[mini].nx, planes[mini].ny);
    let len = verts.len();
    let mini2 = mini << 1;
    let ax = verts[mini2];
    let ay = verts[mini2 + 1];
    let bx = verts[(mini2 + 2) % len];
    let by = verts[(mini2 + 3) % len];
    let dta = nx * ay - ny * ax;
    let dtb = nx * by - ny * bx;
    let dt = nx * tcy - ny * tcx;
    if dt < dtb {
        if let Some(c) = circle2circle_query(tcx, tcy, bx, by, r, 0.0) {
            out.push(c);
        }
    } else if dt < dta {
        let k = r + min / 2.0;
        out.push(Contact::new(tcx - nx * k, tcy - ny * k, -nx, -ny, min, 0));
    } else if let Some(c) = circle2circle_query(tcx, tcy, ax, ay, r, 0.0) {
        out.push(c);
    }
}

#[inline]
fn value_on_axis(tverts: &[f64], nx: f64, ny: f64, d: f64) -> f64 {
    let mut m = nx * tverts[0] + ny * tverts[1];
    let mut i = 2;
    while i < tverts.len() {
        m = mn(m, nx * tverts[i] + ny * tverts[i + 1]);
        i += 2;
    }
    m - d
}

// findMSA: (index, min) or None for a separating axis
#[inline]
fn find_msa(tverts: &[f64], planes: &[Plane]) -> Option<(usize, f64)> {
    let mut min_index = 0;
    let mut min = value_on_axis(tverts, planes[0].nx, planes[0].ny, planes[0].d);
    if min > 0.0 {
        return None;
    }
    for (i, p) in planes.iter().enumerate().skip(1) {
        let dist = value_on_axis(tverts, p.nx, p.ny, p.d);
        if dist > 0.0 {
            return None;
        } else if dist > min {
            min = dist;
            min_index = i;
        }
    }
    Some((min_index, min))
}

#[inline]
fn contains_vert(planes: &[Plane], vx: f64, vy: f64) -> bool {
    for p in planes {
        if p.nx * vx + p.ny * vy - p.d > 0.0 {
            return false;
        }
    }
    true
}

#[inline]
fn contains_vert_partial(planes: &[Plane], vx: f64, vy: f64, nx: f64, ny: f64) -> bool {
    for p in planes {
        if p.nx * nx + p.ny * ny < 0.0 {
            continue;
        }
        if p.nx * vx + p.ny * vy - p.d > 0.0 {
            return false;
        }
    }
    true
}

fn poly_parts(s: &Shape) -> (&[f64], &[Plane]) {
    match &s.geom {
        Geom::Poly { tverts, tplanes, .. } => (tverts, tplanes),
        _ => unreachable!(),
    }
}

fn poly2poly(p1: &Shape, p2: &Shape, out: &mut Vec<Contact>) {
    let (v1, pl1) = poly_parts(p1);
    let (v2, pl2) = poly_parts(p2);
    let Some((mini1, min1)) = find_msa(v2, pl1) else { return };
    let Some((mini2, min2)) = find_msa(v1, pl2) else { return };
    if min1 > min2 {
        find_verts(p1, p2, pl1[mini1].nx, pl1[mini1].ny, min1, out)
    } else {
        find_verts(p1, p2, -pl2[mini2].nx, -pl2[mini2].ny, min2, out)
    }
}

fn find_verts(p1: &Shape, p2: &Shape, nx: f64, ny: f64, dist: f64, out: &mut Vec<Contact>) {
    let (v1, pl1) = poly_parts(p1);
    let (v2, pl2) = poly_parts(p2);
    let mut i = 0;
    while i < v1.len() {
        let (vx, vy) = (v1[i], v1[i + 1]);
        if contains_vert(pl2, vx, vy) {
            out.push(Contact::new(vx, vy, nx, ny, dist, hash_pair(p1.hashid, (i >> 1) as u64)));
        }
        i += 2;
    }
    let mut i = 0;
    while i < v2.len() {
        let (vx, vy) = (v2[i], v2[i + 1]);
        if contains_vert(pl1, vx, vy) {
            out.push(Contact::new(vx, vy, nx, ny, dist, hash_pair(p2.hashid, (i >> 1) as u64)));
        }
        i += 2;
    }
    if !out.is_empty() {
        return;
    }
    // findVertsFallback (hashes with the flat index i, as chipmunk-js has it)
    let mut i = 0;
    while i < v1.len() {
        let (vx, vy) = (v1[i], v1[i + 1]);
        if contains_vert_partial(pl2, vx, vy, -nx, -ny) {
            out.push(Contact::new(vx, vy, nx, ny, dist, hash_pair(p1.hashid, i as u64)));
        }
        i += 2;
    }
    let mut i = 0;
    while i < v2.len() {
        let (vx, vy) = (v2[i], v2[i + 1]);
        if contains_vert_partial(pl1, vx, vy, nx, ny) {
            out.push(Contact::new(vx, vy, nx, ny, dist, hash_pair(p2.hashid, i as u64)));
        }
        i += 2;
    }
}
