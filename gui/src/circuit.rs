//! The hydraulic circuit, as an instructor points at it: the two supply units with pressure
//! and flow, the selector valve's routing, each servovalve with its spool and three torque
//! motors, each actuator with its piston and chamber pressures as colour, the nozzle, and the
//! transducer triplexes with their votes. Failed parts are drawn failed; clicking a part opens
//! its faults, each the same session call as the terminal's.

use egui::{Align2, Color32, FontId, Pos2, Rect, Sense, Stroke, StrokeKind, Vec2, WidgetInfo, pos2, vec2};
use tvc_core::control::sensing::{SensorFault, Transducer};
use tvc_core::model::supply::Feed;
use tvc_core::telemetry::Sample;
use tvc_core::{Axis, SupplyKind};
use tvc_core::{Board, Command, Fault, Params};
use tvc_faces::Driven;

use crate::console::{Console, Pane};

/// The circuit pane, and the part whose fault menu a click on the sheet opened.
#[derive(Debug, Default)]
pub struct CircuitPane {
    /// The part clicked, its menu open until a fault is chosen or the menu closed.
    pub part_menu: Option<Part>,
}

impl Pane for CircuitPane {
    fn ui<S: Driven>(&mut self, ui: &mut egui::Ui, c: &mut Console<'_, S>) {
        let now = c.session.sample_now();
        if let Some(part) = show(ui, c.board, &now, c.session.params()) {
            self.part_menu = Some(part);
        }
    }
}

/// A part of the circuit that has faults.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// Pump unit A (0) or B (1).
    Pump(Axis),
    /// A servovalve's torque motors.
    Servovalve(Axis),
    /// One transducer channel (0-2).
    Transducer(Axis, Transducer, u8),
}

impl Part {
    /// The part's name, as its clickable label.
    #[must_use]
    pub fn label(self) -> String {
        match self {
            Part::Pump(a) => format!("pump {}", pump_letter(a)),
            Part::Servovalve(a) => format!("{} servovalve", a.name()),
            Part::Transducer(a, k, c) => format!("{} {} transducer {}", a.name(), k.name(), c + 1),
        }
    }
}

fn pump_letter(a: Axis) -> &'static str {
    ["A", "B"][a.index()]
}

const HEALTHY: Color32 = Color32::from_rgb(90, 200, 110);
const FAILED: Color32 = Color32::from_rgb(230, 70, 60);
const WARN: Color32 = Color32::from_rgb(240, 180, 40);
const DARK: Color32 = Color32::from_rgb(60, 60, 60);
const LINE: Color32 = Color32::from_rgb(150, 150, 160);

/// Pressure as colour: blue at 0, through green, to red at `max`.
#[must_use]
pub fn pressure_color(p: f64, max: f64) -> Color32 {
    let x = (p / max.max(1.0)).clamp(0.0, 1.0) as f32;
    let (r, g, b) = if x < 0.5 {
        let k = x / 0.5;
        (40.0 + 40.0 * k, 90.0 + 130.0 * k, 220.0 - 140.0 * k)
    } else {
        let k = (x - 0.5) / 0.5;
        (80.0 + 170.0 * k, 220.0 - 150.0 * k, 80.0 - 30.0 * k)
    };
    Color32::from_rgb(r as u8, g as u8, b as u8)
}

/// The sheet the circuit is drawn on: where each part goes (fractions of the sheet), in what
/// fonts and colours, against what pressure scale, and which part was clicked.
struct Sheet<'u> {
    ui: &'u mut egui::Ui,
    painter: egui::Painter,
    rect: Rect,
    small: FontId,
    text: Color32,
    max_p: f64,
    clicked: Option<Part>,
}

impl Sheet<'_> {
    /// A point at fractions of the sheet's width and height.
    fn at(&self, fx: f32, fy: f32) -> Pos2 {
        pos2(self.rect.left() + fx * self.rect.width(), self.rect.top() + fy * self.rect.height())
    }

    /// A pressure's colour on this sheet's scale.
    fn pressure(&self, psi: f64) -> Color32 {
        pressure_color(psi, self.max_p)
    }

    /// Text in the sheet's colour.
    fn label(&self, at: Pos2, align: Align2, text: impl ToString, font: FontId) {
        self.painter.text(at, align, text, font, self.text);
    }

    /// Make `r` the clickable `which`: outlined under the mouse, remembered when clicked, and
    /// named for a screen reader (and for the tests, which click parts by name).
    fn part(&mut self, r: Rect, which: Part) {
        let ui = &mut *self.ui;
        let resp = ui.interact(r, ui.scope_id().with(("part", which.label())), Sense::click());
        let label = which.label();
        resp.widget_info(|| WidgetInfo::labeled(egui::Role::Button, true, &label));
        let resp = resp.on_hover_text(format!("{}: click for its faults", which.label()));
        if resp.hovered() {
            ui.painter().rect_stroke(r.expand(2.0), 4.0, Stroke::new(1.5, Color32::WHITE), StrokeKind::Outside);
        }
        if resp.clicked() {
            self.clicked = Some(which);
        }
    }
}

