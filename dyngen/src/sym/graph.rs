//! The expression arena: hash-consed nodes whose children always come before them.
//!
//! Construction folds constants and applies algebraic identities (`x*0`, `x*1`, `x+0`,
//! `-(-x)`, `x - x`, chains `c1*(c2*x)`, like terms `c1 x + c2 x`, constants gathered across
//! sums), and orders commutative operands canonically, so equal subexpressions become one
//! node and structural zeros vanish before they are ever emitted. Node order is creation
//! order, which is deterministic for a deterministic tracer; it is exactly the order of
//! `let` bindings in emitted code.
//!
//! The regrouping rewrites treat a node of constants and parameters `P(k)` alone ("fixed")
//! as they treat a constant. Functions with constant parameters are traced with the
//! parameters as inputs, then [`Graph::specialised`] to their values with exact folding
//! only (in f32 arithmetic for f32 code); so the run-time-parameter function called with the
//! description's parameters gives the same bits as the constant one, and the constant one
//! still folds what regrouping by the parameters allows.

use std::collections::HashMap;

/// Index of a node in its [`Graph`].
pub type Id = u32;

/// An input variable of a generated function.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Input {
    Q(u16),
    Qd(u16),
    Qdd(u16),
    Tau(u16),
    /// The state `(q, qd, p)` of the coupled robot-and-drive model.
    X(u16),
    /// The drive inputs (voltage, current, or torque).
    U(u16),
    /// A standard inertial or drive parameter (`params[k]`, see `algo::parameters`).
    P(u16),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Op {
    /// A constant, stored as its bits (never -0.0).
    Const(u64),
    Input(Input),
    Add(Id, Id),
    Sub(Id, Id),
    Mul(Id, Id),
    Div(Id, Id),
    Neg(Id),
    Sin(Id),
    Cos(Id),
    Sqrt(Id),
    /// -1, 0 or 1.
    Sign(Id),
    /// `atan2(y, x)`, in `(-pi, pi]`.
    Atan2(Id, Id),
}

impl Op {
    /// The same operation on other operands, `f` of each.
    pub fn with_children(self, f: impl Fn(Id) -> Id) -> Op {
        match self {
            Op::Const(_) | Op::Input(_) => self,
            Op::Add(a, b) => Op::Add(f(a), f(b)),
            Op::Sub(a, b) => Op::Sub(f(a), f(b)),
            Op::Mul(a, b) => Op::Mul(f(a), f(b)),
            Op::Div(a, b) => Op::Div(f(a), f(b)),
            Op::Atan2(a, b) => Op::Atan2(f(a), f(b)),
            Op::Neg(a) => Op::Neg(f(a)),
            Op::Sin(a) => Op::Sin(f(a)),
            Op::Cos(a) => Op::Cos(f(a)),
            Op::Sqrt(a) => Op::Sqrt(f(a)),
            Op::Sign(a) => Op::Sign(f(a)),
        }
    }

    /// The operands of this node.
    pub fn children(&self) -> impl Iterator<Item = Id> {
        let (a, b) = match *self {
            Op::Const(_) | Op::Input(_) => (None, None),
            Op::Add(a, b) | Op::Sub(a, b) | Op::Mul(a, b) | Op::Div(a, b) | Op::Atan2(a, b) => {
                (Some(a), Some(b))
            }
            Op::Neg(a) | Op::Sin(a) | Op::Cos(a) | Op::Sqrt(a) | Op::Sign(a) => (Some(a), None),
        };
        a.into_iter().chain(b)
    }
}

