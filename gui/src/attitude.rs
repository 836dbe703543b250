//! The nozzle's attitude: the pitch/yaw plane with the gimbal limit circle, the commanded
//! point, and the measured nozzle with a trail that fades over the last seconds.

use egui::Color32;
use egui_plot::{Legend, Line, MarkerShape, Plot, PlotPoints, Points};
use tvc_core::Board;
use tvc_core::history::History;
use tvc_core::telemetry::Sample;
use tvc_core::telemetry::column;
use tvc_faces::Driven;

use crate::console::{Console, Pane};

/// The attitude pane.
#[derive(Debug, Default)]
pub struct AttitudePane;

impl Pane for AttitudePane {
    fn ui<S: Driven>(&mut self, ui: &mut egui::Ui, c: &mut Console<'_, S>) {
        show(ui, c.board, &c.session.sample_now(), c.session.history());
    }
}

/// How far back the trail reaches, s.
pub const TRAIL: f64 = 2.0;
/// Trail points drawn (the trail is decimated to this many, oldest faintest).
const TRAIL_POINTS: usize = 120;

/// The trail as (pitch, yaw) points, oldest first, decimated to at most `TRAIL_POINTS`.
#[must_use]
pub fn trail(history: &History, now: f64) -> Vec<[f64; 2]> {
    let (pc, yc) = (column("pitch_deg").unwrap_or(3), column("yaw_deg").unwrap_or(4));
    let rows: Vec<&[f64; 33]> = history.recent_between(now - TRAIL, now).collect();
    let every = rows.len().div_ceil(TRAIL_POINTS).max(1);
    rows.iter().step_by(every).map(|r| [r[pc], r[yc]]).collect()
}

/// Draw the attitude plane.
pub fn show(ui: &mut egui::Ui, b: &Board, s: &Sample, history: &History) {
    let limit = b.gimbal_limit_deg;
    let circle: Vec<[f64; 2]> = (0..=180)
        .map(|k| {
            let a = f64::from(k) * std::f64::consts::TAU / 180.0;
            [limit * a.cos(), limit * a.sin()]
        })
        .collect();
    let trail = trail(history, b.time);
    let n = trail.len().max(1);
    let side = ui.available_height().min(ui.available_width()).max(200.0);
    Plot::new("attitude")
        .data_aspect(1.0)
        .width(side)
        .height(side)
        .legend(Legend::default())
        .include_x(-limit * 1.1)
        .include_x(limit * 1.1)
        .include_y(-limit * 1.1)
        .include_y(limit * 1.1)
        .x_axis_label("pitch (deg)")
        .y_axis_label("yaw (deg)")
        .allow_drag(false)
        .allow_scroll(false)
        .show(ui, |plot_ui| {
            plot_ui.line(
                Line::new(format!("gimbal limit {limit:.1}°"), PlotPoints::from(circle))
                    .color(Color32::from_rgb(230, 80, 80)),
            );
            // The trail in a few bands of fading alpha, oldest faintest.
            const BANDS: usize = 8;
            for band in 0..BANDS {
                let lo = band * n / BANDS;
                let hi = ((band + 1) * n / BANDS + 1).min(trail.len());
                if hi > lo + 1 {
                    let alpha = 0.15 + 0.85 * (band as f32 + 1.0) / BANDS as f32;
                    plot_ui.line(
                        Line::new("trail (last 2 s)", PlotPoints::from(trail[lo..hi].to_vec()))
                            .color(Color32::from_rgb(80, 200, 240).gamma_multiply(alpha)),
                    );
                }
            }
            plot_ui.points(
                Points::new("commanded", vec![[s.pitch_cmd_deg, s.yaw_cmd_deg]])
                    .shape(MarkerShape::Cross)
                    .radius(8.0)
                    .color(Color32::from_gray(230)),
            );
            plot_ui.points(
                Points::new("nozzle", vec![[s.pitch_deg, s.yaw_deg]])
                    .shape(MarkerShape::Circle)
                    .filled(true)
                    .radius(6.0)
                    .color(Color32::from_rgb(80, 200, 240)),
            );
        });
}
