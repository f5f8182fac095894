//! Expressions of the coordinates, for the pose parameters that are not coordinates
//! themselves (paper 001's `X_p`, `Y_p`, `alpha` as functions of `Z_p`, `beta`, `gamma`).
//!
//! A small recursive-descent parser: numbers, `pi`, coordinate names, `+ - * /`, `^` with an
//! integer exponent, parentheses and `sin cos tan sqrt asin acos atan atan2`. Every error
//! carries the byte offset of its token inside the expression text.

use crate::sym::{Context, Scalar};

/// A parsed expression; variables are coordinate indices.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    Num(f64),
    Var(usize),
    Neg(Box<Expr>),
    Add(Box<Expr>, Box<Expr>),
    Sub(Box<Expr>, Box<Expr>),
    Mul(Box<Expr>, Box<Expr>),
    Div(Box<Expr>, Box<Expr>),
    Pow(Box<Expr>, i32),
    Call(Func, Vec<Expr>),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Func {
    Sin,
    Cos,
    Tan,
    Sqrt,
    Asin,
    Acos,
    Atan,
    Atan2,
}

const FUNCS: [(&str, Func, usize); 8] = [
    ("sin", Func::Sin, 1),
    ("cos", Func::Cos, 1),
    ("tan", Func::Tan, 1),
    ("sqrt", Func::Sqrt, 1),
    ("asin", Func::Asin, 1),
    ("acos", Func::Acos, 1),
    ("atan", Func::Atan, 1),
    ("atan2", Func::Atan2, 2),
];

/// A parse error: what is wrong, where (byte offset in the expression), and a hint.
#[derive(Debug, Clone, PartialEq)]
pub struct ExprError {
    pub offset: usize,
    pub message: String,
    pub hint: String,
}

/// Most nesting an expression may have (parentheses, calls, unary minus).
const MAX_DEPTH: usize = 64;

impl Expr {
    /// Parses `text` over the coordinate names `vars`.
    pub fn parse(text: &str, vars: &[&str]) -> Result<Expr, ExprError> {
        let mut p = Parser {
            text,
            pos: 0,
            vars,
            depth: 0,
        };
        let e = p.sum()?;
        p.skip_space();
        if p.pos < text.len() {
            return Err(p.error(
                "unexpected text after the expression",
                "check the operators between terms",
            ));
        }
        Ok(e)
    }

    /// True when the expression reads coordinate `i`.
    pub fn uses(&self, i: usize) -> bool {
        match self {
            Expr::Num(_) => false,
            Expr::Var(v) => *v == i,
            Expr::Neg(a) | Expr::Pow(a, _) => a.uses(i),
            Expr::Add(a, b) | Expr::Sub(a, b) | Expr::Mul(a, b) | Expr::Div(a, b) => {
                a.uses(i) || b.uses(i)
            }
            Expr::Call(_, args) => args.iter().any(|a| a.uses(i)),
        }
    }

    /// Evaluates over any scalar: `f64`, the tracer, or the reference's jets.
    pub fn eval<C: Context>(&self, cx: &C, vars: &[C::S]) -> C::S {
        self.eval_guarded(cx, vars, &mut Vec::new())
    }

    /// As [`Expr::eval`], recording in `domain` each value that must be at least its bound
    /// for the result and its derivatives to be finite: every divisor squared, every square
    /// root's argument and `1 - a^2` of every `asin`, `acos`, each at least [`DIVISOR_MIN`].
    pub fn eval_guarded<C: Context>(
        &self,
        cx: &C,
        vars: &[C::S],
        domain: &mut Vec<(C::S, f64)>,
    ) -> C::S {
        let mut eval = |e: &Expr| e.eval_guarded(cx, vars, &mut *domain);
        match self {
            Expr::Num(x) => cx.lit(*x),
            Expr::Var(i) => vars[*i],
            Expr::Neg(a) => -eval(a),
            Expr::Add(a, b) => eval(a) + eval(b),
            Expr::Sub(a, b) => eval(a) - eval(b),
            Expr::Mul(a, b) => eval(a) * eval(b),
            Expr::Div(a, b) => {
                let (a, b) = (eval(a), eval(b));
                domain.push((b * b, DIVISOR_MIN));
                a / b
            }
            Expr::Pow(a, n) => {
                let base = eval(a);
                let mut out = cx.lit(1.0);
                for _ in 0..n.unsigned_abs() {
                    out = out * base;
                }
                if *n < 0 {
                    domain.push((out * out, DIVISOR_MIN));
                    cx.lit(1.0) / out
                } else {
                    out
                }
            }
            Expr::Call(f, args) => {
                let a = eval(&args[0]);
                let one = cx.lit(1.0);
                let b = args.get(1).map(eval);
                let mut cosine = || {
                    let c2 = one - a * a;
                    domain.push((c2, DIVISOR_MIN));
                    c2.sqrt()
                };
                match f {
                    Func::Sin => a.sin(),
                    Func::Cos => a.cos(),
                    Func::Tan => {
                        let c = a.cos();
                        domain.push((c * c, DIVISOR_MIN));
                        a.sin() / c
                    }
                    Func::Sqrt => {
                        domain.push((a, DIVISOR_MIN));
                        a.sqrt()
                    }
                    Func::Asin => a.atan2(cosine()),
                    Func::Acos => cosine().atan2(a),
                    Func::Atan => a.atan2(one),
                    Func::Atan2 => a.atan2(b.expect("atan2 has two arguments")),
                }
            }
        }
    }
}

