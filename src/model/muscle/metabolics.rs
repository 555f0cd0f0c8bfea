//! Muscle metabolic rate of Bhargava et al. (2004, J Biomech 37:81–88), with the smooth
//! (tanh) switches of Moco's `Bhargava2004SmoothedMuscleMetabolics` (Falisse et al. 2019,
//! J R Soc Interface 16:20190402) so that it can be an optimisation goal.
//!
//! Per muscle, with excitation `e`, activation `a`, muscle mass `m`, slow-twitch fraction `r`,
//! fibre velocity `v` (m/s, > 0 lengthening), active fibre force `F_a = F0 a f_L f_V`,
//! total fibre force `F = F_a + F_p` (passive elastic plus damping) and the isometric force
//! `F_iso = F0 a f_L` (all W, N, m/s):
//!
//! ```text
//! s = r sin(π e / 2),  f = (1 − r)(1 − cos(π e / 2))
//! Ȧ = m (A_s s + A_f f)                          activation heat, A_s = 40, A_f = 133 W/kg
//! Ṁ = m g(ℓ̃M) (M_s s + M_f f)                   maintenance heat, M_s = 74, M_f = 111 W/kg
//! Ṡ = −α v,   α = 0.25 F when shortening, 0 when lengthening
//!             (force-dependent form: 0.16 F_iso + 0.18 F shortening, 0.157 F lengthening)
//! Ẇ = −F_a v                                     mechanical work rate of the fibre
//! Ṡ ← Ṡ − min(0, Ȧ + Ṁ + Ṡ + Ẇ)                   total power is not negative
//! H = max(Ȧ + Ṁ + Ṡ, 1 W/kg · m)                 minimum heat rate per muscle (Umberger 2003)
//! Ė = H + Ẇ
//! ```
//!
//! `g(ℓ̃M)` is the piecewise-linear length dependence through (0, 0.5), (0.5, 0.5), (1, 1),
//! (1.5, 0), (10, 0), as in OpenSim. Every switch `c ≤ 0 ? L : R` is smoothed as
//! `L + (R − L)(½ + ½ tanh(b c))` with `b` = 10 (s/m for the velocity switches, 1/W for the
//! power and heat-rate ones), OpenSim's defaults; the fibre-velocity conditions use
//! `v + 10⁻¹⁶` as OpenSim does. The muscle mass defaults to `F0 / σ · ρ · ℓ0` with specific
//! tension σ = 0.25 MPa and density ρ = 1059.7 kg/m³. The whole-body total adds the basal
//! rate `1.2 W/kg · M_body` (exponent 1). Checked against OpenSim 4.6 in
//! `tests/osim_oracle.rs` (fixtures from `tests/oracle/metabolics_oracle.py`).

use super::hill::MuscleOutputs;
use super::math::{cos, re, sin, tanh};
use super::params::MuscleParams;
use crate::scalar::Real;

/// Specific tension of mammalian muscle (Pa), OpenSim's default.
pub const SPECIFIC_TENSION: f64 = 0.25e6;
/// Density of muscle (kg/m³), OpenSim's default.
pub const DENSITY: f64 = 1059.7;

/// Per-muscle constants of the model.
#[derive(Clone, Debug, PartialEq)]
pub struct MetabolicMuscle {
    /// Fraction of slow-twitch fibres `r` ∈ [0, 1] (default 0.5).
    pub slow_twitch_ratio: f64,
    /// Muscle mass `m` (kg).
    pub mass: f64,
    /// `(A_s, A_f)` activation heat constants (W/kg).
    pub activation_constants: (f64, f64),
    /// `(M_s, M_f)` maintenance heat constants (W/kg).
    pub maintenance_constants: (f64, f64),
}

impl MetabolicMuscle {
    /// Bhargava's constants, slow-twitch ratio 0.5 and the mass from `F0`, `ℓ0`.
    pub fn from_params(p: &MuscleParams) -> Self {
        Self {
            slow_twitch_ratio: 0.5,
            mass: p.max_isometric_force / SPECIFIC_TENSION * DENSITY * p.optimal_fiber_length,
            activation_constants: (40.0, 133.0),
            maintenance_constants: (74.0, 111.0),
        }
    }
}