/// One axis' readings the circuit shows: the servovalve spool and supply pressure, the
/// piston and its chambers.
struct AxisReadings {
    xsv: f64,
    xp: f64,
    p1: f64,
    p2: f64,
    ps: f64,
}

impl AxisReadings {
    fn of(s: &Sample, axis: Axis) -> Self {
        match axis {
            Axis::Tilt => {
                Self { xsv: s.tilt_xsv_in, xp: s.tilt_xp_in, p1: s.tilt_p1_psi, p2: s.tilt_p2_psi, ps: s.tilt_ps_psi }
            }
            Axis::Rock => {
                Self { xsv: s.rock_xsv_in, xp: s.rock_xp_in, p1: s.rock_p1_psi, p2: s.rock_p2_psi, ps: s.rock_ps_psi }
            }
        }
    }
}

/// Draw the circuit; returns the part clicked, if any.
pub fn show(ui: &mut egui::Ui, b: &Board, s: &Sample, p: &Params) -> Option<Part> {
    let size = vec2(ui.available_width().max(640.0), ui.available_height().clamp(420.0, 620.0));
    let (rect, _) = ui.allocate_exact_size(size, Sense::hover());
    let painter = ui.painter_at(rect);
    let text = ui.visuals().text_color();
    let max_p = match b.supply.kind {
        SupplyKind::Hpu => p.supply.hpu.pressure,
        SupplyKind::Ghu => p.supply.ghu.pressure,
        SupplyKind::GhuAccumulator => p.supply.accumulator.pressure,
    } * 1.1;
    let mut sheet = Sheet { ui, painter, rect, small: FontId::proportional(11.0), text, max_p, clicked: None };
    let unit_ports = supply_units(&mut sheet, b);
    let sel_out = selector_valve(&sheet, b, unit_ports);
    let mut nozzle_ports = [Pos2::ZERO; 2];
    for (i, axis) in [Axis::Tilt, Axis::Rock].into_iter().enumerate() {
        let y = 0.25 + 0.5 * i as f32;
        let r = AxisReadings::of(s, axis);
        let sv = servovalve(&mut sheet, b, p, axis, y, &r, sel_out[i]);
        let act = actuator(&sheet, p, axis, y, &r, sv);
        transducers(&mut sheet, b, axis, act);
        nozzle_ports[i] = act.right_center() + vec2(40.0, 0.0);
    }
    nozzle(&sheet, b, s, nozzle_ports);
    sheet.clicked
}

