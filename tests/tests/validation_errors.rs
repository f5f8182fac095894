//! Every validation rule: the message, the line and column it points at, and the hint.

use dyngen::diag::Severity;
use std::path::Path;

/// (location "line:col", severity, message, hint) of every diagnostic for a description.
fn diagnostics(name: &str, text: &str) -> Vec<(String, Severity, String, String)> {
    let list = match dyngen::load_str(Path::new(name), text) {
        Ok(loaded) => loaded.warnings,
        Err(dyngen::LoadError::Invalid(d)) => d,
        Err(e) => panic!("unexpected: {e}"),
    };
    list.iter()
        .map(|d| {
            let (line, col) = d.line_col();
            (
                format!("{line}:{col}"),
                d.severity,
                d.message.clone(),
                d.hint.clone().unwrap_or_default(),
            )
        })
        .collect()
}

/// Asserts that an error containing `message` is reported at `at` ("line:col").
fn expect_error(name: &str, text: &str, at: &str, message: &str) -> (String, String) {
    let all = diagnostics(name, text);
    match all
        .iter()
        .find(|(_, s, m, _)| *s == Severity::Error && m.contains(message))
    {
        Some((loc, _, m, h)) => {
            assert_eq!(loc, at, "location of {m:?}; all: {all:#?}");
            (m.clone(), h.clone())
        }
        None => panic!("no error containing {message:?}; got {all:#?}"),
    }
}

const HEADER: &str = "[robot]\nname = \"t\"\n[[link]]\nname = \"base\"\n";

/// A valid one-joint robot after the header, with `extra` appended.
fn robot(extra: &str) -> String {
    format!(
        "{HEADER}[[link]]\nname = \"arm\"\nmass = 1.0\ninertia = {{ ixx = 0.01, iyy = 0.01, izz = 0.01 }}\n[[joint]]\nname = \"j1\"\ntype = \"revolute\"\nparent = \"base\"\nchild = \"arm\"\n{extra}"
    )
}

#[test]
fn malformed_toml() {
    let (m, _) = expect_error(
        "a.toml",
        "[robot]\nname = = \"x\"\n",
        "2:8",
        "malformed TOML",
    );
    assert!(m.contains("malformed TOML"), "{m}");
}

#[test]
fn malformed_xml() {
    expect_error(
        "a.urdf",
        "<robot name=\"x\">\n  <link name=\"a\">\n</robot>\n",
        "3:1",
        "malformed XML",
    );
}

#[test]
fn non_finite_numbers() {
    let text = format!("{HEADER}[[link]]\nname = \"arm\"\nmass = inf\ncom = [nan, 0, 0]\n");
    let (_, hint) = expect_error("a.toml", &text, "7:8", "mass of link \"arm\" is inf");
    assert!(hint.contains("finite"));
    expect_error("a.toml", &text, "8:7", "`com` has a non-finite entry");
}

#[test]
fn negative_mass() {
    let text = format!("{HEADER}[[link]]\nname = \"arm\"\nmass = -2.0\n");
    let (_, hint) = expect_error(
        "a.toml",
        &text,
        "7:8",
        "negative mass -2 kg on link \"arm\"",
    );
    assert!(hint.contains("zero or positive"));
}

#[test]
fn paper_003_platform_inertia_is_not_positive_definite() {
    let text = format!(
        "{HEADER}[[link]]\nname = \"platform\"\nmass = 4.5\ninertia = {{ ixx = 0.034, iyy = 0.067, izz = 0.033, ixy = -3.14e-8, ixz = -4.208e-2, iyz = 3.142e-3 }}\n"
    );
    let (m, _) = expect_error("p003.toml", &text, "8:11", "is not positive semi-definite");
    assert!(
        m.contains("principal moments (eigenvalues) are -0.00864"),
        "{m}"
    );
}

#[test]
fn paper_001_platform_breaks_the_triangle_inequality() {
    let text = format!(
        "{HEADER}[[link]]\nname = \"platform\"\nmass = 0.25\ninertia = {{ ixx = 0.0174, iyy = 0.00045, izz = 0.0179 }}\n"
    );
    let (m, hint) = expect_error("p001.toml", &text, "8:11", "breaks the triangle inequality");
    assert!(m.contains("0.00045, 0.0174, 0.0179"), "{m}");
    assert!(hint.contains("at most the sum of the other two"));
}