#[derive(Debug, Default, Clone)]
pub struct Graph {
    nodes: Vec<Op>,
    index: HashMap<Op, Id>,
    /// Per node: whether it depends on constants and parameters `P(k)` alone, so that the
    /// rewrites that gather constants gather these too (computed once per call at run time,
    /// folded where the parameters are fixed).
    fixed: Vec<bool>,
    /// Only the exact rewrites: constants folded as the code computes them, the identities
    /// of 0 and 1, and signs moved (IEEE negation is exact); none that regroups terms
    /// (`c1 x + c2 x`, constants gathered across sums, `c1 (c2 x)`), and no sine, cosine
    /// or angle of a constant, which the code computes with its own functions.
    exact: bool,
    /// Every constant rounded to f32 (with `exact`): folds then compute what f32 code does,
    /// since f64 arithmetic on f32 values rounded once to f32 is f32 arithmetic for `+ - * /`
    /// and the square root.
    single: bool,
}

impl Graph {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    pub fn op(&self, id: Id) -> Op {
        self.nodes[id as usize]
    }

    pub fn ops(&self) -> &[Op] {
        &self.nodes
    }

    /// The constant value of a node, if it is one.
    pub fn constant(&self, id: Id) -> Option<f64> {
        match self.op(id) {
            Op::Const(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }

    fn intern(&mut self, op: Op) -> Id {
        if let Some(&id) = self.index.get(&op) {
            return id;
        }
        let id = Id::try_from(self.nodes.len()).expect("expression graph exceeds u32 nodes");
        let fixed = match op {
            Op::Const(_) | Op::Input(Input::P(_)) => true,
            Op::Input(_) => false,
            _ => op.children().all(|c| self.fixed[c as usize]),
        };
        self.fixed.push(fixed);
        self.nodes.push(op);
        self.index.insert(op, id);
        id
    }

    pub fn lit(&mut self, value: f64) -> Id {
        let value = if self.single {
            f64::from(value as f32)
        } else {
            value
        };
        let value = if value == 0.0 { 0.0 } else { value };
        self.intern(Op::Const(value.to_bits()))
    }

    pub fn input(&mut self, input: Input) -> Id {
        self.intern(Op::Input(input))
    }

    /// True for a node of constants and parameters alone.
    fn is_fixed(&self, id: Id) -> bool {
        self.fixed[id as usize]
    }

    fn negated(&self, id: Id) -> Option<Id> {
        match self.op(id) {
            Op::Neg(x) => Some(x),
            _ => None,
        }
    }

    pub fn add(&mut self, a: Id, b: Id) -> Id {
        match (self.constant(a), self.constant(b)) {
            (Some(x), Some(y)) => return self.lit(x + y),
            (Some(0.0), _) => return b,
            (_, Some(0.0)) => return a,
            _ => {}
        }
        if let Some(nb) = self.negated(b) {
            return self.sub(a, nb);
        }
        if let Some(na) = self.negated(a) {
            return self.sub(b, na);
        }
        if let Some(d) = self.negative_product(b) {
            return self.sub(a, d);
        }
        if let Some(d) = self.negative_product(a) {
            return self.sub(b, d);
        }
        if self.exact || (self.is_fixed(a) && self.is_fixed(b)) {
            return self.intern(Op::Add(a.min(b), a.max(b)));
        }
        if let Some(sum) = self.combine_terms(a, b, 1.0) {
            return sum;
        }
        if let Some(sum) = self.collect_constant(a, b, 1.0) {
            return sum;
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Op::Add(a, b))
    }

    /// For `c x` with `c < 0`, the node `|c| x`, so that sums read `a - |c| x` (exact: IEEE
    /// negation commutes with multiplication).
    fn negative_product(&mut self, id: Id) -> Option<Id> {
        match self.op(id) {
            Op::Mul(c, x) => match self.constant(c) {
                Some(v) if v < 0.0 => {
                    let k = self.lit(-v);
                    Some(self.mul(k, x))
                }
                _ => None,
            },
            _ => None,
        }
    }

    /// `c1 x + c2 x = (c1 + c2) x` (with `sign` -1 for a difference), for fixed `c1`, `c2`.
    fn combine_terms(&mut self, a: Id, b: Id, sign: f64) -> Option<Id> {
        let (ca, xa) = self.scaled(a);
        let (cb, xb) = self.scaled(b);
        if xa != xb {
            return None;
        }
        let k = self.signed_sum(ca, cb, sign);
        Some(self.mul(k, xa))
    }

    /// `a + sign b`.
    fn signed_sum(&mut self, a: Id, b: Id, sign: f64) -> Id {
        if sign > 0.0 {
            self.add(a, b)
        } else {
            self.sub(a, b)
        }
    }

    /// A node as `c * x`: its fixed factor (a constant or parameters) and the rest.
    fn scaled(&mut self, id: Id) -> (Id, Id) {
        match self.op(id) {
            Op::Mul(c, x) if self.is_fixed(c) && !self.is_fixed(x) => (c, x),
            Op::Mul(x, c) if self.is_fixed(c) && !self.is_fixed(x) => (c, x),
            Op::Neg(x) => (self.lit(-1.0), x),
            _ => (self.lit(1.0), id),
        }
    }

    /// Gathers constants in sums and differences. With each operand written as
    /// `c + s x` (`c` fixed, `s` = +-1), `a + sign b = (ca + sign cb) + (sa x + sign sb y)`;
    /// applied when both operands have a fixed part.
    fn collect_constant(&mut self, a: Id, b: Id, sign: f64) -> Option<Id> {
        let (ca, ta) = self.affine(a)?;
        let (cb, tb) = self.affine(b)?;
        let k = self.signed_sum(ca, cb, sign);
        let tb = tb.map(|(s, y)| (sign * s, y));
        let rest = match (ta, tb) {
            (None, None) => return Some(k),
            (Some(t), None) | (None, Some(t)) => t,
            (Some((sx, x)), Some((sy, y))) => match (sx > 0.0, sy > 0.0) {
                (true, true) => (1.0, self.add(x, y)),
                (true, false) => (1.0, self.sub(x, y)),
                (false, true) => (1.0, self.sub(y, x)),
                (false, false) => (-1.0, self.add(x, y)),
            },
        };
        Some(if rest.0 > 0.0 {
            self.add(k, rest.1)
        } else {
            self.sub(k, rest.1)
        })
    }

    /// A node with a fixed part, as `(c, s x)`; `None` when it has no fixed part.
    fn affine(&mut self, id: Id) -> Option<(Id, Option<(f64, Id)>)> {
        if self.is_fixed(id) {
            return Some((id, None));
        }
        match self.op(id) {
            Op::Add(x, y) => match (self.is_fixed(x), self.is_fixed(y)) {
                (true, false) => Some((x, Some((1.0, y)))),
                (false, true) => Some((y, Some((1.0, x)))),
                _ => None,
            },
            Op::Sub(x, y) => match (self.is_fixed(x), self.is_fixed(y)) {
                (true, false) => Some((x, Some((-1.0, y)))),
                (false, true) => Some((self.neg(y), Some((1.0, x)))),
                _ => None,
            },
            _ => None,
        }
    }

    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        if a == b {
            return self.lit(0.0);
        }
        match (self.constant(a), self.constant(b)) {
            (Some(x), Some(y)) => return self.lit(x - y),
            (Some(0.0), _) => return self.neg(b),
            (_, Some(0.0)) => return a,
            _ => {}
        }
        if let Some(nb) = self.negated(b) {
            return self.add(a, nb);
        }
        if let Some(na) = self.negated(a) {
            let sum = self.add(na, b);
            return self.neg(sum);
        }
        if let Some(p) = self.negative_product(b) {
            return self.add(a, p);
        }
        if self.exact || (self.is_fixed(a) && self.is_fixed(b)) {
            return self.intern(Op::Sub(a, b));
        }
        if let Some(d) = self.combine_terms(a, b, -1.0) {
            return d;
        }
        if let Some(d) = self.collect_constant(a, b, -1.0) {
            return d;
        }
        self.intern(Op::Sub(a, b))
    }

    pub fn neg(&mut self, a: Id) -> Id {
        if let Some(x) = self.constant(a) {
            return self.lit(-x);
        }
        match self.op(a) {
            Op::Neg(x) => x,
            Op::Sub(x, y) => self.intern(Op::Sub(y, x)),
            Op::Mul(c, x) if self.constant(c).is_some_and(|c| c < 0.0) => {
                let k = self.lit(-self.constant(c).unwrap_or(-1.0));
                self.mul(k, x)
            }
            _ => self.intern(Op::Neg(a)),
        }
    }

    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        // Constants go first, so `c * x` is the one form of a scaled node.
        let (a, b) = match (self.constant(a), self.constant(b)) {
            (Some(x), Some(y)) => return self.lit(x * y),
            (None, Some(_)) => (b, a),
            _ => (a, b),
        };
        if let Some(c) = self.constant(a) {
            if c == 0.0 {
                return a;
            }
            if c == 1.0 {
                return b;
            }
            if c == -1.0 {
                return self.neg(b);
            }
            if let Some(product) = self.gather_factors(a, b) {
                return product;
            }
            if let Some(nb) = self.negated(b) {
                let k = self.lit(-c);
                return self.mul(k, nb);
            }
            return self.intern(Op::Mul(a, b));
        }
        if let Some(product) = self.gather_factors(a, b) {
            return product;
        }
        match (self.negated(a), self.negated(b)) {
            (Some(x), Some(y)) => return self.mul(x, y),
            (Some(x), None) => {
                let p = self.mul(x, b);
                return self.neg(p);
            }
            (None, Some(y)) => {
                let p = self.mul(a, y);
                return self.neg(p);
            }
            (None, None) => {}
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Op::Mul(a, b))
    }

