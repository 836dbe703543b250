//! The amplitude spectrum of a signal over a window: the samples detrended by their mean,
//! Hann-windowed, transformed with `realfft`, and scaled so that a sine of amplitude `A`
//! centred on a bin reads `A` in the signal's own unit (the Hann window's coherent gain is
//! one half; the one-sided spectrum doubles).

use realfft::RealFftPlanner;
use serde::Serialize;

/// A one-sided amplitude spectrum.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Spectrum {
    /// Bin frequencies, Hz (0 to Nyquist).
    pub frequency: Vec<f64>,
    /// Amplitude per bin, the signal's unit.
    pub amplitude: Vec<f64>,
    /// Frequency resolution, Hz.
    pub resolution: f64,
}

/// The strongest component of a spectrum.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Peak {
    /// Its frequency, Hz (the bin's, refined by a parabola through the bins beside it).
    pub frequency: f64,
    /// Its amplitude, the signal's unit (the bin's).
    pub amplitude: f64,
}

/// The spectrum of `values` sampled every `dt` s; `None` with fewer than 8 samples.
#[must_use]
pub fn spectrum(values: &[f64], dt: f64) -> Option<Spectrum> {
    let n = values.len();
    if n < 8 || !dt.is_finite() || dt <= 0.0 {
        return None;
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    let hann = |k: usize| 0.5 - 0.5 * (std::f64::consts::TAU * k as f64 / n as f64).cos();
    let mut input: Vec<f64> = values.iter().enumerate().map(|(k, v)| (v - mean) * hann(k)).collect();
    let gain: f64 = (0..n).map(hann).sum();
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
    let mut output = fft.make_output_vec();
    fft.process(&mut input, &mut output).ok()?;
    let resolution = 1.0 / (n as f64 * dt);
    let amplitude =
        output.iter().enumerate().map(|(k, c)| c.norm() * if k == 0 { 1.0 } else { 2.0 } / gain).collect::<Vec<f64>>();
    Some(Spectrum { frequency: (0..amplitude.len()).map(|k| k as f64 * resolution).collect(), amplitude, resolution })
}

impl Spectrum {
    /// The largest bin above DC.
    #[must_use]
    pub fn peak(&self) -> Option<Peak> {
        let (k, &a) = self.amplitude.iter().enumerate().skip(1).max_by(|x, y| x.1.total_cmp(y.1))?;
        let offset = match (self.amplitude.get(k - 1), self.amplitude.get(k + 1)) {
            (Some(&l), Some(&r)) if l + r > 0.0 => {
                let (l, c, r) = (l.max(1e-300).ln(), a.max(1e-300).ln(), r.max(1e-300).ln());
                let d = l - 2.0 * c + r;
                if d < 0.0 { 0.5 * (l - r) / d } else { 0.0 }
            }
            _ => 0.0,
        };
        Some(Peak { frequency: (k as f64 + offset) * self.resolution, amplitude: a })
    }

    /// An amplitude in decibels against 1 of the signal's unit.
    #[must_use]
    pub fn db(amplitude: f64) -> f64 {
        20.0 * amplitude.max(1e-12).log10()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sine_on_a_bin_reads_its_amplitude_and_frequency() {
        // 3 Hz, 0.8 units, on 2 s at 1 kHz: bin 6 exactly.
        let dt = 1e-3;
        let v: Vec<f64> =
            (0..2000).map(|k| 5.0 + 0.8 * (std::f64::consts::TAU * 3.0 * k as f64 * dt + 0.3).sin()).collect();
        let s = spectrum(&v, dt).expect("spectrum");
        assert!((s.resolution - 0.5).abs() < 1e-12);
        let p = s.peak().expect("peak");
        assert!((p.frequency - 3.0).abs() < 1e-9, "{p:?}");
        assert!((p.amplitude - 0.8).abs() < 1e-9, "{p:?}");
        assert!(s.amplitude[0] < 1e-9, "the mean is removed");
        assert!((Spectrum::db(10.0) - 20.0).abs() < 1e-12);
    }
}
