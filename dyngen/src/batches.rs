//! Many states on every core: a generated `batch` function applied to a slice of states,
//! which are packed into lane arrays `LANES` at a time, spread over rayon's threads and
//! unpacked again, in order (feature `rayon`, std only; the generated code itself stays
//! `no_std`).
//!
//! ```
//! // A stand-in for a generated `batch::gravity` of a 2-joint robot over 4 lanes.
//! fn gravity(q: &[[f64; 4]; 2]) -> [[f64; 4]; 2] {
//!     core::array::from_fn(|i| core::array::from_fn(|l| 9.81 * q[i][l]))
//! }
//! let states: Vec<[f64; 2]> = (0..10).map(|k| [k as f64, -(k as f64)]).collect();
//! let g = dyngen::batches::each(&states, gravity);
//! assert_eq!(g.len(), 10);
//! assert_eq!(g[9], [9.81 * 9.0, -9.81 * 9.0]);
//! // Functions of several arguments take each state as an array of them, (q, qd, qdd) here:
//! # type Lanes = [[f64; 4]; 2];
//! # fn inverse_dynamics(q: &Lanes, _: &Lanes, qdd: &Lanes) -> Lanes {
//! #     core::array::from_fn(|i| core::array::from_fn(|l| q[i][l] + qdd[i][l]))
//! # }
//! let states: Vec<[[f64; 2]; 3]> = (0..10).map(|k| [[k as f64; 2], [0.0; 2], [1.0; 2]]).collect();
//! let tau = dyngen::batches::each(&states, |[q, qd, qdd]| inverse_dynamics(q, qd, qdd));
//! assert_eq!(tau[3], [4.0, 4.0]);
//! ```

use rayon::prelude::*;

/// The numbers the generated code computes in.
pub trait Number: Copy + Send + Sync {}
impl Number for f64 {}
impl Number for f32 {}

/// One state's inputs, and how `L` of them pack into a batch function's arguments: a vector
/// `[T; N]` (one argument, `q`) packs into `[[T; L]; N]`, and `K` vectors `[[T; N]; K]`
/// (`q, qd, qdd`) into `[[[T; L]; N]; K]`.
pub trait State<const L: usize>: Copy + Sync {
    /// The lane arrays of `L` states.
    type Batch;
    /// `states` (1 to `L` of them) as lanes; lanes past the last state repeat it, so that
    /// every lane computes a real state.
    fn pack(states: &[Self]) -> Self::Batch;
}

impl<T: Number, const N: usize, const L: usize> State<L> for [T; N] {
    type Batch = [[T; L]; N];
    fn pack(states: &[Self]) -> Self::Batch {
        core::array::from_fn(|i| core::array::from_fn(|l| states[l.min(states.len() - 1)][i]))
    }
}

impl<T: Number, const N: usize, const K: usize, const L: usize> State<L> for [[T; N]; K] {
    type Batch = [[[T; L]; N]; K];
    fn pack(states: &[Self]) -> Self::Batch {
        core::array::from_fn(|k| {
            core::array::from_fn(|i| {
                core::array::from_fn(|l| states[l.min(states.len() - 1)][k][i])
            })
        })
    }
}

/// A batch function's result, and lane `l` of it as one state's: `[T; L]` (an energy) gives
/// `T`, `[[T; L]; N]` (torques) `[T; N]`, `[[[T; L]; C]; R]` (a matrix) `[[T; C]; R]`.
pub trait Lanes<const L: usize>: Send {
    /// One state's result.
    type State: Send;
    /// The result of lane `l`.
    fn lane(&self, l: usize) -> Self::State;
}

impl<T: Number, const L: usize> Lanes<L> for [T; L] {
    type State = T;
    fn lane(&self, l: usize) -> T {
        self[l]
    }
}

impl<T: Number, const N: usize, const L: usize> Lanes<L> for [[T; L]; N] {
    type State = [T; N];
    fn lane(&self, l: usize) -> [T; N] {
        core::array::from_fn(|i| self[i][l])
    }
}

impl<T: Number, const R: usize, const C: usize, const L: usize> Lanes<L> for [[[T; L]; C]; R] {
    type State = [[T; C]; R];
    fn lane(&self, l: usize) -> [[T; C]; R] {
        core::array::from_fn(|i| core::array::from_fn(|j| self[i][j][l]))
    }
}

