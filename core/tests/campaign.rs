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

#[test]
fn a_written_result_opens_again_with_each_case_and_its_twin() {
    // What `tvc campaign --out DIR` writes and a console opens: the plan as a campaign file
    // and the worksheet; each row gives back its case, and its run is the row's run.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/flight-sine-5hz.toml");
    let singles: Vec<_> = ["tm rock 1", "pump a fail", "xducer tilt position 2 hard_over"]
        .iter()
        .map(|w| campaign::parse_fault(w).expect("a fault"))
        .collect();
    let plan = Plan {
        scenario: manoeuvre(),
        faults: campaign::with_pairs(&singles, true),
        times: vec![0.3, 1.1],
        controllers: vec![ControllerKind::Flcu, ControllerKind::Ilcu],
    };
    let rows: Vec<Vec<String>> =
        campaign::run(&plan, None, 2, &|| {}).expect("runs").into_iter().map(|r| r.cells).collect();
    let dir = std::env::temp_dir().join(format!("tvc-campaign-open-{}", std::process::id()));
    campaign::save(&dir, &rows, Some(&campaign::plan_toml(&path, &plan).expect("plan"))).expect("save");
    let w = campaign::Worksheet::open(&dir).expect("opens");
    assert_eq!(w.plan.faults, plan.faults, "singles and their pairs, read back");
    assert_eq!((w.plan.times.clone(), w.plan.controllers.clone()), (plan.times.clone(), plan.controllers.clone()));
    assert_eq!(w.rows, rows);
    for (k, (spec, faults)) in plan.cases().into_iter().enumerate() {
        assert_eq!(w.case(k).expect("a case"), (spec.controller, faults, spec.t), "row {k}");
    }
    // Row 7's run, made from the opened result, is the run its row was judged on.
    let (faulted, twin) = w.scenarios(7).expect("scenarios");
    let (_, _, t) = w.case(7).expect("case");
    let judged = campaign::judge(
        &w.plan,
        &plan.cases()[7].0,
        &sweep::figures_from(&faulted, t),
        &sweep::figures_from(&twin, t).expect("twin"),
    );
    assert_eq!(judged.cells, rows[7]);
    // Sorted by severity, worst first, ties in case order; by time as numbers.
    let sev = campaign::column("severity");
    let worst = w.order(sev, true);
    assert!(worst.windows(2).all(|p| w.severity(p[0]) >= w.severity(p[1])));
    assert!(worst.windows(2).all(|p| w.severity(p[0]) > w.severity(p[1]) || p[0] < p[1]));
    let by_time = w.order(campaign::column("when (s)"), false);
    assert!(by_time.windows(2).all(|p| w.case(p[0]).expect("c").2 <= w.case(p[1]).expect("c").2));
    // The heatmap has a row per controller and failure mode, a column per time.
    let map = campaign::heatmap(&w.rows);
    assert_eq!((map.modes.len(), map.times.len()), (2 * 6, 2));
    assert_eq!(map.severity[0][1], w.severity(map.cases[0][1].expect("a case")));
    // A shard's worksheet is not the whole result.
    std::fs::write(dir.join("fmea.csv"), campaign::csv(&rows[..5]).expect("csv")).expect("write");
    let e = campaign::Worksheet::open(&dir).expect_err("a shard");
    assert!(e.contains("5 rows") && e.contains("merge them first"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
