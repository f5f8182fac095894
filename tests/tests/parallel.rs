//! The bundled parallel mechanisms (examples/mechanisms), generated and compiled by
//! tests/build.rs, against the numerical reference path (Newton loop closure, jets,
//! d'Alembert body by body), and the physics every closed chain must satisfy.

/// Every mechanism in f64 (`<name>`), and in f32 (`<name>_f32`) the functions the precision
/// test calls.
#[allow(dead_code)]
mod compiled {
    include!(concat!(env!("OUT_DIR"), "/mechanisms.rs"));
}

use dyngen::parallel::reference::{Reference, State};
use dyngen::parallel::{self, Mechanism, PoseError};
use dyngen_tests::Rng;
use nalgebra::{DMatrix, DVector};
use std::path::{Path, PathBuf};

type Out<T> = Result<T, String>;
/// A pose, velocity, acceleration and the reference's answer there.
type Sample = (Vec<f64>, Vec<f64>, Vec<f64>, State);
type F1 = fn(&[f64]) -> Out<Vec<f64>>;
type F2 = fn(&[f64], &[f64]) -> Out<Vec<f64>>;
type F3 = fn(&[f64], &[f64], &[f64]) -> Out<Vec<f64>>;

/// One compiled mechanism behind slices.
struct Compiled {
    file: &'static str,
    leg_joints: F1,
    actuator_positions: F1,
    jacobian: F1,
    mass_matrix: F1,
    coriolis_matrix: F2,
    gravity: F1,
    external_force: F1,
    inverse_dynamics: F3,
    /// `d tau/d x`, then `d tau/d xd`, each row-major; compiled for the mechanisms whose
    /// row is small (tests/build.rs), the graph runtime checks it on every one.
    inverse_dynamics_derivatives: Option<F3>,
    actuator_forces: F3,
    forward_dynamics: F3,
    kinetic_energy: fn(&[f64], &[f64]) -> Out<f64>,
    potential_energy: fn(&[f64]) -> Out<f64>,
}

fn arr<const N: usize>(v: &[f64]) -> [f64; N] {
    v.try_into().expect("argument length")
}

fn flat<const R: usize, const C: usize>(m: [[f64; C]; R]) -> Vec<f64> {
    m.iter().flatten().copied().collect()
}

macro_rules! compiled {
    ($m:ident, $file:literal) => {
        compiled!($m, $file, None)
    };
    ($m:ident, $file:literal, derivatives) => {
        compiled!(
            $m,
            $file,
            Some(|x, xd, xdd| {
                compiled::$m::inverse_dynamics_derivatives(&arr(x), &arr(xd), &arr(xdd))
                    .map(|(dx, dxd)| [flat(dx), flat(dxd)].concat())
                    .map_err(|e| format!("{e:?}"))
            })
        )
    };
    ($m:ident, $file:literal, $derivatives:expr) => {
        Compiled {
            file: $file,
            leg_joints: |x| {
                compiled::$m::leg_joints(&arr(x))
                    .map(|v| v.to_vec())
                    .map_err(|e| format!("{e:?}"))
            },
            actuator_positions: |x| {
                compiled::$m::actuator_positions(&arr(x))
                    .map(|v| v.to_vec())
                    .map_err(|e| format!("{e:?}"))
            },
            jacobian: |x| {
                compiled::$m::actuation_jacobian(&arr(x))
                    .map(flat)
                    .map_err(|e| format!("{e:?}"))
            },
            mass_matrix: |x| {
                compiled::$m::mass_matrix(&arr(x))
                    .map(flat)
                    .map_err(|e| format!("{e:?}"))
            },
            coriolis_matrix: |x, xd| {
                compiled::$m::coriolis_matrix(&arr(x), &arr(xd))
                    .map(flat)
                    .map_err(|e| format!("{e:?}"))
            },
            gravity: |x| {
                compiled::$m::gravity(&arr(x))
                    .map(|v| v.to_vec())
                    .map_err(|e| format!("{e:?}"))
            },
            external_force: |x| {
                compiled::$m::external_force(&arr(x))
                    .map(|v| v.to_vec())
                    .map_err(|e| format!("{e:?}"))
            },
            inverse_dynamics: |x, xd, xdd| {
                compiled::$m::inverse_dynamics(&arr(x), &arr(xd), &arr(xdd))
                    .map(|v| v.to_vec())
                    .map_err(|e| format!("{e:?}"))
            },
            inverse_dynamics_derivatives: $derivatives,
            actuator_forces: |x, xd, xdd| {
                compiled::$m::actuator_forces(&arr(x), &arr(xd), &arr(xdd))
                    .map(|v| v.to_vec())
                    .map_err(|e| format!("{e:?}"))
            },
            forward_dynamics: |x, xd, f| {
                compiled::$m::forward_dynamics(&arr(x), &arr(xd), &arr(f))
                    .map(|v| v.to_vec())
                    .map_err(|e| format!("{e:?}"))
            },
            kinetic_energy: |x, xd| {
                compiled::$m::kinetic_energy(&arr(x), &arr(xd)).map_err(|e| format!("{e:?}"))
            },
            potential_energy: |x| {
                compiled::$m::potential_energy(&arr(x)).map_err(|e| format!("{e:?}"))
            },
        }
    };
}