/// The supply units on the left (the accumulator over them when it supplies); their ports.
fn supply_units(sheet: &mut Sheet<'_>, b: &Board) -> [Pos2; 2] {
    let routing = b.supply.routing;
    let unit_name = match b.supply.kind {
        SupplyKind::Hpu => "HPU",
        SupplyKind::Ghu | SupplyKind::GhuAccumulator => "GHU",
    };
    let mut unit_ports = [Pos2::ZERO; 2];
    for (i, axis) in [Axis::Tilt, Axis::Rock].into_iter().enumerate() {
        let r = Rect::from_center_size(sheet.at(0.09, 0.25 + 0.5 * i as f32), vec2(130.0, 86.0));
        let failed = b.supply.pump_failed[i];
        let feeds: Vec<usize> = (0..2).filter(|&j| routing[j] == Feed::Unit(i)).collect();
        let flow: f64 = feeds.iter().map(|&j| b.supply.cis[j]).sum();
        let pressure = feeds.first().map(|&j| b.supply.psi[j]);
        let painter = &sheet.painter;
        painter.rect_filled(r, 6.0, if failed { FAILED.gamma_multiply(0.35) } else { DARK });
        painter.rect_stroke(r, 6.0, Stroke::new(2.0, if failed { FAILED } else { HEALTHY }), StrokeKind::Inside);
        sheet.label(
            r.center_top() + vec2(0.0, 14.0),
            Align2::CENTER_CENTER,
            format!("{unit_name} {}", pump_letter(axis)),
            FontId::proportional(13.0),
        );
        let status = if failed {
            "FAILED".to_string()
        } else if b.supply.kind == SupplyKind::GhuAccumulator {
            "standby (accumulator)".to_string()
        } else {
            match pressure {
                Some(ps) => format!("{ps:.0} psi\n{flow:.1} cis"),
                None => "idle".to_string(),
            }
        };
        sheet.label(r.center() + vec2(0.0, 10.0), Align2::CENTER_CENTER, status, sheet.small.clone());
        if failed {
            sheet.painter.line_segment([r.left_top(), r.right_bottom()], Stroke::new(2.0, FAILED));
            sheet.painter.line_segment([r.right_top(), r.left_bottom()], Stroke::new(2.0, FAILED));
        }
        sheet.part(r, Part::Pump(axis));
        unit_ports[i] = r.right_center();
    }
    if b.supply.kind == SupplyKind::GhuAccumulator {
        let r = Rect::from_center_size(sheet.at(0.09, 0.5), vec2(130.0, 30.0));
        sheet.painter.rect_filled(r, 12.0, sheet.pressure(b.supply.psi[0]));
        sheet.painter.text(
            r.center(),
            Align2::CENTER_CENTER,
            format!("accumulator {:.0} psi", b.supply.psi[0]),
            sheet.small.clone(),
            Color32::BLACK,
        );
        unit_ports = [r.right_center(); 2];
    }
    unit_ports
}

/// The selector valve and its routing from the units' ports; its two outlets.
fn selector_valve(sheet: &Sheet<'_>, b: &Board, unit_ports: [Pos2; 2]) -> [Pos2; 2] {
    let accumulator = b.supply.kind == SupplyKind::GhuAccumulator;
    let painter = &sheet.painter;
    let sel = Rect::from_center_size(sheet.at(0.27, 0.5), vec2(70.0, 150.0));
    painter.rect_filled(sel, 4.0, DARK);
    painter.rect_stroke(sel, 4.0, Stroke::new(1.5, LINE), StrokeKind::Inside);
    sheet.label(sel.center_top() - vec2(0.0, 10.0), Align2::CENTER_CENTER, "selector valve", sheet.small.clone());
    let sel_in = [sel.left_center() - vec2(0.0, 40.0), sel.left_center() + vec2(0.0, 40.0)];
    let sel_out = [sel.right_center() - vec2(0.0, 40.0), sel.right_center() + vec2(0.0, 40.0)];
    for i in 0..2 {
        let color = if b.supply.pump_failed[i] && !accumulator { FAILED.gamma_multiply(0.5) } else { LINE };
        painter.line_segment([unit_ports[i], sel_in[i]], Stroke::new(3.0, color));
    }
    for j in 0..2 {
        let (from, stroke) = match b.supply.routing[j] {
            Feed::Unit(i) => (sel_in[i], Stroke::new(3.0, sheet.pressure(b.supply.psi[j]))),
            Feed::Accumulator => (sel_in[j], Stroke::new(3.0, sheet.pressure(b.supply.psi[j]))),
            Feed::Decaying => (sel_in[j], Stroke::new(1.5, FAILED)),
        };
        painter.line_segment([from, sel_out[j]], stroke);
    }
    sel_out
}

