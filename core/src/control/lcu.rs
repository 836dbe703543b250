//! Loop closure units: the ILCU (notch and feedback lead, Sec 2.6) and the FLCU (dynamic
//! pressure feedback inner loop and outer lead, Sec 3.6), each as a linear loop for analysis
//! and as a discrete controller of the engine.
//!
//! Every filter is the thesis' own frequency and damping with unit DC gain (the dynamic
//! pressure feedback unit high-frequency gain). At run time each is the Tustin transform at
//! the engine step, prewarped at its characteristic frequency ([`crate::linear::discrete`]).
//! Positive current gives positive spool, PL and θ, so every feedback is subtracted:
//!
//! - ILCU: `Ic = K·notch(θcmd − lead(demod(θ)))`.
//! - FLCU: `Ic = driver(Kout·lead(θcmd − demod(θ)) − Kin·dpf(xducer(PL)))`.
//!
//! The loops are broken for margins where `model-decisions.md` says: the ILCU at the
//! position error; the FLCU inner loop at the valve-driver input with the outer loop open;
//! the FLCU outer loop at the position error with the inner loop closed.

use nalgebra::DMatrix;

use crate::control::controller::{ControlInput, Controller};
use crate::kinds::ControllerKind;
use crate::linear::discrete::{Discrete, DiscretePair};
use crate::linear::thesis::{OUT_PL, OUT_THETA};
use crate::linear::{StateSpace, Tf};
use crate::model::lanes::Pair;
use crate::params::Params;

/// ILCU forward notch: zeros 8.64 Hz ζ 0.05, poles 8.64 Hz ζ 0.6 (Sec 2.6).
pub const ILCU_NOTCH: (f64, f64, f64, f64) = (8.64, 0.05, 8.64, 0.6);
/// ILCU feedback lead zero frequency, Hz (Sec 2.6); its damping is `lcu.ilcu_lead_zero_damping`.
pub const ILCU_LEAD_ZERO_HZ: f64 = 7.0;
/// ILCU feedback lead poles: 30 Hz ζ 0.6 (Sec 2.6).
pub const ILCU_LEAD_POLE: (f64, f64) = (30.0, 0.6);
/// Feedback demodulation low-pass: 120 Hz ζ 0.6 (Secs 2.6, 3.6).
pub const DEMOD: (f64, f64) = (120.0, 0.6);
/// FLCU dynamic pressure feedback: a differentiator with a pole at 3 Hz (Sec 3.6).
pub const FLCU_DPF_POLE_HZ: f64 = 3.0;
/// FLCU pressure transducer low-pass poles, Hz (Sec 3.6).
pub const FLCU_XDUCER_HZ: (f64, f64) = (167.0, 169.0);
/// FLCU valve driver low-pass: 395 Hz ζ 1.581 (Sec 3.6).
pub const FLCU_DRIVER: (f64, f64) = (395.0, 1.581);
/// FLCU outer lead: zeros 10.46 Hz ζ 0.759, poles 29.77 Hz ζ 0.866 (Sec 3.6).
pub const FLCU_LEAD: (f64, f64, f64, f64) = (10.46, 0.759, 29.77, 0.866);

/// The ILCU's filters.
#[derive(Debug, Clone, PartialEq)]
pub struct IlcuFilters {
    /// Forward notch.
    pub notch: Tf,
    /// Feedback lead.
    pub lead: Tf,
    /// Demodulation filter.
    pub demod: Tf,
}

impl IlcuFilters {
    /// The filters of a parameter set (the lead's zero damping is a parameter).
    #[must_use]
    pub fn new(p: &Params) -> Self {
        let (nz, nzz, np, npz) = ILCU_NOTCH;
        Self {
            notch: Tf::biquad(nz, nzz, np, npz),
            lead: Tf::biquad(ILCU_LEAD_ZERO_HZ, p.lcu.ilcu_lead_zero_damping, ILCU_LEAD_POLE.0, ILCU_LEAD_POLE.1),
            demod: Tf::lowpass2(DEMOD.0, DEMOD.1),
        }
    }
}

/// The FLCU's filters.
#[derive(Debug, Clone, PartialEq)]
pub struct FlcuFilters {
    /// Dynamic pressure feedback high-pass.
    pub dpf: Tf,
    /// Pressure transducer low-pass.
    pub xducer: Tf,
    /// Valve driver low-pass.
    pub driver: Tf,
    /// Outer lead.
    pub lead: Tf,
    /// Demodulation filter.
    pub demod: Tf,
}

