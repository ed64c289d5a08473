//! The noise model (the JS core's `noise.js`): every draw from one seeded generator, in the
//! original's order -- gravity, static position, moving position, object properties, then
//! collision noise during the run (in `cp.rs`, at begin). Position noise works on the level's
//! geometry before the space is built and keeps contacts (static objects move with what
//! touches them; each dynamic object gets its own offset, kept only if it touches exactly what
//! it touched before, within TOUCH px). Written from noise.js, operation by operation.

use crate::cp::{CollisionNoise, Handler};
use crate::geometry::{self, Prim};
use crate::rng::Rng;
use crate::rules::{js_max, js_min};
use crate::scene::{container_sensor, container_walls, Kind, Obj, World, SOLID};

const TOUCH: f64 = 0.5;
const RETRIES: usize = 50;

/// The noise's standard deviations (a key absent or 0 is inactive).
#[derive(Clone, Copy, Debug, Default)]
pub struct Noise {
    pub collision_direction: f64,
    pub collision_elasticity: f64,
    pub position_static: f64,
    pub position_moving: f64,
    pub gravity: f64,
    pub object_density: f64,
    pub object_friction: f64,
    pub object_elasticity: f64,
}

fn shift_object(p: &Obj, dx: f64, dy: f64) -> Obj {
    let mut q = p.clone();
    q.kind = match &p.kind {
        Kind::Poly(v) => Kind::Poly(geometry::translate(v, dx, dy)),
        Kind::Goal(v) => Kind::Goal(geometry::translate(v, dx, dy)),
        Kind::Ball { x, y, r } => Kind::Ball { x: x + dx, y: y + dy, r: *r },
        Kind::Segment { a, b, r } => Kind::Segment { a: [a[0] + dx, a[1] + dy], b: [b[0] + dx, b[1] + dy], r: *r },
        Kind::Compound(polys) => Kind::Compound(polys.iter().map(|v| geometry::translate(v, dx, dy)).collect()),
        Kind::Container { points, r, .. } => {
            let points: Vec<[f64; 2]> = points.iter().map(|q| [q[0] + dx, q[1] + dy]).collect();
            Kind::Container { walls: container_walls(&points, *r), sensor: container_sensor(&points), points, r: *r }
        }
    };
    q
}

/// An object's solid primitives (goal areas and blocks do not count as contacts).
fn solids(p: &Obj) -> Result<Vec<Prim>, String> {
    Ok(match &p.kind {
        Kind::Poly(v) => vec![Prim::Poly(v.clone())],
        Kind::Ball { x, y, r } => vec![Prim::Circle { c: [*x, *y], r: *r }],
        Kind::Segment { a, b, r } => vec![Prim::Segment { a: *a, b: *b, r: *r }],
        Kind::Compound(polys) => polys.iter().map(|v| Prim::Poly(v.clone())).collect(),
        Kind::Container { walls, .. } => walls.iter().map(|v| Prim::Poly(v.clone())).collect(),
        Kind::Goal(_) => Vec::new(),
    })
}

fn sq(v: f64) -> f64 {
    v * v
}

/// A circle's or a capsule's core (its centre twice, or its ends) and radius.
fn core(p: &Prim) -> ([f64; 2], [f64; 2], f64) {
    match p {
        Prim::Circle { c, r } => (*c, *c, *r),
        Prim::Segment { a, b, r } => (*a, *b, *r),
        Prim::Poly(_) => unreachable!("polygons are handled first"),
    }
}

