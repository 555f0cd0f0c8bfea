//! Half-gait-cycle walking problems on a sagittal muscle-driven model, as in Moco's
//! example2DWalking (Falisse; Umberger), built on [`MuscleDriven`] dynamics.
//!
//! One step is simulated and left/right symmetry closes the cycle: at `t_f` every right-side
//! state equals the initial left-side one and vice versa (`_r` ↔ `_l` in the name), the other
//! coordinate values and speeds are periodic except `pelvis_tx` (which advances), its speed is
//! periodic, and so are the non-muscle actuator controls ([`symmetry_pairs`]).
//!
//! * Tracking: `w_s ∫ Σ (x_i − r_i)² dt` over coordinate values and speeds (reference
//!   low-passed as OpenSim's `TabOpLowPassFilter` does, speeds by differentiation,
//!   [`filtered_reference`]) + `w_e ∫ Σ u² dt` over excitations and actuator controls +
//!   `w_g ∫ Σ_sides s_g ‖P(F_model − F_ref)‖² dt` with `P` the projection onto the sagittal
//!   plane, over a fixed time range.
//! * Prediction: `w_e/Δx ∫ Σ |u|³ dt`, average pelvis speed constraint, free final time.

use crate::dynamics::musculoskeletal::{MuscleDriven, MuscleDrivenError};
use crate::model::Model;
use crate::ocp::{Bounds, Constraint, Exponent, Goal, GoalKind, NoTerms, Pair, Phase};
use crate::tools::inverse_dynamics::smoothing::{derivatives_5pt, lowpass_iir3, pad_odd};
use crate::trajectory::Trajectory;
use std::sync::Arc;

/// A walking phase on muscle-driven dynamics.
pub type WalkingPhase = Phase<MuscleDriven, NoTerms>;

/// Contact spheres of each foot and the GRF columns they are compared with.
#[derive(Clone, Debug, PartialEq)]
pub struct Feet {
    /// Right-foot sphere names.
    pub right: Vec<String>,
    /// Left-foot sphere names.
    pub left: Vec<String>,
}

impl Feet {
    /// The 2D gait model's spheres (`contactHeel_r`, `contactFront_r`, …).
    pub fn gait2d() -> Self {
        Self {
            right: vec!["contactHeel_r".into(), "contactFront_r".into()],
            left: vec!["contactHeel_l".into(), "contactFront_l".into()],
        }
    }
}

/// Muscle-driven dynamics with one contact group per foot (`right`, `left`).
pub fn dynamics(model: Arc<Model>, feet: &Feet) -> Result<MuscleDriven, MuscleDrivenError> {
    let r: Vec<&str> = feet.right.iter().map(String::as_str).collect();
    let l: Vec<&str> = feet.left.iter().map(String::as_str).collect();
    MuscleDriven::new(model)?
        .with_contact_group("right", &r)?
        .with_contact_group("left", &l)
}

/// The mirror of a name: `_r` ↔ `_l` swapped (unchanged when it has neither).
pub fn mirror(name: &str) -> String {
    const TMP: &str = "\u{1}";
    name.replace("_r", TMP)
        .replace("_l", "_r")
        .replace(TMP, "_l")
}

/// Left/right symmetry pairs of a walking phase (see the module docs): every coordinate
/// value and speed (mirrored when sided, else periodic; `forward` coordinate value excluded),
/// every activation and fibre state mirrored, and every non-muscle actuator control.
pub fn symmetry_pairs(dynamics: &MuscleDriven, forward: &str) -> (Vec<Pair>, Vec<Pair>) {
    use crate::ocp::PhaseDynamics;
    let forward_value = format!("{forward}/value");
    let mut states = Vec::new();
    for i in 0..dynamics.nx() {
        let n = dynamics.state_name(i);
        if n.ends_with(&forward_value) {
            continue;
        }
        states.push(Pair::new(&n, &mirror(&n), 1.0));
    }
    let m = dynamics.model();
    let controls = (0..m.actuators.len())
        .map(|k| {
            let n = dynamics.control_name(m.nm() + k);
            Pair::new(&n, &mirror(&n), 1.0)
        })
        .collect();
    (states, controls)
}

