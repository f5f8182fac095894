//! Mimic joints (`<mimic joint multiplier offset>`): a robot with mimics has the dynamics of
//! its uncoupled robot (every mimic a coordinate of its own) constrained to
//! `q_full = G q + c`. Each test builds `G` and `c` by hand from the URDF's numbers and holds
//! the generator's graphs, the compiled modules (f64 and f32) and `dyngen eval`'s reference
//! to the uncoupled reference projected here: `G^T M G`, `G^T C G`, `G^T g`, `G^T tau`,
//! `(G^T M G)^-1 (tau - G^T b)`, `J G`, `A_G G`, `G^T (d tau / d q) G`, on a fixed and a
//! floating base. Fixtures: tests/fixtures/mimic/coupled_gripper.urdf (three kinds of
//! mimic on a tree) and example-robot-data's Panda (its second finger).

#[allow(dead_code, clippy::all)]
mod compiled {
    include!(concat!(env!("OUT_DIR"), "/mimic.rs"));
}

use dyngen::generate::trace::{Traced, find};
use dyngen::reference::{self, floating};
use dyngen::{LoadOptions, Robot, System};
use dyngen_tests::{Rng, assert_close};
use nalgebra::{DMatrix, DVector};
use std::path::{Path, PathBuf};

fn fixture(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures")
        .join(path)
}

const GRIPPER: &str = "mimic/coupled_gripper.urdf";
const PANDA: &str = "example-robot-data/panda_description/urdf/panda.urdf";

/// A robot with mimics, its traced module, its uncoupled robot, and `G`, `c` by hand.
struct Case {
    robot: Robot,
    traced: Vec<Traced>,
    uncoupled: Robot,
    /// `d v_full / d v`.
    g: DMatrix<f64>,
    /// The uncoupled joints' positions at `q = 0`.
    c: DVector<f64>,
    base: usize,
}

impl Case {
    fn new(path: &str, floating_base: bool) -> Case {
        let options = LoadOptions {
            floating_base,
            ..LoadOptions::default()
        };
        let system = match dyngen::load_path_with(&fixture(path), &options) {
            Ok(l) => l.system,
            Err(e) => panic!("{path}: {e}"),
        };
        let traced = system.trace();
        let System::Robot(robot) = system else {
            panic!("{path} is a robot")
        };
        // The uncoupled robot: the same file with every mimic treated as its own joint.
        let mut uncoupled = robot.clone();
        for j in &mut uncoupled.joints {
            j.mimic = None;
        }
        let base = if floating_base { 6 } else { 0 };
        let independent: Vec<usize> = (0..robot.joints.len())
            .filter(|&i| robot.joints[i].mimic.is_none())
            .collect();
        let n = robot.joints.len();
        let mut g = DMatrix::zeros(base + n, base + independent.len());
        let mut c = DVector::zeros(n);
        for k in 0..base {
            g[(k, k)] = 1.0;
        }
        for (i, joint) in robot.joints.iter().enumerate() {
            let (leader, k) = match joint.mimic {
                Some(m) => {
                    c[i] = m.offset;
                    (m.joint, m.multiplier)
                }
                None => (i, 1.0),
            };
            let column = independent
                .iter()
                .position(|&j| j == leader)
                .expect("a coordinate");
            g[(base + i, base + column)] = k;
        }
        Case {
            robot,
            traced,
            uncoupled,
            g,
            c,
            base,
        }
    }

    fn nv(&self) -> usize {
        self.g.ncols()
    }

    /// A random state in the coordinates: `(q, v, a, tau)`.
    fn state(&self, rng: &mut Rng) -> [Vec<f64>; 4] {
        let mut q: Vec<f64> = Vec::new();
        if self.base > 0 {
            let quat: Vec<f64> = (0..4).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let norm = quat.iter().map(|x| x * x).sum::<f64>().sqrt();
            q.extend((0..3).map(|_| rng.uniform(-1.0, 1.0)));
            q.extend(quat.iter().map(|x| x / norm));
        }
        q.extend((self.base..self.nv()).map(|_| rng.uniform(-1.5, 1.5)));
        let mut draw = || (0..self.nv()).map(|_| rng.uniform(-1.0, 1.0)).collect();
        [q, draw(), draw(), draw()]
    }