/// The bundled mechanisms, and the tests' own that cover the RUS and PUS legs and a
/// one-coordinate lift.
fn all() -> Vec<Compiled> {
    vec![
        compiled!(gough_stewart, "examples/mechanisms/gough_stewart.toml"),
        compiled!(rrs3, "examples/mechanisms/rrs3.toml", derivatives),
        compiled!(sps3u, "examples/mechanisms/sps3u.toml", derivatives),
        compiled!(ups3_bionic, "examples/mechanisms/ups3_bionic.toml"),
        compiled!(hexaslide, "tests/robots/hexaslide.toml"),
        compiled!(rotary_hexapod, "tests/robots/rotary_hexapod.toml"),
        compiled!(lift1, "tests/robots/lift1.toml", derivatives),
        compiled!(twin_lift, "tests/robots/twin_lift.toml", derivatives),
    ]
}

fn mechanisms_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/mechanisms")
}

fn load(file: &str) -> Mechanism {
    dyngen_tests::load_mechanism(&Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(file))
}

/// `max |a - b| <= tol * max |b|` (relative to the largest expected entry).
fn close(what: &str, got: &[f64], want: &[f64], tol: f64) {
    close_scaled(what, got, want, tol, 1e-300);
}

/// As [`close`], with the scale at least `floor` (for quantities that may vanish).
fn close_scaled(what: &str, got: &[f64], want: &[f64], tol: f64, floor: f64) {
    assert_eq!(got.len(), want.len(), "{what}: lengths differ");
    let scale = want.iter().fold(floor, |m, x| m.max(x.abs()));
    let err = got
        .iter()
        .zip(want)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(
        err <= tol * scale,
        "{what}: max error {err:e} exceeds {tol:e} x {scale:e}\n got: {got:?}\nwant: {want:?}"
    );
}

/// A random pose near home (within `spread` m or rad per coordinate), a velocity and an
/// acceleration.
fn random_state(mech: &Mechanism, rng: &mut Rng, spread: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let x = mech
        .home
        .iter()
        .map(|h| h + rng.uniform(-spread, spread))
        .collect();
    let xd = mech.home.iter().map(|_| rng.uniform(-0.5, 0.5)).collect();
    let xdd = mech.home.iter().map(|_| rng.uniform(-2.0, 2.0)).collect();
    (x, xd, xdd)
}

/// Poses inside the workspace where both paths answer, at least `want` of them.
fn samples(c: &Compiled, mech: &Mechanism, reference: &Reference, want: usize) -> Vec<Sample> {
    let mut rng = Rng::new(0x5EED ^ mech.dof() as u64);
    let mut out = Vec::new();
    for _ in 0..20 * want {
        let (x, xd, xdd) = random_state(mech, &mut rng, 0.08);
        let generated = (c.mass_matrix)(&x);
        match (generated, reference.state(&x, &xd, &xdd)) {
            (Ok(_), Ok(state)) => out.push((x, xd, xdd, state)),
            (Err(_), Err(_)) => {}
            (g, r) => panic!(
                "{}: generated {:?} but reference {:?} at x = {x:?}",
                c.file,
                g.err(),
                r.err()
            ),
        }
        if out.len() == want {
            return out;
        }
    }
    panic!(
        "{}: only {} of {want} random poses inside the workspace",
        c.file,
        out.len()
    );
}

/// `got` moved by whole turns towards `want`: an angle near the atan2 cut at +-pi may come out
/// on either side in the two paths.
fn unwrap_angles(got: &[f64], want: &[f64]) -> Vec<f64> {
    let turn = 2.0 * std::f64::consts::PI;
    got.iter()
        .zip(want)
        .map(|(g, w)| g - turn * ((g - w) / turn).round())
        .collect()
}

