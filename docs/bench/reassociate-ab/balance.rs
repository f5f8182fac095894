//! Sums reassociated for latency: the deepest terms are added last.
//!
//! The tracer builds a sum in the order the algorithm meets its terms, so `a + b + c` is
//! often a chain whose first term is the latest to be ready (the composite inertia carried
//! up from the leaf) and every later add waits for it. A chain of `n` terms costs `n - 1`
//! operations in any order, but its latency is the largest of `depth(t_i) + (n - i)` adds:
//! smallest when the terms come in order of depth. Reordering only (no tree balancing)
//! keeps every operation count, and every product still meets an add to fuse with.
//!
//! A sum is the tree of `+`, `-` and negations below a node whose parts are used once; its
//! terms are the nodes below it that are not such parts. Nodes of constants and parameters
//! alone stay whole (they are one constant once specialised), and come first.

use super::{Graph, Id, Op};

/// Estimated cycles from a function's inputs to each operation's result (a recent x86-64
/// core; only their order matters). A sine or cosine is one polynomial evaluation.
fn latency(op: Op) -> u32 {
    match op {
        Op::Const(_) | Op::Input(_) | Op::Neg(_) => 0,
        Op::Add(..) | Op::Sub(..) | Op::Mul(..) | Op::Sign(_) => 3,
        Op::Div(..) | Op::Sqrt(_) => 14,
        Op::Sin(_) | Op::Cos(_) | Op::Atan2(..) => 40,
    }
}

/// The fewest cycles a reordered sum must save to replace the traced one: where the order
/// saves less, the traced order stays (reordering also changes which products fuse, and
/// measured, small savings were not worth it).
const GAIN: u32 = 6;

/// Cycles of a fused multiply-add.
const FMA: u32 = 4;

impl Graph {
    /// Extends `depth` (cycles from the inputs, [`latency`]) to every node. A sum with an
    /// operand that is a product used once (`fusable`) is costed as the emitter writes it,
    /// one fused multiply-add that waits for the product's factors.
    fn depths(&self, fusable: &[bool], depth: &mut Vec<u32>) {
        while depth.len() < self.nodes.len() {
            let k = depth.len();
            let op = self.nodes[k];
            let d = |c: Id| depth[c as usize];
            let below = op.children().map(d).max().unwrap_or(0);
            let own = match op {
                _ if self.fixed[k] => 0,
                Op::Add(a, b) | Op::Sub(a, b) => {
                    let fused = |p: Id, other: Id| match self.op(p) {
                        Op::Mul(x, y) if fusable[p as usize] => Some(d(x).max(d(y)).max(d(other)) + FMA),
                        _ => None,
                    };
                    let plain = below + latency(op);
                    depth.push(plain.min(fused(a, b).unwrap_or(plain)).min(fused(b, a).unwrap_or(plain)));
                    continue;
                }
                _ => latency(op),
            };
            depth.push(below + own);
        }
    }

    /// When a term of a sum is ready for the add that takes it: a product fused into that
    /// add is ready when its factors are, less the fused operation's extra cycle.
    fn ready(&self, term: Id, fusable: &[bool], depth: &[u32]) -> u32 {
        match self.op(term) {
            Op::Mul(x, y) if fusable[term as usize] => {
                (depth[x as usize].max(depth[y as usize]) + FMA).saturating_sub(latency(Op::Add(x, y)))
            }
            _ => depth[term as usize],
        }
    }

