//! Spatial (6D) algebra in body coordinates.
//!
//! Motion vectors (twists, spatial accelerations) are `[ω; v]`: angular part first, then the
//! linear velocity of the frame origin, both expressed in the frame. Force vectors (wrenches) are
//! `[n; f]`: moment about the frame origin, then force. A [`Pose`] `(R, p)` of frame B in frame
//! A maps coordinates `x_A = R·x_B + p`. Spatial inertia about the frame origin of a body with
//! mass `m`, centre of mass `c` and rotational inertia `I_c` about the centre of mass is
//! (seed eq 2.7) `[[I_c + m[c]×[c]×ᵀ, m[c]×], [m[c]×ᵀ, m·1]]`.

use crate::scalar::{Real, Sum};
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// Rigid transform: pose of a frame B in a frame A, `x_A = r·x_B + p`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose<T: Real> {
    /// Rotation matrix (columns are B's axes in A).
    pub r: Matrix3<T>,
    /// Position of B's origin in A.
    pub p: Vector3<T>,
}

impl<T: Real> Pose<T> {
    /// Identity transform.
    pub fn identity() -> Self {
        Self {
            r: Matrix3::identity(),
            p: Vector3::zeros(),
        }
    }

    /// Lift an `f64` pose.
    pub fn from_f64(r: &Matrix3<f64>, p: &Vector3<f64>) -> Self {
        Self {
            r: r.map(T::c),
            p: p.map(T::c),
        }
    }

    /// Composition `self ∘ other` (pose of C in A from B in A and C in B).
    #[inline]
    pub fn compose(&self, other: &Pose<T>) -> Pose<T> {
        let mut out = *self;
        compose_into(&mut out, self, other);
        out
    }

    /// Inverse transform.
    #[inline]
    pub fn inverse(&self) -> Pose<T> {
        let rt = self.r.transpose();
        Pose {
            p: -mat3_vec(&rt, &self.p),
            r: rt,
        }
    }

    /// Map a point from B to A.
    #[inline]
    pub fn apply(&self, x: &Vector3<T>) -> Vector3<T> {
        mat3_vec(&self.r, x) + self.p
    }

    /// Map a constant point from B to A.
    #[inline]
    pub fn apply_f64(&self, x: &Vector3<f64>) -> Vector3<T> {
        let r = &self.r;
        Vector3::from_fn(|i, _| {
            dot3f([&r[(i, 0)], &r[(i, 1)], &r[(i, 2)]], [x[0], x[1], x[2]]).add_r(&self.p[i])
        })
    }

    /// Motion vector from B coordinates to A coordinates.
    #[inline]
    pub fn motion_to_parent(&self, m: &Vector6<T>) -> Vector6<T> {
        let r = &self.r;
        let w: [T; 3] = std::array::from_fn(|i| {
            T::dot3([&r[(i, 0)], &r[(i, 1)], &r[(i, 2)]], [&m[0], &m[1], &m[2]])
        });
        Vector6::from_fn(|c, _| {
            if c < 3 {
                return w[c];
            }
            let k = c - 3;
            let mut s = Sum::new();
            for j in 0..3 {
                s.mul(&r[(k, j)], &m[3 + j]);
            }
            s.mul(&self.p[(k + 1) % 3], &w[(k + 2) % 3]);
            s.sub_mul(&self.p[(k + 2) % 3], &w[(k + 1) % 3]);
            s.finish()
        })
    }

    /// `p × x` with `x` the three entries of `m` from `k` on: the cross term that
    /// [`Self::motion_to_child_into`] (`k = 0`) and [`Self::force_to_child_sub`] (`k = 3`) take.
    #[inline]
    pub fn p_cross(&self, m: &Vector6<T>, k: usize) -> [T; 3] {
        cross_p6(&self.p, m, k)
    }

