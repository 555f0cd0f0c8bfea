//! The scalar type every model function is generic over.
//!
//! Model code (skeleton, muscles, contact, goals) is written once for `T: Real`.
//! Evaluated with `f64` it gives values; evaluated with forward-mode dual numbers from
//! [`num_dual`] it gives exact first derivatives (`Dual64`, `DualVec`) and exact second
//! derivatives (`HyperDual64`, `Dual2`). Nothing in a model may branch on derivative parts:
//! branches look at [`DualStruct::re`](num_dual::DualStruct::re) only, so all scalar types
//! follow the same code path.
//!
//! `Real` bundles nalgebra's [`RealField`] (so `Vector3<T>`, `Matrix3<T>`, `UnitQuaternion<T>`
//! work) with num-dual's [`DualNum<f64>`] (so `T::from(2.0)` and `x.re()` work).

use nalgebra::{Const, RealField, SMatrix, SVector, U1};
pub use num_dual::DualNum;
use num_dual::{
    Derivative, Dual2SVec64, Dual2_64, Dual64, DualSVec64, HyperDual64, HyperDualSVec64,
};

/// A real scalar: `f64` or a forward-mode dual number over `f64`.
pub trait Real: RealField + DualNum<f64> + Copy + RefArith {
    /// Lift an `f64` constant into this scalar type (derivative parts zero).
    #[inline]
    fn c(v: f64) -> Self {
        <Self as From<f64>>::from(v)
    }
}

impl<T: RealField + DualNum<f64> + Copy + RefArith> Real for T {}

/// Arithmetic on borrowed operands.
///
/// A second-order dual number of the structured Hessian (`HyperDualSVec64<6, 6>`) is 49
/// `f64`s wide, and `a * b` on `Copy` values makes the caller copy both operands into the
/// (not inlined) operator, so a third of the evaluation time went into `memmove`. These
/// methods call num-dual's `&a * &b` operators, which read the operands in place. Hot
/// generic kernels (spatial algebra, kinematics, RNEA) use them; elsewhere the plain
/// operators are as good.
pub trait RefArith: Sized {
    /// Whether kernels should skip structural zeros for this type (see `ref_arith_sparse`).
    /// For `f64` and the narrow duals the tests cost more than the arithmetic they save.
    const SPARSE: bool = false;
    /// Whether this is an exact constant zero (value zero, no derivative parts stored), for
    /// kernels that skip whole terms; always `false` for the types that are not `SPARSE`.
    #[inline(always)]
    fn is_zero_const(&self) -> bool {
        false
    }
    /// `self · o`
    fn mul_r(&self, o: &Self) -> Self;
    /// `self + o`
    fn add_r(&self, o: &Self) -> Self;
    /// `self − o`
    fn sub_r(&self, o: &Self) -> Self;
    /// `a·b + c·d`
    #[inline]
    fn mul2_add(a: &Self, b: &Self, c: &Self, d: &Self) -> Self {
        a.mul_r(b).add_r(&c.mul_r(d))
    }
    /// `a·b − c·d`
    #[inline]
    fn mul2_sub(a: &Self, b: &Self, c: &Self, d: &Self) -> Self {
        a.mul_r(b).sub_r(&c.mul_r(d))
    }
    /// `a·b + c·d + e·f`
    #[inline]
    fn dot3(a: [&Self; 3], b: [&Self; 3]) -> Self {
        a[0].mul_r(b[0])
            .add_r(&a[1].mul_r(b[1]))
            .add_r(&a[2].mul_r(b[2]))
    }

    /// Running sum of products and scaled terms, finished into one number ([`Sum`]).
    type Acc;
    /// The empty sum.
    fn acc_zero() -> Self::Acc;
    /// `acc += s · a · b`
    fn acc_mul(acc: &mut Self::Acc, a: &Self, b: &Self, s: f64);
    /// `acc += c · a`
    fn acc_scaled(acc: &mut Self::Acc, a: &Self, c: f64);
    /// `acc += c` (a constant)
    fn acc_const(acc: &mut Self::Acc, c: f64);
    /// The sum.
    fn acc_finish(acc: Self::Acc) -> Self;
}

