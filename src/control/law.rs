//! The feedback laws of eqs. 4.6 / 4.11 (straight line) and 6.7 (curvilinear).

use nalgebra::DVector;

use super::ControlError;
use crate::plant::{Path, Plant, PlantState};

/// The default input saturation, ±30° (the experiments of §§4.5, 6.5 and the listings'
/// `INPUTSAT` = 0.5236).
pub const DEFAULT_SATURATION: f64 = std::f64::consts::FRAC_PI_6;

/// The listings' integrator dead band: d is integrated only while |d| > 0.2 mm.
pub const DEFAULT_DEAD_BAND: f64 = 0.2;

/// State-feedback gains: k_φ (rad/rad), k_d (rad/mm) and, optionally, the integral gain
/// k_i (rad/(mm·s)). Without k_i the law and the analysis use the plant state (φ, d)
/// only; with it, the state (φ, d, h).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    pub k_phi: f64,
    pub k_d: f64,
    pub k_i: Option<f64>,
}

impl Gains {
    /// Gains from `[k_φ, k_d]` or `[k_φ, k_d, k_i]`, each finite.
    pub fn from_slice(values: &[f64]) -> Result<Self, ControlError> {
        const NAMES: [&str; 3] = ["k_phi", "k_d", "k_i"];
        if !(2..=3).contains(&values.len()) {
            return Err(ControlError::GainCount(values.len()));
        }
        if let Some((name, value)) = NAMES.iter().zip(values).find(|(_, v)| !v.is_finite()) {
            return Err(ControlError::NonFiniteGain {
                name,
                value: *value,
            });
        }
        Ok(Self {
            k_phi: values[0],
            k_d: values[1],
            k_i: values.get(2).copied(),
        })
    }

    /// The gain row k of u = −k x, of length 2 or 3.
    pub fn row(&self) -> DVector<f64> {
        let mut k = vec![self.k_phi, self.k_d];
        k.extend(self.k_i);
        DVector::from_vec(k)
    }
}

/// Anti-windup of the integral state while the input is saturated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AntiWindup {
    /// No anti-windup: h integrates d whatever the saturation, as in the thesis.
    #[default]
    Off,
    /// Conditional integration: while the input is saturated, h is frozen whenever
    /// integrating would drive the unsaturated command further past the limit (the
    /// integral's contribution −k_i h changes at the rate −k_i d).
    Conditional,
}

/// One output of the law: the saturated input θ (rad), the command before saturation,
/// whether it was saturated, and whether h integrates over the coming control step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    pub theta: f64,
    pub unsaturated: f64,
    pub saturated: bool,
    pub integrate: bool,
}

/// The push law θ = −k_φ (φ − φ_ref) − k_d d − k_i h + θ_ss, saturated at ±limit.
///
/// Straight line (eqs. 4.6, 4.11): φ_ref = θ_ss = 0. Curvilinear (eqs. 6.5–6.7):
/// θ_ss = δ/ρ and φ_ref = −δ/ρ, so that the linearized closed loop is eq. 6.8 (the
/// thesis writes u = k1 e_φ + k2 e_ρ + θ_ss with e = reference − state; the gains here
/// carry the sign of eq. 4.6, as the listings do). The integral h = ∫ d dt is a state of
/// the simulated plant (eq. 4.7), integrated exactly by RK4; eq. 4.11's Σ e_d Δt is the
/// rectangle rule for the same integral.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PushLaw {
    gains: Gains,
    phi_ref: f64,
    theta_ss: f64,
    limit: f64,
    dead_band: f64,
    anti_windup: AntiWindup,
}

impl PushLaw {
    /// The law of eq. 4.6 for the straight line, with the defaults: ±30° saturation, the
    /// 0.2 mm dead band and no anti-windup.
    pub fn straight_line(gains: Gains) -> Self {
        Self {
            gains,
            phi_ref: 0.0,
            theta_ss: 0.0,
            limit: DEFAULT_SATURATION,
            dead_band: DEFAULT_DEAD_BAND,
            anti_windup: AntiWindup::Off,
        }
    }

    /// The law of eq. 6.7 for the arc of `plant`, with the feed-forward of eqs. 6.5, 6.6;
    /// the straight-line law when the plant's path is a line.
    pub fn for_plant(plant: &Plant, gains: Gains) -> Self {
        let law = Self::straight_line(gains);
        match plant.path() {
            Path::Line => law,
            Path::Arc { rho, .. } => {
                let ratio = plant.delta() / rho;
                Self {
                    phi_ref: -ratio,
                    theta_ss: ratio,
                    ..law
                }
            }
        }
    }

    /// Saturate the input at ±`limit` rad, 0 < limit ≤ π/2.
    pub fn with_saturation(self, limit: f64) -> Result<Self, ControlError> {
        if !(limit.is_finite() && limit > 0.0 && limit <= std::f64::consts::FRAC_PI_2) {
            return Err(ControlError::BadSaturation(limit));
        }
        Ok(Self { limit, ..self })
    }

    /// Integrate d only while |d| > `band` mm (0 integrates always).
    pub fn with_dead_band(self, band: f64) -> Result<Self, ControlError> {
        if !(band.is_finite() && band >= 0.0) {
            return Err(ControlError::BadDeadBand(band));
        }
        Ok(Self {
            dead_band: band,
            ..self
        })
    }

