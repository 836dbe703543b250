//! The fault exploration workbench: any signal of the catalogue on time charts, one signal
//! against another (XY, time coloured), a signal's spectrum, A/B cursors with the deltas and
//! statistics between them, the last run or a recording overlaid as a ghost, and named
//! layouts. The numbers are `tvc_core::analysis`'s (signals, window, spectrum), the same the
//! command line prints; this module only arranges and draws them, with `egui_tiles` for the
//! panes (drag a tab to move a pane, its edge to resize it, × to close it).

use std::path::{Path, PathBuf};

use egui::{Color32, RichText};
use egui_plot::{Line, LineStyle, Plot, PlotPoints, VLine};
use egui_tiles::{SimplificationOptions, TileId, Tiles, Tree, UiResponse};
use serde::{Deserialize, Serialize};
use tvc_core::analysis::signals::{self, Row, Signal};
use tvc_core::analysis::spectrum::{self, Spectrum};
use tvc_core::analysis::window::{self, Between};
use tvc_core::history::Decimator;
use tvc_faces::Driven;

use crate::charts::fmt_value;
use crate::console::{Console, Pane};

/// What one pane of the workbench draws.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Graph {
    /// A time chart of signals, by name.
    Time {
        /// The signals drawn.
        signals: Vec<String>,
    },
    /// One signal against another over the visible window, the time coloured.
    Xy {
        /// Horizontal.
        x: String,
        /// Vertical.
        y: String,
    },
    /// A signal's amplitude spectrum over the visible window.
    Spectrum {
        /// The signal.
        signal: String,
        /// In decibels (else in the signal's unit).
        db: bool,
    },
}

impl Graph {
    fn title(&self) -> String {
        match self {
            Graph::Time { signals } if signals.is_empty() => "time chart (drop a signal here)".into(),
            Graph::Time { signals } => signals.join(", "),
            Graph::Xy { x, y } => format!("XY: {y} against {x}"),
            Graph::Spectrum { signal, .. } => format!("spectrum: {signal}"),
        }
    }
}

/// A named arrangement of panes, saved with the preferences and to files.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Layout {
    /// Its name.
    pub name: String,
    /// The panes and how they are arranged.
    pub tree: Tree<Graph>,
}

fn time(signals: &[&str]) -> Graph {
    Graph::Time { signals: signals.iter().map(|s| (*s).to_string()).collect() }
}

/// The layouts the workbench ships with.
#[must_use]
pub fn built_in_layouts() -> Vec<Layout> {
    let tracking = vec![
        time(&["pitch_cmd_deg", "pitch_deg", "yaw_cmd_deg", "yaw_deg"]),
        time(&["pitch_error_deg", "yaw_error_deg"]),
        time(&["tilt_ic_ma", "rock_ic_ma"]),
    ];
    let flexseal = vec![
        time(&["tilt_deg", "tilt_cmd_deg"]),
        Graph::Xy { x: "tilt_deg".into(), y: "tilt_t4_inlbf".into() },
        Graph::Spectrum { signal: "tilt_error_deg".into(), db: false },
    ];
    let mut dense: Vec<Graph> = [
        "pitch_deg",
        "yaw_deg",
        "tilt_ic_ma",
        "rock_ic_ma",
        "tilt_dp_psi",
        "rock_dp_psi",
        "tilt_ps_psi",
        "total_qs_cis",
    ]
    .iter()
    .map(|s| time(&[s]))
    .collect();
    dense.push(Graph::Xy { x: "tilt_p1_psi".into(), y: "tilt_p2_psi".into() });
    dense.push(Graph::Spectrum { signal: "pitch_deg".into(), db: true });
    vec![
        Layout { name: "tracking".into(), tree: Tree::new_vertical(egui::Id::unique("workbench"), tracking) },
        Layout {
            name: "flexseal hysteresis".into(),
            tree: Tree::new_vertical(egui::Id::unique("workbench"), flexseal),
        },
        Layout {
            name: "eight charts, XY and spectrum".into(),
            tree: Tree::new_grid(egui::Id::unique("workbench"), dense),
        },
    ]
}

/// A run drawn dashed behind the live traces: the last run kept, or a recording loaded.
#[derive(Debug, Clone)]
pub struct Ghost {
    /// What it is (the recording's file, or "last run").
    pub label: String,
    /// Its rows.
    pub rows: Vec<Row>,
    /// Its first fault, s, when known (to align on).
    pub first_fault: Option<f64>,
    /// Its marks (faults, actions, alarms: time and label), when known, to align on.
    pub marks: Vec<(f64, String)>,
    /// Added to its times, s.
    pub offset: f64,
}

impl Ghost {
    /// Its rows in `t0..t1` of the live run's time.
    fn between(&self, t0: f64, t1: f64) -> Vec<Row> {
        let (a, b) = (t0 - self.offset, t1 - self.offset);
        let i = self.rows.partition_point(|r| r[0] < a);
        let j = self.rows.partition_point(|r| r[0] <= b);
        self.rows[i..j.max(i)]
            .iter()
            .map(|r| {
                let mut r = *r;
                r[0] += self.offset;
                r
            })
            .collect()
    }
}

