//! Mimic joints: a joint whose coordinate follows another's, `q_i = k q_j + c`, so that the
//! robot has fewer coordinates than moving joints. The algorithms run over every joint; this
//! module maps the coordinates to the joints' (`q_full = G q + c`, `qd_full = G qd`) and the
//! joints' results back to the coordinates (`G^T tau`, `G^T M G`, `J G`), which are the
//! constrained system's since `G` is constant. Without mimics every map is the identity and
//! adds nothing to the traced graph.
//!
//! `lead` is the number of leading entries that are a floating base's (7 in `q`, 6 in `v`),
//! passed through as they are.

use super::Matrix;
use super::prepare::Model;
use crate::sym::Context;

impl Model {
    /// True when some joint is a mimic.
    pub fn coupled(&self) -> bool {
        !self.coupling.is_empty()
    }
}

/// `k x + c`, without the multiplication by one or the addition of zero.
fn affine<C: Context>(cx: &C, x: C::S, k: f64, c: f64) -> C::S {
    let scaled = if k == 1.0 { x } else { x * cx.lit(k) };
    if c == 0.0 { scaled } else { scaled + cx.lit(c) }
}

/// Every joint's position from the coordinates `q` (after `lead` base entries).
pub fn positions<C: Context>(cx: &C, m: &Model, q: &[C::S], lead: usize) -> Vec<C::S> {
    if !m.coupled() {
        return q.to_vec();
    }
    let (base, joints) = q.split_at(lead);
    (base.iter().copied())
        .chain(
            m.coupling
                .iter()
                .map(|&(i, k, c)| affine(cx, joints[i], k, c)),
        )
        .collect()
}

/// Every joint's rate (or acceleration) from the coordinates' `v`.
pub fn rates<C: Context>(cx: &C, m: &Model, v: &[C::S], lead: usize) -> Vec<C::S> {
    if !m.coupled() {
        return v.to_vec();
    }
    let (base, joints) = v.split_at(lead);
    (base.iter().copied())
        .chain(
            m.coupling
                .iter()
                .map(|&(i, k, _)| affine(cx, joints[i], k, 0.0)),
        )
        .collect()
}

/// `G^T f`: the generalised forces on the coordinates from every joint's.
pub fn forces<C: Context>(cx: &C, m: &Model, f: Vec<C::S>, lead: usize) -> Vec<C::S> {
    if !m.coupled() {
        return f;
    }
    let mut sums: Vec<Option<C::S>> = vec![None; m.coordinates()];
    for (&(i, k, _), &fj) in m.coupling.iter().zip(&f[lead..]) {
        let term = affine(cx, fj, k, 0.0);
        sums[i] = Some(sums[i].map_or(term, |s| s + term));
    }
    let zero = cx.lit(0.0);
    (f[..lead].iter().copied())
        .chain(sums.into_iter().map(|s| s.unwrap_or(zero)))
        .collect()
}

/// `G^T H G` of a matrix over every joint's rates (M, C).
pub fn square<C: Context>(cx: &C, m: &Model, h: Matrix<C::S>, lead: usize) -> Matrix<C::S> {
    if !m.coupled() {
        return h;
    }
    let hg: Matrix<C::S> = h.into_iter().map(|row| forces(cx, m, row, lead)).collect();
    let columns: Matrix<C::S> = (0..hg[0].len())
        .map(|c| forces(cx, m, hg.iter().map(|row| row[c]).collect(), lead))
        .collect();
    (0..columns.len())
        .map(|r| columns.iter().map(|c| c[r]).collect())
        .collect()
}

/// `X G` of a row-major matrix whose columns are every joint's rates (a frame Jacobian, A_G).
pub fn columns<C: Context>(cx: &C, m: &Model, x: Vec<C::S>, lead: usize) -> Vec<C::S> {
    if !m.coupled() {
        return x;
    }
    let width = lead + m.dof();
    x.chunks(width)
        .flat_map(|row| forces(cx, m, row.to_vec(), lead))
        .collect()
}

/// The coordinates' accelerations: `(G^T M G)^-1 (tau - G^T b)` for every joint's mass matrix
/// `h` and bias forces `b` (inverse dynamics at zero acceleration), by a dense `L^T D L`
/// solve: a mimic couples coordinates on different branches, so the tree's sparsity is gone.
fn solve<C: Context>(
    cx: &C,
    m: &Model,
    h: Matrix<C::S>,
    bias: Vec<C::S>,
    tau: &[C::S],
    lead: usize,
) -> Vec<C::S> {
    let h = square(cx, m, h, lead);
    let bias = forces(cx, m, bias, lead);
    let b: Vec<C::S> = tau.iter().zip(&bias).map(|(&t, &b)| t - b).collect();
    let dense: Vec<Vec<usize>> = (0..b.len()).map(|k| (0..k).rev().collect()).collect();
    super::solve_tree(cx, h, b, &dense)
}

/// A fixed-base robot's forward dynamics in its coordinates.
pub fn forward_dynamics<C: Context>(
    cx: &C,
    m: &Model,
    q: &[C::S],
    qd: &[C::S],
    tau: &[C::S],
) -> Vec<C::S> {
    if !m.coupled() {
        return super::forward_dynamics(cx, m, q, qd, tau);
    }
    let (q, qd) = (positions(cx, m, q, 0), rates(cx, m, qd, 0));
    let zero = vec![cx.lit(0.0); m.dof()];
    let bias = super::inverse_dynamics(cx, m, &q, &qd, &zero);
    solve(cx, m, super::mass_matrix(cx, m, &q), bias, tau, 0)
}

/// A floating-base robot's forward dynamics in its coordinates.
pub fn floating_forward_dynamics<C: Context>(
    cx: &C,
    m: &Model,
    q: &[C::S],
    v: &[C::S],
    tau: &[C::S],
) -> Vec<C::S> {
    use super::floating::{self, BASE_NQ, BASE_NV};
    if !m.coupled() {
        return floating::forward_dynamics(cx, m, q, v, tau);
    }
    let (q, v) = (positions(cx, m, q, BASE_NQ), rates(cx, m, v, BASE_NV));
    let zero = vec![cx.lit(0.0); m.dof() + BASE_NV];
    let bias = floating::inverse_dynamics(cx, m, &q, &v, &zero);
    solve(cx, m, floating::mass_matrix(cx, m, &q), bias, tau, BASE_NV)
}