/// The parts of one muscle's rate (W).
#[derive(Clone, Copy, Debug)]
pub struct MetabolicRates<T> {
    /// Activation heat rate Ȧ.
    pub activation: T,
    /// Maintenance heat rate Ṁ.
    pub maintenance: T,
    /// Shortening/lengthening heat rate Ṡ (after the non-negative-power correction).
    pub shortening: T,
    /// Mechanical work rate Ẇ.
    pub mechanical_work: T,
    /// Ė = H + Ẇ, with the minimum heat rate applied to H.
    pub total: T,
}

/// The model's settings for a set of muscles (OpenSim's defaults by [`Bhargava2004::new`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Bhargava2004 {
    /// One entry per muscle of the model, in model order.
    pub muscles: Vec<MetabolicMuscle>,
    /// `α = 0.16 F_iso + 0.18 F` (shortening) / `0.157 F` (lengthening) instead of `0.25 F` / 0.
    pub force_dependent_shortening: bool,
    /// Count negative fibre work (`Ẇ = −F_a v` always) rather than only positive work.
    pub include_negative_work: bool,
    /// Raise Ṡ so that a muscle's total power is not negative.
    pub forbid_negative_total_power: bool,
    /// Heat rate at least 1 W/kg per muscle.
    pub minimum_heat_rate: bool,
    /// Smoothing of the fibre-velocity switches (s/m).
    pub velocity_smoothing: f64,
    /// Smoothing of the non-negative-power switch (1/W).
    pub power_smoothing: f64,
    /// Smoothing of the minimum-heat-rate switch (1/W).
    pub heat_rate_smoothing: f64,
    /// Basal rate coefficient (W/kg) and exponent on the body mass.
    pub basal: (f64, f64),
}

/// `c ≤ 0 ? left : right`, smoothed with `tanh(b c)`. Beyond |b c| = 20 the step is ±1 to
/// machine precision (its slope is below 2·10⁻¹⁷) and is taken as a constant, because the
/// dual numbers' `tanh` overflows (sinh/cosh) for arguments past ~710.
#[inline]
fn switch<T: Real>(c: T, left: T, right: T, b: f64) -> T {
    let x = c * T::c(b);
    let t = match re(x) {
        r if r > 20.0 => T::c(1.0),
        r if r < -20.0 => T::c(-1.0),
        _ => tanh(x),
    };
    let step = T::c(0.5) + T::c(0.5) * t;
    left + (right - left) * step
}

/// OpenSim's fibre-length dependence of the maintenance heat (piecewise linear).
#[inline]
fn length_dependence<T: Real>(l: T) -> T {
    let x = re(l);
    if x < 0.5 {
        T::c(0.5)
    } else if x < 1.0 {
        l
    } else if x < 1.5 {
        T::c(3.0) - l * T::c(2.0)
    } else {
        T::c(0.0)
    }
}

