//! Elementary functions on [`Real`] without method-name ambiguity.
//!
//! `Real` inherits both nalgebra's `ComplexField::exp(self)` and num-dual's
//! `DualNum::exp(&self)`, so `x.exp()` is ambiguous in generic code. These thin wrappers pick
//! the num-dual implementation, which propagates every derivative order.

use crate::scalar::{DualNum, Real};

/// `e^x`.
#[inline]
pub fn exp<T: Real>(x: T) -> T {
    DualNum::exp(&x)
}

/// Natural logarithm.
#[inline]
pub fn ln<T: Real>(x: T) -> T {
    DualNum::ln(&x)
}

/// Square root.
#[inline]
pub fn sqrt<T: Real>(x: T) -> T {
    DualNum::sqrt(&x)
}

/// Hyperbolic tangent.
#[inline]
pub fn tanh<T: Real>(x: T) -> T {
    DualNum::tanh(&x)
}

/// Hyperbolic sine.
#[inline]
pub fn sinh<T: Real>(x: T) -> T {
    DualNum::sinh(&x)
}

/// Inverse hyperbolic sine, `ln(x + sqrt(x² + 1))`.
#[inline]
pub fn asinh<T: Real>(x: T) -> T {
    DualNum::asinh(&x)
}

/// Real part as `f64` (the only thing model code may branch on).
#[inline]
pub fn re<T: Real>(x: T) -> f64 {
    num_dual::DualStruct::<T, f64>::re(&x)
}

/// Sine.
#[inline]
pub fn sin<T: Real>(x: T) -> T {
    DualNum::sin(&x)
}

/// Cosine.
#[inline]
pub fn cos<T: Real>(x: T) -> T {
    DualNum::cos(&x)
}
