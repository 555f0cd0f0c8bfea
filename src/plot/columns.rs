//! What a trajectory column holds, from its label (OpenSim paths or built-in short names).

/// The quantity a column holds.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// Coordinate value (rad or m).
    Value,
    /// Coordinate speed (rad/s or m/s).
    Speed,
    /// Muscle activation (0–1).
    Activation,
    /// Control: a muscle's excitation or an actuator's control.
    Control,
    /// Anything else (tendon states, multipliers, …): not plotted.
    Other,
}

/// A classified column: which coordinate/muscle/actuator, and what quantity.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Column {
    /// Coordinate, muscle or actuator name (`knee_angle_r`, `soleus_r`, `0`).
    pub name: String,
    /// What it holds.
    pub quantity: Quantity,
}

impl Column {
    fn new(name: &str, quantity: Quantity) -> Self {
        Self {
            name: name.to_string(),
            quantity,
        }
    }
}

/// Classify a column label.
///
/// OpenSim: `/jointset/<j>/<c>/value|speed`, `/forceset/<m>/activation`, `/forceset/<a>`.
/// Built-in models: `theta`/`q<i>` values, `theta_dot`/`qdot<i>` speeds, `a<i>` activations,
/// `u<i>`/`torque` controls; any other bare name is a coordinate value (legacy OpenSim
/// `.mot` files), `<c>_u`/`<c>_speed` a speed.
pub fn classify(label: &str) -> Column {
    if let Some(rest) = label.strip_prefix("/jointset/") {
        let parts: Vec<&str> = rest.split('/').collect();
        return match parts.as_slice() {
            [_, c, "value"] => Column::new(c, Quantity::Value),
            [_, c, "speed"] => Column::new(c, Quantity::Speed),
            _ => Column::new(label, Quantity::Other),
        };
    }
    if let Some(rest) = label.strip_prefix("/forceset/") {
        let parts: Vec<&str> = rest.split('/').collect();
        return match parts.as_slice() {
            [m, "activation"] => Column::new(m, Quantity::Activation),
            [a] => Column::new(a, Quantity::Control),
            _ => Column::new(label, Quantity::Other),
        };
    }
    let numbered = |prefix: &str| {
        label
            .strip_prefix(prefix)
            .filter(|n| !n.is_empty() && n.chars().all(|c| c.is_ascii_digit()))
    };
    if let Some(i) = numbered("qdot") {
        return Column::new(&format!("q{i}"), Quantity::Speed);
    }
    if let Some(i) = numbered("a") {
        return Column::new(i, Quantity::Activation);
    }
    if let Some(i) = numbered("u") {
        return Column::new(i, Quantity::Control);
    }
    if label == "torque" {
        return Column::new(label, Quantity::Control);
    }
    for suffix in ["_dot", "_speed", "_u"] {
        if let Some(c) = label.strip_suffix(suffix) {
            return Column::new(c, Quantity::Speed);
        }
    }
    if label == "time" || label.contains('/') {
        return Column::new(label, Quantity::Other);
    }
    Column::new(label, Quantity::Value)
}

/// Whether a coordinate is a translation when no model says so: OpenSim's `_tx/_ty/_tz`
/// naming convention.
pub(crate) fn looks_translational(coordinate: &str) -> bool {
    ["_tx", "_ty", "_tz"]
        .iter()
        .any(|s| coordinate.ends_with(s))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn opensim_and_builtin_labels() {
        let c = |l: &str| classify(l);
        assert_eq!(
            c("/jointset/knee_r/knee_angle_r/value"),
            Column::new("knee_angle_r", Quantity::Value)
        );
        assert_eq!(
            c("/jointset/groundPelvis/pelvis_tx/speed"),
            Column::new("pelvis_tx", Quantity::Speed)
        );
        assert_eq!(
            c("/forceset/soleus_r/activation"),
            Column::new("soleus_r", Quantity::Activation)
        );
        assert_eq!(
            c("/forceset/soleus_r"),
            Column::new("soleus_r", Quantity::Control)
        );
        assert_eq!(
            c("/forceset/soleus_r/normalized_tendon_force").quantity,
            Quantity::Other
        );
        assert_eq!(c("theta"), Column::new("theta", Quantity::Value));
        assert_eq!(c("theta_dot"), Column::new("theta", Quantity::Speed));
        assert_eq!(c("qdot1"), Column::new("q1", Quantity::Speed));
        assert_eq!(c("q1"), Column::new("q1", Quantity::Value));
        assert_eq!(c("a3"), Column::new("3", Quantity::Activation));
        assert_eq!(c("u2"), Column::new("2", Quantity::Control));
        assert_eq!(c("torque"), Column::new("torque", Quantity::Control));
        assert!(looks_translational("pelvis_ty") && !looks_translational("pelvis_tilt"));
    }
}
