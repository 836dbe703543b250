//! Analysis of the selected configuration and controller, computed off the UI thread: Bode
//! plots and margins of its loops, and the Section 2.8 step check with pass/fail per
//! criterion. A progress bar shows how far the job is while the console runs on.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use egui::{Color32, RichText};
use egui_plot::{Legend, Line, Plot, PlotPoints};
use tvc_core::analysis::report::{Analysis, analyze_with_progress, work_units};
use tvc_core::linear::frequency::{BodePoint, bode, log_grid};
use tvc_core::{ControllerKind, Params};

/// What the job has done.
#[derive(Debug, Default)]
struct Progress {
    done: AtomicUsize,
    total: AtomicUsize,
    what: Mutex<String>,
}

/// One analysis: running on a worker thread, then finished.
pub struct AnalysisJob {
    /// Configuration name.
    pub config: String,
    /// Controller analysed.
    pub controller: ControllerKind,
    progress: Arc<Progress>,
    handle: Option<JoinHandle<Result<Analysis, String>>>,
    result: Option<Result<Analysis, String>>,
    bode: Vec<(String, Vec<BodePoint>)>,
}

impl std::fmt::Debug for AnalysisJob {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AnalysisJob")
            .field("config", &self.config)
            .field("controller", &self.controller)
            .finish_non_exhaustive()
    }
}

impl AnalysisJob {
    /// Start analysing `params` with `controller` on a worker thread.
    #[must_use]
    pub fn start(params: &Params, controller: ControllerKind) -> Self {
        let progress = Arc::new(Progress::default());
        progress.total.store(work_units(1), Ordering::Relaxed);
        let (p, worker) = (params.clone(), Arc::clone(&progress));
        let handle = std::thread::Builder::new()
            .name("tvc-analysis".into())
            .spawn(move || {
                analyze_with_progress(&p, Some(controller), &mut |done, total, what| {
                    worker.done.store(done, Ordering::Relaxed);
                    worker.total.store(total, Ordering::Relaxed);
                    if let Ok(mut w) = worker.what.lock() {
                        what.clone_into(&mut w);
                    }
                })
                .map_err(|e| e.to_string())
            })
            .ok();
        Self { config: params.name.clone(), controller, progress, handle, result: None, bode: Vec::new() }
    }

    /// Collect the result if the worker has finished; true once finished.
    pub fn poll(&mut self) -> bool {
        if self.handle.as_ref().is_some_and(JoinHandle::is_finished)
            && let Some(h) = self.handle.take()
        {
            let r = h.join().unwrap_or_else(|_| Err("the analysis thread panicked".into()));
            if let Ok(a) = &r {
                let grid = log_grid(0.1, 1000.0, 400);
                self.bode = a.loops.iter().map(|(l, _)| (l.name.to_string(), bode(&l.open_loop, &grid))).collect();
            }
            self.result = Some(r);
        }
        if self.handle.is_none() && self.result.is_none() {
            self.result = Some(Err("the analysis thread could not be started".into()));
        }
        self.result.is_some()
    }

