//! `tvc render`: the terminal console's screen as it would be drawn at a simulated time,
//! headless and deterministic, for a lesson author's or a team's own snapshot tests.
//!
//! The scenario runs on the engine alone (no wall clock, no pacing), the console draws into
//! ratatui's `TestBackend`, and the cells are written as plain text (for diffing), ANSI
//! (colours, for a terminal) or SVG (a picture of the cells). The figures a wall clock would
//! move (the frame rate, the lag) show fixed values. `--check DIR` renders every snapshot a
//! folder holds again and says which differ, with a unified diff; `--update` rewrites them.
//! The folder may hold the desktop console's PNG snapshots too: `tvc-gui --render` draws
//! them afresh and they are compared pixel by pixel.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::buffer::Buffer;
use ratatui::style::{Color, Modifier};
use tvc_faces::render::{SizeForm, parse_size};

use crate::console::App;

/// What the screen shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Screen {
    /// The charts, the system panel and the log (the console as it opens).
    Charts,
    /// The charts with the spool positions and supply flows below.
    Spools,
    /// The expert view: tilt and rock actuator coordinates.
    Expert,
    /// A lesson's view: objectives, criteria and their verdicts.
    Lesson,
    /// The help overlay over the charts.
    Help,
    /// The workbench over the charts: the flexseal's XY loop, the tilt error's spectrum.
    Workbench,
}

impl Screen {
    /// Its name on the command line and in a snapshot's file name (clap's, one spelling).
    fn name(self) -> String {
        clap::ValueEnum::to_possible_value(&self).map_or_else(String::new, |v| v.get_name().to_string())
    }

    fn from_name(s: &str) -> Option<Self> {
        <Self as clap::ValueEnum>::from_str(s, false).ok()
    }
}

/// How the cells are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// The characters alone, trailing blanks trimmed: for diffing.
    Text,
    /// The characters with their colours and emphasis as ANSI escapes.
    Ansi,
    /// A picture of the cells (a monospace grid), for a web page or a report.
    Svg,
}

impl Format {
    fn extension(self) -> &'static str {
        match self {
            Format::Text => "txt",
            Format::Ansi => "ansi",
            Format::Svg => "svg",
        }
    }

    fn from_extension(s: &str) -> Option<Self> {
        [Format::Text, Format::Ansi, Format::Svg].into_iter().find(|f| f.extension() == s)
    }
}

/// A terminal size, `COLSxROWS`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Size {
    /// Columns.
    pub cols: u16,
    /// Rows.
    pub rows: u16,
}

impl std::str::FromStr for Size {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let form = SizeForm { shape: "COLSxROWS", example: "120x40", names: "columns and rows", range: 10..=1000 };
        let (cols, rows) = parse_size(s, &form)?;
        Ok(Self { cols, rows })
    }
}

impl std::fmt::Display for Size {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}x{}", self.cols, self.rows)
    }
}

/// What `tvc render` was asked.
#[derive(Debug, Clone, clap::Args)]
pub struct RenderArgs {
    /// The scenario or lesson to run (not needed with --check).
    #[arg(required_unless_present = "check")]
    pub scenario: Option<PathBuf>,
    /// The simulated time of the screen, s (within the scenario's duration).
    #[arg(long, required_unless_present = "check")]
    pub at: Option<f64>,
    /// The terminal's size.
    #[arg(long, default_value = "120x40")]
    pub size: Size,
    /// What the screen shows.
    #[arg(long, value_enum, default_value = "charts")]
    pub view: Screen,
    /// How the cells are written.
    #[arg(long, value_enum, default_value = "text")]
    pub format: Format,
    /// Write here instead of standard output.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run a lesson with its model answer (the operator's actions it scripts).
    #[arg(long)]
    pub answer: bool,
    /// Set a field of the scenario or of its configuration (`params.supply.hpu.flow=300`)
    /// for this picture; repeat for more.
    #[arg(long = "set", value_name = "PATH=VALUE", conflicts_with = "check")]
    pub set: Vec<tvc_core::Override>,
    /// With `--view workbench`: the XY plot's signals, `X,Y` (default tilt_deg,tilt_t4_inlbf).
    #[arg(long, value_name = "X,Y", conflicts_with = "check")]
    pub xy: Option<String>,
    /// With `--view workbench`: the spectrum's signal (default tilt_error_deg).
    #[arg(long, value_name = "SIGNAL", conflicts_with = "check")]
    pub spectrum: Option<String>,
    /// The seed of randomised failure times (fixed, so a render repeats).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Render every snapshot in this folder again and say which differ (exit 1 if any).
    #[arg(long, conflicts_with_all = ["scenario", "at", "out"])]
    pub check: Option<PathBuf>,
    /// Where --check finds the scenarios its snapshots name (default: the snapshot folder).
    #[arg(long, requires = "check")]
    pub scenarios: Option<PathBuf>,
    /// With --check: rewrite the snapshots that differ instead of failing.
    #[arg(long, requires = "check")]
    pub update: bool,
    /// With --check: how far a PNG pixel's channel may move and still count as the same.
    #[arg(long, requires = "check", default_value_t = 0)]
    pub tolerance: u8,
    /// With --check: how many pixels of a PNG may differ and it still pass.
    #[arg(long, requires = "check", default_value_t = 0)]
    pub allow: u64,
}