    /// `s + (motion_to_child(m))_c`, with `pw = p × m_ang` ([`Self::p_cross`] at 0).
    #[inline(always)]
    pub fn motion_to_child_into(&self, m: &Vector6<T>, pw: &[T; 3], c: usize, s: &mut Sum<T>) {
        let r = &self.r;
        if c < 3 {
            for j in 0..3 {
                s.mul(&r[(j, c)], &m[j]);
            }
        } else {
            for j in 0..3 {
                s.mul(&r[(j, c - 3)], &m[3 + j]);
                s.sub_mul(&r[(j, c - 3)], &pw[j]);
            }
        }
    }

    /// Motion vector from A coordinates to B coordinates.
    #[inline]
    pub fn motion_to_child(&self, m: &Vector6<T>) -> Vector6<T> {
        let pw = self.p_cross(m, 0);
        sums6(|c, s| self.motion_to_child_into(m, &pw, c, s))
    }

    /// `R f_lin`, the linear half of [`Self::force_to_parent`] (input of
    /// [`Self::force_to_parent_into`]).
    #[inline]
    pub fn rot_lin(&self, f: &Vector6<T>) -> [T; 3] {
        let r = &self.r;
        let e = |i: usize| T::dot3([&r[(i, 0)], &r[(i, 1)], &r[(i, 2)]], [&f[3], &f[4], &f[5]]);
        [e(0), e(1), e(2)]
    }

    /// `s + (force_to_parent(f))_c`, with `fl = R f_lin` ([`Self::rot_lin`]).
    #[inline(always)]
    pub fn force_to_parent_into(&self, f: &Vector6<T>, fl: &[T; 3], c: usize, s: &mut Sum<T>) {
        if c < 3 {
            let r = &self.r;
            for j in 0..3 {
                s.mul(&r[(c, j)], &f[j]);
            }
            s.mul(&self.p[(c + 1) % 3], &fl[(c + 2) % 3]);
            s.sub_mul(&self.p[(c + 2) % 3], &fl[(c + 1) % 3]);
        } else {
            s.add(&fl[c - 3]);
        }
    }

    /// Force vector from B coordinates to A coordinates.
    #[inline]
    pub fn force_to_parent(&self, f: &Vector6<T>) -> Vector6<T> {
        let fl = self.rot_lin(f);
        sums6(|c, s| self.force_to_parent_into(f, &fl, c, s))
    }

    /// `s − (force_to_child(f))_c`, with `pf = p × f_lin` ([`Self::p_cross`] at 3).
    #[inline(always)]
    pub fn force_to_child_sub(&self, f: &Vector6<T>, pf: &[T; 3], c: usize, s: &mut Sum<T>) {
        let r = &self.r;
        if c < 3 {
            for j in 0..3 {
                s.sub_mul(&r[(j, c)], &f[j]);
                s.mul(&r[(j, c)], &pf[j]);
            }
        } else {
            for j in 0..3 {
                s.sub_mul(&r[(j, c - 3)], &f[3 + j]);
            }
        }
    }

    /// Force vector from A coordinates to B coordinates.
    #[inline]
    pub fn force_to_child(&self, f: &Vector6<T>) -> Vector6<T> {
        let pf = self.p_cross(f, 3);
        sums6(|c, s| self.force_to_child_sub(f, &pf, c, s)).map(|x| -x)
    }

    /// 6×6 force transform B → A, `[[R, [p]×R], [0, R]]` (its transpose maps motion A → B).
    pub fn force_matrix(&self) -> Matrix6<T> {
        let mut x = Matrix6::zeros();
        let pr = skew(&self.p) * self.r;
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.r);
        x.fixed_view_mut::<3, 3>(0, 3).copy_from(&pr);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.r);
        x
    }
}

