//! The terminal console's tests, one binary: the programs on the command line, the
//! console drawn headless, and the real binary in tmux; each module is one topic.

mod analyze_cli;
mod console_screens;
mod console_tmux;
mod remote_screens;
mod render_cli;
mod run_cli;
mod station_tmux;
mod workbench_cli;
