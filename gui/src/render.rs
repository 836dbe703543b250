//! `tvc-gui --render`: the desktop console's window at a simulated time, drawn on the CPU
//! through wgpu (Mesa's lavapipe or llvmpipe: the path of the project's own image
//! snapshots), no display needed.
//!
//! The scenario runs on the engine alone ([`tvc_faces::render::session_at`], as the terminal
//! console's `tvc render` does), the console opens on it with a manual clock that never
//! moves, and the figures a wall clock would move (frame rate, UI time, lag) are not drawn.
//! The same inputs give the same pixels on the same machine.
//!
//! The drawing is the `render` feature's (egui_kittest and wgpu are a hundred crates the
//! window itself never uses); without it `--render` says how to build a `tvc-gui` that has it.

use std::path::{Path, PathBuf};

#[cfg(feature = "render")]
use egui_kittest::{Harness, HarnessBuilder};
#[cfg(feature = "render")]
use tvc_faces::Driven;
#[cfg(feature = "render")]
use tvc_faces::clock::ManualClock;
use tvc_faces::render::{SizeForm, parse_size};

use crate::Tab;
#[cfg(feature = "render")]
use crate::{ConsoleApp, Prefs};

/// A window size in pixels, `WIDTHxHEIGHT`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PixelSize {
    /// Width, px.
    pub width: u32,
    /// Height, px.
    pub height: u32,
}

impl std::str::FromStr for PixelSize {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let form =
            SizeForm { shape: "WIDTHxHEIGHT", example: "1600x1000", names: "width and height", range: 320..=8192 };
        let (width, height) = parse_size(s, &form)?;
        Ok(Self { width, height })
    }
}

impl std::fmt::Display for PixelSize {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}x{}", self.width, self.height)
    }
}

/// What `tvc-gui --render` was asked, beside the opening's `--answer` and `--seed`.
#[derive(Debug, Clone, clap::Args)]
pub struct RenderArgs {
    /// Render this scenario's window at --at to --out (a PNG) instead of opening a window.
    #[arg(long, value_name = "SCENARIO", requires_all = ["at", "out"])]
    pub render: Option<PathBuf>,
    /// With --render: the simulated time of the picture, s (within the scenario).
    #[arg(long, requires = "render")]
    pub at: Option<f64>,
    /// With --render: the window's size, px.
    #[arg(long, requires = "render", default_value = "1600x1000")]
    pub size: PixelSize,
    /// With --render: the view in the main area.
    #[arg(long, requires = "render", value_enum, default_value = "charts")]
    pub tab: Tab,
    /// With --render: the PNG to write.
    #[arg(long, requires = "render")]
    pub out: Option<PathBuf>,
}

/// One window to render.
#[derive(Debug, Clone)]
pub struct Shot<'a> {
    /// The scenario file.
    pub scenario: &'a Path,
    /// Simulated time, s.
    pub at: f64,
    /// Window size.
    pub size: PixelSize,
    /// The main area's view.
    pub tab: Tab,
    /// With the lesson's model answer.
    pub answer: bool,
    /// Seed of randomised failure times.
    pub seed: u64,
    /// `--set` overrides of the scenario or its configuration.
    pub set: &'a [tvc_core::Override],
    /// The workbench's layout, when the tab is the workbench (its default otherwise).
    pub layout: Option<crate::workbench::Layout>,
}

/// Frames drawn before the picture: plots fit their bounds and auto-sized tables their
/// columns over the first frames.
#[cfg(feature = "render")]
const SETTLING_FRAMES: usize = 8;

/// A test harness of the console filling the window, as eframe hands it one: the console
/// draws into a root `Ui` over the whole viewport (not into the harness's own framed `Ui`,
/// eight points in), and its fonts are in before the first frame.
///
/// Not kittest's eframe harness: that one turns on eframe's AccessKit bridge to the
/// desktop's screen reader, and with it winit's Wayland and a D-Bus stack, sixty crates
/// that neither the window (X11 and OpenGL) nor a test uses. The console's `frame` is all
/// eframe's `App::ui` calls, so the pixels are the same.
#[cfg(feature = "render")]
pub fn console_harness<S: Driven + 'static>(
    builder: HarnessBuilder<ConsoleApp<S>>,
    app: ConsoleApp<S>,
) -> Harness<'static, ConsoleApp<S>> {
    builder.with_context_setup(crate::app::install_fonts).build_ui_state(
        |ui, app| {
            let ctx = ui.ctx().clone();
            let whole = egui::UiBuilder::new().layer_id(egui::LayerId::background()).max_rect(ctx.viewport_rect());
            let mut root = egui::Ui::new(ctx, egui::Id::unique("tvc-console-window"), whole);
            app.frame(&mut root);
        },
        app,
    )
}

/// The console on the shot's session, its frames drawn and settled, ready to render (a
/// test may query what it shows).
///
/// # Errors
/// The scenario does not load, the time is outside it, or the run halts before it.
#[cfg(feature = "render")]
pub fn harness(shot: &Shot<'_>) -> Result<Harness<'static, ConsoleApp>, String> {
    let session = tvc_faces::render::session_at(shot.scenario, shot.at, shot.answer, shot.seed, shot.set)?;
    let mut app = ConsoleApp::new(session, Box::new(ManualClock::default()), Prefs::default());
    app.set_show_timing(false);
    app.set_tab(shot.tab);
    if let Some(layout) = &shot.layout {
        app.workbench_mut().load_layout(layout);
    }
    if shot.tab == Tab::Analysis {
        app.start_analysis();
        if let Some(job) = app.analysis_mut() {
            job.wait();
        }
    }
    let size = [shot.size.width as f32, shot.size.height as f32];
    let mut harness = console_harness(Harness::builder().with_size(size).wgpu(), app);
    harness.run_steps(SETTLING_FRAMES);
    Ok(harness)
}

/// The console's window at the shot's time.
///
/// # Errors
/// As [`harness`], or no wgpu adapter renders (the message says so).
#[cfg(feature = "render")]
pub fn picture(shot: &Shot<'_>) -> Result<image::RgbaImage, String> {
    harness(shot)?
        .render()
        .map_err(|e| format!("rendering on the CPU through wgpu (is Mesa's lavapipe installed?): {e}"))
}

/// `tvc-gui --render`: the picture written as a PNG.
///
/// # Errors
/// As [`picture`], or the file cannot be written.
#[cfg(feature = "render")]
pub fn run(shot: &Shot<'_>, out: &Path) -> Result<(), String> {
    let image = picture(shot)?;
    image.save_with_format(out, image::ImageFormat::Png).map_err(|e| format!("{}: {e}", out.display()))
}

/// `tvc-gui --render` in a window binary built without the `render` feature: it says how
/// to build one that renders.
///
/// # Errors
/// Always.
#[cfg(not(feature = "render"))]
pub fn run(_: &Shot<'_>, _: &Path) -> Result<(), String> {
    Err("this tvc-gui was built without --render: cargo build --release -p tvc-gui --features render".into())
}