impl Pose<f64> {
    /// [`Pose::motion_to_parent`] of a motion vector of any scalar (products with `f64`):
    /// `[R ω; R v + [p]× R ω]`, each entry one sum over `m`.
    #[inline]
    pub fn motion_to_parent_of<T: Real>(&self, m: &Vector6<T>) -> Vector6<T> {
        let a = &self.r;
        let pr = skew(&self.p) * a;
        Vector6::from_fn(|i, _| {
            let mut s = Sum::new();
            if i < 3 {
                for j in 0..3 {
                    s.scaled(&m[j], a[(i, j)]);
                }
            } else {
                for j in 0..3 {
                    s.scaled(&m[3 + j], a[(i - 3, j)]);
                    s.scaled(&m[j], pr[(i - 3, j)]);
                }
            }
            s.finish()
        })
    }
}

/// `out = a ∘ b` ([`Pose::compose`]) written entry by entry into `out`, so no temporary pose of
/// wide duals is moved.
#[inline]
pub fn compose_into<T: Real>(out: &mut Pose<T>, a: &Pose<T>, b: &Pose<T>) {
    for i in 0..3 {
        let row = [&a.r[(i, 0)], &a.r[(i, 1)], &a.r[(i, 2)]];
        for j in 0..3 {
            out.r[(i, j)] = T::dot3(row, [&b.r[(0, j)], &b.r[(1, j)], &b.r[(2, j)]]);
        }
        let mut s = Sum::new();
        for (rk, pk) in row.into_iter().zip(b.p.iter()) {
            s.mul(rk, pk);
        }
        s.add(&a.p[i]);
        out.p[i] = s.finish();
    }
}

/// `out = a ∘ x ∘ b` for constant poses `a`, `b` (the joint frames around a joint transform),
/// written entry by entry into `out`: `R = R_a R_x R_b` and `p = R_a (R_x p_b + p_x) + p_a`,
/// each entry one sum over the entries of `x` with `f64` coefficients (zero ones skipped).
#[inline]
pub fn sandwich_into<T: Real>(out: &mut Pose<T>, a: &Pose<f64>, x: &Pose<T>, b: &Pose<f64>) {
    for i in 0..3 {
        for j in 0..3 {
            let mut s = Sum::new();
            for k in 0..3 {
                if a.r[(i, k)] == 0.0 {
                    continue;
                }
                for l in 0..3 {
                    s.scaled(&x.r[(k, l)], a.r[(i, k)] * b.r[(l, j)]);
                }
            }
            out.r[(i, j)] = s.finish();
        }
        let mut s = Sum::new();
        for k in 0..3 {
            if a.r[(i, k)] == 0.0 {
                continue;
            }
            for l in 0..3 {
                s.scaled(&x.r[(k, l)], a.r[(i, k)] * b.p[l]);
            }
            s.scaled(&x.p[k], a.r[(i, k)]);
        }
        s.constant(a.p[i]);
        out.p[i] = s.finish();
    }
}

/// `Aᵀ x` for a constant `x`.
#[inline]
pub fn mat3_tr_vecf<T: Real>(a: &Matrix3<T>, x: &Vector3<f64>) -> Vector3<T> {
    Vector3::from_fn(|i, _| dot3f([&a[(0, i)], &a[(1, i)], &a[(2, i)]], [x[0], x[1], x[2]]))
}

/// `x t` for a constant `x`: zero entries stay exact constants.
#[inline]
pub fn scalef3<T: Real>(x: &Vector3<f64>, t: T) -> Vector3<T> {
    Vector3::from_fn(|i, _| {
        if T::SPARSE && x[i] == 0.0 {
            T::zero()
        } else {
            t * x[i]
        }
    })
}

/// `Σ_k c_k x_k` with constant coefficients: zero coefficients are skipped (so structurally
/// zero entries of rotations and offsets cost nothing).
#[inline]
pub fn dot3f<T: Real>(x: [&T; 3], c: [f64; 3]) -> T {
    if !T::SPARSE {
        return *x[0] * c[0] + *x[1] * c[1] + *x[2] * c[2];
    }
    let mut s = Sum::new();
    for (xk, &ck) in x.into_iter().zip(&c) {
        s.scaled(xk, ck);
    }
    s.finish()
}