    fn full_q(&self, q: &[f64]) -> Vec<f64> {
        let lead = if self.base > 0 { 7 } else { 0 };
        let joints = self.g.view(
            (self.base, self.base),
            (self.c.len(), self.nv() - self.base),
        );
        let moved = joints * DVector::from_column_slice(&q[lead..]) + &self.c;
        q[..lead]
            .iter()
            .copied()
            .chain(moved.iter().copied())
            .collect()
    }

    fn full_v(&self, v: &[f64]) -> Vec<f64> {
        (&self.g * DVector::from_column_slice(v))
            .as_slice()
            .to_vec()
    }

    fn mass_matrix(&self, q: &[f64]) -> DMatrix<f64> {
        let qf = self.full_q(q);
        let m = match self.base {
            0 => reference::mass_matrix(&self.uncoupled, &qf),
            _ => floating::mass_matrix(&self.uncoupled, &qf),
        };
        self.g.transpose() * m * &self.g
    }

    fn coriolis_matrix(&self, q: &[f64], v: &[f64]) -> DMatrix<f64> {
        let (qf, vf) = (self.full_q(q), self.full_v(v));
        let c = match self.base {
            0 => reference::coriolis_matrix(&self.uncoupled, &qf, &vf),
            _ => floating::coriolis_matrix(&self.uncoupled, &qf, &vf),
        };
        self.g.transpose() * c * &self.g
    }

    fn inverse_dynamics(&self, q: &[f64], v: &[f64], a: &[f64]) -> DVector<f64> {
        let (qf, vf, af) = (self.full_q(q), self.full_v(v), self.full_v(a));
        let tau = match self.base {
            0 => reference::inverse_dynamics(&self.uncoupled, &qf, &vf, &af),
            _ => floating::inverse_dynamics(&self.uncoupled, &qf, &vf, &af),
        };
        self.g.transpose() * tau
    }

    fn forward_dynamics(&self, q: &[f64], v: &[f64], tau: &[f64]) -> DVector<f64> {
        let bias = self.inverse_dynamics(q, v, &vec![0.0; v.len()]);
        let m = self.mass_matrix(q);
        m.cholesky()
            .expect("M positive definite")
            .solve(&(DVector::from_column_slice(tau) - bias))
    }

    fn call(&self, name: &str, args: &[&[f64]]) -> Vec<f64> {
        find(&self.traced, name).call(args).expect("no guards")
    }
}

fn flat(m: &DMatrix<f64>) -> Vec<f64> {
    m.row_iter()
        .flat_map(|r| r.iter().copied().collect::<Vec<_>>())
        .collect()
}

fn cases() -> Vec<(&'static str, Case)> {
    vec![
        ("gripper", Case::new(GRIPPER, false)),
        ("gripper floating", Case::new(GRIPPER, true)),
        ("panda", Case::new(PANDA, false)),
    ]
}

#[test]
fn the_coordinates_leave_the_mimics_out() {
    let case = Case::new(GRIPPER, false);
    assert_eq!(case.robot.joints.len(), 6);
    assert_eq!(case.robot.coordinates(), 3);
    assert_eq!(case.robot.joint_names(), ["j1", "j2", "j5"]);
    assert_eq!(case.robot.mimics(), ["j3", "finger_joint", "tip_joint"]);
    let summary = System::Robot(case.robot.clone()).summary();
    assert!(
        summary.contains("3 DOF") && summary.contains("j3(R, mimic j2 x -0.5 + 0.3)"),
        "{summary}"
    );
    assert!(
        summary.contains("finger_joint(P, mimic j1 x 0.02 + 0.01)"),
        "{summary}"
    );
    let panda = Case::new(PANDA, false);
    assert_eq!(panda.robot.coordinates(), 8);
    assert_eq!(panda.robot.mimics(), ["panda_finger_joint2"]);
    assert_eq!(compiled::mimic_panda::DOF, 8);
    assert_eq!(compiled::mimic_gripper::JOINT_NAMES, ["j1", "j2", "j5"]);
    assert_eq!(compiled::mimic_gripper::joint::J3, 1);
    assert_eq!(compiled::mimic_gripper_floating::NV, 9);
}