    /// The graph of `roots` with each sum's terms in order of depth, built with the exact
    /// constructors only (nothing regrouped, nothing folded that the code would compute
    /// differently). Returns the graph and each root's new id.
    pub fn reassociated(&self, roots: &[Id]) -> (Graph, Vec<Id>) {
        let live = self.live(roots);
        let mut uses = vec![0u32; self.nodes.len()];
        for &r in roots {
            uses[r as usize] += 2;
        }
        for (id, op) in self.nodes.iter().enumerate() {
            if live[id] {
                for c in op.children() {
                    uses[c as usize] += 1;
                }
            }
        }
        let summand = |id: Id| -> bool {
            !self.fixed[id as usize] && matches!(self.op(id), Op::Add(..) | Op::Sub(..))
        };
        // A part of a sum: used once, by a sum (or a negation inside one).
        let mut part = vec![false; self.nodes.len()];
        for id in (0..self.nodes.len()).rev() {
            if !live[id] || !(summand(id as Id) || part[id]) {
                continue;
            }
            for c in self.nodes[id].children() {
                let c = c as usize;
                let signed = summand(c as Id) || matches!(self.nodes[c], Op::Neg(_));
                if uses[c] == 1 && signed && !self.fixed[c] {
                    part[c] = true;
                }
            }
        }
        let mut g = Graph {
            exact: true,
            single: false,
            ..Graph::default()
        };
        let mut new: Vec<Id> = vec![0; self.nodes.len()];
        let mut depth: Vec<u32> = Vec::new();
        let mut fusable: Vec<bool> = Vec::new();
        for (id, &op) in self.nodes.iter().enumerate() {
            if !live[id] {
                continue;
            }
            new[id] = g.build(op.with_children(|c| new[c as usize]));
            fusable.resize(g.nodes.len(), false);
            if matches!(op, Op::Mul(..)) && uses[id] == 1 && !self.fixed[id] {
                fusable[new[id] as usize] = true;
            }
            g.depths(&fusable, &mut depth);
            if summand(id as Id) && !part[id] {
                let mut terms = self.terms(id as Id, &part, |t| new[t as usize]);
                terms.sort_by_key(|&(t, _)| g.ready(t, &fusable, &depth));
                let chain = g.chain(&terms);
                fusable.resize(g.nodes.len(), false);
                g.depths(&fusable, &mut depth);
                if depth[chain as usize] + GAIN <= depth[new[id] as usize] {
                    new[id] = chain;
                }
            }
        }
        g.exact = false;
        let roots = roots.iter().map(|&r| new[r as usize]).collect();
        (g, roots)
    }

    /// The terms of the sum at `root` with their signs (`true` for subtracted), in the
    /// order they appear, as nodes of the new graph (`new`).
    fn terms(&self, root: Id, part: &[bool], new: impl Fn(Id) -> Id) -> Vec<(Id, bool)> {
        let mut terms = Vec::new();
        let mut stack = vec![(root, false)];
        while let Some((id, minus)) = stack.pop() {
            match self.op(id) {
                Op::Add(a, b) if id == root || part[id as usize] => {
                    stack.push((b, minus));
                    stack.push((a, minus));
                }
                Op::Sub(a, b) if id == root || part[id as usize] => {
                    stack.push((b, !minus));
                    stack.push((a, minus));
                }
                Op::Neg(a) if part[id as usize] => stack.push((a, !minus)),
                _ => terms.push((new(id), minus)),
            }
        }
        terms
    }