fn mat_vec(m: &[f64], v: &[f64]) -> Vec<f64> {
    let n = v.len();
    m.chunks(n)
        .map(|row| row.iter().zip(v).map(|(a, b)| a * b).sum())
        .collect()
}

#[test]
fn generated_agrees_with_the_numerical_reference_path() {
    for c in all() {
        let mech = load(c.file);
        let reference = Reference::new(&mech).expect("home pose closes");
        let n = mech.dof();
        for (x, xd, xdd, state) in samples(&c, &mech, &reference, 12) {
            let what = |f: &str| format!("{} {f} at x = {x:?}", c.file);
            let joints = unwrap_angles(&(c.leg_joints)(&x).unwrap(), &state.leg_joints);
            close(&what("leg_joints"), &joints, &state.leg_joints, 1e-8);
            let actuators = unwrap_angles(&(c.actuator_positions)(&x).unwrap(), &state.actuators);
            close(
                &what("actuator_positions"),
                &actuators,
                &state.actuators,
                1e-8,
            );
            let j: Vec<f64> = (0..state.jacobian.nrows())
                .flat_map(|r| (0..n).map(move |k| (r, k)))
                .map(|(r, k)| state.jacobian[(r, k)])
                .collect();
            close(
                &what("actuation_jacobian"),
                &(c.jacobian)(&x).unwrap(),
                &j,
                1e-8,
            );
            close(
                &what("inverse_dynamics"),
                &(c.inverse_dynamics)(&x, &xd, &xdd).unwrap(),
                state.generalized.as_slice(),
                1e-8,
            );
            let zero = vec![0.0; n];
            let at_rest = reference.state(&x, &zero, &zero).unwrap();
            let g: Vec<f64> = (c.gravity)(&x).unwrap();
            let fext = (c.external_force)(&x).unwrap();
            let static_forces: Vec<f64> = g.iter().zip(&fext).map(|(g, f)| g - f).collect();
            close(
                &what("gravity - external_force"),
                &static_forces,
                at_rest.generalized.as_slice(),
                1e-8,
            );
            let m = (c.mass_matrix)(&x).unwrap();
            let mut m_ref = vec![0.0; n * n];
            for k in 0..n {
                let e: Vec<f64> = (0..n).map(|i| f64::from(u8::from(i == k))).collect();
                let col =
                    reference.state(&x, &zero, &e).unwrap().generalized - &at_rest.generalized;
                for i in 0..n {
                    m_ref[i * n + k] = col[i];
                }
            }
            close(&what("mass_matrix"), &m, &m_ref, 1e-8);
            let bias = reference.state(&x, &xd, &zero).unwrap().generalized - &at_rest.generalized;
            let cxd = mat_vec(&(c.coriolis_matrix)(&x, &xd).unwrap(), &xd);
            // C xd vanishes for a lift that only translates: its scale is then that of the
            // generalised forces it is part of.
            let floor = 1e-6 * state.generalized.amax();
            close_scaled(
                &what("coriolis_matrix xd"),
                &cxd,
                bias.as_slice(),
                1e-8,
                floor,
            );
            close(
                &what("kinetic_energy"),
                &[(c.kinetic_energy)(&x, &xd).unwrap()],
                &[state.kinetic],
                1e-8,
            );
            close(
                &what("potential_energy"),
                &[(c.potential_energy)(&x).unwrap()],
                &[state.potential],
                1e-8,
            );
            // The least-norm actuator forces, by nalgebra's SVD of the reference Jacobian.
            let f = (c.actuator_forces)(&x, &xd, &xdd).unwrap();
            close(&what("actuator_forces"), &f, &least_norm(&state), 1e-8);
        }
    }
}

