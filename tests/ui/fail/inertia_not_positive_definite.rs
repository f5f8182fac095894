dyngen_macros::robot!("robots/platform_003.toml");

fn main() {}