/// What the workbench keeps between frames.
pub struct Workbench {
    tree: Tree<Graph>,
    /// The search box's text.
    pub search: String,
    /// Cursor A, s.
    pub a: Option<f64>,
    /// Cursor B, s.
    pub b: Option<f64>,
    /// The overlaid run.
    pub ghost: Option<Ghost>,
    /// The file field (recording to load, layout to export or import, CSV to write).
    pub file: String,
    /// The name a layout is saved under.
    pub layout_name: String,
    /// The last thing done, or why not.
    pub message: String,
    /// The pane a signal's + button adds to.
    target: Option<TileId>,
    /// What the picture of the window said when it was written (it arrives a frame later).
    shot: std::sync::Arc<std::sync::Mutex<Option<String>>>,
}

impl std::fmt::Debug for Workbench {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Workbench").field("a", &self.a).field("b", &self.b).finish_non_exhaustive()
    }
}

impl Default for Workbench {
    fn default() -> Self {
        let first = built_in_layouts().swap_remove(0);
        Self {
            tree: first.tree,
            search: String::new(),
            a: None,
            b: None,
            ghost: None,
            file: String::new(),
            layout_name: first.name,
            message: String::new(),
            target: None,
            shot: std::sync::Arc::default(),
        }
    }
}

/// What a frame's panes draw from.
struct Data<'a> {
    rows: &'a [Row],
    ghost: &'a [Row],
    ghost_label: &'a str,
    /// The faults in the window (time, what), marked on every time pane.
    faults: &'a [(f64, String)],
    ks: f64,
    t0: f64,
    t1: f64,
    a: Option<f64>,
    b: Option<f64>,
    /// A click put a cursor here: (A or B, t).
    set_cursor: Option<(bool, f64)>,
    /// A signal dropped on a pane.
    dropped: Option<(TileId, String)>,
    /// The pane last clicked, for the + buttons.
    target: Option<TileId>,
}

/// The faults' lines on the time panes (the charts' and the timeline's red).
const FAULT: Color32 = Color32::from_rgb(210, 30, 30);

const COLOURS: [Color32; 6] = [
    Color32::from_rgb(80, 200, 240),
    Color32::from_rgb(240, 200, 60),
    Color32::from_rgb(150, 230, 120),
    Color32::from_rgb(240, 120, 200),
    Color32::from_rgb(200, 160, 255),
    Color32::from_rgb(255, 150, 90),
];
const CURSOR_A: Color32 = Color32::from_rgb(90, 230, 90);
const CURSOR_B: Color32 = Color32::from_rgb(255, 160, 40);

/// A signal's trace over rows, min/max decimated to `pixels`.
fn decimated(s: &Signal, rows: &[Row], ks: f64, t0: f64, t1: f64, pixels: usize) -> Vec<[f64; 2]> {
    let mut d = Decimator::new(t0, t1, pixels);
    for r in rows {
        d.add(r[0], s.value(r, ks));
    }
    d.finish()
}

fn full(s: &Signal, rows: &[Row], ks: f64) -> Vec<[f64; 2]> {
    rows.iter().map(|r| [r[0], s.value(r, ks)]).collect()
}

/// Blue at the window's start to red at its end.
fn time_colour(f: f64) -> Color32 {
    let f = f.clamp(0.0, 1.0) as f32;
    Color32::from_rgb((60.0 + 195.0 * f) as u8, (120.0 - 60.0 * f) as u8, (255.0 - 195.0 * f) as u8)
}

impl egui_tiles::Behavior<Graph> for Data<'_> {
    fn tab_title_for_pane(&mut self, pane: &Graph) -> egui::WidgetText {
        pane.title().into()
    }

    fn is_tab_closable(&self, _tiles: &Tiles<Graph>, _tile_id: TileId) -> bool {
        true
    }

    fn simplification_options(&self) -> SimplificationOptions {
        SimplificationOptions { all_panes_must_have_tabs: true, ..SimplificationOptions::default() }
    }

    fn pane_ui(&mut self, ui: &mut egui::Ui, tile_id: TileId, pane: &mut Graph) -> UiResponse {
        let response = match pane {
            Graph::Time { signals } => self.time_pane(ui, tile_id, signals),
            Graph::Xy { x, y } => self.xy_pane(ui, tile_id, x, y),
            Graph::Spectrum { signal, db } => self.spectrum_pane(ui, tile_id, signal, db),
        };
        if let Some(payload) = response.dnd_release_payload::<String>() {
            self.dropped = Some((tile_id, (*payload).clone()));
        }
        if response.clicked() || response.secondary_clicked() {
            self.target = Some(tile_id);
        }
        UiResponse::None
    }
}

