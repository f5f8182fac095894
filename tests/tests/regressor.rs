//! The regressors against independent yardsticks, on their traced graphs (the emitted code
//! is those graphs; `generated_vs_reference.rs` checks the compiled bundled robots):
//!
//! - the reference interpreter's regressor, built here column by column from the robot's
//!   IR (one standard parameter changed at a time through the masses, centres of mass,
//!   inertias about the centre, friction, rotors and forces the reference reads), against
//!   the traced `regressor` and the direct recursion `dyngen identify` uses;
//! - `regressor * PARAMS` and `base_regressor * BASE_PARAMS` against inverse dynamics;
//! - `NBASE` against an SVD of the stacked reference regressor;
//! - the base parameters against Khalil and Kleinfinger's closed-form regrouping on chains
//!   of revolute joints in DH frames (the rules written out here);
//! - Pinocchio's `computeJointTorqueRegressor` (fixtures in tests/fixtures/pinocchio/regressor).

use dyngen::algo::prepare::Model;
use dyngen::generate::Parameters;
use dyngen::generate::robot::trace_all;
use dyngen::generate::trace::{Traced, find};
use dyngen::reference as r;
use dyngen::{Robot, System};
use dyngen_tests::{
    Rng, assert_close, load, load_text, random_q, random_robot_toml, standard, with_parameters,
};
use nalgebra::DMatrix;
use serde_json::Value;

/// The reference's regressor at one state: column `k` is the change of inverse dynamics when
/// parameter `k` grows by one, from a point with every mass one larger (so that every centre
/// of mass exists); exact to round-off, inverse dynamics being linear in the parameters.
fn reference_regressor(robot: &Robot, q: &[f64], qd: &[f64], qdd: &[f64]) -> DMatrix<f64> {
    let mut p: Vec<f64> = standard(robot).iter().map(|(_, v)| *v).collect();
    for i in 0..robot.dof() {
        p[10 * i] += 1.0;
    }
    let forces = p.len() - robot.forces.len();
    for s in &mut p[forces..] {
        *s = 2.0;
    }
    let at = |p: &[f64]| r::inverse_dynamics(&with_parameters(robot, p), q, qd, qdd);
    let origin = at(&p);
    let mut y = DMatrix::zeros(robot.dof(), p.len());
    for k in 0..p.len() {
        p[k] += 1.0;
        let column = at(&p) - &origin;
        p[k] -= 1.0;
        y.set_column(k, &column);
    }
    y
}

fn traced(robot: &Robot) -> (Model, Vec<Traced>) {
    let model = Model::new(robot);
    let names = System::Robot(robot.clone()).function_names();
    let traced = trace_all(&model, &names, Parameters::Constant);
    (model, traced)
}

fn matrix(t: &Traced, dof: usize, args: &[&[f64]]) -> DMatrix<f64> {
    let out = t.call(args).expect("no guards");
    DMatrix::from_row_slice(dof, out.len() / dof.max(1), &out)
}

/// Singular values above `tol * largest`.
fn rank(m: &DMatrix<f64>, tol: f64) -> usize {
    let s = m.clone().svd(false, false).singular_values;
    let largest = s.iter().fold(0.0f64, |a, &b| a.max(b));
    s.iter().filter(|&&x| x > tol * largest).count()
}