#[test]
fn asymmetric_inertia_matrix() {
    let text = format!(
        "{HEADER}[[link]]\nname = \"arm\"\nmass = 1\ninertia = [[0.1, 0.01, 0], [0.02, 0.1, 0], [0, 0, 0.1]]\n"
    );
    expect_error(
        "a.toml",
        &text,
        "8:29",
        "is not symmetric: I[1][0] = 0.02 but I[0][1] = 0.01",
    );
}

#[test]
fn zero_axis() {
    let (_, hint) = expect_error(
        "a.toml",
        &robot("axis = [0, 0, 0]\n"),
        "14:8",
        "joint \"j1\" has a zero axis",
    );
    assert!(hint.contains("direction"));
}

#[test]
fn unknown_parent_link_with_a_suggestion() {
    let text = robot("").replace("parent = \"base\"", "parent = \"bsae\"");
    let (_, hint) = expect_error(
        "a.toml",
        &text,
        "12:10",
        "names parent link \"bsae\", which is not defined",
    );
    assert_eq!(hint, "did you mean \"base\"?");
}

#[test]
fn unknown_child_link() {
    let text = robot("").replace("child = \"arm\"", "child = \"forearm\"");
    expect_error("a.toml", &text, "13:9", "names child link \"forearm\"");
}

#[test]
fn cycle() {
    let text = format!(
        "{HEADER}[[link]]\nname = \"a\"\n[[link]]\nname = \"b\"\n[[joint]]\nname = \"j1\"\ntype = \"revolute\"\nparent = \"base\"\nchild = \"base2\"\n[[link]]\nname = \"base2\"\n[[joint]]\nname = \"ab\"\ntype = \"revolute\"\nparent = \"a\"\nchild = \"b\"\n[[joint]]\nname = \"ba\"\ntype = \"revolute\"\nparent = \"b\"\nchild = \"a\"\n"
    );
    let (m, _) = expect_error("a.toml", &text, "16:1", "form a cycle");
    assert!(m.contains("\"ab\", \"ba\""), "{m}");
}

#[test]
fn link_with_two_parents() {
    let text = robot(
        "[[joint]]\nname = \"j2\"\ntype = \"revolute\"\nparent = \"base\"\nchild = \"arm\"\n",
    );
    expect_error(
        "a.toml",
        &text,
        "18:9",
        "link \"arm\" has two parents: joints \"j1\" and \"j2\"",
    );
}

#[test]
fn disconnected_link() {
    let text = robot("[[link]]\nname = \"loose\"\n");
    expect_error(
        "a.toml",
        &text,
        "15:8",
        "link \"loose\" is not connected to the tree",
    );
}

#[test]
fn duplicate_names() {
    let text = robot(
        "[[link]]\nname = \"arm\"\n[[joint]]\nname = \"j1\"\ntype = \"fixed\"\nparent = \"arm\"\nchild = \"base\"\n",
    );
    let (_, hint) = expect_error("a.toml", &text, "15:8", "duplicate link name \"arm\"");
    assert!(hint.contains("a.toml:6:8"), "{hint}");
    expect_error("a.toml", &text, "17:8", "duplicate joint name \"j1\"");
}

#[test]
fn unsupported_joint_type() {
    let text = robot("").replace("type = \"revolute\"", "type = \"floating\"");
    let (_, hint) = expect_error(
        "a.toml",
        &text,
        "11:8",
        "unsupported joint type \"floating\"",
    );
    assert!(hint.contains("revolute, continuous, prismatic and fixed"));
    let urdf = "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n<joint name=\"j\" type=\"planar\">\n<parent link=\"a\"/><child link=\"b\"/></joint>\n</robot>\n";
    expect_error("a.urdf", urdf, "4:23", "unsupported joint type \"planar\"");
}

#[test]
fn robot_name_that_is_not_an_identifier() {
    let text = robot("").replace("name = \"t\"", "name = \"my robot\"");
    let (_, hint) = expect_error(
        "a.toml",
        &text,
        "2:8",
        "robot name \"my robot\" is not a Rust identifier",
    );
    assert!(hint.contains("name = \"my_robot\""), "{hint}");
    let injected = robot("").replace("name = \"t\"", "name = \"x {} fn main() {}\"");
    expect_error("a.toml", &injected, "2:8", "is not a Rust identifier");
}