    /// Block until finished (tests).
    pub fn wait(&mut self) {
        while !self.poll() {
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
    }

    /// Fraction done, and what it is doing.
    #[must_use]
    pub fn progress(&self) -> (f32, String) {
        let total = self.progress.total.load(Ordering::Relaxed).max(1);
        let done = self.progress.done.load(Ordering::Relaxed);
        let what = self.progress.what.lock().map(|w| w.clone()).unwrap_or_default();
        (done as f32 / total as f32, what)
    }

    /// The finished analysis.
    #[must_use]
    pub fn result(&self) -> Option<&Result<Analysis, String>> {
        self.result.as_ref()
    }
}

fn pass(ok: bool) -> RichText {
    if ok {
        RichText::new("pass").color(Color32::from_rgb(90, 200, 110))
    } else {
        RichText::new("FAIL").color(Color32::from_rgb(240, 90, 80))
    }
}

fn num(v: f64, digits: usize) -> String {
    if v.is_finite() { format!("{v:.digits$}") } else { "∞".into() }
}

/// Draw the job: progress while running, then Bode plots, margins and the step check.
pub fn show(ui: &mut egui::Ui, job: &AnalysisJob) {
    ui.heading(format!("analysis: {} with the {}", job.config, job.controller.name()));
    let Some(result) = job.result() else {
        let (f, what) = job.progress();
        ui.add(egui::ProgressBar::new(f).show_percentage().text(format!("analysing… {what}")));
        ui.label("The console keeps running while the analysis computes on its own thread.");
        return;
    };
    let a = match result {
        Ok(a) => a,
        Err(e) => {
            ui.colored_label(Color32::from_rgb(240, 90, 80), format!("analysis failed: {e}"));
            return;
        }
    };
    egui::ScrollArea::vertical().id_salt("analysis").show(ui, |ui| {
        if a.loops.is_empty() {
            ui.label("This controller has no classical loop to break for margins (the feedback-linearized design is judged by its steps).");
        } else {
            ui.label(RichText::new("loop margins (smallest over all crossovers)").strong());
            egui::Grid::new("margins").striped(true).num_columns(7).show(ui, |ui| {
                for h in ["loop", "GM (dB)", "at (Hz)", "PM (deg)", "at (Hz)", "target GM / PM", "meets target"] {
                    ui.strong(h);
                }
                ui.end_row();
                for (l, m) in &a.loops {
                    ui.label(l.name);
                    ui.label(num(m.gain_margin_db, 2));
                    ui.label(num(m.phase_crossover_hz, 2));
                    ui.label(num(m.phase_margin_deg, 1));
                    ui.label(num(m.gain_crossover_hz, 2));
                    ui.label(format!("{:.0} dB / {:.0}°", l.target.0, l.target.1));
                    // Tuned to the thesis' targets within ±1.5 dB and ±5° (docs/controllers.md).
                    let ok = m.gain_margin_db >= l.target.0 - 1.5 && m.phase_margin_deg >= l.target.1 - 5.0;
                    ui.label(pass(ok));
                    ui.end_row();
                }
            });
            let h = 180.0;
            let log_fmt = |m: egui_plot::GridMark, _: &std::ops::RangeInclusive<f64>| format!("{:.3}", 10f64.powf(m.value)).trim_end_matches('0').trim_end_matches('.').to_string();
            Plot::new("bode-mag")
                .height(h)
                .legend(Legend::default())
                .x_axis_formatter(log_fmt)
                .y_axis_label("|L| (dB)")
                .link_axis(egui::Id::unique("bode"), [true, false])
                .show(ui, |p| {
                    for (name, pts) in &job.bode {
                        p.line(Line::new(name.clone(), PlotPoints::from(pts.iter().map(|b| [b.hz.log10(), b.db]).collect::<Vec<_>>())));
                    }
                    p.hline(egui_plot::HLine::new("0 dB", 0.0).color(Color32::GRAY));
                });
            Plot::new("bode-phase")
                .height(h)
                .legend(Legend::default())
                .x_axis_formatter(log_fmt)
                .x_axis_label("frequency (Hz)")
                .y_axis_label("phase of L (deg)")
                .link_axis(egui::Id::unique("bode"), [true, false])
                .show(ui, |p| {
                    for (name, pts) in &job.bode {
                        p.line(Line::new(name.clone(), PlotPoints::from(pts.iter().map(|b| [b.hz.log10(), b.deg]).collect::<Vec<_>>())));
                    }
                    p.hline(egui_plot::HLine::new("−180°", -180.0).color(Color32::GRAY));
                });
        }
        for c in &a.controllers {
            if let Some((_, bw, stable)) = &c.linear {
                ui.label(format!("linear closed loop: −3 dB bandwidth {} Hz, {}", num(*bw, 2), if *stable { "stable" } else { "UNSTABLE" }));
            }
            for (amp, bw, _) in &c.nonlinear {
                ui.label(format!("nonlinear bandwidth at {amp}°: {} Hz", num(*bw, 2)));
            }
            ui.label(RichText::new(format!("Section 2.8 step check, {}", c.kind.name())).strong());
            egui::Grid::new(("steps", c.kind.name())).striped(true).num_columns(5).show(ui, |ui| {
                for h in ["step", "criterion", "measured", "bound", "result"] {
                    ui.strong(h);
                }
                ui.end_row();
                for (r, crits) in &c.steps {
                    for k in crits.iter().filter(|k| k.applies) {
                        ui.label(format!("{}°", r.command));
                        ui.label(k.name);
                        ui.label(k.measured.map_or("never".to_string(), |v| format!("{v:.3} {}", k.unit)));
                        ui.label(&k.bound);
                        ui.label(pass(k.pass));
                        ui.end_row();
                    }
                }
            });
        }
    });
}