/// One screen to render.
#[derive(Debug, Clone)]
pub struct Shot<'a> {
    /// The scenario file.
    pub scenario: &'a Path,
    /// Simulated time, s.
    pub at: f64,
    /// Terminal size.
    pub size: Size,
    /// What it shows.
    pub view: Screen,
    /// With the model answer.
    pub answer: bool,
    /// Seed of randomised failure times.
    pub seed: u64,
    /// `--set` overrides.
    pub set: &'a [tvc_core::Override],
    /// The workbench's signals (the view's defaults when `None`).
    pub bench: Option<crate::console::bench::Bench>,
}

/// The console's screen at the shot's time, as a buffer of cells.
///
/// # Errors
/// The scenario does not load, the time is past its end, or the run halts before it.
pub fn screen(shot: &Shot<'_>) -> Result<Buffer> {
    let session = tvc_faces::render::session_at(shot.scenario, shot.at, shot.answer, shot.seed, shot.set)
        .map_err(anyhow::Error::msg)?;
    let mut app = App::new(session);
    app.lesson_view = shot.view == Screen::Lesson;
    app.help = shot.view == Screen::Help;
    app.expert = shot.view == Screen::Expert;
    if shot.view == Screen::Workbench {
        app.bench = Some(shot.bench.clone().unwrap_or_default());
    }
    if shot.view == Screen::Spools {
        app.channels = crate::console::ChannelSet::SpoolsAndFlows;
    }
    let mut terminal = Terminal::new(TestBackend::new(shot.size.cols, shot.size.rows))?;
    terminal.draw(|f| app.draw(f))?;
    Ok(terminal.backend().buffer().clone())
}

/// The cells as the format asks.
#[must_use]
pub fn write(buffer: &Buffer, format: Format) -> String {
    match format {
        Format::Text => text(buffer),
        Format::Ansi => ansi(buffer),
        Format::Svg => svg(buffer),
    }
}

fn rows(buffer: &Buffer) -> impl Iterator<Item = &[ratatui::buffer::Cell]> {
    let w = usize::from(buffer.area.width.max(1));
    buffer.content.chunks(w)
}