#[test]
fn urdf_robot_name_is_sanitised_with_a_warning() {
    let urdf = "<robot name=\"UR5 (copy)\">\n<link name=\"a\"/>\n<link name=\"b\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" iyy=\"1\" izz=\"1\"/></inertial></link>\n<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/></joint>\n</robot>\n";
    let loaded = dyngen::load_str(Path::new("a.urdf"), urdf).unwrap();
    assert_eq!(loaded.system.name(), "ur5_copy");
    let w: Vec<_> = loaded.warnings.warnings().collect();
    assert_eq!(w.len(), 1);
    assert!(w[0].message.contains("the module is named `ur5_copy`"));
    assert_eq!(w[0].line_col(), (1, 14));
}

#[test]
fn joint_names_that_collide_as_constants() {
    let text = robot(
        "[[link]]\nname = \"b\"\n[[joint]]\nname = \"J1\"\ntype = \"revolute\"\nparent = \"arm\"\nchild = \"b\"\n",
    );
    expect_error("a.toml", &text, "17:8", "both become the constant `J1`");
}

#[test]
fn unknown_key_with_a_suggestion() {
    let text = format!(
        "{HEADER}[[link]]\nname = \"arm\"\nmass = 1\nintertia = {{ ixx = 1, iyy = 1, izz = 1 }}\n"
    );
    let (_, hint) = expect_error(
        "a.toml",
        &text,
        "8:1",
        "unknown key `intertia` in a [[link]] table",
    );
    assert_eq!(hint, "did you mean `inertia`?");
}

#[test]
fn wrong_type_and_missing_key() {
    let text = robot("axis = \"z\"\n").replace("name = \"j1\"\n", "");
    expect_error(
        "a.toml",
        &text,
        "13:8",
        "`axis` should be an array, found string",
    );
    expect_error(
        "a.toml",
        &text,
        "9:1",
        "missing `name` in a [[joint]] table",
    );
}

#[test]
fn unit_of_the_wrong_kind() {
    let (m, _) = expect_error(
        "a.toml",
        &robot("origin = { xyz = [\"90 deg\", 0, 0] }\n"),
        "14:19",
        "unknown unit \"deg\"",
    );
    assert!(m.contains("m, cm, mm"), "{m}");
}

#[test]
fn limits_out_of_order() {
    expect_error(
        "a.toml",
        &robot("limits = { lower = \"10 deg\", upper = \"-10 deg\" }\n"),
        "14:20",
        "lower limit 0.17453292519943295 is not below upper limit -0.17453292519943295",
    );
    expect_error(
        "a.toml",
        &robot("limits = { velocity = -1 }\n"),
        "14:23",
        "velocity limit -1 is not positive",
    );
}

#[test]
fn bad_actuator_parameters() {
    let text = robot("actuator = { gear_ratio = 0, rotor_inertia = -1e-4, viscous = -0.1 }\n");
    expect_error("a.toml", &text, "14:27", "gear ratio 0");
    expect_error("a.toml", &text, "14:46", "negative rotor_inertia");
    expect_error("a.toml", &text, "14:63", "negative viscous");
    let fixed = robot("actuator = { gear_ratio = 5 }\n").replace("\"revolute\"", "\"fixed\"");
    expect_error(
        "a.toml",
        &fixed,
        "14:27",
        "fixed joint \"j1\" has actuator parameters",
    );
}

#[test]
fn no_moving_joints() {
    let text = robot("").replace("\"revolute\"", "\"fixed\"");
    expect_error("a.toml", &text, "2:8", "the robot has no moving joints");
}

#[test]
fn missing_robot_table() {
    expect_error(
        "a.toml",
        "[[link]]\nname = \"a\"\n",
        "1:1",
        "missing [robot] table",
    );
}

#[test]
fn urdf_errors_are_located() {
    let urdf = "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\">\n<inertial><mass value=\"heavy\"/></inertial>\n</link>\n<joint name=\"j\" type=\"revolute\">\n<parent link=\"a\"/>\n<axis xyz=\"0 0\"/>\n</joint>\n</robot>\n";
    expect_error(
        "a.urdf",
        urdf,
        "4:24",
        "`value` = \"heavy\" is not a number",
    );
    expect_error(
        "a.urdf",
        urdf,
        "8:12",
        "`xyz` = \"0 0\" is not three numbers",
    );
    expect_error(
        "a.urdf",
        urdf,
        "6:1",
        "<joint> without <child link=\"...\"/>",
    );
}

