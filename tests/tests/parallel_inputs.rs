//! Bad mechanism files and trajectories: each refused with a located message and a hint,
//! never a panic. Each case edits a bundled mechanism (examples/mechanisms) in one place.

use dyngen::parallel;
use std::path::{Path, PathBuf};

fn bundled(name: &str) -> String {
    if name == "lift_free.toml" {
        // tests/robots/lift1.toml without its length range.
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("robots/lift1.toml");
        let text = std::fs::read_to_string(path).expect("lift1");
        return text.replace("length = [\"300 mm\", \"700 mm\"]\n", "");
    }
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/mechanisms")
        .join(name);
    std::fs::read_to_string(path).expect("bundled mechanism")
}

/// Loads mechanism text under a made-up path.
fn parse_str(path: &Path, text: &str) -> Result<parallel::Mechanism, dyngen::LoadError> {
    dyngen::load_str(path, text).map(|l| match l.system {
        dyngen::System::Mechanism(m) => m,
        dyngen::System::Robot(r) => panic!("`{}` loaded as a robot", r.name),
    })
}

/// Replaces `from` (which must occur) and returns the rendered errors.
fn errors_after(name: &str, from: &str, to: &str) -> String {
    let text = bundled(name);
    assert!(text.contains(from), "{name} has no {from:?}");
    let edited = text.replacen(from, to, 1);
    match parse_str(Path::new(name), &edited) {
        Ok(_) => panic!("{name} with {to:?} was accepted"),
        Err(e) => e.to_string(),
    }
}

fn assert_has(rendered: &str, parts: &[&str]) {
    for p in parts {
        assert!(rendered.contains(p), "missing {p:?} in:\n{rendered}");
    }
}

#[test]
fn the_papers_printed_platform_tensor_of_003_is_refused() {
    let printed = "inertia = { ixx = 0.034, iyy = 0.067, izz = 0.033, ixz = -0.04208, iyz = 3.142e-3, ixy = -3.14e-8 }";
    let text = bundled("sps3u.toml");
    let line = text
        .lines()
        .position(|l| l.starts_with("inertia = { ixx = 0.034"))
        .unwrap()
        + 1;
    let e = errors_after(
        "sps3u.toml",
        "inertia = { ixx = 0.034, iyy = 0.033, izz = 0.065, ixy = -4.208e-3, ixz = -3.14e-8, iyz = 3.142e-3 }",
        printed,
    );
    assert_has(
        &e,
        &[
            &format!("sps3u.toml:{line}:11: error"),
            "not positive semi-definite",
            "-0.0086",
        ],
    );
}

#[test]
fn expression_errors_point_inside_the_string() {
    let e = errors_after(
        "rrs3.toml",
        "angles = [\"atan(sin(beta)",
        "angles = [\"atan(sin(betta)",
    );
    assert_has(&e, &["unknown name `betta`", "did you mean `beta`?"]);
    let text = bundled("rrs3.toml");
    let line = text
        .lines()
        .position(|l| l.starts_with("angles = ["))
        .unwrap()
        + 1;
    // `angles = ["atan(sin(` is 20 characters: the name starts at column 21.
    assert_has(&e, &[&format!("rrs3.toml:{line}:21: error")]);
    let e = errors_after(
        "rrs3.toml",
        "position = [\n    \"-0.1*sin(",
        "position = [\n    \"-0.1*sin(*",
    );
    assert_has(&e, &["unexpected `*`"]);
}