impl Data<'_> {
    fn time_pane(&mut self, ui: &mut egui::Ui, tile_id: TileId, names: &mut Vec<String>) -> egui::Response {
        let mut remove = None;
        ui.horizontal_wrapped(|ui| {
            for (i, n) in names.iter().enumerate() {
                ui.label(RichText::new(n).color(COLOURS[i % COLOURS.len()]));
                if ui.small_button("×").on_hover_text(format!("take {n} off this chart")).clicked() {
                    remove = Some(i);
                }
            }
            // The names above are the key (each in its trace's colour): a legend inside the
            // plot would cover the traces.
            if !self.ghost.is_empty() {
                ui.label(RichText::new(format!("dashed: {}", self.ghost_label)).weak());
            }
            if !self.faults.is_empty() {
                ui.label(RichText::new("red lines: faults").color(FAULT));
            }
            if self.target == Some(tile_id) {
                ui.label(RichText::new("(+ adds here)").weak());
            }
        });
        if let Some(i) = remove {
            names.remove(i);
        }
        let pixels = ui.available_width().max(10.0) as usize;
        let chosen: Vec<&Signal> = names.iter().filter_map(|n| signals::find(n)).collect();
        let (t0, t1) = (self.t0, self.t1);
        let live: Vec<(String, Vec<[f64; 2]>)> =
            chosen.iter().map(|s| (s.label(), decimated(s, self.rows, self.ks, t0, t1, pixels))).collect();
        let ghost: Vec<(String, Vec<[f64; 2]>)> = if self.ghost.is_empty() {
            Vec::new()
        } else {
            chosen
                .iter()
                .map(|s| {
                    (format!("{} ({})", s.name, self.ghost_label), decimated(s, self.ghost, self.ks, t0, t1, pixels))
                })
                .collect()
        };
        let (a, b) = (self.a, self.b);
        let faults = self.faults;
        let r = Plot::new(("wb-time", tile_id))
            .allow_drag(false)
            .allow_scroll(false)
            .allow_zoom(false)
            .allow_boxed_zoom(false)
            .allow_double_click_reset(false)
            .y_axis_min_width(48.0)
            .show(ui, |plot_ui| {
                plot_ui.set_plot_bounds_x(t0..=t1);
                plot_ui.set_auto_bounds([false, true]);
                for (i, (name, pts)) in ghost.into_iter().enumerate() {
                    let c = COLOURS[i % COLOURS.len()].gamma_multiply(0.5);
                    plot_ui.line(Line::new(name, PlotPoints::from(pts)).color(c).style(LineStyle::dashed_loose()));
                }
                for (i, (name, pts)) in live.into_iter().enumerate() {
                    plot_ui.line(Line::new(name, PlotPoints::from(pts)).color(COLOURS[i % COLOURS.len()]).width(1.5));
                }
                for (t, what) in faults {
                    plot_ui
                        .vline(VLine::new(what.clone(), *t).color(FAULT).width(1.0).style(LineStyle::dashed_dense()));
                }
                for (t, c, n) in [(a, CURSOR_A, "A"), (b, CURSOR_B, "B")] {
                    if let Some(t) = t {
                        plot_ui.vline(VLine::new(format!("cursor {n}"), t).color(c).width(1.5));
                    }
                }
            });
        if let Some(pos) = r.response.interact_pointer_pos()
            && (r.response.clicked() || r.response.secondary_clicked())
        {
            let t = r.transform.value_from_position(pos).x.clamp(t0, t1);
            let b_cursor = r.response.secondary_clicked() || ui.input(|i| i.modifiers.shift);
            self.set_cursor = Some((!b_cursor, t));
        }
        r.response
    }

    fn xy_pane(&mut self, ui: &mut egui::Ui, tile_id: TileId, x: &mut String, y: &mut String) -> egui::Response {
        ui.horizontal(|ui| {
            signal_picker(ui, ("wb-xy-x", tile_id), "x", x);
            signal_picker(ui, ("wb-xy-y", tile_id), "y", y);
        });
        let (Some(sx), Some(sy)) = (signals::find(x), signals::find(y)) else {
            return ui.label("pick two signals");
        };
        let pts: Vec<[f64; 2]> = self.rows.iter().map(|r| [sx.value(r, self.ks), sy.value(r, self.ks)]).collect();
        // The area per cycle of x is the energy a hysteresis loop dissipates in one cycle;
        // the window's, over however many cycles it holds, is named as such.
        let area = window::loop_area(&pts);
        let unit = format!("{}·{}", sy.unit, sx.unit);
        let per_cycle = match window::loop_area_per_cycle(&pts) {
            Some((a, n)) => format!(
                "area per cycle {} {unit} ({n} whole cycle{})",
                fmt_value(a.abs()),
                if n == 1 { "" } else { "s" }
            ),
            None => "no whole cycle of x".to_string(),
        };
        ui.label(format!(
            "colour: time, blue {:.2} s → red {:.2} s · {per_cycle} · over the window {} {unit} ({})",
            self.t0,
            self.t1,
            fmt_value(area.abs()),
            if area < 0.0 { "clockwise" } else { "anticlockwise" }
        ));
        // The curve in segments of one colour each, from the window's start to its end.
        const SEGMENTS: usize = 24;
        let n = pts.len();
        Plot::new(("wb-xy", tile_id))
            .x_axis_label(sx.label())
            .y_axis_label(sy.label())
            .y_axis_min_width(72.0)
            .show(ui, |plot_ui| {
                if n >= 2 {
                    let step = n.div_ceil(SEGMENTS);
                    for k in (0..n - 1).step_by(step) {
                        let seg: Vec<[f64; 2]> = pts[k..(k + step + 1).min(n)].to_vec();
                        plot_ui.line(
                            Line::new("", PlotPoints::from(seg)).color(time_colour(k as f64 / n as f64)).width(1.5),
                        );
                    }
                }
            })
            .response
    }

    fn spectrum_pane(
        &mut self,
        ui: &mut egui::Ui,
        tile_id: TileId,
        name: &mut String,
        db: &mut bool,
    ) -> egui::Response {
        ui.horizontal(|ui| {
            signal_picker(ui, ("wb-spectrum", tile_id), "signal", name);
            ui.checkbox(db, "dB");
        });
        let Some(s) = signals::find(name) else { return ui.label("pick a signal") };
        let values: Vec<f64> = self.rows.iter().map(|r| s.value(r, self.ks)).collect();
        let dt = if self.rows.len() > 1 {
            (self.rows[self.rows.len() - 1][0] - self.rows[0][0]) / (self.rows.len() - 1) as f64
        } else {
            0.0
        };
        let Some(sp) = spectrum::spectrum(&values, dt) else {
            return ui.label("too few samples in the window for a spectrum");
        };
        match sp.peak() {
            Some(p) => ui.label(format!(
                "peak {:.3} Hz: {} {} ({:.1} dB) · Hann window, {} samples, {:.3} Hz bins",
                p.frequency,
                fmt_value(p.amplitude),
                s.unit,
                Spectrum::db(p.amplitude),
                values.len(),
                sp.resolution
            )),
            None => ui.label(""),
        };
        let nyquist = sp.frequency.last().copied().unwrap_or(1.0);
        let shown = nyquist.min(60.0);
        let pts: Vec<[f64; 2]> = sp
            .frequency
            .iter()
            .zip(&sp.amplitude)
            .filter(|(f, _)| **f <= shown)
            .map(|(f, a)| [*f, if *db { Spectrum::db(*a) } else { *a }])
            .collect();
        let unit = if *db { format!("dB re 1 {}", s.unit) } else { s.unit.to_string() };
        Plot::new(("wb-spectrum", tile_id))
            .x_axis_label("frequency (Hz)")
            .y_axis_label(unit)
            .y_axis_min_width(56.0)
            .show(ui, |plot_ui| {
                plot_ui.set_plot_bounds_x(0.0..=shown);
                plot_ui.set_auto_bounds([false, true]);
                plot_ui.line(Line::new(s.name.clone(), PlotPoints::from(pts)).color(COLOURS[0]));
            })
            .response
    }
}