/// A URDF with joints `j` (revolute), `k` and `f` (fixed) whose `<mimic>`s are `mimics`.
fn mimic_urdf(k_mimic: &str, f_mimic: &str) -> String {
    let body = "<inertial><mass value=\"1\"/><inertia ixx=\"1\" iyy=\"1\" izz=\"1\"/></inertial>";
    format!(
        "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\">{body}</link>\n<link name=\"c\">{body}</link>\n<link name=\"d\">{body}</link>\n<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/></joint>\n<joint name=\"k\" type=\"revolute\"><parent link=\"b\"/><child link=\"c\"/>{k_mimic}</joint>\n<joint name=\"f\" type=\"fixed\"><parent link=\"c\"/><child link=\"d\"/>{f_mimic}</joint>\n</robot>\n"
    )
}

#[test]
fn urdf_mimics_couple_and_their_misuses_are_located() {
    // A good mimic is no diagnostic: `check` names it in its summary instead.
    let d = diagnostics(
        "a.urdf",
        &mimic_urdf("<mimic joint=\"j\" multiplier=\"2\"/>", ""),
    );
    assert!(d.is_empty(), "{d:#?}");
    // On a fixed joint (Talos's grippers) it is ignored with a warning.
    let d = diagnostics("a.urdf", &mimic_urdf("", "<mimic joint=\"j\"/>"));
    assert_eq!(d.len(), 1, "{d:#?}");
    assert_eq!((d[0].0.as_str(), d[0].1), ("8:65", Severity::Warning));
    assert!(
        d[0].2.contains("fixed joint \"f\" has a <mimic>: ignored"),
        "{}",
        d[0].2
    );
    let cases = [
        (
            "<mimic joint=\"jj\"/>",
            "7:82",
            "joint \"k\" mimics joint \"jj\", which is not defined",
            "did you mean \"j\"?",
        ),
        (
            "<mimic joint=\"f\"/>",
            "7:82",
            "joint \"k\" mimics joint \"f\", which is fixed",
            "name a moving joint",
        ),
        (
            "<mimic joint=\"k\"/>",
            "7:82",
            "joint \"k\" mimics itself",
            "name the joint it follows",
        ),
        (
            "<mimic joint=\"j\" multiplier=\"inf\"/>",
            "7:97",
            "the mimic's multiplier of joint \"k\" is not finite",
            "",
        ),
        (
            "<mimic joint=\"j\" offset=\"x\"/>",
            "7:93",
            "`offset` = \"x\" is not a number",
            "",
        ),
        (
            "<mimic multiplier=\"1\"/>",
            "7:68",
            "<mimic> without the `joint` attribute",
            "",
        ),
    ];
    for (mimic, at, message, hint) in cases {
        let (_, h) = expect_error("a.urdf", &mimic_urdf(mimic, ""), at, message);
        assert!(h.contains(hint), "{mimic}: hint {h:?}");
    }
    // A cycle (j follows k, which follows j), and a chain (k follows j, which follows m).
    let text = mimic_urdf("<mimic joint=\"j\"/>", "").replace(
        "<child link=\"b\"/></joint>",
        "<child link=\"b\"/><mimic joint=\"k\"/></joint>",
    );
    let (_, h) = expect_error(
        "a.urdf",
        &text,
        "6:82",
        "joints \"j\" and \"k\" mimic each other",
    );
    assert!(h.contains("make one of them"), "{h}");
    let text = mimic_urdf("<mimic joint=\"j\"/>", "")
        .replace("type=\"fixed\"", "type=\"revolute\"")
        .replace(
            "<child link=\"b\"/></joint>",
            "<child link=\"b\"/><mimic joint=\"f\"/></joint>",
        );
    let (_, h) = expect_error(
        "a.urdf",
        &text,
        "7:82",
        "joint \"k\" mimics joint \"j\", which mimics joint \"f\": a chain of mimics is not supported",
    );
    assert!(h.contains("make \"k\" follow \"f\" directly"), "{h}");
}