#[test]
fn the_dynamics_are_the_uncoupled_robots_projected() {
    let mut rng = Rng::new(17);
    for (name, case) in cases() {
        let coupled = reference::mimic::Coupled::new(&case.robot);
        for s in 0..8 {
            let [q, v, a, tau] = case.state(&mut rng);
            let what = |f: &str| format!("{name} state {s}: {f}");
            let m = case.mass_matrix(&q);
            assert_close(
                &what("M"),
                &case.call("mass_matrix", &[&q]),
                &flat(&m),
                1e-12,
            );
            assert_close(
                &what("M (eval)"),
                &flat(&coupled.mass_matrix(&q)),
                &flat(&m),
                1e-12,
            );
            let c = case.coriolis_matrix(&q, &v);
            let got = case.call("coriolis_matrix", &[&q, &v]);
            assert_close(&what("C"), &got, &flat(&c), 1e-12);
            let cv = case.call("coriolis_vector", &[&q, &v]);
            let zero = vec![0.0; v.len()];
            let want = case.without_gravity().inverse_dynamics(&q, &v, &zero);
            let want: Vec<f64> = (want - case.friction_at(&v)).iter().copied().collect();
            assert_close(&what("C v"), &cv, &want, 1e-12);
            let g = case.inverse_dynamics(&q, &zero, &zero) - case.friction_at(&zero);
            assert_close(
                &what("G"),
                &case.call("gravity", &[&q]),
                g.as_slice(),
                1e-12,
            );
            let id = case.inverse_dynamics(&q, &v, &a);
            let got = case.call("inverse_dynamics", &[&q, &v, &a]);
            assert_close(&what("tau"), &got, id.as_slice(), 1e-12);
            let eval = coupled.inverse_dynamics(&q, &v, &a);
            assert_close(&what("tau (eval)"), eval.as_slice(), id.as_slice(), 1e-12);
            let fd = case.forward_dynamics(&q, &v, &tau);
            let got = case.call("forward_dynamics", &[&q, &v, &tau]);
            assert_close(&what("qdd"), &got, fd.as_slice(), 1e-10);
            let eval = coupled.forward_dynamics(&q, &v, &tau).expect("SPD");
            assert_close(&what("qdd (eval)"), eval.as_slice(), fd.as_slice(), 1e-10);
            let back = case.call("forward_dynamics", &[&q, &v, id.as_slice()]);
            assert_close(&what("FD(ID)"), &back, &a, 1e-9);
            let (qf, vf) = (case.full_q(&q), case.full_v(&v));
            let (kinetic, potential) = match case.base {
                0 => (
                    reference::kinetic_energy(&case.uncoupled, &qf, &vf),
                    reference::potential_energy(&case.uncoupled, &qf),
                ),
                _ => (
                    floating::kinetic_energy(&case.uncoupled, &qf, &vf),
                    floating::potential_energy(&case.uncoupled, &qf),
                ),
            };
            assert_close(
                &what("T"),
                &case.call("kinetic_energy", &[&q, &v]),
                &[kinetic],
                1e-12,
            );
            let vm = DVector::from_column_slice(&v);
            assert_close(
                &what("T = v'Mv/2"),
                &[kinetic],
                &[0.5 * vm.dot(&(&m * &vm))],
                1e-12,
            );
            assert_close(
                &what("V"),
                &case.call("potential_energy", &[&q]),
                &[potential],
                1e-12,
            );
            frames(&case, &what, &q, &v);
        }
    }
}

impl Case {
    /// The uncoupled reference without gravity (for `C v`).
    fn without_gravity(&self) -> Case {
        let mut uncoupled = self.uncoupled.clone();
        uncoupled.gravity = [0.0; 3];
        Case {
            robot: self.robot.clone(),
            traced: Vec::new(),
            uncoupled,
            g: self.g.clone(),
            c: self.c.clone(),
            base: self.base,
        }
    }

    /// `G^T` of the uncoupled robot's joint friction at the mapped rates.
    fn friction_at(&self, v: &[f64]) -> DVector<f64> {
        let vf = self.full_v(v);
        let mut f = DVector::zeros(vf.len());
        let joints = reference::friction(&self.uncoupled, &vf[self.base..]);
        f.rows_mut(self.base, joints.len()).copy_from(&joints);
        self.g.transpose() * f
    }
}