fn text(buffer: &Buffer) -> String {
    let mut out = String::new();
    for row in rows(buffer) {
        let line: String = row.iter().map(ratatui::buffer::Cell::symbol).collect();
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out
}

/// An SGR colour parameter: foreground `base` 30, background 40.
fn sgr_colour(c: Color, base: u8) -> Option<String> {
    let named = |n: u8| Some(format!("{}", base + n));
    let bright = |n: u8| Some(format!("{}", base + 60 + n));
    match c {
        Color::Reset => None,
        Color::Black => named(0),
        Color::Red => named(1),
        Color::Green => named(2),
        Color::Yellow => named(3),
        Color::Blue => named(4),
        Color::Magenta => named(5),
        Color::Cyan => named(6),
        Color::Gray => named(7),
        Color::DarkGray => bright(0),
        Color::LightRed => bright(1),
        Color::LightGreen => bright(2),
        Color::LightYellow => bright(3),
        Color::LightBlue => bright(4),
        Color::LightMagenta => bright(5),
        Color::LightCyan => bright(6),
        Color::White => bright(7),
        Color::Indexed(i) => Some(format!("{};5;{i}", base + 8)),
        Color::Rgb(r, g, b) => Some(format!("{};2;{r};{g};{b}", base + 8)),
    }
}

fn ansi(buffer: &Buffer) -> String {
    let mut out = String::new();
    for row in rows(buffer) {
        let mut last: Option<(Color, Color, Modifier)> = None;
        for cell in row {
            let style = (cell.fg, cell.bg, cell.modifier);
            if last != Some(style) {
                let mut codes = vec!["0".to_string()];
                if cell.modifier.contains(Modifier::BOLD) {
                    codes.push("1".into());
                }
                if cell.modifier.contains(Modifier::DIM) {
                    codes.push("2".into());
                }
                if cell.modifier.contains(Modifier::ITALIC) {
                    codes.push("3".into());
                }
                if cell.modifier.contains(Modifier::UNDERLINED) {
                    codes.push("4".into());
                }
                if cell.modifier.contains(Modifier::REVERSED) {
                    codes.push("7".into());
                }
                codes.extend(sgr_colour(cell.fg, 30));
                codes.extend(sgr_colour(cell.bg, 40));
                let _ = write!(out, "\x1b[{}m", codes.join(";"));
                last = Some(style);
            }
            out.push_str(cell.symbol());
        }
        out.push_str("\x1b[0m\n");
    }
    out
}

/// A colour as SVG draws it (xterm's default palette for the named ones).
fn svg_colour(c: Color, default: &str) -> String {
    let hex = |r: u8, g: u8, b: u8| format!("#{r:02x}{g:02x}{b:02x}");
    match c {
        Color::Reset => default.to_string(),
        Color::Black => hex(0, 0, 0),
        Color::Red => hex(205, 0, 0),
        Color::Green => hex(0, 205, 0),
        Color::Yellow => hex(205, 205, 0),
        Color::Blue => hex(0, 0, 238),
        Color::Magenta => hex(205, 0, 205),
        Color::Cyan => hex(0, 205, 205),
        Color::Gray => hex(229, 229, 229),
        Color::DarkGray => hex(127, 127, 127),
        Color::LightRed => hex(255, 0, 0),
        Color::LightGreen => hex(0, 255, 0),
        Color::LightYellow => hex(255, 255, 0),
        Color::LightBlue => hex(92, 92, 255),
        Color::LightMagenta => hex(255, 0, 255),
        Color::LightCyan => hex(0, 255, 255),
        Color::White => hex(255, 255, 255),
        Color::Rgb(r, g, b) => hex(r, g, b),
        Color::Indexed(i) => {
            // The 6×6×6 cube and the grey ramp; the first 16 as the named colours.
            let i = usize::from(i);
            if i >= 232 {
                let v = u8::try_from(8 + 10 * (i - 232)).unwrap_or(255);
                hex(v, v, v)
            } else if i >= 16 {
                let level = |n: usize| if n == 0 { 0 } else { u8::try_from(55 + 40 * n).unwrap_or(255) };
                let n = i - 16;
                hex(level(n / 36), level((n / 6) % 6), level(n % 6))
            } else {
                const BASIC: [Color; 16] = [
                    Color::Black,
                    Color::Red,
                    Color::Green,
                    Color::Yellow,
                    Color::Blue,
                    Color::Magenta,
                    Color::Cyan,
                    Color::Gray,
                    Color::DarkGray,
                    Color::LightRed,
                    Color::LightGreen,
                    Color::LightYellow,
                    Color::LightBlue,
                    Color::LightMagenta,
                    Color::LightCyan,
                    Color::White,
                ];
                svg_colour(BASIC[i], default)
            }
        }
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// Cell size in the picture, px.
const CELL: (u32, u32) = (9, 18);

fn svg(buffer: &Buffer) -> String {
    let (w, h) = (u32::from(buffer.area.width), u32::from(buffer.area.height));
    let (cw, ch) = CELL;
    let (bg0, fg0) = ("#101014", "#d0d0d0");
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\" \
         font-family=\"DejaVu Sans Mono, Menlo, Consolas, monospace\" font-size=\"15\">\n\
         <rect width=\"100%\" height=\"100%\" fill=\"{bg0}\"/>\n",
        w * cw,
        h * ch,
        w * cw,
        h * ch
    );
    for (y, row) in (0u32..).zip(rows(buffer)) {
        // Backgrounds as runs of one colour, then the text as runs of one style, each
        // character at its cell so that box drawing lines up whatever the font's advance.
        let mut x = 0u32;
        while (x as usize) < row.len() {
            let c = row[x as usize].bg;
            let start = x;
            while (x as usize) < row.len() && row[x as usize].bg == c {
                x += 1;
            }
            if c != Color::Reset {
                let _ = writeln!(
                    out,
                    "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{ch}\" fill=\"{}\"/>",
                    start * cw,
                    y * ch,
                    (x - start) * cw,
                    svg_colour(c, bg0)
                );
            }
        }
        // The text as runs of one style, each character its own element at its cell: a
        // run with one position drifts wherever the font's advance is not the cell's (braille
        // and box drawing come from fallback fonts).
        let baseline = y * ch + ch - 5;
        let mut x = 0u32;
        while (x as usize) < row.len() {
            let cell = &row[x as usize];
            let style = (cell.fg, cell.modifier);
            let start = x;
            while (x as usize) < row.len() && (row[x as usize].fg, row[x as usize].modifier) == style {
                x += 1;
            }
            let glyphs: Vec<(u32, &str)> =
                (start..x).map(|i| (i, row[i as usize].symbol())).filter(|(_, g)| !g.trim().is_empty()).collect();
            if glyphs.is_empty() {
                continue;
            }
            let weight = if style.1.contains(Modifier::BOLD) { " font-weight=\"bold\"" } else { "" };
            let _ = write!(out, "<g fill=\"{}\"{weight}>", svg_colour(style.0, fg0));
            for (i, g) in glyphs {
                let _ = write!(out, "<text x=\"{}\" y=\"{baseline}\">{}</text>", i * cw, escape(g));
            }
            out.push_str("</g>\n");
        }
    }
    out.push_str("</svg>\n");
    out
}

/// A snapshot's file name: `STEM@Ts.VIEW.SIZE.EXT` (`lesson-both-pumps-fail@5.1s.charts.120x40.txt`).
#[must_use]
pub fn snapshot_name(scenario: &Path, at: f64, view: Screen, size: Size, format: Format) -> String {
    tvc_faces::render::snapshot_name(scenario, at, &view.name(), &size.to_string(), format.extension())
}

/// The desktop console's picture of a snapshot, and the fresh render and the difference
/// beside it when they differ.
const PNG: &str = "png";
const NEW: &str = ".new.png";
const DIFF: &str = ".diff.png";

/// What `tvc render --check` compares.
#[derive(Debug, Clone)]
pub struct Check {
    /// The snapshot folder.
    pub dir: PathBuf,
    /// Where the scenarios the snapshots name are.
    pub scenarios: PathBuf,
    /// Rewrite what differs instead of failing.
    pub update: bool,
    /// The desktop console, which renders the PNG snapshots.
    pub gui: PathBuf,
    /// How far a pixel's channel may move and the pixel still count as the same (0 to 255).
    pub tolerance: u8,
    /// How many pixels of a PNG may differ and the snapshot still pass.
    pub allow: u64,
}

/// The desktop console's program: `TVC_GUI`, else `tvc-gui` beside this program, else the
/// one on the `PATH`.
#[must_use]
pub fn gui_program() -> PathBuf {
    if let Some(p) = std::env::var_os("TVC_GUI") {
        return PathBuf::from(p);
    }
    let beside = std::env::current_exe()
        .ok()
        .and_then(|e| Some(e.parent()?.join(format!("tvc-gui{}", std::env::consts::EXE_SUFFIX))));
    beside.filter(|p| p.is_file()).unwrap_or_else(|| PathBuf::from("tvc-gui"))
}

/// How two pictures differ: the pixels whose channels move by more than `tolerance`, and a
/// picture of where (the expected one dimmed, the differing pixels red). Pictures of
/// different sizes differ everywhere.
#[must_use]
pub fn compare_pictures(
    expected: &image::RgbaImage,
    fresh: &image::RgbaImage,
    tolerance: u8,
) -> (u64, image::RgbaImage) {
    let (w, h) = expected.dimensions();
    if fresh.dimensions() != (w, h) {
        let (fw, fh) = fresh.dimensions();
        return (
            u64::from(w.max(fw)) * u64::from(h.max(fh)),
            image::RgbaImage::from_pixel(fw, fh, image::Rgba([255, 0, 0, 255])),
        );
    }
    let mut differ = 0;
    let mut picture = image::RgbaImage::new(w, h);
    for ((a, b), d) in expected.pixels().zip(fresh.pixels()).zip(picture.pixels_mut()) {
        let moved = a.0.iter().zip(b.0).any(|(x, y)| x.abs_diff(y) > tolerance);
        *d = if moved {
            differ += 1;
            image::Rgba([255, 0, 0, 255])
        } else {
            let [r, g, b, _] = a.0;
            let luma = u8::try_from((u32::from(r) * 3 + u32::from(g) * 6 + u32::from(b)) / 30).unwrap_or(u8::MAX);
            image::Rgba([luma, luma, luma, 255])
        };
    }
    (differ, picture)
}

fn read_picture(path: &Path) -> Result<image::RgbaImage> {
    Ok(image::open(path).with_context(|| format!("{}: not a PNG picture", path.display()))?.to_rgba8())
}

/// A PNG snapshot rendered again by the desktop console into `NAME.new.png` beside it.
fn render_picture(c: &Check, scenario: &Path, at: f64, tab: &str, size: &str, fresh: &Path) -> Result<()> {
    let o = std::process::Command::new(&c.gui)
        .arg("--render")
        .arg(scenario)
        .args(["--at", &tvc_core::diag::Num(at).to_string(), "--tab", tab, "--size", size, "--out"])
        .arg(fresh)
        .output()
        .with_context(|| {
            format!(
                "{}: the desktop console renders the PNG snapshots; build it (cargo build --release -p tvc-gui) \
                 or name it with TVC_GUI",
                c.gui.display()
            )
        })?;
    if !o.status.success() {
        bail!("{} --render: {}", c.gui.display(), String::from_utf8_lossy(&o.stderr).trim());
    }
    Ok(())
}

/// `tvc render --check DIR`: every snapshot in the folder rendered again from its scenario,
/// compared (text: a unified diff; PNG: the pixels that differ, and a diff picture beside
/// it); returns the number that differ (rewritten with `update`).
///
/// # Errors
/// The folder cannot be read, a snapshot's name says nothing, or its scenario fails.
pub fn check(c: &Check, out: &mut dyn std::io::Write) -> Result<usize> {
    let dir = &c.dir;
    let is_snapshot = |n: &str| {
        let ext = n.rsplit('.').next().unwrap_or("");
        n.contains('@')
            && !n.ends_with(NEW)
            && !n.ends_with(DIFF)
            && (ext == PNG || Format::from_extension(ext).is_some())
    };
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .with_context(|| format!("{}", dir.display()))?
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| is_snapshot(n))
        .collect();
    names.sort();
    if names.is_empty() {
        bail!("{}: no snapshots (named SCENARIO@Ts.VIEW.SIZE.txt|ansi|svg|png)", dir.display());
    }
    let mut differ = 0;
    for name in &names {
        let bad_name =
            || anyhow::anyhow!("{}: not a snapshot name (SCENARIO@Ts.VIEW.SIZE.EXT)", dir.join(name).display());
        let (stem, at, view, size, ext) = tvc_faces::render::parse_snapshot_name(name).ok_or_else(bad_name)?;
        let scenario = c.scenarios.join(format!("{stem}.toml"));
        let path = dir.join(name);
        if ext == PNG {
            let base = name.trim_end_matches(".png");
            let (fresh_path, diff_path) = (dir.join(format!("{base}{NEW}")), dir.join(format!("{base}{DIFF}")));
            render_picture(c, &scenario, at, view, size, &fresh_path).with_context(|| format!("{name}: rendering"))?;
            let (n, picture) = compare_pictures(&read_picture(&path)?, &read_picture(&fresh_path)?, c.tolerance);
            if n <= c.allow {
                let _ = std::fs::remove_file(&fresh_path);
                let _ = std::fs::remove_file(&diff_path);
                writeln!(
                    out,
                    "same     {name}{}",
                    if n > 0 { format!(" ({n} pixels within --allow)") } else { String::new() }
                )?;
                continue;
            }
            differ += 1;
            if c.update {
                std::fs::rename(&fresh_path, &path).with_context(|| format!("{}", path.display()))?;
                let _ = std::fs::remove_file(&diff_path);
                writeln!(out, "updated  {name}")?;
            } else {
                picture.save(&diff_path).with_context(|| format!("{}", diff_path.display()))?;
                writeln!(
                    out,
                    "DIFFERS  {name}: {n} pixels differ by more than {} a channel; rendered {}, difference {}",
                    c.tolerance,
                    fresh_path.display(),
                    diff_path.display()
                )?;
            }
            continue;
        }
        let (Some(view), Ok(size), Some(format)) =
            (Screen::from_name(view), size.parse::<Size>(), Format::from_extension(ext))
        else {
            return Err(bad_name());
        };
        let answer = false;
        let buffer = screen(&Shot { scenario: &scenario, at, size, view, answer, seed: 1, set: &[], bench: None })
            .with_context(|| format!("{name}: rendering {}", scenario.display()))?;
        let fresh = write(&buffer, format);
        let expected = std::fs::read_to_string(&path).with_context(|| format!("{}", path.display()))?;
        if expected == fresh {
            writeln!(out, "same     {name}")?;
            continue;
        }
        differ += 1;
        if c.update {
            std::fs::write(&path, &fresh).with_context(|| format!("{}", path.display()))?;
            writeln!(out, "updated  {name}")?;
        } else {
            writeln!(out, "DIFFERS  {name}")?;
            let diff = similar::TextDiff::from_lines(&expected, &fresh);
            write!(out, "{}", diff.unified_diff().context_radius(2).header("expected", "rendered"))?;
        }
    }
    writeln!(out, "{} snapshot(s), {differ} {}", names.len(), if c.update { "updated" } else { "differ" })?;
    Ok(if c.update { 0 } else { differ })
}

/// `tvc render`: one screen to a file or standard output, or the check of a folder.
///
/// # Errors
/// As [`screen`] and [`check`], or the output cannot be written.
pub fn run(a: &RenderArgs) -> Result<bool> {
    if let Some(dir) = &a.check {
        let c = Check {
            dir: dir.clone(),
            scenarios: a.scenarios.clone().unwrap_or_else(|| dir.clone()),
            update: a.update,
            gui: gui_program(),
            tolerance: a.tolerance,
            allow: a.allow,
        };
        let differ = check(&c, &mut std::io::stdout())?;
        return Ok(differ == 0);
    }
    let (Some(scenario), Some(at)) = (&a.scenario, a.at) else { bail!("name a scenario and --at T") };
    let bench = if a.xy.is_some() || a.spectrum.is_some() {
        if a.view != Screen::Workbench {
            bail!("--xy and --spectrum choose the workbench's signals: add --view workbench");
        }
        let mut b = crate::console::bench::Bench::default();
        if let Some(xy) = &a.xy {
            let (x, y) = xy.split_once(',').context("--xy X,Y: two signals, as tilt_deg,tilt_t4_inlbf")?;
            (b.x, b.y) = (x.trim().to_string(), y.trim().to_string());
        }
        if let Some(s) = &a.spectrum {
            b.spectrum = s.trim().to_string();
        }
        for (option, name) in [("--xy", &b.x), ("--xy", &b.y), ("--spectrum", &b.spectrum)] {
            if tvc_core::analysis::signals::find(name).is_none() {
                bail!("{option}: no signal `{name}` (`tvc compare --list` names them)");
            }
        }
        Some(b)
    } else {
        None
    };
    let shot = Shot { scenario, at, size: a.size, view: a.view, answer: a.answer, seed: a.seed, set: &a.set, bench };
    let out = write(&screen(&shot)?, a.format);
    match &a.out {
        Some(path) => std::fs::write(path, out).with_context(|| format!("{}", path.display()))?,
        None => {
            use std::io::Write as _;
            std::io::stdout().write_all(out.as_bytes())?;
        }
    }
    Ok(true)
}
