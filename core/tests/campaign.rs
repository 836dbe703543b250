//! The fault analyzer (issue 35): a campaign's row is the hand-made run of its case against
//! the hand-made healthy run, and its severity follows the stated rule.

use std::path::Path;

use tvc_core::analysis::campaign::{self, Plan};
use tvc_core::analysis::sweep;
use tvc_core::{ControllerKind, Scenario};

fn manoeuvre() -> Scenario {
    Scenario::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/flight-sine-5hz.toml"))
        .expect("the study scenario")
}

#[test]
fn a_campaigns_row_is_the_hand_made_run_of_its_case() {
    let plan = Plan {
        scenario: manoeuvre(),
        faults: vec![vec![campaign::parse_fault("tm rock 1").expect("a fault")]],
        times: vec![1.0],
        controllers: vec![ControllerKind::Flcu],
    };
    let rows = campaign::run(&plan, None, 1, &|| {}).expect("runs");
    assert_eq!(rows.len(), 1);
    // By hand: the scenario file with the event written in, and the file as it is.
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/flight-sine-5hz.toml"))
            .expect("text");
    let by_hand = format!(
        "{text}\n[[events]]\nt = 1.0\nby = \"instructor\"\naction = \"torque_motors\"\naxis = \"rock\"\nworking = 1\n"
    );
    let faulted = Scenario::from_toml_str(Path::new("by-hand.toml"), &by_hand).expect("the hand-made case");
    let f = sweep::figures_from(&faulted, 1.0).expect("runs");
    let twin = sweep::figures_from(&manoeuvre(), 1.0).expect("runs");
    let row = &rows[0];
    assert_eq!(row.cells[2], "tm rock 1");
    assert_eq!(row.cells[9], format!("{:.4}", f.axes.iter().map(|a| a.peak_error_deg).fold(0.0, f64::max)));
    assert_eq!(row.cells[10], format!("{:.4}", f.beyond_limit_s[0].max(f.beyond_limit_s[1])));
    assert_eq!(campaign::judge(&plan, &row.spec, &Ok(f.clone()), &twin), *row, "the same judgement");
    // Detected by the servovalve's own alarm, at once; the rule: more than 10 ms more
    // beyond ±0.23° than the healthy run is major.
    assert_eq!(row.cells[6], "rock servovalve on 1 of 3 torque motors");
    let added = f.beyond_limit_s[1] - twin.beyond_limit_s[1];
    assert!(added > campaign::MEASURABLE_S, "{added} s more beyond the band");
    assert_eq!(row.severity, 3, "{:?}", row.cells);
}

#[test]
fn shards_make_the_whole_campaign_and_merge_in_order() {
    let plan = Plan {
        scenario: manoeuvre(),
        faults: vec![
            vec![campaign::parse_fault("pump a fail").expect("fault")],
            vec![campaign::parse_fault("tm tilt 2").expect("fault")],
        ],
        times: vec![0.3, 0.9],
        controllers: Vec::new(),
    };
    let whole = campaign::run(&plan, None, 2, &|| {}).expect("runs");
    let cells = |rows: &[campaign::Row]| rows.iter().map(|r| r.cells.clone()).collect::<Vec<_>>();
    let shards: Vec<(String, String)> = (1..=3)
        .map(|k| {
            let rows = campaign::run(&plan, Some((k, 3)), 1, &|| {}).expect("a shard");
            (format!("shard {k}"), campaign::csv(&cells(&rows)).expect("csv"))
        })
        .collect();
    let merged = campaign::merge(&shards).expect("merges");
    assert_eq!(campaign::csv(&merged).expect("csv"), campaign::csv(&cells(&whole)).expect("csv"), "the same bytes");
    let e = campaign::merge(&shards[..2]).expect_err("a shard missing");
    assert!(e.contains("is in no shard"), "{e}");
    let e = campaign::merge(&[shards[0].clone(), shards[0].clone()]).expect_err("twice");
    assert!(e.contains("in two shards"), "{e}");
}