fn signal_picker(ui: &mut egui::Ui, id: impl std::hash::Hash + std::fmt::Debug, label: &str, value: &mut String) {
    let label = ui.label(label);
    let r = egui::ComboBox::from_id_salt(id).selected_text(value.as_str()).height(400.0).show_ui(ui, |ui| {
        for s in signals::catalogue() {
            ui.selectable_value(value, s.name.clone(), format!("{} ({})", s.name, s.unit))
                .on_hover_text(&s.description);
        }
    });
    r.response.labelled_by(label.id);
}

/// One row of the cursor read-out.
#[derive(Debug, Clone, PartialEq)]
pub struct Readout {
    /// The trace (a signal, or a signal of the ghost).
    pub trace: String,
    /// Its unit.
    pub unit: &'static str,
    /// What the cursors read.
    pub between: Between,
}

impl Workbench {
    /// The panes as they are.
    #[must_use]
    pub fn tree(&self) -> &Tree<Graph> {
        &self.tree
    }

    /// The panes, in the tree's order.
    #[must_use]
    pub fn panes(&self) -> Vec<&Graph> {
        let mut out = Vec::new();
        if let Some(root) = self.tree.root() {
            collect(&self.tree.tiles, root, &mut out);
        }
        out
    }

    /// Show a layout.
    pub fn load_layout(&mut self, layout: &Layout) {
        self.tree = layout.tree.clone();
        self.layout_name.clone_from(&layout.name);
        self.target = None;
    }

    /// The present arrangement under the name in the field.
    #[must_use]
    pub fn layout(&self) -> Layout {
        Layout { name: self.layout_name.clone(), tree: self.tree.clone() }
    }

    /// Add a pane beside the others.
    pub fn add_pane(&mut self, pane: Graph) -> TileId {
        let id = self.tree.tiles.insert_pane(pane);
        match self.tree.root() {
            Some(root) if matches!(self.tree.tiles.get(root), Some(egui_tiles::Tile::Container(_))) => {
                if let Some(egui_tiles::Tile::Container(c)) = self.tree.tiles.get_mut(root) {
                    c.add_child(id);
                }
            }
            Some(root) => {
                let v = self.tree.tiles.insert_vertical_tile(vec![root, id]);
                self.tree.root = Some(v);
            }
            None => self.tree.root = Some(id),
        }
        id
    }