/// noise.js `primDistance` (`with_radii` false: the `{...a, r: 0}` copies of `penetration`).
fn prim_distance_r(a: &Prim, b: &Prim, with_radii: bool) -> f64 {
    match (a, b) {
        (Prim::Poly(v), _) => geometry::distance_to_primitive(v, b),
        (_, Prim::Poly(v)) => geometry::distance_to_primitive(v, a),
        (Prim::Circle { c: ac, r: ar }, Prim::Circle { c: bc, r: br }) => {
            let (ar, br) = if with_radii { (*ar, *br) } else { (0.0, 0.0) };
            js_max(0.0, (sq(ac[0] - bc[0]) + sq(ac[1] - bc[1])).sqrt() - ar - br)
        }
        _ => {
            // a circle or capsule against a capsule: the distance between their cores
            let (p, q, ar) = core(a);
            let (r, s, br) = core(b);
            let (ar, br) = if with_radii { (ar, br) } else { (0.0, 0.0) };
            let d = js_min(
                js_min(
                    js_min(
                        geometry::point_segment_distance(p[0], p[1], r[0], r[1], s[0], s[1]),
                        geometry::point_segment_distance(q[0], q[1], r[0], r[1], s[0], s[1]),
                    ),
                    geometry::point_segment_distance(r[0], r[1], p[0], p[1], q[0], q[1]),
                ),
                geometry::point_segment_distance(s[0], s[1], p[0], p[1], q[0], q[1]),
            );
            js_max(0.0, d - ar - br)
        }
    }
}

fn prim_distance(a: &Prim, b: &Prim) -> f64 {
    prim_distance_r(a, b, true)
}

fn penetration(a: &Prim, b: &Prim) -> f64 {
    match (a, b) {
        (Prim::Poly(x), Prim::Poly(y)) => js_max(0.0, geometry::min_overlap(x, y, true)),
        (_, Prim::Poly(_)) => penetration(b, a),
        (Prim::Poly(x), Prim::Circle { c, r }) => js_max(0.0, r - geometry::signed_distance_to_poly(x, c[0], c[1])),
        // a capsule: a conservative bound
        (Prim::Poly(_), Prim::Segment { r, .. }) => {
            if prim_distance(a, b) > 0.0 {
                0.0
            } else {
                *r
            }
        }
        // circles and capsules: their radii minus the distance between their cores
        _ => js_max(0.0, core(a).2 + core(b).2 - prim_distance_r(a, b, false)),
    }
}

/// The objects object i touches (within TOUCH px), or None when it sinks into one of them
/// deeper than TOUCH.
fn touch_set(solid: &[Vec<Prim>], i: usize) -> Option<Vec<usize>> {
    let mut out = Vec::new();
    for j in 0..solid.len() {
        if j == i {
            continue;
        }
        let mut touches = false;
        for x in &solid[i] {
            for y in &solid[j] {
                if prim_distance(x, y) > TOUCH {
                    continue;
                }
                touches = true;
                if penetration(x, y) > TOUCH {
                    return None;
                }
            }
        }
        if touches {
            out.push(j);
        }
    }
    Some(out)
}

fn touching(a: &[Prim], b: &[Prim]) -> bool {
    a.iter().any(|x| b.iter().any(|y| prim_distance(x, y) <= TOUCH))
}

fn is_wall(p: &Obj) -> bool {
    p.name.starts_with('_')
}

fn find(group: &mut [usize], i: usize) -> usize {
    if group[i] == i {
        i
    } else {
        let r = find(group, group[i]);
        group[i] = r;
        r
    }
}

/// The perturbed objects and the perturbed tool polygons.
pub type Perturbed = (Vec<Obj>, Option<Vec<Vec<f64>>>);

