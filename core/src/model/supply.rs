//! Hydraulic supply and the pressure selector valve (Sec 2.4, Eqs 2.29-2.34).
//!
//! A pump unit holds its regulated pressure `P0` while the flow it delivers stays below `QG`
//! and droops along `Ps = PG + SPQ·(Q − QG)` (SPQ < 0) above. The flow each actuator draws
//! depends on `Ps` through the orifice equation, so pressure and flow are one algebraic
//! problem, solved afresh at every derivative evaluation:
//!
//! `F(Ps) = Ps − P0 − SPQ·(Σ Qᵢ(Ps) + Q₊ − QG) = 0`,
//!
//! where each `Qᵢ(Ps) = kᵢ|xᵢ|·ssqrt(2(Ps − Pᵢ))` rises with `Ps`. Since SPQ < 0, `F` rises
//! strictly (F' ≥ 1), `F(Pr) ≤ 0 ≤ F(P0)`, and the root is unique: Newton's method from `P0`,
//! kept inside a shrinking bracket by bisection, finds it to 1e-9 psi in a few iterations.
//! For one actuator this is exactly the thesis' quadratic (Eq 2.32), which a test checks.
//!
//! With one pump failed the selector valve puts its actuator on the other unit, which then
//! feeds both (one shared solve). With both failed the pressure decays linearly to `Pr`.

use crate::kinds::SupplyKind;
use crate::model::orifice::{ssqrt, ssqrt_slope};
use crate::params::Supply as SupplyParams;

/// A source's pressure-flow line. `flow = ∞` is a source of unlimited flow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnitLine {
    /// Regulated pressure P0 = PG, psi.
    pub pressure: f64,
    /// Flow QG at the knee, cis.
    pub flow: f64,
    /// Droop SPQ beyond the knee, psi/cis.
    pub droop: f64,
}

/// What one actuator's open metering edge asks of the supply.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Demand {
    /// `k(x)·|x|`, in²/s/sqrt(psi).
    pub opening: f64,
    /// Pressure downstream of the supply edge (P1 for x ≥ 0, P2 for x < 0), psi.
    pub downstream: f64,
}

impl Demand {
    /// Supply-side flow this demand draws at supply pressure `ps`, cis.
    #[inline]
    #[must_use]
    pub fn flow(&self, ps: f64, delta: f64) -> f64 {
        self.opening * ssqrt(2.0 * (ps - self.downstream), delta)
    }
}

/// Solve a unit feeding `demands` (plus pilot flow) for its pressure, psi.
#[inline]
#[must_use]
pub fn solve_pressure(unit: UnitLine, demands: &[Demand], pilot: f64, pr: f64, delta: f64) -> f64 {
    // Below the knee (the usual case) the pressure holds: one flow evaluation per demand.
    let total = demands.iter().map(|d| d.flow(unit.pressure, delta)).sum::<f64>() + pilot;
    if !unit.flow.is_finite() || total <= unit.flow {
        return unit.pressure;
    }
    solve_drooped(unit, demands, pilot, pr, delta, unit.pressure)
}

/// Newton with bisection on the droop line (see the module docs), from `start` when it lies
/// strictly between the reservoir and the regulated pressure, else from the regulated
/// pressure.
#[inline(never)]
fn solve_drooped(unit: UnitLine, demands: &[Demand], pilot: f64, pr: f64, delta: f64, start: f64) -> f64 {
    let total = |p: f64| demands.iter().map(|d| d.flow(p, delta)).sum::<f64>() + pilot;
    let f = |p: f64| p - unit.pressure - unit.droop * (total(p) - unit.flow);
    let (mut lo, mut hi) = (pr, unit.pressure);
    if f(lo) >= 0.0 {
        return pr;
    }
    let mut p = if start > lo && start < hi { start } else { hi };
    for _ in 0..60 {
        let fp = f(p);
        if fp.abs() <= 1e-9 {
            return p;
        }
        if fp > 0.0 {
            hi = p;
        } else {
            lo = p;
        }
        let slope = 1.0
            - unit.droop
                * demands.iter().map(|d| 2.0 * d.opening * ssqrt_slope(2.0 * (p - d.downstream), delta)).sum::<f64>();
        let next = p - fp / slope;
        p = if next > lo && next < hi { next } else { 0.5 * (lo + hi) };
        if hi - lo < 1e-9 {
            break;
        }
    }
    p
}