    /// Add a signal to a time chart (the target one, else the first), or onto a new one.
    pub fn add_signal(&mut self, name: &str, onto: Option<TileId>) {
        let target = onto.or(self.target).filter(|t| matches!(self.tree.tiles.get_pane(t), Some(Graph::Time { .. })));
        let target = target.or_else(|| {
            self.tree
                .tiles
                .iter()
                .find(|(_, t)| matches!(t, egui_tiles::Tile::Pane(Graph::Time { .. })))
                .map(|(id, _)| *id)
        });
        match target.and_then(|t| self.tree.tiles.get_mut(t)) {
            Some(egui_tiles::Tile::Pane(Graph::Time { signals })) => {
                if !signals.iter().any(|s| s == name) {
                    signals.push(name.to_string());
                }
            }
            _ => {
                self.add_pane(Graph::Time { signals: vec![name.to_string()] });
            }
        }
    }

    /// Put cursor A or B at `t`, s.
    pub fn set_cursor(&mut self, a: bool, t: f64) {
        if a {
            self.a = Some(t);
        } else {
            self.b = Some(t);
        }
    }

    /// The signals on the time charts, each once, in order.
    #[must_use]
    pub fn charted(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for p in self.panes() {
            if let Graph::Time { signals } = p {
                for s in signals {
                    if !out.contains(s) {
                        out.push(s.clone());
                    }
                }
            }
        }
        out
    }

    /// What the A/B cursors read of every charted signal (and its ghost), from the full-
    /// resolution rows; empty until both cursors are set.
    #[must_use]
    pub fn readout(&self, rows: &[Row], ks: f64) -> Vec<Readout> {
        let (Some(a), Some(b)) = (self.a, self.b) else { return Vec::new() };
        let (lo, hi) = (a.min(b), a.max(b));
        let ghost = self.ghost.as_ref().map(|g| (g.label.clone(), g.between(lo, hi)));
        let mut out = Vec::new();
        for name in self.charted() {
            let Some(s) = signals::find(&name) else { continue };
            if let Some(between) = window::between(&full(s, rows, ks), a, b) {
                out.push(Readout { trace: s.name.clone(), unit: s.unit, between });
            }
            if let Some((label, g)) = &ghost
                && let Some(between) = window::between(&full(s, g, ks), a, b)
            {
                out.push(Readout { trace: format!("{} ({label})", s.name), unit: s.unit, between });
            }
        }
        out
    }

    /// Keep the session's run as the ghost.
    pub fn keep_run<S: Driven>(&mut self, session: &S) {
        let h = session.history();
        let rows: Vec<Row> = h.recent_between(f64::NEG_INFINITY, f64::INFINITY).copied().collect();
        let first_fault = first_fault(session, rows.first().map_or(0.0, |r| r[0]), session.time());
        let marks =
            session.marks_between(f64::NEG_INFINITY, f64::INFINITY).into_iter().map(|m| (m.t, m.label)).collect();
        self.message = format!("kept this run to {:.2} s as the ghost ({} rows)", session.time(), rows.len());
        self.ghost = Some(Ghost { label: "last run".into(), rows, first_fault, marks, offset: 0.0 });
    }

    /// Load a recording (CSV, or MCAP for a `.mcap` file) as the ghost.
    ///
    /// # Errors
    /// It cannot be read (file, line, field).
    pub fn load_ghost(&mut self, path: &Path) -> Result<(), String> {
        let rows = tvc_core::replay::read_rows(path)?;
        self.message = format!("overlaid {} ({} rows)", path.display(), rows.len());
        let label = path.file_name().map_or_else(|| "recording".into(), |n| n.to_string_lossy().into_owned());
        self.ghost = Some(Ghost { label, rows, first_fault: None, marks: Vec::new(), offset: 0.0 });
        Ok(())
    }

    /// Shift the ghost so that its mark `label` falls on the live run's mark of that label
    /// (the first of each); says why not when either run lacks it.
    ///
    /// # Errors
    /// No ghost, or either run has no such mark.
    pub fn align_on(&mut self, label: &str, live: &[(f64, String)]) -> Result<f64, String> {
        let g = self.ghost.as_mut().ok_or("no ghost to align")?;
        let theirs = g.marks.iter().find(|m| m.1 == label).ok_or_else(|| format!("the ghost has no mark {label}"))?;
        let ours = live.iter().find(|m| m.1 == label).ok_or_else(|| format!("this run has no mark {label}"))?;
        g.offset = ours.0 - theirs.0;
        Ok(g.offset)
    }

    /// The visible window's rows of the charted signals as CSV (`t_s` first).
    #[must_use]
    pub fn visible_csv(&self, rows: &[Row], ks: f64) -> String {
        let chosen: Vec<&Signal> = self.charted().iter().filter_map(|n| signals::find(n)).collect();
        let mut out = String::from("t_s");
        for s in &chosen {
            out.push(',');
            out.push_str(&s.name);
        }
        out.push('\n');
        for r in rows {
            out.push_str(&tvc_core::diag::short(r[0]));
            for s in &chosen {
                out.push(',');
                out.push_str(&format!("{}", s.value(r, ks)));
            }
            out.push('\n');
        }
        out
    }
}

