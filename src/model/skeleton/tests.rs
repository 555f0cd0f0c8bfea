//! Skeleton tests: closed-form double pendulum, FD∘ID identity for every joint type,
//! Lagrangian consistency of the velocity terms, energy conservation, AD vs finite differences.

use super::examples::{double_pendulum, full_body_23dof, joint_zoo, planar_gait_10dof};
use super::*;
use crate::numdiff;
use nalgebra::{Vector3, Vector6};
use num_dual::Dual64;

/// Small deterministic generator (xorshift64*), uniform in [-1, 1).
pub(crate) struct Rng(u64);
impl Rng {
    pub(crate) fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    pub(crate) fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let u = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
        2.0 * (u as f64 / (1u64 << 53) as f64) - 1.0
    }
    pub(crate) fn vec(&mut self, n: usize, scale: f64) -> Vec<f64> {
        (0..n).map(|_| scale * self.next()).collect()
    }
}

/// Random valid configuration (quaternions normalised).
pub(crate) fn random_q(s: &Skeleton, rng: &mut Rng) -> Vec<f64> {
    let mut q = rng.vec(s.nq(), 1.0);
    s.normalize_q(&mut q);
    q
}

fn random_wrenches(s: &Skeleton, rng: &mut Rng) -> Vec<Vector6<f64>> {
    (0..s.n_bodies())
        .map(|_| Vector6::from_iterator(rng.vec(6, 5.0)))
        .collect()
}

#[test]
fn double_pendulum_matches_closed_form() {
    let (m, l, c, i) = ([1.3, 0.7], [0.9, 0.6], [0.4, 0.35], [0.05, 0.02]);
    let s = double_pendulum(m, l, c, i);
    let mut d = s.create_data::<f64>();
    let g = 9.81;
    let mut rng = Rng::new(1);
    for _ in 0..10 {
        let (q, v, a) = (rng.vec(2, 3.0), rng.vec(2, 2.0), rng.vec(2, 4.0));
        let b = m[1] * l[0] * c[1];
        let m11 = i[0]
            + i[1]
            + m[0] * c[0] * c[0]
            + m[1] * (l[0] * l[0] + c[1] * c[1])
            + 2.0 * b * q[1].cos();
        let m12 = i[1] + m[1] * c[1] * c[1] + b * q[1].cos();
        let m22 = i[1] + m[1] * c[1] * c[1];
        let mm = s.mass_matrix(&mut d, &q).clone();
        for (x, y) in [
            (mm[(0, 0)], m11),
            (mm[(0, 1)], m12),
            (mm[(1, 0)], m12),
            (mm[(1, 1)], m22),
        ] {
            assert!((x - y).abs() < 1e-12, "mass matrix {x} vs {y}");
        }
        let grav = [
            (m[0] * c[0] + m[1] * l[0]) * g * q[0].sin() + m[1] * c[1] * g * (q[0] + q[1]).sin(),
            m[1] * c[1] * g * (q[0] + q[1]).sin(),
        ];
        let cor = [
            -b * q[1].sin() * (2.0 * v[0] * v[1] + v[1] * v[1]),
            b * q[1].sin() * v[0] * v[0],
        ];
        let gq = s
            .inverse_dynamics(&mut d, &q, &[0.0; 2], &[0.0; 2], &[])
            .to_vec();
        let cq = s.inverse_dynamics(&mut d, &q, &v, &[0.0; 2], &[]).to_vec();
        let tau = s.inverse_dynamics(&mut d, &q, &v, &a, &[]).to_vec();
        for k in 0..2 {
            assert!((gq[k] - grav[k]).abs() < 1e-12, "gravity {k}");
            assert!((cq[k] - gq[k] - cor[k]).abs() < 1e-12, "coriolis {k}");
            let ma = mm[(k, 0)] * a[0] + mm[(k, 1)] * a[1];
            assert!((tau[k] - (ma + cor[k] + grav[k])).abs() < 1e-11, "tau {k}");
        }
    }
}

fn check_fd_id(s: &Skeleton, seed: u64) {
    let mut d = s.create_data::<f64>();
    let mut rng = Rng::new(seed);
    for _ in 0..5 {
        let q = random_q(s, &mut rng);
        let (v, a) = (rng.vec(s.nv(), 2.0), rng.vec(s.nv(), 3.0));
        let fe = random_wrenches(s, &mut rng);
        let tau = s.inverse_dynamics(&mut d, &q, &v, &a, &fe).to_vec();
        let a2 = s
            .forward_dynamics(&mut d, &q, &v, &tau, &fe)
            .unwrap()
            .to_vec();
        let (e, k) = numdiff::worst_mismatch(&a, &a2);
        assert!(
            e < 1e-8,
            "FD(ID(a)) != a at dof {k} ('{}'): {e}",
            s.coordinates()[k].name
        );
    }
}