/// Every check on one robot at `states` random states.
fn check(robot: &Robot, seed: u64, states: usize) {
    let (model, traced) = traced(robot);
    let n = robot.dof();
    let names: Vec<String> = standard(robot).into_iter().map(|(n, _)| n).collect();
    let ours: Vec<&str> = model.parameters.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(ours, names, "{}: parameter names", robot.name);
    let params: Vec<f64> = model.parameters.iter().map(|p| p.value).collect();
    let base = model.base();
    let (regressor, base_regressor) = (find(&traced, "regressor"), find(&traced, "base_regressor"));
    let mut rng = Rng::new(seed);
    let mut stack: Vec<DMatrix<f64>> = Vec::new();
    // Enough rows for the rank: three per parameter.
    let samples = states.max((3 * params.len()).div_ceil(n) + 2);
    for s in 0..samples {
        let q = random_q(robot, &mut rng);
        let qd = rng.vector(n, -2.0, 2.0);
        let qdd = rng.vector(n, -5.0, 5.0);
        let y_ref = reference_regressor(robot, &q, &qd, &qdd);
        if s < states {
            let w = |f: &str| format!("{}: {f}", robot.name);
            let tau = r::inverse_dynamics(robot, &q, &qd, &qdd);
            let y = matrix(regressor, n, &[&q, &qd, &qdd]);
            let scale = tau.amax().max(1.0);
            assert_close(
                &w("regressor vs the reference's"),
                y.as_slice(),
                y_ref.as_slice(),
                1e-9 * scale,
            );
            let direct = dyngen::algo::parameters::regressor(&model, &q, &qd, &qdd);
            let direct: Vec<f64> = direct.into_iter().flatten().collect();
            assert_close(
                &w("direct regressor vs the reference's"),
                DMatrix::from_row_slice(n, params.len(), &direct).as_slice(),
                y_ref.as_slice(),
                1e-9 * scale,
            );
            let p = nalgebra::DVector::from_column_slice(&params);
            assert_close(&w("Y PARAMS"), (&y * &p).as_slice(), tau.as_slice(), 1e-10);
            let yb = matrix(base_regressor, n, &[&q, &qd, &qdd]);
            let b = nalgebra::DVector::from_column_slice(&base.values);
            assert_close(
                &w("Y_b BASE_PARAMS"),
                (&yb * &b).as_slice(),
                tau.as_slice(),
                1e-9,
            );
        }
        stack.push(y_ref);
    }
    let rows = stack.len() * n;
    let stacked = DMatrix::from_fn(rows, params.len(), |i, k| stack[i / n][(i % n, k)]);
    assert_eq!(
        rank(&stacked, 1e-9),
        base.columns.len(),
        "{}: NBASE against the SVD of the reference's stacked regressor ({:?})",
        robot.name,
        base.names
    );
}

#[test]
fn every_bundled_robot_regresses_like_the_reference() {
    for path in dyngen_examples::bundled_robots() {
        let robot = load(&path);
        check(&robot, 31, 4);
    }
}

#[test]
fn two_hundred_random_trees_regress_like_the_reference() {
    for k in 0..200u64 {
        let text = random_robot_toml(0xBA5E ^ k.wrapping_mul(0x9E37_79B9_7F4A_7C15), 8);
        let robot = load_text("random.toml", &text);
        check(&robot, k, 1);
    }
}

/// The counts the literature gives: a 6R arm with its first axis along gravity has 36 base
/// parameters (the UR5), a 7R arm 43 (the Panda, Gaz et al. 2019), both of the bodies
/// alone (the bundled Panda's URDF also gives each joint viscous friction).
#[test]
fn base_parameter_counts_match_the_literature() {
    for (name, count) in [("ur5.urdf", 36), ("panda_arm.urdf", 43)] {
        let robot = without_drives(&load(&dyngen_examples::robots_dir().join(name)));
        let model = Model::new(&robot);
        assert_eq!(model.parameters.len(), 10 * robot.dof(), "{name}");
        assert_eq!(
            model.base().columns.len(),
            count,
            "{name}: {:?}",
            model.base().names
        );
    }
}

/// `robot` without friction and rotors: its standard parameters are its bodies'.
fn without_drives(robot: &Robot) -> Robot {
    let mut out = robot.clone();
    for j in &mut out.joints {
        j.actuator.viscous = 0.0;
        j.actuator.coulomb = 0.0;
        j.actuator.rotor_inertia = 0.0;
    }
    out
}