fn collect<'t>(tiles: &'t Tiles<Graph>, id: TileId, out: &mut Vec<&'t Graph>) {
    match tiles.get(id) {
        Some(egui_tiles::Tile::Pane(p)) => out.push(p),
        Some(egui_tiles::Tile::Container(c)) => {
            for child in c.children() {
                collect(tiles, *child, out);
            }
        }
        None => {}
    }
}

fn first_fault<S: Driven>(session: &S, t0: f64, t1: f64) -> Option<f64> {
    session.marks_between(t0, t1).into_iter().find(|m| m.kind == tvc_core::marks::MarkKind::Fault).map(|m| m.t)
}

/// The workbench over the chart window, with the preferences' saved layouts.
impl Pane for Workbench {
    fn ui<S: Driven>(&mut self, ui: &mut egui::Ui, c: &mut Console<'_, S>) {
        let (t0, t1) = c.chart_view.range(c.session.time());
        show(ui, self, c.session, &mut c.prefs.layouts, t0, t1);
    }
}

/// Draw the workbench over the session's visible window `t0..t1`; `layouts` are the saved
/// ones (the preferences').
pub fn show<S: Driven>(
    ui: &mut egui::Ui,
    wb: &mut Workbench,
    session: &S,
    layouts: &mut Vec<Layout>,
    t0: f64,
    t1: f64,
) {
    // A window reaching before the session's first row starts at that row instead: at 2.5 s
    // a 5 s window shows 0 to 5 s, not an empty −2.5 to 0 s.
    let start = session.history().start().unwrap_or(0.0);
    let (t0, t1) = if t0 < start { (start, start + (t1 - t0)) } else { (t0, t1) };
    let ks = session.params().flexseal.spring_rate;
    let rows: Vec<Row> = session.history().recent_between(t0, t1).copied().collect();
    if let Some(said) = wb.shot.lock().ok().and_then(|mut m| m.take()) {
        wb.message = said;
    }
    egui::Panel::left("wb-browser").resizable(true).default_size(230.0).show(ui, |ui| browser(ui, wb));
    egui::Panel::bottom("wb-controls").show(ui, |ui| controls(ui, wb, session, layouts, &rows, ks));
    egui::Panel::bottom("wb-readout").resizable(true).default_size(190.0).min_size(120.0).show(ui, |ui| {
        egui::ScrollArea::vertical()
            .id_salt("wb-readout-scroll")
            .auto_shrink([false, false])
            .show(ui, |ui| readout_table(ui, wb, &rows, ks));
    });
    let ghost_rows = wb.ghost.as_ref().map(|g| g.between(t0, t1)).unwrap_or_default();
    let ghost_label = wb.ghost.as_ref().map(|g| g.label.clone()).unwrap_or_default();
    let faults: Vec<(f64, String)> = session
        .marks_between(t0, t1)
        .into_iter()
        .filter(|m| m.kind == tvc_core::marks::MarkKind::Fault)
        .map(|m| (m.t, m.label))
        .collect();
    let mut data = Data {
        rows: &rows,
        ghost: &ghost_rows,
        ghost_label: &ghost_label,
        faults: &faults,
        ks,
        t0,
        t1,
        a: wb.a,
        b: wb.b,
        set_cursor: None,
        dropped: None,
        target: wb.target,
    };
    if rows.is_empty() {
        ui.label("no full-resolution rows in this window: run the session, or narrow the window");
    }
    wb.tree.ui(&mut data, ui);
    let (set, dropped, target) = (data.set_cursor, data.dropped, data.target);
    wb.target = target;
    if let Some((a, t)) = set {
        wb.set_cursor(a, t);
    }
    if let Some((tile, name)) = dropped {
        wb.add_signal(&name, Some(tile));
    }
}

fn browser(ui: &mut egui::Ui, wb: &mut Workbench) {
    let title = ui.label(RichText::new("signals").strong());
    ui.add(egui::TextEdit::singleline(&mut wb.search).hint_text("search: rock pressure").desired_width(f32::INFINITY))
        .labelled_by(title.id);
    ui.label(RichText::new("drag onto a chart, or + to add").weak().small());
    let found = signals::search(&wb.search);
    let mut add = None;
    egui::ScrollArea::vertical().id_salt("wb-signals").show(ui, |ui| {
        for s in found {
            ui.horizontal(|ui| {
                if ui.small_button("+").on_hover_text(format!("add {} to a chart", s.name)).clicked() {
                    add = Some(s.name.clone());
                }
                let id = egui::Id::unique(("wb-signal", &s.name));
                ui.dnd_drag_source(id, s.name.clone(), |ui| {
                    ui.label(format!("{} ({})", s.name, s.unit));
                })
                .response
                .on_hover_text(&s.description);
            });
        }
    });
    if let Some(name) = add {
        wb.add_signal(&name, None);
    }
    ui.separator();
    ui.horizontal_wrapped(|ui| {
        if ui.button("new time chart").clicked() {
            wb.add_pane(Graph::Time { signals: Vec::new() });
        }
        if ui.button("new XY").clicked() {
            wb.add_pane(Graph::Xy { x: "tilt_deg".into(), y: "tilt_t4_inlbf".into() });
        }
        if ui.button("new spectrum").clicked() {
            wb.add_pane(Graph::Spectrum { signal: "tilt_error_deg".into(), db: false });
        }
    });
}