/// The smallest squared divisor, square-root argument or `1 - a^2` of `asin` and `acos` a
/// pose expression accepts (the derivatives divide by their roots): positive in f32 as well.
pub const DIVISOR_MIN: f64 = 1e-30;

struct Parser<'a> {
    text: &'a str,
    pos: usize,
    vars: &'a [&'a str],
    depth: usize,
}

impl Parser<'_> {
    fn error(&self, message: &str, hint: &str) -> ExprError {
        ExprError {
            offset: self.pos,
            message: message.to_string(),
            hint: hint.to_string(),
        }
    }

    fn skip_space(&mut self) {
        while self.text[self.pos..].starts_with([' ', '\t']) {
            self.pos += 1;
        }
    }

    fn peek(&mut self) -> Option<char> {
        self.skip_space();
        self.text[self.pos..].chars().next()
    }

    fn deeper(&mut self) -> Result<(), ExprError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(self.error(
                "the expression nests too deeply",
                "write it with fewer parentheses",
            ));
        }
        Ok(())
    }

    fn sum(&mut self) -> Result<Expr, ExprError> {
        let mut e = self.product()?;
        while let Some(c @ ('+' | '-')) = self.peek() {
            self.pos += 1;
            let r = self.product()?;
            e = if c == '+' {
                Expr::Add(Box::new(e), Box::new(r))
            } else {
                Expr::Sub(Box::new(e), Box::new(r))
            };
        }
        Ok(e)
    }

    fn product(&mut self) -> Result<Expr, ExprError> {
        let mut e = self.unary()?;
        while let Some(c @ ('*' | '/')) = self.peek() {
            self.pos += 1;
            let r = self.unary()?;
            e = if c == '*' {
                Expr::Mul(Box::new(e), Box::new(r))
            } else {
                Expr::Div(Box::new(e), Box::new(r))
            };
        }
        Ok(e)
    }

    fn unary(&mut self) -> Result<Expr, ExprError> {
        if self.peek() == Some('-') {
            self.pos += 1;
            self.deeper()?;
            let e = self.unary()?;
            self.depth -= 1;
            return Ok(Expr::Neg(Box::new(e)));
        }
        if self.peek() == Some('+') {
            self.pos += 1;
        }
        self.power()
    }

    fn power(&mut self) -> Result<Expr, ExprError> {
        let base = self.atom()?;
        if self.peek() != Some('^') {
            return Ok(base);
        }
        self.pos += 1;
        self.skip_space();
        let start = self.pos;
        let negative = self.text[self.pos..].starts_with('-');
        if negative {
            self.pos += 1;
        }
        let digits = self.text[self.pos..]
            .find(|c: char| !c.is_ascii_digit())
            .unwrap_or(self.text.len() - self.pos);
        let n: Option<i32> = self.text[self.pos..self.pos + digits].parse().ok();
        match n {
            Some(n) if n <= 16 => {
                self.pos += digits;
                Ok(Expr::Pow(Box::new(base), if negative { -n } else { n }))
            }
            _ => {
                self.pos = start;
                Err(self.error(
                    "`^` takes a whole exponent from -16 to 16",
                    "write x^2, or sqrt(x) for a square root",
                ))
            }
        }
    }

    fn atom(&mut self) -> Result<Expr, ExprError> {
        match self.peek() {
            Some('(') => {
                self.pos += 1;
                self.deeper()?;
                let e = self.sum()?;
                self.depth -= 1;
                if self.peek() != Some(')') {
                    return Err(self.error("missing `)`", "close every parenthesis"));
                }
                self.pos += 1;
                Ok(e)
            }
            Some(c) if c.is_ascii_digit() || c == '.' => self.number(),
            Some(c) if c.is_alphabetic() || c == '_' => self.name(),
            Some(c) => Err(self.error(
                &format!("unexpected `{c}`"),
                "an expression is numbers, coordinate names, + - * / ^, parentheses and functions",
            )),
            None => Err(self.error("the expression ends too early", "complete the expression")),
        }
    }

    fn number(&mut self) -> Result<Expr, ExprError> {
        let rest = &self.text[self.pos..];
        let mut end = rest
            .find(|c: char| !(c.is_ascii_digit() || c == '.'))
            .unwrap_or(rest.len());
        if rest[end..].starts_with(['e', 'E']) {
            let exp = &rest[end + 1..];
            let sign = usize::from(exp.starts_with(['+', '-']));
            let digits = exp[sign..]
                .find(|c: char| !c.is_ascii_digit())
                .unwrap_or(exp.len() - sign);
            if digits > 0 {
                end += 1 + sign + digits;
            }
        }
        match rest[..end].parse::<f64>() {
            Ok(x) if x.is_finite() => {
                self.pos += end;
                Ok(Expr::Num(x))
            }
            _ => Err(self.error(
                &format!("cannot read `{}` as a number", &rest[..end]),
                "write a decimal number such as 0.12 or 1.5e-3",
            )),
        }
    }

    fn name(&mut self) -> Result<Expr, ExprError> {
        let start = self.pos;
        let rest = &self.text[start..];
        let len = rest
            .find(|c: char| !(c.is_alphanumeric() || c == '_'))
            .unwrap_or(rest.len());
        let name = &rest[..len];
        self.pos += len;
        if name == "pi" {
            return Ok(Expr::Num(std::f64::consts::PI));
        }
        if let Some(i) = self.vars.iter().position(|v| *v == name) {
            return Ok(Expr::Var(i));
        }
        if let Some(&(_, f, arity)) = FUNCS.iter().find(|(n, ..)| *n == name) {
            if self.peek() != Some('(') {
                return Err(self.error(
                    &format!("`{name}` needs `(`"),
                    &format!("write {name}(...)"),
                ));
            }
            self.pos += 1;
            self.deeper()?;
            let mut args = vec![self.sum()?];
            while self.peek() == Some(',') {
                self.pos += 1;
                args.push(self.sum()?);
            }
            self.depth -= 1;
            if self.peek() != Some(')') {
                return Err(self.error("missing `)` after the arguments", "close the call"));
            }
            self.pos += 1;
            if args.len() != arity {
                self.pos = start;
                return Err(self.error(
                    &format!("`{name}` takes {arity} argument(s), found {}", args.len()),
                    "atan2 takes (y, x); the other functions take one argument",
                ));
            }
            return Ok(Expr::Call(f, args));
        }
        self.pos = start;
        let known: Vec<&str> = self.vars.to_vec();
        let hint = match crate::diag::closest_name(name, &known) {
            Some(near) => format!("did you mean `{near}`?"),
            None => format!(
                "the coordinates are {}; functions: sin cos tan sqrt asin acos atan atan2; constant: pi",
                known.join(", ")
            ),
        };
        Err(ExprError {
            offset: start,
            message: format!("unknown name `{name}`"),
            hint,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sym::Numeric;

    fn value(text: &str, vars: &[f64]) -> f64 {
        let e = Expr::parse(text, &["a", "b"]).unwrap();
        e.eval(&Numeric, vars)
    }

    #[test]
    fn precedence_and_functions() {
        assert_eq!(value("1 + 2 * 3", &[0.0, 0.0]), 7.0);
        assert_eq!(value("-a^2", &[3.0, 0.0]), -9.0);
        assert_eq!(value("(a - b) / 2", &[5.0, 1.0]), 2.0);
        let x = value("atan(sin(a) * sin(b) / (cos(a) + cos(b)))", &[0.3, 0.2]);
        let y = (0.3f64.sin() * 0.2f64.sin() / (0.3f64.cos() + 0.2f64.cos())).atan();
        assert!((x - y).abs() < 1e-15);
        assert!(
            (value("asin(0.5) + acos(0.5)", &[0.0, 0.0]) - std::f64::consts::FRAC_PI_2).abs()
                < 1e-15
        );
        assert_eq!(value("2e-3 * 1E3", &[0.0, 0.0]), 2.0);
    }

    #[test]
    fn errors_are_located() {
        let e = Expr::parse("a + bb", &["a", "b"]).unwrap_err();
        assert_eq!((e.offset, e.message.as_str()), (4, "unknown name `bb`"));
        assert!(e.hint.contains("`b`"));
        assert_eq!(Expr::parse("sin a", &["a"]).unwrap_err().offset, 4);
        assert_eq!(
            Expr::parse("(a", &["a"]).unwrap_err().message,
            "missing `)`"
        );
        assert!(Expr::parse("a^x", &["a"]).is_err());
        assert!(Expr::parse("atan2(a)", &["a"]).is_err());
        assert!(Expr::parse("a b", &["a", "b"]).is_err());
        assert!(Expr::parse(&"(".repeat(100), &["a"]).is_err());
    }
}
