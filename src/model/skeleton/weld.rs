//! Welding one coordinate: the coordinate leaves `q` and `v` (nq and nv shrink by one) and its
//! value is fixed, like Moco's `ModOpReplaceJointsWithWelds` for a one-dof joint or a locked
//! coordinate removed from the state.
//!
//! Body `i` has pose `X_λi = P · J(q) · C⁻¹` in its parent. For a joint with one coordinate
//! (pin, slider, one-coordinate custom) the joint becomes a weld and its pose at the value `q*`
//! is folded into the parent offset: `P' = P · J(q*)`, so `X_λi` is unchanged at `q = q*` for
//! every other coordinate. In a multi-coordinate custom joint (planar, universal, OpenSim
//! `CustomJoint`) every transform axis driven by the coordinate becomes the constant
//! `f(q*)`; the other coordinates keep their axes, renumbered. Coordinates of ball and free
//! joints are quaternion components, not angles, and cannot be welded one at a time.

use super::joint::JointModel;
use super::spatial::Pose;
use super::{Offset, Skeleton, SkeletonError};
use crate::model::function::Function;
use nalgebra::Vector6;

/// Where each old index went after a weld: `None` for the welded coordinate.
#[derive(Debug, Clone, PartialEq)]
pub struct WeldMap {
    /// Old velocity index → new velocity index.
    pub v: Vec<Option<usize>>,
    /// Old position index → new position index.
    pub q: Vec<Option<usize>>,
    /// Position index of the welded coordinate in the old skeleton.
    pub q_welded: usize,
    /// The value it was welded at (rad or m).
    pub value: f64,
}

impl WeldMap {
    fn new(old: &Skeleton, v_welded: usize, q_welded: usize, value: f64) -> Self {
        let shift = |n: usize, w: usize| {
            (0..n)
                .map(|i| match i.cmp(&w) {
                    std::cmp::Ordering::Less => Some(i),
                    std::cmp::Ordering::Equal => None,
                    std::cmp::Ordering::Greater => Some(i - 1),
                })
                .collect()
        };
        Self {
            v: shift(old.nv, v_welded),
            q: shift(old.nq, q_welded),
            q_welded,
            value,
        }
    }
}

impl Skeleton {
    /// A copy with coordinate `name` welded at `value` (rad or m), and the index map.
    ///
    /// Errors name the coordinate and its joint: unknown coordinate, non-finite value, a value
    /// outside the coordinate's range (most likely degrees given as radians; widen the range
    /// if it is meant), or a ball/free joint.
    pub fn weld_coordinate(
        &self,
        name: &str,
        value: f64,
    ) -> Result<(Skeleton, WeldMap), SkeletonError> {
        let v = self
            .coordinate_index(name)
            .ok_or_else(|| SkeletonError::InvalidJoint {
                joint: format!("(coordinate '{name}')"),
                reason: "no such coordinate".into(),
            })?;
        let b = (1..self.nodes.len())
            .find(|&b| {
                let n = &self.nodes[b];
                (n.v_start..n.v_start + n.joint.nv()).contains(&v)
            })
            .expect("every coordinate belongs to a joint");
        let node = &self.nodes[b];
        let bad = |reason: String| SkeletonError::InvalidJoint {
            joint: node.joint_name.clone(),
            reason: format!("cannot weld coordinate '{name}': {reason}"),
        };
        let c = &self.coordinates[v];
        if !value.is_finite() {
            return Err(bad(format!("value {value} is not finite")));
        }
        if !(c.range.0..=c.range.1).contains(&value) {
            return Err(bad(format!(
                "value {value} is outside its range [{}, {}] (angles are in rad)",
                c.range.0, c.range.1
            )));
        }
        let k = v - node.v_start;
        let mut out = self.clone();
        let n = &mut out.nodes[b];
        match &n.joint {
            JointModel::Ball | JointModel::Free => {
                return Err(bad(
                    "ball and free joints store rotations as quaternions; weld the whole joint \
                     or use a custom joint"
                        .into(),
                ))
            }
            j if j.nv() == 1 => {
                let mut s = [Vector6::zeros()];
                let (xj, _) = j.calc(&[value], &[0.0], &mut s);
                n.parent_offset = fold(&n.parent_offset, &xj);
                n.joint = JointModel::Weld;
            }
            JointModel::Custom(t, nc) => {
                let mut t = t.clone();
                for a in t.rotations.iter_mut().chain(t.translations.iter_mut()) {
                    match a.coordinate {
                        Some(i) if i == k => {
                            a.function = Function::Constant(a.function.eval(value));
                            a.coordinate = None;
                        }
                        Some(i) if i > k => a.coordinate = Some(i - 1),
                        _ => {}
                    }
                }
                n.joint = JointModel::Custom(t, nc - 1);
            }
            _ => unreachable!("weld, revolute and prismatic joints have nv <= 1"),
        }
        let q_welded = node.q_start + k;
        out.coordinates.remove(v);
        out.nq -= 1;
        out.nv -= 1;
        let (mut qs, mut vs) = (0, 0);
        for n in out.nodes.iter_mut().skip(1) {
            n.q_start = qs;
            n.v_start = vs;
            qs += n.joint.nq();
            vs += n.joint.nv();
        }
        Ok((out, WeldMap::new(self, v, q_welded, value)))
    }
}