/// `inverse_dynamics_derivatives` against central differences of the reference path's
/// generalised forces (each a Newton loop closure), by pose and by velocity: the traced row
/// (what is emitted) on every mechanism through the graph runtime, and the compiled function,
/// equal to it, where tests/build.rs compiles it.
#[test]
fn inverse_dynamics_derivatives_agree_with_differences_of_the_reference() {
    const STEP: f64 = 1e-6;
    for c in all() {
        let mech = load(c.file);
        let reference = Reference::new(&mech).expect("home pose closes");
        let runtime = parallel::runtime::Runtime::new(&mech);
        let n = mech.dof();
        for (x, xd, xdd, state) in samples(&c, &mech, &reference, 4) {
            let what = |f: &str| format!("{} {f} at x = {x:?}", c.file);
            let got = runtime
                .call("inverse_dynamics_derivatives", &x, &xd, &xdd)
                .unwrap();
            if let Some(compiled) = c.inverse_dynamics_derivatives {
                close(
                    &what("compiled derivatives"),
                    &compiled(&x, &xd, &xdd).unwrap(),
                    &got,
                    1e-12,
                );
            }
            let tau = |x: &[f64], xd: &[f64]| reference.state(x, xd, &xdd).unwrap().generalized;
            let mut by_pose = vec![0.0; n * n];
            let mut by_rate = vec![0.0; n * n];
            for k in 0..n {
                let moved = |v: &[f64], s: f64| {
                    let mut v = v.to_vec();
                    v[k] += s;
                    v
                };
                let dx = (tau(&moved(&x, STEP), &xd) - tau(&moved(&x, -STEP), &xd)) / (2.0 * STEP);
                let dxd = (tau(&x, &moved(&xd, STEP)) - tau(&x, &moved(&xd, -STEP))) / (2.0 * STEP);
                for i in 0..n {
                    by_pose[i * n + k] = dx[i];
                    by_rate[i * n + k] = dxd[i];
                }
            }
            // Scaled by the generalised forces: a derivative that vanishes (a lift's
            // velocity terms) is compared at that scale.
            let floor = 1e-3 * state.generalized.amax();
            close_scaled(&what("d tau/d x"), &got[..n * n], &by_pose, 1e-6, floor);
            close_scaled(&what("d tau/d xd"), &got[n * n..], &by_rate, 1e-6, floor);
        }
    }
}

