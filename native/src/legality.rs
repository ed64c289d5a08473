//! Placement legality (the JS core's `legality.js`): the position strictly inside (0, 600) on
//! both axes, and no tool polygon touching any shape -- solids, goal areas and container
//! interiors, blocks -- by Chipmunk 7's shape query ('chipmunk7', the default, `cp7.rs`) or
//! by exact geometry within 1e-6 px ('exact'). Written from legality.js and level.js.

use crate::cp::Geom;
use crate::cp7::{self, Shape7, V};
use crate::geometry::{self, Prim};
use crate::scene::{self, Kind, Level, World};

pub const EPS: f64 = 1e-6;

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Legality {
    pub legal: bool,
    /// "outside", "overlap", "goal" or "block"
    pub reason: Option<&'static str>,
    pub object: Option<String>,
}

/// A shape or primitive with the object it belongs to and its legality category.
#[derive(Clone, Debug)]
pub struct Tagged<T> {
    pub item: T,
    pub name: String,
    pub category: &'static str,
}

/// The level's shapes in Chipmunk 7's form, in build order (cp7collide.js `spaceShapes`):
/// every record's solid shapes then its sensor, then the blocks.
pub fn space_shapes(level: &Level, world: &World) -> Vec<Tagged<Shape7>> {
    let mut out = Vec::new();
    for rec in &world.records[..world.n_objects] {
        let t = cp7::body_transform(if rec.dynamic {
            let b = &world.space.bodies[rec.body.expect("a dynamic record has a body")];
            Some((b.px, b.py))
        } else {
            None
        });
        let tagged = |s: usize, category| {
            let shape = &world.space.shapes[s];
            let mut s7 = match &shape.geom {
                Geom::Poly { verts, .. } => cp7::make_poly(verts, &t, 0.0),
                Geom::Circle { cx, cy, r, .. } => cp7::make_circle(V { x: *cx, y: *cy }, *r, &t),
                Geom::Segment { a, b, r, .. } => {
                    cp7::make_segment(V { x: a[0], y: a[1] }, V { x: b[0], y: b[1] }, *r, &t)
                }
            };
            s7.leaf = cp7::leaf_box(s7.bb, rec.dynamic);
            Tagged { item: s7, name: rec.name.clone(), category }
        };
        for &s in &rec.shapes {
            out.push(tagged(s, "solid"));
        }
        if let Some(s) = rec.sensor {
            out.push(tagged(s, "goal"));
        }
    }
    let t = cp7::body_transform(None);
    for (k, b) in level.blocks.iter().enumerate() {
        let s7 = cp7::make_poly(b, &t, 0.0);
        let name = level.block_names.get(k).cloned().unwrap_or_default();
        out.push(Tagged { item: s7, name, category: "block" });
    }
    out
}

/// The level's primitives at their initial pose (level.js `primitivesOf`), then the blocks.
pub fn primitives(level: &Level) -> Result<Vec<Tagged<Prim>>, String> {
    let mut out = Vec::new();
    for p in &level.objects {
        let tag = |item, category| Tagged { item, name: p.name.clone(), category };
        match &p.kind {
            Kind::Poly(v) => out.push(tag(Prim::Poly(v.clone()), "solid")),
            Kind::Goal(v) => out.push(tag(Prim::Poly(v.clone()), "goal")),
            Kind::Ball { x, y, r } => out.push(tag(Prim::Circle { c: [*x, *y], r: *r }, "solid")),
            Kind::Segment { a, b, r } => out.push(tag(Prim::Segment { a: *a, b: *b, r: *r }, "solid")),
            Kind::Compound(polys) => {
                for v in polys {
                    out.push(tag(Prim::Poly(v.clone()), "solid"));
                }
            }
            Kind::Container { walls, sensor, .. } => {
                for v in walls {
                    out.push(tag(Prim::Poly(v.clone()), "solid"));
                }
                out.push(tag(Prim::Poly(sensor.clone()), "goal"));
            }
        }
    }
    for (k, b) in level.blocks.iter().enumerate() {
        let name = level.block_names.get(k).cloned().unwrap_or_default();
        out.push(Tagged { item: Prim::Poly(b.clone()), name, category: "block" });
    }
    Ok(out)
}

fn reason_of(category: &'static str) -> &'static str {
    if category == "solid" {
        "overlap"
    } else {
        category
    }
}

/// What a placement rule needs of a level, computed once.
pub struct Rules {
    pub shapes: Vec<Tagged<Shape7>>,
    pub prims: Vec<Tagged<Prim>>,
}

impl Rules {
    pub fn new(level: &Level) -> Result<Rules, String> {
        let world = scene::build(level, None)?;
        Ok(Rules { shapes: space_shapes(level, &world), prims: primitives(level)? })
    }

    /// legality.js `checkPlacement`.
    pub fn check(&self, level: &Level, tool: &str, x: f64, y: f64, rule: &str) -> Result<Legality, String> {
        if rule != "chipmunk7" && rule != "exact" {
            return Err(format!("unknown legality rule \"{rule}\"; the rules are chipmunk7, exact"));
        }
        if !(x > 0.0 && x < 600.0 && y > 0.0 && y < 600.0) {
            return Ok(Legality { legal: false, reason: Some("outside"), object: None });
        }
        let polys = scene::tool_polys(level, tool, x, y)?;
        let hit = if rule == "exact" {
            let mut hit = None;
            'outer: for prim in &self.prims {
                for poly in &polys {
                    if geometry::distance_to_primitive(poly, &prim.item) <= EPS {
                        hit = Some((prim.name.clone(), prim.category));
                        break 'outer;
                    }
                }
            }
            hit
        } else {
            let mut first: Option<usize> = None;
            for poly in &polys {
                let q = cp7::query_poly(poly);
                let found = self
                    .shapes
                    .iter()
                    .position(|s| cp7::bb_intersects(&s.item.leaf, &q.bb) && cp7::collides(&q, &s.item));
                if let Some(i) = found {
                    if first.is_none_or(|f| i < f) {
                        first = Some(i);
                    }
                }
            }
            first.map(|i| (self.shapes[i].name.clone(), self.shapes[i].category))
        };
        Ok(match hit {
            None => Legality { legal: true, reason: None, object: None },
            Some((name, cat)) => Legality { legal: false, reason: Some(reason_of(cat)), object: Some(name) },
        })
    }
}