/// A sum of products `Σ sₖ aₖ bₖ + Σ cₖ xₖ + c` built term by term.
///
/// For the wide hyper-dual numbers every term is added straight into one set of parts, so a
/// spatial-algebra entry such as `(Rᵀ(m_lin − p × m_ang))ᵢ + c_ᵢ + (v × v_J)ᵢ` costs no
/// temporary numbers (each is 49 `f64`s and was moved through every intermediate sum). For
/// the other scalar types it is the plain sum.
pub struct Sum<T: RefArith>(T::Acc);

impl<T: RefArith> Sum<T> {
    /// The empty sum.
    #[inline(always)]
    pub fn new() -> Self {
        Self(T::acc_zero())
    }
    /// `+ a·b`
    #[inline(always)]
    pub fn mul(&mut self, a: &T, b: &T) {
        T::acc_mul(&mut self.0, a, b, 1.0);
    }
    /// `− a·b`
    #[inline(always)]
    pub fn sub_mul(&mut self, a: &T, b: &T) {
        T::acc_mul(&mut self.0, a, b, -1.0);
    }
    /// `+ c·a` for a constant `c`; nothing when `c = 0`.
    #[inline(always)]
    pub fn scaled(&mut self, a: &T, c: f64) {
        if c != 0.0 {
            T::acc_scaled(&mut self.0, a, c);
        }
    }
    /// `+ a`
    #[inline(always)]
    pub fn add(&mut self, a: &T) {
        T::acc_scaled(&mut self.0, a, 1.0);
    }
    /// `− a`
    #[inline(always)]
    pub fn sub(&mut self, a: &T) {
        T::acc_scaled(&mut self.0, a, -1.0);
    }
    /// `+ c` for a constant `c`.
    #[inline(always)]
    pub fn constant(&mut self, c: f64) {
        if c != 0.0 {
            T::acc_const(&mut self.0, c);
        }
    }
    /// The sum's value.
    #[inline(always)]
    pub fn finish(self) -> T {
        T::acc_finish(self.0)
    }
}

impl<T: RefArith> Default for Sum<T> {
    fn default() -> Self {
        Self::new()
    }
}

/// `RefArith` through the by-reference operators (`f64`'s and num-dual's).
macro_rules! ref_arith {
    ($([$($g:tt)*] $t:ty),* $(,)?) => {$(
        impl<$($g)*> RefArith for $t {
            #[inline]
            fn mul_r(&self, o: &Self) -> Self {
                self * o
            }
            #[inline]
            fn add_r(&self, o: &Self) -> Self {
                self + o
            }
            #[inline]
            fn sub_r(&self, o: &Self) -> Self {
                self - o
            }
            type Acc = Self;
            #[inline(always)]
            fn acc_zero() -> Self {
                Self::from(0.0)
            }
            #[inline(always)]
            fn acc_mul(acc: &mut Self, a: &Self, b: &Self, s: f64) {
                if s == 1.0 {
                    *acc += a * b;
                } else if s == -1.0 {
                    *acc -= a * b;
                } else {
                    *acc += a * b * s;
                }
            }
            #[inline(always)]
            fn acc_scaled(acc: &mut Self, a: &Self, c: f64) {
                if c == 1.0 {
                    *acc += *a;
                } else if c == -1.0 {
                    *acc -= *a;
                } else {
                    *acc += *a * c;
                }
            }
            #[inline(always)]
            fn acc_const(acc: &mut Self, c: f64) {
                *acc += c;
            }
            #[inline(always)]
            fn acc_finish(acc: Self) -> Self {
                acc
            }
        }
    )*};
}

