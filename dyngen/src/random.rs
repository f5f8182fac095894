//! Random but physically valid robot descriptions, for property tests, for the generated
//! code's test suite and for fuzzing: reproducible from a seed, covering every feature of
//! the format (joint types, oblique and unnormalised axes, rpy origins, DH placements,
//! branching, fixed joints, full inertia tensors, payloads, forces, rotors and friction).

use std::fmt::Write;

/// SplitMix64: a tiny deterministic generator, so random robots are reproducible by seed.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let unit = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * unit
    }

    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    pub fn chance(&mut self, p: f64) -> bool {
        self.uniform(0.0, 1.0) < p
    }

    pub fn vector(&mut self, n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n).map(|_| self.uniform(lo, hi)).collect()
    }
}

fn vec3(v: [f64; 3]) -> String {
    format!("[{:?}, {:?}, {:?}]", v[0], v[1], v[2])
}

/// A random but physically valid tree robot as TOML text: up to `max_dof` moving joints,
/// random joint types (revolute, continuous, prismatic, with fixed joints between), axes
/// (aligned, negative, oblique, not normalised), origins with rpy, some DH placements,
/// branching, full inertia tensors, payloads, forces, rotors and friction.
pub fn random_robot_toml(seed: u64, max_dof: usize) -> String {
    random_tree(seed, max_dof, false)
}

/// [`random_robot_toml`] on a floating base (`[robot] base = "floating"`): the base link has
/// mass, and the loads are payloads only (constant forces need a fixed base).
pub fn random_floating_robot_toml(seed: u64, max_dof: usize) -> String {
    random_tree(seed, max_dof, true)
}

fn random_tree(seed: u64, max_dof: usize, floating: bool) -> String {
    let mut rng = Rng::new(seed);
    let dof = 1 + rng.below(max_dof);
    let mut out = String::new();
    writeln!(out, "[robot]\nname = \"random_{seed}\"").unwrap();
    if floating {
        writeln!(out, "base = \"floating\"").unwrap();
    }
    if rng.chance(0.3) {
        let g = [
            rng.uniform(-3.0, 3.0),
            rng.uniform(-3.0, 3.0),
            rng.uniform(-10.0, -5.0),
        ];
        writeln!(out, "gravity = {}", vec3(g)).unwrap();
    }
    if floating {
        write_link(&mut out, &mut rng, "base");
    } else {
        writeln!(out, "\n[[link]]\nname = \"base\"").unwrap();
    }
    let mut links = vec!["base".to_owned()];
    let mut moving = 0;
    let mut joint = 0;
    while moving < dof {
        let parent = if rng.chance(0.7) {
            links.len() - 1
        } else {
            rng.below(links.len())
        };
        let fixed = joint > 0 && rng.chance(0.15);
        let name = format!("l{}", links.len());
        write_link(&mut out, &mut rng, &name);
        let kind = if fixed {
            "fixed"
        } else {
            moving += 1;
            match rng.below(6) {
                0 | 1 => "prismatic",
                2 => "continuous",
                _ => "revolute",
            }
        };
        writeln!(
            out,
            "\n[[joint]]\nname = \"j{joint}\"\ntype = \"{kind}\"\nparent = \"{}\"\nchild = \"{name}\"",
            links[parent]
        )
        .unwrap();
        if rng.chance(0.2) {
            let convention = if rng.chance(0.5) {
                "standard"
            } else {
                "modified"
            };
            writeln!(
                out,
                "dh = {{ convention = \"{convention}\", a = {:?}, alpha = {:?}, d = {:?}, theta = {:?} }}",
                rng.uniform(-0.4, 0.4),
                rng.uniform(-3.2, 3.2),
                rng.uniform(-0.3, 0.3),
                rng.uniform(-3.2, 3.2)
            )
            .unwrap();
        } else {
            let xyz = [
                rng.uniform(-0.4, 0.4),
                rng.uniform(-0.4, 0.4),
                rng.uniform(-0.4, 0.4),
            ];
            let rpy = if rng.chance(0.6) {
                [
                    rng.uniform(-3.2, 3.2),
                    rng.uniform(-1.5, 1.5),
                    rng.uniform(-3.2, 3.2),
                ]
            } else {
                [0.0; 3]
            };
            writeln!(
                out,
                "origin = {{ xyz = {}, rpy = {} }}",
                vec3(xyz),
                vec3(rpy)
            )
            .unwrap();
            let axis = match rng.below(4) {
                0 => [0.0, 0.0, 1.0],
                1 => [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -2.0]][rng.below(3)],
                _ => [
                    rng.uniform(-1.0, 1.0),
                    rng.uniform(-1.0, 1.0),
                    rng.uniform(0.2, 1.0),
                ],
            };
            writeln!(out, "axis = {}", vec3(axis)).unwrap();
        }
        if !fixed && rng.chance(0.5) {
            writeln!(
                out,
                "actuator = {{ gear_ratio = {:?}, rotor_inertia = {:?}, viscous = {:?}, coulomb = {:?} }}",
                rng.uniform(-120.0, 120.0),
                rng.uniform(0.0, 1e-4),
                rng.uniform(0.0, 2.0),
                rng.uniform(0.0, 1.0)
            )
            .unwrap();
        }
        links.push(name);
        joint += 1;
    }
    for _ in 0..rng.below(3) {
        let link = &links[1 + rng.below(links.len() - 1)];
        if floating || rng.chance(0.5) {
            writeln!(
                out,
                "\n[[load]]\nlink = \"{link}\"\nmass = {:?}\ncom = {}",
                rng.uniform(0.1, 3.0),
                vec3([
                    rng.uniform(-0.1, 0.1),
                    rng.uniform(-0.1, 0.1),
                    rng.uniform(-0.1, 0.1)
                ])
            )
            .unwrap();
        } else {
            writeln!(
                out,
                "\n[[load]]\nlink = \"{link}\"\nforce = {}\npoint = {}",
                vec3([
                    rng.uniform(-20.0, 20.0),
                    rng.uniform(-20.0, 20.0),
                    rng.uniform(-20.0, 20.0)
                ]),
                vec3([
                    rng.uniform(-0.1, 0.1),
                    rng.uniform(-0.1, 0.1),
                    rng.uniform(-0.1, 0.1)
                ])
            )
            .unwrap();
        }
    }
    out
}