/// `p × w` with a constant `p`.
#[inline]
pub fn crossf<T: Real>(p: &Vector3<f64>, w: &Vector3<T>) -> Vector3<T> {
    let w = [&w[0], &w[1], &w[2]];
    Vector3::new(
        dot3f(w, [0.0, -p[2], p[1]]),
        dot3f(w, [p[2], 0.0, -p[0]]),
        dot3f(w, [-p[1], p[0], 0.0]),
    )
}

/// `a·b` for 3×3 matrices, written out (nalgebra's generic product loops are slow for wide
/// dual numbers).
#[inline]
pub fn mat3_mul<T: Real>(a: &Matrix3<T>, b: &Matrix3<T>) -> Matrix3<T> {
    Matrix3::from_fn(|i, j| {
        T::dot3(
            [&a[(i, 0)], &a[(i, 1)], &a[(i, 2)]],
            [&b[(0, j)], &b[(1, j)], &b[(2, j)]],
        )
    })
}

/// `a·x` for a 3×3 matrix, written out.
#[inline]
pub fn mat3_vec<T: Real>(a: &Matrix3<T>, x: &Vector3<T>) -> Vector3<T> {
    Vector3::from_fn(|i, _| T::dot3([&a[(i, 0)], &a[(i, 1)], &a[(i, 2)]], [&x[0], &x[1], &x[2]]))
}

/// `a × b` on borrowed entries (nalgebra's `cross` copies each operand it reads).
#[inline]
pub fn cross3<T: Real>(a: &Vector3<T>, b: &Vector3<T>) -> Vector3<T> {
    Vector3::new(
        T::mul2_sub(&a[1], &b[2], &a[2], &b[1]),
        T::mul2_sub(&a[2], &b[0], &a[0], &b[2]),
        T::mul2_sub(&a[0], &b[1], &a[1], &b[0]),
    )
}

/// `aᵀ·x` for a 3×3 matrix, written out.
#[inline]
pub fn mat3_tr_vec<T: Real>(a: &Matrix3<T>, x: &Vector3<T>) -> Vector3<T> {
    Vector3::from_fn(|i, _| T::dot3([&a[(0, i)], &a[(1, i)], &a[(2, i)]], [&x[0], &x[1], &x[2]]))
}

/// `v·t` for a 3-vector, written out (avoids nalgebra's generic scaling loop for wide duals).
#[inline]
pub fn scale3<T: Real>(v: &Vector3<T>, t: T) -> Vector3<T> {
    Vector3::from_fn(|i, _| v[i].mul_r(&t))
}

/// `aᵀ b` on borrowed entries.
#[inline]
pub fn dot6<T: Real>(a: &Vector6<T>, b: &Vector6<T>) -> T {
    let mut s = Sum::new();
    for i in 0..6 {
        s.mul(&a[i], &b[i]);
    }
    s.finish()
}

/// Angular (first) half of a spatial vector.
#[inline]
pub fn ang<T: Real>(m: &Vector6<T>) -> Vector3<T> {
    Vector3::new(m[0], m[1], m[2])
}

/// Linear (second) half of a spatial vector.
#[inline]
pub fn lin<T: Real>(m: &Vector6<T>) -> Vector3<T> {
    Vector3::new(m[3], m[4], m[5])
}

/// Stack two 3-vectors into a spatial vector.
#[inline]
pub fn join<T: Real>(a: &Vector3<T>, b: &Vector3<T>) -> Vector6<T> {
    Vector6::new(a[0], a[1], a[2], b[0], b[1], b[2])
}

/// Cross-product matrix `[a]×`.
#[inline]
pub fn skew<T: Real>(a: &Vector3<T>) -> Matrix3<T> {
    let z = T::zero();
    Matrix3::new(z, -a[2], a[1], a[2], z, -a[0], -a[1], a[0], z)
}

