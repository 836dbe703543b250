//! Dispersion: how the controllers, designed on the nominal configuration, fare on plants
//! whose uncertain parameters are drawn from ranges.
//!
//! Each sample scales the configuration's flexseal stiffness Ks and Dahl slope σ, nozzle
//! inertia J, compliance Ke, bulk modulus, supply pressure and flow, leakage, and servovalve
//! gain and time constant by factors drawn uniformly from a ranges file
//! (`assets/dispersion.toml` by default). On each plant, with the controllers still designed
//! on the nominal values, it computes every loop's margins and the linear closed-loop
//! bandwidth, and runs the Section 2.8 steps on the nonlinear engine. Samples are drawn
//! from one seeded ChaCha8 stream before any runs, so a seed gives the same samples however
//! many threads share the work; they run in parallel on every core.

use std::path::Path;

use rand::{Rng, SeedableRng};
use rayon::prelude::*;
use serde::Deserialize;

use crate::analysis::checks::{check_step, simulate_step_designed};
use crate::analysis::report::STEPS;
use crate::control::flp::Design;
use crate::control::lcu::{analysed_loops, linear_closed_loop, linear_plant};
use crate::diag::{FieldError, FileError, from_toml};
use crate::kinds::ControllerKind;
use crate::kinds::SupplyKind;
use crate::linear::StateSpace;
use crate::linear::frequency::{bandwidth, bode, is_stable, log_grid, margins};
use crate::params::Params;

/// The ranges shipped with the program.
pub const EMBEDDED_RANGES: &str = include_str!("../../../assets/dispersion.toml");

/// The parameters a ranges file may disperse, as it names them.
pub const DISPERSABLE: [&str; 10] = [
    "flexseal.spring_rate",
    "flexseal.dahl_sigma",
    "nozzle.inertia",
    "compliance.ke",
    "fluid.bulk_modulus",
    "supply.pressure",
    "supply.flow",
    "fluid.internal_leakage",
    "servovalve.first_stage_gain",
    "servovalve.time_constant",
];

/// One uncertain parameter: a factor on its nominal value, uniform in `[low, high]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Range {
    /// Which parameter ([`DISPERSABLE`]).
    pub field: String,
    /// Smallest factor.
    pub low: f64,
    /// Largest factor.
    pub high: f64,
    /// Where the range comes from, in words.
    #[serde(default)]
    pub source: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RangesFile {
    parameter: Vec<Range>,
}

/// The ranges of a dispersion.
#[derive(Debug, Clone, PartialEq)]
pub struct Ranges(pub Vec<Range>);

impl Ranges {
    /// Parse a ranges file's text; `file` names it in errors.
    ///
    /// # Errors
    /// A syntax or type error, an unknown parameter, a range that is empty or not positive.
    pub fn parse(file: &Path, text: &str) -> Result<Self, FileError> {
        let raw: RangesFile = from_toml(file, text)?;
        for (i, r) in raw.parameter.iter().enumerate() {
            let at = |f: &str| format!("parameter[{i}].{f}");
            if !DISPERSABLE.contains(&r.field.as_str()) {
                let msg = format!("`{}` cannot be dispersed; choose one of {}", r.field, DISPERSABLE.join(", "));
                return Err(FieldError::new(at("field"), msg).in_file(file, text));
            }
            if let Some(j) = raw.parameter[..i].iter().position(|o| o.field == r.field) {
                let msg = format!("`{}` is listed twice (parameter[{j}] too): give one range per parameter", r.field);
                return Err(FieldError::new(at("field"), msg).in_file(file, text));
            }
            if !(r.low.is_finite() && r.low > 0.0) {
                return Err(FieldError::new(at("low"), "a factor must be positive").in_file(file, text));
            }
            if !(r.high.is_finite() && r.high >= r.low && r.high < 100.0) {
                return Err(FieldError::new(at("high"), "must be at least `low` and below 100").in_file(file, text));
            }
        }
        Ok(Self(raw.parameter))
    }