    /// `c1 (c2 x) = (c1 c2) x` for fixed `c1` and `c2`.
    fn gather_factors(&mut self, a: Id, b: Id) -> Option<Id> {
        if self.exact {
            return None;
        }
        let (c, rest) = match (self.is_fixed(a), self.is_fixed(b)) {
            (true, false) => (a, b),
            (false, true) => (b, a),
            _ => return None,
        };
        let (c2, x) = match self.op(rest) {
            Op::Mul(c2, x) if self.is_fixed(c2) => (c2, x),
            Op::Mul(x, c2) if self.is_fixed(c2) => (c2, x),
            _ => return None,
        };
        let k = self.mul(c, c2);
        Some(self.mul(k, x))
    }

    pub fn div(&mut self, a: Id, b: Id) -> Id {
        match (self.constant(a), self.constant(b)) {
            (Some(x), Some(y)) if y != 0.0 => return self.lit(x / y),
            (Some(0.0), _) => return a,
            (_, Some(1.0)) => return a,
            _ => {}
        }
        self.intern(Op::Div(a, b))
    }

    pub fn sin(&mut self, a: Id) -> Id {
        match self.constant(a) {
            Some(x) if !self.exact => self.lit(x.sin()),
            _ => self.intern(Op::Sin(a)),
        }
    }

