//! The campaign tab (`tvc-gui --campaign DIR`): the heatmap of severity by failure mode and
//! time, and the worksheet as a table sorted by any column. A click on a cell or a row
//! selects its case; "open" (or a double click) runs it, and the console shows it on the
//! workbench with its healthy twin as the ghost.

use egui::{Color32, Sense, Vec2};
use tvc_core::analysis::campaign;
use tvc_faces::campaign::{CampaignView, SEVERITY_RGB, SHOWN};

/// A severity's colour (grey where no case ran).
fn colour(severity: u8) -> Color32 {
    match severity {
        1..=4 => {
            let (r, g, b) = SEVERITY_RGB[usize::from(severity) - 1];
            Color32::from_rgb(r, g, b)
        }
        _ => Color32::from_gray(200),
    }
}

/// Draw the view; `true` when the operator asked to open the selected case.
pub fn show(ui: &mut egui::Ui, view: &mut CampaignView) -> bool {
    let mut open = false;
    let w = &view.worksheet;
    ui.horizontal(|ui| {
        ui.heading(format!("campaign of {}", w.plan.scenario.name));
        ui.label(format!(
            "{} cases · a click selects, a double click (or open) runs the case beside its healthy twin",
            w.rows.len()
        ));
    });
    let selected = view.selected_row();
    let on_map = heatmap(ui, &w.rows, selected);
    ui.separator();
    ui.horizontal(|ui| {
        let label = match selected {
            Some(r) => format!("open case {r}"),
            None => "open".into(),
        };
        if ui.add_enabled(selected.is_some(), egui::Button::new(label)).clicked() {
            open = true;
        }
        if let Some(r) = view.opened {
            ui.label(format!("case {r} is the session now"));
        }
    });
    let (sort, in_table) = table(ui, view, selected);
    if let Some(k) = sort {
        view.sort_by(k);
    }
    if let Some((r, run)) = in_table.or(on_map) {
        view.select_row(r);
        open |= run;
    }
    open
}

/// The heatmap of severity by failure mode (rows) and failure time (columns), with its
/// legend; the case clicked on, and whether it was a double click (run it).
fn heatmap(ui: &mut egui::Ui, rows: &[Vec<String>], selected: Option<usize>) -> Option<(usize, bool)> {
    let campaign::Heatmap { modes, times, severity: grid, cases } = campaign::heatmap(rows);
    let mut clicked_row = None;
    egui::ScrollArea::vertical().id_salt("campaign-heatmap").max_height(ui.available_height() * 0.45).show(ui, |ui| {
        egui::Grid::new("campaign-heatmap-grid").spacing(Vec2::new(2.0, 2.0)).show(ui, |ui| {
            ui.label("failure mode \\ when (s)");
            for t in &times {
                ui.label(t);
            }
            ui.end_row();
            for (i, m) in modes.iter().enumerate() {
                ui.label(m);
                for (j, s) in grid[i].iter().enumerate() {
                    let (rect, response) = ui.allocate_exact_size(Vec2::new(34.0, 18.0), Sense::click());
                    let here = cases[i][j];
                    let stroke = if here.is_some() && here == selected {
                        egui::Stroke::new(2.5, Color32::BLACK)
                    } else {
                        egui::Stroke::NONE
                    };
                    ui.painter().rect(rect, 2.0, colour(*s), stroke, egui::StrokeKind::Inside);
                    let response = match here {
                        Some(k) => response.on_hover_text(format!(
                            "case {k}: {m} at {} s, {}",
                            times[j],
                            campaign::severity_word(*s)
                        )),
                        None => response,
                    };
                    if let Some(k) = here {
                        if response.clicked() {
                            clicked_row = Some((k, false));
                        }
                        if response.double_clicked() {
                            clicked_row = Some((k, true));
                        }
                    }
                }
                ui.end_row();
            }
        });
        ui.horizontal(|ui| {
            for s in 1..=4u8 {
                let (rect, _) = ui.allocate_exact_size(Vec2::new(14.0, 14.0), Sense::hover());
                ui.painter().rect_filled(rect, 2.0, colour(s));
                ui.label(campaign::severity_word(s));
            }
        });
    });
    clicked_row
}

/// The worksheet, a row a case, sorted by the column whose heading was clicked; that column
/// and the case clicked on (and whether it was a double click).
fn table(ui: &mut egui::Ui, view: &CampaignView, selected: Option<usize>) -> (Option<usize>, Option<(usize, bool)>) {
    let mut sort = None;
    let mut clicked_row = None;
    egui::ScrollArea::vertical().id_salt("campaign-table").show(ui, |ui| {
        egui::Grid::new("campaign-table-grid").striped(true).show(ui, |ui| {
            for (k, (_, heading)) in SHOWN.iter().enumerate() {
                let mark = if view.sort.0 == k { if view.sort.1 { " ▼" } else { " ▲" } } else { "" };
                if ui.button(format!("{heading}{mark}")).clicked() {
                    sort = Some(k);
                }
            }
            ui.end_row();
            for &r in &view.order {
                let cells = view.cells(r);
                for (c, text) in cells.iter().enumerate() {
                    let response = if c == 4 {
                        ui.add(
                            egui::Button::selectable(
                                selected == Some(r),
                                egui::RichText::new(*text).color(Color32::BLACK),
                            )
                            .fill(colour(view.worksheet.severity(r))),
                        )
                    } else {
                        ui.add(egui::Button::selectable(selected == Some(r), *text))
                    };
                    if response.clicked() {
                        clicked_row = Some((r, false));
                    }
                    if response.double_clicked() {
                        clicked_row = Some((r, true));
                    }
                }
                ui.end_row();
            }
        });
    });
    (sort, clicked_row)
}
