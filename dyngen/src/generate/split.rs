//! Splitting a large function into pieces the compiler can take one at a time.
//!
//! LLVM's optimisation of one straight-line function grows faster than linearly with its
//! length: a 24-joint chain's default module, whose Coriolis matrix is one function of
//! 37,000 operations, took 158 s and 1.7 GB to compile in release. Above [`PIECE_OPS`]
//! operations a function is emitted as `#[inline(never)]` pieces, consecutive runs of its
//! nodes in graph order that the public function calls in turn; a value one piece computes
//! and a later piece (or the result) reads passes through one shared array. A function of
//! many cases (a frame function's one per frame) whose cases together pass the bound has each
//! case in its own function. Every function of a 6- or 7-joint arm but its derivatives stays
//! whole, as before.

use crate::sym::{Graph, Id, Op};

/// The most operations an emitted function holds before it is split into pieces of at most
/// this many. The 24-joint chain's release build took 39 s with pieces of 8,000, 25 s with
/// 4,000 and 19 s with 2,000 (docs/RELIABILITY.md); smaller pieces pass more values
/// through memory.
pub const PIECE_OPS: usize = 4000;

/// How one function's nodes are spread over its pieces.
pub struct Plan {
    /// The piece that computes each node (meaningful for live operations only).
    pub home: Vec<usize>,
    /// The index in the shared array of each node that a later piece or the result reads.
    pub shared: Vec<Option<usize>>,
    pub pieces: usize,
    /// The length of the shared array.
    pub len: usize,
}

/// The plan for `outputs` (whose nodes are `live`), or `None` when the function is small
/// enough to be emitted whole.
pub fn plan(graph: &Graph, live: &[bool], outputs: &[Id]) -> Option<Plan> {
    let computed = |id: usize| live[id] && !matches!(graph.ops()[id], Op::Const(_) | Op::Input(_));
    let total = (0..graph.len()).filter(|&id| computed(id)).count();
    if total <= PIECE_OPS {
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
    let mut shared = vec![None; graph.len()];
    let mut len = 0;
    let mut share = |id: Id, shared: &mut Vec<Option<usize>>| {
        if shared[id as usize].is_none() {
            shared[id as usize] = Some(len);
            len += 1;
        }
    };
    for id in (0..graph.len()).filter(|&id| computed(id)) {
        for c in graph.ops()[id].children() {
            if computed(c as usize) && home[c as usize] < home[id] {
                share(c, &mut shared);
            }
        }
    }
    for &o in outputs {
        if computed(o as usize) {
            share(o, &mut shared);
        }
    }
    Some(Plan {
        home,
        shared,
        pieces,
        len,
    })
}
