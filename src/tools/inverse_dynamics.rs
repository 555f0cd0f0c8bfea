//! Inverse dynamics of a measured trial (seed eq 6.1): `τ = M(q) q̈ + b(q, q̇) − Σ Jᵢᵀ fᵢ^ext`,
//! the generalised forces that reproduce the measured coordinates under gravity and the
//! measured external loads (ground reaction forces).
//!
//! Procedure, following OpenSim 4.x's InverseDynamicsTool:
//! 1. coordinates from a `.mot`/`.sto`; with `inDegrees=yes` only rotational coordinates are
//!    converted to radians (translations stay in metres);
//! 2. optional low-pass: pad `n/2` rows by odd reflection, 3rd-order Butterworth forward and
//!    backward ([`smoothing`]); derivatives by 5-point central differences on the padded,
//!    filtered samples (OpenSim differentiates quintic GCV splines instead);
//! 3. external loads (ExternalLoads XML + data table, forces/points/torques in ground) turned
//!    into ground-frame wrenches `[p × f + τ; f]` on the named bodies, linearly interpolated at
//!    the coordinate times (OpenSim fits cubic GCV splines to the load columns and does not
//!    filter them: the InverseDynamicsTool passes no load-kinematics file);
//! 4. RNEA at every row inside the time range ([`Model::inverse_dynamics_with_loads`]).
//!
//! Output columns follow OpenSim: `<coordinate>_moment` (N·m) for rotational and
//! `<coordinate>_force` (N) for translational coordinates, in the model's coordinate order.
//! Coordinates missing from the file are held at their default value; muscles, actuators and
//! coordinate limits are not part of the dynamics (OpenSim's `forces_to_exclude = Muscles`
//! on a muscle-only force set).

pub mod setup;
pub mod smoothing;

use crate::model::skeleton::spatial::wrench_at_point;
use crate::model::{Model, MotionType};
use crate::trajectory::external_loads::ExternalLoads;
use crate::trajectory::filter::{sampling_rate, FilterError};
use crate::trajectory::Trajectory;
use nalgebra::{Vector3, Vector6};

/// Why inverse dynamics could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum IdError {
    /// A coordinates, loads or setup file could not be read.
    #[error(transparent)]
    Storage(#[from] crate::trajectory::storage::StorageError),
    /// The model could not be imported.
    #[cfg(feature = "osim")]
    #[error(transparent)]
    Osim(#[from] crate::model::import::osim::OsimError),
    /// Coordinate samples unsuitable for filtering/differentiation.
    #[error("coordinates: {0}")]
    Filter(#[from] FilterError),
    /// An external force names a body the model does not have.
    #[error("external force '{force}': body '{body}' is not in the model")]
    UnknownBody {
        /// Force name.
        force: String,
        /// Body name.
        body: String,
    },
    /// The model has a joint whose q and v differ in size (ball/free joint).
    #[error(
        "coordinate '{0}' belongs to a ball/free joint; only joints with nq = nv are supported"
    )]
    Quaternion(String),
    /// Too few rows, or none in the time range.
    #[error("coordinates: {0}")]
    Rows(String),
}

/// Inverse-dynamics options.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct IdSettings {
    /// Low-pass cutoff for the coordinates (Hz); `None` = no filtering.
    pub lowpass_cutoff: Option<f64>,
    /// Only rows with `t0 ≤ t ≤ t1` (s); `None` = all rows.
    pub time_range: Option<(f64, f64)>,
}

/// Coordinates, speeds and accelerations on the rows of the input table (radians/metres),
/// as [`inverse_dynamics`] uses them; rows are frames, columns the model's coordinates.
#[derive(Clone, Debug)]
pub struct Kinematics {
    /// Frame times (s).
    pub time: Vec<f64>,
    /// q per frame.
    pub q: Vec<Vec<f64>>,
    /// q̇ per frame.
    pub v: Vec<Vec<f64>>,
    /// q̈ per frame.
    pub a: Vec<Vec<f64>>,
}

/// Generalised forces of `model` along `coords`, with `loads` applied (OpenSim column names).
pub fn inverse_dynamics(
    model: &Model,
    coords: &Trajectory,
    loads: Option<&ExternalLoads>,
    settings: &IdSettings,
) -> Result<Trajectory, IdError> {
    let kin = kinematics(model, coords, settings)?;
    inverse_dynamics_of(model, &kin, loads, 1)
}

