//! A sampled-data run: a controller samples the state every control step and its input is
//! held while RK4 advances the plant.

use super::{
    ContactHeading, Dynamics, HeldInput, Outline, Path, Plant, PlantError, PlantState,
    advance_held, pose_of,
};

/// The largest number of control steps one run may take (about 1 GB of samples).
pub(crate) const MAX_STEPS: f64 = 1e7;

/// The largest number of RK4 steps one run may take (minutes of computing).
pub(crate) const MAX_RK4_STEPS: f64 = 1e9;

/// How long to run, the control (sampling) step and the RK4 steps per control step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepConfig {
    duration: f64,
    control_dt: f64,
    substeps: usize,
}

impl StepConfig {
    /// `duration` and `control_dt` in seconds; `substeps` RK4 steps of `control_dt /
    /// substeps` each per control step.
    pub fn new(duration: f64, control_dt: f64, substeps: usize) -> Result<Self, PlantError> {
        for (name, value) in [("duration", duration), ("control step", control_dt)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(PlantError::BadTime { name, value });
            }
        }
        if substeps == 0 {
            return Err(PlantError::NoSubsteps);
        }
        // Bound the work as well as the memory: control steps and RK4 steps.
        let steps = (duration / control_dt).ceil();
        if steps > MAX_STEPS || steps * substeps as f64 > MAX_RK4_STEPS {
            return Err(PlantError::TooManySteps(steps, substeps));
        }
        Ok(Self {
            duration,
            control_dt,
            substeps,
        })
    }

    /// The number of control steps: the duration divided by the step, rounded up (a
    /// remainder within 1e-9 of a step is taken as rounding, not as one more step).
    pub fn steps(&self) -> usize {
        ((self.duration / self.control_dt) - 1e-9).ceil().max(1.0) as usize
    }

    pub fn control_dt(&self) -> f64 {
        self.control_dt
    }

    pub fn substeps(&self) -> usize {
        self.substeps
    }
}

/// One sample of a run: the state at time `t`, the input held from `t` to the next sample
/// (at the last sample, the input the controller would apply next) and the pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub t: f64,
    pub state: PlantState,
    pub input: HeldInput,
    pub pose: ContactHeading,
}

/// The samples of one run, first at t = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    pub path: Path,
    pub samples: Vec<Sample>,
}

impl Trajectory {
    /// The object's outline placed at every sample.
    pub fn outlines(&self, outline: &Outline) -> Vec<Vec<[f64; 2]>> {
        self.samples
            .iter()
            .map(|s| outline.placed(&s.pose))
            .collect()
    }

    /// The last sample (a run always has at least two).
    pub fn last(&self) -> Option<&Sample> {
        self.samples.last()
    }
}

/// Run the plant from `initial` under `controller`, which is called at every sample with
/// the time and the state and returns the input to hold until the next sample.
pub fn simulate(
    plant: &Plant,
    dynamics: Dynamics,
    initial: PlantState,
    steps: &StepConfig,
    mut controller: impl FnMut(f64, &PlantState) -> HeldInput,
) -> Result<Trajectory, PlantError> {
    let PlantState { phi, d, h, s } = initial;
    if ![phi, d, h, s].iter().all(|v| v.is_finite()) {
        return Err(PlantError::BadInitialState { phi, d, h });
    }
    check_radius(plant, dynamics, d, 0.0)?;
    let path = plant.path();
    let n = steps.steps();
    let mut samples = Vec::with_capacity(n + 1);
    let mut x = initial.to_vector();
    for k in 0..=n {
        let t = k as f64 * steps.control_dt;
        let state = PlantState::from_vector(&x);
        let input = controller(t, &state);
        if !input.theta.is_finite() {
            return Err(PlantError::BadInput {
                t,
                theta: input.theta,
            });
        }
        samples.push(Sample {
            t,
            state,
            input,
            pose: pose_of(&path, &state),
        });
        if k == n {
            break;
        }
        x = advance_held(plant, dynamics, &x, input, steps.control_dt, steps.substeps);
        let t_next = t + steps.control_dt;
        if !x.iter().all(|v| v.is_finite()) {
            return Err(PlantError::Diverged { t: t_next });
        }
        check_radius(plant, dynamics, x[1], t_next)?;
    }
    Ok(Trajectory { path, samples })
}