/// `RefArith` for the vector dual numbers, which also skips exact constant zeros.
///
/// num-dual stores a derivative part as `None` while it is structurally zero, but `0 · x` with
/// a constant zero gets dense zero parts from `x`, and every later product carries them. Spatial
/// algebra meets many such zeros (a planar model's rotations and twists have half their entries
/// zero), so `mul_r` returns a constant zero when either operand is one, and `add_r`/`sub_r`
/// return the other operand. The result is the same number, with `None` parts where num-dual
/// would have stored zeros. (One difference: a constant zero times a non-finite number is zero
/// here, not NaN. These types only serve Hessians, which Ipopt asks for only at points where the
/// `f64` constraint values were finite; a NaN there is reported with the offending row.)
///
/// Each type names its product (`mul_r`) and may add fused methods.
macro_rules! ref_arith_sparse {
    ($([$($g:tt)*] $t:ty { $($part:ident),* } mul: $mul:expr, fused { $($extra:item)* }),* $(,)?) => {$(
        #[allow(clippy::redundant_closure_call)]
        impl<$($g)*> RefArith for $t {
            const SPARSE: bool = true;
            #[inline(always)]
            fn is_zero_const(&self) -> bool {
                self.re == 0.0 $(&& self.$part == num_dual::Derivative::none())*
            }
            #[inline]
            fn mul_r(&self, o: &Self) -> Self {
                $mul(self, o)
            }
            #[inline]
            fn add_r(&self, o: &Self) -> Self {
                sum_skipping_zero(self, o, false)
            }
            #[inline]
            fn sub_r(&self, o: &Self) -> Self {
                sum_skipping_zero(self, o, true)
            }
            $($extra)*
        }
    )*};
}

/// `a + b` (or `a − b`), returning an operand alone when the other is a constant zero
/// (`0 − b` is computed).
#[inline]
fn sum_skipping_zero<T>(a: &T, b: &T, subtract: bool) -> T
where
    T: RefArith + Copy,
    for<'x> &'x T: std::ops::Add<&'x T, Output = T> + std::ops::Sub<&'x T, Output = T>,
{
    if b.is_zero_const() {
        *a
    } else if subtract {
        a - b
    } else if a.is_zero_const() {
        *b
    } else {
        a + b
    }
}

/// A product with constant zeros skipped (see `ref_arith_sparse`).
#[inline]
fn mul_skipping_zero<T>(a: &T, b: &T) -> T
where
    T: RefArith + Copy + From<f64>,
    for<'x> &'x T: std::ops::Mul<&'x T, Output = T>,
{
    if a.is_zero_const() || b.is_zero_const() {
        T::from(0.0)
    } else {
        a * b
    }
}

