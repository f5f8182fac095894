//! Floating bases (Pinocchio's free-flyer) against Pinocchio's numbers by every route: the
//! reference interpreter and the traced graphs (`dyngen eval --base floating`) on six legged
//! robots and humanoids, the compiled modules of two quadrupeds (f64 and f32, with
//! `integrate` and `difference`); then what a free body must do whatever the numbers: the
//! generator's graphs against the reference on random floating trees, `dM/dt = C + C^T`,
//! forward dynamics inverting inverse dynamics, and momentum and energy kept in free flight.
//! Fixtures: tests/fixtures/pinocchio/floating (README there).

#[allow(dead_code)]
mod compiled {
    include!(concat!(env!("OUT_DIR"), "/floating.rs"));
}

use dyngen::reference::floating as reference;
use dyngen::{LoadOptions, Robot, System};
use dyngen_tests::assert_close;
use serde_json::Value;
use std::path::{Path, PathBuf};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures")
}

const FLOATING: LoadOptions = LoadOptions {
    repair_inertia: false,
    floating_base: true,
};

/// Each fixture and its URDF (under example-robot-data).
const FIXTURES: &[(&str, &str)] = &[
    ("solo12", "solo_description/robots/solo12.urdf"),
    ("anymal_b", "anymal_b_simple_description/robots/anymal.urdf"),
    ("anymal_c", "anymal_c_simple_description/urdf/anymal.urdf"),
    ("go1", "go1_description/urdf/go1.urdf"),
    ("g1_29dof", "g1_description/urdf/g1_29dof_rev_1_0.urdf"),
    ("talos_reduced", "talos_data/robots/talos_reduced.urdf"),
];

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn flat(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("rows")
        .iter()
        .flat_map(floats)
        .collect()
}

/// A fixture with its robot, and the map between Pinocchio's coordinates and ours: the
/// base's come first in both, the joints are matched by name.
struct Fixture {
    name: &'static str,
    urdf: PathBuf,
    robot: Robot,
    states: Vec<Value>,
    /// `joint[i]`: our index of Pinocchio's joint `i`.
    joint: Vec<usize>,
}

impl Fixture {
    fn load(name: &'static str, urdf: &str) -> Fixture {
        let text = std::fs::read_to_string(
            fixtures()
                .join("pinocchio/floating")
                .join(format!("{name}.json")),
        )
        .expect("fixture");
        let fixture: Value = serde_json::from_str(&text).expect("fixture JSON");
        let urdf = fixtures().join("example-robot-data").join(urdf);
        let robot = match dyngen::load_path_with(&urdf, &FLOATING) {
            Ok(l) => dyngen_tests::robot(l.system),
            Err(e) => panic!("{name}: {e}"),
        };
        let ours = robot.joint_names();
        let joint: Vec<usize> = (fixture["joint_names"].as_array().expect("names").iter())
            .map(|n| {
                let n = n.as_str().expect("name");
                ours.iter()
                    .position(|o| *o == n)
                    .unwrap_or_else(|| panic!("{name}: joint {n} missing"))
            })
            .collect();
        assert_eq!(joint.len(), robot.dof(), "{name}: DOF");
        Fixture {
            name,
            urdf,
            robot,
            states: fixture["states"].as_array().expect("states").clone(),
            joint,
        }
    }

    /// Our index of Pinocchio's rate (or configuration, `base` 7) index `i`.
    fn ours(&self, i: usize, base: usize) -> usize {
        if i < base {
            i
        } else {
            base + self.joint[i - base]
        }
    }

    /// A vector of Pinocchio's in our order.
    fn to_ours(&self, v: &[f64], base: usize) -> Vec<f64> {
        let mut out = vec![0.0; v.len()];
        for (i, &x) in v.iter().enumerate() {
            out[self.ours(i, base)] = x;
        }
        out
    }

    /// A vector of ours in Pinocchio's order.
    fn to_peer(&self, v: &[f64], base: usize) -> Vec<f64> {
        (0..v.len()).map(|i| v[self.ours(i, base)]).collect()
    }