#[test]
fn toml_mimics_couple_and_refuse_drives() {
    let fore = "[[link]]\nname = \"fore\"\nmass = 1.0\ninertia = { ixx = 0.01, iyy = 0.01, izz = 0.01 }\n[[joint]]\nname = \"j2\"\ntype = \"revolute\"\nparent = \"arm\"\nchild = \"fore\"\nmimic = { joint = \"j1\", multiplier = -1.0, offset = \"10 deg\" }\n";
    let robot_text = robot(fore);
    let loaded = dyngen::load_str(Path::new("a.toml"), &robot_text).expect("a mimic loads");
    let r = dyngen_tests::robot(loaded.system);
    assert_eq!((r.dof(), r.coordinates()), (2, 1));
    let m = r.joints[1].mimic.expect("j2 is a mimic");
    assert_eq!((m.joint, m.multiplier), (0, -1.0));
    assert!((m.offset - 10f64.to_radians()).abs() < 1e-15);
    let driven = robot(&format!(
        "actuator = {{ dc_motor = {{ resistance = 1.0, torque_constant = 0.1 }} }}\n{fore}"
    ));
    let (_, h) = expect_error(
        "a.toml",
        &driven,
        "10:8",
        "with mimic joints (here \"j2\") drives are not supported yet",
    );
    assert!(h.contains("remove the mimics"), "{h}");
}

#[test]
fn every_problem_is_reported_at_once() {
    let text = format!(
        "{HEADER}[[link]]\nname = \"arm\"\nmass = -1\n[[link]]\nname = \"fore\"\nmass = 1\ninertia = {{ ixx = 1, iyy = 1, izz = 5 }}\n[[joint]]\nname = \"j1\"\ntype = \"revolute\"\nparent = \"base\"\nchild = \"arm\"\naxis = [0, 0, 0]\n[[joint]]\nname = \"j2\"\ntype = \"ball\"\nparent = \"arm\"\nchild = \"fore\"\n"
    );
    let d = diagnostics("a.toml", &text);
    let errors: Vec<&str> = d.iter().map(|(_, _, m, _)| m.as_str()).collect();
    assert_eq!(errors.len(), 4, "{errors:#?}");
    let rendered = match dyngen::load_str(Path::new("robots/a.toml"), &text) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("accepted"),
    };
    assert!(rendered.starts_with("robots/a.toml:7:8: error: negative mass -1 kg on link \"arm\"\n  |\n7 | mass = -1\n  |        ^^\n  = hint:"), "{rendered}");
    assert!(rendered.ends_with("4 errors found"), "{rendered}");
}

/// A continuous joint's position limits are ignored with a warning, and therefore not
/// checked: swapped ones are no error on top of the warning that they are ignored.
#[test]
fn a_continuous_joints_ignored_limits_are_not_also_an_error() {
    let text =
        robot("limits = { lower = 1, upper = -1 }\n").replace("\"revolute\"", "\"continuous\"");
    assert!(text.contains("\"continuous\""));
    let all = diagnostics("c.toml", &text);
    assert!(
        all.iter().all(|(_, s, _, _)| *s == Severity::Warning),
        "{all:#?}"
    );
    assert!(
        all.iter()
            .any(|(_, _, m, _)| m.contains("its position limits are ignored")),
        "{all:#?}"
    );
    let text = robot("limits = { lower = 1, upper = -1 }\n");
    expect_error(
        "r.toml",
        &text,
        "14:20",
        "lower limit 1 is not below upper limit -1",
    );
}

/// A value the front end refuses (a misspelt key, a number beyond the bound) and a broken
/// rule elsewhere are reported in one pass, the front end's first; the tree is not checked
/// then, as a table left out would make it look disconnected.
#[test]
fn front_end_and_validation_errors_are_reported_together() {
    let text = robot("axis = [0, 0, 0]\n").replace("mass = 1.0", "mass = 1.0\nmas = 2.0");
    let d = diagnostics("both.toml", &text);
    let errors: Vec<(&str, &str)> = d
        .iter()
        .filter(|(_, s, _, _)| *s == Severity::Error)
        .map(|(at, _, m, _)| (at.as_str(), m.as_str()))
        .collect();
    assert_eq!(errors.len(), 2, "{errors:#?}");
    assert!(errors[0].1.contains("unknown key `mas`"), "{errors:#?}");
    assert!(errors[1].1.contains("has a zero axis"), "{errors:#?}");
    let text = robot("").replace("parent = \"base\"", "parnet = \"base\"");
    let d = diagnostics("tree.toml", &text);
    assert!(
        d.iter().all(|(_, _, m, _)| !m.contains("not connected")),
        "{d:#?}"
    );
}