impl Default for FlcuFilters {
    fn default() -> Self {
        let (lz, lzz, lp, lpz) = FLCU_LEAD;
        Self {
            dpf: Tf::highpass1(FLCU_DPF_POLE_HZ),
            xducer: Tf::lowpass_poles(FLCU_XDUCER_HZ.0, FLCU_XDUCER_HZ.1),
            driver: Tf::lowpass2(FLCU_DRIVER.0, FLCU_DRIVER.1),
            lead: Tf::biquad(lz, lzz, lp, lpz),
            demod: Tf::lowpass2(DEMOD.0, DEMOD.1),
        }
    }
}

/// Close a loop around output `k` of a single-input model `forward` (strictly proper) through
/// `h`, subtracted at its input: `u = r − h(y_k)`. All outputs are kept.
#[must_use]
pub fn close_around(forward: &StateSpace, k: usize, h: &StateSpace) -> StateSpace {
    assert!(forward.d.iter().all(|d| *d == 0.0), "forward path must be strictly proper");
    let (n1, n2) = (forward.order(), h.order());
    let ck = forward.c.rows(k, 1).into_owned();
    let dh = h.d[(0, 0)];
    let mut a = DMatrix::zeros(n1 + n2, n1 + n2);
    a.view_mut((0, 0), (n1, n1)).copy_from(&(&forward.a - &forward.b * &ck * dh));
    a.view_mut((0, n1), (n1, n2)).copy_from(&(-(&forward.b * &h.c)));
    a.view_mut((n1, 0), (n2, n1)).copy_from(&(&h.b * &ck));
    a.view_mut((n1, n1), (n2, n2)).copy_from(&h.a);
    let mut b = DMatrix::zeros(n1 + n2, 1);
    b.view_mut((0, 0), (n1, 1)).copy_from(&forward.b);
    let mut c = DMatrix::zeros(forward.c.nrows(), n1 + n2);
    c.view_mut((0, 0), (forward.c.nrows(), n1)).copy_from(&forward.c);
    StateSpace::new(a, b, c, DMatrix::zeros(forward.c.nrows(), 1))
}

/// The ILCU position loop broken at the position error, at unit gain times `gain`:
/// `gain·notch·G_θ·demod·lead` (deg/deg).
#[must_use]
pub fn ilcu_open_loop(p: &Params, plant: &StateSpace, gain: f64) -> StateSpace {
    let f = IlcuFilters::new(p);
    f.notch.to_ss().scale(gain).series(&plant.siso(OUT_THETA, 0)).series(&f.demod.to_ss()).series(&f.lead.to_ss())
}

/// The ILCU closed position loop `θ/θcmd`.
#[must_use]
pub fn ilcu_closed_loop(p: &Params, plant: &StateSpace) -> StateSpace {
    let f = IlcuFilters::new(p);
    let forward = f.notch.to_ss().scale(p.lcu.ilcu_gain).series(&plant.siso(OUT_THETA, 0));
    forward.feedback(&f.demod.to_ss().series(&f.lead.to_ss()))
}

/// The FLCU inner (pressure) loop broken at the valve-driver input, outer loop open:
/// `gain·driver·G_PL·xducer·dpf` (mA/mA).
#[must_use]
pub fn flcu_inner_open_loop(plant: &StateSpace, gain: f64) -> StateSpace {
    let f = FlcuFilters::default();
    f.driver.to_ss().series(&plant.siso(OUT_PL, 0)).series(&f.xducer.to_ss()).series(&f.dpf.to_ss()).scale(gain)
}

/// The valve driver and plant with the inner loop closed: input at the driver, outputs θ, PL.
#[must_use]
pub fn flcu_inner_closed(plant: &StateSpace, inner_gain: f64) -> StateSpace {
    let f = FlcuFilters::default();
    let forward = f.driver.to_ss().series(plant);
    close_around(&forward, OUT_PL, &f.xducer.to_ss().series(&f.dpf.to_ss()).scale(inner_gain))
}

