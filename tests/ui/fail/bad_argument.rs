dyngen_macros::robot!("robots/two_link.toml", scalar = f16);

mod second {
    dyngen_macros::robot!("robots/two_link.toml", precision = f32);
}

mod third {
    dyngen_macros::robot!(robots::two_link);
}

mod fourth {
    dyngen_macros::robot!("robots/two_link.toml", lanes = 0);
}

fn main() {}