    pub fn cos(&mut self, a: Id) -> Id {
        match self.constant(a) {
            Some(x) if !self.exact => self.lit(x.cos()),
            _ => self.intern(Op::Cos(a)),
        }
    }

    pub fn sqrt(&mut self, a: Id) -> Id {
        match self.constant(a) {
            Some(x) if x >= 0.0 => self.lit(x.sqrt()),
            _ => self.intern(Op::Sqrt(a)),
        }
    }

    pub fn sign(&mut self, a: Id) -> Id {
        match self.constant(a) {
            Some(x) => self.lit(if x > 0.0 {
                1.0
            } else if x < 0.0 {
                -1.0
            } else {
                0.0
            }),
            None => self.intern(Op::Sign(a)),
        }
    }

    pub fn atan2(&mut self, y: Id, x: Id) -> Id {
        match (self.constant(y), self.constant(x)) {
            (Some(a), Some(b)) if !self.exact => self.lit(a.atan2(b)),
            _ => self.intern(Op::Atan2(y, x)),
        }
    }

    /// True for the nodes that some output depends on (dead-code elimination).
    pub fn live(&self, outputs: &[Id]) -> Vec<bool> {
        let mut live = vec![false; self.nodes.len()];
        for &o in outputs {
            live[o as usize] = true;
        }
        for id in (0..self.nodes.len()).rev() {
            if live[id] {
                for c in self.nodes[id].children() {
                    live[c as usize] = true;
                }
            }
        }
        live
    }

