//! Trajectory laws (boundary values and derivatives exact, ADAMS' STEP) and trajectory files
//! (parsing, units, located errors).

use dyngen::trajectory::{self, Law, step};
use dyngen_tests::load;
use std::f64::consts::PI;
use std::path::Path;

fn robots() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/robots")
}

/// Central differences of position and velocity against the law's own derivatives.
fn derivatives_agree(law: &Law, times: &[f64]) {
    let h = 1e-6;
    for &t in times {
        let (a, b, s) = (law.sample(t - h), law.sample(t + h), law.sample(t));
        let qd = (b.q - a.q) / (2.0 * h);
        let qdd = (b.qd - a.qd) / (2.0 * h);
        assert!(
            (qd - s.qd).abs() < 1e-6 * (1.0 + s.qd.abs()),
            "{law:?} at {t}: qd {qd} vs {}",
            s.qd
        );
        assert!(
            (qdd - s.qdd).abs() < 1e-5 * (1.0 + s.qdd.abs()),
            "{law:?} at {t}: qdd {qdd} vs {}",
            s.qdd
        );
    }
}

#[test]
fn cubic_segments_meet_their_via_points_exactly() {
    let points = vec![[0.0, 0.1, 0.0], [0.7, 0.9, 1.5], [2.0, -0.4, 0.0]];
    let law = Law::Cubic(points.clone());
    for p in &points {
        let s = law.sample(p[0]);
        assert!(
            (s.q - p[1]).abs() < 1e-15 && (s.qd - p[2]).abs() < 1e-14,
            "{p:?}: {s:?}"
        );
    }
    // Just inside a segment the velocity matches the via point's from both sides.
    let (l, r) = (law.sample(0.7 - 1e-9), law.sample(0.7 + 1e-9));
    assert!((l.qd - 1.5).abs() < 1e-7 && (r.qd - 1.5).abs() < 1e-7);
    derivatives_agree(&law, &[0.2, 0.5, 1.1, 1.9]);
    // Outside the points: held at rest.
    assert_eq!(law.sample(3.0).q, -0.4);
    assert_eq!(law.sample(3.0).qd, 0.0);
}

#[test]
fn quintic_segments_meet_position_velocity_and_acceleration() {
    let points = vec![
        [0.0, 0.0, 0.0, 0.0],
        [1.0, 1.0, 0.5, -2.0],
        [2.5, 0.0, 0.0, 0.0],
    ];
    let law = Law::Quintic(points.clone());
    for p in &points[1..] {
        let left = law.sample(p[0] - 1e-12);
        assert!((left.q - p[1]).abs() < 1e-10, "{p:?}");
        assert!((left.qd - p[2]).abs() < 1e-9, "{p:?}");
        assert!((left.qdd - p[3]).abs() < 1e-8, "{p:?}: {left:?}");
    }
    let s = law.sample(1.0);
    assert!((s.q - 1.0).abs() < 1e-15 && (s.qd - 0.5).abs() < 1e-14 && (s.qdd + 2.0).abs() < 1e-13);
    derivatives_agree(&law, &[0.3, 0.99, 1.7, 2.2]);
}

#[test]
fn cycloidal_law_is_paper_001s() {
    let law = Law::Cycloidal {
        t0: 1.0,
        t1: 3.0,
        q0: 0.2,
        q1: 1.2,
    };
    let start = law.sample(1.0);
    let end = law.sample(3.0);
    assert_eq!((start.q, start.qd, start.qdd), (0.2, 0.0, 0.0));
    assert_eq!((end.q, end.qd, end.qdd), (1.2, 0.0, 0.0));
    // Midway: half the stroke at twice the mean speed, zero acceleration.
    let mid = law.sample(2.0);
    assert!((mid.q - 0.7).abs() < 1e-15);
    assert!((mid.qd - 2.0 * 1.0 / 2.0).abs() < 1e-15);
    assert!(mid.qdd.abs() < 1e-14);
    // Peak acceleration 2 pi h / T^2 at a quarter.
    assert!((law.sample(1.5).qdd - 2.0 * PI * 1.0 / 4.0).abs() < 1e-14);
    derivatives_agree(&law, &[1.3, 2.2, 2.9]);
}