/// noise.js `perturbPositions`: a perturbed copy of the level's objects and of the tool's
/// polygons.
pub fn perturb_positions(
    objects: &[Obj],
    tool: Option<&[Vec<f64>]>,
    noise: &Noise,
    rng: &mut Rng,
) -> Result<Perturbed, String> {
    let mut objs: Vec<Obj> = objects.to_vec();
    if let Some(polys) = tool {
        objs.push(Obj {
            name: "PLACED".into(),
            kind: Kind::Compound(polys.to_vec()),
            density: 1.0,
            dynamic: true,
            friction: 0.0,
            elasticity: 0.0,
            velocity: None,
        });
    }
    let mut solid: Vec<Vec<Prim>> = objs.iter().map(solids).collect::<Result<_, _>>()?;
    if noise.position_static > 0.0 {
        let sd = noise.position_static;
        let n = objs.len();
        let mut group: Vec<usize> = (0..n).collect();
        for i in 0..n {
            for j in i + 1..n {
                if !is_wall(&objs[i]) && !is_wall(&objs[j]) && touching(&solid[i], &solid[j]) {
                    let (ri, rj) = (find(&mut group, i), find(&mut group, j));
                    group[ri] = rj;
                }
            }
        }
        let mut offsets: Vec<(usize, f64, f64)> = Vec::new();
        for i in 0..n {
            let root = find(&mut group, i);
            let mut has_static = false;
            for (k, o) in objs.iter().enumerate() {
                if find(&mut group, k) == root && !o.dynamic {
                    has_static = true;
                    break;
                }
            }
            if is_wall(&objs[i]) || !has_static {
                continue;
            }
            let (dx, dy) = match offsets.iter().find(|o| o.0 == root) {
                Some(o) => (o.1, o.2),
                None => {
                    let dx = rng.normal(0.0, sd);
                    let dy = rng.normal(0.0, sd);
                    offsets.push((root, dx, dy));
                    (dx, dy)
                }
            };
            objs[i] = shift_object(&objs[i], dx, dy);
            solid[i] = solids(&objs[i])?;
        }
    }
    if noise.position_moving > 0.0 {
        let sd = noise.position_moving;
        for i in 0..objs.len() {
            if !objs[i].dynamic {
                continue;
            }
            let before = touch_set(&solid, i);
            let original = objs[i].clone();
            let original_solid = solid[i].clone();
            for _ in 0..RETRIES {
                let dx = rng.normal(0.0, sd);
                let dy = rng.normal(0.0, sd);
                objs[i] = shift_object(&original, dx, dy);
                solid[i] = solids(&objs[i])?;
                let after = touch_set(&solid, i);
                if after.is_some() && after == before {
                    break;
                }
                objs[i] = original.clone();
                solid[i] = original_solid.clone();
            }
        }
    }
    let tool = if tool.is_some() {
        match objs.pop().map(|o| o.kind) {
            Some(Kind::Compound(polys)) => Some(polys),
            _ => unreachable!("the tool is the last object"),
        }
    } else {
        None
    };
    Ok((objs, tool))
}

/// noise.js `gravityFactor`: the first draw.
pub fn gravity_factor(noise: &Noise, rng: &mut Rng) -> f64 {
    if noise.gravity > 0.0 {
        rng.trunc_normal_above(1.0, noise.gravity, 0.0)
    } else {
        1.0
    }
}

/// noise.js `applyNoise`: gravity, object properties and collision noise on a built world
/// whose goal is already registered. The generator goes to the space for the collision noise.
pub fn apply_noise(world: &mut World, noise: &Noise, mut rng: Rng, g_factor: f64) {
    let space = &mut world.space;
    if g_factor != 1.0 {
        space.gravity = (space.gravity.0 * g_factor, space.gravity.1 * g_factor);
    }
    if noise.object_density > 0.0 || noise.object_friction > 0.0 || noise.object_elasticity > 0.0 {
        for &r in &world.dynamic_recs {
            let mut k = |sd: f64| if sd > 0.0 { rng.trunc_normal_above(1.0, sd, 1e-4) } else { 1.0 };
            let kd = k(noise.object_density);
            let kf = k(noise.object_friction);
            let ke = k(noise.object_elasticity);
            let rec = &world.records[r];
            let body = rec.body.expect("a dynamic record has a body");
            let m = space.bodies[body].m * kd;
            space.set_mass(body, m);
            for &s in &rec.shapes {
                space.shapes[s].u *= kf;
                space.shapes[s].e *= ke;
            }
        }
    }
    let (dir, el) = (noise.collision_direction, noise.collision_elasticity);
    if dir > 0.0 || el > 0.0 {
        // a touch goal's handler keeps its callbacks (its begin runs after the noise)
        let events = space.handlers.iter().any(|h| h.a == SOLID && h.b == SOLID && h.events);
        space.add_handler(Handler { a: SOLID, b: SOLID, begin: true, events, noise: true });
        space.noise = Some(CollisionNoise { rng, dir, el });
    }
}