/// The FLCU outer (position) loop broken at the position error, inner loop closed:
/// `gain·lead·T_inner,θ·demod` (deg/deg).
#[must_use]
pub fn flcu_outer_open_loop(p: &Params, plant: &StateSpace, gain: f64) -> StateSpace {
    let f = FlcuFilters::default();
    let inner = flcu_inner_closed(plant, p.lcu.flcu_inner_gain);
    f.lead.to_ss().scale(gain).series(&inner.siso(OUT_THETA, 0)).series(&f.demod.to_ss())
}

/// The FLCU closed position loop `θ/θcmd`.
#[must_use]
pub fn flcu_closed_loop(p: &Params, plant: &StateSpace) -> StateSpace {
    let f = FlcuFilters::default();
    let inner = flcu_inner_closed(plant, p.lcu.flcu_inner_gain);
    let forward = f.lead.to_ss().scale(p.lcu.flcu_outer_gain).series(&inner.siso(OUT_THETA, 0));
    forward.feedback(&f.demod.to_ss())
}

fn discrete(tf: &Tf, dt: f64, prewarp_hz: f64) -> Discrete {
    Discrete::tustin(tf, dt, Some(prewarp_hz))
}

/// The ILCU as a controller of both actuators.
#[derive(Debug, Clone)]
pub struct Ilcu {
    gain: f64,
    notch: DiscretePair,
    lead: DiscretePair,
    demod: DiscretePair,
}

impl Ilcu {
    /// For a parameter set at engine step `dt`.
    #[must_use]
    pub fn new(p: &Params, dt: f64) -> Self {
        let f = IlcuFilters::new(p);
        Self {
            gain: p.lcu.ilcu_gain,
            notch: DiscretePair::new(discrete(&f.notch, dt, ILCU_NOTCH.0)),
            lead: DiscretePair::new(discrete(&f.lead, dt, ILCU_LEAD_POLE.0)),
            demod: DiscretePair::new(discrete(&f.demod, dt, DEMOD.0)),
        }
    }
}

impl Controller for Ilcu {
    fn kind(&self) -> ControllerKind {
        ControllerKind::Ilcu
    }

    fn update(&mut self, u: &ControlInput) -> [f64; 2] {
        // Both axes at once, lane by lane the scalar filters' operations.
        let fb = self.lead.step(self.demod.step(Pair::new(u.angle)));
        (Pair::splat(self.gain) * self.notch.step(Pair::new(u.angle_command) - fb)).to_array()
    }

    fn init(&mut self, u: &ControlInput) {
        self.demod.settle(u.angle);
        self.lead.settle(u.angle);
        self.notch.settle([0, 1].map(|i| u.angle_command[i] - u.angle[i]));
    }

    fn reset(&mut self) {
        for f in [&mut self.notch, &mut self.lead, &mut self.demod] {
            f.reset();
        }
    }
}

/// The FLCU as a controller of both actuators.
#[derive(Debug, Clone)]
pub struct Flcu {
    inner_gain: f64,
    outer_gain: f64,
    dpf: DiscretePair,
    xducer: DiscretePair,
    driver: DiscretePair,
    lead: DiscretePair,
    demod: DiscretePair,
}

impl Flcu {
    /// For a parameter set at engine step `dt`.
    #[must_use]
    pub fn new(p: &Params, dt: f64) -> Self {
        let f = FlcuFilters::default();
        Self {
            inner_gain: p.lcu.flcu_inner_gain,
            outer_gain: p.lcu.flcu_outer_gain,
            dpf: DiscretePair::new(discrete(&f.dpf, dt, FLCU_DPF_POLE_HZ)),
            xducer: DiscretePair::new(discrete(&f.xducer, dt, 168.0)),
            driver: DiscretePair::new(discrete(&f.driver, dt, FLCU_DRIVER.0)),
            lead: DiscretePair::new(discrete(&f.lead, dt, FLCU_LEAD.2)),
            demod: DiscretePair::new(discrete(&f.demod, dt, DEMOD.0)),
        }
    }
}

impl Controller for Flcu {
    fn kind(&self) -> ControllerKind {
        ControllerKind::Flcu
    }

    fn update(&mut self, u: &ControlInput) -> [f64; 2] {
        // Both axes at once, lane by lane the scalar filters' operations.
        let e = Pair::new(u.angle_command) - self.demod.step(Pair::new(u.angle));
        let dpf = self.dpf.step(self.xducer.step(Pair::new(u.pressure)));
        let (outer, inner) = (Pair::splat(self.outer_gain), Pair::splat(self.inner_gain));
        self.driver.step(outer * self.lead.step(e) - inner * dpf).to_array()
    }