/// The platform's pose (paper 001's dependent parameters included) and velocity, as emitted
/// (the traced rows through the graph runtime), against the reference's jets of the same
/// pose expressions and its `[w] = R' R^T`; the origin's velocity also against central
/// differences of the pose along `xd`.
#[test]
fn platform_pose_and_velocity_agree_with_the_reference() {
    const STEP: f64 = 1e-6;
    for c in all() {
        let mech = load(c.file);
        let reference = Reference::new(&mech).expect("home pose closes");
        let runtime = parallel::runtime::Runtime::new(&mech);
        for (x, xd, xdd, state) in samples(&c, &mech, &reference, 6) {
            let what = |f: &str| format!("{} {f} at x = {x:?}", c.file);
            let pose = runtime.call("platform_pose", &x, &xd, &xdd).unwrap();
            close(&what("platform pose"), &pose, &state.platform_pose, 1e-12);
            let velocity = runtime.call("platform_velocity", &x, &xd, &xdd).unwrap();
            close_scaled(
                &what("platform velocity"),
                &velocity,
                &state.platform_velocity,
                1e-10,
                1e-6,
            );
            let along = |s: f64| -> Vec<f64> {
                let moved: Vec<f64> = x.iter().zip(&xd).map(|(a, b)| a + s * b).collect();
                runtime.call("platform_pose", &moved, &xd, &xdd).unwrap()
            };
            let (ahead, behind) = (along(STEP), along(-STEP));
            let rate: Vec<f64> = (0..3)
                .map(|i| (ahead[i] - behind[i]) / (2.0 * STEP))
                .collect();
            close_scaled(&what("origin velocity"), &velocity[..3], &rate, 1e-6, 1e-6);
        }
    }
    // Paper 001's RRS platform: x, y and alpha follow from z, beta and gamma.
    let mech = load("examples/mechanisms/rrs3.toml");
    let runtime = parallel::runtime::Runtime::new(&mech);
    let zero = [0.0; 3];
    let pose = runtime
        .call("platform_pose", &[0.2, 0.1, -0.15], &zero, &zero)
        .unwrap();
    assert!(
        pose[0].abs() > 1e-4 && pose[1].abs() > 1e-5 && pose[3].abs() > 1e-4,
        "{pose:?}"
    );
    assert_eq!(&pose[2..], &[0.2, pose[3], 0.1, -0.15][..]);
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_and_its_rate_is_c_plus_ct() {
    for c in all() {
        let mech = load(c.file);
        let reference = Reference::new(&mech).unwrap();
        let n = mech.dof();
        for (x, xd, _, _) in samples(&c, &mech, &reference, 8) {
            let m = (c.mass_matrix)(&x).unwrap();
            let mat = DMatrix::from_row_slice(n, n, &m);
            close(
                "M symmetric",
                mat.transpose().as_slice(),
                mat.as_slice(),
                1e-14,
            );
            assert!(
                mat.clone().cholesky().is_some(),
                "{}: M not positive definite at {x:?}",
                c.file
            );
            let h = 1e-6;
            let shifted =
                |s: f64| -> Vec<f64> { x.iter().zip(&xd).map(|(a, b)| a + s * b).collect() };
            let (mp, mm) = (
                (c.mass_matrix)(&shifted(h)).unwrap(),
                (c.mass_matrix)(&shifted(-h)).unwrap(),
            );
            let mdot: Vec<f64> = mp
                .iter()
                .zip(&mm)
                .map(|(a, b)| (a - b) / (2.0 * h))
                .collect();
            let cm = (c.coriolis_matrix)(&x, &xd).unwrap();
            let sum: Vec<f64> = (0..n * n)
                .map(|k| cm[k] + cm[(k % n) * n + k / n])
                .collect();
            let natural = m.iter().fold(0.0f64, |a, v| a.max(v.abs()))
                * xd.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            close_scaled(
                &format!("{} dM/dt = C + C^T at {x:?}", c.file),
                &sum,
                &mdot,
                1e-6,
                natural,
            );
        }
    }
}

#[test]
fn actuator_power_equals_platform_power_and_forward_dynamics_inverts() {
    for c in all() {
        let mech = load(c.file);
        let reference = Reference::new(&mech).unwrap();
        for (x, xd, xdd, state) in samples(&c, &mech, &reference, 8) {
            let f = (c.actuator_forces)(&x, &xd, &xdd).unwrap();
            let rates = mat_vec(&(c.jacobian)(&x).unwrap(), &xd);
            let actuator_power: f64 = f.iter().zip(&rates).map(|(a, b)| a * b).sum();
            let platform_power = state.generalized.dot(&DVector::from_column_slice(&xd));
            close(
                &format!("{} virtual work", c.file),
                &[actuator_power],
                &[platform_power],
                1e-8,
            );
            let back = (c.forward_dynamics)(&x, &xd, &f).unwrap();
            close(&format!("{} forward(inverse)", c.file), &back, &xdd, 1e-8);
        }
    }
}

/// The least-norm actuator forces for the reference's generalised forces (nalgebra's SVD of
/// its Jacobian).
fn least_norm(state: &State) -> Vec<f64> {
    let jt = state.jacobian.transpose();
    let f = jt.svd(true, true).solve(&state.generalized, 1e-14).unwrap();
    f.as_slice().to_vec()
}

/// tests/robots/sps3u_friction.toml: the reference adds each leg's friction from its own
/// actuator rates and Jacobian; forward dynamics takes it out again.
#[test]
fn actuator_friction_agrees_with_the_reference_and_forward_dynamics_inverts() {
    let c = compiled!(sps3u_friction, "tests/robots/sps3u_friction.toml");
    let mech = load(c.file);
    let reference = Reference::new(&mech).unwrap();
    for (x, xd, xdd, state) in samples(&c, &mech, &reference, 12) {
        let what = |f: &str| format!("{} {f} at x = {x:?}", c.file);
        let tau = (c.inverse_dynamics)(&x, &xd, &xdd).unwrap();
        close(
            &what("inverse_dynamics"),
            &tau,
            state.generalized.as_slice(),
            1e-9,
        );
        let f = (c.actuator_forces)(&x, &xd, &xdd).unwrap();
        close(&what("actuator_forces"), &f, &least_norm(&state), 1e-9);
        let back = (c.forward_dynamics)(&x, &xd, &f).unwrap();
        close(&what("forward(inverse)"), &back, &xdd, 1e-9);
    }
}

/// The friction file less sps3u is `J^T (b J xd + c sign(J xd))` with the file's `b` and `c`,
/// and the controller's copy without friction is sps3u again.
#[test]
fn actuator_friction_is_j_transpose_of_each_legs_law() {
    let with = compiled!(sps3u_friction, "tests/robots/sps3u_friction.toml");
    let without = compiled!(sps3u, "examples/mechanisms/sps3u.toml", derivatives);
    let (viscous, coulomb) = ([200.0, 120.0, 0.0], [15.0, 0.0, 25.0]);
    let mech = load(with.file);
    let model = |unmodelled| {
        parallel::runtime::Runtime::new(&dyngen::analysis::ctc::controller_mechanism(
            &mech, 0.0, unmodelled,
        ))
    };
    let (kept, left_out) = (model(false), model(true));
    let reference = Reference::new(&mech).unwrap();
    for (x, xd, xdd, _) in samples(&with, &mech, &reference, 12) {
        let what = |f: &str| format!("{f} at x = {x:?}");
        let j = (with.jacobian)(&x).unwrap();
        let rates = mat_vec(&j, &xd);
        let law: Vec<f64> = (0..3)
            .map(|a| viscous[a] * rates[a] + coulomb[a] * rates[a].signum())
            .collect();
        let n = xd.len();
        let expected: Vec<f64> = (0..n)
            .map(|k| (0..3).map(|a| j[a * n + k] * law[a]).sum())
            .collect();
        let tau = (with.inverse_dynamics)(&x, &xd, &xdd).unwrap();
        let plain = (without.inverse_dynamics)(&x, &xd, &xdd).unwrap();
        let friction: Vec<f64> = tau.iter().zip(&plain).map(|(a, b)| a - b).collect();
        let scale = tau.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        close_scaled(&what("J^T friction"), &friction, &expected, 1e-12, scale);
        let call =
            |rt: &parallel::runtime::Runtime| rt.call("inverse_dynamics", &x, &xd, &xdd).unwrap();
        close(&what("controller with friction"), &call(&kept), &tau, 1e-12);
        close(
            &what("controller without friction"),
            &call(&left_out),
            &plain,
            1e-12,
        );
    }
}

/// One RK4 step of `xdd = forward_dynamics(x, xd, f = 0)`.
fn rk4(c: &Compiled, x: &[f64], xd: &[f64], dt: f64, zero_f: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let acc = |x: &[f64], v: &[f64]| match (c.forward_dynamics)(x, v, zero_f) {
        Ok(a) => a,
        Err(e) => panic!("{}: {e} at x = {x:?}", c.file),
    };
    let shift = |a: &[f64], b: &[f64], s: f64| -> Vec<f64> {
        a.iter().zip(b).map(|(a, b)| a + s * b).collect()
    };
    let k1v = acc(x, xd);
    let (x2, v2) = (shift(x, xd, dt / 2.0), shift(xd, &k1v, dt / 2.0));
    let k2v = acc(&x2, &v2);
    let (x3, v3) = (shift(x, &v2, dt / 2.0), shift(xd, &k2v, dt / 2.0));
    let k3v = acc(&x3, &v3);
    let (x4, v4) = (shift(x, &v3, dt), shift(xd, &k3v, dt));
    let k4v = acc(&x4, &v4);
    let nx = (0..x.len())
        .map(|i| x[i] + dt / 6.0 * (xd[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]))
        .collect();
    let nv = (0..x.len())
        .map(|i| xd[i] + dt / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i]))
        .collect();
    (nx, nv)
}

