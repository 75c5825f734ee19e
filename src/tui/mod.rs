//! The terminal dashboard (issue 9): the live reorientation, the calibration of the
//! threshold and the creep, and the replay of a recorded session, drawn with ratatui on
//! crossterm.
//!
//! It observes the loop's telemetry ([`crate::telemetry::Telemetry`]) and talks to it only
//! through [`crate::telemetry::LoopCommand`]s; it never sits in the control path.
//!
//! - [`picture`]: what the loop looks like, every telemetry record applied in order;
//! - [`app`]: the dashboard's state (view, freeze, editors, calibration, replay) and what
//!   each key does, as [`app::Effect`]s for the event loop to carry out;
//! - [`keys`]: the one key table the handler, the footer, the help overlay and
//!   `reorient dashboard --help` all read;
//! - [`reach_shading`]: the reachable centres for the target being typed or moved (a
//!   worker thread makes the map), the refusal of a target outside them and its offer;
//! - [`calibration`]: the calibration view's state (threshold, Otsu, creep hold test, fit,
//!   compensation, the calibration file); [`replay`]: the replay cursor;
//! - widgets, one file each: [`heatmap`], [`states`], [`charts`], [`topdown`], [`status`],
//!   [`help`] (overlay and footer), [`calibration_view`], [`banner`] (the emergency stop);
//! - [`demo`]: the continuous demonstration (a countdown after each stop, then the next
//!   seeded target; `n` takes it now);
//! - [`words`]: stops and commands in words; [`notice`]: the message area (timestamped
//!   notices that expire, commands waiting for the loop's confirmation);
//! - [`view`]: the layout of each view and the too-small message;
//! - [`event_loop`]: the input thread, the telemetry and the render tick in one crossbeam
//!   `select!`, and the terminal's set-up and restoration (on quit, error and panic).
//!
//! Drawing conventions: the pad frame S is drawn with taxel row 0 at the top and column 0
//! at the left, in the heat maps and the top-down view alike (so y grows downwards on the
//! screen); angles are shown in degrees.

pub mod app;
pub mod banner;
pub mod calibration;
pub mod calibration_view;
pub mod charts;
pub mod demo;
pub mod event_loop;
pub mod heatmap;
pub mod help;
pub mod keys;
pub mod notice;
pub mod picture;
pub mod reach_shading;
pub mod replay;
pub mod signals;
pub mod states;
pub mod status;
pub mod topdown;
pub mod view;
pub mod words;

pub use app::{App, Effect, View};
pub use event_loop::{DashboardError, LoopLink, RecordToggle, run_attached, run_live, run_replay};
pub use view::draw;