    /// A square `NV x NV` matrix of ours (row-major) in Pinocchio's order.
    fn matrix_to_peer(&self, m: &[f64]) -> Vec<f64> {
        let n = self.robot.nv();
        let mut out = Vec::with_capacity(n * n);
        for i in 0..n {
            for j in 0..n {
                out.push(m[self.ours(i, 6) * n + self.ours(j, 6)]);
            }
        }
        out
    }

    /// A `6 x NV` matrix of ours (row-major) with its columns in Pinocchio's order.
    fn columns_to_peer(&self, m: &[f64]) -> Vec<f64> {
        m.chunks(self.robot.nv())
            .flat_map(|row| self.to_peer(row, 6))
            .collect()
    }

    /// A state's `(q, v, a, tau)` in our order.
    fn state(&self, s: &Value) -> [Vec<f64>; 4] {
        [
            self.to_ours(&floats(&s["q_pinocchio"]), 7),
            self.to_ours(&floats(&s["v"]), 6),
            self.to_ours(&floats(&s["a"]), 6),
            self.to_ours(&floats(&s["tau"]), 6),
        ]
    }
}

/// `dyngen eval --base floating --no-friction` on the fixture's states with `backend`,
/// compared with every Pinocchio quantity.
fn check_eval(f: &Fixture, backend: &str) {
    let states: Vec<Value> = (f.states.iter())
        .map(|s| {
            let [q, qd, qdd, tau] = f.state(s);
            serde_json::json!({ "q": q, "qd": qd, "qdd": qdd, "tau": tau })
        })
        .collect();
    let file = std::env::temp_dir().join(format!(
        "dyngen-floating-{}-{backend}-{}.json",
        f.name,
        std::process::id()
    ));
    std::fs::write(&file, serde_json::to_string(&states).unwrap()).unwrap();
    let args: Vec<String> = [
        "eval",
        f.urdf.to_str().unwrap(),
        "--base",
        "floating",
        "--states",
        file.to_str().unwrap(),
        "--no-friction",
        "--frames",
        "--backend",
        backend,
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let mut out = Vec::new();
    dyngen::cli::run(&args, &mut out).unwrap_or_else(|e| panic!("{}", e.message));
    std::fs::remove_file(&file).ok();
    let result: Value = serde_json::from_slice(&out).expect("eval JSON");
    assert_eq!(result["nq"].as_u64(), Some(f.robot.nq() as u64));
    assert_eq!(result["nv"].as_u64(), Some(f.robot.nv() as u64));
    for (k, (peer, ours)) in f
        .states
        .iter()
        .zip(result["states"].as_array().unwrap())
        .enumerate()
    {
        let what = |q: &str| format!("{} ({backend}) state {k}: {q}", f.name);
        let tol = 1e-10;
        for (key, theirs) in [("M", "M"), ("C", "C")] {
            let mine = f.matrix_to_peer(&flat(&ours[key]));
            assert_close(&what(key), &mine, &flat(&peer[theirs]), tol);
        }
        for (key, theirs) in [("G", "g"), ("tau", "tau_rnea"), ("qdd", "qdd_aba")] {
            let mine = f.to_peer(&floats(&ours[key]), 6);
            assert_close(&what(key), &mine, &floats(&peer[theirs]), tol);
        }
        for key in ["kinetic_energy", "potential_energy"] {
            let (mine, theirs) = (ours[key].as_f64().unwrap(), peer[key].as_f64().unwrap());
            assert_close(&what(key), &[mine], &[theirs], tol);
        }
        let com = floats(&ours["center_of_mass"]);
        assert_close(&what("centre of mass"), &com, &floats(&peer["com"]), tol);
        let a_g = f.columns_to_peer(&flat(&ours["centroidal_momentum_matrix"]));
        assert_close(&what("A_G"), &a_g, &flat(&peer["A_G"]), tol);
        let feet = peer["feet"].as_object().expect("feet");
        assert!(!feet.is_empty());
        for (foot, theirs) in feet {
            let mine = &ours["frames"][foot];
            let what = |x: &str| what(&format!("{foot} {x}"));
            assert_close(
                &what("rotation"),
                &flat(&mine["rotation"]),
                &flat(&theirs["rotation"]),
                tol,
            );
            let origin = floats(&mine["translation"]);
            assert_close(
                &what("origin"),
                &origin,
                &floats(&theirs["translation"]),
                tol,
            );
            let jacobian = f.columns_to_peer(&flat(&mine["jacobian"]));
            let want = flat(&theirs["jacobian_local_world_aligned"]);
            assert_close(&what("Jacobian"), &jacobian, &want, tol);
        }
    }
}

#[test]
fn the_reference_and_the_graphs_agree_with_pinocchio_on_legged_robots_and_humanoids() {
    for (name, urdf) in FIXTURES {
        let f = Fixture::load(name, urdf);
        for backend in ["reference", "graph"] {
            check_eval(&f, backend);
        }
    }
}

/// Quaternions `a` and `b` equal up to sign, and the rest of two configurations equal.
fn assert_same_configuration(what: &str, got: &[f64], want: &[f64], tol: f64) {
    let sign = if got[3..7]
        .iter()
        .zip(&want[3..7])
        .map(|(a, b)| a * b)
        .sum::<f64>()
        < 0.0
    {
        -1.0
    } else {
        1.0
    };
    let mut turned = got.to_vec();
    for x in &mut turned[3..7] {
        *x *= sign;
    }
    assert_close(what, &turned, want, tol);
}

macro_rules! compiled_checks {
    ($module:ident, $name:literal, $urdf:literal) => {{
        use compiled::$module as m;
        let f = Fixture::load($name, $urdf);
        assert_eq!(
            (m::NQ, m::NV, m::DOF),
            (f.robot.nq(), f.robot.nv(), f.robot.dof())
        );
        for (k, s) in f.states.iter().enumerate() {
            let [q, v, a, mut tau] = f.state(s);
            // The URDF's joint damping and friction, which the fixture leaves out.
            let friction = dyngen::reference::friction(&f.robot, &v[6..]);
            let mut friction_peer = f.to_peer(&[&[0.0; 6][..], friction.as_slice()].concat(), 6);
            for (t, f) in tau[6..].iter_mut().zip(friction.iter()) {
                *t += f;
            }
            let (q, v, a, tau): ([f64; m::NQ], [f64; m::NV], [f64; m::NV], [f64; m::NV]) = (
                q.try_into().unwrap(),
                v.try_into().unwrap(),
                a.try_into().unwrap(),
                tau.try_into().unwrap(),
            );
            let what = |x: &str| format!("{} compiled state {k}: {x}", $name);
            let tol = 1e-10;
            let mass = m::mass_matrix(&q).concat();
            assert_close(&what("M"), &f.matrix_to_peer(&mass), &flat(&s["M"]), tol);
            let c = m::coriolis_matrix(&q, &v).concat();
            assert_close(&what("C"), &f.matrix_to_peer(&c), &flat(&s["C"]), tol);
            let g = floats(&s["g"]);
            assert_close(&what("G"), &f.to_peer(&m::gravity(&q), 6), &g, tol);
            let cv: Vec<f64> = (floats(&s["nle"]).iter().zip(&g))
                .map(|(n, g)| n - g)
                .collect();
            assert_close(
                &what("C v"),
                &f.to_peer(&m::coriolis_vector(&q, &v), 6),
                &cv,
                tol,
            );
            let id = m::inverse_dynamics(&q, &v, &a);
            for (x, t) in friction_peer.iter_mut().zip(floats(&s["tau_rnea"])) {
                *x += t;
            }
            assert_close(&what("tau"), &f.to_peer(&id, 6), &friction_peer, tol);
            let fd = m::forward_dynamics(&q, &v, &tau);
            assert_close(
                &what("qdd"),
                &f.to_peer(&fd, 6),
                &floats(&s["qdd_aba"]),
                tol,
            );
            for (got, key) in [
                (m::kinetic_energy(&q, &v), "kinetic_energy"),
                (m::potential_energy(&q), "potential_energy"),
            ] {
                assert_close(&what(key), &[got], &[s[key].as_f64().unwrap()], tol);
            }
            let next = f.to_peer(&m::integrate(&q, &v, 0.1), 7);
            assert_same_configuration(&what("integrate"), &next, &floats(&s["q_next"]), tol);
            let other: [f64; m::NQ] = f.to_ours(&floats(&s["q_other"]), 7).try_into().unwrap();
            let dq = f.to_peer(&m::difference(&q, &other), 6);
            assert_close(&what("difference"), &dq, &floats(&s["dq"]), 1e-9);
            // Single precision: the same numbers to its rounding.
            let narrow = |x: &[f64]| x.iter().map(|&x| x as f32).collect::<Vec<f32>>();
            let widen = |x: &[f32]| x.iter().map(|&x| f64::from(x)).collect::<Vec<f64>>();
            let (q32, v32, a32) = (
                narrow(&q).try_into().unwrap(),
                narrow(&v).try_into().unwrap(),
                narrow(&a).try_into().unwrap(),
            );
            let id32 = widen(&m::f32::inverse_dynamics(&q32, &v32, &a32));
            assert_close(&what("f32 tau"), &id32, &id, 1e-4);
            let next32 = widen(&m::f32::integrate(&q32, &v32, 0.1));
            assert_close(
                &what("f32 integrate"),
                &next32,
                &m::integrate(&q, &v, 0.1),
                1e-5,
            );
        }
    }};
}

#[test]
fn compiled_quadrupeds_agree_with_pinocchio() {
    compiled_checks!(
        floating_solo12,
        "solo12",
        "solo_description/robots/solo12.urdf"
    );
    compiled_checks!(floating_go1, "go1", "go1_description/urdf/go1.urdf");
}

/// A deterministic stream of numbers in `[-1, 1)`.
fn stream(seed: u64) -> impl FnMut() -> f64 {
    let mut rng = dyngen::random::Rng::new(seed);
    move || rng.uniform(-1.0, 1.0)
}

/// A random unit quaternion and position, then `joints` angles.
fn random_configuration(next: &mut impl FnMut() -> f64, joints: usize) -> Vec<f64> {
    let mut quat: Vec<f64> = (0..4).map(|_| next()).collect();
    let norm = quat.iter().map(|x| x * x).sum::<f64>().sqrt();
    quat.iter_mut().for_each(|x| *x /= norm);
    let mut q: Vec<f64> = (0..3).map(|_| next()).collect();
    q.extend(quat);
    q.extend((0..joints).map(|_| 2.0 * next()));
    q
}

#[test]
fn integrate_and_difference_agree_with_the_matrix_exponential_at_every_angle() {
    use compiled::floating_solo12 as m;
    let mut next = stream(17);
    // Turns from round-off to near pi, across the series' switch at 0.1 rad.
    for (k, angle) in [0.0, 1e-9, 1e-4, 0.05, 0.0999, 0.1, 0.1001, 0.5, 2.0, 3.1]
        .iter()
        .enumerate()
    {
        let q: [f64; m::NQ] = random_configuration(&mut next, m::DOF).try_into().unwrap();
        let mut v: Vec<f64> = (0..m::NV).map(|_| next()).collect();
        let w = (v[3] * v[3] + v[4] * v[4] + v[5] * v[5]).sqrt();
        for x in &mut v[3..6] {
            *x *= angle / w;
        }
        let v: [f64; m::NV] = v.try_into().unwrap();
        let what = |x: &str| format!("turn {angle} ({k}): {x}");
        let moved = m::integrate(&q, &v, 1.0);
        let want = reference::integrate(&q, &v, 1.0);
        assert_same_configuration(&what("integrate"), &moved, &want, 1e-13);
        let back = m::difference(&q, &moved);
        assert_close(&what("difference"), &back, &v, 1e-12);
        assert_close(
            &what("reference difference"),
            &reference::difference(&q, &moved),
            &v,
            1e-12,
        );
        // The f32 series and closed forms hold too.
        let narrow = |x: &[f64]| x.iter().map(|&x| x as f32).collect::<Vec<f32>>();
        let (q32, v32) = (
            narrow(&q).try_into().unwrap(),
            narrow(&v).try_into().unwrap(),
        );
        let moved32: Vec<f64> = (m::f32::integrate(&q32, &v32, 1.0).iter())
            .map(|&x| f64::from(x))
            .collect();
        assert_close(&what("f32 integrate"), &moved32, &moved, 1e-5);
    }
}

/// A random floating tree and its traced module (the generator's graphs).
fn random_tree(seed: u64) -> (Robot, Vec<dyngen::generate::trace::Traced>) {
    let text = dyngen::random::random_floating_robot_toml(seed, 8);
    let system = dyngen::load_str(Path::new("random.toml"), &text)
        .unwrap_or_else(|e| panic!("seed {seed}: {e}\n{text}"))
        .system;
    let traced = system.trace();
    (dyngen_tests::robot(system), traced)
}

fn call(traced: &[dyngen::generate::trace::Traced], name: &str, args: &[&[f64]]) -> Vec<f64> {
    dyngen::generate::trace::find(traced, name)
        .call(args)
        .expect("a robot's functions have no guards")
}

#[test]
fn the_graphs_agree_with_the_reference_on_random_floating_trees() {
    for seed in 0..40 {
        let (robot, traced) = random_tree(seed);
        let mut next = stream(seed ^ 0xF10A7);
        let n = robot.dof();
        for k in 0..3 {
            let q = random_configuration(&mut next, n);
            let v: Vec<f64> = (0..n + 6).map(|_| 2.0 * next()).collect();
            let a: Vec<f64> = (0..n + 6).map(|_| 5.0 * next()).collect();
            let what = |x: &str| format!("seed {seed} state {k}: {x}");
            let tol = 1e-9;
            let m = reference::mass_matrix(&robot, &q);
            let rows = |m: &nalgebra::DMatrix<f64>| -> Vec<f64> {
                m.row_iter()
                    .flat_map(|r| r.iter().copied().collect::<Vec<_>>())
                    .collect()
            };
            assert_close(
                &what("M"),
                &call(&traced, "mass_matrix", &[&q]),
                &rows(&m),
                tol,
            );
            assert!(
                m.clone().cholesky().is_some(),
                "{}",
                what("M positive definite")
            );
            let c = reference::coriolis_matrix(&robot, &q, &v);
            assert_close(
                &what("C"),
                &call(&traced, "coriolis_matrix", &[&q, &v]),
                &rows(&c),
                tol,
            );
            let cv = reference::coriolis_vector(&robot, &q, &v);
            let vv = nalgebra::DVector::from_column_slice(&v);
            assert_close(
                &what("C v = Kane's"),
                (&c * &vv).as_slice(),
                cv.as_slice(),
                tol,
            );
            let g = reference::gravity(&robot, &q);
            assert_close(
                &what("G"),
                &call(&traced, "gravity", &[&q]),
                g.as_slice(),
                tol,
            );
            let tau = reference::inverse_dynamics(&robot, &q, &v, &a);
            let id = call(&traced, "inverse_dynamics", &[&q, &v, &a]);
            assert_close(&what("tau"), &id, tau.as_slice(), tol);
            let fd = call(&traced, "forward_dynamics", &[&q, &v, &id]);
            assert_close(&what("FD(ID(a)) = a"), &fd, &a, 1e-8);
            let ke = reference::kinetic_energy(&robot, &q, &v);
            assert_close(
                &what("T"),
                &call(&traced, "kinetic_energy", &[&q, &v]),
                &[ke],
                tol,
            );
            let pe = reference::potential_energy(&robot, &q);
            assert_close(
                &what("V"),
                &call(&traced, "potential_energy", &[&q]),
                &[pe],
                tol,
            );
            // dM/dt = C + C^T, M differentiated along the motion by central differences.
            let h = 1e-6;
            let ahead = reference::integrate(&q, &v, h);
            let behind = reference::integrate(&q, &v, -h);
            let dm = (reference::mass_matrix(&robot, &ahead)
                - reference::mass_matrix(&robot, &behind))
                / (2.0 * h);
            assert_close(
                &what("dM/dt = C + C^T"),
                &rows(&dm),
                &rows(&(&c + c.transpose())),
                1e-6,
            );
            let com = reference::center_of_mass(&robot, &q);
            assert_close(
                &what("com"),
                &call(&traced, "center_of_mass", &[&q]),
                com.as_slice(),
                tol,
            );
            let a_g = reference::centroidal_momentum_matrix(&robot, &q);
            let got = call(&traced, "centroidal_momentum_matrix", &[&q]);
            assert_close(&what("A_G"), &got, &rows(&a_g), tol);
            for frame in 0..robot.frames.len() {
                let what = |x: &str| what(&format!("frame {frame}: {x}"));
                let case = |name: &str, args: &[&[f64]]| {
                    dyngen::generate::trace::find(&traced, name)
                        .call_case(frame, args)
                        .expect("a robot's frames have no guards")
                };
                let (rotation, origin) = reference::frame_pose(&robot, &q, frame);
                let mut pose: Vec<f64> = rotation.transpose().as_slice().to_vec();
                pose.extend(origin.iter());
                assert_close(&what("pose"), &case("frame_pose", &[&q]), &pose, tol);
                let j = reference::frame_jacobian(&robot, &q, frame);
                assert_close(&what("J"), &case("frame_jacobian", &[&q]), &rows(&j), tol);
                let velocity = reference::frame_velocity(&robot, &q, &v, frame);
                let got = case("frame_velocity", &[&q, &v]);
                assert_close(&what("J v"), &got, velocity.as_slice(), tol);
                let bias = reference::frame_bias_acceleration(&robot, &q, &v, frame);
                let got = case("frame_bias_acceleration", &[&q, &v]);
                assert_close(&what("J' v"), &got, bias.as_slice(), tol);
                // J' v is d(J v)/dt with v held: central differences along the motion.
                let ahead = reference::frame_velocity(&robot, &ahead, &v, frame);
                let behind = reference::frame_velocity(&robot, &behind, &v, frame);
                let rate = (ahead - behind) / (2.0 * h);
                assert_close(
                    &what("J' v by differences"),
                    rate.as_slice(),
                    bias.as_slice(),
                    1e-6,
                );
            }
        }
    }
}

/// Classic Runge-Kutta on `(q, v)`, `q` moved on the group by `integrate` of the stage rates.
fn step(
    accelerate: &impl Fn(&[f64], &[f64]) -> Vec<f64>,
    q: &[f64],
    v: &[f64],
    dt: f64,
) -> (Vec<f64>, Vec<f64>) {
    let plus = |v: &[f64], k: &[f64], h: f64| -> Vec<f64> {
        v.iter().zip(k).map(|(v, k)| v + h * k).collect()
    };
    let k1 = accelerate(q, v);
    let v2 = plus(v, &k1, dt / 2.0);
    let k2 = accelerate(&reference::integrate(q, v, dt / 2.0), &v2);
    let v3 = plus(v, &k2, dt / 2.0);
    let k3 = accelerate(&reference::integrate(q, &v2, dt / 2.0), &v3);
    let v4 = plus(v, &k3, dt);
    let k4 = accelerate(&reference::integrate(q, &v3, dt), &v4);
    let mean_v: Vec<f64> = (0..v.len())
        .map(|i| (v[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]) / 6.0)
        .collect();
    let mean_a: Vec<f64> = (0..v.len())
        .map(|i| (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) / 6.0)
        .collect();
    (reference::integrate(q, &mean_v, dt), plus(v, &mean_a, dt))
}

/// The whole robot's momentum in the world: `(M v)` heads with the base-frame momentum about
/// the base origin, turned to world axes and moved to the world origin.
fn world_momentum(traced: &[dyngen::generate::trace::Traced], q: &[f64], v: &[f64]) -> Vec<f64> {
    let n = v.len();
    let m = call(traced, "mass_matrix", &[q]);
    let h: Vec<f64> = (0..6)
        .map(|i| (0..n).map(|j| m[i * n + j] * v[j]).sum())
        .collect();
    let quat = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        q[6], q[3], q[4], q[5],
    ));
    let linear = quat * nalgebra::Vector3::new(h[0], h[1], h[2]);
    let angular = quat * nalgebra::Vector3::new(h[3], h[4], h[5])
        + nalgebra::Vector3::new(q[0], q[1], q[2]).cross(&linear);
    linear.iter().chain(angular.iter()).copied().collect()
}

