//! A million states through the batch functions on every core: panda_arm's inverse dynamics
//! and mass matrix over 10^6 random states, one state at a time, in 8-lane batches on one
//! thread, in batches spread over all cores with rayon, and from a plain list of states
//! through `dyngen::batches::each_into` (which packs them into batches, spreads the calls over
//! the cores and unpacks the results in order into a buffer kept across calls); prints states
//! per second and the scaling. The batch module comes from `robot!(.., lanes = 8)`. Run with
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

/// One state's (q, qd, qdd), as a user holding a list of states has them. The list's result
/// buffer is written once before the clock starts (its pages mapped), as a buffer kept
/// across calls would be; the mass matrices' is 392 MB, so that path also measures memory.
type State = [[f64; DOF]; 3];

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
    report(what, start.elapsed().as_secs_f64(), checksum)
}

/// Prints one timing and returns the states per second.
fn report(what: &str, seconds: f64, checksum: f64) -> f64 {
    let rate = STATES as f64 / seconds;
    println!(
        "{what:<48} {:>8.1} ms  {:>7.2} M states/s  (checksum {checksum:.6e})",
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
    let list: Vec<State> = batches
        .iter()
        .flat_map(|b| (0..LANES).map(|l| [lane(b, 0, l), lane(b, 1, l), lane(b, 2, l)]))
        .collect();
    for (name, single, batched, listed) in [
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
            (|s: &[State]| {
                let mut out = vec![[f64::NAN; DOF]; s.len()];
                let start = Instant::now();
                dyngen::batches::each_into(s, &mut out, |[q, qd, qdd]| {
                    batch::inverse_dynamics(q, qd, qdd)
                });
                let seconds = start.elapsed().as_secs_f64();
                (seconds, out.iter().map(|tau| tau[0]).sum())
            }) as fn(&[State]) -> (f64, f64),
        ),
        (
            "mass_matrix",
            |b: &Batch, l| black_box(panda_arm::mass_matrix(&lane(b, 0, l)))[0][0],
            |b: &Batch| black_box(batch::mass_matrix(&b[0]))[0][0].iter().sum(),
            |s: &[State]| {
                let mut out = vec![[[f64::NAN; DOF]; DOF]; s.len()];
                let start = Instant::now();
                dyngen::batches::each_into(s, &mut out, |[q, _, _]| batch::mass_matrix(q));
                let seconds = start.elapsed().as_secs_f64();
                (seconds, out.iter().map(|m| m[0][0]).sum())
            },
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
        let (seconds, checksum) = listed(black_box(&list));
        report(
            &format!("{name}: list of states, batches::each_into"),
            seconds,
            checksum,
        );
        println!(
            "{name}: batch {:.1}x single state; all threads {:.1}x one thread\n",
            lanes / one,
            all / lanes
        );
    }
}
