//! Strip charts: what each chart shows (the data model, tested without a screen) and its
//! drawing with `egui_plot`, linked in time, with legends that toggle traces, a hover read-out
//! of every trace, box zoom, pause and scroll-back over the whole session.

use egui::{Color32, Id};
use egui_plot::{HLine, HoverPosition, Legend, Line, LineStyle, Plot, PlotPoints, VLine};
use serde::{Deserialize, Serialize};
use tvc_core::Params;
use tvc_core::alarms::POSITION_ERROR_LIMIT;
use tvc_core::history::History;
use tvc_core::telemetry::column;

use tvc_faces::Driven;
use tvc_faces::chart_window::ChartWindow;

use crate::console::{Console, Pane};
pub use tvc_faces::chart_window::{DEFAULT_WINDOW, MAX_WINDOW, MIN_WINDOW};

/// The strip charts pane: the charts the configuration and the view call for, over the
/// chart window, with the debrief's marks (faults, operator actions, alarms) in it.
#[derive(Debug, Default)]
pub struct ChartsPane;

impl Pane for ChartsPane {
    fn ui<S: Driven>(&mut self, ui: &mut egui::Ui, c: &mut Console<'_, S>) {
        let now = c.session.time();
        let layout = layout(c.session.params(), c.board.gimbal_limit_deg, c.prefs.expert, c.prefs.lower);
        let (t0, t1) = c.chart_view.range(now);
        let marks: Vec<(f64, Color32)> =
            c.session.marks_between(t0, t1).into_iter().map(|m| (m.t, crate::panels::mark_colour(m.kind))).collect();
        show(ui, c.session.history(), &layout, c.chart_view, now, &marks);
    }
}

/// One trace: a telemetry column drawn in a colour.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Legend name, with its unit.
    pub name: String,
    /// Telemetry column index.
    pub column: usize,
    /// Colour.
    pub color: Color32,
    /// Commanded traces are dashed and drawn on top, so they stay visible under good tracking.
    pub commanded: bool,
}

/// A horizontal limit line.
#[derive(Debug, Clone, PartialEq)]
pub struct Limit {
    /// Legend name.
    pub name: String,
    /// Values (drawn at each).
    pub values: Vec<f64>,
    /// Colour.
    pub color: Color32,
}

/// One strip chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// Title and unit.
    pub title: &'static str,
    /// Its traces.
    pub traces: Vec<Trace>,
    /// Its limit lines.
    pub limits: Vec<Limit>,
    /// Draw a ±0.23° accuracy band around each commanded trace.
    pub accuracy_band: bool,
}

/// Which lower channels the charts show.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum LowerChannels {
    /// Servovalve currents and supply pressures.
    CurrentsAndPressures,
    /// Spool positions and supply flows.
    SpoolsAndFlows,
}

const CMD: Color32 = Color32::from_rgb(200, 200, 200);
const PITCH: Color32 = Color32::from_rgb(80, 200, 240);
const YAW: Color32 = Color32::from_rgb(240, 200, 60);
const LIMIT: Color32 = Color32::from_rgb(230, 80, 80);

fn trace(name: &str, col: &str, color: Color32, commanded: bool) -> Trace {
    let column = column(col).unwrap_or_else(|| unreachable!("telemetry has no column {col}"));
    Trace { name: name.to_string(), column, color, commanded }
}

/// A chart of one quantity on both actuators (tilt and rock columns `tilt_{suffix}`,
/// `rock_{suffix}`), with an optional limit line.
fn tilt_rock(title: &'static str, what: &str, suffix: &str, unit: &str, limit: Option<Limit>) -> Chart {
    Chart {
        title,
        traces: vec![
            trace(&format!("tilt {what} ({unit})"), &format!("tilt_{suffix}"), PITCH, false),
            trace(&format!("rock {what} ({unit})"), &format!("rock_{suffix}"), YAW, false),
        ],
        limits: limit.into_iter().collect(),
        accuracy_band: false,
    }
}

