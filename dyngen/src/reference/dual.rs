//! The reference's scalars: `f64`, and forward-mode dual numbers `a + b eps` (`eps^2 = 0`)
//! whose `eps` part carries one directional derivative through the same plain code.
//!
//! Evaluating the reference's dynamics on duals differentiates it exactly (to rounding), with
//! no step size to choose and nothing shared with the generator's expression graph: this is
//! the independent route to the derivatives that the generated `*_derivatives` functions are
//! held against.

use std::fmt::Debug;
use std::iter::Sum;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// What the reference's algorithms need of a number.
pub trait Real:
    nalgebra::Scalar
    + Copy
    + Debug
    + num_traits::Zero
    + num_traits::One
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
    + Sum
{
    /// A constant (zero derivative).
    fn from_f64(x: f64) -> Self;
    /// The value, derivative dropped: what comparisons and branches look at.
    fn value(self) -> f64;
    fn sin(self) -> Self;
    fn cos(self) -> Self;
    fn sqrt(self) -> Self;
}

impl Real for f64 {
    fn from_f64(x: f64) -> Self {
        x
    }
    fn value(self) -> f64 {
        self
    }
    fn sin(self) -> Self {
        f64::sin(self)
    }
    fn cos(self) -> Self {
        f64::cos(self)
    }
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
}

/// `re + eps * ε` with `ε² = 0`: `f(re + ε) = f(re) + f'(re) ε`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Dual {
    pub re: f64,
    pub eps: f64,
}

impl Dual {
    /// The variable being differentiated by: derivative one.
    pub fn variable(re: f64) -> Self {
        Dual { re, eps: 1.0 }
    }
}

impl Real for Dual {
    fn from_f64(x: f64) -> Self {
        Dual { re: x, eps: 0.0 }
    }
    fn value(self) -> f64 {
        self.re
    }
    fn sin(self) -> Self {
        Dual {
            re: self.re.sin(),
            eps: self.eps * self.re.cos(),
        }
    }
    fn cos(self) -> Self {
        Dual {
            re: self.re.cos(),
            eps: -self.eps * self.re.sin(),
        }
    }
    fn sqrt(self) -> Self {
        let root = self.re.sqrt();
        Dual {
            re: root,
            eps: self.eps / (2.0 * root),
        }
    }
}

impl num_traits::Zero for Dual {
    fn zero() -> Self {
        Dual::from_f64(0.0)
    }
    fn is_zero(&self) -> bool {
        self.re == 0.0 && self.eps == 0.0
    }
}

impl num_traits::One for Dual {
    fn one() -> Self {
        Dual::from_f64(1.0)
    }
}

impl Add for Dual {
    type Output = Dual;
    fn add(self, o: Dual) -> Dual {
        Dual {
            re: self.re + o.re,
            eps: self.eps + o.eps,
        }
    }
}

impl Sub for Dual {
    type Output = Dual;
    fn sub(self, o: Dual) -> Dual {
        Dual {
            re: self.re - o.re,
            eps: self.eps - o.eps,
        }
    }
}

impl Mul for Dual {
    type Output = Dual;
    fn mul(self, o: Dual) -> Dual {
        Dual {
            re: self.re * o.re,
            eps: self.eps * o.re + self.re * o.eps,
        }
    }
}

impl Div for Dual {
    type Output = Dual;
    fn div(self, o: Dual) -> Dual {
        Dual {
            re: self.re / o.re,
            eps: (self.eps * o.re - self.re * o.eps) / (o.re * o.re),
        }
    }
}

impl Neg for Dual {
    type Output = Dual;
    fn neg(self) -> Dual {
        Dual {
            re: -self.re,
            eps: -self.eps,
        }
    }
}

impl AddAssign for Dual {
    fn add_assign(&mut self, o: Dual) {
        *self = *self + o;
    }
}

impl SubAssign for Dual {
    fn sub_assign(&mut self, o: Dual) {
        *self = *self - o;
    }
}

impl MulAssign for Dual {
    fn mul_assign(&mut self, o: Dual) {
        *self = *self * o;
    }
}

impl DivAssign for Dual {
    fn div_assign(&mut self, o: Dual) {
        *self = *self / o;
    }
}

impl Sum for Dual {
    fn sum<I: Iterator<Item = Dual>>(iter: I) -> Dual {
        iter.fold(Dual::from_f64(0.0), |a, b| a + b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_of_the_elementary_functions() {
        let x = Dual::variable(0.7);
        let y = (x * x).sin() / (x + Dual::from_f64(2.0)).sqrt() - x.cos();
        let exact = (2.0 * 0.7 * (0.49f64).cos() * (2.7f64).sqrt()
            - (0.49f64).sin() / (2.0 * (2.7f64).sqrt()))
            / 2.7
            + (0.7f64).sin();
        assert!((y.eps - exact).abs() < 1e-15, "{} vs {exact}", y.eps);
        assert_eq!(y.re, (0.49f64).sin() / (2.7f64).sqrt() - (0.7f64).cos());
    }
}