#[test]
fn leg_mistakes_are_located_with_hints() {
    assert_has(
        &errors_after("gough_stewart.toml", "kind = \"UPS\"", "kind = \"UPSS\""),
        &["unknown leg kind \"UPSS\"", "did you mean \"UPS\"?"],
    );
    assert_has(
        &errors_after(
            "gough_stewart.toml",
            "neutral = [0, 0, 1]",
            "neutral = [0.3, 0, 1]",
        ),
        &["`neutral` is not perpendicular to `axis`"],
    );
    assert_has(
        &errors_after("rrs3.toml", "branch = -1", "branch = 2"),
        &["`branch` is 1 or -1"],
    );
    assert_has(
        &errors_after("rrs3.toml", "crank = \"160 mm\"", "crank = \"-160 mm\""),
        &["`crank` must be a positive length"],
    );
    assert_has(
        &errors_after("rrs3.toml", "segment = \"crank\"", "segment = \"cylinder\""),
        &[
            "a RRS leg has no segment \"cylinder\"",
            "its segments are crank, link",
        ],
    );
    assert_has(
        &errors_after(
            "rrs3.toml",
            "actuated = [\"crank\"]",
            "actuated = [\"knee\"]",
        ),
        &[
            "a RRS leg has no joint \"knee\"",
            "its joints are crank, elbow",
        ],
    );
    assert_has(
        &errors_after("sps3u.toml", "com = [0, 0, 0.12]", "com = [0.01, 0, 0.12]"),
        &["must be axisymmetric"],
    );
    assert_has(
        &errors_after(
            "ups3_bionic.toml",
            "length = [\"450 mm\", \"750 mm\"]",
            "length = [\"750 mm\", \"450 mm\"]",
        ),
        &["is not a range"],
    );
    assert_has(
        &errors_after("ups3_bionic.toml", "joint = \"length\"", "joint = \"u2\""),
        &["rotor on \"u2\", which is not an actuated joint"],
    );
}

#[test]
fn mechanism_level_mistakes_are_refused() {
    assert_has(
        &errors_after("gough_stewart.toml", "euler = \"ZYX\"", "euler = \"ZZX\""),
        &["is not an Euler sequence"],
    );
    assert_has(
        &errors_after(
            "gough_stewart.toml",
            "name = \"gough_stewart\"",
            "name = \"gough stewart\"",
        ),
        &["is not a Rust identifier"],
    );
    assert_has(
        &errors_after(
            "gough_stewart.toml",
            "home = [0, 0, 0.8, 0, 0, 0]",
            "home = [0, 0, 5, 0, 0, 0]",
        ),
        &["cannot reach the home pose"],
    );
    assert_has(
        &errors_after(
            "gough_stewart.toml",
            "home = [0, 0, 0.8, 0, 0, 0]",
            "home = [0, 0, 0.8]",
        ),
        &["`home` has 3 values for 6 coordinates"],
    );
    assert_has(
        &errors_after(
            "gough_stewart.toml",
            "angles = [\"yaw\", \"pitch\", \"roll\"]",
            "angles = [\"yaw\", \"pitch\", \"0\"]",
        ),
        &["coordinate `roll` moves nothing"],
    );
    let text = bundled("sps3u.toml").replace("actuated = [\"length\"]\n", "");
    let e = parse_str(Path::new("sps3u.toml"), &text)
        .unwrap_err()
        .to_string();
    assert_has(
        &e,
        &["0 actuated joints for 2 coordinates", "under-actuated"],
    );
    assert_has(
        &errors_after("sps3u.toml", "mass = 4.5", "mass = 0"),
        &["the platform has no mass"],
    );
    assert_has(
        &errors_after(
            "sps3u.toml",
            "force = [0, 0, -600]",
            "force = [0, 0, 1e999]",
        ),
        &["`force` has an entry that is not a finite number"],
    );
    assert_has(
        &errors_after(
            "sps3u.toml",
            "coordinates = [\"alpha\", \"beta\"]",
            "coordinates = [\"alpha\", \"alpha\"]",
        ),
        &["listed twice"],
    );
    let e = dyngen::load_str(Path::new("empty.toml"), "x = 1\n")
        .unwrap_err()
        .to_string();
    assert_has(&e, &["missing [robot] table", "[mechanism]"]);
}