/// The four charts for an engine's configuration: angles, pressure differences, currents or
/// spools, supply pressures or flows, with their limit lines.
#[must_use]
pub fn layout(p: &Params, gimbal: f64, expert: bool, lower: LowerChannels) -> Vec<Chart> {
    let (a, b) = if expert { ("tilt", "rock") } else { ("pitch", "yaw") };
    let angles = Chart {
        title: "nozzle angle (deg)",
        traces: vec![
            trace(&format!("{a} measured (deg)"), &format!("{a}_deg"), PITCH, false),
            trace(&format!("{b} measured (deg)"), &format!("{b}_deg"), YAW, false),
            trace(&format!("{a} commanded (deg)"), &format!("{a}_cmd_deg"), CMD, true),
            trace(&format!("{b} commanded (deg)"), &format!("{b}_cmd_deg"), Color32::from_rgb(170, 140, 230), true),
        ],
        limits: vec![Limit {
            name: format!("gimbal limit ±{gimbal:.1}°"),
            values: vec![gimbal, -gimbal],
            color: LIMIT,
        }],
        accuracy_band: true,
    };
    let pressures = tilt_rock("pressure difference P1 − P2 (psi)", "ΔP", "dp_psi", "psi", None);
    let symmetric = |name: String, v: f64| Some(Limit { name, values: vec![v, -v], color: LIMIT });
    let (currents, supply) = match lower {
        LowerChannels::CurrentsAndPressures => (
            tilt_rock(
                "servovalve current (mA)",
                "current",
                "ic_ma",
                "mA",
                symmetric(format!("current limit ±{:.0} mA", p.lcu.current_limit), p.lcu.current_limit),
            ),
            tilt_rock(
                "supply pressure (psi)",
                "supply",
                "ps_psi",
                "psi",
                Some(Limit {
                    name: format!("supply alarm {:.0} psi", p.supply.alarm_pressure),
                    values: vec![p.supply.alarm_pressure],
                    color: LIMIT,
                }),
            ),
        ),
        LowerChannels::SpoolsAndFlows => (
            tilt_rock(
                "servovalve spool (in)",
                "spool",
                "xsv_in",
                "in",
                symmetric(format!("spool stop ±{:.4} in", p.servovalve.spool_limit), p.servovalve.spool_limit),
            ),
            tilt_rock("supply flow (cis)", "supply flow", "qs_cis", "cis", None),
        ),
    };
    vec![angles, pressures, currents, supply]
}

/// What the charts show: the time window (kept by the rule both consoles share) and a box
/// zoom's value ranges.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ChartView {
    /// Following the simulation or paused at an end time, and the window's width.
    pub time: ChartWindow,
    /// A box zoom's value range per chart, while zoomed.
    pub zoom_y: [Option<(f64, f64)>; 4],
}

impl ChartView {
    /// The time range shown, `[t0, t1]`, when the simulation is at `now`.
    #[must_use]
    pub fn range(&self, now: f64) -> (f64, f64) {
        self.time.range(now)
    }

    /// Back to the live default: following, default window, no box zoom.
    pub fn reset(&mut self) {
        *self = Self::default();
    }
}

/// A trace's points over `[t0, t1]` with `pixels` buckets: min/max decimated, so at most two
/// points a pixel.
#[must_use]
pub fn points(history: &History, trace: &Trace, t0: f64, t1: f64, pixels: usize) -> Vec<[f64; 2]> {
    history.trace(trace.column, t0, t1, pixels)
}

/// The hover read-out at time `t`: every trace of a chart with its value there.
#[must_use]
pub fn readout(history: &History, chart: &Chart, t: f64) -> String {
    let mut s = format!("t = {t:.3} s");
    for tr in &chart.traces {
        match history.value_at(tr.column, t) {
            Some((lo, hi)) if lo == hi => s.push_str(&format!("\n{}: {}", tr.name, fmt_value(lo))),
            Some((lo, hi)) => s.push_str(&format!("\n{}: {} … {}", tr.name, fmt_value(lo), fmt_value(hi))),
            None => {}
        }
    }
    s
}

