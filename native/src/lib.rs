//! vtnative: a native port of the Virtual Tools JS core (chipmunk-js 6.1.1 as the core runs
//! it, and the game's rules on top), reproducing its outcomes bit for bit; see native/README.md.

pub mod cp;
pub mod cp7;
pub mod geometry;
pub mod legality;
pub mod noise;
pub mod rng;
pub mod rules;
pub mod scene;
pub mod trig;

#[cfg(feature = "python")]
mod python {
    use crate::legality;
    use crate::rules;
    use crate::scene::{self, GCond, Kind, Level, Obj};
    use pyo3::exceptions::PyValueError;
    use pyo3::prelude::*;
    use pyo3::types::{PyBytes, PyDict, PyList};
    use std::time::Instant;

    /// The instant `seconds` from now; None (no deadline) for a timeout too long to represent, such as
    /// 1e300 s, which `Duration::from_secs_f64` would panic on (the node worker treats it as none).
    fn deadline_after(seconds: f64) -> Option<Instant> {
        std::time::Duration::try_from_secs_f64(seconds.max(0.0)).ok().and_then(|d| Instant::now().checked_add(d))
    }

    fn err(e: String) -> PyErr {
        PyValueError::new_err(e)
    }

    fn get<'py, T: FromPyObject<'py>>(d: &Bound<'py, PyDict>, key: &str) -> PyResult<T> {
        match d.get_item(key)? {
            Some(v) => v.extract(),
            None => Err(err(format!("missing key {key}"))),
        }
    }

    fn points(v: Vec<Vec<f64>>) -> Vec<[f64; 2]> {
        v.into_iter().map(|p| [p[0], p[1]]).collect()
    }

    fn object(d: &Bound<'_, PyDict>) -> PyResult<Obj> {
        let kind: String = get(d, "type")?;
        let k = match kind.as_str() {
            "Poly" => Kind::Poly(get(d, "verts")?),
            "Goal" => Kind::Goal(get(d, "verts")?),
            "Ball" => {
                let pos: (f64, f64) = get(d, "position")?;
                Kind::Ball { x: pos.0, y: pos.1, r: get(d, "radius")? }
            }
            "Segment" => {
                let a: (f64, f64) = get(d, "p1")?;
                let b: (f64, f64) = get(d, "p2")?;
                Kind::Segment { a: [a.0, a.1], b: [b.0, b.1], r: get(d, "radius")? }
            }
            "Compound" => Kind::Compound(get(d, "polys")?),
            "Container" => {
                let pts = points(get(d, "points")?);
                let r: f64 = get(d, "radius")?;
                let walls = scene::container_walls(&pts, r);
                let sensor = scene::container_sensor(&pts);
                Kind::Container { points: pts, r, walls, sensor }
            }
            other => return Err(err(format!("unknown type {other}"))),
        };
        Ok(Obj {
            name: get(d, "name")?,
            kind: k,
            density: get(d, "density")?,
            dynamic: get(d, "dynamic")?,
            friction: get(d, "friction")?,
            elasticity: get(d, "elasticity")?,
            velocity: get(d, "velocity")?,
        })
    }

    /// A prepared level (the JS core's prepareLevel, done in Python: numbers coerced, flat
    /// vertex lists); the container geometry is computed here as level.js computes it.
    #[pyclass(name = "Level", module = "vtnative", frozen)]
    struct PyLevel {
        level: Level,
        /// the placement rules' view of the level, built on first use
        rules: std::sync::OnceLock<Result<legality::Rules, String>>,
    }

    type Row = (String, f64, f64, f64, f64, f64, f64);

    fn rows(world: &scene::World) -> Vec<Row> {
        world
            .dynamic
            .iter()
            .map(|(n, b)| {
                let s = scene::state_of(&world.space, *b);
                (n.clone(), s.0, s.1, s.2, s.3, s.4, s.5)
            })
            .collect()
    }

    impl PyLevel {
        fn check_one(&self, tool: &str, x: f64, y: f64, rule: &str) -> PyResult<legality::Legality> {
            let rules =
                self.rules.get_or_init(|| legality::Rules::new(&self.level)).as_ref().map_err(|e| err(e.clone()))?;
            rules.check(&self.level, tool, x, y, rule).map_err(err)
        }

