//! A campaign's result in a console (`tvc --campaign DIR`, `tvc-gui --campaign DIR`): the
//! worksheet sorted by any column, a selection, and the selected case opened as a session
//! played to its end, with its healthy twin's rows for the ghost. Both consoles keep this
//! state and only draw it and translate keys or clicks into it.

use std::path::Path;

use tvc_core::Session;
use tvc_core::analysis::campaign::{self, Worksheet};

/// The columns a console's table shows, by worksheet column name, with a short heading.
pub const SHOWN: [(&str, &str); 7] = [
    ("case", "#"),
    ("controller", "controller"),
    ("failure mode", "failure mode"),
    ("when (s)", "when (s)"),
    ("severity", "severity"),
    ("peak error (deg)", "peak (deg)"),
    ("detection", "detection"),
];

/// The colours of severities 1 to 4 (none, minor, major, loss of control), as RGB: the
/// heatmap's PNG and the desktop console's heatmap paint with them.
pub const SEVERITY_RGB: [(u8, u8, u8); 4] = [(90, 170, 90), (235, 200, 60), (240, 130, 40), (200, 40, 40)];

/// A campaign's result, as a console shows it.
#[derive(Debug, Clone)]
pub struct CampaignView {
    /// What ran and the worksheet.
    pub worksheet: Worksheet,
    /// The rows in the order shown.
    pub order: Vec<usize>,
    /// Where in `order` the selection is.
    pub selected: usize,
    /// The column sorted on (an index into [`SHOWN`]) and whether descending.
    pub sort: (usize, bool),
    /// The case opened last (its row).
    pub opened: Option<usize>,
}

/// A case opened: its run to the end, its twin's rows, and what to say.
pub struct OpenedCase {
    /// The faulted run as a session, played to its end.
    pub session: Session,
    /// The healthy twin's rows (the ghost).
    pub twin: Vec<[f64; 33]>,
    /// `case 12: tm rock 1 at 0.3 s (flcu), 3 major`.
    pub label: String,
}

impl CampaignView {
    /// Open `DIR` (as `tvc campaign --out DIR` wrote it), worst first.
    ///
    /// # Errors
    /// Its campaign file or worksheet is missing or wrong.
    pub fn open(dir: &Path) -> Result<Self, String> {
        let worksheet = Worksheet::open(dir)?;
        let mut view = Self { worksheet, order: Vec::new(), selected: 0, sort: (4, true), opened: None };
        view.resort();
        Ok(view)
    }

    fn resort(&mut self) {
        let keep = self.order.get(self.selected).copied();
        let col = campaign::column(SHOWN[self.sort.0].0);
        self.order = self.worksheet.order(col, self.sort.1);
        self.selected = keep.and_then(|k| self.order.iter().position(|&r| r == k)).unwrap_or(0);
    }

    /// Sort on shown column `k`; again on the same column reverses it.
    pub fn sort_by(&mut self, k: usize) {
        let k = k.min(SHOWN.len() - 1);
        self.sort = if self.sort.0 == k { (k, !self.sort.1) } else { (k, k == 4 || k == 5) };
        self.resort();
    }

    /// Sort on the next shown column.
    pub fn next_sort(&mut self) {
        self.sort_by((self.sort.0 + 1) % SHOWN.len());
    }

    /// Move the selection by `d` rows, within the table.
    pub fn step(&mut self, d: isize) {
        let last = self.order.len().saturating_sub(1);
        self.selected = self.selected.saturating_add_signed(d).min(last);
    }

    /// Select the row of case `row` (a heatmap cell's).
    pub fn select_row(&mut self, row: usize) {
        if let Some(k) = self.order.iter().position(|&r| r == row) {
            self.selected = k;
        }
    }

    /// The row selected.
    #[must_use]
    pub fn selected_row(&self) -> Option<usize> {
        self.order.get(self.selected).copied()
    }

    /// The cells a table shows of row `r`, [`SHOWN`] in order.
    #[must_use]
    pub fn cells(&self, r: usize) -> Vec<&str> {
        SHOWN.iter().map(|(name, _)| self.worksheet.rows[r][campaign::column(name)].as_str()).collect()
    }

    /// Run the selected case to its end and its healthy twin beside it.
    ///
    /// # Errors
    /// Nothing is selected, or a run does not start (a halt is shown, not an error).
    pub fn open_selected(&mut self) -> Result<OpenedCase, String> {
        let row = self.selected_row().ok_or("the worksheet is empty")?;
        let (faulted, twin) = self.worksheet.scenarios(row)?;
        let mut session = Session::from_scenario(&faulted);
        crate::install(&mut session);
        // A halt (loss of control) is part of what the case shows: the run stops there.
        let _ = session.run_headless(faulted.duration);
        let mut healthy = Session::from_scenario(&twin);
        healthy.run_headless(twin.duration).map_err(|h| format!("the healthy twin halted: {h}"))?;
        let rows = healthy.history().recent_between(f64::NEG_INFINITY, f64::INFINITY).copied().collect();
        let cells = &self.worksheet.rows[row];
        let label = format!(
            "case {}: {} at {} s ({}), {}",
            cells[campaign::column("case")],
            cells[campaign::column("failure mode")],
            cells[campaign::column("when (s)")],
            cells[campaign::column("controller")],
            cells[campaign::column("severity")]
        );
        session.tell(format!("{label}; its healthy twin is the ghost"));
        self.opened = Some(row);
        Ok(OpenedCase { session, twin: rows, label })
    }
}
