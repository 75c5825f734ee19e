//! Control of a pushed sliding object (thesis chapters 4 and 6).
//!
//! - [`PushLaw`]: the straight-line law θ = −k_φ φ − k_d d − k_i h (eqs. 4.6, 4.11) and the
//!   curvilinear law with its feed-forward φ_ref = −δ/ρ, θ_ss = δ/ρ (eqs. 6.5–6.7) plus the
//!   integral term, with input saturation, the thesis's integrator dead band on d and an
//!   optional anti-windup.
//! - [`analysis`]: controllability and observability matrices and ranks (eqs. 4.2, 4.3,
//!   6.2, 6.4), open- and closed-loop eigenvalues (eqs. 4.5, 4.9, 6.8 with the integral
//!   state), and the z-plane poles of the sampled loop with its input held.
//! - [`placement`]: pole placement by Bass–Gura (eq. 4.10) and by Ackermann's formula.
//! - [`simulate_closed_loop`]: the law sampling a [`crate::plant`] model.

pub mod analysis;
mod closed_loop;
mod law;
pub mod placement;

pub use closed_loop::simulate_closed_loop;
pub use law::{AntiWindup, Command, DEFAULT_DEAD_BAND, DEFAULT_SATURATION, Gains, PushLaw};

use crate::plant::PlantError;

/// What can go wrong in control design, analysis or a closed-loop run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControlError {
    #[error("gains must be 2 (k_φ, k_d) or 3 (k_φ, k_d, k_i) numbers, got {0}")]
    GainCount(usize),
    #[error("gain {name} must be a finite number, got {value}")]
    NonFiniteGain { name: &'static str, value: f64 },
    #[error("the saturation limit must be a finite angle in (0, 90°], got {0} rad")]
    BadSaturation(f64),
    #[error("the integrator dead band on d must be a finite number ≥ 0 mm, got {0}")]
    BadDeadBand(f64),
    #[error("the sampling step must be a finite number > 0 s, got {0}")]
    BadSamplingStep(f64),
    #[error("poles must be finite, got {re}{im:+}i")]
    NonFinitePole { re: f64, im: f64 },
    #[error(
        "the pole {re}{im:+}i has no complex conjugate in the set; gains are real only for a set closed under conjugation"
    )]
    NotConjugateClosed { re: f64, im: f64 },
    #[error("{got} poles given for a system of order {order}; give one pole per state")]
    PoleCount { got: usize, order: usize },
    #[error(
        "the system is not controllable (controllability matrix has rank {rank} < {order}); its poles cannot all be placed"
    )]
    Uncontrollable { rank: usize, order: usize },
    #[error(
        "{0}: the matrix has an entry that is not a finite number (the plant parameters or gains overflow f64)"
    )]
    NonFiniteMatrix(&'static str),
    #[error("{0}: the solver did not converge within its iteration bound")]
    NoConvergence(&'static str),
    #[error("{0}: a result overflowed f64 (the plant parameters or gains are too large)")]
    NonFiniteResult(&'static str),
    #[error(transparent)]
    Plant(#[from] PlantError),
}