#[test]
fn trajectories_name_the_mechanisms_coordinates() {
    let mech = parse_str(Path::new("rrs3.toml"), &bundled("rrs3.toml")).unwrap();
    let target = dyngen::trajectory::parse::Target::of(&dyngen::System::Mechanism(mech));
    let text = "[[coordinate]]\nname = \"zz\"\nlaw = \"constant\"\nvalue = 0.2\n[trajectory]\nduration = 1\n";
    let e = dyngen::trajectory::parse::parse_for(Path::new("t.toml"), text, &target)
        .unwrap_err()
        .to_string();
    assert_has(
        &e,
        &[
            "t.toml:2:8: error: mechanism `rrs3` has no coordinate \"zz\"",
            "did you mean \"z\"?",
        ],
    );
    // z only moves the platform's position (beta also enters X_p and Y_p, so it takes any unit).
    let text = "[[coordinate]]\nname = \"z\"\nlaw = \"constant\"\nunit = \"deg\"\nvalue = 2\n[trajectory]\nduration = 1\n";
    let e = dyngen::trajectory::parse::parse_for(Path::new("t.toml"), text, &target)
        .unwrap_err()
        .to_string();
    assert_has(&e, &["unit \"deg\" does not fit"]);
    let text = "[[coordinate]]\nname = \"z\"\nlaw = \"constant\"\nunit = \"mm\"\nvalue = 200\n[trajectory]\nduration = 1\n";
    let t = dyngen::trajectory::parse::parse_for(Path::new("t.toml"), text, &target).unwrap();
    let (mut x, mut xd, mut xdd) = ([0.0; 3], [0.0; 3], [0.0; 3]);
    t.sample(0.5, &mut x, &mut xd, &mut xdd);
    assert!((x[0] - 0.2).abs() < 1e-15);
}

#[test]
fn one_mistake_gives_one_message() {
    // A typo in a leg's kind stops that leg early: its other keys are not "unknown".
    let e = errors_after("gough_stewart.toml", "kind = \"UPS\"", "kind = \"UPX\"");
    assert!(!e.contains("unknown key"), "{e}");
    // A bad `home` is not also "missing".
    let e = errors_after("sps3u.toml", "home = [0, 0]", "home = [0, \"x\"]");
    assert!(!e.contains("missing `home`"), "{e}");
}

#[test]
fn names_and_expressions_cannot_break_the_generated_file() {
    let e = errors_after(
        "sps3u.toml",
        "name = \"leg1\"",
        "name = \"a\\npub fn x() {}\"",
    );
    assert_has(
        &e,
        &["a leg name is 1 to 128 characters without control characters"],
    );
    let long = format!("\"{}0\"", "z + ".repeat(600));
    let e = errors_after(
        "lift_free.toml",
        "position = [\"0\", \"0\", \"z\"]",
        &format!("position = [\"0\", \"0\", {long}]"),
    );
    assert_has(&e, &["the limit is 2000"]);
    // Just under the limit, a chain of 450 additions parses and evaluates.
    let chain = format!("\"{}z\"", "0 + ".repeat(450));
    let text = bundled("lift_free.toml").replacen(
        "position = [\"0\", \"0\", \"z\"]",
        &format!("position = [\"0\", \"0\", {chain}]"),
        1,
    );
    assert!(parse_str(Path::new("lift_free.toml"), &text).is_ok());
}

#[test]
fn a_leg_without_range_refuses_zero_length() {
    let mech = parse_str(Path::new("lift_free.toml"), &bundled("lift_free.toml")).unwrap();
    let rt = parallel::runtime::Runtime::new(&mech);
    let eval = |x: f64| rt.call("mass_matrix", &[x], &[0.0], &[0.0]);
    assert!(eval(0.5).is_ok());
    assert_eq!(
        eval(0.0).unwrap_err(),
        parallel::PoseError::Unreachable { leg: 0 }
    );
    let e = errors_after(
        "ups3_bionic.toml",
        "[[leg.rotor]]\njoint = \"length\"",
        "[[leg.rotor]]\njoint = \"length\"\ninertia = 1e-6\nratio = 10\n[[leg.rotor]]\njoint = \"length\"",
    );
    assert_has(&e, &["a second rotor on \"length\""]);
}