/// The spatial vector whose entry `c` is the [`Sum`] that `entry(c, ·)` builds.
#[inline(always)]
fn sums6<T: Real>(entry: impl Fn(usize, &mut Sum<T>)) -> Vector6<T> {
    Vector6::from_fn(|c, _| {
        let mut s = Sum::new();
        entry(c, &mut s);
        s.finish()
    })
}

/// `p × x` with `x` the three entries of `m` from `k` on.
#[inline]
fn cross_p6<T: Real>(p: &Vector3<T>, m: &Vector6<T>, k: usize) -> [T; 3] {
    // An array literal, not `array::from_fn`, which builds the array aside and copies it out.
    let e = |i: usize| {
        let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
        T::mul2_sub(&p[i1], &m[k + i2], &p[i2], &m[k + i1])
    };
    [e(0), e(1), e(2)]
}

/// `s + (x × y)_i` for `x` the entries of `m` from `k` on and `y` those of `n` from `l` on.
#[inline(always)]
fn cross_into<T: Real>(
    m: &Vector6<T>,
    k: usize,
    n: &Vector6<T>,
    l: usize,
    i: usize,
    s: &mut Sum<T>,
) {
    let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
    s.mul(&m[k + i1], &n[l + i2]);
    s.sub_mul(&m[k + i2], &n[l + i1]);
}

/// `s + (m × n)_c`: entry `c` of the motion cross product.
#[inline(always)]
pub fn cross_motion_into<T: Real>(m: &Vector6<T>, n: &Vector6<T>, c: usize, s: &mut Sum<T>) {
    if c < 3 {
        cross_into(m, 0, n, 0, c, s);
    } else {
        cross_into(m, 0, n, 3, c - 3, s);
        cross_into(m, 3, n, 0, c - 3, s);
    }
}

/// `s + (m ×* f)_c`: entry `c` of the force cross product.
#[inline(always)]
pub fn cross_force_into<T: Real>(m: &Vector6<T>, f: &Vector6<T>, c: usize, s: &mut Sum<T>) {
    if c < 3 {
        cross_into(m, 0, f, 0, c, s);
        cross_into(m, 3, f, 3, c, s);
    } else {
        cross_into(m, 0, f, 3, c - 3, s);
    }
}

/// Motion cross product `m × n` (spatial acceleration of a moving motion vector).
#[inline]
pub fn cross_motion<T: Real>(m: &Vector6<T>, n: &Vector6<T>) -> Vector6<T> {
    sums6(|c, s| cross_motion_into(m, n, c, s))
}

/// Force cross product `m ×* f`.
#[inline]
pub fn cross_force<T: Real>(m: &Vector6<T>, f: &Vector6<T>) -> Vector6<T> {
    sums6(|c, s| cross_force_into(m, f, c, s))
}

/// Spatial inertia about the body origin (seed eq 2.7) from mass, COM and inertia about the COM.
pub fn spatial_inertia(mass: f64, com: &Vector3<f64>, i_com: &Matrix3<f64>) -> Matrix6<f64> {
    let c = skew(com);
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(i_com + c * c.transpose() * mass));
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(&(c * mass));
    m.fixed_view_mut::<3, 3>(3, 0)
        .copy_from(&(c.transpose() * mass));
    m.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(Matrix3::identity() * mass));
    m
}

/// Spatial inertia about a frame origin in block form: mass `m`, first moment `h = m·c` and
/// rotational inertia `i` about the origin (seed eq 2.7: `[[i, [h]×], [[h]×ᵀ, m·1]]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialInertia<T: Real> {
    /// Mass (kg).
    pub m: T,
    /// First mass moment `m·c` (kg·m).
    pub h: Vector3<T>,
    /// Rotational inertia about the frame origin (kg·m²).
    pub i: Matrix3<T>,
}