/// A `[[frame]]` is fixed on its link: a taken name or an unknown link is a located error
/// with a hint; a good one is the last frame, on the link's body, placed by its origin.
#[test]
fn extra_frames_are_checked_and_placed() {
    let good = robot(
        "origin = { xyz = [0, 0, 0.5] }\n[[frame]]\nname = \"tcp\"\nlink = \"arm\"\norigin = { xyz = [0.1, 0, 0], rpy = [0, 0, \"90 deg\"] }\n",
    );
    let loaded = dyngen::load_str(Path::new("f.toml"), &good).unwrap();
    let dyngen::System::Robot(r) = loaded.system else {
        panic!("a robot")
    };
    let tcp = r.frames.last().unwrap();
    assert_eq!((tcp.link.as_str(), tcp.joint), ("tcp", Some(0)));
    assert_eq!(tcp.offset.translation, [0.1, 0.0, 0.0]);
    let (rotation, origin) = dyngen::reference::frame_pose(&r, &[0.0], r.frames.len() - 1);
    assert!(
        (origin - nalgebra::Vector3::new(0.1, 0.0, 0.5)).norm() < 1e-15,
        "{origin}"
    );
    assert!((rotation[(1, 0)] - 1.0).abs() < 1e-15, "{rotation}");
    let taken = good.replace("name = \"tcp\"", "name = \"arm\"");
    let lines: Vec<&str> = taken.lines().collect();
    let line = 1 + lines.iter().rposition(|l| *l == "name = \"arm\"").unwrap();
    let (m, h) = expect_error(
        "f.toml",
        &taken,
        &format!("{line}:8"),
        "frame name \"arm\" is taken",
    );
    assert!(h.contains("every link is a frame already"), "{m}: {h}");
    let unknown = good.replace("link = \"arm\"", "link = \"amr\"");
    let (_, h) = expect_error(
        "f.toml",
        &unknown,
        &format!(
            "{}:8",
            unknown.lines().position(|l| l == "link = \"amr\"").unwrap() + 1
        ),
        "frame \"tcp\" is on link \"amr\", which is not defined",
    );
    assert!(h.contains("did you mean \"arm\"?"), "{h}");
}

/// A URDF robot: a base link with `base`'s `<inertial>`, a revolute joint to link `arm` (`arm`'s
/// inertial), and `extra` elements.
fn urdf(base: &str, arm: &str, extra: &str) -> String {
    format!(
        "<robot name=\"r\">\n<link name=\"base\">{base}</link>\n<link name=\"arm\">{arm}</link>\n<joint name=\"j\" type=\"revolute\"><parent link=\"base\"/><child link=\"arm\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"2\"/></joint>\n{extra}</robot>\n"
    )
}

fn inertial(ixx: f64, iyy: f64, izz: f64) -> String {
    format!(
        "<inertial><mass value=\"1\"/><inertia ixx=\"{ixx}\" ixy=\"0\" ixz=\"0\" iyy=\"{iyy}\" iyz=\"0\" izz=\"{izz}\"/></inertial>"
    )
}

/// Loads with `repair`: the robot and every warning's message, or the rendered errors.
fn load_urdf(text: &str, repair: bool) -> Result<(dyngen::Robot, Vec<String>), String> {
    let options = dyngen::LoadOptions {
        repair_inertia: repair,
        ..dyngen::LoadOptions::default()
    };
    match dyngen::load_str_with(Path::new("r.urdf"), text, &options) {
        Ok(loaded) => {
            let warnings = loaded
                .warnings
                .warnings()
                .map(|w| w.message.clone())
                .collect();
            let robot = loaded.system.robot().expect("a robot").clone();
            Ok((robot, warnings))
        }
        Err(e) => Err(e.to_string()),
    }
}

/// The principal moments of the first body, ascending.
fn moments(robot: &dyngen::Robot) -> [f64; 3] {
    let i = robot.joints[0].body.inertia;
    let m = nalgebra::Matrix3::from_fn(|r, c| i[r][c]);
    let mut e: Vec<f64> = m.symmetric_eigen().eigenvalues.iter().copied().collect();
    e.sort_by(f64::total_cmp);
    [e[0], e[1], e[2]]
}

/// The base of a fixed-base robot does not move: its tensor cannot matter (Go1's and
/// ANYmal's all-1e-6 dummy tensor), so it is a warning.
#[test]
fn an_unphysical_base_link_is_a_warning() {
    let dummy = "<inertial><mass value=\"0.001\"/><inertia ixx=\"1e-6\" ixy=\"1e-6\" ixz=\"1e-6\" iyy=\"1e-6\" iyz=\"1e-6\" izz=\"1e-6\"/></inertial>";
    let text = urdf(dummy, &inertial(0.1, 0.1, 0.1), "");
    let (_, warnings) = load_urdf(&text, false).expect("loads");
    assert_eq!(warnings.len(), 1, "{warnings:#?}");
    assert!(warnings[0].contains("link \"base\" breaks the triangle inequality"));
    assert!(warnings[0].contains("fixed to the base of this fixed-base robot"));
}