#[test]
fn forward_dynamics_inverts_inverse_dynamics_for_every_joint_type() {
    check_fd_id(&joint_zoo(true), 2);
    check_fd_id(&joint_zoo(false), 3);
    check_fd_id(&planar_gait_10dof(), 4);
    check_fd_id(&full_body_23dof(), 5);
}

/// Velocity-product terms from the Lagrangian: b(q,v) − g(q) = Ṁv − ∂T/∂q, g = ∂V/∂q,
/// with Ṁv and the gradients by central differences of CRBA and the energies.
#[test]
fn bias_forces_match_lagrangian_finite_differences() {
    for s in [joint_zoo(false), full_body_23dof()] {
        let n = s.nv();
        let mut d = s.create_data::<f64>();
        let mut rng = Rng::new(7);
        let q = rng.vec(n, 1.0);
        let v = rng.vec(n, 1.5);
        let zeros = vec![0.0; n];
        let b = s.inverse_dynamics(&mut d, &q, &v, &zeros, &[]).to_vec();
        let mdot_v = numdiff::jacobian(
            |x, y| {
                y.copy_from_slice(
                    (s.mass_matrix(&mut d, x) * nalgebra::DVector::from_column_slice(&v))
                        .as_slice(),
                )
            },
            &q,
            n,
        );
        let dt_dq = numdiff::gradient(
            |x| {
                s.forward_velocities(&mut d, x, &v);
                s.kinetic_energy(&d)
            },
            &q,
        );
        let dv_dq = numdiff::gradient(
            |x| {
                s.forward_kinematics(&mut d, x);
                s.potential_energy(&d)
            },
            &q,
        );
        let expected: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| mdot_v[i * n + j] * v[j]).sum::<f64>() - dt_dq[i] + dv_dq[i])
            .collect();
        let (e, k) = numdiff::worst_mismatch(&b, &expected);
        assert!(
            e < 1e-6,
            "bias force of '{}' off by {e}",
            s.coordinates()[k].name
        );
        // M from CRBA equals the Hessian of the kinetic energy (T is quadratic in v).
        let mm = s.mass_matrix(&mut d, &q).clone();
        s.forward_velocities(&mut d, &q, &v);
        let t = s.kinetic_energy(&d);
        let vmv = (mm.clone() * nalgebra::DVector::from_column_slice(&v))
            .dot(&nalgebra::DVector::from_column_slice(&v));
        assert!((2.0 * t - vmv).abs() < 1e-10 * vmv.abs().max(1.0));
        // One gravity-free RNEA pass at zero velocity gives M v.
        let mv = mm.clone() * nalgebra::DVector::from_column_slice(&v);
        let (e, k) = numdiff::worst_mismatch(s.mass_times(&mut d, &q, &v), mv.as_slice());
        assert!(e < 1e-10, "M v of '{}' off by {e}", s.coordinates()[k].name);
    }
}

/// Derivatives of `f` at `x` by forward-mode duals, one input direction at a time.
pub(crate) fn ad_jacobian(f: &mut dyn FnMut(&[Dual64]) -> Vec<Dual64>, x: &[f64]) -> Vec<f64> {
    let n = x.len();
    let mut cols = Vec::new();
    for j in 0..n {
        let xd: Vec<Dual64> = x
            .iter()
            .enumerate()
            .map(|(i, &v)| Dual64::new(v, if i == j { 1.0 } else { 0.0 }))
            .collect();
        cols.push(f(&xd));
    }
    let m = cols[0].len();
    let mut jac = vec![0.0; m * n];
    for (j, col) in cols.iter().enumerate() {
        for i in 0..m {
            jac[i * n + j] = col[i].eps;
        }
    }
    jac
}

fn split<T: Copy>(x: &[T], n: usize) -> (&[T], &[T], &[T]) {
    (&x[..n], &x[n..2 * n], &x[2 * n..3 * n])
}