/// The nonlinear arc model divides by ρ + d (eq. 2.25): the contact must stay outside the
/// arc's centre.
fn check_radius(plant: &Plant, dynamics: Dynamics, d: f64, t: f64) -> Result<(), PlantError> {
    match (plant.rho(), dynamics) {
        (Some(rho), Dynamics::Nonlinear) if rho + d <= 0.0 => Err(PlantError::CrossedCentre { t }),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn origin() -> PlantState {
        PlantState {
            phi: 0.0,
            d: 0.0,
            h: 0.0,
            s: 0.0,
        }
    }

    #[test]
    fn constant_local_angle_turns_about_a_fixed_centre() {
        // Fig. 2.9: a constant θ rotates the object about a fixed centre at δ / sin θ, so
        // the contact point stays on a circle.
        let plant = Plant::straight_line(10.0, 35.0).unwrap();
        let theta = 20f64.to_radians();
        let steps = StepConfig::new(10.0, 0.1, 1).unwrap();
        let start = origin();
        let run = simulate(&plant, Dynamics::Nonlinear, start, &steps, |_, _| {
            HeldInput {
                theta,
                integrate: false,
            }
        })
        .unwrap();
        let radius = 35.0 / theta.sin();
        // Centre of rotation: from the contact, at angle θ − 90° from the push direction.
        let centre = [
            radius * (theta - std::f64::consts::FRAC_PI_2).cos(),
            radius * (theta - std::f64::consts::FRAC_PI_2).sin(),
        ];
        for s in &run.samples {
            let r = (s.pose.contact[0] - centre[0]).hypot(s.pose.contact[1] - centre[1]);
            assert!((r - radius).abs() < 1e-6, "r = {r}, expected {radius}");
        }
        assert_eq!(run.samples.len(), 101);
    }

    #[test]
    fn refuses_bad_steps_and_states() {
        assert!(StepConfig::new(0.0, 0.1, 1).is_err());
        assert!(StepConfig::new(1.0, f64::NAN, 1).is_err());
        assert_eq!(StepConfig::new(1.0, 0.1, 0), Err(PlantError::NoSubsteps));
        assert!(matches!(
            StepConfig::new(10.0, 1.0, 1 << 30),
            Err(PlantError::TooManySteps(..))
        ));
        assert!(matches!(
            StepConfig::new(1e9, 1e-3, 1),
            Err(PlantError::TooManySteps(..))
        ));
        let plant = Plant::straight_line(10.0, 35.0).unwrap();
        let steps = StepConfig::new(1.0, 0.1, 1).unwrap();
        let bad = PlantState {
            phi: f64::NAN,
            d: 0.0,
            h: 0.0,
            s: 0.0,
        };
        let hold = |_: f64, _: &PlantState| HeldInput {
            theta: 0.0,
            integrate: false,
        };
        assert!(matches!(
            simulate(&plant, Dynamics::Linear, bad, &steps, hold),
            Err(PlantError::BadInitialState { .. })
        ));
        let ok = origin();
        let nan = |_: f64, _: &PlantState| HeldInput {
            theta: f64::NAN,
            integrate: false,
        };
        assert!(matches!(
            simulate(&plant, Dynamics::Linear, ok, &steps, nan),
            Err(PlantError::BadInput { .. })
        ));
    }

    #[test]
    fn refuses_to_cross_the_arc_centre() {
        let plant = Plant::curvilinear(10.0, 35.0, 10.0, [0.0, 0.0]).unwrap();
        let steps = StepConfig::new(10.0, 0.1, 1).unwrap();
        let start = origin();
        // Pushing straight in towards the centre, φ + θ = −90°: ḋ = −V0 reaches −ρ at 1 s.
        let inward = |_: f64, x: &PlantState| HeldInput {
            theta: -std::f64::consts::FRAC_PI_2 - x.phi,
            integrate: false,
        };
        let result = simulate(&plant, Dynamics::Nonlinear, start, &steps, inward);
        assert!(matches!(result, Err(PlantError::CrossedCentre { t }) if (t - 1.0).abs() < 0.11));
    }
}