#[test]
fn unforced_closed_chains_conserve_energy() {
    for c in all() {
        let mech = load(c.file);
        if mech.load.as_ref().is_some_and(|w| w.moment != [0.0; 3]) {
            // A constant world moment does work that no potential accounts for.
            continue;
        }
        let zero_f = vec![0.0; mech.actuator_count()];
        let mut x = mech.home.clone();
        let mut xd: Vec<f64> = (0..mech.dof())
            .map(|i| 0.05 * (1.0 + i as f64).sin())
            .collect();
        let energy = |x: &[f64], xd: &[f64]| {
            (c.kinetic_energy)(x, xd).unwrap() + (c.potential_energy)(x).unwrap()
        };
        let e0 = energy(&x, &xd);
        let mut swing = 0.0f64;
        // 20 ms: paper 003's platform turns 0.15 rad under its 600 N load in that time.
        for _ in 0..200 {
            (x, xd) = rk4(&c, &x, &xd, 1e-4, &zero_f);
            swing = swing.max((c.kinetic_energy)(&x, &xd).unwrap());
        }
        let drift = (energy(&x, &xd) - e0).abs();
        assert!(
            swing > 0.0 && drift <= 1e-8 * swing,
            "{}: energy drift {drift:e} against kinetic energy {swing:e}",
            c.file
        );
    }
}

#[test]
fn poses_outside_the_workspace_and_singular_poses_return_their_status() {
    for c in all() {
        let mech = load(c.file);
        // A coordinate far out: a position by 5 m, or (sps3u, angles only) a 1.5 rad tilt.
        let far: Vec<f64> = match c.file {
            "examples/mechanisms/sps3u.toml" => vec![1.5, 1.5],
            _ => {
                let mut far = mech.home.clone();
                far[0] += 5.0;
                far
            }
        };
        for f in [c.mass_matrix, c.gravity, c.leg_joints, c.jacobian] {
            let e = f(&far).unwrap_err();
            assert!(e.starts_with("Unreachable"), "{}: {e}", c.file);
        }
        let mut nan = mech.home.clone();
        nan[0] = f64::NAN;
        assert!(
            (c.mass_matrix)(&nan).is_err(),
            "{}: NaN pose accepted",
            c.file
        );
        let n = mech.dof();
        assert!((c.inverse_dynamics)(&far, &vec![0.0; n], &vec![0.0; n]).is_err());
    }
}