/// Coordinate references as MocoTrack prepares them: each column padded by half its length
/// (odd reflection) and low-passed at `cutoff` Hz (OpenSim's 3rd-order zero-lag IIR), then
/// value and speed (5-point central differences) columns named
/// `<path>/value`, `<path>/speed` for every model coordinate found in `coords`.
pub fn filtered_reference(
    dynamics: &MuscleDriven,
    coords: &Trajectory,
    cutoff: f64,
) -> Result<Trajectory, String> {
    let n = coords.time.len();
    if n < 8 {
        return Err(format!("reference has {n} rows; at least 8 are needed"));
    }
    let dt = (coords.time[n - 1] - coords.time[0]) / (n - 1) as f64;
    let pad = n / 2;
    let m = dynamics.model();
    let mut labels = Vec::new();
    let mut cols: Vec<Vec<f64>> = Vec::new();
    for i in 0..m.nq() {
        let path = dynamics.coordinate_path(i);
        let value = format!("{path}/value");
        let Some(c) = coords.column(&value) else {
            continue;
        };
        let f = lowpass_iir3(&pad_odd(&c, pad), dt, cutoff);
        let speed = (0..n).map(|k| derivatives_5pt(&f, k + pad, dt).0).collect();
        cols.push(f[pad..pad + n].to_vec());
        cols.push(speed);
        labels.push(value);
        labels.push(format!("{path}/speed"));
    }
    if labels.is_empty() {
        return Err("no model coordinate has a column in the reference".into());
    }
    let values = (0..n)
        .map(|k| cols.iter().map(|c| c[k]).collect())
        .collect();
    Ok(Trajectory {
        name: "reference".into(),
        in_degrees: false,
        time: coords.time.clone(),
        labels,
        values,
    })
}

/// Goal and bound settings of a walking problem.
#[derive(Clone, Debug, PartialEq)]
pub struct WalkingOptions {
    /// Coordinate bounds `(coordinate name, lo, hi)` (SI, radians).
    pub bounds: Vec<(String, f64, f64)>,
    /// Effort weight.
    pub effort_weight: f64,
    /// Forward coordinate (excluded from value symmetry; speed constraint in prediction).
    pub forward: String,
}

impl WalkingOptions {
    /// The bounds of Moco's example2DWalking (issue #6): pelvis_tilt ∈ [−20°, −10°],
    /// pelvis_tx ∈ [0, 1] m, pelvis_ty ∈ [0.75, 1.25] m, hip flexion ∈ [−10°, 60°],
    /// knee ∈ [−50°, 0°], ankle ∈ [−15°, 25°], lumbar ∈ [0°, 20°]; effort weight 10.
    pub fn gait2d() -> Self {
        let d = std::f64::consts::PI / 180.0;
        let mut bounds = vec![
            ("pelvis_tilt".to_string(), -20.0 * d, -10.0 * d),
            ("pelvis_tx".into(), 0.0, 1.0),
            ("pelvis_ty".into(), 0.75, 1.25),
            ("lumbar".into(), 0.0, 20.0 * d),
        ];
        for s in ["r", "l"] {
            bounds.push((format!("hip_flexion_{s}"), -10.0 * d, 60.0 * d));
            bounds.push((format!("knee_angle_{s}"), -50.0 * d, 0.0));
            bounds.push((format!("ankle_angle_{s}"), -15.0 * d, 25.0 * d));
        }
        Self {
            bounds,
            effort_weight: 10.0,
            forward: "pelvis_tx".into(),
        }
    }
}