fn controls<S: Driven>(
    ui: &mut egui::Ui,
    wb: &mut Workbench,
    session: &S,
    layouts: &mut Vec<Layout>,
    rows: &[Row],
    ks: f64,
) {
    ui.horizontal_wrapped(|ui| {
        layout_picker(ui, wb, layouts);
        ui.separator();
        file_actions(ui, wb, rows, ks);
    });
    ui.horizontal_wrapped(|ui| {
        ghost_controls(ui, wb, session);
        ui.separator();
        cursor_labels(ui, wb);
    });
    if !wb.message.is_empty() {
        ui.label(RichText::new(&wb.message).small());
    }
}

/// The layouts (built in and saved) to pick from, and the current one's name to save it as.
fn layout_picker(ui: &mut egui::Ui, wb: &mut Workbench, layouts: &mut Vec<Layout>) {
    let title = ui.label(RichText::new("layout").strong());
    let mut all = built_in_layouts();
    all.extend(layouts.iter().cloned());
    let mut pick = None;
    egui::ComboBox::from_id_salt("wb-layouts")
        .selected_text(wb.layout_name.as_str())
        .show_ui(ui, |ui| {
            for l in &all {
                if ui.selectable_label(l.name == wb.layout_name, &l.name).clicked() {
                    pick = Some(l.clone());
                }
            }
        })
        .response
        .labelled_by(title.id);
    if let Some(l) = pick {
        wb.load_layout(&l);
    }
    let named = ui.label("named");
    ui.add(egui::TextEdit::singleline(&mut wb.layout_name).desired_width(160.0)).labelled_by(named.id);
    if ui.button("save layout").clicked() {
        let l = wb.layout();
        layouts.retain(|k| k.name != l.name);
        wb.message = format!("layout {} saved with the preferences", l.name);
        layouts.push(l);
    }
}

/// The file the layout, the ghost, the visible rows or a picture of the window go to or
/// come from, and the buttons that do so.
fn file_actions(ui: &mut egui::Ui, wb: &mut Workbench, rows: &[Row], ks: f64) {
    let file = ui.label("file");
    ui.add(egui::TextEdit::singleline(&mut wb.file).hint_text("path").desired_width(220.0)).labelled_by(file.id);
    let path = PathBuf::from(wb.file.trim());
    if ui.button("export layout").clicked() {
        wb.message = match export_layout(&wb.layout(), &path) {
            Ok(()) => format!("layout {} written to {}", wb.layout_name, path.display()),
            Err(e) => e,
        };
    }
    if ui.button("import layout").clicked() {
        wb.message = match import_layout(&path) {
            Ok(l) => {
                let m = format!("layout {} read from {}", l.name, path.display());
                wb.load_layout(&l);
                m
            }
            Err(e) => e,
        };
    }
    if ui.button("overlay recording").clicked()
        && let Err(e) = wb.load_ghost(&path)
    {
        wb.message = e;
    }
    if ui.button("export visible CSV").clicked() {
        wb.message = match std::fs::write(&path, wb.visible_csv(rows, ks)) {
            Ok(()) => {
                format!("{} rows of {} signals written to {}", rows.len(), wb.charted().len(), path.display())
            }
            Err(e) => format!("{}: {e}", path.display()),
        };
    }
    if ui.button("export PNG").on_hover_text("a picture of the window, to the file").clicked() {
        let (done, to) = (std::sync::Arc::clone(&wb.shot), path.clone());
        ui.ctx().request_screenshot(move |image| {
            let said = match save_png(&image, &to) {
                Ok(()) => format!("picture of the window written to {}", to.display()),
                Err(e) => e,
            };
            if let Ok(mut m) = done.lock() {
                *m = Some(said);
            }
        });
        ui.ctx().request_repaint();
        wb.message = format!("taking a picture of the window, to {}", path.display());
    }
}

