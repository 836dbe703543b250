//! The records tab: the training records as a training officer reads them. A trainee's
//! history lesson by lesson (a table of runs and a trend chart of the slowest reaction and
//! the peak error per run), a lesson's statistics (its pass rate, the criteria that fail
//! most, each response criterion's reaction times as a histogram); a click on a run's
//! "review" opens it in review on the console.

use egui::{Color32, RichText};
use egui_plot::{Bar, BarChart, Legend, Line, Plot, PlotPoints, Points};
use tvc_records::{Filter, LessonStats, RunRecord, Store};

/// What the tab shows.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Showing {
    /// One trainee's history.
    Trainee(String),
    /// One lesson's statistics.
    Lesson(String),
}

/// The records tab's state: the store, who and what it lists, and what is shown (read
/// when chosen, not every frame).
pub struct RecordsView {
    store: Store,
    trainees: Vec<String>,
    lessons: Vec<String>,
    showing: Option<Showing>,
    runs: Vec<RunRecord>,
    stats: Option<LessonStats>,
    error: Option<String>,
}

impl std::fmt::Debug for RecordsView {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RecordsView").field("store", &self.store.name()).field("showing", &self.showing).finish()
    }
}

/// The first graded attempt's slowest answered cue, s.
fn slowest(r: &RunRecord) -> Option<f64> {
    r.graded()?.cues.iter().filter_map(|c| c.reaction_s).reduce(f64::max)
}

impl RecordsView {
    /// The view of the store at `target`, on its first trainee.
    ///
    /// # Errors
    /// The store cannot be opened or read.
    pub fn open(target: &str) -> Result<Self, String> {
        let store = Store::open(target).map_err(|e| e.to_string())?;
        let mut view = Self {
            store,
            trainees: Vec::new(),
            lessons: Vec::new(),
            showing: None,
            runs: Vec::new(),
            stats: None,
            error: None,
        };
        view.refresh();
        if let Some(t) = view.trainees.first().cloned() {
            view.show(Showing::Trainee(t));
        }
        Ok(view)
    }

    /// Read the lists of trainees and lessons again (and what is shown).
    pub fn refresh(&mut self) {
        let read = self.store.trainees().and_then(|t| Ok((t, self.store.list(&Filter::default())?)));
        match read {
            Ok((trainees, runs)) => {
                self.trainees = trainees;
                let mut lessons: Vec<String> = runs.into_iter().map(|r| r.lesson).collect();
                lessons.sort();
                lessons.dedup();
                self.lessons = lessons;
                self.error = None;
            }
            Err(e) => self.error = Some(e.to_string()),
        }
        if let Some(s) = self.showing.clone() {
            self.show(s);
        }
    }

    /// Show a trainee's history or a lesson's statistics.
    pub fn show(&mut self, what: Showing) {
        let read = match &what {
            Showing::Trainee(t) => self
                .store
                .list(&Filter { trainee: Some(t.clone()), ..Filter::default() })
                .and_then(|list| list.iter().rev().map(|s| self.store.load(&s.id)).collect::<Result<Vec<_>, _>>())
                .map(|runs| (runs, None)),
            Showing::Lesson(l) => self.store.lesson_stats(l).map(|s| (Vec::new(), Some(s))),
        };
        match read {
            Ok((runs, stats)) => {
                self.runs = runs;
                self.stats = stats;
                self.error = None;
            }
            Err(e) => self.error = Some(e.to_string()),
        }
        self.showing = Some(what);
    }

    /// What is shown.
    #[must_use]
    pub fn showing(&self) -> Option<&Showing> {
        self.showing.as_ref()
    }

    /// The runs shown (a trainee's, oldest first).
    #[must_use]
    pub fn runs(&self) -> &[RunRecord] {
        &self.runs
    }
}

/// Where a run's review opens from: its saved run, else the scenario it ran.
#[must_use]
pub fn review_file(r: &RunRecord) -> Option<std::path::PathBuf> {
    ["saved", "scenario"]
        .iter()
        .find_map(|role| r.files.iter().find(|f| f.role == *role))
        .map(|f| std::path::PathBuf::from(&f.path))
        .filter(|p| p.is_file())
}