/// Which source feeds an actuator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Feed {
    /// Pump unit `0` (A, tilt's own) or `1` (B, rock's own).
    Unit(usize),
    /// The single ground source with accumulator.
    Accumulator,
    /// No pump runs: the line pressure decays.
    Decaying,
}

/// Supply configuration and pump health, changed by events.
#[derive(Debug, Clone, PartialEq)]
pub struct SupplyState {
    /// The supply in use.
    pub kind: SupplyKind,
    /// Failed pumps: `[A, B]` (A feeds tilt, B rock, when healthy).
    pub pump_failed: [bool; 2],
    /// Time at which both pumps were found failed, s, and the pressure then.
    pub decay_from: Option<(f64, f64)>,
    /// The pump health of the supplies not in use, by [`SupplyKind::ALL`] order: a failure
    /// belongs to the hardware it happened on, so switching to the ground unit after both
    /// HPUs failed brings pressure back, and switching back finds them failed still.
    parked: [PumpHealth; 3],
}

/// Failed pumps `[A, B]` and the decay start, as [`SupplyState`] holds them.
type PumpHealth = ([bool; 2], Option<(f64, f64)>);

impl SupplyState {
    /// A healthy supply of `kind`.
    #[must_use]
    pub fn new(kind: SupplyKind) -> Self {
        Self { kind, pump_failed: [false; 2], decay_from: None, parked: [([false; 2], None); 3] }
    }

    /// Switch to another supply: its own pumps, with the failures they had.
    pub fn switch(&mut self, kind: SupplyKind) {
        let index = |k: SupplyKind| SupplyKind::ALL.iter().position(|x| *x == k).unwrap_or(0);
        self.parked[index(self.kind)] = (self.pump_failed, self.decay_from);
        (self.pump_failed, self.decay_from) = self.parked[index(kind)];
        self.kind = kind;
    }

    /// The pressure selector valve's routing: which source feeds tilt and rock.
    #[inline]
    #[must_use]
    pub fn routing(&self) -> [Feed; 2] {
        let both = self.pump_failed[0] && self.pump_failed[1];
        match (self.kind, both) {
            (_, true) => [Feed::Decaying; 2],
            (SupplyKind::GhuAccumulator, false) => [Feed::Accumulator; 2],
            (_, false) => match self.pump_failed {
                [true, _] => [Feed::Unit(1); 2],
                [_, true] => [Feed::Unit(0); 2],
                _ => [Feed::Unit(0), Feed::Unit(1)],
            },
        }
    }

    /// The unit line of the pump units for this supply kind.
    #[inline]
    #[must_use]
    pub fn unit_line(&self, p: &SupplyParams) -> UnitLine {
        let u = match self.kind {
            SupplyKind::Hpu => p.hpu,
            SupplyKind::Ghu => p.ghu,
            SupplyKind::GhuAccumulator => {
                return UnitLine { pressure: p.accumulator.pressure, flow: f64::INFINITY, droop: -1.0 };
            }
        };
        UnitLine { pressure: u.pressure, flow: u.flow, droop: u.droop }
    }

    /// Describe the selector valve for the operator, e.g. `tilt←A rock←A (pump B failed)`.
    #[must_use]
    pub fn describe(&self) -> String {
        let name = |f: Feed| match (f, self.kind) {
            (Feed::Unit(i), SupplyKind::Hpu) => format!("HPU {}", ["A", "B"][i]),
            (Feed::Unit(i), _) => format!("GHU {}", ["A", "B"][i]),
            (Feed::Accumulator, _) => "GHU+accumulator".to_string(),
            (Feed::Decaying, _) => "none (decaying)".to_string(),
        };
        let r = self.routing();
        format!("tilt←{} rock←{}", name(r[0]), name(r[1]))
    }
}

/// Supply pressure seen by tilt and rock, given their demands, at time `t`.
#[inline]
#[must_use]
pub fn pressures(
    state: &SupplyState,
    p: &SupplyParams,
    demands: &[Demand; 2],
    t: f64,
    pr: f64,
    delta: f64,
) -> [f64; 2] {
    pressures_and_flows(state, p, demands, t, pr, delta).0
}

/// [`pressures`], plus the supply-side flows when they were computed on the way (below a
/// unit's knee the check itself evaluates them at the final pressure), so that the plant
/// need not evaluate the same square roots again.
#[inline]
#[must_use]
pub fn pressures_and_flows(
    state: &SupplyState,
    p: &SupplyParams,
    demands: &[Demand; 2],
    t: f64,
    pr: f64,
    delta: f64,
) -> ([f64; 2], Option<[f64; 2]>) {
    let routing = Routing::new(state, p, pr, delta);
    let q = routing.line_pressure().map_or([0.0; 2], |p0| demands.map(|d| d.flow(p0, delta)));
    routing.resolve(demands, q, t)
}