/// `batch` applied to every state of `states`, `L` states per call, the calls spread over
/// rayon's thread pool: the results in the order of the states. A last, partial batch is
/// padded with copies of its last state, whose results are dropped. The result vector is
/// allocated here; [`each_into`] fills one the caller keeps (a sampling loop's buffer).
pub fn each<const L: usize, S, R>(
    states: &[S],
    batch: impl Fn(&S::Batch) -> R + Sync,
) -> Vec<R::State>
where
    S: State<L>,
    R: Lanes<L>,
    R::State: Copy,
{
    let Some(first) = states.first() else {
        return Vec::new();
    };
    // Filled with the first state's result (arrays of any length have no `Default`), then
    // overwritten.
    let mut out = vec![batch(&S::pack(core::slice::from_ref(first))).lane(0); states.len()];
    each_into(states, &mut out, batch);
    out
}

/// [`each`] into `out`, one result per state, without allocating.
///
/// # Panics
///
/// When `out` and `states` differ in length.
pub fn each_into<const L: usize, S, R>(
    states: &[S],
    out: &mut [R::State],
    batch: impl Fn(&S::Batch) -> R + Sync,
) where
    S: State<L>,
    R: Lanes<L>,
{
    assert_eq!(
        out.len(),
        states.len(),
        "batches::each_into: {} results for {} states",
        out.len(),
        states.len()
    );
    out.par_chunks_mut(L)
        .zip(states.par_chunks(L))
        .for_each(|(out, states)| {
            let result = batch(&S::pack(states));
            for (l, out) in out.iter_mut().enumerate() {
                *out = result.lane(l);
            }
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A batch function whose lanes differ: each output names its state, joint and lane
    /// exactly, so a packing or ordering slip shows.
    fn matrix(q: &[[f64; 4]; 3]) -> [[[f64; 4]; 3]; 2] {
        core::array::from_fn(|r| {
            core::array::from_fn(|c| core::array::from_fn(|l| q[c][l] * 10.0 + r as f64))
        })
    }

    #[test]
    fn results_follow_the_states_in_order_through_a_partial_last_batch() {
        for n in [0, 1, 3, 4, 5, 1001] {
            let states: Vec<[f64; 3]> = (0..n)
                .map(|k| [k as f64, 1000.0 + k as f64, -(k as f64)])
                .collect();
            let got = each(&states, matrix);
            assert_eq!(got.len(), n);
            for (k, m) in got.iter().enumerate() {
                for (r, row) in m.iter().enumerate() {
                    for (c, v) in row.iter().enumerate() {
                        assert_eq!(*v, states[k][c] * 10.0 + r as f64, "state {k} ({r}, {c})");
                    }
                }
            }
        }
    }

    #[test]
    fn each_into_fills_the_callers_buffer() {
        let states: Vec<[f64; 3]> = (0..13).map(|k| [k as f64, 0.5, -1.0]).collect();
        let mut out = vec![[[f64::NAN; 3]; 2]; 13];
        each_into(&states, &mut out, matrix);
        assert_eq!(out, each(&states, matrix));
        assert_eq!(out[12][1][0], 121.0);
    }

    #[test]
    #[should_panic(expected = "batches::each_into: 2 results for 3 states")]
    fn each_into_refuses_a_buffer_of_another_length() {
        let mut out = vec![[[0.0; 3]; 2]; 2];
        each_into(&[[0.0; 3]; 3], &mut out, matrix);
    }

    #[test]
    fn several_arguments_and_scalar_results_unpack_per_state() {
        let states: Vec<[[f32; 2]; 3]> = (0..9)
            .map(|k| [[k as f32, 1.0], [2.0, 0.5], [0.0, k as f32]])
            .collect();
        let energy = |[q, qd, qdd]: &[[[f32; 8]; 2]; 3]| -> [f32; 8] {
            core::array::from_fn(|l| q[0][l] * qd[1][l] + qdd[1][l])
        };
        let got = each(&states, energy);
        let want: Vec<f32> = states
            .iter()
            .map(|[q, qd, qdd]| q[0] * qd[1] + qdd[1])
            .collect();
        assert_eq!(got, want);
    }
}