    /// Replace the linearized feed-forward of eqs. 6.5, 6.6 (θ_ss = δ/ρ, φ_ref = −δ/ρ) by
    /// the nonlinear model's exact steady state on the arc: with φ + θ = 0 the contact
    /// moves along the tangent, and φ̇ = 0 in eq. 2.25 needs sin θ_ss = δ/ρ, so
    /// θ_ss = asin(δ/ρ), φ_ref = −θ_ss. The two agree to O((δ/ρ)³); at the pushing angles
    /// of tight arcs the linear one leaves a steady error that high gains amplify. The
    /// straight line is unchanged (both are 0). δ/ρ ≥ 1 (no steady state) keeps the
    /// linear values.
    pub fn with_exact_feed_forward(self) -> Self {
        let ratio = self.theta_ss;
        if ratio == 0.0 || ratio.abs() >= 1.0 {
            return self;
        }
        let exact = ratio.asin();
        Self {
            phi_ref: -exact,
            theta_ss: exact,
            ..self
        }
    }

    /// Choose the anti-windup.
    pub fn with_anti_windup(self, anti_windup: AntiWindup) -> Self {
        Self {
            anti_windup,
            ..self
        }
    }

    /// The reference φ_ref (eq. 6.6) and feed-forward θ_ss (eq. 6.5), in rad.
    pub fn feed_forward(&self) -> (f64, f64) {
        (self.phi_ref, self.theta_ss)
    }

    /// The gains.
    pub fn gains(&self) -> Gains {
        self.gains
    }

    /// The saturation limit in rad.
    pub fn limit(&self) -> f64 {
        self.limit
    }

    /// The unsaturated command for the state.
    pub fn unsaturated(&self, state: &PlantState) -> f64 {
        let Gains { k_phi, k_d, k_i } = self.gains;
        -k_phi * (state.phi - self.phi_ref) - k_d * state.d - k_i.unwrap_or(0.0) * state.h
            + self.theta_ss
    }

    /// The command for the state: saturate, then decide whether h integrates.
    pub fn command(&self, state: &PlantState) -> Command {
        let unsaturated = self.unsaturated(state);
        let theta = unsaturated.clamp(-self.limit, self.limit);
        let saturated = theta != unsaturated;
        let k_i = self.gains.k_i.unwrap_or(0.0);
        let outside_band = state.d.abs() > self.dead_band;
        let winding_up = saturated && (-k_i * state.d) * unsaturated.signum() > 0.0;
        let integrate =
            outside_band && !(self.anti_windup == AntiWindup::Conditional && winding_up);
        Command {
            theta,
            unsaturated,
            saturated,
            integrate,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(phi: f64, d: f64, h: f64) -> PlantState {
        PlantState { phi, d, h, s: 0.0 }
    }

    #[test]
    fn straight_line_law_is_eq_4_6() {
        let gains = Gains::from_slice(&[-10.0, -0.07, -0.0007]).unwrap();
        let law = PushLaw::straight_line(gains).with_saturation(1.5).unwrap();
        let c = law.command(&state(0.01, 2.0, 30.0));
        assert!((c.theta - (0.1 + 0.14 + 0.021)).abs() < 1e-15);
        assert!(!c.saturated && c.integrate);
    }

    #[test]
    fn curvilinear_feed_forward_holds_the_steady_state() {
        // At φ = −δ/ρ, d = h = 0 the command is θ_ss = δ/ρ (eqs. 6.5, 6.6).
        let plant = Plant::curvilinear(10.0, 35.0, 200.0, [0.0, 0.0]).unwrap();
        let law = PushLaw::for_plant(&plant, Gains::from_slice(&[-10.0, -0.1, -0.001]).unwrap());
        let c = law.command(&state(-35.0 / 200.0, 0.0, 0.0));
        assert!((c.theta - 0.175).abs() < 1e-15);
        assert!(!c.integrate, "d = 0 lies in the dead band");
    }

    #[test]
    fn saturation_dead_band_and_anti_windup() {
        let gains = Gains::from_slice(&[-10.0, -0.07, -0.0007]).unwrap();
        let law = PushLaw::straight_line(gains);
        let big = law.command(&state(0.5, 20.0, 0.0));
        assert_eq!(big.theta, DEFAULT_SATURATION);
        assert!(
            big.saturated && big.integrate,
            "the thesis integrates while saturated"
        );
        let clamped = law
            .with_anti_windup(AntiWindup::Conditional)
            .command(&state(0.5, 20.0, 0.0));
        assert!(clamped.saturated && !clamped.integrate);
        // Saturated, but integrating d pulls the command back: keep integrating.
        let unwinding = law
            .with_anti_windup(AntiWindup::Conditional)
            .command(&state(0.5, -2.0, 0.0));
        assert!(unwinding.saturated && unwinding.integrate);
        assert!(!law.command(&state(0.0, 0.1, 0.0)).integrate);
        assert!(
            law.with_dead_band(0.0)
                .unwrap()
                .command(&state(0.0, 0.1, 0.0))
                .integrate
        );
    }

    #[test]
    fn refuses_bad_settings() {
        assert_eq!(Gains::from_slice(&[1.0]), Err(ControlError::GainCount(1)));
        assert!(matches!(
            Gains::from_slice(&[1.0, f64::NAN]),
            Err(ControlError::NonFiniteGain { name: "k_d", .. })
        ));
        assert!(Gains::from_slice(&[1.0, 2.0, f64::INFINITY]).is_err());
        let law = PushLaw::straight_line(Gains::from_slice(&[1.0, 2.0]).unwrap());
        assert!(law.with_saturation(0.0).is_err());
        assert!(law.with_saturation(2.0).is_err());
        assert!(law.with_dead_band(-1.0).is_err());
    }
}
