//! Strip-chart data: min/max decimation (the core's [`Decimator`]) so a spike narrower than a
//! cell still shows.

use tvc_core::sim::history::Decimator;
use tvc_core::sim::telemetry::{Ring, Sample};

/// Reduce the samples of `field` between `t0` and `t1` to at most two points per bucket
/// (`buckets` across the chart): each bucket's minimum and maximum, in the order they
/// occurred, so the line passes through both and no excursion is lost.
pub fn decimate(ring: &Ring, field: fn(&Sample) -> f64, t0: f64, t1: f64, buckets: usize) -> Vec<(f64, f64)> {
    let mut d = Decimator::new(t0, t1, buckets);
    for s in ring.between(t0, t1) {
        d.add(s.t_s, field(s));
    }
    d.finish().into_iter().map(|[t, v]| (t, v)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_one_sample_spike_survives_decimation() {
        let mut ring = Ring::new(10_000);
        for i in 0..10_000 {
            let v = if i == 4321 { 50.0 } else { 0.0 };
            ring.push(Sample { t_s: f64::from(i) * 1e-3, tilt_dp_psi: v, ..Sample::default() });
        }
        let pts = decimate(&ring, |s| s.tilt_dp_psi, 0.0, 10.0, 80);
        assert!(pts.len() <= 160);
        assert!(pts.iter().any(|p| p.1 == 50.0), "the spike must be drawn");
    }
}
