//! vtnative: a native port of the Virtual Tools JS core's physics (chipmunk-js 6.1.1 as the
//! core runs it), reproducing its trajectories bit for bit. This first step ports the stepping
//! only (no rules, no noise); see docs/native.md.

pub mod cp;
pub mod scene;
pub mod trig;

#[cfg(feature = "python")]
mod python {
    use crate::scene::{self, Kind, Level, Obj};
    use pyo3::exceptions::PyValueError;
    use pyo3::prelude::*;
    use pyo3::types::{PyDict, PyList};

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
            "Segment" => Kind::Segment,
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
            Ok(PyLevel {
                level: Level {
                    objects,
                    blocks: get(spec, "blocks")?,
                    tools,
                    gravity: get(spec, "gravity")?,
                    friction: get(&defaults, "friction")?,
                    elasticity: get(&defaults, "elasticity")?,
                },
            })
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

    #[pymodule]
    fn vtnative(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add_class::<PyLevel>()?;
        m.add("ENGINE", "chipmunk-js 6.1.1 stepping, ported to Rust (vtnative)")?;
        Ok(())
    }
}
