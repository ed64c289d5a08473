//! Building a level's space as the JS core's `space.js` builds it (construction order, mass
//! arithmetic with chipmunk's helpers, the placed tool as a density-1 compound), the container
//! geometry of `level.js`, and the original runner's clock of `simulate.js` (the clock advances
//! by 0.1 before each world step of floor(0.1 / 0.01) steps of 0.01 plus one of 0.01 % 0.1).
//! The rules on top (goals, the runner's loop, noise) are in `rules.rs`.

use crate::cp::{self, Shape, Space, STATIC_BODY};

pub const SOLID: u32 = 100;
pub const SENSOR: u32 = 101;
pub const BLOCKED: u32 = 103;

#[derive(Clone, Debug)]
pub enum Kind {
    Poly(Vec<f64>),
    Ball {
        x: f64,
        y: f64,
        r: f64,
    },
    /// p1, p2 and the radius (half the width)
    Segment {
        a: [f64; 2],
        b: [f64; 2],
        r: f64,
    },
    Compound(Vec<Vec<f64>>),
    /// points, radius, and (static) the walls and sensor of level.js
    Container {
        points: Vec<[f64; 2]>,
        r: f64,
        walls: Vec<Vec<f64>>,
        sensor: Vec<f64>,
    },
    Goal(Vec<f64>),
}

#[derive(Clone, Debug)]
pub struct Obj {
    pub name: String,
    pub kind: Kind,
    pub density: f64,
    pub dynamic: bool,
    pub friction: f64,
    pub elasticity: f64,
    pub velocity: Option<(f64, f64)>,
}

/// The level's goal condition (`world.gcond`).
#[derive(Clone, Debug)]
pub struct GCond {
    pub kind: String,
    pub goal: String,
    pub obj: Option<String>,
    pub objlist: Vec<String>,
    pub exclusions: Vec<String>,
    pub duration: f64,
}

#[derive(Clone, Debug)]
pub struct Level {
    pub objects: Vec<Obj>,
    pub blocks: Vec<Vec<f64>>,
    /// the blocks' names, in the same order
    pub block_names: Vec<String>,
    pub tools: Vec<(String, Vec<Vec<f64>>)>,
    pub gravity: f64,
    pub friction: f64,
    pub elasticity: f64,
    pub gcond: Option<GCond>,
}

// ---- level.js / geometry.js ----

fn signed_area(flat: &[f64]) -> f64 {
    let mut s = 0.0;
    let n = flat.len();
    let mut i = 0;
    while i < n {
        let j = (i + 2) % n;
        s += flat[i] * flat[j + 1] - flat[i + 1] * flat[j];
        i += 2;
    }
    -s / 2.0
}

fn reverse_poly(flat: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(flat.len());
    let mut i = flat.len() as isize - 2;
    while i >= 0 {
        out.push(flat[i as usize]);
        out.push(flat[i as usize + 1]);
        i -= 2;
    }
    out
}

