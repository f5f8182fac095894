//! A million states through the batch functions on every core: panda_arm's inverse dynamics
//! and mass matrix over 10^6 random states, one state at a time, in 8-lane batches on one
//! thread, and in batches spread over all cores with rayon; prints states per second and the
//! scaling. The batch module comes from `robot!(.., lanes = 8)`. Run with
//! `cargo run --release -p dyngen-examples --example million_states` (add
//! `RUSTFLAGS="-C target-cpu=native"` to let LLVM use the widest vectors).

dyngen_macros::robot!(
    "robots/panda_arm.urdf",
    lanes = 8,
    functions = [mass_matrix, inverse_dynamics]
);

use panda_arm::batch::LANES;
use panda_arm::{DOF, batch};
use rayon::prelude::*;
use std::hint::black_box;
use std::time::Instant;

const STATES: usize = 1_000_000;

/// One batch of states: q, qd, qdd, lane innermost.
type Batch = [[[f64; LANES]; DOF]; 3];

/// A small xorshift generator: the example needs spread, not statistics.
fn states() -> Vec<Batch> {
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = move |scale: f64| {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        scale * ((x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0)
    };
    (0..STATES / LANES)
        .map(|_| {
            let mut b = [[[0.0; LANES]; DOF]; 3];
            for (k, scale) in [2.5, 2.0, 5.0].into_iter().enumerate() {
                for joint in &mut b[k] {
                    for v in joint.iter_mut() {
                        *v = next(scale);
                    }
                }
            }
            b
        })
        .collect()
}

/// Lane `l` of a batch's argument `k`.
fn lane(b: &Batch, k: usize, l: usize) -> [f64; DOF] {
    std::array::from_fn(|i| b[k][i][l])
}

/// Times `run` (every result goes through `black_box`, so no output is optimised away),
/// prints it with its checksum (the first output summed over every state: the same to
/// round-off on every path), and returns the states per second.
fn timed(what: &str, run: impl FnOnce() -> f64) -> f64 {
    let start = Instant::now();
    let checksum = run();
    let seconds = start.elapsed().as_secs_f64();
    let rate = STATES as f64 / seconds;
    println!(
        "{what:<44} {:>8.1} ms  {:>7.2} M states/s  (checksum {checksum:.6e})",
        seconds * 1e3,
        rate / 1e6
    );
    rate
}

fn main() {
    let batches = states();
    println!(
        "panda_arm, {STATES} states, {LANES} lanes per batch call, {} threads",
        rayon::current_num_threads()
    );
    for (name, single, batched) in [
        (
            "inverse_dynamics",
            (|b: &Batch, l| {
                black_box(panda_arm::inverse_dynamics(
                    &lane(b, 0, l),
                    &lane(b, 1, l),
                    &lane(b, 2, l),
                ))[0]
            }) as fn(&Batch, usize) -> f64,
            (|b: &Batch| {
                black_box(batch::inverse_dynamics(&b[0], &b[1], &b[2]))[0]
                    .iter()
                    .sum()
            }) as fn(&Batch) -> f64,
        ),
        (
            "mass_matrix",
            |b: &Batch, l| black_box(panda_arm::mass_matrix(&lane(b, 0, l)))[0][0],
            |b: &Batch| black_box(batch::mass_matrix(&b[0]))[0][0].iter().sum(),
        ),
    ] {
        let one = timed(&format!("{name}: single state, 1 thread"), || {
            batches
                .iter()
                .map(|b| {
                    (0..LANES)
                        .map(|l| black_box(single(black_box(b), l)))
                        .sum::<f64>()
                })
                .sum()
        });
        let lanes = timed(&format!("{name}: batch, 1 thread"), || {
            batches
                .iter()
                .map(|b| black_box(batched(black_box(b))))
                .sum()
        });
        let all = timed(&format!("{name}: batch, all threads (rayon)"), || {
            batches
                .par_iter()
                .map(|b| black_box(batched(black_box(b))))
                .sum()
        });
        println!(
            "{name}: batch {:.1}x single state; all threads {:.1}x one thread\n",
            lanes / one,
            all / lanes
        );
    }
}