/// An axis' servovalve at height `y`, fed from the selector's outlet: its three torque motors
/// lit while they work, its spool as a bar. Its box.
fn servovalve(sheet: &mut Sheet<'_>, b: &Board, p: &Params, axis: Axis, y: f32, r: &AxisReadings, inlet: Pos2) -> Rect {
    let i = axis.index();
    let sv = Rect::from_center_size(sheet.at(0.45, y), vec2(120.0, 92.0));
    let painter = &sheet.painter;
    painter.line_segment([inlet, sv.left_center()], Stroke::new(3.0, sheet.pressure(r.ps)));
    painter.rect_filled(sv, 6.0, DARK);
    let working = b.torque_motors[i];
    let outline = match working {
        3 => HEALTHY,
        0 => FAILED,
        _ => WARN,
    };
    painter.rect_stroke(sv, 6.0, Stroke::new(2.0, outline), StrokeKind::Inside);
    sheet.label(
        sv.center_top() + vec2(0.0, 12.0),
        Align2::CENTER_CENTER,
        format!("{} servovalve", axis.name()),
        sheet.small.clone(),
    );
    for k in 0..3u8 {
        let c = sv.left_top() + vec2(30.0 + 30.0 * f32::from(k), 34.0);
        let lit = k < working;
        painter.circle_filled(c, 8.0, if lit { HEALTHY } else { Color32::from_rgb(40, 25, 25) });
        painter.circle_stroke(c, 8.0, Stroke::new(1.0, if lit { HEALTHY } else { FAILED }));
        painter.text(c, Align2::CENTER_CENTER, "TM", FontId::proportional(8.0), Color32::BLACK);
    }
    // Spool bar.
    let bar = Rect::from_center_size(sv.center() + vec2(0.0, 24.0), vec2(96.0, 10.0));
    painter.rect_stroke(bar, 2.0, Stroke::new(1.0, LINE), StrokeKind::Inside);
    let frac = (r.xsv / p.servovalve.spool_limit).clamp(-1.0, 1.0) as f32;
    let mid = bar.center();
    let tip = mid + vec2(frac * bar.width() / 2.0, 0.0);
    painter.rect_filled(
        Rect::from_two_pos(mid - vec2(0.0, 4.0), tip + vec2(0.0, 4.0)),
        1.0,
        if frac.abs() >= 0.999 { FAILED } else { Color32::LIGHT_BLUE },
    );
    sheet.label(
        bar.center_bottom() + vec2(0.0, 8.0),
        Align2::CENTER_CENTER,
        format!("spool {:+.4} in", r.xsv),
        FontId::proportional(10.0),
    );
    sheet.part(sv, Part::Servovalve(axis));
    sv
}

/// An axis' actuator right of its servovalve: two chambers either side of the piston, each
/// the colour of its pressure. Its box.
fn actuator(sheet: &Sheet<'_>, p: &Params, axis: Axis, y: f32, r: &AxisReadings, sv: Rect) -> Rect {
    let painter = &sheet.painter;
    let (p1, p2) = (r.p1, r.p2);
    let act = Rect::from_center_size(sheet.at(0.66, y), vec2(170.0, 52.0));
    painter.line_segment(
        [sv.right_center() - vec2(0.0, 16.0), act.left_top() + vec2(20.0, 0.0)],
        Stroke::new(2.5, sheet.pressure(p1)),
    );
    painter.line_segment(
        [sv.right_center() + vec2(0.0, 16.0), act.right_top() - vec2(20.0, 0.0)],
        Stroke::new(2.5, sheet.pressure(p2)),
    );
    let stroke_half = p.piston.total_stroke / 2.0;
    let fx = ((r.xp / stroke_half).clamp(-1.0, 1.0) as f32 + 1.0) / 2.0;
    let px = act.left() + 8.0 + fx * (act.width() - 16.0);
    painter.rect_filled(Rect::from_min_max(act.left_top(), pos2(px, act.bottom())), 3.0, sheet.pressure(p1));
    painter.rect_filled(Rect::from_min_max(pos2(px, act.top()), act.right_bottom()), 3.0, sheet.pressure(p2));
    painter.rect_filled(
        Rect::from_center_size(pos2(px, act.center().y), vec2(8.0, act.height())),
        1.0,
        Color32::from_gray(220),
    );
    painter.line_segment(
        [pos2(px, act.center().y), act.right_center() + vec2(40.0, 0.0)],
        Stroke::new(4.0, Color32::from_gray(200)),
    );
    painter.rect_stroke(act, 3.0, Stroke::new(1.5, LINE), StrokeKind::Inside);
    sheet.label(
        act.center_top() - vec2(0.0, 10.0),
        Align2::CENTER_CENTER,
        format!("{} actuator  piston {:+.3} in", axis.name(), r.xp),
        sheet.small.clone(),
    );
    sheet.label(
        act.left_bottom() + vec2(4.0, 10.0),
        Align2::LEFT_CENTER,
        format!("P1 {p1:.0}"),
        FontId::proportional(10.0),
    );
    sheet.label(
        act.right_bottom() + vec2(-4.0, 10.0),
        Align2::RIGHT_CENTER,
        format!("P2 {p2:.0} psi"),
        FontId::proportional(10.0),
    );
    act
}

