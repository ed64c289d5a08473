//! The game's rules on the native stepping, written from the JS core's `goals.js` and
//! `simulate.js`: the goal conditions (entry times on the world clock, won once an entry has
//! lasted the goal's duration), the original runner's loop (the clock advances by 0.1 before
//! each world step; the goal is checked after every world step), the early stop of a decided
//! run, the minimum distance to the goal and the reported times. Each function follows its JS
//! namesake operation by operation, so the outcomes have the JS core's bits.

use crate::cp::{Event, Handler};
use crate::scene::{self, GCond, Level, Obj, World, SENSOR, SOLID};

/// JavaScript's `Math.min` of two numbers (NaN wins; -0 is below +0).
pub fn js_min(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else if a < b {
        a
    } else if b < a {
        b
    } else if a.is_sign_negative() {
        a
    } else {
        b
    }
}

/// JavaScript's `Math.max` of two numbers (NaN wins; +0 is above -0).
pub fn js_max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else if a > b {
        a
    } else if b > a {
        b
    } else if a.is_sign_positive() {
        a
    } else {
        b
    }
}

fn sq(v: f64) -> f64 {
    v * v
}

enum Cond {
    Never,
    SpecificIn { target: usize },
    ManyIn { listed: Vec<usize>, members: Vec<usize> },
    AnyIn { excluded: Vec<String>, entries: Vec<(usize, f64)> },
    Touch { other: Option<usize> },
}

/// A goal condition on a built world (goals.js `makeGoal`).
pub struct Goal {
    cond: Cond,
    goal: usize,
    duration: f64,
    pub targets: Vec<usize>,
    entry: Option<f64>,
    pub touch: bool,
}

const NEVER: Goal = Goal { cond: Cond::Never, goal: 0, duration: 0.0, targets: Vec::new(), entry: None, touch: false };

impl Goal {
    pub fn won(&self, time: f64) -> bool {
        matches!(self.entry, Some(e) if time - e >= self.duration)
    }

    pub fn running(&self) -> bool {
        self.entry.is_some()
    }

    pub fn is_never(&self) -> bool {
        matches!(self.cond, Cond::Never)
    }

    /// The handler the condition registers (None for a goal that can never be met).
    pub fn handler(&self) -> Option<Handler> {
        match self.cond {
            Cond::Never => None,
            Cond::Touch { .. } => Some(Handler { a: SOLID, b: SOLID, begin: true, events: true, noise: false }),
            _ => Some(Handler { a: SOLID, b: SENSOR, begin: false, events: true, noise: false }),
        }
    }

    fn inside_sensor(&self, world: &World, rec: usize) -> Result<bool, String> {
        let body = world.records[rec].body.ok_or("a goal's target has no body")?;
        let sensor = world.records[self.goal].sensor.ok_or("the goal has no sensor")?;
        let b = &world.space.bodies[body];
        Ok(world.space.shapes[sensor].point_inside(b.px, b.py))
    }

    fn earliest(entries: &[(usize, f64)]) -> Option<f64> {
        let mut e: Option<f64> = None;
        for &(_, t) in entries {
            if e.is_none() || t < e.unwrap() {
                e = Some(t);
            }
        }
        e
    }