/// Every frame's pose, Jacobian (`J G`) and velocity, and a floating base's A_G (`A_G G`)
/// and centre of mass.
fn frames(case: &Case, what: &dyn Fn(&str) -> String, q: &[f64], v: &[f64]) {
    let (qf, vf) = (case.full_q(q), case.full_v(v));
    for k in 0..case.robot.frames.len() {
        let call =
            |f: &str, args: &[&[f64]]| find(&case.traced, f).call_case(k, args).expect("no guards");
        let (jacobian, velocity, origin) = match case.base {
            0 => (
                reference::frame_jacobian(&case.uncoupled, &qf, k),
                reference::frame_velocity(&case.uncoupled, &qf, &vf, k),
                reference::frame_pose(&case.uncoupled, &qf, k).1,
            ),
            _ => (
                floating::frame_jacobian(&case.uncoupled, &qf, k),
                floating::frame_velocity(&case.uncoupled, &qf, &vf, k),
                floating::frame_pose(&case.uncoupled, &qf, k).1,
            ),
        };
        let name = &case.robot.frames[k].link;
        let j = flat(&(jacobian * &case.g));
        assert_close(
            &what(&format!("J {name}")),
            &call("frame_jacobian", &[q]),
            &j,
            1e-12,
        );
        let got = call("frame_velocity", &[q, v]);
        assert_close(
            &what(&format!("Jv {name}")),
            &got,
            velocity.as_slice(),
            1e-12,
        );
        let got = call("frame_pose", &[q]);
        assert_close(
            &what(&format!("origin {name}")),
            &got[9..],
            origin.as_slice(),
            1e-12,
        );
    }
    if case.base > 0 {
        let ag = floating::centroidal_momentum_matrix(&case.uncoupled, &qf) * &case.g;
        let got = case.call("centroidal_momentum_matrix", &[q]);
        assert_close(&what("A_G"), &got, &flat(&ag), 1e-12);
        let com = floating::center_of_mass(&case.uncoupled, &qf);
        assert_close(
            &what("com"),
            &case.call("center_of_mass", &[q]),
            com.as_slice(),
            1e-12,
        );
    }
}

