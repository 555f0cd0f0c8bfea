//! Scalar functions of one variable, as used by OpenSim custom joints (`SpatialTransform`
//! axes) and moving path points.
//!
//! Every variant is evaluated generically over [`Real`], so dual numbers give exact
//! derivatives; [`Function::eval_d2`] returns value, first and second derivative analytically
//! (used by the skeleton for motion subspaces of custom joints).
//!
//! * `Spline` reproduces OpenSim's `SimmSpline`: the Forsythe–Malcolm–Moler cubic spline whose
//!   end conditions match the third derivative to divided differences of the first/last four
//!   knots (n ≥ 4); n = 3 uses zero right-hand sides at the ends; n = 2 is a straight line.
//!   Outside `[x₀, x_{n-1}]` it extrapolates linearly with the end slopes `b₀`, `b_{n-1}`.
//! * `Polynomial` takes coefficients highest power first, as OpenSim's `PolynomialFunction`.
//! * `PiecewiseLinear` interpolates linearly and extrapolates with the end-segment slopes
//!   (OpenSim `PiecewiseLinearFunction`).

use crate::scalar::Real;
use thiserror::Error;

/// Invalid function data.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum FunctionError {
    /// `x` and `y` have different lengths.
    #[error("{kind}: x has {nx} values but y has {ny}")]
    LengthMismatch {
        /// Function kind.
        kind: &'static str,
        /// Number of x values.
        nx: usize,
        /// Number of y values.
        ny: usize,
    },
    /// Too few knots.
    #[error("{kind}: needs at least {min} points, got {n}")]
    TooFewPoints {
        /// Function kind.
        kind: &'static str,
        /// Minimum count.
        min: usize,
        /// Given count.
        n: usize,
    },
    /// Knots not strictly increasing.
    #[error("{kind}: x must be strictly increasing (x[{index}] = {value} is not above the previous knot)")]
    NotIncreasing {
        /// Function kind.
        kind: &'static str,
        /// Offending index.
        index: usize,
        /// Offending value.
        value: f64,
    },
    /// Non-finite input.
    #[error("{kind}: non-finite value in the data")]
    NonFinite {
        /// Function kind.
        kind: &'static str,
    },
    /// Polynomial without coefficients.
    #[error("polynomial: needs at least one coefficient")]
    EmptyPolynomial,
}

/// Cubic spline with precomputed piece coefficients:
/// `y(x) = y_k + b_k·dx + c_k·dx² + d_k·dx³`, `dx = x − x_k` on `[x_k, x_{k+1}]`.
#[derive(Debug, Clone, PartialEq)]
pub struct SimmSpline {
    x: Vec<f64>,
    y: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    d: Vec<f64>,
}

/// Piecewise linear interpolant with linear extrapolation.
#[derive(Debug, Clone, PartialEq)]
pub struct PiecewiseLinear {
    x: Vec<f64>,
    y: Vec<f64>,
    slope: Vec<f64>,
}

/// A scalar function of one variable.
#[derive(Debug, Clone, PartialEq)]
pub enum Function {
    /// `f(x) = c`.
    Constant(f64),
    /// `f(x) = slope·x + intercept`.
    Linear {
        /// Slope.
        slope: f64,
        /// Value at zero.
        intercept: f64,
    },
    /// OpenSim `SimmSpline` (see module docs).
    Spline(SimmSpline),
    /// Polynomial, coefficients highest power first: `[a, b, c]` is `a·x² + b·x + c`.
    Polynomial(Vec<f64>),
    /// `f(x) = scale · inner(x)` (OpenSim `MultiplierFunction`).
    Multiplier {
        /// Inner function.
        f: Box<Function>,
        /// Scale factor.
        scale: f64,
    },
    /// Piecewise linear interpolation.
    PiecewiseLinear(PiecewiseLinear),
}

fn check_xy(kind: &'static str, x: &[f64], y: &[f64], min: usize) -> Result<(), FunctionError> {
    if x.len() != y.len() {
        return Err(FunctionError::LengthMismatch {
            kind,
            nx: x.len(),
            ny: y.len(),
        });
    }
    if x.len() < min {
        return Err(FunctionError::TooFewPoints {
            kind,
            min,
            n: x.len(),
        });
    }
    if x.iter().chain(y).any(|v| !v.is_finite()) {
        return Err(FunctionError::NonFinite { kind });
    }
    for i in 1..x.len() {
        if x[i] <= x[i - 1] {
            return Err(FunctionError::NotIncreasing {
                kind,
                index: i,
                value: x[i],
            });
        }
    }
    Ok(())
}