/// [`inverse_dynamics`] on kinematics already computed by [`kinematics`] (for callers that
/// need them too, like static optimisation); the result's time column is `kin.time`. Frames
/// are independent: `threads` > 1 splits them into that many contiguous chunks, with the same
/// result bit for bit.
pub fn inverse_dynamics_of(
    model: &Model,
    kin: &Kinematics,
    loads: Option<&ExternalLoads>,
    threads: usize,
) -> Result<Trajectory, IdError> {
    let bodies = load_bodies(model, loads)?;
    let rows = |range: std::ops::Range<usize>| {
        let mut d = model.create_data::<f64>();
        let mut values = Vec::with_capacity(range.len());
        for k in range {
            d.f_ext.iter_mut().for_each(|f| *f = Vector6::zeros());
            if let Some(l) = loads {
                for a in l.at(kin.time[k]) {
                    let f = Vector3::from(a.f);
                    let mut w = wrench_at_point(&f, &Vector3::from(a.point));
                    let mut moment = w.fixed_rows_mut::<3>(0);
                    moment += Vector3::from(a.torque);
                    d.f_ext[bodies[a.force]] += w;
                }
            }
            model.inverse_dynamics_with_loads(&mut d, &kin.q[k], &kin.v[k], &kin.a[k]);
            values.push(d.tau.clone());
        }
        values
    };
    let n = kin.time.len();
    let chunk = n.div_ceil(threads.clamp(1, n.max(1))).max(1);
    let values: Vec<Vec<f64>> = if chunk >= n {
        rows(0..n)
    } else {
        std::thread::scope(|sc| {
            let handles: Vec<_> = (0..n)
                .step_by(chunk)
                .map(|s| sc.spawn(move || rows(s..(s + chunk).min(n))))
                .collect();
            handles
                .into_iter()
                .flat_map(|h| h.join().expect("inverse dynamics worker panicked"))
                .collect()
        })
    };
    let labels = model
        .skeleton
        .coordinates()
        .iter()
        .zip(&model.motion_types)
        .map(|(c, m)| match m {
            MotionType::Rotational => format!("{}_moment", c.name),
            MotionType::Translational => format!("{}_force", c.name),
        })
        .collect();
    Ok(Trajectory {
        name: "Inverse Dynamics Generalized Forces".into(),
        in_degrees: false,
        time: kin.time.clone(),
        labels,
        values,
    })
}

/// Body index of each external force.
fn load_bodies(model: &Model, loads: Option<&ExternalLoads>) -> Result<Vec<usize>, IdError> {
    let Some(l) = loads else { return Ok(vec![]) };
    l.forces
        .iter()
        .map(|f| {
            model
                .body_index(&f.body)
                .ok_or_else(|| IdError::UnknownBody {
                    force: f.name.clone(),
                    body: f.body.clone(),
                })
        })
        .collect()
}

/// Per model coordinate: its column in `coords` (radians/metres), or its default value.
fn coordinate_columns(model: &Model, coords: &Trajectory) -> Result<Vec<Vec<f64>>, IdError> {
    let n = coords.time.len();
    let mut cols = Vec::with_capacity(model.nv());
    for (c, m) in model.skeleton.coordinates().iter().zip(&model.motion_types) {
        if model.skeleton.coordinate_q_index(&c.name).is_none() {
            return Err(IdError::Quaternion(c.name.clone()));
        }
        let scale = match m {
            MotionType::Rotational if coords.in_degrees => std::f64::consts::PI / 180.0,
            _ => 1.0,
        };
        let col = coords
            .column(&c.name)
            .map(|x| x.iter().map(|v| v * scale).collect());
        cols.push(col.unwrap_or_else(|| vec![c.default_value; n]));
    }
    Ok(cols)
}