    /// `outputs` with some inputs replaced by other nodes (`by(input)`; `None` keeps the
    /// input), rebuilt through the folding constructors: the value of an expression at a
    /// point given by other expressions.
    pub fn substitute(&mut self, outputs: &[Id], by: impl Fn(Input) -> Option<Id>) -> Vec<Id> {
        let end = outputs.iter().map(|&o| o as usize + 1).max().unwrap_or(0);
        let needed = self.live(outputs);
        let mut new: Vec<Id> = (0..end as Id).collect();
        for id in 0..end {
            if !needed[id] {
                continue;
            }
            new[id] = match self.nodes[id] {
                Op::Input(i) => by(i).unwrap_or(id as Id),
                op => self.build(op.with_children(|c| new[c as usize])),
            };
        }
        outputs.iter().map(|&o| new[o as usize]).collect()
    }

    /// `op` (its children nodes of this graph) through the folding constructors.
    fn build(&mut self, op: Op) -> Id {
        match op {
            Op::Const(bits) => self.lit(f64::from_bits(bits)),
            Op::Input(i) => self.input(i),
            Op::Add(a, b) => self.add(a, b),
            Op::Sub(a, b) => self.sub(a, b),
            Op::Mul(a, b) => self.mul(a, b),
            Op::Div(a, b) => self.div(a, b),
            Op::Neg(a) => self.neg(a),
            Op::Sin(a) => self.sin(a),
            Op::Cos(a) => self.cos(a),
            Op::Sqrt(a) => self.sqrt(a),
            Op::Sign(a) => self.sign(a),
            Op::Atan2(y, x) => self.atan2(y, x),
        }
    }

    /// A new graph of `roots` with some inputs fixed to values (`value(input)`; `None` keeps
    /// the input), folded only where folding is exact ([`Graph::exact`]), so that every node
    /// computes the bits its original computes with those inputs (up to the sign of an exact
    /// zero, for finite inputs). With `single`, every constant and fold is rounded to f32:
    /// the bits f32 code computes. Returns the graph and the new id of each root.
    pub fn specialised(
        &self,
        roots: &[Id],
        value: impl Fn(Input) -> Option<f64>,
        single: bool,
    ) -> (Graph, Vec<Id>) {
        let needed = self.live(roots);
        let mut g = Graph {
            exact: true,
            single,
            ..Graph::default()
        };
        let mut new: Vec<Id> = vec![0; self.nodes.len()];
        for (id, op) in self.nodes.iter().enumerate() {
            if !needed[id] {
                continue;
            }
            let fixed = match *op {
                Op::Input(i) => value(i),
                _ => None,
            };
            new[id] = match fixed {
                Some(v) => g.lit(v),
                None => g.build(op.with_children(|c| new[c as usize])),
            };
        }
        g.exact = false;
        g.single = false;
        let roots = roots.iter().map(|&r| new[r as usize]).collect();
        (g, roots)
    }