impl SimmSpline {
    /// Build from knots (strictly increasing `x`, at least 2 points).
    pub fn new(x: &[f64], y: &[f64]) -> Result<Self, FunctionError> {
        check_xy("spline", x, y, 2)?;
        let (b, c, d) = fmm_coefficients(x, y);
        Ok(Self {
            x: x.to_vec(),
            y: y.to_vec(),
            b,
            c,
            d,
        })
    }

    /// Knot abscissae.
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// Knot ordinates.
    pub fn y(&self) -> &[f64] {
        &self.y
    }

    /// Value, first and second derivative at `x`.
    pub fn eval_d2<T: Real>(&self, x: T) -> (T, T, T) {
        let n = self.x.len();
        let xr = x.re();
        if xr < self.x[0] || xr > self.x[n - 1] {
            let k = if xr < self.x[0] { 0 } else { n - 1 };
            let dx = x - T::c(self.x[k]);
            return (T::c(self.y[k]) + dx * self.b[k], T::c(self.b[k]), T::zero());
        }
        let k = piece(&self.x, xr);
        let dx = x - T::c(self.x[k]);
        let (b, c, d) = (T::c(self.b[k]), T::c(self.c[k]), T::c(self.d[k]));
        let v = T::c(self.y[k]) + dx * (b + dx * (c + dx * d));
        let d1 = b + dx * (c * 2.0 + dx * d * 3.0);
        let d2 = c * 2.0 + dx * d * 6.0;
        (v, d1, d2)
    }
}

/// Index `k` of the piece `[x_k, x_{k+1}]` containing `xr` (clamped to valid pieces).
fn piece(x: &[f64], xr: f64) -> usize {
    let n = x.len();
    let k = x.partition_point(|&xi| xi <= xr);
    k.saturating_sub(1).min(n - 2)
}

/// Forsythe–Malcolm–Moler spline coefficients with OpenSim `SimmSpline` end conditions.
/// Returns `(b, c, d)`, each of length n.
fn fmm_coefficients(x: &[f64], y: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = x.len();
    const TINY: f64 = 1e-7;
    let h = |i: usize| (x[i + 1] - x[i]).max(TINY);
    if n == 2 {
        let s = (y[1] - y[0]) / h(0);
        return (vec![s; 2], vec![0.0; 2], vec![0.0; 2]);
    }
    let (mut diag, mut rhs, mut off) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    // Tridiagonal system for σ_i (second derivative / 6): off-diagonal h_i, diagonal
    // 2(h_{i-1}+h_i), right-hand side Δ_i − Δ_{i-1} with Δ_i = divided differences.
    off[0] = h(0);
    rhs[1] = (y[1] - y[0]) / off[0];
    for i in 1..n - 1 {
        off[i] = h(i);
        diag[i] = 2.0 * (off[i - 1] + off[i]);
        rhs[i + 1] = (y[i + 1] - y[i]) / off[i];
        rhs[i] = rhs[i + 1] - rhs[i];
    }
    diag[0] = -off[0];
    diag[n - 1] = -off[n - 2];
    rhs[0] = 0.0;
    rhs[n - 1] = 0.0;
    if n > 3 {
        // Third derivative at the ends from divided differences of the outer four knots.
        let sp = |a: usize, b: usize| (x[a] - x[b]).max(TINY);
        let r0 = rhs[2] / sp(3, 1) - rhs[1] / sp(2, 0);
        let rn = rhs[n - 2] / sp(n - 1, n - 3) - rhs[n - 3] / sp(n - 2, n - 4);
        rhs[0] = r0 * off[0] * off[0] / sp(3, 0);
        rhs[n - 1] = -rn * off[n - 2] * off[n - 2] / sp(n - 1, n - 4);
    }
    for i in 1..n {
        let t = off[i - 1] / diag[i - 1];
        diag[i] -= t * off[i - 1];
        rhs[i] -= t * rhs[i - 1];
    }
    let mut sigma = rhs;
    sigma[n - 1] /= diag[n - 1];
    for i in (0..n - 1).rev() {
        sigma[i] = (sigma[i] - off[i] * sigma[i + 1]) / diag[i];
    }
    let (mut b, mut d) = (vec![0.0; n], vec![0.0; n]);
    b[n - 1] =
        (y[n - 1] - y[n - 2]) / off[n - 2] + off[n - 2] * (sigma[n - 2] + 2.0 * sigma[n - 1]);
    for i in 0..n - 1 {
        b[i] = (y[i + 1] - y[i]) / off[i] - off[i] * (sigma[i + 1] + 2.0 * sigma[i]);
        d[i] = (sigma[i + 1] - sigma[i]) / off[i];
    }
    d[n - 1] = d[n - 2];
    let c = sigma.iter().map(|s| 3.0 * s).collect();
    (b, c, d)
}