/// The phase with default bounds, the coordinate bounds of `opts` and the symmetry
/// constraints; no goals yet.
pub fn base_phase(
    name: &str,
    dynamics: MuscleDriven,
    opts: &WalkingOptions,
) -> Result<WalkingPhase, String> {
    let defaults = dynamics.default_bounds();
    let m = dynamics.model();
    let mut coord_bounds = Vec::new();
    for (c, lo, hi) in &opts.bounds {
        let i = m
            .coordinate_index(c)
            .ok_or_else(|| format!("bounds: the model has no coordinate '{c}'"))?;
        coord_bounds.push((format!("{}/value", dynamics.coordinate_path(i)), *lo, *hi));
    }
    let fwd = m
        .coordinate_index(&opts.forward)
        .ok_or_else(|| format!("the model has no forward coordinate '{}'", opts.forward))?;
    let fwd_path = dynamics.coordinate_path(fwd).to_string();
    let (states, controls) = symmetry_pairs(&dynamics, &fwd_path);
    let mut phase = Phase::new(name, dynamics, NoTerms);
    for (n, b) in defaults {
        phase = phase.bounds(&n, b);
    }
    for (n, lo, hi) in coord_bounds {
        phase = phase.bounds(&n, Bounds::new(lo, hi));
    }
    let pairs = states.into_iter().chain(controls).collect();
    Ok(phase.constraint(Constraint::Periodicity { pairs }))
}

/// An effort goal over the excitations and actuator controls.
pub fn effort_goal(dynamics: &MuscleDriven, weight: f64, exponent: Exponent) -> Goal {
    let controls = dynamics
        .effort_controls()
        .into_iter()
        .map(|n| (n, 1.0))
        .collect();
    Goal {
        name: "effort".into(),
        weight,
        kind: GoalKind::Effort {
            exponent,
            controls,
            divide_by_displacement: None,
        },
    }
}

/// `w ∫ Σ_i q̈_i² dt` over the acceleration controls of the implicit multibody dynamics.
pub fn acceleration_goal(dynamics: &MuscleDriven, weight: f64) -> Goal {
    Goal {
        name: "acceleration".into(),
        weight,
        kind: GoalKind::Effort {
            exponent: Exponent::Two,
            controls: dynamics
                .acceleration_controls()
                .into_iter()
                .map(|n| (n, 1.0))
                .collect(),
            divide_by_displacement: None,
        },
    }
}

/// Sagittal GRF tracking: `(fx, fy)` of each foot group against the reference columns
/// `ground_force_<side>_vx|vy`, every term scaled by `scale`.
pub fn grf_goal(weight: f64, reference: Trajectory, scale: f64) -> Goal {
    let mut outputs = Vec::new();
    for (group, side) in [("right", "r"), ("left", "l")] {
        for axis in ["x", "y"] {
            outputs.push((
                format!("{group}/force_{axis}"),
                format!("ground_force_{side}_v{axis}"),
                scale,
            ));
        }
    }
    Goal::output_tracking(weight, reference, outputs).named("contact")
}

/// Inputs of a tracking problem.
#[derive(Clone, Debug)]
pub struct TrackingInputs {
    /// Coordinate reference (radians / metres; OpenSim column paths or short names).
    pub coordinates: Trajectory,
    /// Low-pass cut-off of the reference (Hz).
    pub cutoff: f64,
    /// State tracking weight (values and speeds).
    pub state_weight: f64,
    /// Measured GRF (`ground_force_<side>_vx|vy` columns) and its goal weight.
    pub grf: Option<(Trajectory, f64)>,
}

/// Moco's tracking problem: state tracking (values and speeds of the filtered reference),
/// effort `Σ u²`, sagittal GRF tracking divided by body weight `m g` (g = 9.80665 m/s²,
/// MocoContactTrackingGoal), symmetry; time fixed to the reference's range. Also returns
/// the processed reference (a guess for the states).
pub fn tracking_phase(
    dynamics: MuscleDriven,
    inputs: &TrackingInputs,
    opts: &WalkingOptions,
) -> Result<(WalkingPhase, Trajectory), String> {
    let reference = filtered_reference(&dynamics, &inputs.coordinates, inputs.cutoff)?;
    let (t0, tf) = (reference.time[0], *reference.time.last().expect("rows"));
    let weight_n = dynamics.model().skeleton.total_mass() * 9.80665;
    let effort = effort_goal(&dynamics, opts.effort_weight, Exponent::Two);
    let mut phase = base_phase("tracking", dynamics, opts)?
        .time(Bounds::fixed(t0), Bounds::fixed(tf))
        .goal(Goal::state_tracking(inputs.state_weight, reference.clone()))
        .goal(effort);
    if let Some((grf, w)) = &inputs.grf {
        phase = phase.goal(grf_goal(*w, grf.clone(), 1.0 / weight_n));
    }
    Ok((phase, reference))
}