        /// `check_one` at each position of `xy` (f64 pairs, native-endian), the GIL released.
        fn check_positions(
            &self,
            py: Python<'_>,
            tool: &str,
            xy: &[u8],
            rule: &str,
        ) -> PyResult<Vec<legality::Legality>> {
            if !xy.len().is_multiple_of(16) {
                return Err(err(format!("positions: {} bytes is not a whole number of (x, y) f64 pairs", xy.len())));
            }
            let rules =
                self.rules.get_or_init(|| legality::Rules::new(&self.level)).as_ref().map_err(|e| err(e.clone()))?;
            let level = &self.level;
            py.allow_threads(|| {
                xy.chunks_exact(16)
                    .map(|p| {
                        let x = f64::from_ne_bytes(p[..8].try_into().unwrap());
                        let y = f64::from_ne_bytes(p[8..].try_into().unwrap());
                        rules.check(level, tool, x, y, rule)
                    })
                    .collect::<Result<Vec<_>, String>>()
            })
            .map_err(err)
        }

        fn world(&self, tool: Option<&str>, x: f64, y: f64) -> PyResult<scene::World> {
            let polys = match tool {
                Some(t) => Some(scene::tool_polys(&self.level, t, x, y).map_err(err)?),
                None => None,
            };
            scene::build(&self.level, polys.as_deref()).map_err(err)
        }
    }

    #[pymethods]
    impl PyLevel {
        #[new]
        fn new(spec: &Bound<'_, PyDict>) -> PyResult<Self> {
            let objs: Bound<'_, PyList> = get(spec, "objects")?;
            let mut objects = Vec::with_capacity(objs.len());
            for o in objs.iter() {
                objects.push(object(o.downcast::<PyDict>()?)?);
            }
            let tools_d: Bound<'_, PyDict> = get(spec, "tools")?;
            let mut tools = Vec::new();
            for (k, v) in tools_d.iter() {
                tools.push((k.extract::<String>()?, v.extract::<Vec<Vec<f64>>>()?));
            }
            let defaults: Bound<'_, PyDict> = get(spec, "defaults")?;
            let gcond = match spec.get_item("gcond")? {
                Some(g) if !g.is_none() => {
                    let g = g.downcast::<PyDict>()?;
                    let opt = |k: &str| -> PyResult<Option<String>> {
                        match g.get_item(k)? {
                            Some(v) if !v.is_none() => Ok(Some(v.extract()?)),
                            _ => Ok(None),
                        }
                    };
                    let list = |k: &str| -> PyResult<Vec<String>> {
                        match g.get_item(k)? {
                            Some(v) if !v.is_none() => v.extract(),
                            _ => Ok(Vec::new()),
                        }
                    };
                    Some(GCond {
                        kind: opt("type")?.unwrap_or_default(),
                        goal: opt("goal")?.unwrap_or_else(|| "undefined".into()),
                        obj: opt("obj")?,
                        objlist: list("objlist")?,
                        exclusions: list("exclusions")?,
                        duration: get(g, "duration")?,
                    })
                }
                _ => None,
            };
            Ok(PyLevel {
                level: Level {
                    objects,
                    blocks: get(spec, "blocks")?,
                    block_names: get(spec, "block_names")?,
                    tools,
                    gravity: get(spec, "gravity")?,
                    friction: get(&defaults, "friction")?,
                    elasticity: get(&defaults, "elasticity")?,
                    gcond,
                },
                rules: std::sync::OnceLock::new(),
            })
        }