#[test]
fn derivatives_and_regressors_are_the_coupled_systems() {
    let case = Case::new(GRIPPER, false);
    let model = dyngen::algo::prepare::Model::new(&case.robot);
    let call = |f: &str, args: &[&[f64]]| case.call(f, args);
    let mut rng = Rng::new(5);
    for s in 0..6 {
        let [q, v, a, tau] = case.state(&mut rng);
        let what = |f: &str| format!("state {s}: {f}");
        let (qf, vf, af) = (case.full_q(&q), case.full_v(&v), case.full_v(&a));
        let (dq, dv) = reference::inverse_dynamics_derivatives(&case.uncoupled, &qf, &vf, &af);
        let gt = case.g.transpose();
        let (dq, dv) = (&gt * dq * &case.g, &gt * dv * &case.g);
        let got = call("inverse_dynamics_derivatives", &[&q, &v, &a]);
        let n = case.nv();
        assert_close(&what("dtau/dq"), &got[..n * n], &flat(&dq), 1e-11);
        assert_close(&what("dtau/dqd"), &got[n * n..], &flat(&dv), 1e-11);
        // Forward dynamics: -M^-1 d ID / d x at qdd = FD(q, qd, tau), and M^-1.
        let qdd = case.forward_dynamics(&q, &v, &tau);
        let at = case.full_v(qdd.as_slice());
        let (fq, fv) = reference::inverse_dynamics_derivatives(&case.uncoupled, &qf, &vf, &at);
        let inverse = case.mass_matrix(&q).try_inverse().expect("invertible");
        let want = [
            -(&inverse * (&gt * fq * &case.g)),
            -(&inverse * (&gt * fv * &case.g)),
            inverse.clone(),
        ];
        let got = call("forward_dynamics_derivatives", &[&q, &v, &tau]);
        for (k, (part, want)) in ["dqdd/dq", "dqdd/dqd", "M^-1"]
            .iter()
            .zip(&want)
            .enumerate()
        {
            assert_close(
                &what(part),
                &got[k * n * n..(k + 1) * n * n],
                &flat(want),
                1e-9,
            );
        }
        // The regressors reproduce inverse dynamics with the standard and base parameters.
        let tau = case.inverse_dynamics(&q, &v, &a);
        let params: Vec<f64> = model.parameters.iter().map(|p| p.value).collect();
        let y = call("regressor", &[&q, &v, &a]);
        let by_y: Vec<f64> = y
            .chunks(params.len())
            .map(|row| dot(row, &params))
            .collect();
        assert_close(&what("Y p"), &by_y, tau.as_slice(), 1e-11);
        let base = &model.base().values;
        let yb = call("base_regressor", &[&q, &v, &a]);
        let by_yb: Vec<f64> = yb.chunks(base.len()).map(|row| dot(row, base)).collect();
        assert_close(&what("Y_b p_b"), &by_yb, tau.as_slice(), 1e-11);
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[test]
fn the_coupled_system_keeps_the_invariants() {
    let mut rng = Rng::new(23);
    for (name, case) in cases() {
        for s in 0..4 {
            let [q, v, ..] = case.state(&mut rng);
            let what = |f: &str| format!("{name} state {s}: {f}");
            let n = case.nv();
            let m = DMatrix::from_row_slice(n, n, &case.call("mass_matrix", &[&q]));
            assert_close(
                &what("M symmetric"),
                &flat(&m.transpose()),
                &flat(&m),
                1e-14,
            );
            assert!(
                m.clone().cholesky().is_some(),
                "{}",
                what("M positive definite")
            );
            // dM/dt = C + C^T, by a central difference of M along v (the quaternion's rate
            // from the base's angular velocity on a floating base).
            let h = 1e-6;
            let step = |sign: f64| -> Vec<f64> {
                let mut qs = q.clone();
                let lead = if case.base > 0 { 7 } else { 0 };
                if case.base > 0 {
                    let dq = dyngen::reference::floating::integrate(&q, &v, sign * h);
                    qs.copy_from_slice(&dq[..q.len()]);
                } else {
                    for i in lead..q.len() {
                        qs[i] += sign * h * v[i];
                    }
                }
                qs
            };
            let plus = case.call("mass_matrix", &[&step(1.0)]);
            let minus = case.call("mass_matrix", &[&step(-1.0)]);
            let dm: Vec<f64> = plus
                .iter()
                .zip(&minus)
                .map(|(p, m)| (p - m) / (2.0 * h))
                .collect();
            let c = DMatrix::from_row_slice(n, n, &case.call("coriolis_matrix", &[&q, &v]));
            assert_close(
                &what("dM/dt = C + C^T"),
                &flat(&(&c + c.transpose())),
                &dm,
                1e-7,
            );
        }
    }
}

#[test]
fn compiled_modules_give_the_projected_dynamics() {
    use compiled::{mimic_gripper_floating as gf, mimic_panda as panda};
    let mut rng = Rng::new(41);
    let case = Case::new(PANDA, false);
    for s in 0..5 {
        let [q, v, a, tau] = case.state(&mut rng);
        let what = |f: &str| format!("panda state {s}: {f}");
        let arr = |x: &[f64]| -> [f64; panda::DOF] { x.try_into().expect("DOF") };
        let (q8, v8, a8, t8) = (arr(&q), arr(&v), arr(&a), arr(&tau));
        let m = panda::mass_matrix(&q8).concat();
        assert_close(&what("M"), &m, &flat(&case.mass_matrix(&q)), 1e-12);
        let id = case.inverse_dynamics(&q, &v, &a);
        assert_close(
            &what("tau"),
            &panda::inverse_dynamics(&q8, &v8, &a8),
            id.as_slice(),
            1e-12,
        );
        let fd = case.forward_dynamics(&q, &v, &tau);
        let got = panda::forward_dynamics(&q8, &v8, &t8);
        assert_close(&what("qdd"), &got, fd.as_slice(), 1e-9);
        let single = |x: &[f64; panda::DOF]| x.map(|v| v as f32);
        let got32 = panda::f32::inverse_dynamics(&single(&q8), &single(&v8), &single(&a8));
        let got32: Vec<f64> = got32.iter().map(|&x| f64::from(x)).collect();
        assert_close(&what("tau f32"), &got32, id.as_slice(), 2e-4);
    }
    let case = Case::new(GRIPPER, true);
    for s in 0..5 {
        let [q, v, _, tau] = case.state(&mut rng);
        let what = |f: &str| format!("gripper floating state {s}: {f}");
        let qa: [f64; gf::NQ] = q.as_slice().try_into().expect("NQ");
        let va: [f64; gf::NV] = v.as_slice().try_into().expect("NV");
        let ta: [f64; gf::NV] = tau.as_slice().try_into().expect("NV");
        let fd = case.forward_dynamics(&q, &v, &tau);
        assert_close(
            &what("a"),
            &gf::forward_dynamics(&qa, &va, &ta),
            fd.as_slice(),
            1e-9,
        );
        let m = gf::mass_matrix(&qa).concat();
        assert_close(&what("M"), &m, &flat(&case.mass_matrix(&q)), 1e-12);
    }
}
