//! Splitting a large function into pieces the compiler can take one at a time.
//!
//! LLVM's optimisation of one straight-line function grows faster than linearly with its
//! length: a 24-joint chain's default module, whose Coriolis matrix is one function of
//! 37,000 operations, took 158 s and 1.7 GB to compile in release. Above [`SPLIT_OPS`]
//! operations a function is emitted as `#[inline(never)]` pieces of at most [`PIECE_OPS`],
//! consecutive runs of its nodes in graph order that the public function calls in turn;
//! each piece returns, as one array, the values later pieces (or the result) read. A
//! function of many cases (a frame function's, one per frame) whose cases together pass
//! [`PIECE_OPS`] has each case in its own function.

use crate::sym::{Graph, Id, Op};

/// The most operations one piece of a split function holds. The 24-joint chain's release
/// build took 158 s unsplit, 39 s with pieces of 8,000 operations, 25 s with 4,000 and 19 s
/// with 2,000 (docs/RELIABILITY.md).
pub const PIECE_OPS: usize = 4000;

/// The operations above which a function is split. Pieces handing their values on cost no
/// time per call that criterion could tell from the whole function on a 12-joint chain, but
/// a 7-joint arm's forward dynamics derivatives in pieces measured 3 % to 20 % slower, so
/// the functions of 6- and 7-joint arms (the longest: the Panda's forward dynamics
/// derivatives, 9,035 operations) stay whole.
pub const SPLIT_OPS: usize = 10_000;

/// How one function's nodes are spread over its pieces.
pub struct Plan {
    /// The piece that computes each node (meaningful for live operations only).
    pub home: Vec<usize>,
    /// Where each value that a later piece or the result reads is handed on: the index in
    /// the array its piece returns.
    pub handed: Vec<Option<usize>>,
    /// The length of the array each piece returns.
    pub lens: Vec<usize>,
}

impl Plan {
    pub fn pieces(&self) -> usize {
        self.lens.len()
    }
}

/// The plan for `outputs` (whose nodes are `live`), or `None` when the function is short
/// enough to be emitted whole.
pub fn plan(graph: &Graph, live: &[bool], outputs: &[Id]) -> Option<Plan> {
    let computed = |id: usize| live[id] && !matches!(graph.ops()[id], Op::Const(_) | Op::Input(_));
    let total = (0..graph.len()).filter(|&id| computed(id)).count();
    if total <= SPLIT_OPS {
        return None;
    }
    let pieces = total.div_ceil(PIECE_OPS);
    let size = total.div_ceil(pieces);
    let mut home = vec![0; graph.len()];
    // Sine and cosine of one angle come from one call, made where the first of them is.
    let mut trig_home: Vec<Option<usize>> = vec![None; graph.len()];
    for (seen, id) in (0..graph.len()).filter(|&id| computed(id)).enumerate() {
        let at = (seen / size).min(pieces - 1);
        home[id] = match graph.ops()[id] {
            Op::Sin(a) | Op::Cos(a) => *trig_home[a as usize].get_or_insert(at),
            _ => at,
        };
    }
    let mut handed = vec![None; graph.len()];
    let mut lens = vec![0; pieces];
    let mut hand_on = |id: Id| {
        let id = id as usize;
        if handed[id].is_none() {
            handed[id] = Some(lens[home[id]]);
            lens[home[id]] += 1;
        }
    };
    for id in (0..graph.len()).filter(|&id| computed(id)) {
        for c in graph.ops()[id].children() {
            if computed(c as usize) && home[c as usize] < home[id] {
                hand_on(c);
            }
        }
    }
    for &o in outputs {
        if computed(o as usize) {
            hand_on(o);
        }
    }
    Some(Plan { home, handed, lens })
}
