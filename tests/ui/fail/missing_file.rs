dyngen_macros::robot!("robots/does_not_exist.toml");

fn main() {}