#[test]
fn free_flight_keeps_momentum_without_gravity_and_energy_with_it() {
    for seed in [3, 11, 29] {
        let text = dyngen::random::random_floating_robot_toml(seed, 6);
        let weightless: String = (text.lines())
            .filter(|l| !l.starts_with("gravity ="))
            .map(|l| match l {
                "base = \"floating\"" => format!("{l}\ngravity = [0, 0, 0]\n"),
                _ => format!("{l}\n"),
            })
            .collect();
        for (text, gravity) in [(weightless, false), (text, true)] {
            let system: System = dyngen::load_str(Path::new("random.toml"), &text)
                .unwrap_or_else(|e| panic!("seed {seed}: {e}"))
                .system;
            let traced = system.trace();
            let robot = dyngen_tests::robot(system.clone());
            // Joint torques that cancel the joints' friction, which would take energy out.
            let accelerate = |q: &[f64], v: &[f64]| {
                let friction = dyngen::reference::friction(&robot, &v[6..]);
                let mut tau = vec![0.0; v.len()];
                for (i, f) in friction.iter().enumerate() {
                    tau[6 + i] = *f;
                }
                call(&traced, "forward_dynamics", &[q, v, &tau])
            };
            let mut next = stream(seed);
            let mut q = random_configuration(&mut next, robot.dof());
            let mut v: Vec<f64> = (0..robot.nv()).map(|_| next()).collect();
            let energy = |q: &[f64], v: &[f64]| {
                call(&traced, "kinetic_energy", &[q, v])[0]
                    + call(&traced, "potential_energy", &[q])[0]
            };
            let (e0, h0) = (energy(&q, &v), world_momentum(&traced, &q, &v));
            for _ in 0..500 {
                (q, v) = step(&accelerate, &q, &v, 1e-3);
            }
            let what = format!("seed {seed}, gravity {gravity}");
            assert_close(&format!("{what}: energy"), &[energy(&q, &v)], &[e0], 1e-7);
            if !gravity {
                let h = world_momentum(&traced, &q, &v);
                assert_close(&format!("{what}: momentum"), &h, &h0, 1e-7);
            }
        }
    }
}