#[test]
fn sinusoid_and_its_derivatives() {
    let law = Law::Sinusoid {
        offset: 0.1,
        amplitude: 0.5,
        frequency: 0.25,
        phase: 0.3,
    };
    let w = 2.0 * PI * 0.25;
    for t in [0.0, 0.4, 1.7, 3.9] {
        let s = law.sample(t);
        assert!((s.q - (0.1 + 0.5 * (w * t + 0.3).sin())).abs() < 1e-15);
        assert!((s.qd - 0.5 * w * (w * t + 0.3).cos()).abs() < 1e-15);
        assert!((s.qdd + 0.5 * w * w * (w * t + 0.3).sin()).abs() < 1e-15);
    }
    derivatives_agree(&law, &[0.5, 2.0]);
}

#[test]
fn step_is_adams_cubic_step() {
    // ADAMS: STEP(x, x0, h0, x1, h1) = h0 for x <= x0, h1 for x >= x1, and
    // h0 + a D^2 (3 - 2 D) between, a = h1 - h0, D = (x - x0) / (x1 - x0).
    let (x0, h0, x1, h1) = (1.0, 2.0, 3.0, -4.0);
    assert_eq!(step(0.5, x0, h0, x1, h1).q, h0);
    assert_eq!(step(1.0, x0, h0, x1, h1).q, h0);
    assert_eq!(step(3.0, x0, h0, x1, h1).q, h1);
    assert_eq!(step(9.0, x0, h0, x1, h1).q, h1);
    for x in [1.25, 2.0, 2.6] {
        let d: f64 = (x - x0) / (x1 - x0);
        let want = h0 + (h1 - h0) * d * d * (3.0 - 2.0 * d);
        assert!((step(x, x0, h0, x1, h1).q - want).abs() < 1e-15);
    }
    // Zero slope at both ends, the steepest slope 1.5 a / T at the middle.
    assert!(step(1.0 + 1e-12, x0, h0, x1, h1).qd.abs() < 1e-10);
    assert!((step(2.0, x0, h0, x1, h1).qd - 1.5 * (h1 - h0) / 2.0).abs() < 1e-15);
    let sum = Law::Steps {
        offset: 0.0,
        steps: vec![[0.0, 0.0, 1.0, 0.5], [2.0, 0.0, 3.0, -0.5]],
    };
    assert_eq!(sum.sample(1.5).q, 0.5);
    assert_eq!(sum.sample(4.0).q, 0.0);
    derivatives_agree(&sum, &[0.3, 0.8, 2.5]);
}

#[test]
fn bundled_trajectory_files_load_with_units() {
    let puma = load(&robots().join("puma560.toml"));
    let traj = trajectory::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/trajectories/puma560_pick.toml"),
        &puma,
    )
    .unwrap();
    assert_eq!(traj.laws.len(), 6);
    assert_eq!(traj.duration, 4.0);
    assert_eq!(traj.samples(), 4001);
    // joint1 reaches 90 deg at t = 2.
    assert!((traj.laws[0].sample(2.0).q - PI / 2.0).abs() < 1e-15);
    for (robot, file) in [
        ("arm5_dh.toml", "arm5_paper.toml"),
        ("scara_rrp.toml", "scara_rrp_cycloidal.toml"),
        ("daiv1.toml", "scara_rrp_cycloidal.toml"),
        ("planar_2r.toml", "planar_2r_swing.toml"),
    ] {
        let robot = load(&robots().join(robot));
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../examples/trajectories")
            .join(file);
        if let Err(e) = trajectory::load(&path, &robot) {
            panic!("{e}");
        }
    }
    let scara = load(&robots().join("scara_rrp.toml"));
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/trajectories/scara_rrp_cycloidal.toml");
    let t = trajectory::load(&path, &scara).unwrap();
    assert!((t.laws[2].sample(2.0).q + 0.1).abs() < 1e-15, "100 mm");
}

