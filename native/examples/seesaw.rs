// Profiling aid: SeeSaw (tools/levels Original) with obj3 at a few positions, stepped 20 s.
use vtnative::scene::{self, Kind, Level, Obj};
fn poly(name: &str, v: &[f64], density: f64) -> Obj {
    Obj {
        name: name.into(),
        kind: Kind::Poly(v.to_vec()),
        density,
        dynamic: density != 0.0,
        friction: 0.5,
        elasticity: 0.5,
        velocity: None,
    }
}
fn main() {
    let pts = vec![[440.0, 80.0], [440.0, 2.0], [540.0, 2.0], [540.0, 80.0]];
    let objects = vec![
        poly("_LeftWall", &[-1., -1., -1., 601., 1., 601., 1., -1.], 0.0),
        poly("_BottomWall", &[-1., -1., -1., 1., 601., 1., 601., -1.], 0.0),
        poly("_RightWall", &[599., -1., 599., 601., 601., 601., 601., -1.], 0.0),
        poly("_TopWall", &[-1., 599., -1., 601., 601., 601., 601., 599.], 0.0),
        poly("Slope", &[0., 0., 0., 250., 200., 120., 200., 0.], 0.0),
        poly("SeeSaw", &[220., 90., 220., 110., 420., 110., 420., 90.], 1.0),
        Obj {
            name: "Goal".into(),
            kind: Kind::Container {
                walls: scene::container_walls(&pts, 5.0),
                sensor: scene::container_sensor(&pts),
                points: pts,
                r: 5.0,
            },
            density: 0.0,
            dynamic: false,
            friction: 0.5,
            elasticity: 0.5,
            velocity: None,
        },
        Obj {
            name: "Ball".into(),
            kind: Kind::Ball { x: 30.0, y: 270.0, r: 20.0 },
            density: 1.0,
            dynamic: true,
            friction: 0.5,
            elasticity: 0.5,
            velocity: None,
        },
    ];
    let level = Level {
        block_names: Vec::new(),
        gcond: None,
        objects,
        blocks: vec![],
        tools: vec![("obj3".into(), vec![vec![-40., -20., -40., 20., 40., 20., 40., -20.]])],
        gravity: 200.0,
        friction: 0.5,
        elasticity: 0.5,
    };
    let n: usize = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(200);
    let t0 = std::time::Instant::now();
    let mut acc = 0.0;
    for k in 0..n {
        let x = 250.0 + (k % 20) as f64 * 10.0;
        let polys = scene::tool_polys(&level, "obj3", x, 300.0).unwrap();
        let mut w = scene::build(&level, Some(&polys)).unwrap();
        scene::run(&mut w, 20.0, 0.1, 0.01, |_| {});
        acc += w.space.bodies[w.dynamic[0].1].px;
    }
    println!("{:.3} ms per run ({acc})", t0.elapsed().as_secs_f64() * 1e3 / n as f64);
}