/// Moco's prediction problem: effort `Σ |u|³` divided by the forward displacement, average
/// forward speed `speed` (m/s) as a constraint, symmetry, `t_0 = 0`, `t_f ∈ final_time`.
pub fn prediction_phase(
    dynamics: MuscleDriven,
    speed: f64,
    final_time: Bounds,
    opts: &WalkingOptions,
) -> Result<WalkingPhase, String> {
    let m = dynamics.model();
    let fwd = m
        .coordinate_index(&opts.forward)
        .ok_or_else(|| format!("the model has no forward coordinate '{}'", opts.forward))?;
    let fwd_value = format!("{}/value", dynamics.coordinate_path(fwd));
    let effort = effort_goal(&dynamics, opts.effort_weight, Exponent::Three)
        .divided_by_displacement(&fwd_value);
    Ok(base_phase("prediction", dynamics, opts)?
        .time(Bounds::fixed(0.0), final_time)
        .goal(effort)
        .constraint(Constraint::AverageSpeed {
            state: fwd_value,
            speed,
        }))
}

/// Contact forces of a solution table (`traj` from the transcription: states then controls
/// per row) in OpenSim external-loads naming: `ground_force_r_vx|vy|vz`,
/// `ground_force_l_vx|vy|vz` (N, force of the ground on each foot), from the `right`/`left`
/// output groups of [`dynamics`].
pub fn grf_table(dynamics: &MuscleDriven, traj: &Trajectory) -> Trajectory {
    use crate::ocp::PhaseDynamics;
    let (nx, nu) = (dynamics.nx(), dynamics.nu());
    let mut y = vec![0.0; dynamics.n_outputs()];
    let values = traj
        .values
        .iter()
        .map(|row| {
            dynamics.outputs(&row[..nx], &row[nx..nx + nu], &[], &mut y);
            y[..6].to_vec()
        })
        .collect();
    let labels = ["r", "l"]
        .iter()
        .flat_map(|s| ["x", "y", "z"].map(|a| format!("ground_force_{s}_v{a}")))
        .collect();
    Trajectory {
        name: "grf".into(),
        in_degrees: false,
        time: traj.time.clone(),
        labels,
        values,
    }
}

/// The whole-body metabolic rate (W) along a solution table (as [`grf_table`]), when the
/// dynamics has a metabolics model: `metabolics/total_metabolic_rate` (basal included), then
/// `metabolics/<muscle>` for each muscle.
pub fn metabolics_table(dynamics: &MuscleDriven, traj: &Trajectory) -> Option<Trajectory> {
    use crate::ocp::PhaseDynamics;
    dynamics.metabolics()?;
    let (nx, nu, ny) = (dynamics.nx(), dynamics.nu(), dynamics.n_outputs());
    let mut y = vec![0.0; ny];
    let mut each = Vec::new();
    let values = traj
        .values
        .iter()
        .map(|row| {
            let (x, u) = (&row[..nx], &row[nx..nx + nu]);
            dynamics.outputs(x, u, &[], &mut y);
            dynamics.muscle_metabolic_rates(x, u, &mut each);
            std::iter::once(y[ny - 1])
                .chain(each.iter().copied())
                .collect()
        })
        .collect();
    let muscles = dynamics.model().muscles.muscles.iter();
    let labels = std::iter::once(MuscleDriven::METABOLIC_RATE.to_string())
        .chain(muscles.map(|m| format!("metabolics/{}", m.name())))
        .collect();
    Some(Trajectory {
        name: "metabolics".into(),
        in_degrees: false,
        time: traj.time.clone(),
        labels,
        values,
    })
}