    /// `t_1 +- t_2 +- ... +- t_n`, added left to right; a first term that is subtracted
    /// takes the first added one's place, so no negation is added unless every term is.
    fn chain(&mut self, terms: &[(Id, bool)]) -> Id {
        let first = terms.iter().position(|&(_, minus)| !minus);
        let mut sum = match first {
            Some(k) => terms[k].0,
            None => self.neg(terms[0].0),
        };
        let start = usize::from(first.is_none());
        for (k, &(t, minus)) in terms.iter().enumerate().skip(start) {
            if Some(k) == first {
                continue;
            }
            sum = if minus { self.sub(sum, t) } else { self.add(sum, t) };
        }
        sum
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sym::Input;

    /// Operations that produce a value (what the emitted code computes).
    fn operations(g: &Graph, roots: &[Id]) -> usize {
        let live = g.live(roots);
        (0..g.len())
            .filter(|&i| live[i] && !matches!(g.op(i as Id), Op::Const(_) | Op::Input(_)))
            .count()
    }

    fn has_sine(g: &Graph, id: Id) -> bool {
        matches!(g.op(id), Op::Sin(_)) || g.op(id).children().any(|c| has_sine(g, c))
    }

    fn same_values(g: &Graph, roots: &[Id], h: &Graph, new_roots: &[Id]) {
        for x in [[0.3, -1.2, 2.0, 0.7], [1.0, 2.0, -3.0, 4.0]] {
            let value = |i: Input| match i {
                Input::Q(k) | Input::P(k) => x[usize::from(k)],
                _ => 0.0,
            };
            let before = g.eval(roots, value);
            let after = h.eval(new_roots, value);
            for (b, a) in before.iter().zip(&after) {
                assert!((b - a).abs() <= 1e-15 * b.abs().max(1.0), "{b} against {a}");
            }
        }
    }

    #[test]
    fn the_deepest_term_is_added_last() {
        let mut g = Graph::new();
        let q: Vec<Id> = (0..4).map(|i| g.input(Input::Q(i))).collect();
        let s = g.sin(q[0]);
        let deep = g.mul(s, q[1]);
        let deep = g.mul(deep, q[2]);
        let two = g.lit(2.0);
        let shallow = g.mul(two, q[3]);
        let first = g.add(deep, q[1]);
        let second = g.sub(first, shallow);
        let sum = g.add(second, q[2]);
        let Op::Add(a, b) = g.op(sum) else {
            panic!("traced as a chain")
        };
        assert!(has_sine(&g, a) != has_sine(&g, b) && !matches!(g.op(a), Op::Mul(..)));

        let (h, roots) = g.reassociated(&[sum]);
        let Op::Add(a, b) = h.op(roots[0]) else {
            panic!("the root is a sum, not {:?}", h.op(roots[0]))
        };
        let last = if has_sine(&h, a) { a } else { b };
        assert!(
            matches!(h.op(last), Op::Mul(..)),
            "the last add takes sin(q0) q1 q2 itself, not a partial sum: {:?}",
            h.op(last)
        );
        assert_eq!(operations(&g, &[sum]), operations(&h, &roots));
        same_values(&g, &[sum], &h, &roots);
    }

    #[test]
    fn parameters_stay_one_term_and_shared_sums_stay_whole() {
        let mut g = Graph::new();
        let q: Vec<Id> = (0..4).map(|i| g.input(Input::Q(i))).collect();
        let p: Vec<Id> = (0..2).map(|i| g.input(Input::P(i))).collect();
        let fixed = g.mul(p[0], p[1]);
        let s = g.sin(q[2]);
        let shared = g.add(q[0], q[1]);
        let a = g.add(s, shared);
        let with_fixed = g.add(a, fixed);
        let other = g.mul(shared, q[3]);
        let roots = [with_fixed, other];

        let (h, new_roots) = g.reassociated(&roots);
        let id = |op: Op| *h.index.get(&op).expect("node kept");
        let (q0, q1, q3) = (
            id(Op::Input(Input::Q(0))),
            id(Op::Input(Input::Q(1))),
            id(Op::Input(Input::Q(3))),
        );
        let shared = id(Op::Add(q0, q1));
        assert_eq!(h.op(new_roots[1]), Op::Mul(shared.min(q3), shared.max(q3)));
        let (p0, p1) = (id(Op::Input(Input::P(0))), id(Op::Input(Input::P(1))));
        let fixed = id(Op::Mul(p0.min(p1), p0.max(p1)));
        let Op::Add(a, b) = h.op(new_roots[0]) else {
            panic!("a sum")
        };
        let last = if has_sine(&h, a) { a } else { b };
        assert!(matches!(h.op(last), Op::Sin(_)), "the sine comes last");
        let rest = if last == a { b } else { a };
        let Op::Add(x, y) = h.op(rest) else {
            panic!("a partial sum")
        };
        assert!([x, y].contains(&fixed) && [x, y].contains(&shared));
        assert_eq!(operations(&g, &roots), operations(&h, &new_roots));
        same_values(&g, &roots, &h, &new_roots);
    }
}
