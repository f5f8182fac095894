use std::hint::black_box;
fn main() {
    let which = std::env::args().nth(1).unwrap();
    let f = std::env::args().nth(2).unwrap();
    struct R(u64);
    impl R { fn next(&mut self) -> f64 { let s = &mut self.0; *s ^= *s << 13; *s ^= *s >> 7; *s ^= *s << 17; (*s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0 } }
    let mut r = R(4242);
    let states: Vec<[f64; tab::talos_new::NQ]> = (0..256).map(|_| {
        let mut q: [f64; tab::talos_new::NQ] = std::array::from_fn(|_| r.next());
        let n = (q[3] * q[3] + q[4] * q[4] + q[5] * q[5] + q[6] * q[6]).sqrt();
        for k in 3..7 { q[k] /= n; }
        q
    }).collect();
    let mut acc = 0.0;
    let t = std::time::Instant::now();
    for i in 0..2_000_000 {
        let q = states[i % 256];
        acc += match (which.as_str(), f.as_str()) {
            ("old", "ag") => tab::talos_old::centroidal_momentum_matrix(black_box(&q))[2][7],
            ("new", "ag") => tab::talos_new::centroidal_momentum_matrix(black_box(&q))[2][7],
            ("old", "m") => tab::talos_old::mass_matrix(black_box(&q))[2][7],
            ("new", "m") => tab::talos_new::mass_matrix(black_box(&q))[2][7],
            _ => unreachable!(),
        };
    }
    println!("{acc} {:.1} ns", t.elapsed().as_nanos() as f64 / 2e6);
}