    /// Evaluates every node up to the largest output with f64 arithmetic.
    pub fn eval(&self, outputs: &[Id], input: impl Fn(Input) -> f64) -> Vec<f64> {
        let end = outputs.iter().map(|&o| o as usize + 1).max().unwrap_or(0);
        let mut v: Vec<f64> = Vec::with_capacity(end);
        for op in &self.nodes[..end] {
            let x = |i: Id| v[i as usize];
            let value = match *op {
                Op::Const(bits) => f64::from_bits(bits),
                Op::Input(i) => input(i),
                Op::Add(a, b) => x(a) + x(b),
                Op::Sub(a, b) => x(a) - x(b),
                Op::Mul(a, b) => x(a) * x(b),
                Op::Div(a, b) => x(a) / x(b),
                Op::Neg(a) => -x(a),
                Op::Sin(a) => x(a).sin(),
                Op::Cos(a) => x(a).cos(),
                Op::Sqrt(a) => x(a).sqrt(),
                Op::Atan2(a, b) => x(a).atan2(x(b)),
                Op::Sign(a) => {
                    let a = x(a);
                    if a > 0.0 {
                        1.0
                    } else if a < 0.0 {
                        -1.0
                    } else {
                        0.0
                    }
                }
            };
            v.push(value);
        }
        outputs.iter().map(|&o| v[o as usize]).collect()
    }

    /// Forward-mode derivatives of `outputs` with respect to `wrt`, as new nodes.
    pub fn derivative(&mut self, outputs: &[Id], wrt: Input) -> Vec<Id> {
        let one = self.lit(1.0);
        self.directional_derivative(outputs, |input| (input == wrt).then_some(one))
    }

    /// Forward-mode derivatives of `outputs` along a tangent: `tangent(input)` is the node
    /// each input moves by (`None` for inputs held still). With `x -> xd` this is the time
    /// derivative along a motion.
    pub fn directional_derivative(
        &mut self,
        outputs: &[Id],
        tangent: impl Fn(Input) -> Option<Id>,
    ) -> Vec<Id> {
        let end = outputs.iter().map(|&o| o as usize + 1).max().unwrap_or(0);
        let zero = self.lit(0.0);
        // Only the outputs' ancestors: differentiating every earlier node would also
        // differentiate earlier derivatives, and repeated calls would grow without bound.
        let needed = self.live(outputs);
        let mut d: Vec<Id> = vec![zero; end];
        for id in 0..end {
            if !needed[id] {
                continue;
            }
            let op = self.nodes[id];
            let dx = |c: Id| d[c as usize];
            d[id] = match op {
                Op::Const(_) | Op::Sign(_) => zero,
                Op::Input(i) => tangent(i).unwrap_or(zero),
                _ if op.children().all(|c| dx(c) == zero) => zero,
                Op::Add(a, b) => self.add(dx(a), dx(b)),
                Op::Sub(a, b) => self.sub(dx(a), dx(b)),
                Op::Mul(a, b) => {
                    let (da, db) = (dx(a), dx(b));
                    let l = self.mul(da, b);
                    let r = self.mul(a, db);
                    self.add(l, r)
                }
                Op::Div(a, b) => {
                    // (a/b)' = (a' - (a/b) b') / b
                    let (da, db) = (dx(a), dx(b));
                    let q = self.div(a, b);
                    let t = self.mul(q, db);
                    let n = self.sub(da, t);
                    self.div(n, b)
                }
                Op::Neg(a) => self.neg(dx(a)),
                Op::Sin(a) => {
                    let c = self.cos(a);
                    self.mul(c, dx(a))
                }
                Op::Cos(a) => {
                    let s = self.sin(a);
                    let p = self.mul(s, dx(a));
                    self.neg(p)
                }
                Op::Sqrt(a) => {
                    // (sqrt a)' = a' / (2 sqrt a)
                    let s = self.intern(Op::Sqrt(a));
                    let two = self.lit(2.0);
                    let t = self.mul(two, s);
                    self.div(dx(a), t)
                }
                Op::Atan2(y, x) => {
                    // atan2(y, x)' = (x y' - y x') / (x^2 + y^2)
                    let (dy, dxx) = (dx(y), dx(x));
                    let l = self.mul(x, dy);
                    let r = self.mul(y, dxx);
                    let n = self.sub(l, r);
                    let xx = self.mul(x, x);
                    let yy = self.mul(y, y);
                    let r2 = self.add(xx, yy);
                    self.div(n, r2)
                }
            };
        }
        outputs.iter().map(|&o| d[o as usize]).collect()
    }
}

