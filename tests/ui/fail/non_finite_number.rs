dyngen_macros::robot!("robots/non_finite.toml");

fn main() {}
