//! The integration tests: one binary, a module per capability (`cargo test --test
//! integration`; a single module: `cargo test --test integration -- run_cli::`). The
//! helpers they share are in [`common`].

mod arm_cli;
mod arm_emulate_cli;
mod arm_serial_pty;
mod arm_sim;
mod cli_calibrate;
mod cli_locus;
mod cli_place;
mod cli_plan;
mod cli_poles;
mod cli_pose;
mod cli_simulate;
mod cli_snapshots;
mod common;
mod dashboard_pty;
mod dashboard_views;
mod decode_cli;
mod emulate_cli;
mod layers;
mod mechanics_appendix1;
mod mechanics_grid;
mod mechanics_reference;
mod mechanics_sliding;
mod plan_multi_push;
mod plan_strategies;
mod plant_control;
mod recording;
mod recording_fixtures;
mod run_cli;
mod runtime_campaign;
mod runtime_faults;
mod runtime_live;
mod runtime_peg_sim;
mod runtime_pipeline;
mod runtime_table;
mod scan_cli;
mod scan_parallel;
mod scan_replay;
mod scan_serial;
mod scan_sim;
mod state_estimate;
mod tactile_calibration;
mod tactile_pose_accuracy;
mod world_bodies;