impl<T: Real> SpatialInertia<T> {
    /// From mass, COM and inertia about the COM.
    pub fn from_body(mass: f64, com: &Vector3<f64>, i_com: &Matrix3<f64>) -> Self {
        let c = skew(com);
        let i_o = i_com + c * c.transpose() * mass;
        Self {
            m: T::c(mass),
            h: (com * mass).map(T::c),
            i: i_o.map(T::c),
        }
    }

    /// Momentum-like product `I·m` of a motion vector: `[i ω + h × v; m v − h × ω]`.
    #[inline]
    pub fn mul(&self, mv: &Vector6<T>) -> Vector6<T> {
        sums6(|c, s| self.mul_into(mv, c, s))
    }

    /// `s + (I m)_c` for this inertia (generic entries).
    #[inline(always)]
    pub fn mul_into(&self, mv: &Vector6<T>, c: usize, s: &mut Sum<T>) {
        if c < 3 {
            for j in 0..3 {
                s.mul(&self.i[(c, j)], &mv[j]);
            }
            s.mul(&self.h[(c + 1) % 3], &mv[3 + (c + 2) % 3]);
            s.sub_mul(&self.h[(c + 2) % 3], &mv[3 + (c + 1) % 3]);
        } else {
            let k = c - 3;
            s.mul(&mv[c], &self.m);
            s.sub_mul(&self.h[(k + 1) % 3], &mv[(k + 2) % 3]);
            s.mul(&self.h[(k + 2) % 3], &mv[(k + 1) % 3]);
        }
    }

    /// The same inertia expressed in the parent frame of `x` (`x_A = R x_B + p`):
    /// `h' = R h + m p`, `i' = R i Rᵀ + [Rh]×ᵀ[p]× + [p]×ᵀ[Rh]× + m [p]×ᵀ[p]×`.
    pub fn to_parent(&self, x: &Pose<T>) -> Self {
        let rh = x.r * self.h;
        let (sp, srh) = (skew(&x.p), skew(&rh));
        let i = x.r * self.i * x.r.transpose() - srh * sp - sp * srh - sp * sp * self.m;
        Self {
            m: self.m,
            h: rh + x.p * self.m,
            i,
        }
    }

    /// Sum of two inertias about the same origin.
    #[inline]
    pub fn add(&self, o: &Self) -> Self {
        Self {
            m: self.m + o.m,
            h: self.h + o.h,
            i: self.i + o.i,
        }
    }
}

impl SpatialInertia<f64> {
    /// `s + (I m)_c` for a motion vector of any scalar (products with `f64`).
    #[inline(always)]
    pub fn mul_into_of<T: Real>(&self, mv: &Vector6<T>, c: usize, s: &mut Sum<T>) {
        if c < 3 {
            for j in 0..3 {
                s.scaled(&mv[j], self.i[(c, j)]);
            }
            s.scaled(&mv[3 + (c + 2) % 3], self.h[(c + 1) % 3]);
            s.scaled(&mv[3 + (c + 1) % 3], -self.h[(c + 2) % 3]);
        } else {
            let k = c - 3;
            s.scaled(&mv[c], self.m);
            s.scaled(&mv[(k + 2) % 3], -self.h[(k + 1) % 3]);
            s.scaled(&mv[(k + 1) % 3], self.h[(k + 2) % 3]);
        }
    }

    /// `I m` for a motion vector of any scalar.
    #[inline]
    pub fn mul_of<T: Real>(&self, mv: &Vector6<T>) -> Vector6<T> {
        sums6(|c, s| self.mul_into_of(mv, c, s))
    }
}

/// Ground-frame wrench `[p × f; f]` (moment about the ground origin) of a force `f` (N) acting
/// at ground point `p` (m): the form [`Skeleton::inverse_dynamics`](super::Skeleton::inverse_dynamics)
/// takes external forces in.
#[inline]
pub fn wrench_at_point<T: Real>(force: &Vector3<T>, point: &Vector3<T>) -> Vector6<T> {
    join(&cross3(point, force), force)
}