        /// One placement as the JS core's `simulate` runs it (tool None: nothing placed), with
        /// the options of an engine request; returns the core's result as a dict. The GIL is
        /// released while stepping; every 16 world steps the run checks for a pending signal
        /// (KeyboardInterrupt) and for `deadline` (seconds of time.monotonic-like clock from
        /// now, raising TimeoutError).
        #[pyo3(signature = (tool, x, y, max_time=20.0, stop_early=true, record_path=false, final_state=true, timeout=None, skip_legality=false, rule="chipmunk7", noise=None, seed=0))]
        #[allow(clippy::too_many_arguments)]
        fn simulate<'py>(
            &self,
            py: Python<'py>,
            tool: Option<&str>,
            x: f64,
            y: f64,
            max_time: f64,
            stop_early: bool,
            record_path: bool,
            final_state: bool,
            timeout: Option<f64>,
            skip_legality: bool,
            rule: &str,
            noise: Option<&Bound<'py, PyDict>>,
            seed: u32,
        ) -> PyResult<Bound<'py, PyDict>> {
            if !(max_time > 0.0 && max_time <= rules::MAX_TIME) {
                return Err(err(format!("maxTime must be in (0, 600] world seconds, got {max_time}")));
            }
            let opts = rules::Options { max_time, stop_early, record_path, final_state };
            let job = Job { tool: tool.map(str::to_string), x, y, noise: noise.map(parse_noise).transpose()?, seed };
            let deadline = timeout.and_then(deadline_after);
            let out = py.allow_threads(|| self.run_job(&job, &opts, !skip_legality, rule, deadline));
            match out {
                Ok(o) => job_dict(py, &o),
                Err(e) => Err(run_error(e)),
            }
        }

        /// A batch of placements, each as `simulate` runs it, with the GIL released for the
        /// whole batch (the placement rule, the noise and the stepping of every job); the
        /// results in the jobs' order. `jobs` are (tool, x, y, noise, seed); `timeout` bounds
        /// the whole batch. A failing job raises ValueError((index, message)).
        #[pyo3(signature = (jobs, max_time=20.0, stop_early=true, record_path=false, final_state=true, timeout=None, skip_legality=false, rule="chipmunk7"))]
        #[allow(clippy::too_many_arguments)]
        fn simulate_many<'py>(
            &self,
            py: Python<'py>,
            jobs: Vec<BatchJob<'py>>,
            max_time: f64,
            stop_early: bool,
            record_path: bool,
            final_state: bool,
            timeout: Option<f64>,
            skip_legality: bool,
            rule: &str,
        ) -> PyResult<Vec<Bound<'py, PyDict>>> {
            if !(max_time > 0.0 && max_time <= rules::MAX_TIME) {
                return Err(err(format!("maxTime must be in (0, 600] world seconds, got {max_time}")));
            }
            let opts = rules::Options { max_time, stop_early, record_path, final_state };
            let mut batch = Vec::with_capacity(jobs.len());
            for (i, (tool, x, y, noise, seed)) in jobs.into_iter().enumerate() {
                let noise = noise.as_ref().map(parse_noise).transpose().map_err(|e| indexed(py, i, e))?;
                batch.push(Job { tool, x, y, noise, seed });
            }
            let deadline = timeout.and_then(deadline_after);
            let outs: Result<Vec<JobOut>, (usize, String)> = py.allow_threads(|| {
                batch
                    .iter()
                    .enumerate()
                    .map(|(i, job)| {
                        if deadline.is_some_and(|d| Instant::now() > d) {
                            return Err((i, "TIMEOUT".to_string()));
                        }
                        self.run_job(job, &opts, !skip_legality, rule, deadline).map_err(|e| (i, e))
                    })
                    .collect()
            });
            match outs {
                Ok(v) => v.iter().map(|o| job_dict(py, o)).collect(),
                Err((i, e)) if e != "TIMEOUT" && e != "INTERRUPT" => Err(PyValueError::new_err((i, e))),
                Err((_, e)) => Err(run_error(e)),
            }
        }

        /// legality.js `checkPlacement`: {legal, reason, object}.
        #[pyo3(signature = (tool, x, y, rule="chipmunk7"))]
        fn check<'py>(&self, py: Python<'py>, tool: &str, x: f64, y: f64, rule: &str) -> PyResult<Bound<'py, PyDict>> {
            let l = self.check_one(tool, x, y, rule)?;
            let d = PyDict::new(py);
            d.set_item("legal", l.legal)?;
            d.set_item("reason", l.reason)?;
            d.set_item("object", l.object)?;
            Ok(d)
        }

        /// The placement rule for `tool` at many positions, the GIL released: `xy` holds the
        /// positions as native-endian f64 pairs (numpy's `tobytes` of an (n, 2) array); returns one
        /// byte per position (1 where legal), and each position's reason and blocking object
        /// (None where legal), as `check` gives them.
        #[pyo3(signature = (tool, xy, rule="chipmunk7"))]
        #[allow(clippy::type_complexity)]
        fn check_xy<'py>(
            &self,
            py: Python<'py>,
            tool: &str,
            xy: &[u8],
            rule: &str,
        ) -> PyResult<(Bound<'py, PyBytes>, Vec<Option<&'static str>>, Vec<Option<String>>)> {
            let out = self.check_positions(py, tool, xy, rule)?;
            let legal: Vec<u8> = out.iter().map(|l| l.legal as u8).collect();
            let reasons = out.iter().map(|l| l.reason).collect();
            let objects = out.into_iter().map(|l| l.object).collect();
            Ok((PyBytes::new(py, &legal), reasons, objects))
        }

        /// `check_xy`'s verdicts alone: one byte per position, 1 where legal.
        #[pyo3(signature = (tool, xy, rule="chipmunk7"))]
        fn legal_mask<'py>(&self, py: Python<'py>, tool: &str, xy: &[u8], rule: &str) -> PyResult<Bound<'py, PyBytes>> {
            let out = self.check_positions(py, tool, xy, rule)?;
            let legal: Vec<u8> = out.iter().map(|l| l.legal as u8).collect();
            Ok(PyBytes::new(py, &legal))
        }

        /// Steps the level with `tool` placed at (x, y) (None: nothing placed) for `max_time`
        /// world seconds on the original clock; returns every dynamic body's final
        /// (name, x, y, angle, vx, vy, w).
        #[pyo3(signature = (tool, x, y, max_time=20.0))]
        fn run(&self, py: Python<'_>, tool: Option<&str>, x: f64, y: f64, max_time: f64) -> PyResult<Vec<Row>> {
            let mut world = self.world(tool, x, y)?;
            py.allow_threads(|| scene::run(&mut world, max_time, 0.1, 0.01, |_| {}));
            Ok(rows(&world))
        }

        /// The same run, with every dynamic body's state after each world step.
        #[pyo3(signature = (tool, x, y, max_time=20.0))]
        fn trace(&self, tool: Option<&str>, x: f64, y: f64, max_time: f64) -> PyResult<Vec<Vec<Row>>> {
            let mut world = self.world(tool, x, y)?;
            let mut out = Vec::new();
            scene::run(&mut world, max_time, 0.1, 0.01, |w| out.push(rows(w)));
            Ok(out)
        }

        /// Runs the same placement `repeat` times in the extension and returns the seconds of
        /// each (build and stepping): the native side's own time, without Python's call cost.
        #[pyo3(signature = (tool, x, y, max_time=20.0, repeat=1))]
        fn time(
            &self,
            py: Python<'_>,
            tool: Option<&str>,
            x: f64,
            y: f64,
            max_time: f64,
            repeat: usize,
        ) -> PyResult<Vec<f64>> {
            let polys = match tool {
                Some(t) => Some(scene::tool_polys(&self.level, t, x, y).map_err(err)?),
                None => None,
            };
            let level = &self.level;
            py.allow_threads(|| {
                let mut out = Vec::with_capacity(repeat);
                for _ in 0..repeat {
                    let t0 = std::time::Instant::now();
                    let mut world = scene::build(level, polys.as_deref()).map_err(err)?;
                    scene::run(&mut world, max_time, 0.1, 0.01, |_| {});
                    out.push(t0.elapsed().as_secs_f64());
                }
                Ok(out)
            })
        }
    }

    thread_local! {
        static INTERRUPT: std::cell::RefCell<Option<PyErr>> = const { std::cell::RefCell::new(None) };
    }

    /// A job of `simulate_many` as Python hands it: (tool, x, y, noise, seed).
    type BatchJob<'py> = (Option<String>, f64, f64, Option<Bound<'py, PyDict>>, u32);

    /// One placement of a request: the tool (None: nothing placed), its position, its noise.
    struct Job {
        tool: Option<String>,
        x: f64,
        y: f64,
        noise: Option<crate::noise::Noise>,
        seed: u32,
    }

    enum JobOut {
        Illegal(legality::Legality),
        Ran(rules::RunOutcome),
    }

    fn parse_noise(nd: &Bound<'_, PyDict>) -> PyResult<crate::noise::Noise> {
        let f = |k: &str| -> PyResult<f64> {
            match nd.get_item(k)? {
                Some(v) if !v.is_none() => v.extract(),
                _ => Ok(0.0),
            }
        };
        Ok(crate::noise::Noise {
            collision_direction: f("collision_direction")?,
            collision_elasticity: f("collision_elasticity")?,
            position_static: f("position_static")?,
            position_moving: f("position_moving")?,
            gravity: f("gravity")?,
            object_density: f("object_density")?,
            object_friction: f("object_friction")?,
            object_elasticity: f("object_elasticity")?,
        })
    }

    fn indexed(py: Python<'_>, i: usize, e: PyErr) -> PyErr {
        PyValueError::new_err((i, e.value(py).to_string()))
    }

    /// A run's error as Python's: the pending signal's exception, TimeoutError, ValueError.
    fn run_error(e: String) -> PyErr {
        if e == "INTERRUPT" {
            return INTERRUPT.with(|c| c.borrow_mut().take()).unwrap_or_else(|| err(e));
        }
        if e == "TIMEOUT" {
            return pyo3::exceptions::PyTimeoutError::new_err("the simulation ran past its timeout");
        }
        err(e)
    }

    fn job_dict<'py>(py: Python<'py>, o: &JobOut) -> PyResult<Bound<'py, PyDict>> {
        match o {
            JobOut::Ran(r) => outcome_dict(py, r),
            JobOut::Illegal(l) => {
                let d = PyDict::new(py);
                d.set_item("legal", false)?;
                d.set_item("reason", l.reason)?;
                d.set_item("blocker", l.object.clone())?;
                d.set_item("success", false)?;
                Ok(d)
            }
        }
    }

    impl PyLevel {
        /// One job without the GIL: the placement rule (unless `check` is false), the noise
        /// in the core's order, then the run with its signal and deadline checks.
        fn run_job(
            &self,
            job: &Job,
            opts: &rules::Options,
            check: bool,
            rule: &str,
            deadline: Option<Instant>,
        ) -> Result<JobOut, String> {
            if let (Some(t), true) = (job.tool.as_deref(), check) {
                let rules =
                    self.rules.get_or_init(|| legality::Rules::new(&self.level)).as_ref().map_err(|e| e.clone())?;
                let l = rules.check(&self.level, t, job.x, job.y, rule)?;
                if !l.legal {
                    return Ok(JobOut::Illegal(l));
                }
            }
            let polys = match job.tool.as_deref() {
                Some(t) => Some(scene::tool_polys(&self.level, t, job.x, job.y)?),
                None => None,
            };
            let (mut world, mut goal) = match &job.noise {
                None => rules::prepare(&self.level, &self.level.objects, polys.as_deref())?,
                Some(nz) => {
                    let mut rng = crate::rng::Rng::new(job.seed);
                    let g = crate::noise::gravity_factor(nz, &mut rng);
                    let (mut world, goal) = if nz.position_static > 0.0 || nz.position_moving > 0.0 {
                        let (objs, tool) =
                            crate::noise::perturb_positions(&self.level.objects, polys.as_deref(), nz, &mut rng)?;
                        rules::prepare(&self.level, &objs, tool.as_deref())?
                    } else {
                        rules::prepare(&self.level, &self.level.objects, polys.as_deref())?
                    };
                    crate::noise::apply_noise(&mut world, nz, rng, g);
                    (world, goal)
                }
            };
            rules::run(&mut world, &mut goal, opts, || {
                if let Some(d) = deadline {
                    if Instant::now() > d {
                        return Err("TIMEOUT".into());
                    }
                }
                Python::with_gil(|py| py.check_signals()).map_err(|e| {
                    INTERRUPT.with(|c| *c.borrow_mut() = Some(e));
                    "INTERRUPT".to_string()
                })
            })
            .map(JobOut::Ran)
        }
    }

    fn outcome_dict<'py>(py: Python<'py>, o: &rules::RunOutcome) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("legal", true)?;
        d.set_item("reason", py.None())?;
        d.set_item("success", o.success)?;
        d.set_item("time", o.time)?;
        // JSON has no infinity: the core's reply carries null
        if o.min_distance.is_finite() {
            d.set_item("min_distance", o.min_distance)?;
        } else {
            d.set_item("min_distance", py.None())?;
        }
        d.set_item("steps", o.steps)?;
        d.set_item("stopped_early", o.stopped_early)?;
        if let Some(f) = &o.final_state {
            let rows: Vec<(String, f64, f64, f64)> = f.clone();
            d.set_item("final", rows)?;
        }
        if let Some((names, frames)) = &o.path {
            let p = PyDict::new(py);
            p.set_item("names", names.clone())?;
            let fr: Vec<Vec<Vec<f64>>> = frames.iter().map(|b| b.iter().map(|s| s.to_vec()).collect()).collect();
            p.set_item("frames", fr)?;
            d.set_item("path", p)?;
        }
        Ok(d)
    }

    #[pymodule]
    fn vtnative(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add_class::<PyLevel>()?;
        m.add("ENGINE", "chipmunk-js 6.1.1 stepping, ported to Rust (vtnative)")?;
        Ok(())
    }
}