impl Graph {
    /// Reverse mode: the gradient of `sum seed * node` over `seeds = [(node, seed)]` with
    /// respect to the inputs `Q(0..n)`, the seeds held constant. One backward sweep over the
    /// seeded nodes' ancestors, whatever the number of inputs: the virtual-work form
    /// `tau = J^T F` without forming `J`.
    pub fn gradient(&mut self, seeds: &[(Id, Id)], n: usize) -> Vec<Id> {
        let end = seeds
            .iter()
            .map(|&(o, _)| o as usize + 1)
            .max()
            .unwrap_or(0);
        let zero = self.lit(0.0);
        let mut adj: Vec<Id> = vec![zero; end];
        for &(node, seed) in seeds {
            adj[node as usize] = self.add(adj[node as usize], seed);
        }
        let mut out = vec![zero; n];
        for id in (0..end).rev() {
            let a = adj[id];
            if a == zero {
                continue;
            }
            let mut push = |g: &mut Graph, child: Id, d: Id| {
                let c = child as usize;
                adj[c] = g.add(adj[c], d);
            };
            match self.nodes[id] {
                Op::Const(_) | Op::Sign(_) => {}
                Op::Input(Input::Q(k)) if (k as usize) < n => out[k as usize] = a,
                Op::Input(_) => {}
                Op::Add(x, y) => {
                    push(self, x, a);
                    push(self, y, a);
                }
                Op::Sub(x, y) => {
                    push(self, x, a);
                    let na = self.neg(a);
                    push(self, y, na);
                }
                Op::Mul(x, y) => {
                    let dx = self.mul(a, y);
                    let dy = self.mul(a, x);
                    push(self, x, dx);
                    push(self, y, dy);
                }
                Op::Div(x, y) => {
                    // d(x/y) = dx / y - (x/y) dy / y
                    let q = self.div(x, y);
                    let dx = self.div(a, y);
                    let t = self.mul(dx, q);
                    let dy = self.neg(t);
                    push(self, x, dx);
                    push(self, y, dy);
                }
                Op::Neg(x) => {
                    let na = self.neg(a);
                    push(self, x, na);
                }
                Op::Sin(x) => {
                    let c = self.cos(x);
                    let d = self.mul(a, c);
                    push(self, x, d);
                }
                Op::Cos(x) => {
                    let s = self.sin(x);
                    let t = self.mul(a, s);
                    let d = self.neg(t);
                    push(self, x, d);
                }
                Op::Sqrt(x) => {
                    let r = self.intern(Op::Sqrt(x));
                    let two = self.lit(2.0);
                    let t = self.mul(two, r);
                    let d = self.div(a, t);
                    push(self, x, d);
                }
                Op::Atan2(y, x) => {
                    let xx = self.mul(x, x);
                    let yy = self.mul(y, y);
                    let r2 = self.add(xx, yy);
                    let k = self.div(a, r2);
                    let dy = self.mul(k, x);
                    let t = self.mul(k, y);
                    let dx = self.neg(t);
                    push(self, y, dy);
                    push(self, x, dx);
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identities_fold_at_construction() {
        let mut g = Graph::new();
        let x = g.input(Input::Q(0));
        let y = g.input(Input::Q(1));
        let zero = g.lit(0.0);
        let one = g.lit(1.0);
        assert_eq!(g.mul(x, zero), zero);
        assert_eq!(g.mul(one, x), x);
        assert_eq!(g.add(x, zero), x);
        let nx = g.neg(x);
        assert_eq!(g.neg(nx), x);
        assert_eq!(g.sub(x, x), zero);
        let (xy, yx) = (g.add(x, y), g.add(y, x));
        assert_eq!(xy, yx);
        let (xy, yx) = (g.mul(x, y), g.mul(y, x));
        assert_eq!(xy, yx);
        let two = g.lit(2.0);
        let three = g.lit(3.0);
        let a = g.mul(two, x);
        let b = g.mul(three, a);
        let six = g.lit(6.0);
        let six_x = g.mul(six, x);
        assert_eq!(b, six_x);
        let ny = g.neg(y);
        let (a1, a2) = (g.add(x, ny), g.sub(x, y));
        assert_eq!(a1, a2);
        let m1 = g.lit(-1.0);
        let m1x = g.mul(m1, x);
        assert_eq!(m1x, nx);
        let five = g.add(two, three);
        assert_eq!(g.constant(five), Some(5.0));
    }

    #[test]
    fn shared_subexpressions_are_one_node() {
        let mut g = Graph::new();
        let q = g.input(Input::Q(0));
        let s1 = g.sin(q);
        let before = g.len();
        let s2 = g.sin(q);
        assert_eq!(s1, s2);
        assert_eq!(g.len(), before);
    }

    #[test]
    fn derivative_of_a_product_of_trig() {
        let mut g = Graph::new();
        let q = g.input(Input::Q(0));
        let s = g.sin(q);
        let c = g.cos(q);
        let f = g.mul(s, c);
        let d = g.derivative(&[f], Input::Q(0))[0];
        for x in [0.3, -1.2, 2.0f64] {
            let v = g.eval(&[d], |_| x)[0];
            assert!((v - (x.cos().powi(2) - x.sin().powi(2))).abs() < 1e-15);
        }
    }

    #[test]
    fn derivative_of_atan2_and_along_a_tangent() {
        let mut g = Graph::new();
        let (y, x) = (g.input(Input::Q(0)), g.input(Input::Q(1)));
        let a = g.atan2(y, x);
        let (vy, vx) = (g.input(Input::Qd(0)), g.input(Input::Qd(1)));
        let d = g.directional_derivative(&[a], |i| match i {
            Input::Q(0) => Some(vy),
            Input::Q(1) => Some(vx),
            _ => None,
        })[0];
        let values = |i: Input| match i {
            Input::Q(0) => 0.4,
            Input::Q(1) => -0.7,
            Input::Qd(0) => 1.5,
            _ => 0.25,
        };
        let h = 1e-6;
        let f = |t: f64| (0.4 + 1.5 * t).atan2(-0.7 + 0.25 * t);
        let expected = (f(h) - f(-h)) / (2.0 * h);
        assert!((g.eval(&[d], values)[0] - expected).abs() < 1e-9);
    }

    #[test]
    fn gradient_matches_forward_derivatives() {
        let mut g = Graph::new();
        let (a, b) = (g.input(Input::Q(0)), g.input(Input::Q(1)));
        let s = g.sin(a);
        let p = g.mul(s, b);
        let r = g.sqrt(p);
        let t = g.atan2(r, a);
        let q = g.div(t, b);
        let w = g.lit(1.5);
        let grad = g.gradient(&[(q, w), (p, w)], 2);
        let fwd0 = g.derivative(&[q, p], Input::Q(0));
        let fwd1 = g.derivative(&[q, p], Input::Q(1));
        let values = |i: Input| if i == Input::Q(0) { 0.7 } else { 1.3 };
        let got = g.eval(&grad, values);
        let f = g.eval(&[fwd0[0], fwd0[1], fwd1[0], fwd1[1]], values);
        assert!((got[0] - 1.5 * (f[0] + f[1])).abs() < 1e-14);
        assert!((got[1] - 1.5 * (f[2] + f[3])).abs() < 1e-14);
    }

    #[test]
    fn dead_nodes_are_not_live() {
        let mut g = Graph::new();
        let q = g.input(Input::Q(0));
        let dead = g.sin(q);
        let alive = g.cos(q);
        let live = g.live(&[alive]);
        assert!(live[alive as usize] && live[q as usize] && !live[dead as usize]);
    }
}