/// A link that is not physical alone but is, with the links fixed to it, one physical body:
/// what the dynamics sees is the body, so it is a warning and the tensor is kept.
#[test]
fn a_link_in_a_physical_merged_body_is_a_warning() {
    let plate = format!(
        "<link name=\"plate\">{}</link>\n<joint name=\"glue\" type=\"fixed\"><parent link=\"arm\"/><child link=\"plate\"/></joint>\n",
        inertial(0.1, 0.1, 1.0)
    );
    let text = urdf("", &inertial(1.0, 1.0, 1.0), &plate);
    let (robot, warnings) = load_urdf(&text, false).expect("loads");
    assert_eq!(warnings.len(), 1, "{warnings:#?}");
    assert!(warnings[0].contains("link \"plate\" breaks the triangle inequality"));
    assert!(warnings[0].contains("with link \"arm\" (fixed joints) it forms one body"));
    let e = moments(&robot);
    assert!(
        (e[0] - 1.1).abs() < 1e-12 && (e[2] - 2.0).abs() < 1e-12,
        "{e:?}"
    );
}

/// A moment off by round-off (here -1e-12 beside 1 kg m^2) is replaced by the nearest
/// physical tensor, with a warning.
#[test]
fn a_round_off_flaw_is_snapped_with_a_warning() {
    let text = urdf("", &inertial(-1e-12, 1.0, 1.0), "");
    let (robot, warnings) = load_urdf(&text, false).expect("loads");
    assert_eq!(warnings.len(), 1, "{warnings:#?}");
    assert!(
        warnings[0].contains("not positive semi-definite"),
        "{}",
        warnings[0]
    );
    assert!(warnings[0].contains("that is round-off"), "{}", warnings[0]);
    let e = moments(&robot);
    assert!(e[0] >= 0.0 && (e[1] - 1.0).abs() < 1e-12, "{e:?}");
}

/// A moving body no rigid body can be is an error that names the repair; with it, the
/// nearest physical tensor (the moments projected onto the triangle's boundary) is used.
#[test]
fn an_unphysical_moving_body_is_an_error_or_repaired() {
    let text = urdf("", &inertial(1.0, 1.0, 3.0), "");
    let error = load_urdf(&text, false).expect_err("refused");
    assert!(
        error.contains("link \"arm\" breaks the triangle inequality"),
        "{error}"
    );
    assert!(error.contains("--repair-inertia"), "{error}");
    let (robot, warnings) = load_urdf(&text, true).expect("repaired");
    assert_eq!(warnings.len(), 1, "{warnings:#?}");
    assert!(
        warnings[0].contains("repaired (--repair-inertia)"),
        "{}",
        warnings[0]
    );
    let e = moments(&robot);
    for (got, want) in e.iter().zip([4.0 / 3.0, 4.0 / 3.0, 8.0 / 3.0]) {
        assert!((got - want).abs() < 1e-12, "{e:?}");
    }
}

/// `+-1e16` is the usual way to write "no limit": a warning, and no limit.
#[test]
fn huge_limits_mean_none() {
    let text = urdf("", &inertial(0.1, 0.1, 0.1), "").replace(
        "lower=\"-1\" upper=\"1\" effort=\"10\"",
        "lower=\"-1e16\" upper=\"1e16\" effort=\"1e16\"",
    );
    let (robot, warnings) = load_urdf(&text, false).expect("loads");
    assert_eq!(warnings.len(), 3, "{warnings:#?}");
    assert!(
        warnings.iter().all(|w| w.contains("read as no limit")),
        "{warnings:#?}"
    );
    let l = robot.joints[0].limits;
    assert_eq!((l.lower, l.upper, l.effort), (None, None, None));
    assert_eq!(l.velocity, Some(2.0));
}