/// Filtered coordinates and their derivatives at the rows inside the time range (the
/// procedure of [`inverse_dynamics`], steps 1–2; e.g. for static optimisation).
pub fn kinematics(
    model: &Model,
    coords: &Trajectory,
    s: &IdSettings,
) -> Result<Kinematics, IdError> {
    let n = coords.time.len();
    if n < 5 {
        return Err(IdError::Rows(format!("{n} rows; need at least 5")));
    }
    let dt = 1.0 / sampling_rate(&coords.time)?;
    let pad = n / 2;
    let rows: Vec<usize> = (0..n)
        .filter(|&k| {
            s.time_range
                .is_none_or(|(t0, t1)| coords.time[k] >= t0 - 1e-9 && coords.time[k] <= t1 + 1e-9)
        })
        .collect();
    if rows.is_empty() {
        return Err(IdError::Rows(format!(
            "no row in the time range {:?}",
            s.time_range
        )));
    }
    let mut kin = Kinematics {
        time: rows.iter().map(|&k| coords.time[k]).collect(),
        q: vec![vec![0.0; model.nq()]; rows.len()],
        v: vec![vec![0.0; model.nv()]; rows.len()],
        a: vec![vec![0.0; model.nv()]; rows.len()],
    };
    for (j, col) in coordinate_columns(model, coords)?.iter().enumerate() {
        let padded = smoothing::pad_odd(col, pad);
        let x = match s.lowpass_cutoff {
            Some(fc) => smoothing::lowpass_iir3(&padded, dt, fc),
            None => padded,
        };
        for (r, &k) in rows.iter().enumerate() {
            let (v, a) = smoothing::derivatives_5pt(&x, k + pad, dt);
            kin.q[r][j] = x[k + pad];
            kin.v[r][j] = v;
            kin.a[r][j] = a;
        }
    }
    Ok(kin)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::skeleton::examples::double_pendulum;
    use crate::trajectory::external_loads::ExternalForce;

    fn pendulum_model(m: [f64; 2], l: [f64; 2], c: [f64; 2]) -> Model {
        Model {
            name: "pendulum".into(),
            skeleton: double_pendulum(m, l, c, [0.1, 0.2]),
            motion_types: vec![MotionType::Rotational; 2],
            muscles: Default::default(),
            paths: vec![],
            actuators: vec![],
            contacts: vec![],
            limits: vec![],
            warnings: vec![],
        }
    }

    fn table(labels: &[&str], rows: usize, dt: f64, row: &[f64], deg: bool) -> Trajectory {
        Trajectory {
            name: "t".into(),
            in_degrees: deg,
            time: (0..rows).map(|k| k as f64 * dt).collect(),
            labels: labels.iter().map(|s| s.to_string()).collect(),
            values: vec![row.to_vec(); rows],
        }
    }

    /// Held horizontal (q1 = 90° given in degrees, q2 = 0) with a vertical force F at the tip
    /// and a free torque T about z on link 2: statics gives
    /// τ1 = g(m1 c1 + m2 (l1 + c2)) − (l1 + l2) F − T and τ2 = g m2 c2 − l2 F − T.
    #[test]
    fn static_pendulum_with_external_load_matches_statics() {
        let (m, l, c) = ([2.0, 1.5], [0.6, 0.5], [0.3, 0.2]);
        let model = pendulum_model(m, l, c);
        let coords = table(&["q1", "q2"], 30, 0.01, &[90.0, 0.0], true);
        let (f, t) = (40.0, 3.0);
        let loads = ExternalLoads {
            name: "L".into(),
            forces: vec![ExternalForce {
                name: "tip".into(),
                body: "link2".into(),
                force_columns: [0, 1, 2],
                point_columns: Some([3, 4, 5]),
                torque_columns: Some([6, 7, 8]),
            }],
            data: table(
                &["fx", "fy", "fz", "px", "py", "pz", "tx", "ty", "tz"],
                40,
                0.01,
                &[0.0, f, 0.0, l[0] + l[1], 0.0, 0.0, 0.0, 0.0, t],
                false,
            ),
            data_file: "mem".into(),
        };
        let s = IdSettings {
            lowpass_cutoff: Some(6.0),
            time_range: Some((0.05, 0.2)),
        };
        let tau = inverse_dynamics(&model, &coords, Some(&loads), &s).unwrap();
        assert_eq!(tau.labels, ["q1_moment", "q2_moment"]);
        assert_eq!(tau.time.len(), 16);
        let g = 9.81;
        let want = [
            g * (m[0] * c[0] + m[1] * (l[0] + c[1])) - (l[0] + l[1]) * f - t,
            g * m[1] * c[1] - l[1] * f - t,
        ];
        for row in &tau.values {
            for k in 0..2 {
                assert!((row[k] - want[k]).abs() < 1e-9, "{row:?} vs {want:?}");
            }
        }
    }

    #[test]
    fn unknown_body_and_empty_range_are_named() {
        let model = pendulum_model([1.0; 2], [0.5; 2], [0.25; 2]);
        let coords = table(&["q1", "q2"], 10, 0.01, &[0.0, 0.0], false);
        let loads = ExternalLoads {
            name: "L".into(),
            forces: vec![ExternalForce {
                name: "right".into(),
                body: "calcn_r".into(),
                force_columns: [0, 0, 0],
                point_columns: None,
                torque_columns: None,
            }],
            data: table(&["f"], 10, 0.01, &[0.0], false),
            data_file: "mem".into(),
        };
        let e = inverse_dynamics(&model, &coords, Some(&loads), &IdSettings::default());
        let msg = e.unwrap_err().to_string();
        assert!(
            msg.contains("'right'") && msg.contains("'calcn_r'"),
            "{msg}"
        );
        let s = IdSettings {
            time_range: Some((5.0, 6.0)),
            ..Default::default()
        };
        let msg = inverse_dynamics(&model, &coords, None, &s)
            .unwrap_err()
            .to_string();
        assert!(msg.contains("time range"), "{msg}");
    }
}