    fn init(&mut self, u: &ControlInput) {
        self.demod.settle(u.angle);
        self.xducer.settle(u.pressure);
        self.dpf.settle(u.pressure);
        let e = [0, 1].map(|i| u.angle_command[i] - u.angle[i]);
        self.lead.settle(e);
        self.driver.settle(e.map(|e| self.outer_gain * e));
    }

    fn reset(&mut self) {
        for f in [&mut self.dpf, &mut self.xducer, &mut self.driver, &mut self.lead, &mut self.demod] {
            f.reset();
        }
    }
}

/// An open loop analysed for margins, as exported for other tools.
#[derive(Debug, Clone)]
pub struct NamedLoop {
    /// Name (`ILCU position loop`, `FLCU inner pressure loop`, `FLCU outer position loop`).
    pub name: &'static str,
    /// The open loop at its tuned gain.
    pub open_loop: StateSpace,
    /// Where the loop is broken: its input.
    pub input: &'static str,
    /// Its output (fed back to the input with a minus sign).
    pub output: &'static str,
    /// The thesis' targets: gain margin dB, phase margin deg.
    pub target: (f64, f64),
    /// The loop gain and its unit.
    pub gain: (f64, &'static str),
}

/// The linear plant of a configuration (thesis model with its Kfdg, at its supply pressure).
#[must_use]
pub fn linear_plant(p: &Params) -> StateSpace {
    let ps = crate::linear::thesis::rest_supply_pressure(p, p.supply.kind);
    crate::linear::thesis::plant_model(p, p.lcu.kfdg, ps)
}

/// Every loop the analysis reports, for a parameter set.
#[must_use]
pub fn analysed_loops(p: &Params) -> Vec<NamedLoop> {
    let plant = linear_plant(p);
    vec![
        NamedLoop {
            name: "ILCU position loop",
            open_loop: ilcu_open_loop(p, &plant, p.lcu.ilcu_gain),
            input: "position error, deg",
            output: "fed-back position (notch, plant, demodulation, lead), deg",
            target: (7.0, 60.0),
            gain: (p.lcu.ilcu_gain, "mA/deg"),
        },
        NamedLoop {
            name: "FLCU inner pressure loop",
            open_loop: flcu_inner_open_loop(&plant, p.lcu.flcu_inner_gain),
            input: "valve-driver input, mA",
            output: "dynamic pressure feedback (driver, plant PL, transducer, DPF, gain), mA",
            target: (9.0, 50.0),
            gain: (p.lcu.flcu_inner_gain, "mA/psi"),
        },
        NamedLoop {
            name: "FLCU outer position loop",
            open_loop: flcu_outer_open_loop(p, &plant, p.lcu.flcu_outer_gain),
            input: "position error, deg",
            output: "fed-back position (lead, gain, closed inner loop, demodulation), deg",
            target: (7.0, 48.0),
            gain: (p.lcu.flcu_outer_gain, "mA/deg"),
        },
    ]
}

/// The proportional smoke-test loop broken at the position error: `gain·G_θ` (deg/deg); the
/// measured angle is fed back as it is, with no filter.
#[must_use]
pub fn proportional_open_loop(plant: &StateSpace, gain: f64) -> StateSpace {
    plant.siso(OUT_THETA, 0).scale(gain)
}

/// The linear closed position loop `θ/θcmd` of a controller: the ILCU, the FLCU and the
/// proportional loop on the linear plant; the feedback-linearized controller's state
/// feedback on its design model, sampling and observer neglected (`None` for open loop).
#[must_use]
pub fn linear_closed_loop(p: &Params, kind: ControllerKind) -> Option<StateSpace> {
    let plant = linear_plant(p);
    match kind {
        ControllerKind::Ilcu => Some(ilcu_closed_loop(p, &plant)),
        ControllerKind::Flcu => Some(flcu_closed_loop(p, &plant)),
        ControllerKind::FeedbackLinearized => Some(crate::control::flp::Design::new(p).closed_loop()),
        ControllerKind::Proportional => {
            Some(proportional_open_loop(&plant, 1.0).scale(p.lcu.proportional_gain).feedback(&StateSpace::gain(1.0)))
        }
        ControllerKind::OpenLoop => None,
    }
}