/// A recorded run to open in review: its file, and whose it was.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Review {
    /// The saved run (or the scenario it ran).
    pub file: std::path::PathBuf,
    /// The trainee (a saved run does not name one).
    pub trainee: String,
}

/// Draw the tab; the run to open in review, when one is asked for.
pub fn show(ui: &mut egui::Ui, view: &mut RecordsView) -> Option<Review> {
    let mut review = None;
    let mut choose = None;
    ui.horizontal(|ui| {
        ui.heading("training records");
        // The file's name (its folder on hover): the same picture on every machine.
        let name = view.store.name();
        let short = std::path::Path::new(name).file_name().map_or(name.into(), |n| n.to_string_lossy());
        ui.label(RichText::new(short).weak()).on_hover_text(name);
        if ui.button("refresh").clicked() {
            view.refresh();
        }
    });
    if let Some(e) = &view.error {
        ui.colored_label(Color32::from_rgb(200, 40, 40), e);
    }
    egui::Panel::left("records-index").resizable(true).default_size(200.0).show(ui, |ui| {
        egui::ScrollArea::vertical().id_salt("records-index-scroll").show(ui, |ui| {
            ui.label(RichText::new("trainees").strong());
            for t in &view.trainees {
                let on = view.showing == Some(Showing::Trainee(t.clone()));
                if ui.selectable_label(on, t).clicked() {
                    choose = Some(Showing::Trainee(t.clone()));
                }
            }
            ui.add_space(8.0);
            ui.label(RichText::new("lessons").strong());
            for l in &view.lessons {
                let on = view.showing == Some(Showing::Lesson(l.clone()));
                if ui.selectable_label(on, l).clicked() {
                    choose = Some(Showing::Lesson(l.clone()));
                }
            }
            if view.trainees.is_empty() {
                ui.label(
                    RichText::new("no runs recorded yet: a lesson run on a console, by tvc run or on a station is")
                        .weak(),
                );
            }
        });
    });
    egui::ScrollArea::vertical().id_salt("records-body").show(ui, |ui| match view.showing.clone() {
        Some(Showing::Trainee(t)) => review = trainee(ui, &t, &view.runs),
        Some(Showing::Lesson(l)) => {
            if let Some(s) = &view.stats {
                lesson(ui, &l, s);
            }
        }
        None => {}
    });
    if let Some(c) = choose {
        view.show(c);
    }
    review
}

fn trainee(ui: &mut egui::Ui, name: &str, runs: &[RunRecord]) -> Option<Review> {
    let mut review = None;
    ui.heading(format!("{name}: {} run(s)", runs.len()));
    let mut lessons: Vec<&str> = runs.iter().map(|r| r.lesson.as_str()).collect();
    lessons.sort_unstable();
    lessons.dedup();
    for lesson in lessons {
        let of: Vec<&RunRecord> = runs.iter().filter(|r| r.lesson == lesson).collect();
        let passed = of.iter().filter(|r| r.passed == Some(true)).count();
        ui.add_space(6.0);
        ui.label(RichText::new(format!("{lesson}: {passed} of {} passed", of.len())).strong().size(15.0));
        egui::Grid::new(("records-runs", lesson)).striped(true).show(ui, |ui| {
            for h in
                ["#", "started (UTC)", "grade", "official", "attempts", "slowest reaction (s)", "peak error (deg)", ""]
            {
                ui.label(RichText::new(h).strong());
            }
            ui.end_row();
            for (k, r) in of.iter().enumerate() {
                ui.label(format!("{}", k + 1));
                ui.label(&r.started);
                let word = r.grade_word();
                match r.passed {
                    Some(true) => ui.colored_label(Color32::from_rgb(30, 140, 60), word),
                    Some(false) => ui.colored_label(Color32::from_rgb(200, 40, 40), word),
                    None => ui.label(word),
                };
                ui.label(if r.official { "signed" } else { "practice" });
                ui.label(format!("{}", r.attempts.len()));
                ui.label(slowest(r).map_or("—".into(), |t| format!("{t:.2}")));
                ui.label(r.graded().and_then(|a| a.peak_error_deg).map_or("—".into(), |p| format!("{p:.3}")));
                match review_file(r) {
                    Some(file) => {
                        if ui.button("review").on_hover_text("open this run in review").clicked() {
                            review = Some(Review { file, trainee: r.trainee.clone() });
                        }
                    }
                    None => {
                        ui.label(RichText::new("no saved run").weak());
                    }
                }
                ui.end_row();
            }
        });
        trend(ui, lesson, &of);
    }
    review
}