#[test]
fn inverse_and_forward_dynamics_derivatives_match_numdiff() {
    for s in [joint_zoo(false), full_body_23dof()] {
        let n = s.nv();
        let mut rng = Rng::new(13);
        let x = rng.vec(3 * n, 1.0);
        let fe: Vec<Vector6<f64>> = random_wrenches(&s, &mut rng);
        let fe_d: Vec<Vector6<Dual64>> = fe.iter().map(|w| w.map(Dual64::from)).collect();
        let mut dd = s.create_data::<Dual64>();
        let mut df = s.create_data::<f64>();
        let tol = numdiff::default_tolerance();
        let ad = ad_jacobian(
            &mut |x| {
                let (q, v, a) = split(x, n);
                s.inverse_dynamics(&mut dd, q, v, a, &fe_d).to_vec()
            },
            &x,
        );
        let fd = numdiff::jacobian(
            |x, y| {
                let (q, v, a) = split(x, n);
                y.copy_from_slice(s.inverse_dynamics(&mut df, q, v, a, &fe))
            },
            &x,
            n,
        );
        let (e, k) = numdiff::worst_mismatch(&ad, &fd);
        assert!(e < tol, "ID Jacobian entry {k}: {e}");
        let ad = ad_jacobian(
            &mut |x| {
                let (q, v, t) = split(x, n);
                s.forward_dynamics(&mut dd, q, v, t, &fe_d)
                    .unwrap()
                    .to_vec()
            },
            &x,
        );
        let fd = numdiff::jacobian(
            |x, y| {
                let (q, v, t) = split(x, n);
                y.copy_from_slice(s.forward_dynamics(&mut df, q, v, t, &fe).unwrap())
            },
            &x,
            n,
        );
        let (e, k) = numdiff::worst_mismatch(&ad, &fd);
        assert!(e < tol, "FD Jacobian entry {k}: {e}");
    }
}

#[test]
fn builder_rejects_invalid_models() {
    let body = |n: &str| Body::new(n, 1.0, Vector3::zeros(), nalgebra::Matrix3::identity());
    let pin = || JointKind::Pin { axis: Vector3::z() };
    let mut b = Skeleton::builder();
    b.add_body(
        body("a"),
        Joint::new("j", "nowhere", pin(), vec![Coordinate::new("q")]),
    );
    assert!(matches!(
        b.build(),
        Err(SkeletonError::UnknownParent { .. })
    ));
    let mut b = Skeleton::builder();
    b.add_body(
        body("a"),
        Joint::new("j", "ground", pin(), vec![Coordinate::new("q")]),
    );
    b.add_body(
        body("a"),
        Joint::new("k", "a", pin(), vec![Coordinate::new("r")]),
    );
    assert!(b.build().unwrap_err().to_string().contains("'a'"));
    let mut b = Skeleton::builder();
    b.add_body(
        Body::new("neg", -1.0, Vector3::zeros(), nalgebra::Matrix3::identity()),
        Joint::new("j", "ground", pin(), vec![Coordinate::new("q")]),
    );
    assert!(matches!(
        b.build(),
        Err(SkeletonError::InvalidInertia { .. })
    ));
    let mut b = Skeleton::builder();
    let bad = nalgebra::Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 3.0));
    b.add_body(
        Body::new("tri", 1.0, Vector3::zeros(), bad),
        Joint::new("j", "ground", pin(), vec![Coordinate::new("q")]),
    );
    assert!(b.build().unwrap_err().to_string().contains("triangle"));
    let mut b = Skeleton::builder();
    b.add_body(body("a"), Joint::new("j", "ground", pin(), vec![]));
    assert!(matches!(b.build(), Err(SkeletonError::InvalidJoint { .. })));
}

#[test]
fn hyperdual_second_derivatives_of_kinetic_energy_give_mass_matrix() {
    use num_dual::HyperDual64;
    let s = full_body_23dof();
    let n = s.nv();
    let mut rng = Rng::new(29);
    let (q, v) = (rng.vec(n, 1.0), rng.vec(n, 1.0));
    let mm = s.mass_matrix(&mut s.create_data::<f64>(), &q).clone();
    let mut d = s.create_data::<HyperDual64>();
    let qh: Vec<HyperDual64> = q.iter().map(|&x| HyperDual64::from(x)).collect();
    for (i, j) in [(0, 0), (3, 7), (10, 12), (22, 5)] {
        let vh: Vec<HyperDual64> = (0..n)
            .map(|k| {
                HyperDual64::new(
                    v[k],
                    if k == i { 1.0 } else { 0.0 },
                    if k == j { 1.0 } else { 0.0 },
                    0.0,
                )
            })
            .collect();
        s.forward_velocities(&mut d, &qh, &vh);
        let t = s.kinetic_energy(&d);
        assert!(
            (t.eps1eps2 - mm[(i, j)]).abs() < 1e-12,
            "d2T/dv{i}dv{j} = {} vs M = {}",
            t.eps1eps2,
            mm[(i, j)]
        );
    }
}