/// The ghost run: kept from this one or read from a recording, shifted by hand, onto the
/// first fault or onto a chosen event, or dropped.
fn ghost_controls<S: Driven>(ui: &mut egui::Ui, wb: &mut Workbench, session: &S) {
    ui.label(RichText::new("overlay").strong());
    if ui.button("keep this run as ghost").clicked() {
        wb.keep_run(session);
    }
    let live_fault = first_fault(session, f64::NEG_INFINITY, f64::INFINITY);
    if let Some(g) = &mut wb.ghost {
        let shift = ui.label(format!("ghost: {} ({} rows), shifted by", g.label, g.rows.len()));
        ui.add(egui::DragValue::new(&mut g.offset).speed(0.01).suffix(" s")).labelled_by(shift.id);
        if let (Some(live), Some(theirs)) = (live_fault, g.first_fault)
            && ui.button("align on the first fault").clicked()
        {
            g.offset = live - theirs;
        }
        if !g.marks.is_empty() {
            let mut pick = None;
            let align = ui.label("align on");
            egui::ComboBox::from_id_salt("wb-align")
                .selected_text("an event")
                .show_ui(ui, |ui| {
                    let mut seen = std::collections::BTreeSet::new();
                    for (_, label) in &g.marks {
                        if seen.insert(label.clone()) && ui.selectable_label(false, label).clicked() {
                            pick = Some(label.clone());
                        }
                    }
                })
                .response
                .labelled_by(align.id)
                .on_hover_text("shift the ghost so that this event falls on the same event of this run");
            if let Some(label) = pick {
                let live: Vec<(f64, String)> = session
                    .marks_between(f64::NEG_INFINITY, f64::INFINITY)
                    .into_iter()
                    .map(|m| (m.t, m.label))
                    .collect();
                wb.message = match wb.align_on(&label, &live) {
                    Ok(offset) => format!("ghost aligned on {label}: shifted by {offset:.3} s"),
                    Err(e) => e,
                };
            }
        }
        if wb.ghost.is_some() && ui.button("drop ghost").clicked() {
            wb.ghost = None;
        }
    } else {
        ui.label(RichText::new("none").weak());
    }
}

/// Where the cursors A and B stand, and how to set or clear them.
fn cursor_labels(ui: &mut egui::Ui, wb: &mut Workbench) {
    ui.label(RichText::new("cursors").strong());
    ui.label(RichText::new("click a time chart for A, shift-click or right-click for B").weak().small());
    for (name, c) in [("A", wb.a), ("B", wb.b)] {
        ui.label(match c {
            Some(t) => format!("{name} {t:.3} s"),
            None => format!("{name} —"),
        });
    }
    if (wb.a.is_some() || wb.b.is_some()) && ui.button("clear cursors").clicked() {
        (wb.a, wb.b) = (None, None);
    }
}

fn readout_table(ui: &mut egui::Ui, wb: &Workbench, rows: &[Row], ks: f64) {
    let readout = wb.readout(rows, ks);
    let (Some(a), Some(b)) = (wb.a, wb.b) else {
        ui.label(RichText::new("set both cursors to read the deltas and the statistics between them").weak());
        return;
    };
    ui.label(format!("A {a:.3} s, B {b:.3} s, Δt {:.4} s", b - a));
    egui::Grid::new("wb-readout-grid").striped(true).num_columns(10).show(ui, |ui| {
        for h in ["trace", "A", "B", "Δ", "slope /s", "mean", "RMS", "min", "max", "samples"] {
            ui.label(RichText::new(h).strong());
        }
        ui.end_row();
        for r in &readout {
            let v = &r.between;
            ui.label(format!("{} ({})", r.trace, r.unit));
            for x in [v.a, v.b, v.dv, v.slope, v.mean, v.rms, v.min, v.max] {
                ui.label(fmt_value(x));
            }
            ui.label(format!("{}", v.samples));
            ui.end_row();
        }
    });
}

/// Write a layout as JSON.
///
/// # Errors
/// The file cannot be written.
pub fn export_layout(l: &Layout, path: &Path) -> Result<(), String> {
    let text = serde_json::to_string_pretty(l).map_err(|e| format!("layout: {e}"))?;
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

/// Read a layout written by [`export_layout`].
///
/// # Errors
/// The file cannot be read, is not such a layout (line and column), or names a signal the
/// catalogue does not have.
pub fn import_layout(path: &Path) -> Result<Layout, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let l: Layout = serde_json::from_str(&text)
        .map_err(|e| format!("{}:{}:{}: not a workbench layout: {e}", path.display(), e.line(), e.column()))?;
    for (_, t) in l.tree.tiles.iter() {
        if let egui_tiles::Tile::Pane(p) = t {
            let names: Vec<&String> = match p {
                Graph::Time { signals } => signals.iter().collect(),
                Graph::Xy { x, y } => vec![x, y],
                Graph::Spectrum { signal, .. } => vec![signal],
            };
            if let Some(bad) = names.into_iter().find(|n| signals::find(n).is_none()) {
                return Err(format!("{}: the layout names a signal `{bad}` the console does not have", path.display()));
            }
        }
    }
    Ok(l)
}

/// A picture of the window as a PNG.
fn save_png(image: &egui::ColorImage, path: &Path) -> Result<(), String> {
    let [w, h] = image.size;
    let bytes: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_srgba_unmultiplied()).collect();
    let (w, h) = (u32::try_from(w).unwrap_or(0), u32::try_from(h).unwrap_or(0));
    let picture = image::RgbaImage::from_raw(w, h, bytes).ok_or_else(|| "the picture has no pixels".to_string())?;
    picture.save_with_format(path, image::ImageFormat::Png).map_err(|e| format!("{}: {e}", path.display()))
}