fn fixture(name: &str) -> Value {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/pinocchio/regressor")
        .join(format!("{name}.json"));
    serde_json::from_str(&std::fs::read_to_string(path).expect("fixture")).expect("JSON")
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn urdf(name: &str) -> std::path::PathBuf {
    let bundled = dyngen_examples::robots_dir().join(format!("{name}.urdf"));
    if bundled.exists() {
        bundled
    } else {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("fixtures/urdf")
            .join(format!("{name}.urdf"))
    }
}

/// Pinocchio's regressor, its parameters and its rank, joints matched by name (Pinocchio
/// orders a branch's children alphabetically).
#[test]
fn regressors_agree_with_pinocchio() {
    for name in [
        "ur5",
        "panda_arm",
        "branched",
        "defaults",
        "fixed_joints",
        "odd_axes",
        "prismatic",
        "rpy_origins",
    ] {
        let fx = fixture(name);
        let robot = load(&urdf(name));
        let (model, traced) = traced(&robot);
        let n = robot.dof();
        let peer: Vec<&str> = fx["joint_names"]
            .as_array()
            .expect("names")
            .iter()
            .map(|v| v.as_str().expect("name"))
            .collect();
        let ours = robot.joint_names();
        // perm[i]: our index of the peer's joint i.
        let perm: Vec<usize> = peer
            .iter()
            .map(|p| ours.iter().position(|o| o == p).expect("same joints"))
            .collect();
        let peer_params: Vec<Vec<f64>> = fx["parameters"]
            .as_array()
            .expect("parameters")
            .iter()
            .map(floats)
            .collect();
        for (i, p) in peer_params.iter().enumerate() {
            let j = perm[i];
            let ours: Vec<f64> = model.parameters[10 * j..10 * j + 10]
                .iter()
                .map(|p| p.value)
                .collect();
            assert_close(&format!("{name}: body {j} parameters"), &ours, p, 1e-12);
        }
        let regressor = find(&traced, "regressor");
        for state in fx["states"].as_array().expect("states") {
            let at = |key: &str| {
                let v = floats(&state[key]);
                let mut x = vec![0.0; n];
                for (i, &j) in perm.iter().enumerate() {
                    x[j] = v[i];
                }
                x
            };
            let (q, v, a) = (at("q"), at("v"), at("a"));
            let y = matrix(regressor, n, &[&q, &v, &a]);
            let peer_y: Vec<Vec<f64>> = state["regressor"]
                .as_array()
                .expect("rows")
                .iter()
                .map(floats)
                .collect();
            for (i, row) in peer_y.iter().enumerate() {
                for (b, &jb) in perm.iter().enumerate() {
                    let ours: Vec<f64> = (0..10).map(|k| y[(perm[i], 10 * jb + k)]).collect();
                    assert_close(
                        &format!("{name}: Y row {} body {jb}", perm[i]),
                        &ours,
                        &row[10 * b..10 * b + 10],
                        1e-10,
                    );
                }
            }
        }
        let peer_rank = fx["rank"]["rank_by_tolerance"]["1e-8"]
            .as_u64()
            .expect("rank") as usize;
        // Pinocchio's regressor has the bodies' columns only.
        let bodies = Model::new(&without_drives(&robot));
        assert_eq!(
            bodies.base().columns.len(),
            peer_rank,
            "{name}: NBASE vs Pinocchio"
        );
    }
}

/// The run-time-parameter functions fed `PARAMS` against the constant ones: the same bits
/// (an exact zero may differ in sign: `0 * x` is `-0` for negative `x`).
#[test]
fn runtime_parameters_with_params_reproduce_the_constant_functions() {
    for path in dyngen_examples::bundled_robots() {
        let robot = load(&path);
        let model = Model::new(&robot);
        let names = System::Robot(robot.clone()).function_names();
        let constant = trace_all(&model, &names, Parameters::Constant);
        let runtime = trace_all(&model, &names, Parameters::Runtime);
        let params: Vec<f64> = model.parameters.iter().map(|p| p.value).collect();
        let n = robot.dof();
        let mut rng = Rng::new(41);
        for _ in 0..5 {
            let q = random_q(&robot, &mut rng);
            let qd = rng.vector(n, -2.0, 2.0);
            let third = rng.vector(n, -5.0, 5.0);
            let x = rng.vector(model.state_len(), -1.0, 1.0);
            for (c, rt) in constant.iter().zip(&runtime) {
                assert_eq!(c.name, rt.name);
                if c.select.is_some() {
                    continue;
                }
                let state: Vec<&[f64]> = c
                    .args
                    .iter()
                    .map(|a| match a.name {
                        "q" => &q[..],
                        "qd" => &qd[..],
                        "x" => &x[..],
                        _ => &third[..],
                    })
                    .collect();
                let mut with: Vec<&[f64]> = Vec::new();
                if rt.args.len() > c.args.len() {
                    assert_eq!(rt.args[0].name, "params", "{}", c.name);
                    with.push(&params);
                }
                with.extend(&state);
                let want = c.call(&state).expect("no guards");
                let got = rt.call(&with).expect("no guards");
                assert_same_bits(&format!("{}: runtime {}", robot.name, c.name), &got, &want);
            }
        }
    }
}

/// A chain of `dh.len()` revolute joints in modified DH frames (`(a, alpha, d)` per joint,
/// gravity along -z) with random bodies.
fn dh_chain(dh: &[(f64, f64, f64)], rng: &mut Rng) -> String {
    let mut toml = String::from(
        "[robot]\nname = \"dh_chain\"\ngravity = [0, 0, -9.81]\n\n[[link]]\nname = \"base\"\n",
    );
    for (j, &(a, alpha, d)) in dh.iter().enumerate() {
        let m = rng.uniform(1.0, 5.0);
        let c = rng.vector(3, -0.1, 0.1);
        let [x, y, z] = [0; 3].map(|_| rng.uniform(0.05, 0.3));
        let (ixx, iyy, izz) = (
            m * (y * y + z * z) / 12.0,
            m * (x * x + z * z) / 12.0,
            m * (x * x + y * y) / 12.0,
        );
        let small = 0.05 * ixx.min(iyy).min(izz);
        let [ixy, ixz, iyz] = [0; 3].map(|_| rng.uniform(-small, small));
        toml += &format!(
            "\n[[link]]\nname = \"l{j}\"\nmass = {m}\ncom = [{}, {}, {}]\n\
             inertia = {{ ixx = {ixx}, iyy = {iyy}, izz = {izz}, ixy = {ixy}, ixz = {ixz}, iyz = {iyz} }}\n",
            c[0], c[1], c[2]
        );
        let parent = if j == 0 {
            "base".to_string()
        } else {
            format!("l{}", j - 1)
        };
        toml += &format!(
            "\n[[joint]]\nname = \"j{j}\"\ntype = \"revolute\"\nparent = \"{parent}\"\nchild = \"l{j}\"\n\
             dh = {{ convention = \"modified\", a = {a}, alpha = {alpha}, d = {d} }}\n"
        );
    }
    toml
}

/// Khalil and Kleinfinger's closed-form regrouping, written here from the rules (Khalil and
/// Dombre, *Modeling, identification and control of robots*, 2002, section 12.5; Gautier and
/// Khalil 1990), as rows over the standard parameters: for `j = n .. 2`, link `j`'s `YY`, `MZ`
/// and `M` form a body symmetric about `z_j`, which moves with link `j - 1`: `XXR_j = XX_j -
/// YY_j`, and with `H = MZ_j + d_j M_j`, `Y = YY_j + 2 d_j MZ_j + d_j^2 M_j`,
/// `XXR_(j-1) += Y`, `XYR += a S H`, `XZR -= a C H`, `YYR += C^2 Y + a^2 M`, `YZR += S C Y`,
/// `ZZR += S^2 Y + a^2 M`, `MXR += a M`, `MYR -= S H`, `MZR += C H`, `MR += M` (`a`, `alpha`,
/// `d` of joint `j`, `S`, `C` sine and cosine of `alpha`). Link 1, turning about gravity,
/// keeps `ZZR1` alone. Returns each grouped parameter's own column and its row.
fn khalil_kleinfinger(dh: &[(f64, f64, f64)]) -> Vec<(usize, Vec<f64>)> {
    let [m, mx, my, mz, ixx, ixy, iyy, ixz, iyz, izz] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9];
    let n = dh.len();
    let mut g = DMatrix::<f64>::identity(10 * n, 10 * n);
    for j in (1..n).rev() {
        let (a, alpha, d) = dh[j];
        let (s, c) = alpha.sin_cos();
        let row = |k: usize| g.row(10 * j + k).clone_owned();
        let (yy, mzj, mj) = (row(iyy), row(mz), row(m));
        let h = &mzj + d * &mj;
        let y = &yy + 2.0 * d * &mzj + d * d * &mj;
        let p = 10 * (j - 1);
        let mut add = |k: usize, v: nalgebra::RowDVector<f64>| {
            let updated = g.row(p + k) + v;
            g.set_row(p + k, &updated);
        };
        add(ixx, y.clone());
        add(ixy, a * s * &h);
        add(ixz, -a * c * &h);
        add(iyy, c * c * &y + a * a * &mj);
        add(iyz, s * c * &y);
        add(izz, s * s * &y + a * a * &mj);
        add(mx, a * &mj);
        add(my, -s * &h);
        add(mz, c * &h);
        add(m, mj.clone());
        let xx = g.row(10 * j + ixx) - &yy;
        g.set_row(10 * j + ixx, &xx);
    }
    let mut kept = vec![izz];
    for j in 1..n {
        kept.extend([ixx, ixy, ixz, iyz, izz, mx, my].map(|k| 10 * j + k));
    }
    kept.into_iter()
        .map(|k| (k, g.row(k).iter().copied().collect()))
        .collect()
}