/// OpenSim semantics: a custom joint (rotations z, x, y body-fixed, then translations x, y in the
/// parent frame) equals a chain slider-x → slider-y → pin-z → pin-x → pin-y through massless
/// bodies (translations first, since they are expressed in the parent frame).
#[test]
fn custom_joint_equals_equivalent_chain_of_simple_joints() {
    let inertia =
        nalgebra::Matrix3::new(0.05, 0.004, -0.003, 0.004, 0.04, 0.002, -0.003, 0.002, 0.06);
    let body = |n: &str| Body::new(n, 2.0, Vector3::new(0.1, -0.2, 0.05), inertia);
    let massless = |n: &str| Body::new(n, 0.0, Vector3::zeros(), nalgebra::Matrix3::zeros());
    let at = Offset::from_xyz_euler(Vector3::new(0.1, 0.2, 0.0), Vector3::new(0.3, -0.2, 0.1));
    let mut t = SpatialTransform::zero();
    for (k, axis) in [Vector3::z(), Vector3::x(), Vector3::y()]
        .into_iter()
        .enumerate()
    {
        t.rotations[k] = TransformAxis::identity(axis, k);
    }
    t.translations[0] = TransformAxis::identity(Vector3::x(), 3);
    t.translations[1] = TransformAxis::identity(Vector3::y(), 4);
    let names = ["rz", "rx", "ry", "tx", "ty"];
    let mut a = Skeleton::builder();
    let cs = names.iter().map(|n| Coordinate::new(n)).collect();
    a.add_body(
        body("b"),
        Joint::new("j", "ground", JointKind::Custom(t), cs).in_parent(at),
    );
    let a = a.build().unwrap();
    let mut b = Skeleton::builder();
    let chain = [
        ("tx", JointKind::Slider { axis: Vector3::x() }),
        ("ty", JointKind::Slider { axis: Vector3::y() }),
        ("rz", JointKind::Pin { axis: Vector3::z() }),
        ("rx", JointKind::Pin { axis: Vector3::x() }),
        ("ry", JointKind::Pin { axis: Vector3::y() }),
    ];
    let mut parent = "ground".to_string();
    for (k, (name, kind)) in chain.into_iter().enumerate() {
        let child = if k == 4 {
            body("b")
        } else {
            massless(&format!("m{k}"))
        };
        let cname = child.name.clone();
        let j = Joint::new(&format!("j{k}"), &parent, kind, vec![Coordinate::new(name)]);
        b.add_body(child, if k == 0 { j.in_parent(at) } else { j });
        parent = cname;
    }
    let b = b.build().unwrap();
    // map chain coordinate order (tx, ty, rz, rx, ry) to the custom order (rz, rx, ry, tx, ty)
    let perm = [3, 4, 0, 1, 2];
    let mut rng = Rng::new(37);
    let (mut da, mut db) = (a.create_data::<f64>(), b.create_data::<f64>());
    for _ in 0..5 {
        let (q, v, acc) = (rng.vec(5, 1.0), rng.vec(5, 1.0), rng.vec(5, 1.0));
        let pm = |x: &[f64]| perm.iter().map(|&i| x[i]).collect::<Vec<f64>>();
        let ta = a.inverse_dynamics(&mut da, &q, &v, &acc, &[]).to_vec();
        let tb = b
            .inverse_dynamics(&mut db, &pm(&q), &pm(&v), &pm(&acc), &[])
            .to_vec();
        let tb_custom: Vec<f64> = [2, 3, 4, 0, 1].iter().map(|&i| tb[i]).collect();
        let (e, k) = numdiff::worst_mismatch(&ta, &tb_custom);
        assert!(e < 1e-12, "custom vs chain mismatch at {k}: {e}");
        let (pa, pb) = (da.body_pose(1), db.body_pose(5));
        assert!((pa.r - pb.r).norm() < 1e-14 && (pa.p - pb.p).norm() < 1e-14);
    }
}

/// A velocity-only pass after a full pass at the same `q` gives the twists a full pass at the
/// new velocity gives, on every joint type and on the 3D body, for a subtree's bodies.
#[test]
fn velocity_only_pass_equals_full_pass() {
    let mut rng = Rng::new(41);
    for s in [
        joint_zoo(true),
        joint_zoo(false),
        full_body_23dof(),
        planar_gait_10dof(),
    ] {
        let q = random_q(&s, &mut rng);
        let (v, w) = (rng.vec(s.nv, 2.0), rng.vec(s.nv, 2.0));
        let last = s.nodes.len() - 1;
        let bodies = s.with_ancestors([last]);
        let (mut a, mut b) = (s.create_data(), s.create_data());
        s.forward_velocities(&mut a, &q, &v);
        s.velocities_of(&mut a, &w, &bodies);
        s.forward_velocities(&mut b, &q, &w);
        for &i in &bodies {
            let e = (a.v[i] - b.v[i]).amax();
            assert!(e < 1e-12, "body {i}: twist differs by {e:e}");
        }
    }
}