    /// The shipped ranges.
    ///
    /// # Panics
    /// Never: the embedded file is checked by the tests.
    #[must_use]
    pub fn embedded() -> Self {
        Self::parse(Path::new("<embedded dispersion.toml>"), EMBEDDED_RANGES).expect("embedded ranges parse")
    }

    /// Read a ranges file.
    ///
    /// # Errors
    /// It cannot be read or does not parse.
    pub fn load(path: &Path) -> Result<Self, FileError> {
        let text = crate::diag::read_file(path)?;
        Self::parse(path, &text)
    }
}

/// Multiply one dispersable parameter of `p` by `f`.
fn scale(p: &mut Params, field: &str, f: f64) {
    match field {
        "flexseal.spring_rate" => p.flexseal.spring_rate *= f,
        "flexseal.dahl_sigma" => {
            // The linear models' small-motion stiffness Kfdg is σ (docs/assumptions.md).
            p.flexseal.dahl_sigma *= f;
            p.lcu.kfdg *= f;
        }
        "nozzle.inertia" => p.nozzle.inertia *= f,
        "compliance.ke" => p.compliance.ke = Some(p.compliance.ke() * f),
        "fluid.bulk_modulus" => p.fluid.bulk_modulus *= f,
        "supply.pressure" => match p.supply.kind {
            SupplyKind::Hpu => p.supply.hpu.pressure *= f,
            SupplyKind::Ghu => p.supply.ghu.pressure *= f,
            SupplyKind::GhuAccumulator => p.supply.accumulator.pressure *= f,
        },
        "supply.flow" => match p.supply.kind {
            SupplyKind::Hpu => p.supply.hpu.flow *= f,
            SupplyKind::Ghu | SupplyKind::GhuAccumulator => p.supply.ghu.flow *= f,
        },
        "fluid.internal_leakage" => p.fluid.internal_leakage *= f,
        "servovalve.first_stage_gain" => p.servovalve.first_stage_gain *= f,
        "servovalve.time_constant" => p.servovalve.time_constant *= f,
        _ => unreachable!("Ranges::parse admits only DISPERSABLE fields"),
    }
}

/// One sample: its factors and the plant they give.
#[derive(Debug, Clone)]
pub struct Sample {
    /// The factor drawn for each range, in the ranges' order.
    pub factors: Vec<f64>,
    /// The dispersed configuration.
    pub params: Params,
}

/// Draw `n` samples of `nominal` from `ranges` with `seed`.
///
/// # Errors
/// A sample breaks a parameter's sane range (the ranges reach too far).
pub fn draw(nominal: &Params, ranges: &Ranges, n: usize, seed: u64) -> Result<Vec<Sample>, FieldError> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let mut p = nominal.clone();
            let factors: Vec<f64> = ranges
                .0
                .iter()
                .map(|r| {
                    let f = if r.high > r.low { rng.gen_range(r.low..r.high) } else { r.low };
                    scale(&mut p, &r.field, f);
                    f
                })
                .collect();
            // A sample out of a parameter's sane range is the ranges file's fault: named by
            // the range that reached too far, so the caller can give its file and line.
            // (`supply.pressure` scales the pressure of the supply in use: `supply.hpu.pressure`.)
            let reaches = |r: &Range, field: &str| {
                r.field == field
                    || (r.field.split('.').next() == field.split('.').next()
                        && r.field.rsplit('.').next() == field.rsplit('.').next())
            };
            p.validate().map_err(|e| match ranges.0.iter().position(|r| reaches(r, &e.field)) {
                Some(i) => FieldError::new(
                    format!("parameter[{i}].high"),
                    format!(
                        "a sample at factor {} puts `{}` out of its sane range ({}): narrow the range",
                        crate::diag::short(factors[i]),
                        e.field,
                        e.message
                    ),
                ),
                None => e,
            })?;
            Ok(Sample { factors, params: p })
        })
        .collect()
}