/// The selector valve's routing and the source lines, settled for a step: the supply state
/// changes only by events, between steps, so the plant's four evaluations of a step share it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Routing {
    route: Route,
    pilot: f64,
    pr: f64,
    delta: f64,
    /// Where a drooped solve starts, per actuator: the pressures of the last step (set by
    /// [`Routing::starting_from`]), close to this step's, so Newton needs fewer iterations.
    start: [f64; 2],
}

/// Where the actuators' oil comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Route {
    /// No pump runs: the line pressure decays from `from` (time, pressure), or from the
    /// unit's pressure now when the decay start is not known.
    Decaying { from: Option<(f64, f64)>, unit_pressure: f64, rate: f64 },
    /// The ground unit's accumulator holds this pressure whatever the flow.
    Accumulator(f64),
    /// Pump units: each actuator on its own (`separate`), or both on one.
    Units { line: UnitLine, separate: bool },
}

impl Routing {
    /// The routing of `state` on the supply `p`; `pr` the reservoir pressure, `delta` the
    /// orifices' regularization band.
    #[inline]
    #[must_use]
    pub fn new(state: &SupplyState, p: &SupplyParams, pr: f64, delta: f64) -> Self {
        let line = state.unit_line(p);
        let route = match state.routing() {
            [Feed::Decaying, _] => {
                Route::Decaying { from: state.decay_from, unit_pressure: line.pressure, rate: p.failed_decay_rate }
            }
            [Feed::Accumulator, _] => Route::Accumulator(line.pressure.max(pr)),
            routing => Route::Units { line, separate: matches!(routing, [Feed::Unit(a), Feed::Unit(b)] if a != b) },
        };
        Self { route, pilot: p.pilot_flow, pr, delta, start: [line.pressure; 2] }
    }

    /// The same routing, its drooped solves started from `pressures` (tilt's and rock's
    /// supply pressures of the step before). The root is the same to the solve's tolerance
    /// (1e-9 psi); from the regulated pressure (a step before that did not droop) the
    /// iterations are those of a cold start, to the bit.
    #[inline]
    #[must_use]
    pub fn starting_from(self, pressures: [f64; 2]) -> Self {
        Self { start: pressures, ..self }
    }

    /// The regulated pressure at which the demands' flows decide the solve (pump units), or
    /// `None` when the pressure does not depend on them.
    #[inline]
    #[must_use]
    pub fn line_pressure(&self) -> Option<f64> {
        match self.route {
            Route::Units { line, .. } => Some(line.pressure),
            _ => None,
        }
    }