/// The trend of a lesson's runs: the slowest reaction and the peak error, run by run.
fn trend(ui: &mut egui::Ui, lesson: &str, of: &[&RunRecord]) {
    let series = |f: &dyn Fn(&RunRecord) -> Option<f64>| -> Vec<[f64; 2]> {
        of.iter().enumerate().filter_map(|(k, r)| Some([(k + 1) as f64, f(r)?])).collect()
    };
    let reactions = series(&slowest);
    let peaks = series(&|r| r.graded()?.peak_error_deg);
    ui.columns(2, |cols| {
        for (ui, (title, unit, pts, colour)) in cols.iter_mut().zip([
            ("slowest reaction", "s", reactions, Color32::from_rgb(30, 100, 200)),
            ("peak position error", "deg", peaks, Color32::from_rgb(200, 110, 20)),
        ]) {
            Plot::new(("records-trend", lesson, title))
                .height(150.0)
                .legend(Legend::default())
                .x_axis_label("run")
                .y_axis_label(format!("{title} ({unit})"))
                .include_y(0.0)
                .allow_scroll(false)
                .show(ui, |p| {
                    p.line(Line::new(title, PlotPoints::from(pts.clone())).color(colour));
                    p.points(Points::new(title, pts).radius(3.5).color(colour));
                });
        }
    });
}

fn lesson(ui: &mut egui::Ui, title: &str, s: &LessonStats) {
    ui.heading(title);
    let rate = if s.graded == 0 { 0.0 } else { 100.0 * s.passed as f64 / s.graded as f64 };
    ui.label(format!(
        "{} run(s) recorded, {} graded and finished: {} passed ({rate:.0} %)",
        s.runs, s.graded, s.passed
    ));
    ui.add_space(6.0);
    ui.label(RichText::new("criteria that fail most").strong());
    egui::Grid::new("records-failing").striped(true).show(ui, |ui| {
        for h in ["criterion", "failed", "judged", "fail rate"] {
            ui.label(RichText::new(h).strong());
        }
        ui.end_row();
        for (goal, failed, judged) in &s.failing {
            ui.label(goal);
            ui.label(format!("{failed}"));
            ui.label(format!("{judged}"));
            ui.label(format!("{:.0} %", if *judged == 0 { 0.0 } else { 100.0 * *failed as f64 / *judged as f64 }));
            ui.end_row();
        }
    });
    for (criterion, times, late) in &s.reactions {
        ui.add_space(6.0);
        ui.label(
            RichText::new(format!("reaction times: {criterion} ({} answered, {late} not in time)", times.len()))
                .strong(),
        );
        let Some((&lo, &hi)) = times.first().zip(times.last()) else { continue };
        let width = ((hi - lo) / 8.0).max(0.05);
        let mut counts = [0u32; 8];
        for t in times {
            counts[(((t - lo) / width) as usize).min(7)] += 1;
        }
        let bars: Vec<Bar> = counts
            .iter()
            .enumerate()
            .map(|(k, n)| Bar::new(lo + (k as f64 + 0.5) * width, f64::from(*n)).width(width * 0.9))
            .collect();
        Plot::new(("records-reactions", criterion.as_str()))
            .height(130.0)
            .x_axis_label("reaction (s)")
            .y_axis_label("cues")
            .allow_scroll(false)
            .show(ui, |p| p.bar_chart(BarChart::new("cues", bars).color(Color32::from_rgb(30, 100, 200))));
    }
}
