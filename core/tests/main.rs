//! The core's integration tests, one binary: the physics against the thesis and the
//! model decisions, the engine's contract, the controllers, the training layer, the
//! input files and the architecture's floors; each module is one topic.

mod common;

mod accuracy;
mod campaign;
mod controllers;
mod dispersion;
mod engine_behaviour;
mod fault_sweep;
mod feedback_linearized;
mod fuzz;
mod input_files;
mod layers;
mod lesson_integrity;
mod lessons;
mod mcap_recording;
mod nozzle_mode;
mod overrides;
mod servovalve_response;
mod slew;
mod snapshots;
mod station_files;
mod structural_mode;
mod training_reliability;
mod workbench;
mod workspace;
