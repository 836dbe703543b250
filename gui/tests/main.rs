//! The desktop console's tests, one binary (one link of wgpu, not five): driven by
//! label, image snapshots, `--render`, the station and the workbench.

mod console;
mod render;
mod snapshots;
mod station;
mod workbench;