/// A floating base with no joints is one free rigid body (a quadrotor's airframe): Newton and
/// Euler's equations about its centre of mass, by the graphs and by the reference.
#[test]
fn a_free_body_without_joints_floats() {
    let urdf = fixtures().join("example-robot-data/hector_description/robots/quadrotor_base.urdf");
    let system = dyngen::load_path_with(&urdf, &FLOATING)
        .expect("a free body")
        .system;
    let traced = system.trace();
    let robot = dyngen_tests::robot(system);
    assert_eq!((robot.dof(), robot.nq(), robot.nv()), (0, 7, 6));
    let body = *robot.floating().expect("floating");
    let mut next = stream(99);
    for _ in 0..5 {
        let mut q: Vec<f64> = (0..7).map(|_| next()).collect();
        let n = q[3..].iter().map(|x| x * x).sum::<f64>().sqrt();
        q[3..].iter_mut().for_each(|x| *x /= n);
        let (v, tau): (Vec<f64>, Vec<f64>) = (
            (0..6).map(|_| next()).collect(),
            (0..6).map(|_| next()).collect(),
        );
        let m = call(&traced, "mass_matrix", &[&q]);
        assert_close(
            "M",
            &m,
            reference::mass_matrix(&robot, &q).as_slice(),
            1e-14,
        );
        assert_close("M_00 = m", &[m[0]], &[body.mass], 1e-14);
        let a = call(&traced, "forward_dynamics", &[&q, &v, &tau]);
        let want = reference::forward_dynamics(&robot, &q, &v, &tau).expect("SPD");
        assert_close("a", &a, want.as_slice(), 1e-12);
        let id = call(&traced, "inverse_dynamics", &[&q, &v, &a]);
        assert_close("ID(FD)", &id, &tau, 1e-12);
        let com = call(&traced, "center_of_mass", &[&q]);
        let r = dyngen::algo::floating::rotation(&dyngen::sym::Numeric, &q[3..7]);
        let c: Vec<f64> = (0..3)
            .map(|i| q[i] + (0..3).map(|k| r[i][k] * body.com[k]).sum::<f64>())
            .collect();
        assert_close("com", &com, &c, 1e-14);
    }
}