/// What one controller did on one sample.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerOutcome {
    /// The controller.
    pub kind: ControllerKind,
    /// Each analysed loop's name, gain margin (dB) and phase margin (deg).
    pub margins: Vec<(String, f64, f64)>,
    /// Linear closed-loop −3 dB bandwidth, Hz, and whether the closed loop is stable.
    pub bandwidth: Option<(f64, bool)>,
    /// Closed-loop magnitude (dB) on [`bode_grid`].
    pub magnitude_db: Vec<f64>,
    /// Per step of [`STEPS`]: each applicable criterion's name and whether it passed
    /// (a diverged run fails them all).
    pub steps: Vec<(f64, Vec<(&'static str, bool)>)>,
}

/// The frequencies of the closed-loop envelope, Hz.
#[must_use]
pub fn bode_grid() -> Vec<f64> {
    log_grid(0.5, 100.0, 60)
}

/// The open loops (named) and the closed position loop of `kind`, designed on `nominal`, on
/// the linear plant of `sample`: the ILCU's and FLCU's loops as the analysis breaks them, the
/// feedback-linearized controller's loop broken at the current (only on the plant of its
/// design model's order; none otherwise). What the dispersion and `tvc.analyze` report.
#[must_use]
pub fn linear_loops(
    nominal: &Params,
    sample: &Params,
    kind: ControllerKind,
) -> (Vec<(String, StateSpace)>, Option<StateSpace>) {
    let plant = linear_plant(sample);
    match kind {
        ControllerKind::FeedbackLinearized if plant.order() == 7 => {
            let (open, closed) = Design::new(nominal).on_plant(&plant);
            (vec![(FLP_LOOP.to_string(), open)], Some(closed))
        }
        ControllerKind::FeedbackLinearized => (Vec::new(), None),
        ControllerKind::Ilcu | ControllerKind::Flcu => {
            let prefix = if kind == ControllerKind::Ilcu { "ILCU" } else { "FLCU" };
            let open = analysed_loops(sample)
                .into_iter()
                .filter(|l| l.name.starts_with(prefix))
                .map(|l| (l.name.to_string(), l.open_loop))
                .collect();
            (open, linear_closed_loop(sample, kind))
        }
        ControllerKind::OpenLoop | ControllerKind::Proportional => (Vec::new(), linear_closed_loop(sample, kind)),
    }
}

/// The feedback-linearized controller's loop, as the dispersion names it.
pub const FLP_LOOP: &str = "feedback-linearized loop at the current";

/// The controllers a dispersion runs.
pub const CONTROLLERS: [ControllerKind; 3] = ControllerKind::LOOP_CLOSURE;

/// One sample's outcome for every controller.
#[must_use]
pub fn evaluate(nominal: &Params, sample: &Params, controllers: &[ControllerKind]) -> Vec<ControllerOutcome> {
    controllers
        .iter()
        .map(|&kind| {
            let (open, closed) = linear_loops(nominal, sample, kind);
            let margins = open
                .iter()
                .map(|(name, l)| {
                    let m = margins(l, 0.01, 2000.0);
                    (name.clone(), m.gain_margin_db, m.phase_margin_deg)
                })
                .collect();
            let bandwidth = closed.as_ref().map(|c| (bandwidth(c, 1000.0), is_stable(c)));
            let magnitude_db =
                closed.as_ref().map_or_else(Vec::new, |c| bode(c, &bode_grid()).iter().map(|p| p.db).collect());
            let steps = STEPS
                .iter()
                .map(|&a| {
                    let checks = match simulate_step_designed(sample, Some(nominal), kind, a) {
                        Ok(r) => check_step(&r).into_iter().filter(|c| c.applies).map(|c| (c.name, c.pass)).collect(),
                        Err(_) => {
                            check_step(&crate::requirements::StepResponse { t: vec![0.0], y: vec![0.0], command: a })
                                .into_iter()
                                .filter(|c| c.applies)
                                .map(|c| (c.name, false))
                                .collect()
                        }
                    };
                    (a, checks)
                })
                .collect();
            ControllerOutcome { kind, margins, bandwidth, magnitude_db, steps }
        })
        .collect()
}

/// A whole dispersion: the samples and their outcomes, in sample order.
#[derive(Debug, Clone)]
pub struct Dispersion {
    /// The nominal configuration.
    pub nominal: Params,
    /// The ranges drawn from.
    pub ranges: Ranges,
    /// The seed.
    pub seed: u64,
    /// The samples.
    pub samples: Vec<Sample>,
    /// Per sample, per controller.
    pub outcomes: Vec<Vec<ControllerOutcome>>,
    /// The nominal configuration's own outcome, for reference.
    pub nominal_outcome: Vec<ControllerOutcome>,
}

/// What a dispersion runs: `samples` plants of `nominal` drawn from `ranges` with `seed`,
/// each with `controllers`.
#[derive(Debug, Clone, Copy)]
pub struct Plan<'a> {
    /// The nominal configuration, which the controllers are designed on.
    pub nominal: &'a Params,
    /// The ranges to draw from.
    pub ranges: &'a Ranges,
    /// How many samples.
    pub samples: usize,
    /// The seed of the stream.
    pub seed: u64,
    /// The controllers to run on each.
    pub controllers: &'a [ControllerKind],
}

