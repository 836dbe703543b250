//! Tunes the loop closure units' gains on the linear model of each shipped configuration and
//! prints them with the margins they give, against the thesis' targets:
//! `cargo run --release -p tvc-core --example tune_lcu`.

use tvc_core::Params;
use tvc_core::control::lcu;
use tvc_core::linear::frequency::{bandwidth, is_stable, tune_gain};
use tvc_core::linear::thesis;

fn main() {
    let zz: Option<f64> = std::env::args().nth(1).and_then(|s| s.parse().ok());
    for name in ["flight", "pqm1", "pqm1-prime"] {
        let mut p = Params::embedded(name).expect("embedded");
        if let Some(z) = zz {
            p.lcu.ilcu_lead_zero_damping = z;
        }
        let plant = thesis::thesis_model(&p, p.lcu.kfdg, thesis::rest_supply_pressure(&p, p.supply.kind));
        let (k, m) = tune_gain(&lcu::ilcu_open_loop(&p, &plant, 1.0), 0.1, 1000.0, 7.0, 60.0);
        println!(
            "{name}: ILCU (lead ζz {}) gain {k:.4} mA/deg: GM {:.2} dB at {:.2} Hz, PM {:.1}° at {:.2} Hz",
            p.lcu.ilcu_lead_zero_damping,
            m.gain_margin_db,
            m.phase_crossover_hz,
            m.phase_margin_deg,
            m.gain_crossover_hz
        );
        let (ki, mi) = tune_gain(&lcu::flcu_inner_open_loop(&plant, 1.0), 1e-4, 10.0, 9.0, 50.0);
        println!(
            "{name}: FLCU inner gain {ki:.5} mA/psi: GM {:.2} dB at {:.2} Hz, PM {:.1}° at {:.2} Hz",
            mi.gain_margin_db, mi.phase_crossover_hz, mi.phase_margin_deg, mi.gain_crossover_hz
        );
        p.lcu.flcu_inner_gain = ki;
        p.lcu.ilcu_gain = k;
        let (ko, mo) = tune_gain(&lcu::flcu_outer_open_loop(&p, &plant, 1.0), 0.1, 1000.0, 7.0, 48.0);
        println!(
            "{name}: FLCU outer gain {ko:.4} mA/deg: GM {:.2} dB at {:.2} Hz, PM {:.1}° at {:.2} Hz",
            mo.gain_margin_db, mo.phase_crossover_hz, mo.phase_margin_deg, mo.gain_crossover_hz
        );
        p.lcu.flcu_outer_gain = ko;
        let (ci, cf) = (lcu::ilcu_closed_loop(&p, &plant), lcu::flcu_closed_loop(&p, &plant));
        println!(
            "{name}: closed loops stable: ILCU {} ({:.2} Hz), FLCU {} ({:.2} Hz)",
            is_stable(&ci),
            bandwidth(&ci, 500.0),
            is_stable(&cf),
            bandwidth(&cf, 500.0)
        );
        println!("  ilcu_gain = {k:.4}\n  flcu_inner_gain = {ki:.5}\n  flcu_outer_gain = {ko:.4}");
    }
}
