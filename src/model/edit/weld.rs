//! Weld of one coordinate at model level: the skeleton part is
//! [`Skeleton::weld_coordinate`](crate::model::skeleton::Skeleton::weld_coordinate); here
//! everything else indexed by coordinate follows the [`WeldMap`]:
//!
//! * motion types lose the entry; actuators and soft limits on the welded coordinate are
//!   dropped (their generalised force would act on a dof that no longer exists; a note says
//!   so), the others are renumbered;
//! * a conditional path point on it is active or not at the welded value for good: it
//!   becomes a fixed point or disappears;
//! * a moving path point's components driven by it become constants `f(q*)` (a point with
//!   three constant components becomes a fixed point);
//! * a polynomial path `Σ c_k Π q_j^{e_kj}` absorbs `q*^{e_kw}` into its coefficients and
//!   drops the coordinate (equal monomials merged).
//!
//! So for every remaining `q`, lengths, moment arms and forces equal the original model's at
//! the same `q` with the welded coordinate at `q*`.

use super::{did_you_mean, EditError};
use crate::model::function::Function;
use crate::model::muscle::path::{MusclePath, PathPoint, PointPath};
use crate::model::muscle::polynomial::{PolynomialPath, MAX_COORDS};
use crate::model::skeleton::limits::CoordinateLimitForce;
use crate::model::skeleton::WeldMap;
use crate::model::Model;
use nalgebra::Vector3;

/// `model` with `coordinate` welded at `value` (default: the coordinate's default value).
pub(super) fn weld(
    model: &Model,
    coordinate: &str,
    value: Option<f64>,
    notes: &mut Vec<String>,
) -> Result<Model, EditError> {
    let sk = &model.skeleton;
    let names: Vec<&str> = sk.coordinates().iter().map(|c| c.name.as_str()).collect();
    let v = sk
        .coordinate_index(coordinate)
        .ok_or_else(|| EditError::Unknown {
            what: "coordinate",
            name: coordinate.to_string(),
            hint: did_you_mean(coordinate, &names),
        })?;
    let value = value.unwrap_or(sk.coordinates()[v].default_value);
    let (new_sk, map) = sk.weld_coordinate(coordinate, value)?;
    let mut out = model.clone();
    out.motion_types.remove(v);
    out.actuators.clear();
    for a in &model.actuators {
        match map.v[a.coordinate] {
            Some(c) => out.actuators.push(crate::model::CoordinateActuator {
                coordinate: c,
                ..a.clone()
            }),
            None => notes.push(format!(
                "actuator '{}' removed with welded coordinate '{coordinate}'",
                a.name
            )),
        }
    }
    out.limits.clear();
    for l in &model.limits {
        if map.v[l.coordinate_index()].is_none() {
            notes.push(format!(
                "soft limit on welded coordinate '{coordinate}' removed"
            ));
            continue;
        }
        let name = names[l.coordinate_index()];
        out.limits
            .push(CoordinateLimitForce::new(&new_sk, name, *l.params())?);
    }
    for (p, m) in out.paths.iter_mut().zip(&model.muscles.muscles) {
        *p = remap_path(p, &map);
        p.validate(m.name(), new_sk.nq(), new_sk.n_bodies())?;
    }
    out.skeleton = new_sk;
    Ok(out)
}

fn remap_path(p: &MusclePath, map: &WeldMap) -> MusclePath {
    match p {
        MusclePath::Points(pp) => MusclePath::Points(PointPath {
            points: pp
                .points
                .iter()
                .filter_map(|x| remap_point(x, map))
                .collect(),
        }),
        MusclePath::Polynomial(poly) => MusclePath::Polynomial(substitute(poly, map)),
    }
}

fn remap_point(p: &PathPoint, map: &WeldMap) -> Option<PathPoint> {
    match p {
        PathPoint::Fixed { .. } => Some(p.clone()),
        PathPoint::Conditional {
            body,
            location,
            coordinate,
            range,
        } => match map.q[*coordinate] {
            Some(c) => Some(PathPoint::Conditional {
                body: *body,
                location: *location,
                coordinate: c,
                range: *range,
            }),
            None if (range.0..=range.1).contains(&map.value) => Some(PathPoint::Fixed {
                body: *body,
                location: *location,
            }),
            None => None,
        },
        PathPoint::Moving { body, location } => {
            let mut loc = location.clone();
            for c in loc.iter_mut() {
                if c.function.is_constant() {
                    c.coordinate = 0;
                } else if c.coordinate == map.q_welded {
                    c.function = Function::Constant(c.function.eval(map.value));
                    c.coordinate = 0;
                } else {
                    c.coordinate = map.q[c.coordinate].expect("not the welded coordinate");
                }
            }
            if loc.iter().all(|c| c.function.is_constant()) {
                let location = Vector3::from_fn(|k, _| loc[k].function.eval(0.0));
                return Some(PathPoint::Fixed {
                    body: *body,
                    location,
                });
            }
            Some(PathPoint::Moving {
                body: *body,
                location: loc,
            })
        }
    }
}

/// The polynomial with the welded coordinate replaced by its value.
fn substitute(p: &PolynomialPath, map: &WeldMap) -> PolynomialPath {
    let w = p.coordinates.iter().position(|&c| c == map.q_welded);
    let coordinates: Vec<usize> = p.coordinates.iter().filter_map(|&c| map.q[c]).collect();
    let Some(w) = w else {
        return PolynomialPath {
            coordinates,
            ..p.clone()
        };
    };
    let mut exponents: Vec<[u8; MAX_COORDS]> = Vec::new();
    let mut coefficients: Vec<f64> = Vec::new();
    for (e, c) in p.exponents.iter().zip(&p.coefficients) {
        let c = c * map.value.powi(e[w] as i32);
        let mut f = [0u8; MAX_COORDS];
        let rest = e.iter().enumerate().filter(|&(j, _)| j != w).map(|x| *x.1);
        for (slot, x) in f.iter_mut().zip(rest) {
            *slot = x;
        }
        match exponents.iter().position(|g| *g == f) {
            Some(k) => coefficients[k] += c,
            None => {
                exponents.push(f);
                coefficients.push(c);
            }
        }
    }
    PolynomialPath {
        coordinates,
        exponents,
        coefficients,
    }
}