/// On chains of revolute joints in DH frames with random geometry (no parallel or
/// perpendicular axes, where more rules apply), the first axis along gravity, Gautier's
/// numerical base is Khalil and Kleinfinger's closed form: `7 n - 6` parameters, the same
/// kept columns, and the same combinations.
#[test]
fn base_parameters_are_khalil_and_kleinfingers_regrouping_on_dh_chains() {
    let mut rng = Rng::new(73);
    for n in [2, 3, 6, 7] {
        let dh: Vec<(f64, f64, f64)> = (0..n)
            .map(|j| {
                let sign = if rng.uniform(-1.0, 1.0) < 0.0 {
                    -1.0
                } else {
                    1.0
                };
                match j {
                    0 => (0.0, 0.0, rng.uniform(0.1, 0.4)),
                    _ => (
                        sign * rng.uniform(0.1, 0.5),
                        sign * rng.uniform(0.2, 1.3),
                        rng.uniform(-0.3, 0.3),
                    ),
                }
            })
            .collect();
        let robot = load_text("dh_chain.toml", &dh_chain(&dh, &mut rng));
        let model = Model::new(&robot);
        let base = model.base();
        let closed = khalil_kleinfinger(&dh);
        assert_eq!(
            base.columns.len(),
            7 * n - 6,
            "{n} joints: {:?}",
            base.names
        );
        for (own, row) in &closed {
            let b = (base.columns.iter().position(|c| c == own))
                .unwrap_or_else(|| panic!("{n} joints: {} not kept", model.parameters[*own].name));
            let mut ours = vec![0.0; 10 * n];
            for &(k, c) in &base.combinations[b] {
                ours[k] = c;
            }
            assert_close(&format!("{n} joints: {}", base.names[b]), &ours, row, 1e-8);
        }
    }
}

/// `got` and `want` hold the same numbers, bit for bit (but the sign of a zero).
fn assert_same_bits(what: &str, got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{what}: lengths");
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            g.to_bits() == w.to_bits() || (*g == 0.0 && *w == 0.0),
            "{what}[{k}]: {g:e} against {w:e}, not the same bits"
        );
    }
}