/// A 6-UPS without length limits: flat (every leg in the base plane) the actuators cannot
/// resist vertical motion; with a leg along its universal joint's first axis the leg itself
/// is singular.
#[test]
fn singular_poses_of_a_flat_platform() {
    let text = std::fs::read_to_string(mechanisms_dir().join("gough_stewart.toml"))
        .unwrap()
        .replace("length = [\"650 mm\", \"1100 mm\"]\n", "")
        .replace("name = \"gough_stewart\"", "name = \"flat\"");
    let system = dyngen::load_str(Path::new("flat.toml"), &text)
        .unwrap()
        .system;
    let code = dyngen::generate::generate(&system, &Default::default())
        .unwrap()
        .code;
    assert!(code.contains("return Err(PoseError::ActuationSingular)"));
    assert!(code.contains("return Err(PoseError::LegSingular { leg: 0 })"));
    // Evaluate the traced graphs, which the emitted code computes exactly.
    let mech = system.mechanism().unwrap();
    let rt = parallel::runtime::Runtime::new(mech);
    let eval = |name: &str, x: &[f64]| rt.call(name, x, &[0.0; 6], &[0.0; 6]);
    let flat = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    assert!(eval("mass_matrix", &flat).is_ok());
    assert_eq!(
        eval("actuator_forces", &flat).unwrap_err(),
        PoseError::ActuationSingular
    );
    // Leg 1 from its base point along its first universal-joint axis.
    let leg = &mech.legs[0];
    let tip: Vec<f64> = (0..3)
        .map(|i| leg.base[i] + 0.7 * leg.axis[i] - leg.platform[i])
        .collect();
    let along = [tip[0], tip[1], tip[2], 0.0, 0.0, 0.0];
    assert_eq!(
        eval("mass_matrix", &along).unwrap_err(),
        PoseError::LegSingular { leg: 0 }
    );
}

#[test]
fn the_compiled_code_reports_an_actuation_singularity() {
    use compiled::twin_lift as m;
    let flat = [0.0, 0.0];
    assert!(
        m::mass_matrix(&flat).is_ok(),
        "the pose itself is reachable"
    );
    assert_eq!(
        m::actuator_forces(&flat, &[0.0; 2], &[0.0; 2]),
        Err(m::PoseError::ActuationSingular)
    );
    // Just above the base plane the legs can hold it, pushing hard (about m g / (2 sin 2 deg)).
    let f = m::actuator_forces(&[0.0, 0.01], &[0.0; 2], &[0.0; 2]).unwrap();
    assert!(f.iter().all(|&v| v > 200.0), "{f:?}");
}

#[test]
fn rrs_cannot_reach_above_its_links() {
    let c = all()
        .into_iter()
        .find(|c| c.file.ends_with("rrs3.toml"))
        .unwrap();
    assert_eq!(
        (c.mass_matrix)(&[0.5, 0.0, 0.0]).unwrap_err(),
        "Unreachable { leg: 0 }"
    );
}

#[test]
fn names_and_sizes_follow_the_description() {
    macro_rules! check {
        ($m:ident, $file:literal) => {
            let mech = load($file);
            assert_eq!(compiled::$m::COORDINATE_NAMES.to_vec(), mech.coordinates);
            assert_eq!(compiled::$m::ACTUATOR_NAMES.to_vec(), mech.actuator_names());
            assert_eq!(
                compiled::$m::LEG_JOINT_NAMES.to_vec(),
                mech.leg_joint_names()
            );
        };
    }
    check!(gough_stewart, "examples/mechanisms/gough_stewart.toml");
    check!(rrs3, "examples/mechanisms/rrs3.toml");
    check!(sps3u, "examples/mechanisms/sps3u.toml");
    check!(ups3_bionic, "examples/mechanisms/ups3_bionic.toml");
    check!(hexaslide, "tests/robots/hexaslide.toml");
    check!(rotary_hexapod, "tests/robots/rotary_hexapod.toml");
    check!(lift1, "tests/robots/lift1.toml");
    check!(twin_lift, "tests/robots/twin_lift.toml");
    check!(sps3u_friction, "tests/robots/sps3u_friction.toml");
    assert_eq!(
        compiled::ups3_bionic::ACTUATOR_NAMES[..2],
        ["leg1.length", "leg1.u1"]
    );
    assert_eq!(compiled::sps3u::ACTUATORS, 3);
    assert_eq!(compiled::sps3u::DOF, 2);
}

// The proc macro takes mechanism files too.
dyngen_macros::robot!("robots/lift1.toml");

