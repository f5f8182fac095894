// An inline robot's error names the line and column in this file, and a misspelt `mass` is
// the only error: no "`com` given without `mass`" after it.
dyngen_macros::robot!(toml = r#"
    [robot]
    name = "pendulum"
    [[link]]
    name = "base"
    [[link]]
    name = "bob"
    mas = 1.0
    com = [0, 0, -0.5]
    [[joint]]
    name = "swing"
    type = "revolute"
    parent = "base"
    child = "bob"
"#);

fn main() {
    let _ = pendulum::mass_matrix(&[0.0; 1]);
}