fn error(text: &str) -> String {
    let robot = load(&robots().join("scara_rrp.toml"));
    match trajectory::parse_str(Path::new("move.toml"), text, &robot) {
        Ok(t) => panic!("accepted: {t:?}\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_trajectory_files_get_located_errors() {
    let cases: &[(&str, &[&str])] = &[
        (
            "[[joint]]\nname = \"joint1\"\nlaw = \"cubic\"\npoints = [[0, 0, 0], [0, 1, 0]]\n",
            &[
                "move.toml:4:22: error: time 0 does not follow 0",
                "must increase strictly",
            ],
        ),
        (
            "[[joint]]\nname = \"jiont1\"\nlaw = \"constant\"\nvalue = 1\n",
            &[
                "move.toml:2:8: error: robot `scara_rrp` has no joint \"jiont1\"",
                "did you mean \"joint1\"?",
            ],
        ),
        (
            "[[joint]]\nname = \"joint1\"\nlaw = \"spline\"\n",
            &[
                "move.toml:3:7: error: unknown law \"spline\"",
                "constant, cubic, quintic",
            ],
        ),
        (
            "[[joint]]\nname = \"joint3\"\nlaw = \"constant\"\nunit = \"deg\"\nvalue = 1\n",
            &[
                "move.toml:4:8: error: unit \"deg\" does not fit this joint",
                "\"m\" or \"mm\"",
            ],
        ),
        (
            "[[joint]]\nname = \"joint1\"\nlaw = \"cycloidal\"\nt0 = 2\nt1 = 1\nq1 = 1\n",
            &["move.toml:5:6: error: cycloidal law ends at t1 = 1, not after t0 = 2"],
        ),
        (
            "[[joint]]\nname = \"joint1\"\nlaw = \"sinusoid\"\namplitude = 1\nfrequency = -2\n",
            &["move.toml:5:13: error: frequency -2 Hz"],
        ),
        (
            "[[joint]]\nname = \"joint1\"\nlaw = \"steps\"\nsteps = [[0, 0, 1]]\n",
            &["move.toml:4:10: error: `steps` has 3 entries, expected 4"],
        ),
        (
            "[[joint]]\nname = \"joint1\"\nlaw = \"cubic\"\npoints = [[0, 0, \"x\"], [1, 1, 0]]\n",
            &["move.toml:4:18:", "`points`"],
        ),
        (
            "[[joint]]\nname = \"joint1\"\nlaw = \"constant\"\nvalue = 1\n[[joint]]\nname = \"joint1\"\nlaw = \"constant\"\nvalue = 2\n",
            &[
                "move.toml:6:8: error: joint \"joint1\" is given a second law",
                "line 2, column 8",
            ],
        ),
        (
            "[trajectory]\nduration = 0\n[[joint]]\nname = \"joint1\"\nlaw = \"constant\"\nvalue = 1\n",
            &["move.toml:2:12: error: `duration` must be a positive number"],
        ),
        (
            "[trajectory]\nduration = 1e6\nsample_rate = 1e6\n",
            &["samples; the limit is"],
        ),
        (
            "[trajectory]\ndurration = 1\n",
            &["move.toml:2:1: error: unknown key `durration`"],
        ),
        ("[[joint]\nname = 1", &["move.toml:1:", "malformed TOML"]),
        (
            "[[joint]]\nname = \"joint1\"\nlaw = \"constant\"\nvalue = nan\n",
            &["move.toml:4:9: error: `value` is NaN"],
        ),
    ];
    for (text, wants) in cases {
        let e = error(text);
        for want in *wants {
            assert!(e.contains(want), "want {want:?} in\n{e}\nfor\n{text}");
        }
    }
}

#[test]
fn joints_without_a_law_are_held_with_a_warning() {
    let robot = load(&robots().join("scara_rrp.toml"));
    let t = trajectory::parse_str(
        Path::new("move.toml"),
        "[[joint]]\nname = \"joint2\"\nlaw = \"cycloidal\"\nt1 = 1\nq1 = 1\n",
        &robot,
    )
    .unwrap();
    assert_eq!(t.laws[0], Law::Constant(0.0));
    assert_eq!(t.duration, 1.0);
}

/// A misspelt joint is one error: the joint it stands for is not also reported as missing
/// its law (that warning came first, at 1:1, and read as the problem).
#[test]
fn a_misspelt_joint_is_reported_once_and_first() {
    let e = error("[[joint]]\nname = \"jiont1\"\nlaw = \"constant\"\nvalue = 1\n");
    assert!(
        e.starts_with("move.toml:2:8: error: robot `scara_rrp` has no joint \"jiont1\""),
        "{e}"
    );
    assert!(!e.contains("\"joint1\" has no law"), "{e}");
    // The joints that no name stands for are still held at 0 with a warning.
    assert!(e.contains("\"joint2\" has no law"), "{e}");
}