/// Pose expressions are guarded like the legs' own square roots and divisions: where one is
/// undefined (or its derivative is infinite) every function returns `Err(Undefined)`, never
/// `Ok(NaN)`.
#[test]
fn undefined_pose_expressions_return_an_error_not_nan() {
    let position = "position = [\"0\", \"0\", \"z\"]";
    for (z, at, fine) in [
        ("z + 0.001 / (z - 0.55)", 0.55, 0.6),
        ("sqrt(z - 0.5) + 0.5", 0.5, 0.6),
        ("sqrt(z - 0.5) + 0.5", 0.4, 0.7),
        ("0.5 + 0.1 * asin(z - 0.5) / 1.6", 1.5, 0.6),
    ] {
        let text = bundled("lift_free.toml")
            .replacen(position, &format!("position = [\"0\", \"0\", \"{z}\"]"), 1)
            .replacen("home = [0.5]", "home = [0.6]", 1);
        assert!(text.contains(z) && text.contains("home = [0.6]"));
        let mech = parse_str(Path::new("lift_free.toml"), &text).unwrap();
        let rt = parallel::runtime::Runtime::new(&mech);
        for name in [
            "mass_matrix",
            "gravity",
            "inverse_dynamics",
            "kinetic_energy",
        ] {
            let got = rt.call(name, &[at], &[0.1], &[0.2]);
            assert_eq!(
                got,
                Err(parallel::PoseError::Undefined),
                "{z} at {at}: {name}"
            );
            let ok = rt.call(name, &[fine], &[0.1], &[0.2]).unwrap();
            assert!(
                ok.iter().all(|v| v.is_finite()),
                "{z} at {fine}: {name} {ok:?}"
            );
        }
    }
    let text = bundled("lift_free.toml").replacen(
        position,
        "position = [\"0\", \"0\", \"1 / (z - 0.5)\"]",
        1,
    );
    assert!(text.contains("home = [0.5]"), "lift_free's home is z = 0.5");
    let e = parse_str(Path::new("lift_free.toml"), &text)
        .unwrap_err()
        .to_string();
    assert_has(&e, &["a pose expression is undefined at the home pose"]);
}

#[test]
fn rotor_friction_is_read_and_refused_located() {
    // With a rotor's inertia, and in the units of a length actuator.
    let text = bundled("ups3_bionic.toml").replacen(
        "ratio = 1256.637\n",
        "ratio = 1256.637\nviscous = \"30 N s/m\"\ncoulomb = \"4 N\"\n",
        1,
    );
    let mech = parse_str(Path::new("ups3_bionic.toml"), &text).unwrap();
    let length = mech.legs[0].actuated.iter().find(|a| a.joint == 2).unwrap();
    assert_eq!((length.viscous, length.coulomb), (30.0, 4.0));
    assert!((length.reflected_inertia - 1256.637f64.powi(2) * 5e-7).abs() < 1e-15);
    let line = bundled("ups3_bionic.toml")
        .lines()
        .position(|l| l.starts_with("ratio = 1256.637"))
        .unwrap()
        + 2;
    assert_has(
        &errors_after(
            "ups3_bionic.toml",
            "ratio = 1256.637\n",
            "ratio = 1256.637\nviscous = -3\n",
        ),
        &[
            &format!(
                "ups3_bionic.toml:{line}:11: error: rotor `viscous` = -3 is not a friction coefficient"
            ),
            "hint: friction coefficients are zero or positive",
        ],
    );
    // Friction alone: a table without inertia and ratio, once per joint.
    let rod = "inertia = { ixx = 1.658e-3, iyy = 1.658e-3, izz = 0 }\n";
    assert_has(
        &errors_after(
            "sps3u.toml",
            rod,
            &format!("{rod}[[leg.rotor]]\njoint = \"length\"\ncoulomb = 1e999\n"),
        ),
        &["rotor `coulomb` = inf is not a friction coefficient"],
    );
    assert_has(
        &errors_after(
            "sps3u.toml",
            rod,
            &format!(
                "{rod}[[leg.rotor]]\njoint = \"length\"\nviscous = 1\n[[leg.rotor]]\njoint = \"length\"\n"
            ),
        ),
        &["a second rotor on \"length\""],
    );
}

#[test]
fn a_rotor_value_out_of_range_is_located_and_named() {
    assert_has(
        &errors_after("ups3_bionic.toml", "ratio = 1256.637", "ratio = 1e9"),
        &[":9: error: rotor `ratio` = 1000000000 is not below 1e9"],
    );
    let e = errors_after("ups3_bionic.toml", "ratio = 1256.637", "ratio = -3");
    assert_has(&e, &["rotor `ratio` = -3 is negative"]);
    assert!(!e.contains("non-negative numbers"), "{e}");
}