impl Plan<'_> {
    /// Run the samples in parallel on every core, calling `progress` after each.
    ///
    /// # Errors
    /// A sample breaks a parameter's sane range.
    pub fn run(&self, progress: &(dyn Fn() + Sync)) -> Result<Dispersion, FieldError> {
        Ok(self.run_unless(progress, &|| false)?.expect("never cancelled"))
    }

    /// [`Plan::run`], stopping early (`None`) once `cancelled()` turns true: each sample
    /// asks before it starts, so a script's Ctrl-C waits for the samples under way only.
    ///
    /// # Errors
    /// A sample breaks a parameter's sane range.
    pub fn run_unless(
        &self,
        progress: &(dyn Fn() + Sync),
        cancelled: &(dyn Fn() -> bool + Sync),
    ) -> Result<Option<Dispersion>, FieldError> {
        let (nominal, controllers) = (self.nominal, self.controllers);
        let samples = draw(nominal, self.ranges, self.samples, self.seed)?;
        let outcomes: Option<Vec<_>> = samples
            .par_iter()
            .map(|s| {
                if cancelled() {
                    return None;
                }
                let o = evaluate(nominal, &s.params, controllers);
                progress();
                Some(o)
            })
            .collect();
        let Some(outcomes) = outcomes else {
            return Ok(None);
        };
        let nominal_outcome = evaluate(nominal, nominal, controllers);
        Ok(Some(Dispersion {
            nominal: nominal.clone(),
            ranges: self.ranges.clone(),
            seed: self.seed,
            samples,
            outcomes,
            nominal_outcome,
        }))
    }
}

/// The `q` quantile (0..1) of `values` by linear interpolation between order statistics
/// (NaN left out; an infinite margin, no crossover, counts as the largest).
#[must_use]
pub fn quantile(values: &[f64], q: f64) -> f64 {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| !x.is_nan()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let pos = q.clamp(0.0, 1.0) * (v.len() - 1) as f64;
    let (i, frac) = (pos.floor() as usize, pos.fract());
    match v.get(i + 1) {
        Some(&next) if frac > 0.0 && next.is_infinite() => next,
        Some(&next) if frac > 0.0 => v[i] + frac * (next - v[i]),
        _ => v[i],
    }
}

impl Dispersion {
    /// Every sample's value of one quantity of one controller.
    pub fn values(&self, kind: ControllerKind, f: impl Fn(&ControllerOutcome) -> Option<f64>) -> Vec<f64> {
        self.outcomes.iter().filter_map(|o| o.iter().find(|c| c.kind == kind).and_then(&f)).collect()
    }

    /// The fraction of samples in which controller `kind` passed criterion `name` on the
    /// `step` deg step (`None` when it never applied).
    #[must_use]
    pub fn pass_rate(&self, kind: ControllerKind, step: f64, name: &str) -> Option<f64> {
        let results: Vec<bool> = self
            .outcomes
            .iter()
            .filter_map(|o| o.iter().find(|c| c.kind == kind))
            .filter_map(|c| c.steps.iter().find(|(a, _)| *a == step))
            .filter_map(|(_, checks)| checks.iter().find(|(n, _)| *n == name).map(|(_, pass)| *pass))
            .collect();
        (!results.is_empty()).then(|| results.iter().filter(|&&p| p).count() as f64 / results.len() as f64)
    }

