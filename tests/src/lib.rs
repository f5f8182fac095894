//! Helpers shared by the integration tests: tolerant comparison and loading of robots.

pub use dyngen::random::{Rng, random_robot_toml};

use dyngen::generate::Traced;
use dyngen::model::Drive;
use dyngen::parallel::Mechanism;
use dyngen::{Robot, System};
use std::path::Path;

/// This build runs the generated code's `fma` as one fused multiply-add (x86-64 built with the
/// `fma` feature): the run-time-parameter functions then differ by round-off, not bits, from
/// the constant ones, whose folded constants leave other products to fuse.
pub const FUSED_MULTIPLY_ADD: bool = cfg!(all(target_arch = "x86_64", target_feature = "fma"));

/// Loads a description, panicking with the rendered diagnostics if it is invalid.
pub fn load(path: &Path) -> Robot {
    match dyngen::load_path(path) {
        Ok(loaded) => robot(loaded.system),
        Err(e) => panic!("{e}"),
    }
}

/// The robot of a loaded description, panicking on a mechanism.
pub fn robot(system: System) -> Robot {
    match system {
        System::Robot(robot) => robot,
        System::Mechanism(m) => panic!("`{}` is a mechanism, not a robot", m.name),
    }
}

/// Loads a parallel mechanism, panicking with the rendered diagnostics if it is invalid.
pub fn load_mechanism(path: &Path) -> Mechanism {
    match dyngen::load_path(path).map(|l| l.system) {
        Ok(System::Mechanism(m)) => m,
        Ok(System::Robot(r)) => panic!("`{}` is a robot, not a mechanism", r.name),
        Err(e) => panic!("{e}"),
    }
}

/// Loads description text under a made-up path.
pub fn load_text(name: &str, text: &str) -> Robot {
    match dyngen::load_str(Path::new(name), text) {
        Ok(loaded) => robot(loaded.system),
        Err(e) => panic!("{e}\n--- description ---\n{text}"),
    }
}

/// A random configuration inside the joint limits (or in [-pi, pi] without limits).
pub fn random_q(robot: &Robot, rng: &mut Rng) -> Vec<f64> {
    robot
        .joints
        .iter()
        .map(|j| match (j.limits.lower, j.limits.upper) {
            (Some(lo), Some(hi)) => rng.uniform(lo, hi),
            _ => rng.uniform(-std::f64::consts::PI, std::f64::consts::PI),
        })
        .collect()
}

/// `max |a - b| <= tol * max(1, max |b|)`: relative to the size of the expected values.
pub fn assert_close(what: &str, got: &[f64], want: &[f64], tol: f64) {
    assert_eq!(got.len(), want.len(), "{what}: lengths differ");
    let scale = want.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    let err = got
        .iter()
        .zip(want)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(
        err <= tol * scale,
        "{what}: max error {err:e} exceeds {tol:e} x {scale:e}\n got: {got:?}\nwant: {want:?}"
    );
}

/// Function `name` of a traced robot module evaluated on f64, each argument taken from the
/// state by its name (`q`, `qd`, `qdd`, `tau`).
pub fn call(
    traced: &[Traced],
    name: &str,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    tau: &[f64],
) -> Vec<f64> {
    let t = traced
        .iter()
        .find(|t| t.name == name)
        .unwrap_or_else(|| panic!("no function {name}"));
    let args: Vec<&[f64]> = t
        .args
        .iter()
        .map(|a| match a.name {
            "q" => q,
            "qd" => qd,
            "qdd" => qdd,
            "tau" => tau,
            other => panic!("{name} takes {other}"),
        })
        .collect();
    t.call(&args).expect("a robot's functions have no guards")
}

/// The standard parameters as the tests read them off the IR, independently of
/// `algo::parameters`: for each body
/// `[m, m c, I about the body origin (xx, xy, yy, xz, yz, zz)]`, then each joint's nonzero
/// `fv`, `fc`, `Ia` (the rotor's `n^2 I_r`), `mp` (a hydraulic piston's mass), then one
/// scale per constant force.
pub fn standard(robot: &Robot) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    for j in &robot.joints {
        let (m, c, ic) = (j.body.mass, j.body.com, j.body.inertia);
        let cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
        let io = |a: usize, b: usize| ic[a][b] + m * (if a == b { cc } else { 0.0 } - c[a] * c[b]);
        let values = [
            m,
            m * c[0],
            m * c[1],
            m * c[2],
            io(0, 0),
            io(0, 1),
            io(1, 1),
            io(0, 2),
            io(1, 2),
            io(2, 2),
        ];
        for (name, v) in [
            "m", "mx", "my", "mz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz",
        ]
        .iter()
        .zip(values)
        {
            out.push((format!("{}.{name}", j.link), v));
        }
    }
    for j in &robot.joints {
        let a = &j.actuator;
        for (name, v) in [
            ("fv", a.viscous),
            ("fc", a.coulomb),
            ("Ia", a.gear_ratio * a.gear_ratio * a.rotor_inertia),
            ("mp", a.piston_mass()),
        ] {
            if v != 0.0 {
                out.push((format!("{}.{name}", j.name), v));
            }
        }
    }
    for (k, f) in robot.forces.iter().enumerate() {
        out.push((format!("{}.force{k}", robot.joints[f.joint].link), 1.0));
    }
    out
}

/// `robot` with the standard parameters `p` (a massless body must have no first moment).
pub fn with_parameters(robot: &Robot, p: &[f64]) -> Robot {
    let mut out = robot.clone();
    let mut k = 10 * robot.dof();
    for (i, j) in out.joints.iter_mut().enumerate() {
        let b = &p[10 * i..10 * i + 10];
        let m = b[0];
        // A massless body has no first moment either: its inertia is about any point.
        let c = if m == 0.0 {
            [0.0; 3]
        } else {
            [b[1] / m, b[2] / m, b[3] / m]
        };
        let cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
        let io = [[b[4], b[5], b[7]], [b[5], b[6], b[8]], [b[7], b[8], b[9]]];
        j.body.mass = m;
        j.body.com = c;
        j.body.inertia = std::array::from_fn(|x| {
            std::array::from_fn(|y| io[x][y] - m * (if x == y { cc } else { 0.0 } - c[x] * c[y]))
        });
    }
    for j in out.joints.iter_mut() {
        let a = &mut j.actuator;
        if a.viscous != 0.0 {
            a.viscous = p[k];
            k += 1;
        }
        if a.coulomb != 0.0 {
            a.coulomb = p[k];
            k += 1;
        }
        if a.gear_ratio * a.gear_ratio * a.rotor_inertia != 0.0 {
            a.rotor_inertia = p[k] / (a.gear_ratio * a.gear_ratio);
            k += 1;
        }
        if let Drive::Hydraulic { piston_mass, .. } = &mut a.drive
            && *piston_mass != 0.0
        {
            *piston_mass = p[k];
            k += 1;
        }
    }
    for f in out.forces.iter_mut() {
        f.force = f.force.map(|x| x * p[k]);
        k += 1;
    }
    assert_eq!(k, p.len());
    out
}