/// Rotation matrix about a constant unit `axis` by `angle` (Rodrigues), written as
/// `R = 1 + sin θ·[a]× + (cos θ − 1)·(1 − a aᵀ)`: an entry whose coefficients vanish (the axis
/// row and column of a rotation about a coordinate axis) is an exact constant.
#[inline]
pub fn axis_rotation<T: Real>(axis: &Vector3<f64>, angle: T) -> Matrix3<T> {
    let (s, cm1) = (angle.sin(), angle.cos() - T::one());
    let k = Matrix3::new(
        0.0, -axis[2], axis[1], axis[2], 0.0, -axis[0], -axis[1], axis[0], 0.0,
    );
    let p = Matrix3::identity() - axis * axis.transpose();
    Matrix3::from_fn(|i, j| {
        let delta = if i == j { 1.0 } else { 0.0 };
        let (ks, kc) = (k[(i, j)], p[(i, j)]);
        let mut e = match (ks != 0.0, kc != 0.0) {
            (false, false) => return T::c(delta),
            (true, false) => s * ks,
            (false, true) => cm1 * kc,
            (true, true) => (s * ks).add_r(&(cm1 * kc)),
        };
        if delta != 0.0 {
            e += delta;
        }
        e
    })
}

/// Rotation matrix of a quaternion `[w, x, y, z]` (normalised here, so any non-zero
/// quaternion is accepted).
#[inline]
pub fn quat_rotation<T: Real>(q: &[T]) -> Matrix3<T> {
    let n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
    let s = T::c(2.0) / n2;
    let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
    let one = T::one();
    Matrix3::new(
        one - s * (y * y + z * z),
        s * (x * y - w * z),
        s * (x * z + w * y),
        s * (x * y + w * z),
        one - s * (x * x + z * z),
        s * (y * z - w * x),
        s * (x * z - w * y),
        s * (y * z + w * x),
        one - s * (x * x + y * y),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transforms_are_consistent() {
        let r = axis_rotation(&Vector3::new(0.6, 0.0, 0.8), 0.7);
        let x = Pose {
            r,
            p: Vector3::new(0.1, -0.4, 0.3),
        };
        let m = Vector6::new(0.3, -1.0, 0.2, 0.5, 0.7, -0.1);
        let f = Vector6::new(-0.2, 0.4, 1.1, 0.9, -0.3, 0.6);
        let mp = x.motion_to_parent(&m);
        assert!((x.motion_to_child(&mp) - m).norm() < 1e-14);
        // power is frame invariant
        let fp = x.force_to_parent(&f);
        assert!((fp.dot(&mp) - f.dot(&m)).abs() < 1e-14);
        assert!((x.force_matrix() * f - fp).norm() < 1e-14);
        assert!((x.force_to_child(&fp) - f).norm() < 1e-14);
        let (com, ic) = (
            Vector3::new(0.1, -0.2, 0.3),
            Matrix3::new(0.5, 0.01, 0.02, 0.01, 0.4, -0.03, 0.02, -0.03, 0.6),
        );
        let si = SpatialInertia::<f64>::from_body(2.5, &com, &ic);
        let full = spatial_inertia(2.5, &com, &ic);
        assert!((si.mul(&m) - full * m).norm() < 1e-14);
        let xf = x.force_matrix();
        assert!((si.to_parent(&x).mul(&mp) - xf * full * xf.transpose() * mp).norm() < 1e-13);
        let q = [0.9f64, 0.1, -0.3, 0.2];
        let rq = quat_rotation(&q);
        assert!((rq * rq.transpose() - Matrix3::identity()).norm() < 1e-14);
        assert!((rq.determinant() - 1.0).abs() < 1e-14);
    }
}
