//! The dispersion (`tvc analyze --dispersion`): a seed gives the same samples and the same
//! outcomes, whatever the number of threads; the nominal sample reproduces the analysis.

use crate::common;
use common::*;
use tvc_core::ControllerKind;
use tvc_core::analysis::dispersion::{Plan, Ranges, draw, evaluate};

#[test]
fn a_seeded_dispersion_is_reproducible_on_any_number_of_threads() {
    let p = params("flight");
    let r = Ranges::embedded();
    let kinds = [ControllerKind::Flcu, ControllerKind::FeedbackLinearized];
    let plan = Plan { nominal: &p, ranges: &r, samples: 4, seed: 42, controllers: &kinds };
    let a = plan.run(&|| {}).expect("run");
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("pool");
    let b = one.install(|| plan.run(&|| {}).expect("run"));
    assert_eq!(a.outcomes, b.outcomes);
    let factors = |d: &tvc_core::analysis::dispersion::Dispersion| {
        d.samples.iter().map(|s| s.factors.clone()).collect::<Vec<_>>()
    };
    assert_eq!(factors(&a), factors(&b));
    // Another seed draws other plants.
    let c = draw(&p, &r, 4, 43).expect("draw");
    assert_ne!(factors(&a), c.iter().map(|s| s.factors.clone()).collect::<Vec<_>>());
}

#[test]
fn the_nominal_plant_gives_the_analysis_figures() {
    // With every factor 1 the sample is the configuration: the FLCU's margins are the
    // reported ones (docs/controllers.md) and every step passes.
    let p = params("flight");
    let o = evaluate(&p, &p, &[ControllerKind::Flcu]);
    let inner = o[0].margins.iter().find(|m| m.0.contains("inner")).expect("inner loop");
    assert!((inner.1 - 8.85).abs() < 0.05 && (inner.2 - 51.2).abs() < 0.2, "{inner:?}");
    assert!(o[0].steps.iter().all(|(_, checks)| checks.iter().all(|(_, pass)| *pass)), "{:?}", o[0].steps);
}