/// An axis' transducer triplexes under its actuator: each channel healthy, disagreeing or
/// failed, clickable, and the vote.
fn transducers(sheet: &mut Sheet<'_>, b: &Board, axis: Axis, act: Rect) {
    let i = axis.index();
    for (row, kind) in [Transducer::Position, Transducer::Pressure].into_iter().enumerate() {
        let disagreeing = b.sensing.disagreeing[i][row];
        let faults = b.sensing.channel_faults[i][row];
        let y0 = act.bottom() + 26.0 + 22.0 * row as f32;
        let name = match kind {
            Transducer::Position => "LVDT",
            Transducer::Pressure => "ΔP",
        };
        sheet.label(pos2(act.left() - 40.0, y0), Align2::LEFT_CENTER, name, FontId::proportional(10.0));
        for c in 0..3u8 {
            let r = Rect::from_center_size(pos2(act.left() + 8.0 + 34.0 * f32::from(c), y0), vec2(30.0, 18.0));
            let color = if faults[usize::from(c)].is_some() {
                FAILED
            } else if disagreeing[usize::from(c)] {
                WARN
            } else {
                HEALTHY
            };
            sheet.painter.rect_filled(r, 3.0, color.gamma_multiply(0.8));
            sheet.painter.text(
                r.center(),
                Align2::CENTER_CENTER,
                format!("{}", c + 1),
                FontId::proportional(10.0),
                Color32::BLACK,
            );
            sheet.part(r, Part::Transducer(axis, kind, c));
        }
        let unit = match kind {
            Transducer::Position => "°",
            Transducer::Pressure => " psi",
        };
        sheet.label(
            pos2(act.left() + 112.0, y0),
            Align2::LEFT_CENTER,
            format!("vote {}{unit}", crate::charts::fmt_value(b.sensing.voted[i][row])),
            FontId::proportional(10.0),
        );
    }
}

/// The nozzle, turned by the measured angles, with the actuators' rods on it; the selector
/// valve's routing in words at the foot of the sheet.
fn nozzle(sheet: &Sheet<'_>, b: &Board, s: &Sample, ports: [Pos2; 2]) {
    let painter = &sheet.painter;
    let nz = sheet.at(0.9, 0.5);
    let tilt = (s.tilt_deg as f32).to_radians() * 4.0;
    let dir = Vec2::angled(std::f32::consts::FRAC_PI_2 + tilt);
    let half = vec2(-dir.y, dir.x) * 34.0;
    let throat = nz - dir * 40.0;
    let exit = nz + dir * 80.0;
    painter.add(egui::Shape::convex_polygon(
        vec![throat + half * 0.4, exit + half, exit - half, throat - half * 0.4],
        Color32::from_gray(110),
        Stroke::new(1.5, LINE),
    ));
    for port in ports {
        painter.line_segment([port, throat], Stroke::new(2.0, Color32::from_gray(180)));
    }
    sheet.label(
        nz + vec2(0.0, 110.0),
        Align2::CENTER_CENTER,
        format!("nozzle\npitch {:+.3}°  yaw {:+.3}°", s.pitch_deg, s.yaw_deg),
        FontId::proportional(13.0),
    );
    sheet.label(
        sheet.rect.left_bottom() + vec2(6.0, -10.0),
        Align2::LEFT_CENTER,
        format!("selector valve: {}", b.supply.route),
        sheet.small.clone(),
    );
}

/// The faults a part offers, each as (button label, the session command).
#[must_use]
pub fn faults_of(b: &Board, part: Part) -> Vec<(String, Command)> {
    match part {
        Part::Pump(a) => {
            let failed = b.supply.pump_failed[a.index()];
            let label = if failed {
                format!("restore pump {}", pump_letter(a))
            } else {
                format!("fail pump {}", pump_letter(a))
            };
            vec![(label, Command::Fault(Fault::Pump(a, !failed)))]
        }
        Part::Servovalve(a) => (0..=3u8)
            .map(|n| {
                (format!("{} servovalve: {n} of 3 torque motors", a.name()), Command::Fault(Fault::TorqueMotors(a, n)))
            })
            .collect(),
        Part::Transducer(a, k, c) => {
            let name = |f: Option<SensorFault>| f.map_or("healthy", SensorFault::name);
            [None, Some(SensorFault::FailZero), Some(SensorFault::HardOver), Some(SensorFault::Stuck)]
                .into_iter()
                .map(|f| {
                    (
                        format!("{} {} {}: {}", a.name(), k.name(), c + 1, name(f)),
                        Command::Fault(Fault::Transducer(a, k, c, f)),
                    )
                })
                .collect()
        }
    }
}