/// An error inside a multi-line (`"""`) expression string points at the character itself.
#[test]
fn errors_in_multi_line_expression_strings_are_located_exactly() {
    let single =
        "angles = [\"atan(sin(beta)*sin(gamma)/(cos(beta) + cos(gamma)))\", \"beta\", \"gamma\"]";
    for (text, at) in [
        (
            "angles = [\"\"\"atan(beta) + $\"\"\", \"beta\", \"gamma\"]",
            "23:27:",
        ),
        (
            "angles = [\"\"\"\natan(beta) + $\"\"\", \"beta\", \"gamma\"]",
            "24:14:",
        ),
        (
            "angles = ['''atan(beta) + $''', \"beta\", \"gamma\"]",
            "23:27:",
        ),
    ] {
        let e = errors_after("rrs3.toml", single, text);
        assert_has(
            &e,
            &[&format!("rrs3.toml:{at} error: `angles`: unexpected `$`")],
        );
    }
}

/// A bad leg is reported as itself, first; the actuators it takes with it do not make a
/// second, misplaced "under-actuated" error.
#[test]
fn a_bad_leg_is_its_own_first_error() {
    for (from, to, want) in [
        (
            "axis = [1.0, 0, 0]",
            "axis = [0, 0, 0]",
            "`axis` has no direction",
        ),
        (
            "neutral = [0, 0, 1]",
            "neutral = [1, 0, 0]",
            "`neutral` is not perpendicular to `axis`",
        ),
    ] {
        let e = errors_after("ups3_bionic.toml", from, to);
        let first = e.lines().next().unwrap();
        assert!(first.contains(want), "{first}");
        assert!(!e.contains("under-actuated"), "{e}");
    }
}

/// Lower-case Euler sequences turn about the fixed axes (SciPy's convention): "xyz" with
/// angles (roll, pitch, yaw) is the same platform as "ZYX" with (yaw, pitch, roll); a mixed
/// case is refused rather than guessed.
#[test]
fn euler_case_says_fixed_or_moving_axes() {
    let moving = parse_str(Path::new("gs.toml"), &bundled("gough_stewart.toml")).unwrap();
    let fixed_text = bundled("gough_stewart.toml")
        .replacen("euler = \"ZYX\"", "euler = \"xyz\"", 1)
        .replacen(
            "angles = [\"yaw\", \"pitch\", \"roll\"]",
            "angles = [\"roll\", \"pitch\", \"yaw\"]",
            1,
        );
    assert!(
        fixed_text.contains("euler = \"xyz\"")
            && fixed_text.contains("[\"roll\", \"pitch\", \"yaw\"]")
    );
    let fixed = parse_str(Path::new("gs.toml"), &fixed_text).unwrap();
    assert_eq!(moving, fixed);
    assert_has(
        &errors_after("gough_stewart.toml", "euler = \"ZYX\"", "euler = \"zYx\""),
        &[
            "euler \"zYx\" is not an Euler sequence",
            "lower case about the fixed ones",
        ],
    );
}

fn twin_lift() -> String {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("robots/twin_lift.toml");
    std::fs::read_to_string(path).expect("twin_lift")
}

/// At z = 0 the twin lift's two legs lie along x and hold nothing vertically: a home pose
/// there was accepted, and the reference and the analyses started from a singular pose.
#[test]
fn a_home_pose_at_an_actuation_singularity_is_refused() {
    let text = twin_lift();
    let singular = text.replacen("home = [0, 0.4]", "home = [0, 0]", 1);
    assert_ne!(text, singular);
    let line = 1 + text.lines().position(|l| l.starts_with("home = ")).unwrap();
    let e = parse_str(Path::new("twin.toml"), &singular)
        .unwrap_err()
        .to_string();
    assert_has(
        &e,
        &[
            &format!("twin.toml:{line}:8: error: the home pose is at an actuation singularity"),
            "hint: choose a home pose where the actuation Jacobian has full rank",
        ],
    );
    assert!(parse_str(Path::new("twin.toml"), &text).is_ok());
}

/// Two legs in one place (same kind, base and platform points) are refused at the second.
#[test]
fn a_leg_that_repeats_another_is_refused() {
    let text = twin_lift();
    let line = text.lines().position(|l| l == "name = \"right\"").unwrap();
    let twin = text.replacen("base = [0.3, 0, 0]", "base = [-0.3, 0, 0]", 1);
    assert_ne!(text, twin);
    let e = parse_str(Path::new("twin.toml"), &twin)
        .unwrap_err()
        .to_string();
    assert_has(
        &e,
        &[
            &format!("twin.toml:{line}:1: error: leg \"right\" repeats leg \"left\""),
            "give each leg its own base or platform point",
        ],
    );
}