/// `P · J`: the parent offset followed by the joint's fixed pose.
fn fold(p: &Offset, j: &Pose<f64>) -> Offset {
    Offset {
        rotation: p.rotation * j.r,
        translation: p.rotation * j.p + p.translation,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::skeleton::examples::planar_gait_10dof;
    use crate::model::skeleton::{Body, Coordinate, Joint, JointKind};
    use nalgebra::{Matrix3, Vector3};

    /// Inverse dynamics of the welded skeleton at the reduced state equals the original's at
    /// the full state with the welded coordinate at its value, zero speed and acceleration,
    /// for every remaining coordinate (RNEA on a tree: the welded dof's torque is the only
    /// one that changes meaning).
    fn check_weld(name: &str, value: f64) {
        let sk = planar_gait_10dof();
        let (w, map) = sk.weld_coordinate(name, value).unwrap();
        assert_eq!((w.nq(), w.nv()), (sk.nq() - 1, sk.nv() - 1));
        assert!(w.coordinate_index(name).is_none());
        let n = sk.nv();
        let q: Vec<f64> = (0..n).map(|i| 0.1 + 0.07 * i as f64).collect();
        let v: Vec<f64> = (0..n).map(|i| 0.3 - 0.05 * i as f64).collect();
        let a: Vec<f64> = (0..n).map(|i| -0.4 + 0.11 * i as f64).collect();
        let iw = sk.coordinate_index(name).unwrap();
        let (mut qf, mut vf, mut af) = (q.clone(), v.clone(), a.clone());
        qf[iw] = value;
        vf[iw] = 0.0;
        af[iw] = 0.0;
        let keep = |x: &[f64]| -> Vec<f64> {
            (0..n)
                .filter(|&i| map.v[i].is_some())
                .map(|i| x[i])
                .collect()
        };
        let mut d = sk.create_data::<f64>();
        let full = sk.inverse_dynamics(&mut d, &qf, &vf, &af, &[]).to_vec();
        let mut dw = w.create_data::<f64>();
        let red = w
            .inverse_dynamics(&mut dw, &keep(&q), &keep(&v), &keep(&a), &[])
            .to_vec();
        for (i, j) in (0..n).filter_map(|i| map.v[i].map(|j| (i, j))) {
            assert!(
                (full[i] - red[j]).abs() < 1e-10 * (1.0 + full[i].abs()),
                "{name}: tau[{i}] {} vs {}",
                full[i],
                red[j]
            );
        }
        // Poses agree too (same bodies, same order).
        for b in 1..sk.n_bodies() {
            let (xf, xr) = (&d.x_world[b], &dw.x_world[b]);
            assert!((xf.p - xr.p).norm() < 1e-12 && (xf.r - xr.r).norm() < 1e-12);
        }
    }

    #[test]
    fn weld_pin_and_planar_coordinates_keeps_inverse_dynamics() {
        check_weld("knee_angle_r", 0.0);
        check_weld("knee_angle_r", -0.7);
        check_weld("pelvis_tilt", 0.2);
        check_weld("pelvis_ty", 0.95);
    }

    #[test]
    fn weld_errors_name_the_joint() {
        let sk = planar_gait_10dof();
        let e = sk.weld_coordinate("kne_angle_r", 0.0).unwrap_err();
        assert!(e.to_string().contains("kne_angle_r"), "{e}");
        let e = sk.weld_coordinate("knee_angle_r", f64::NAN).unwrap_err();
        assert!(e.to_string().contains("not finite"), "{e}");
        let mut b = Skeleton::builder();
        b.add_body(
            Body::new("ball", 1.0, Vector3::zeros(), Matrix3::identity()),
            Joint::new(
                "shoulder",
                "ground",
                JointKind::Ball,
                ["x", "y", "z"].map(Coordinate::new).to_vec(),
            ),
        );
        let e = b.build().unwrap().weld_coordinate("y", 0.0).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.starts_with("joint 'shoulder': cannot weld coordinate 'y'"),
            "{msg}"
        );
    }
}
