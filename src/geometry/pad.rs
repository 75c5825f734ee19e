//! The tactile pad's frame S (ARCHITECTURE.md, Conventions): origin at the outer corner of
//! taxel (row 0, col 0), x along columns, y along rows, 44 × 44 taxels at 1.27 mm (50 mil).
//!
//! The sensor crate owns the constants (its `no_std` firmware needs them); the host takes
//! them from there, once, here.

/// Taxels per side of the pad.
pub const PAD_TAXELS: usize = reorient_sensor::array::ARRAY_SIZE as usize;

/// Taxel pitch (mm): 50 mil.
pub const PAD_PITCH_MM: f64 = reorient_sensor::array::PITCH_MM;

/// The pad's side (mm): 44 × 1.27 = 55.88.
pub fn pad_side() -> f64 {
    PAD_TAXELS as f64 * PAD_PITCH_MM
}