// The hyper-dual numbers of the Hessian passes sum their products in place. num-dual's
// `&a * &b` forms the ε₁ε₂ part from four temporaries (`a.ε₁ε₂ b`, `a.ε₁ ⊗ b.ε₂`,
// `b.ε₁ ⊗ a.ε₂`, `b.ε₁ε₂ a`), each an `Option` of an M×N matrix moved through every sum, and
// `a·b + c·d` does it twice more. For the 49-part numbers of the skeleton passes that data
// movement cost more than the arithmetic. `HdSum` adds every product term straight into one
// set of parts. Structural zeros are kept as num-dual keeps them (a part is stored once any
// term contributes to it) and constant zeros are skipped as for the other sparse types.
ref_arith_sparse!(
    [const N: usize] Dual2SVec64<N> { v1, v2 } mul: mul_skipping_zero, fused {
    type Acc = Self;
    #[inline(always)]
    fn acc_zero() -> Self {
        Self::from(0.0)
    }
    #[inline(always)]
    fn acc_mul(acc: &mut Self, a: &Self, b: &Self, s: f64) {
        if a.is_zero_const() || b.is_zero_const() {
            return;
        }
        let p = if s == 1.0 { a * b } else { a * b * s };
        *acc = sum_skipping_zero(acc, &p, false);
    }
    #[inline(always)]
    fn acc_scaled(acc: &mut Self, a: &Self, c: f64) {
        if a.is_zero_const() {
            return;
        }
        let t = if c == 1.0 { *a } else { *a * c };
        *acc = sum_skipping_zero(acc, &t, false);
    }
    #[inline(always)]
    fn acc_const(acc: &mut Self, c: f64) {
        *acc += c;
    }
    #[inline(always)]
    fn acc_finish(acc: Self) -> Self {
        acc
    }
    },
    [const M: usize, const N: usize] HyperDualSVec64<M, N> { eps1, eps2, eps1eps2 }
    mul: |a, b| {
        let mut s = HdSum::zero();
        s.add_product(a, b, 1.0);
        s.finish()
    },
    fused {
    #[inline]
    fn mul2_add(a: &Self, b: &Self, c: &Self, d: &Self) -> Self {
        let mut s = HdSum::zero();
        s.add_product(a, b, 1.0);
        s.add_product(c, d, 1.0);
        s.finish()
    }
    #[inline]
    fn mul2_sub(a: &Self, b: &Self, c: &Self, d: &Self) -> Self {
        let mut s = HdSum::zero();
        s.add_product(a, b, 1.0);
        s.add_product(c, d, -1.0);
        s.finish()
    }
    #[inline]
    fn dot3(a: [&Self; 3], b: [&Self; 3]) -> Self {
        let mut s = HdSum::zero();
        for (x, y) in a.into_iter().zip(b) {
            s.add_product(x, y, 1.0);
        }
        s.finish()
    }
    type Acc = HdSum<M, N>;
    #[inline(always)]
    fn acc_zero() -> HdSum<M, N> {
        HdSum::zero()
    }
    #[inline(always)]
    fn acc_mul(acc: &mut HdSum<M, N>, a: &Self, b: &Self, s: f64) {
        acc.add_product(a, b, s);
    }
    #[inline(always)]
    fn acc_scaled(acc: &mut HdSum<M, N>, a: &Self, c: f64) {
        acc.add_scaled(a, c);
    }
    #[inline(always)]
    fn acc_const(acc: &mut HdSum<M, N>, c: f64) {
        acc.re += c;
    }
    #[inline(always)]
    fn acc_finish(acc: HdSum<M, N>) -> Self {
        acc.finish()
    }
    },
);

/// A sum of hyper-dual products, its parts held as plain matrices (see the `RefArith` impl).
pub struct HdSum<const M: usize, const N: usize> {
    re: f64,
    e1: Option<SVector<f64, M>>,
    e2: Option<SMatrix<f64, 1, N>>,
    e12: Option<SMatrix<f64, M, N>>,
}

/// `acc += v`, storing the part at its first contribution.
#[inline(always)]
fn add_part<const R: usize, const C: usize>(
    acc: &mut Option<SMatrix<f64, R, C>>,
    v: SMatrix<f64, R, C>,
) {
    match acc {
        Some(a) => *a += v,
        None => *acc = Some(v),
    }
}

impl<const M: usize, const N: usize> HdSum<M, N> {
    #[inline(always)]
    fn zero() -> Self {
        Self {
            re: 0.0,
            e1: None,
            e2: None,
            e12: None,
        }
    }

    /// `self += s · x · y` (`s` = ±1).
    #[inline(always)]
    fn add_product(&mut self, x: &HyperDualSVec64<M, N>, y: &HyperDualSVec64<M, N>, s: f64) {
        if x.is_zero_const() || y.is_zero_const() {
            return;
        }
        let none1 = Derivative::none();
        let none2 = Derivative::none();
        let none12 = Derivative::none();
        let (xr, yr) = (s * x.re, s * y.re);
        self.re += xr * y.re;
        let x1 = (x.eps1 != none1).then(|| x.eps1.unwrap_generic(Const::<M>, U1));
        let y1 = (y.eps1 != none1).then(|| y.eps1.unwrap_generic(Const::<M>, U1));
        let x2 = (x.eps2 != none2).then(|| x.eps2.unwrap_generic(U1, Const::<N>));
        let y2 = (y.eps2 != none2).then(|| y.eps2.unwrap_generic(U1, Const::<N>));
        if let Some(v) = x1 {
            add_part(&mut self.e1, v * yr);
        }
        if let Some(v) = y1 {
            add_part(&mut self.e1, v * xr);
        }
        if let Some(v) = x2 {
            add_part(&mut self.e2, v * yr);
        }
        if let Some(v) = y2 {
            add_part(&mut self.e2, v * xr);
        }
        if x.eps1eps2 != none12 {
            add_part(
                &mut self.e12,
                x.eps1eps2.unwrap_generic(Const::<M>, Const::<N>) * yr,
            );
        }
        if y.eps1eps2 != none12 {
            add_part(
                &mut self.e12,
                y.eps1eps2.unwrap_generic(Const::<M>, Const::<N>) * xr,
            );
        }
        if let (Some(a), Some(b)) = (x1, y2) {
            add_part(&mut self.e12, (a * s) * b);
        }
        if let (Some(a), Some(b)) = (y1, x2) {
            add_part(&mut self.e12, (a * s) * b);
        }
    }