impl Bhargava2004 {
    /// OpenSim's defaults for every muscle in `params`.
    pub fn new<'a>(params: impl IntoIterator<Item = &'a MuscleParams>) -> Self {
        Self {
            muscles: params
                .into_iter()
                .map(MetabolicMuscle::from_params)
                .collect(),
            force_dependent_shortening: false,
            include_negative_work: true,
            forbid_negative_total_power: true,
            minimum_heat_rate: true,
            velocity_smoothing: 10.0,
            power_smoothing: 10.0,
            heat_rate_smoothing: 10.0,
            basal: (1.2, 1.0),
        }
    }

    /// Basal rate (W) of a body of mass `body_mass` (kg).
    pub fn basal_rate(&self, body_mass: f64) -> f64 {
        self.basal.0 * body_mass.powf(self.basal.1)
    }

    /// Rates of muscle `i` at excitation `e` and its outputs `o` (max isometric force `f0`).
    pub fn rates<T: Real>(
        &self,
        i: usize,
        e: T,
        o: &MuscleOutputs<T>,
        f0: f64,
    ) -> MetabolicRates<T> {
        let p = &self.muscles[i];
        let m = T::c(p.mass);
        let half_pi = std::f64::consts::FRAC_PI_2;
        let slow = sin(e * T::c(half_pi)) * T::c(p.slow_twitch_ratio);
        let fast = (T::c(1.0) - cos(e * T::c(half_pi))) * T::c(1.0 - p.slow_twitch_ratio);
        let (a_s, a_f) = p.activation_constants;
        let (m_s, m_f) = p.maintenance_constants;
        let activation = m * (slow * T::c(a_s) + fast * T::c(a_f));
        let g = length_dependence(o.norm_fiber_length);
        let maintenance = m * g * (slow * T::c(m_s) + fast * T::c(m_f));
        let v = o.fiber_velocity + T::c(1e-16);
        let f_active = o.active_fiber_force;
        let f_total = f_active + o.passive_fiber_force + o.damping_fiber_force;
        let b = self.velocity_smoothing;
        let alpha = if self.force_dependent_shortening {
            let f_iso = o.activation * o.active_force_length * T::c(f0);
            let short = f_iso * T::c(0.16) + f_total * T::c(0.18);
            switch(v, short, f_total * T::c(0.157), b)
        } else {
            switch(v, f_total * T::c(0.25), T::c(0.0), b)
        };
        let mut shortening = -(alpha * v);
        let work = -(f_active * o.fiber_velocity);
        let mechanical_work = if self.include_negative_work {
            work
        } else {
            switch(v, work, T::c(0.0), b)
        };
        if self.forbid_negative_total_power {
            let before = activation + maintenance + shortening + mechanical_work;
            shortening -= switch(-before, T::c(0.0), before, self.power_smoothing);
        }
        let mut heat = activation + maintenance + shortening;
        if self.minimum_heat_rate {
            heat = switch(m - heat, heat, m, self.heat_rate_smoothing);
        }
        MetabolicRates {
            activation,
            maintenance,
            shortening,
            mechanical_work,
            total: heat + mechanical_work,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::{first_derivative, Dual64};

    fn outputs<T: Real>(v: T) -> MuscleOutputs<T> {
        MuscleOutputs {
            activation: T::c(0.6),
            active_fiber_force: T::c(300.0) * (T::c(1.0) - v),
            passive_fiber_force: T::c(20.0),
            norm_fiber_length: T::c(1.1),
            fiber_velocity: v,
            active_force_length: T::c(0.9),
            ..MuscleOutputs::zeros()
        }
    }

    fn model() -> Bhargava2004 {
        let p = MuscleParams::new("m", 1000.0, 0.1, 0.2, 0.0);
        Bhargava2004::new([&p])
    }

    /// Isometric, fully excited muscle: no shortening heat or work, so
    /// Ė = m (A_s r + A_f (1 − r)) + m g(ℓ̃M) (M_s r + M_f (1 − r)) exactly.
    #[test]
    fn isometric_rate_is_activation_plus_maintenance_heat() {
        let b = model();
        let m = 1000.0 / SPECIFIC_TENSION * DENSITY * 0.1;
        let r = b.rates(0, 1.0, &outputs(0.0), 1000.0);
        let g = 3.0 - 2.0 * 1.1;
        let want = m * (0.5 * 40.0 + 0.5 * 133.0) + m * g * (0.5 * 74.0 + 0.5 * 111.0);
        assert!(
            (r.total - want).abs() < 1e-9 * want,
            "{} vs {want}",
            r.total
        );
        assert!(r.mechanical_work.abs() < 1e-12 && r.shortening.abs() < 1e-9);
    }

    /// Fast lengthening with little heat: the total power is held at ≈ 0, not negative.
    #[test]
    fn lengthening_power_is_not_negative() {
        let b = model();
        let r = b.rates(0, 0.05, &outputs(0.5), 1000.0);
        assert!(r.mechanical_work < -50.0);
        assert!(r.total > -0.1 && r.total < 0.5, "{}", r.total);
    }

    /// The derivative in the fibre velocity equals a central difference, on both sides of
    /// the switches.
    #[test]
    fn velocity_derivative_matches_finite_differences() {
        let b = model();
        for v0 in [-0.3, -0.01, 0.0, 0.02, 0.4] {
            let f = |v: f64| b.rates(0, 0.7, &outputs(v), 1000.0).total;
            let (_, d) = first_derivative(
                |v: Dual64| b.rates(0, Dual64::from(0.7), &outputs(v), 1000.0).total,
                v0,
            );
            let h = 1e-6;
            let fd = (f(v0 + h) - f(v0 - h)) / (2.0 * h);
            assert!(
                (d - fd).abs() < 1e-5 * (1.0 + fd.abs()),
                "v {v0}: {d} vs {fd}"
            );
        }
    }
}