    /// The fraction of samples in which `kind` passed every criterion of every step.
    #[must_use]
    pub fn all_pass_rate(&self, kind: ControllerKind) -> f64 {
        let v: Vec<bool> = self
            .outcomes
            .iter()
            .filter_map(|o| o.iter().find(|c| c.kind == kind))
            .map(|c| c.steps.iter().all(|(_, checks)| checks.iter().all(|(_, p)| *p)))
            .collect();
        v.iter().filter(|&&p| p).count() as f64 / v.len().max(1) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_ranges_cover_every_dispersable_parameter() {
        let r = Ranges::embedded();
        for f in DISPERSABLE {
            assert!(r.0.iter().any(|x| x.field == f), "{f}");
        }
    }

    #[test]
    fn a_bad_range_names_its_line_and_field() {
        let text = "[[parameter]]\nfield = \"nozzle.inertia\"\nlow = 0.9\nhigh = 1.1\n\n[[parameter]]\nfield = \"nozzle.colour\"\nlow = 1.0\nhigh = 1.0\n";
        let e = Ranges::parse(Path::new("r.toml"), text).expect_err("unknown field");
        assert_eq!(e.line, Some(7), "{e}");
        assert_eq!(e.field, "parameter[1].field");
        let text = "[[parameter]]\nfield = \"nozzle.inertia\"\nlow = 1.2\nhigh = 1.1\n";
        let e = Ranges::parse(Path::new("r.toml"), text).expect_err("empty range");
        assert_eq!(e.line, Some(4), "{e}");
    }

    #[test]
    fn a_parameter_twice_or_a_range_that_reaches_too_far_is_named() {
        let twice = "[[parameter]]\nfield = \"nozzle.inertia\"\nlow = 0.9\nhigh = 1.1\n\n[[parameter]]\nfield = \"nozzle.inertia\"\nlow = 0.9\nhigh = 1.0\n";
        let e = Ranges::parse(Path::new("r.toml"), twice).expect_err("listed twice");
        assert_eq!((e.line, e.field.as_str()), (Some(7), "parameter[1].field"), "{e}");
        assert!(e.message.contains("listed twice"), "{e}");
        // A supply pressure is sane up to 20,000 psi: eight times the HPU's 3,200 is not.
        let far = "[[parameter]]\nfield = \"supply.pressure\"\nlow = 8.0\nhigh = 9.0\n";
        let ranges = Ranges::parse(Path::new("r.toml"), far).expect("parses");
        let nominal = Params::embedded("flight").expect("flight");
        let Err(e) = draw(&nominal, &ranges, 4, 1) else { panic!("out of range accepted") };
        let e = e.in_file(Path::new("r.toml"), far);
        assert_eq!((e.line, e.field.as_str()), (Some(4), "parameter[0].high"), "{e}");
        assert!(e.message.contains("supply.hpu.pressure"), "{e}");
    }

    #[test]
    fn quantiles_interpolate_order_statistics() {
        assert_eq!(quantile(&[1.0, f64::INFINITY], 0.5), f64::INFINITY);
        let v = [3.0, 1.0, 2.0, 4.0, f64::NAN];
        assert_eq!(quantile(&v, 0.0), 1.0);
        assert_eq!(quantile(&v, 0.5), 2.5);
        assert_eq!(quantile(&v, 1.0), 4.0);
        assert!((quantile(&v, 0.25) - 1.75).abs() < 1e-12);
    }

    #[test]
    fn samples_stay_within_their_ranges() {
        let p = Params::embedded("flight").expect("flight");
        let r = Ranges::embedded();
        for s in draw(&p, &r, 50, 7).expect("draw") {
            for (f, range) in s.factors.iter().zip(&r.0) {
                assert!((range.low..=range.high).contains(f), "{} {f}", range.field);
            }
        }
        let s = &draw(&p, &r, 1, 7).expect("draw")[0];
        let k = r.0.iter().position(|x| x.field == "nozzle.inertia").expect("J");
        assert!((s.params.nozzle.inertia - p.nozzle.inertia * s.factors[k]).abs() < 1e-6);
    }
}