/// A link with random valid mass properties: principal moments that satisfy the triangle
/// inequality, turned by a random rotation into a full tensor.
fn write_link(out: &mut String, rng: &mut Rng, name: &str) {
    let mass = rng.uniform(0.2, 5.0);
    let a = rng.uniform(0.001, 0.1);
    let b = rng.uniform(0.001, 0.1);
    let c = rng.uniform((a - b).abs() + 1e-4, a + b);
    let r = crate::geom::rpy([
        rng.uniform(-3.2, 3.2),
        rng.uniform(-1.5, 1.5),
        rng.uniform(-3.2, 3.2),
    ]);
    let i = crate::geom::rotate_tensor(r, [[a, 0.0, 0.0], [0.0, b, 0.0], [0.0, 0.0, c]]);
    let com = [
        rng.uniform(-0.2, 0.2),
        rng.uniform(-0.2, 0.2),
        rng.uniform(-0.2, 0.2),
    ];
    writeln!(
        out,
        "\n[[link]]\nname = \"{name}\"\nmass = {mass:?}\ncom = {}\ninertia = {{ ixx = {:?}, iyy = {:?}, izz = {:?}, ixy = {:?}, ixz = {:?}, iyz = {:?} }}",
        vec3(com),
        i[0][0],
        i[1][1],
        i[2][2],
        i[0][1],
        i[0][2],
        i[1][2]
    )
    .unwrap();
}

/// A serial chain of `n` revolute joints named `j1..jn` (links `l1..ln` on a fixed `base`),
/// axes cycling through y, x and z, with offset origins and full inertia tensors: the long robot whose
/// functions pass [`crate::generate::SPLIT_OPS`], for the tests of code emitted in pieces and
/// for compile-time measurements.
pub fn chain_toml(n: usize) -> String {
    let mut toml = format!("[robot]\nname = \"chain{n}\"\n[[link]]\nname = \"base\"\n");
    for i in 1..=n {
        let parent = if i == 1 {
            "base".to_owned()
        } else {
            format!("l{}", i - 1)
        };
        write!(
            toml,
            "[[link]]\nname = \"l{i}\"\nmass = 1.5\ncom = [0.02, 0.01, 0.1]\n\
             inertia = {{ ixx = 0.03, iyy = 0.025, izz = 0.015, ixy = 0.001, ixz = -0.0007, iyz = 0.0005 }}\n\
             [[joint]]\nname = \"j{i}\"\ntype = \"revolute\"\nparent = \"{parent}\"\nchild = \"l{i}\"\n\
             origin = {{ xyz = [0.01, 0.02, 0.2], rpy = [0.1, 0, 0] }}\naxis = {}\n",
            ["[0, 0, 1]", "[0, 1, 0]", "[1, 0, 0]"][i % 3],
        )
        .unwrap();
    }
    toml
}