    /// Replays one handler callback at world time `time`.
    pub fn event(&mut self, world: &World, ev: Event, time: f64) -> Result<(), String> {
        let owner = |s: usize| world.space.shapes[s].owner as usize;
        let g = self.goal;
        match ev {
            Event::Begin(a, b) => {
                let (oa, ob) = (owner(a), owner(b));
                match &mut self.cond {
                    Cond::Never => {}
                    Cond::SpecificIn { target } => {
                        if oa == *target && ob == g {
                            self.entry = Some(time);
                        }
                    }
                    Cond::ManyIn { listed, members } => {
                        if ob == g && listed.contains(&oa) {
                            if members.is_empty() {
                                self.entry = Some(time);
                            }
                            if !members.contains(&oa) {
                                members.push(oa);
                            }
                        }
                    }
                    Cond::AnyIn { excluded, entries } => {
                        let rec = &world.records[oa];
                        if ob == g && rec.dynamic && !excluded.contains(&rec.name) && !entries.iter().any(|e| e.0 == oa)
                        {
                            entries.push((oa, time));
                            self.entry = Goal::earliest(entries);
                        }
                    }
                    Cond::Touch { other } => {
                        if touch_pair(*other, g, oa, ob) {
                            self.entry = Some(time);
                        }
                    }
                }
            }
            Event::Separate(a, b) => {
                let (oa, ob) = (owner(a), owner(b));
                match &self.cond {
                    Cond::Never => {}
                    Cond::SpecificIn { target } => {
                        let target = *target;
                        if oa == target && ob == g && !self.inside_sensor(world, target)? {
                            self.entry = None;
                        }
                    }
                    Cond::ManyIn { members, .. } => {
                        if ob == g && members.contains(&oa) {
                            if let Cond::ManyIn { members, .. } = &mut self.cond {
                                members.retain(|&m| m != oa);
                                if members.is_empty() {
                                    self.entry = None;
                                }
                            }
                        }
                    }
                    Cond::AnyIn { entries, .. } => {
                        if ob == g && entries.iter().any(|e| e.0 == oa) && !self.inside_sensor(world, oa)? {
                            if let Cond::AnyIn { entries, .. } = &mut self.cond {
                                entries.retain(|e| e.0 != oa);
                                self.entry = Goal::earliest(entries);
                            }
                        }
                    }
                    Cond::Touch { other } => {
                        if touch_pair(*other, g, oa, ob) {
                            self.entry = None;
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// goals.js `distanceToGoal`: for a container 0 inside its sensor, else the distance to its
    /// opening; for a goal region the clamped distance to its polygon; for a touch goal the
    /// distance to the nearest surface of the other object.
    fn distance_to_goal(&self, world: &World, px: f64, py: f64) -> f64 {
        let g = &world.records[self.goal];
        let shapes = &world.space.shapes;
        if self.touch {
            if self.targets[0] == self.goal {
                return 0.0;
            }
            let mut d = f64::INFINITY;
            for &s in &g.shapes {
                d = js_min(d, shapes[s].nearest_distance(px, py));
            }
            return js_max(0.0, d);
        }
        if g.container {
            if let Some(s) = g.sensor {
                if shapes[s].point_inside(px, py) {
                    return 0.0;
                }
            }
            let (mut a, mut b) = g.opening.expect("a container has an opening");
            if g.opening_local {
                let body = &world.space.bodies[g.body.expect("a dynamic container has a body")];
                let l2w = |v: [f64; 2]| {
                    [body.px + (v[0] * body.rotx - v[1] * body.roty), body.py + (v[0] * body.roty + v[1] * body.rotx)]
                };
                a = l2w(a);
                b = l2w(b);
            }
            let dx = b[0] - a[0];
            let dy = b[1] - a[1];
            let len2 = dx * dx + dy * dy;
            let mut t = if len2 > 0.0 { ((px - a[0]) * dx + (py - a[1]) * dy) / len2 } else { 0.0 };
            // t < 0 ? 0 : t > 1 ? 1 : t (NaN stays NaN, as f64::clamp would keep it too)
            #[allow(clippy::manual_clamp)]
            {
                t = if t < 0.0 {
                    0.0
                } else if t > 1.0 {
                    1.0
                } else {
                    t
                };
            }
            return (sq(a[0] + t * dx - px) + sq(a[1] + t * dy - py)).sqrt();
        }
        js_max(0.0, g.sensor.map_or(f64::INFINITY, |s| shapes[s].nearest_distance(px, py)))
    }

    /// goals.js `targetDistance`: the nearest target's distance (targets without a body skipped).
    pub fn target_distance(&self, world: &World) -> f64 {
        let mut d = f64::INFINITY;
        for &t in &self.targets {
            let Some(body) = world.records[t].body else { continue };
            let b = &world.space.bodies[body];
            let e = self.distance_to_goal(world, b.px, b.py);
            if e < d {
                d = e;
            }
        }
        d
    }
}

fn touch_pair(other: Option<usize>, g: usize, oa: usize, ob: usize) -> bool {
    match other {
        Some(o) => (oa == g && ob == o) || (oa == o && ob == g),
        None => oa == g || ob == g,
    }
}

/// goals.js `makeGoal` (the handler is registered by the caller: [`Goal::handler`]).
pub fn make_goal(world: &World, gcond: Option<&GCond>) -> Result<Goal, String> {
    let Some(gc) = gcond else { return Ok(NEVER) };
    let lookup = |name: &str, field: &str| -> Result<Option<usize>, String> {
        match world.by_name(name) {
            Some(r) => Ok(Some(r)),
            None if name == "PLACED" => Ok(None),
            None => Err(format!("gcond.{field}: no object named {name}")),
        }
    };
    let Some(goal) = lookup(&gc.goal, "goal")? else { return Ok(NEVER) };
    let mut state =
        Goal { cond: Cond::Never, goal, duration: gc.duration, targets: Vec::new(), entry: None, touch: false };
    let obj = gc.obj.as_deref().unwrap_or("undefined");
    match gc.kind.as_str() {
        "SpecificInGoal" => {
            let Some(target) = lookup(obj, "obj")? else { return Ok(NEVER) };
            state.targets = vec![target];
            state.cond = Cond::SpecificIn { target };
        }
        "ManyInGoal" => {
            let mut listed = Vec::new();
            for n in &gc.objlist {
                let Some(rec) = lookup(n, "objlist")? else { continue };
                if !listed.contains(&rec) {
                    listed.push(rec);
                }
                state.targets.push(rec);
            }
            state.cond = Cond::ManyIn { listed, members: Vec::new() };
        }
        "AnyInGoal" => {
            state.targets = world
                .dynamic_recs
                .iter()
                .copied()
                .filter(|&r| !gc.exclusions.contains(&world.records[r].name) && r != goal)
                .collect();
            state.cond = Cond::AnyIn { excluded: gc.exclusions.clone(), entries: Vec::new() };
        }
        "SpecificTouch" | "AnyTouch" => {
            let other = if gc.kind == "SpecificTouch" {
                match lookup(obj, "obj")? {
                    Some(o) => Some(o),
                    None => return Ok(NEVER),
                }
            } else {
                None
            };
            state.targets = vec![other.unwrap_or(goal)];
            state.touch = true;
            state.cond = Cond::Touch { other };
        }
        other => return Err(format!("gcond.type: unknown goal condition {other}")),
    }
    Ok(state)
}

/// simulate.js's run options (the rest of its DEFAULTS are fixed: steps of 0.1 s of 11
/// sub-steps, rest below 1 px/s for 0.6 s).
#[derive(Clone, Copy, Debug)]
pub struct Options {
    pub max_time: f64,
    pub stop_early: bool,
    pub record_path: bool,
    pub final_state: bool,
}

pub const STEP_TIME: f64 = 0.1;
pub const BTS: f64 = 0.01;
const REST_SPEED: f64 = 1.0;
const REST_HOLD: f64 = 0.6;
pub const MAX_TIME: f64 = 600.0;

/// A run's path: the dynamic bodies' names and, per body, [x, y, angle] at every sample.
pub type PathFrames = (Vec<String>, Vec<Vec<[f64; 3]>>);

pub struct RunOutcome {
    pub success: bool,
    pub time: f64,
    pub min_distance: f64,
    pub steps: usize,
    pub stopped_early: bool,
    /// (name, x, y, angle) of every dynamic body
    pub final_state: Option<Vec<(String, f64, f64, f64)>>,
    pub path: Option<PathFrames>,
}

/// simulate.js `reaches`: the farthest any point of each dynamic body's solid shapes lies from
/// its centre of mass.
fn reaches(world: &World) -> Vec<f64> {
    world
        .dynamic_recs
        .iter()
        .map(|&r| {
            let mut m = 0.0;
            for &s in &world.records[r].shapes {
                match &world.space.shapes[s].geom {
                    crate::cp::Geom::Circle { cx, cy, r, .. } => m = js_max(m, (sq(*cx) + sq(*cy)).sqrt() + r),
                    crate::cp::Geom::Segment { a, b, r, .. } => {
                        m = js_max(js_max(m, (sq(a[0]) + sq(a[1])).sqrt() + r), (sq(b[0]) + sq(b[1])).sqrt() + r)
                    }
                    crate::cp::Geom::Poly { verts, .. } => {
                        let mut k = 0;
                        while k < verts.len() {
                            m = js_max(m, (sq(verts[k]) + sq(verts[k + 1])).sqrt());
                            k += 2;
                        }
                    }
                }
            }
            m
        })
        .collect()
}

fn pose(world: &World, body: usize) -> [f64; 3] {
    let b = &world.space.bodies[body];
    [b.px, b.py, b.a]
}

/// The loop time the original reports for a run that times out (simulate.js `timeoutTime`).
pub fn timeout_time(max_time: f64) -> f64 {
    let mut t = 0.0;
    while t < max_time {
        t += STEP_TIME;
    }
    t
}

/// simulate.js `simulate` after the build: the original runner's loop with its goal checks,
/// the early stop and the reported quantities. `poll` runs every 16 world steps (the host's
/// interrupt check); an error from it ends the run.
pub fn run(
    world: &mut World,
    goal: &mut Goal,
    opts: &Options,
    mut poll: impl FnMut() -> Result<(), String>,
) -> Result<RunOutcome, String> {
    let n_dyn = world.dynamic.len();
    let mut frames: Option<Vec<Vec<[f64; 3]>>> = if opts.record_path { Some(vec![Vec::new(); n_dyn]) } else { None };
    if let Some(f) = frames.as_mut() {
        for (i, (_, b)) in world.dynamic.iter().enumerate() {
            f[i].push(pose(world, *b));
        }
    }
    let mut min_distance = goal.target_distance(world);
    let mut prev: Vec<[f64; 3]> = world.dynamic.iter().map(|(_, b)| pose(world, *b)).collect();
    let reach = reaches(world);
    let rest_steps = (REST_HOLD / STEP_TIME + 0.5).floor() as usize; // Math.round
    let mut rest = 0usize;
    let mut loop_t = 0.0;
    let mut clock = 0.0;
    let mut steps = 0usize;
    let mut success = false;
    let mut stopped_early = false;
    let n_sub = (STEP_TIME / BTS).floor() as i64;
    let last = BTS % STEP_TIME;
    let mut events = Vec::new();
    while loop_t < opts.max_time {
        // worldStep: the clock first, then floor(t / bts) steps of bts and one of bts % t
        clock += STEP_TIME;
        for k in 0..=n_sub {
            world.space.step(if k < n_sub { BTS } else { last });
            if !world.space.events.is_empty() {
                std::mem::swap(&mut events, &mut world.space.events);
                for ev in events.drain(..) {
                    goal.event(world, ev, clock)?;
                }
            }
        }
        steps += 1;
        if steps & 15 == 0 {
            poll()?;
        }
        loop_t += STEP_TIME;
        if let Some(f) = frames.as_mut() {
            for (i, (_, b)) in world.dynamic.iter().enumerate() {
                f[i].push(pose(world, *b));
            }
        }
        let d = goal.target_distance(world);
        if d < min_distance {
            min_distance = d;
        }
        if goal.won(clock) {
            success = true;
            break;
        }
        if opts.stop_early {
            // motion(): the largest move of any point of any body since the last sample
            let mut point = 0.0;
            for (i, (_, body)) in world.dynamic.iter().enumerate() {
                let b = &world.space.bodies[*body];
                let q = &mut prev[i];
                let d = (sq(b.px - q[0]) + sq(b.py - q[1])).sqrt();
                let a = (b.a - q[2]).abs();
                if d + a * reach[i] > point {
                    point = d + a * reach[i];
                }
                *q = [b.px, b.py, b.a];
            }
            let still = point < REST_SPEED * STEP_TIME;
            rest = if still && !goal.running() { rest + 1 } else { 0 };
            if rest >= rest_steps && loop_t < opts.max_time {
                stopped_early = true;
                break;
            }
        }
    }
    Ok(RunOutcome {
        success,
        time: if stopped_early { timeout_time(opts.max_time) } else { loop_t },
        min_distance,
        steps,
        stopped_early,
        final_state: if opts.final_state {
            Some(
                world
                    .dynamic
                    .iter()
                    .map(|(n, b)| {
                        (n.clone(), world.space.bodies[*b].px, world.space.bodies[*b].py, world.space.bodies[*b].a)
                    })
                    .collect(),
            )
        } else {
            None
        },
        path: frames.map(|f| (world.dynamic.iter().map(|(n, _)| n.clone()).collect(), f)),
    })
}

/// A built world with its goal, ready to run (no noise).
pub fn prepare(level: &Level, objects: &[Obj], tool: Option<&[Vec<f64>]>) -> Result<(World, Goal), String> {
    let mut world = scene::build_with(level, objects, tool)?;
    let goal = make_goal(&world, level.gcond.as_ref())?;
    if let Some(h) = goal.handler() {
        world.space.add_handler(h);
    }
    Ok((world, goal))
}