fn sign(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// JS `x || 1` for a length: 0 and NaN become 1.
fn or_one(x: f64) -> f64 {
    if x == 0.0 || x.is_nan() {
        1.0
    } else {
        x
    }
}

pub fn container_walls(points: &[[f64; 2]], r: f64) -> Vec<Vec<f64>> {
    let n = points.len();
    let mut off = vec![[0.0f64; 2]; n];
    for i in 0..n {
        if i == 0 || i == n - 1 {
            let a = if i == 0 { points[0] } else { points[n - 2] };
            let b = if i == 0 { points[1] } else { points[n - 1] };
            let dx = b[0] - a[0];
            let dy = b[1] - a[1];
            off[i] = if dy.abs() >= dx.abs() { [sign(-dy) * r, 0.0] } else { [0.0, sign(dx) * r] };
        } else {
            let p = points[i - 1];
            let q = points[i];
            let s = points[i + 1];
            let sq = |v: f64| v * v;
            let l1 = or_one((sq(q[0] - p[0]) + sq(q[1] - p[1])).sqrt());
            let l2 = or_one((sq(s[0] - q[0]) + sq(s[1] - q[1])).sqrt());
            let nx = -(q[1] - p[1]) / l1 - (s[1] - q[1]) / l2;
            let ny = (q[0] - p[0]) / l1 + (s[0] - q[0]) / l2;
            off[i] = [sign(nx) * r, sign(ny) * r];
        }
    }
    let mut quads = Vec::with_capacity(n.saturating_sub(1));
    for i in 0..n.saturating_sub(1) {
        let a = points[i];
        let b = points[i + 1];
        let quad = vec![
            a[0] - off[i][0],
            a[1] - off[i][1],
            a[0] + off[i][0],
            a[1] + off[i][1],
            b[0] + off[i + 1][0],
            b[1] + off[i + 1][1],
            b[0] - off[i + 1][0],
            b[1] - off[i + 1][1],
        ];
        quads.push(if signed_area(&quad) < 0.0 { reverse_poly(&quad) } else { quad });
    }
    quads
}

pub fn container_sensor(points: &[[f64; 2]]) -> Vec<f64> {
    let flat: Vec<f64> = points.iter().flat_map(|p| [p[0], p[1]]).collect();
    if signed_area(&flat) < 0.0 {
        reverse_poly(&flat)
    } else {
        flat
    }
}

// ---- space.js ----

fn recentre(flat: &[f64], cx: f64, cy: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(flat.len());
    let mut i = 0;
    while i < flat.len() {
        out.push(flat[i] - cx);
        out.push(flat[i + 1] - cy);
        i += 2;
    }
    out
}

/// One object of the built space (space.js's record): its body, solid shapes, sensor and, for
/// a container, its opening (in body coordinates when `opening_local`).
#[derive(Clone, Debug)]
pub struct Rec {
    pub name: String,
    pub container: bool,
    pub dynamic: bool,
    pub body: Option<usize>,
    pub shapes: Vec<usize>,
    pub sensor: Option<usize>,
    pub opening: Option<([f64; 2], [f64; 2])>,
    pub opening_local: bool,
}

impl Rec {
    fn new(name: &str, container: bool, dynamic: bool) -> Rec {
        Rec {
            name: name.to_string(),
            container,
            dynamic,
            body: None,
            shapes: Vec::new(),
            sensor: None,
            opening: None,
            opening_local: false,
        }
    }
}

fn solid(space: &mut Space, mut shape: Shape, p: &Obj, rec: &mut Rec, owner: u32) {
    shape.e = p.elasticity;
    shape.u = p.friction;
    shape.collision_type = SOLID;
    shape.owner = owner;
    space.take_id(&mut shape);
    rec.shapes.push(space.add_shape(shape));
}

fn sensor(space: &mut Space, mut shape: Shape, ctype: u32, owner: u32) -> usize {
    shape.sensor = true;
    shape.e = 0.0;
    shape.u = 0.0;
    shape.collision_type = ctype;
    shape.owner = owner;
    space.take_id(&mut shape);
    space.add_shape(shape)
}

fn add_static(space: &mut Space, p: &Obj, rec: &mut Rec, o: u32) -> Result<(), String> {
    let sb = STATIC_BODY;
    match &p.kind {
        Kind::Poly(v) => solid(space, Shape::poly(sb, v, 0.0, 0.0), p, rec, o),
        Kind::Ball { x, y, r } => solid(space, Shape::circle(sb, *r, *x, *y), p, rec, o),
        Kind::Segment { a, b, r } => solid(space, Shape::segment(sb, a[0], a[1], b[0], b[1], *r), p, rec, o),
        Kind::Compound(polys) => {
            for piece in polys {
                solid(space, Shape::poly(sb, piece, 0.0, 0.0), p, rec, o);
            }
        }
        Kind::Container { walls, sensor: sv, points, .. } => {
            for wall in walls {
                solid(space, Shape::poly(sb, wall, 0.0, 0.0), p, rec, o);
            }
            rec.sensor = Some(sensor(space, Shape::poly(sb, sv, 0.0, 0.0), SENSOR, o));
            rec.opening = Some((points[0], points[points.len() - 1]));
        }
        Kind::Goal(v) => rec.sensor = Some(sensor(space, Shape::poly(sb, v, 0.0, 0.0), SENSOR, o)),
    }
    Ok(())
}

fn set_pos(space: &mut Space, body: usize, x: f64, y: f64) {
    space.bodies[body].px = x;
    space.bodies[body].py = y;
}

fn add_compound(space: &mut Space, p: &Obj, polys: &[Vec<f64>], rec: &mut Rec, o: u32) -> usize {
    struct Piece {
        cx: f64,
        cy: f64,
        local: Vec<f64>,
        a: f64,
    }
    let mut pieces = Vec::with_capacity(polys.len());
    let (mut sx, mut sy, mut area) = (0.0, 0.0, 0.0);
    for verts in polys {
        let (cx, cy) = cp::centroid_for_poly(verts);
        let local = recentre(verts, cx, cy);
        let a = cp::area_for_poly(&local);
        sx += cx * a;
        sy += cy * a;
        area += a;
        pieces.push(Piece { cx, cy, local, a });
    }
    let (cx, cy) = (sx / area, sy / area);
    let mut moment = 0.0;
    let mut offsets = Vec::with_capacity(pieces.len());
    for q in &pieces {
        let (ox, oy) = (q.cx - cx, q.cy - cy);
        moment += cp::moment_for_poly(p.density * q.a, &q.local, ox, oy);
        offsets.push((ox, oy));
    }
    let body = space.new_body(p.density * area, moment);
    for (q, (ox, oy)) in pieces.iter().zip(offsets) {
        solid(space, Shape::poly(body, &q.local, ox, oy), p, rec, o);
    }
    space.add_body(body);
    set_pos(space, body, cx, cy);
    body
}

fn add_dynamic(space: &mut Space, p: &Obj, rec: &mut Rec, o: u32) -> Result<usize, String> {
    let body = match &p.kind {
        Kind::Poly(verts) => {
            let (cx, cy) = cp::centroid_for_poly(verts);
            let local = recentre(verts, cx, cy);
            let mass = p.density * cp::area_for_poly(&local);
            let body = space.new_body(mass, cp::moment_for_poly(mass, &local, 0.0, 0.0));
            set_pos(space, body, cx, cy);
            space.add_body(body);
            solid(space, Shape::poly(body, &local, 0.0, 0.0), p, rec, o);
            body
        }
        Kind::Ball { x, y, r } => {
            let r = *r;
            let mass = p.density * (std::f64::consts::PI * r * r);
            let body = space.new_body(mass, cp::moment_for_circle(mass, 0.0, r, 0.0, 0.0));
            set_pos(space, body, *x, *y);
            space.add_body(body);
            solid(space, Shape::circle(body, r, 0.0, 0.0), p, rec, o);
            body
        }
        Kind::Segment { a, b, r } => {
            // space.js addDynamicSegment: the body at the midpoint, the ends relative to it
            let mid = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
            let la = [a[0] - mid[0], a[1] - mid[1]];
            let lb = [b[0] - mid[0], b[1] - mid[1]];
            let mass = p.density * cp::area_for_segment(a[0], a[1], b[0], b[1], *r);
            let body = space.new_body(mass, cp::moment_for_segment(mass, la[0], la[1], lb[0], lb[1]));
            set_pos(space, body, mid[0], mid[1]);
            space.add_body(body);
            solid(space, Shape::segment(body, la[0], la[1], lb[0], lb[1], *r), p, rec, o);
            body
        }
        Kind::Compound(polys) => add_compound(space, p, polys, rec, o),
        Kind::Container { points, r, .. } => {
            let flat: Vec<f64> = points.iter().flat_map(|q| [q[0], q[1]]).collect();
            let (cx, cy) = cp::centroid_for_poly(&flat);
            let local: Vec<[f64; 2]> = points.iter().map(|q| [q[0] - cx, q[1] - cy]).collect();
            let walls = container_walls(&local, *r);
            let sv = container_sensor(&local);
            let r = *r;
            let mut area = std::f64::consts::PI * r * r;
            let mut moment = 0.0;
            for i in 0..local.len() - 1 {
                let (a, b) = (local[i], local[i + 1]);
                let dx = a[0] - b[0];
                let dy = a[1] - b[1];
                let len = (dx * dx + dy * dy).sqrt();
                area += 2.0 * r * len;
                moment += cp::moment_for_segment(p.density * 2.0 * r * len, a[0], a[1], b[0], b[1]);
            }
            let body = space.new_body(p.density * area, moment);
            space.add_body(body);
            for wall in &walls {
                solid(space, Shape::poly(body, wall, 0.0, 0.0), p, rec, o);
            }
            rec.sensor = Some(sensor(space, Shape::poly(body, &sv, 0.0, 0.0), SENSOR, o));
            rec.opening = Some((local[0], local[local.len() - 1]));
            rec.opening_local = true;
            set_pos(space, body, cx, cy);
            body
        }
        Kind::Goal(_) => return Err(format!("object {}: a Goal cannot be dynamic", p.name)),
    };
    if let Some((vx, vy)) = p.velocity {
        space.bodies[body].vx = vx;
        space.bodies[body].vy = vy;
    }
    Ok(body)
}

pub struct World {
    pub space: Space,
    /// the dynamic objects in record order (the level's objects, then PLACED): name and body
    pub dynamic: Vec<(String, usize)>,
    /// every record: the level's objects, then PLACED, then the blocks (which the core keeps
    /// out of its record list: nothing looks them up)
    pub records: Vec<Rec>,
    /// records of the level's objects and PLACED (the blocks excluded)
    pub n_objects: usize,
    /// the record indices of `dynamic`
    pub dynamic_recs: Vec<usize>,
}

impl World {
    /// `byName[name]`, among the level's objects and PLACED
    pub fn by_name(&self, name: &str) -> Option<usize> {
        self.records[..self.n_objects].iter().position(|r| r.name == name)
    }
}

pub fn tool_polys(level: &Level, tool: &str, x: f64, y: f64) -> Result<Vec<Vec<f64>>, String> {
    let pieces =
        level.tools.iter().find(|(n, _)| n == tool).map(|(_, p)| p).ok_or_else(|| format!("unknown tool {tool}"))?;
    Ok(pieces
        .iter()
        .map(|piece| {
            let mut out = piece.clone();
            let mut i = 0;
            while i < out.len() {
                out[i] = piece[i] + x;
                out[i + 1] = piece[i + 1] + y;
                i += 2;
            }
            out
        })
        .collect())
}

pub fn build(level: &Level, tool: Option<&[Vec<f64>]>) -> Result<World, String> {
    build_with(level, &level.objects, tool)
}

/// The space of `objects` (the level's, or a perturbed copy of them) with the level's blocks,
/// gravity and materials.
pub fn build_with(level: &Level, objects: &[Obj], tool: Option<&[Vec<f64>]>) -> Result<World, String> {
    let mut space = Space::new();
    space.gravity = (0.0, -level.gravity);
    space.iterations = 10;
    let mut dynamic = Vec::new();
    let mut records = Vec::new();
    let mut dynamic_recs = Vec::new();
    for p in objects {
        let o = records.len() as u32;
        let mut rec = Rec::new(&p.name, matches!(p.kind, Kind::Container { .. }), p.dynamic);
        if p.dynamic {
            let body = add_dynamic(&mut space, p, &mut rec, o)?;
            rec.body = Some(body);
            dynamic.push((p.name.clone(), body));
            dynamic_recs.push(records.len());
        } else {
            add_static(&mut space, p, &mut rec, o)?;
        }
        records.push(rec);
    }
    let mut blocks = Vec::new();
    for (k, b) in level.blocks.iter().enumerate() {
        let name = level.block_names.get(k).cloned().unwrap_or_default();
        let o = (objects.len() + usize::from(tool.is_some()) + k) as u32;
        let mut rec = Rec::new(&name, false, false);
        rec.sensor = Some(sensor(&mut space, Shape::poly(STATIC_BODY, b, 0.0, 0.0), BLOCKED, o));
        blocks.push(rec);
    }
    if let Some(polys) = tool {
        let p = Obj {
            name: "PLACED".into(),
            kind: Kind::Compound(Vec::new()),
            density: 1.0,
            dynamic: true,
            friction: level.friction,
            elasticity: level.elasticity,
            velocity: None,
        };
        let o = records.len() as u32;
        let mut rec = Rec::new("PLACED", false, true);
        let body = add_compound(&mut space, &p, polys, &mut rec, o);
        rec.body = Some(body);
        dynamic.push(("PLACED".into(), body));
        dynamic_recs.push(records.len());
        records.push(rec);
    }
    let n_objects = records.len();
    records.extend(blocks);
    Ok(World { space, dynamic, records, n_objects, dynamic_recs })
}

/// One world step of the original runner: floor(t / bts) steps of bts, then one of bts % t.
pub fn world_step(space: &mut Space, t: f64, bts: f64) {
    let n = (t / bts).floor() as i64;
    for _ in 0..n {
        space.step(bts);
    }
    space.step(bts % t);
}

pub type State = (f64, f64, f64, f64, f64, f64);

pub fn state_of(space: &Space, body: usize) -> State {
    let b = &space.bodies[body];
    (b.px, b.py, b.a, b.vx, b.vy, b.w)
}

/// Steps a built world with the original clock until `max_time` (no rules); returns the number
/// of world steps. `each` sees the world after every world step.
pub fn run(world: &mut World, max_time: f64, step_time: f64, bts: f64, mut each: impl FnMut(&World)) -> usize {
    let mut loop_t = 0.0;
    let mut steps = 0;
    while loop_t < max_time {
        world_step(&mut world.space, step_time, bts);
        steps += 1;
        loop_t += step_time;
        each(world);
    }
    steps
}