impl PiecewiseLinear {
    /// Build from knots (strictly increasing `x`, at least 2 points).
    pub fn new(x: &[f64], y: &[f64]) -> Result<Self, FunctionError> {
        check_xy("piecewise linear", x, y, 2)?;
        let slope = (0..x.len() - 1)
            .map(|i| (y[i + 1] - y[i]) / (x[i + 1] - x[i]))
            .collect();
        Ok(Self {
            x: x.to_vec(),
            y: y.to_vec(),
            slope,
        })
    }

    /// Knot abscissae.
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// Knot ordinates.
    pub fn y(&self) -> &[f64] {
        &self.y
    }

    fn eval_d2<T: Real>(&self, x: T) -> (T, T, T) {
        let k = piece(&self.x, x.re());
        let s = self.slope[k];
        (
            T::c(self.y[k]) + (x - T::c(self.x[k])) * s,
            T::c(s),
            T::zero(),
        )
    }
}

impl Function {
    /// Spline through the knots (OpenSim `SimmSpline`).
    pub fn spline(x: &[f64], y: &[f64]) -> Result<Self, FunctionError> {
        SimmSpline::new(x, y).map(Function::Spline)
    }

    /// Piecewise linear through the knots.
    pub fn piecewise_linear(x: &[f64], y: &[f64]) -> Result<Self, FunctionError> {
        PiecewiseLinear::new(x, y).map(Function::PiecewiseLinear)
    }

    /// Polynomial with coefficients highest power first (OpenSim order).
    pub fn polynomial(coefficients: &[f64]) -> Result<Self, FunctionError> {
        if coefficients.is_empty() {
            return Err(FunctionError::EmptyPolynomial);
        }
        if coefficients.iter().any(|c| !c.is_finite()) {
            return Err(FunctionError::NonFinite { kind: "polynomial" });
        }
        Ok(Function::Polynomial(coefficients.to_vec()))
    }

    /// `scale · f(x)`.
    pub fn multiplier(f: Function, scale: f64) -> Self {
        Function::Multiplier {
            f: Box::new(f),
            scale,
        }
    }

    /// Identity `f(x) = x`.
    pub fn identity() -> Self {
        Function::Linear {
            slope: 1.0,
            intercept: 0.0,
        }
    }

    /// Value at `x` (exact derivatives when `T` is a dual number).
    pub fn eval<T: Real>(&self, x: T) -> T {
        self.eval_d2(x).0
    }

    /// Value, first and second derivative with respect to `x`.
    pub fn eval_d2<T: Real>(&self, x: T) -> (T, T, T) {
        match self {
            Function::Constant(c) => (T::c(*c), T::zero(), T::zero()),
            Function::Linear { slope, intercept } => {
                (x * *slope + *intercept, T::c(*slope), T::zero())
            }
            Function::Spline(s) => s.eval_d2(x),
            Function::Polynomial(a) => horner_d2(a, x),
            Function::Multiplier { f, scale } => {
                let (v, d1, d2) = f.eval_d2(x);
                (v * *scale, d1 * *scale, d2 * *scale)
            }
            Function::PiecewiseLinear(p) => p.eval_d2(x),
        }
    }

    /// True if the function is constant (its derivative is identically zero).
    pub fn is_constant(&self) -> bool {
        match self {
            Function::Constant(_) => true,
            Function::Linear { slope, .. } => *slope == 0.0,
            Function::Polynomial(a) => a.len() <= 1,
            Function::Multiplier { f, scale } => *scale == 0.0 || f.is_constant(),
            _ => false,
        }
    }
}

/// Horner's scheme with first and second derivatives.
fn horner_d2<T: Real>(a: &[f64], x: T) -> (T, T, T) {
    let (mut p, mut dp, mut ddp) = (T::zero(), T::zero(), T::zero());
    for &ak in a {
        ddp = ddp * x + dp * 2.0;
        dp = dp * x + p;
        p = p * x + ak;
    }
    (p, dp, ddp)
}

#[cfg(test)]
mod tests;
