//! Strip-chart data: min/max decimation so a spike narrower than a cell still shows.

use tvc_core::telemetry::{Ring, Sample};

/// A bucket being filled: its index, its minimum and its maximum as (t, value).
type Bucket = (usize, (f64, f64), (f64, f64));

/// Reduce the samples of `field` between `t0` and `t1` to at most two points per bucket
/// (`buckets` across the chart): each bucket's minimum and maximum, in the order they
/// occurred, so the line passes through both and no excursion is lost.
pub fn decimate(ring: &Ring, field: fn(&Sample) -> f64, t0: f64, t1: f64, buckets: usize) -> Vec<(f64, f64)> {
    let buckets = buckets.max(1);
    let width = (t1 - t0) / buckets as f64;
    let mut out = Vec::with_capacity(2 * buckets);
    let mut current: Option<Bucket> = None;
    let flush = |out: &mut Vec<(f64, f64)>, b: Option<Bucket>| {
        if let Some((_, lo, hi)) = b {
            if lo.0 <= hi.0 {
                out.push(lo);
                out.push(hi);
            } else {
                out.push(hi);
                out.push(lo);
            }
        }
    };
    for s in ring.between(t0, t1) {
        let v = field(s);
        if !v.is_finite() {
            continue;
        }
        let k = (((s.t_s - t0) / width) as usize).min(buckets - 1);
        match &mut current {
            Some((b, lo, hi)) if *b == k => {
                if v < lo.1 {
                    *lo = (s.t_s, v);
                }
                if v > hi.1 {
                    *hi = (s.t_s, v);
                }
            }
            _ => {
                flush(&mut out, current.take());
                current = Some((k, (s.t_s, v), (s.t_s, v)));
            }
        }
    }
    flush(&mut out, current);
    out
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