    /// `self += c · x`.
    #[inline(always)]
    fn add_scaled(&mut self, x: &HyperDualSVec64<M, N>, c: f64) {
        if x.is_zero_const() {
            return;
        }
        self.re += c * x.re;
        if x.eps1 != Derivative::none() {
            add_part(&mut self.e1, x.eps1.unwrap_generic(Const::<M>, U1) * c);
        }
        if x.eps2 != Derivative::none() {
            add_part(&mut self.e2, x.eps2.unwrap_generic(U1, Const::<N>) * c);
        }
        if x.eps1eps2 != Derivative::none() {
            add_part(
                &mut self.e12,
                x.eps1eps2.unwrap_generic(Const::<M>, Const::<N>) * c,
            );
        }
    }

    #[inline(always)]
    fn finish(self) -> HyperDualSVec64<M, N> {
        HyperDualSVec64::new(
            self.re,
            Derivative::new(self.e1),
            Derivative::new(self.e2),
            Derivative::new(self.e12),
        )
    }
}

ref_arith!(
    [] f64,
    [] Dual64,
    [] Dual2_64,
    [] HyperDual64,
    [const N: usize] DualSVec64<N>,
);

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, UnitQuaternion, Vector3};
    use num_dual::{first_derivative, second_derivative, Dual64, HyperDual64};

    fn rotated_norm<T: Real>(x: T) -> T {
        let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), x);
        let v = q * Vector3::new(T::c(1.0), T::c(2.0), T::c(0.5));
        let m = Matrix3::from_diagonal(&Vector3::new(x, T::c(1.0), T::c(1.0)));
        (m * v).norm()
    }

    /// [`Sum`] gives the plain sum for every scalar type.
    #[test]
    fn sums_equal_plain_arithmetic() {
        fn diff<T: Real>(a: T, b: T, c: T) -> T {
            let mut s = Sum::new();
            s.mul(&a, &b);
            s.sub_mul(&c, &a);
            s.scaled(&b, -1.5);
            s.add(&c);
            s.sub(&a);
            s.constant(2.0);
            s.finish() - (a * b - c * a - b * 1.5 + c - a + T::c(2.0))
        }
        assert!(diff(0.3, -1.2, 2.0).abs() < 1e-15);
        let x = num_dual::Dual2SVec64::<2>::from_re(0.4).derivative(0);
        let y = num_dual::Dual2SVec64::<2>::from_re(-0.9).derivative(1);
        let d = diff(x, y, x * y + 1.0);
        let v1 = d.v1.unwrap_generic(Const::<1>, Const::<2>);
        let v2 = d.v2.unwrap_generic(Const::<2>, Const::<2>);
        assert!(d.re.abs() + v1.abs().max() + v2.abs().max() < 1e-15, "{d}");
        let d = diff(
            Dual64::from(0.5).derivative(),
            Dual64::from(1.5),
            Dual64::from(-0.5),
        );
        assert!(d.re.abs() + d.eps.abs() < 1e-15, "{d}");
    }

    #[test]
    fn duals_are_real() {
        let x = 0.3;
        let (f, df) = first_derivative(rotated_norm::<Dual64>, x);
        assert!((f - rotated_norm(x)).abs() < 1e-15);
        let h = 1e-6;
        let fd = (rotated_norm(x + h) - rotated_norm(x - h)) / (2.0 * h);
        assert!((df - fd).abs() < 1e-8, "{df} vs {fd}");
        let (_, _, d2) = second_derivative(rotated_norm::<num_dual::Dual2_64>, x);
        let _ = HyperDual64::from(1.0);
        let fd2 = (rotated_norm(x + 1e-4) - 2.0 * rotated_norm(x) + rotated_norm(x - 1e-4)) / 1e-8;
        assert!((d2 - fd2).abs() < 1e-4, "{d2} vs {fd2}");
    }

    /// The structural-zero shortcuts give the same numbers as num-dual's own operators; a
    /// zero value with derivative parts is not mistaken for a constant zero.
    #[test]
    fn sparse_ref_arith_matches_plain_operators() {
        use nalgebra::{Const, SMatrix};
        use num_dual::{Derivative, HyperDualSVec64};
        type H = HyperDualSVec64<2, 2>;
        let var = |re: f64, i: usize, j: usize| {
            let mut e1 = SMatrix::<f64, 2, 1>::zeros();
            let mut e2 = SMatrix::<f64, 1, 2>::zeros();
            e1[i] = 1.0;
            e2[j] = 0.5;
            H::new(
                re,
                Derivative::some(e1),
                Derivative::some(e2),
                Derivative::some(SMatrix::<f64, 2, 2>::new(0.0, 0.3, -0.2, 0.0)),
            )
        };
        let dense = |x: &H| {
            let mut v = vec![x.re];
            v.extend(x.eps1.unwrap_generic(Const::<2>, Const::<1>).iter());
            v.extend(x.eps2.unwrap_generic(Const::<1>, Const::<2>).iter());
            v.extend(x.eps1eps2.unwrap_generic(Const::<2>, Const::<2>).iter());
            v
        };
        let cases = [
            H::from_re(0.0),
            H::from_re(1.5),
            var(0.0, 0, 1),
            var(-0.7, 1, 0),
        ];
        for a in &cases {
            assert_eq!(a.is_zero_const(), std::ptr::eq(a, &cases[0]));
            for b in &cases {
                assert_eq!(dense(&a.mul_r(b)), dense(&(a * b)));
                assert_eq!(dense(&a.add_r(b)), dense(&(a + b)));
                assert_eq!(dense(&a.sub_r(b)), dense(&(a - b)));
                // The fused sums: same parts, and the same structural zeros.
                for c in &cases {
                    let close = |x: &H, y: &H| {
                        let (dx, dy) = (dense(x), dense(y));
                        assert_eq!(dx.len(), dy.len());
                        for (u, v) in dx.iter().zip(&dy) {
                            assert!((u - v).abs() <= 1e-15 * (1.0 + v.abs()), "{x} vs {y}");
                        }
                    };
                    close(&H::mul2_add(a, b, c, a), &(a * b + c * a));
                    close(&H::mul2_sub(a, b, c, a), &(a * b - c * a));
                    close(&H::dot3([a, b, c], [c, a, b]), &(a * c + b * a + c * b));
                    let mut acc = Sum::new();
                    acc.mul(a, b);
                    acc.sub_mul(c, a);
                    acc.scaled(b, 2.5);
                    acc.scaled(c, 0.0);
                    acc.sub(c);
                    acc.constant(0.75);
                    let plain = a * b - c * a + *b * 2.5 - *c + 0.75;
                    close(&acc.finish(), &plain);
                    let parts = |x: &H| {
                        [
                            x.eps1 == Derivative::none(),
                            x.eps2 == Derivative::none(),
                            x.eps1eps2 == Derivative::none(),
                        ]
                    };
                    if !a.is_zero_const() && !b.is_zero_const() {
                        assert_eq!(parts(&a.mul_r(b)), parts(&(a * b)));
                    }
                }
            }
        }
    }
}