/// A value with enough digits for the quantities charted (degrees to thousandths, spools to
/// ten-thousandths of an inch, pressures to the psi).
#[must_use]
pub fn fmt_value(v: f64) -> String {
    let a = v.abs();
    if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 1.0 {
        format!("{v:.3}")
    } else {
        format!("{v:.4}")
    }
}

/// Draw the charts stacked in `ui`, sharing the time axis, with `marks` (time, colour: the
/// debrief's faults, actions and alarms) as vertical lines; updates `view` when the operator
/// box-zooms (which pauses at the zoomed range) or double-clicks (back to live).
pub fn show(
    ui: &mut egui::Ui,
    history: &History,
    charts: &[Chart],
    view: &mut ChartView,
    now: f64,
    marks: &[(f64, egui::Color32)],
) {
    let (t0, t1) = view.range(now);
    let height = ((ui.available_height() - 4.0 * ui.spacing().item_spacing.y) / charts.len() as f32).max(60.0);
    let link = Id::unique("strip-charts");
    for (i, chart) in charts.iter().enumerate() {
        let pixels = ui.available_width().max(10.0) as usize;
        let mut series: Vec<(&Trace, Vec<[f64; 2]>)> =
            chart.traces.iter().map(|tr| (tr, points(history, tr, t0, t1, pixels))).collect();
        // Measured first, commanded on top.
        series.sort_by_key(|(tr, _)| tr.commanded);
        let zoom = view.zoom_y[i];
        let response = Plot::new(("strip", i))
            .height(height)
            .legend(Legend::default().position(egui_plot::Corner::LeftTop).background_alpha(0.6))
            .link_axis(link, [true, false])
            .link_cursor(link, [true, false])
            .allow_drag(false)
            .allow_scroll(false)
            .allow_zoom(false)
            .allow_boxed_zoom(true)
            .allow_double_click_reset(false)
            .y_axis_min_width(48.0)
            .x_axis_label(if i + 1 == charts.len() { "t (s)" } else { "" })
            .label_formatter(|hover| {
                let x = match hover {
                    HoverPosition::NearDataPoint { position, .. } | HoverPosition::Elsewhere { position } => position.x,
                };
                Some(readout(history, chart, x))
            })
            .show(ui, |plot_ui| {
                plot_ui.set_plot_bounds_x(t0..=t1);
                match zoom {
                    Some((lo, hi)) => plot_ui.set_plot_bounds_y(lo..=hi),
                    None => plot_ui.set_auto_bounds([false, true]),
                }
                for limit in &chart.limits {
                    for v in &limit.values {
                        plot_ui.hline(
                            HLine::new(limit.name.clone(), *v).color(limit.color).style(LineStyle::dashed_dense()),
                        );
                    }
                }
                if chart.accuracy_band {
                    for (tr, pts) in series.iter().filter(|(tr, _)| tr.commanded) {
                        for sign in [1.0, -1.0] {
                            let band: Vec<[f64; 2]> =
                                pts.iter().map(|p| [p[0], p[1] + sign * POSITION_ERROR_LIMIT]).collect();
                            plot_ui.line(
                                Line::new(format!("±{POSITION_ERROR_LIMIT}° accuracy band"), PlotPoints::from(band))
                                    .color(tr.color.gamma_multiply(0.35))
                                    .style(LineStyle::dotted_dense())
                                    .width(1.0),
                            );
                        }
                    }
                }
                // Unnamed, so that they stay out of the legend.
                for (t, colour) in marks {
                    plot_ui.vline(VLine::new("", *t).color(colour.gamma_multiply(0.7)).width(1.0));
                }
                for (tr, pts) in series {
                    let mut line = Line::new(tr.name.clone(), PlotPoints::from(pts)).color(tr.color);
                    if tr.commanded {
                        line = line.style(LineStyle::dashed_loose()).width(1.5);
                    }
                    plot_ui.line(line);
                }
            });
        let r = &response.response;
        if r.double_clicked() {
            view.reset();
            continue;
        }
        let b = response.transform.bounds();
        let (x0, x1) = (b.min()[0], b.max()[0]);
        if (x0 - t0).abs() > 1e-9 * (1.0 + t1.abs()) || (x1 - t1).abs() > 1e-9 * (1.0 + t1.abs()) {
            // A box zoom: pause at the zoomed range, keep its value range on this chart.
            view.time.set_window(x1 - x0);
            view.time.pause_at(x1, (history.start().unwrap_or(0.0), now));
            view.zoom_y[i] = Some((b.min()[1], b.max()[1]));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tvc_core::Session;
    use tvc_core::{ControllerKind, EngineConfig, Params};

    fn session_after(lines: &[&str], seconds: f64) -> Session {
        let p = Params::embedded("flight").expect("flight");
        let mut s = Session::new(EngineConfig::new(p).controller(ControllerKind::Flcu));
        for l in lines {
            s.run_line(l).expect(l);
        }
        s.run_headless(seconds).expect("run");
        s
    }

    #[test]
    fn four_charts_with_the_limits_of_the_configuration() {
        let s = session_after(&[], 0.01);
        let charts = layout(
            s.engine().params(),
            s.engine().plant().gimbal_limit_deg(),
            false,
            LowerChannels::CurrentsAndPressures,
        );
        assert_eq!(charts.len(), 4);
        let gimbal = s.engine().plant().gimbal_limit_deg();
        assert_eq!(charts[0].limits[0].values, vec![gimbal, -gimbal]);
        assert_eq!(charts[2].limits[0].values, vec![60.0, -60.0], "the ±60 mA current limit");
        assert_eq!(charts[3].limits[0].values, vec![s.engine().params().supply.alarm_pressure]);
        assert!(charts[0].traces.iter().any(|t| t.commanded), "commanded traces are marked to draw on top");
        let spools =
            layout(s.engine().params(), s.engine().plant().gimbal_limit_deg(), true, LowerChannels::SpoolsAndFlows);
        assert!(spools[0].traces[0].name.starts_with("tilt"), "expert view charts tilt and rock");
        assert_eq!(spools[2].limits[0].values[0], s.engine().params().servovalve.spool_limit);
    }

    #[test]
    fn a_trace_never_has_more_points_than_twice_its_pixels_and_keeps_the_peak() {
        let s = session_after(&["step pitch 2"], 3.0);
        let charts = layout(
            s.engine().params(),
            s.engine().plant().gimbal_limit_deg(),
            false,
            LowerChannels::CurrentsAndPressures,
        );
        let measured = &charts[0].traces[0];
        for pixels in [50, 300, 1200] {
            let pts = points(s.history(), measured, 0.0, 3.0, pixels);
            assert!(pts.len() <= 2 * pixels, "{} points for {pixels} pixels", pts.len());
            let peak = pts.iter().map(|p| p[1]).fold(f64::MIN, f64::max);
            let true_peak = s.engine().telemetry().iter().map(|x| x.pitch_deg).fold(f64::MIN, f64::max);
            assert_eq!(peak, true_peak, "the overshoot's peak survives decimation at {pixels} px");
        }
    }

    #[test]
    fn the_readout_names_every_trace_with_its_value() {
        let s = session_after(&["step pitch 1"], 1.0);
        let charts = layout(
            s.engine().params(),
            s.engine().plant().gimbal_limit_deg(),
            false,
            LowerChannels::CurrentsAndPressures,
        );
        let text = readout(s.history(), &charts[0], 0.5);
        assert!(text.starts_with("t = 0.500 s"), "{text}");
        for tr in &charts[0].traces {
            assert!(text.contains(&tr.name), "{text} lacks {}", tr.name);
        }
        assert!(text.contains("pitch commanded (deg): 1.000"), "{text}");
    }

    #[test]
    fn a_reset_view_is_live_at_the_default_width_with_no_box_zoom() {
        let mut v = ChartView::default();
        v.time.set_window(0.5);
        v.time.pause_at(10.0, (0.0, 20.0));
        v.zoom_y[2] = Some((-1.0, 1.0));
        assert_eq!(v.range(30.0), (9.5, 10.0), "a paused view stays where it was");
        v.reset();
        assert_eq!((v.time.end(), v.time.window(), v.zoom_y), (None, DEFAULT_WINDOW, [None; 4]));
    }
}