    /// Supply pressures of tilt and rock at time `t`, and the supply-side flows when they are
    /// the flows `q` the demands draw at [`Routing::line_pressure`] (below the knee).
    #[inline(always)]
    #[must_use]
    pub fn resolve(&self, demands: &[Demand; 2], q: [f64; 2], t: f64) -> ([f64; 2], Option<[f64; 2]>) {
        let (pr, delta, pilot) = (self.pr, self.delta, self.pilot);
        match self.route {
            Route::Decaying { from, unit_pressure, rate } => {
                let (t0, p0) = from.unwrap_or((t, unit_pressure));
                let ps = (p0 - rate * (t - t0).max(0.0)).max(pr);
                ([ps, ps], None)
            }
            Route::Accumulator(ps) => ([ps; 2], None),
            Route::Units { line, separate: true } => {
                // Written out, not `[0, 1].map`: the map is not inlined, and this runs in
                // every evaluation.
                let below = [q[0] + pilot <= line.flow, q[1] + pilot <= line.flow];
                if below == [true; 2] {
                    return ([line.pressure; 2], Some(q));
                }
                let at = |i: usize| {
                    if below[i] {
                        line.pressure
                    } else {
                        solve_drooped(line, &demands[i..=i], pilot, pr, delta, self.start[i])
                    }
                };
                let ps = [at(0), at(1)];
                let flows = (ps == [line.pressure; 2]).then_some(q);
                (ps, flows)
            }
            Route::Units { line, separate: false } => {
                if q[0] + q[1] + pilot <= line.flow {
                    ([line.pressure; 2], Some(q))
                } else {
                    let ps = solve_drooped(line, demands, pilot, pr, delta, self.start[0]);
                    ([ps, ps], None)
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;
    use approx::assert_relative_eq;

    const GHU: UnitLine = UnitLine { pressure: 3200.0, flow: 135.0, droop: -118.5 };
    const DELTA: f64 = 20.0;

    #[test]
    fn single_actuator_matches_the_thesis_quadratic() {
        // Eqs 2.31-2.34: Q² + B·Q + C = 0 with a = Kp·CO·WS·x,
        // B = −2a²·SPQ, C = −2a²·(SPQ(Q₊ − QG) + PG − P_LO), Q = (−B + sqrt(B² − 4C))/2.
        for (a, plo) in [(6.41, 1600.0), (3.0, 900.0), (6.41, 200.0)] {
            let d = Demand { opening: a, downstream: plo };
            let ps = solve_pressure(GHU, &[d], 0.0, 0.0, DELTA);
            let b = -2.0 * a * a * GHU.droop;
            let c = -2.0 * a * a * (GHU.droop * (0.0 - GHU.flow) + GHU.pressure - plo);
            let q = (-b + (b * b - 4.0 * c).sqrt()) / 2.0;
            let q_direct = d.flow(ps, DELTA);
            if q > GHU.flow {
                assert_relative_eq!(q_direct, q, max_relative = 1e-9);
                assert_relative_eq!(ps, GHU.pressure + GHU.droop * (q - GHU.flow), max_relative = 1e-9);
            } else {
                assert_eq!(ps, GHU.pressure);
            }
        }
    }

    #[test]
    fn below_the_knee_pressure_holds() {
        let d = Demand { opening: 1.0, downstream: 1600.0 };
        assert_eq!(solve_pressure(GHU, &[d], 0.0, 0.0, DELTA), 3200.0);
    }

    #[test]
    fn shared_unit_droops_more_than_a_private_one() {
        let hpu = UnitLine { pressure: 3200.0, flow: 396.0, droop: -40.40 };
        // Full spool, no load: each actuator draws 363 cis at 3200 psi, under one HPU's 396.
        let d = Demand { opening: 6.41, downstream: 1600.0 };
        let alone = solve_pressure(hpu, &[d], 0.0, 0.0, DELTA);
        let shared = solve_pressure(hpu, &[d, d], 0.0, 0.0, DELTA);
        assert_eq!(alone, 3200.0);
        assert!(shared < 2500.0, "two full-open actuators on one HPU: {shared}");
        let q = 2.0 * d.flow(shared, DELTA);
        assert_relative_eq!(shared, 3200.0 - 40.40 * (q - 396.0), max_relative = 1e-9);
    }

    #[test]
    fn selector_valve_routes_around_a_failed_pump() {
        let mut s = SupplyState::new(SupplyKind::Hpu);
        assert_eq!(s.routing(), [Feed::Unit(0), Feed::Unit(1)]);
        s.pump_failed = [true, false];
        assert_eq!(s.routing(), [Feed::Unit(1); 2]);
        s.pump_failed = [false, true];
        assert_eq!(s.routing(), [Feed::Unit(0); 2]);
        s.pump_failed = [true, true];
        assert_eq!(s.routing(), [Feed::Decaying; 2]);
        assert!(s.describe().contains("decaying"));
    }

    #[test]
    fn both_pumps_failed_decays_at_10000_psi_per_s() {
        let p = Params::embedded("flight").expect("flight");
        let mut s = SupplyState::new(SupplyKind::Hpu);
        s.pump_failed = [true, true];
        s.decay_from = Some((1.0, 3200.0));
        let d = [Demand::default(); 2];
        assert_relative_eq!(pressures(&s, &p.supply, &d, 1.1, 0.0, DELTA)[0], 2200.0, max_relative = 1e-12);
        assert_eq!(pressures(&s, &p.supply, &d, 2.0, 0.0, DELTA)[1], 0.0);
    }

    #[test]
    fn failures_belong_to_the_supply_they_happened_on() {
        let mut s = SupplyState::new(SupplyKind::Hpu);
        s.pump_failed = [true, true];
        s.decay_from = Some((1.0, 3200.0));
        s.switch(SupplyKind::Ghu);
        assert_eq!((s.pump_failed, s.decay_from), ([false; 2], None), "the ground unit's pumps are healthy");
        assert_eq!(s.routing(), [Feed::Unit(0), Feed::Unit(1)]);
        s.switch(SupplyKind::Hpu);
        assert_eq!((s.pump_failed, s.decay_from), ([true; 2], Some((1.0, 3200.0))), "the HPUs are failed still");
    }
}
