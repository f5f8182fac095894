dyngen_macros::robot!("robots/malformed.toml");

fn main() {}