#[test]
fn the_macro_expands_a_mechanism() {
    assert_eq!(lift1::COORDINATE_NAMES, ["z"]);
    assert_eq!(lift1::mass_matrix(&[0.5]), Ok([[2.5]]));
    assert_eq!(
        lift1::forward_dynamics(&[0.9], &[0.0], &[0.0]),
        Err(lift1::PoseError::Unreachable { leg: 0 })
    );
    // Holding still: the leg carries the weight, and forward dynamics gives zero acceleration.
    let f = lift1::actuator_forces(&[0.5], &[0.0], &[0.0]).unwrap();
    let a = lift1::forward_dynamics(&[0.5], &[0.0], &f).unwrap();
    assert!((f[0] - 2.5 * 9.81).abs() < 1e-12 && a[0].abs() < 1e-12);
}

/// The f32 functions of a compiled mechanism, widened, for the precision test.
struct Single {
    file: &'static str,
    mass_matrix: F1,
    inverse_dynamics: F3,
    actuator_forces: F3,
}

fn narrow<const N: usize>(v: &[f64]) -> [f32; N] {
    std::array::from_fn(|i| v[i] as f32)
}

macro_rules! single {
    ($m:ident, $file:literal) => {
        Single {
            file: $file,
            mass_matrix: |x| {
                compiled::$m::mass_matrix(&narrow(x))
                    .map(|m| m.iter().flatten().map(|&v| f64::from(v)).collect())
                    .map_err(|e| format!("{e:?}"))
            },
            inverse_dynamics: |x, xd, xdd| {
                compiled::$m::inverse_dynamics(&narrow(x), &narrow(xd), &narrow(xdd))
                    .map(|v| v.iter().map(|&v| f64::from(v)).collect())
                    .map_err(|e| format!("{e:?}"))
            },
            actuator_forces: |x, xd, xdd| {
                compiled::$m::actuator_forces(&narrow(x), &narrow(xd), &narrow(xdd))
                    .map(|v| v.iter().map(|&v| f64::from(v)).collect())
                    .map_err(|e| format!("{e:?}"))
            },
        }
    };
}

/// Single precision answers wherever double precision does (its guards are loose enough for
/// f32 rounding), within 1e-3 of the f64 results.
#[test]
fn f32_code_answers_where_f64_does_and_agrees() {
    let singles = [
        single!(gough_stewart_f32, "examples/mechanisms/gough_stewart.toml"),
        single!(rrs3_f32, "examples/mechanisms/rrs3.toml"),
        single!(sps3u_f32, "examples/mechanisms/sps3u.toml"),
        single!(ups3_bionic_f32, "examples/mechanisms/ups3_bionic.toml"),
        single!(hexaslide_f32, "tests/robots/hexaslide.toml"),
        single!(rotary_hexapod_f32, "tests/robots/rotary_hexapod.toml"),
        single!(twin_lift_f32, "tests/robots/twin_lift.toml"),
    ];
    for s in &singles {
        let c = all()
            .into_iter()
            .find(|c| c.file == s.file)
            .expect("compiled");
        let mech = load(c.file);
        let mut rng = Rng::new(0xF32);
        let mut checked = 0;
        for _ in 0..400 {
            let (x, xd, xdd) = random_state(&mech, &mut rng, 0.08);
            let Ok(m) = (c.mass_matrix)(&x) else { continue };
            // Poses a hair inside a limit may round out of it in f32: stay clear of them.
            let x32: Vec<f64> = x.iter().map(|&v| f64::from(v as f32)).collect();
            if (c.mass_matrix)(&x32).is_err() {
                continue;
            }
            let what = |f: &str| format!("{} f32 {f} at {x:?}", c.file);
            let m32 =
                (s.mass_matrix)(&x).unwrap_or_else(|e| panic!("{}: {e}", what("mass_matrix")));
            close(&what("mass_matrix"), &m32, &m, 1e-3);
            let tau = (c.inverse_dynamics)(&x, &xd, &xdd).unwrap();
            close(
                &what("inverse_dynamics"),
                &(s.inverse_dynamics)(&x, &xd, &xdd).unwrap(),
                &tau,
                1e-3,
            );
            let f = (c.actuator_forces)(&x, &xd, &xdd).unwrap();
            close(
                &what("actuator_forces"),
                &(s.actuator_forces)(&x, &xd, &xdd).unwrap(),
                &f,
                1e-3,
            );
            checked += 1;
        }
        assert!(checked >= 100, "{}: only {checked} poses", c.file);
    }
}
