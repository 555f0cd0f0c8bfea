//! Kinematics tests: point/body Jacobians and velocities vs finite differences, COM, indices.

use super::examples::{double_pendulum, joint_zoo};
use super::tests::{random_q, Rng};
use crate::numdiff;
use nalgebra::{Vector3, Vector6};

#[test]
fn point_jacobian_and_velocity_match_numdiff() {
    let s = joint_zoo(true);
    let mut d = s.create_data::<f64>();
    let mut rng = Rng::new(17);
    let q = random_q(&s, &mut rng);
    let v = rng.vec(s.nv(), 1.0);
    let p = Vector3::new(0.1, -0.2, 0.05);
    let body = s.n_bodies() - 1;
    s.forward_velocities(&mut d, &q, &v);
    let mut jac = vec![0.0; 3 * s.nv()];
    s.point_jacobian(&d, body, &p, &mut jac);
    let jv: Vec<f64> = (0..3)
        .map(|r| (0..s.nv()).map(|k| jac[r * s.nv() + k] * v[k]).sum())
        .collect();
    let pv = s.point_velocity(&d, body, &p);
    // time derivative of the position along q̇ = G(q)v
    let mut qd = vec![0.0; s.nq()];
    s.qdot(&q, &v, &mut qd);
    let num = numdiff::jacobian(
        |t, y| {
            let qt: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + t[0] * b).collect();
            s.forward_kinematics(&mut d, &qt);
            y.copy_from_slice(s.point_position(&d, body, &p).as_slice());
        },
        &[0.0],
        3,
    );
    for r in 0..3 {
        assert!((pv[r] - num[r]).abs() < 1e-8, "point velocity {r}");
        assert!((jv[r] - num[r]).abs() < 1e-8, "J v {r}");
    }
    s.forward_kinematics(&mut d, &q);
    let pk: &dyn crate::model::PointKinematics<f64> = &d;
    assert!((pk.point_in_ground(body, &p) - s.point_position(&d, body, &p)).norm() < 1e-15);
}

#[test]
fn center_of_mass_of_double_pendulum() {
    let s = double_pendulum([1.0, 3.0], [1.0, 1.0], [0.5, 0.5], [0.01, 0.01]);
    let mut d = s.create_data::<f64>();
    s.forward_kinematics(&mut d, &[0.0, std::f64::consts::FRAC_PI_2]);
    let com = s.center_of_mass(&d);
    // link1 COM (0,-0.5), link2 COM (0.5,-1.0)
    let expected = Vector3::new(3.0 * 0.5 / 4.0, -(0.5 + 3.0) / 4.0, 0.0);
    assert!((com - expected).norm() < 1e-14);
    assert!((s.potential_energy(&d) + 9.81 * (0.5 + 3.0)).abs() < 1e-12);
}

#[test]
fn coordinate_indices_account_for_quaternions() {
    let s = joint_zoo(true);
    assert_eq!(s.coordinate_q_index("f_rx"), None);
    assert_eq!(s.coordinate_q_index("b_y"), None);
    // free (nq 7) + ball (nq 4) come first, so the pin is q[11] but v[9]
    assert_eq!(s.coordinate_q_index("pin"), Some(11));
    assert_eq!(s.coordinate_index("pin"), Some(9));
    assert_eq!(s.coordinate_q_index("nope"), None);
}

#[test]
fn body_jacobian_maps_wrenches_to_generalized_forces() {
    let s = joint_zoo(true);
    let (nb, nv) = (s.n_bodies(), s.nv());
    let mut rng = Rng::new(31);
    let q = random_q(&s, &mut rng);
    let (v, a) = (rng.vec(nv, 1.0), rng.vec(nv, 1.0));
    let mut d = s.create_data::<f64>();
    let tau0 = s.inverse_dynamics(&mut d, &q, &v, &a, &[]).to_vec();
    let body = nb - 2;
    let w = Vector6::from_iterator(rng.vec(6, 3.0));
    let mut fe = vec![Vector6::zeros(); nb];
    fe[body] = w;
    let tau1 = s.inverse_dynamics(&mut d, &q, &v, &a, &fe).to_vec();
    let mut jac = vec![0.0; 6 * nv];
    s.body_jacobian(&d, body, &mut jac);
    for k in 0..nv {
        let jtw: f64 = (0..6).map(|r| jac[r * nv + k] * w[r]).sum();
        assert!((tau0[k] - jtw - tau1[k]).abs() < 1e-10, "dof {k}");
    }
    // J v equals the body twist in ground
    let tw = s.body_twist_in_ground(&d, body);
    for r in 0..6 {
        let jv: f64 = (0..nv).map(|k| jac[r * nv + k] * v[k]).sum();
        assert!((jv - tw[r]).abs() < 1e-12);
    }
}

#[test]
fn revolute_frames_match_the_generic_joint_transform() {
    use super::spatial::{sandwich_into, Pose};
    let s = joint_zoo(true);
    let mut d = s.create_data::<f64>();
    let mut rng = Rng::new(5);
    let q = random_q(&s, &mut rng);
    let v = rng.vec(s.nv(), 1.0);
    s.forward_velocities(&mut d, &q, &v);
    let mut checked = 0;
    for i in 1..s.n_bodies() {
        if d.revolute[i].is_none() {
            continue;
        }
        let n = &s.nodes[i];
        let (q0, v0) = (n.q_start, n.v_start);
        let mut sj = [Vector6::zeros()];
        let (xj, c) = n.joint.calc(&q[q0..q0 + 1], &v[v0..v0 + 1], &mut sj);
        let mut x = Pose::identity();
        sandwich_into(&mut x, &d.po[i], &xj, &d.co_inv[i]);
        assert!(
            (x.r - d.x_parent[i].r).norm() < 1e-14,
            "rotation of body {i}"
        );
        assert!(
            (x.p - d.x_parent[i].p).norm() < 1e-14,
            "translation of body {i}"
        );
        let si = d.co[i].motion_to_parent_of(&sj[0]);
        assert!((si - d.s[v0]).norm() < 1e-14, "motion subspace of body {i}");
        assert_eq!((c.norm(), d.c_j[i].norm()), (0.0, 0.0));
        checked += 1;
    }
    assert_eq!(checked, 1, "the zoo has one pin joint");
}