/// Damping and friction on a fixed joint (written on every joint alike) are ignored.
#[test]
fn urdf_dynamics_on_a_fixed_joint_is_a_warning() {
    let tool = "<link name=\"tool\"/>\n<joint name=\"flange\" type=\"fixed\"><parent link=\"arm\"/><child link=\"tool\"/><dynamics damping=\"0.5\" friction=\"0.1\"/></joint>\n";
    let text = urdf("", &inertial(0.1, 0.1, 0.1), tool);
    let (_, warnings) = load_urdf(&text, false).expect("loads");
    assert_eq!(warnings.len(), 1, "{warnings:#?}");
    assert!(warnings[0].contains("fixed joint \"flange\" has <dynamics>: ignored"));
}

/// A misspelt optional key is one error, its "did you mean": nothing said of its absence.
#[test]
fn a_misspelt_key_brings_no_follow_on_errors() {
    let text = robot("").replace("mass = 1.0", "mas = 1.0\ncom = [0, 0, 0.1]");
    let d = diagnostics("typo.toml", &text);
    assert_eq!(d.len(), 1, "{d:#?}");
    assert!(d[0].2.contains("unknown key `mas`") && d[0].3.contains("did you mean `mass`?"));
    let load = format!(
        "{}[[load]]\nlink = \"arm\"\nforse = [0, 0, -10]\npoint = [0, 0, 0.1]\n",
        robot("")
    );
    let d = diagnostics("typo.toml", &load);
    assert_eq!(d.len(), 1, "{d:#?}");
    assert!(d[0].2.contains("unknown key `forse`"), "{d:#?}");
}

/// The one-joint robot on a floating base, its base link with mass, `extra` appended.
fn floating(extra: &str) -> String {
    format!(
        "[robot]\nname = \"t\"\nbase = \"floating\"\n[[link]]\nname = \"base\"\nmass = 2.0\ninertia = {{ ixx = 0.02, iyy = 0.02, izz = 0.02 }}\n[[link]]\nname = \"arm\"\nmass = 1.0\ninertia = {{ ixx = 0.01, iyy = 0.01, izz = 0.01 }}\n[[joint]]\nname = \"j1\"\ntype = \"revolute\"\nparent = \"base\"\nchild = \"arm\"\n{extra}"
    )
}

#[test]
fn floating_base_is_read_and_its_misuses_are_located() {
    let loaded = dyngen::load_str(Path::new("a.toml"), &floating("")).expect("valid");
    let r = dyngen_tests::robot(loaded.system);
    assert_eq!((r.dof(), r.nq(), r.nv()), (1, 8, 7));
    assert_eq!(r.floating().map(|b| b.mass), Some(2.0));
    let (m, h) = expect_error(
        "a.toml",
        &robot("").replace("name = \"t\"\n", "name = \"t\"\nbase = \"flying\"\n"),
        "3:8",
        "unknown base \"flying\"",
    );
    assert!(m.contains("\"fixed\" or \"floating\""), "{m}");
    assert!(h.contains("base = \"floating\""), "{h}");
    // A base without mass has no dynamics.
    let massless = robot("").replace("name = \"t\"\n", "name = \"t\"\nbase = \"floating\"\n");
    let (m, _) = expect_error("a.toml", &massless, "5:8", "has no mass");
    assert!(m.contains("link \"base\""), "{m}");
    // What a floating base does not carry yet is refused where it is written.
    let force = floating("[[load]]\nlink = \"arm\"\nforce = [0, 0, -5]\npoint = [0, 0, 0]\n");
    expect_error(
        "a.toml",
        &force,
        "17:1",
        "constant force on a floating-base robot",
    );
    let drive = floating(
        "actuator = { dc_motor = { resistance = 1.0, torque_constant = 0.1, viscous = 0.0 } }\n",
    );
    expect_error("a.toml", &drive, "13:8", "on a floating-base robot drives");
    // A payload rides on the base.
    let payload = floating("[[load]]\nlink = \"base\"\nmass = 3.0\ncom = [0.1, 0, 0]\n");
    let loaded = dyngen::load_str(Path::new("a.toml"), &payload).expect("valid");
    let r = dyngen_tests::robot(loaded.system);
    assert_eq!(r.floating().map(|b| b.mass), Some(5.0));
    // The caller's option floats a fixed description; a URDF has no other way.
    let options = dyngen::LoadOptions {
        floating_base: true,
        ..dyngen::LoadOptions::default()
    };
    let massive = robot_with_base_mass();
    let loaded = dyngen::load_str_with(Path::new("a.toml"), &massive, &options).expect("valid");
    assert!(dyngen_tests::robot(loaded.system).floating().is_some());
}

fn robot_with_base_mass() -> String {
    floating("").replace("base = \"floating\"\n", "")
}
