//! Order tracking on a spectrogram: the amplitude of the component that follows
//! a frequency track `f(t)` (for example the k-th mesh harmonic of a run-up).

use super::stft::Spectrogram;

/// For each frame, the largest amplitude within `half_width_bins` of the bin
/// nearest `f_of_t(t)`: `(t [s], f [Hz], amplitude [signal unit])`. Frames whose
/// track lies above the Nyquist frequency are skipped. When the track moves by
/// more than a bin within one window (fast run-ups, high harmonics) the energy
/// spreads over several bins and the amplitude is underestimated; compare such
/// numbers between cases analysed alike, not with an absolute amplitude.
pub fn track(
    spec: &Spectrogram,
    f_of_t: impl Fn(f64) -> f64,
    half_width_bins: usize,
) -> Vec<(f64, f64, f64)> {
    let mut out = Vec::with_capacity(spec.times_s.len());
    if spec.freqs_hz.len() < 2 {
        return out;
    }
    let df = spec.freqs_hz[1] - spec.freqs_hz[0];
    let nb = spec.freqs_hz.len();
    for (fi, &t) in spec.times_s.iter().enumerate() {
        let f = f_of_t(t);
        let k = (f / df).round() as isize;
        if k < 0 || k as usize >= nb {
            continue;
        }
        let lo = (k - half_width_bins as isize).max(0) as usize;
        let hi = ((k as usize) + half_width_bins).min(nb - 1);
        let a = spec.amplitude[fi][lo..=hi]
            .iter()
            .fold(0.0f64, |m, &v| m.max(v));
        out.push((t, f, a));
    }
    out
}

/// Peak-to-peak of `y` in `bins` equal bins of `x` (for example per speed band):
/// `(bin centre, max - min)`; empty bins are skipped.
pub fn peak_to_peak_by_bin(x: &[f64], y: &[f64], bins: usize) -> Vec<(f64, f64)> {
    if x.is_empty() || bins == 0 {
        return vec![];
    }
    let (x0, x1) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let w = ((x1 - x0) / bins as f64).max(f64::MIN_POSITIVE);
    let mut lo = vec![f64::INFINITY; bins];
    let mut hi = vec![f64::NEG_INFINITY; bins];
    for (&xi, &yi) in x.iter().zip(y) {
        let b = (((xi - x0) / w) as usize).min(bins - 1);
        lo[b] = lo[b].min(yi);
        hi[b] = hi[b].max(yi);
    }
    (0..bins)
        .filter(|&b| hi[b] >= lo[b])
        .map(|b| (x0 + (b as f64 + 0.5) * w, hi[b] - lo[b]))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::signal::stft::stft;

    /// A chirp whose amplitude is known: the tracked amplitude equals it.
    #[test]
    fn track_recovers_the_amplitude_of_a_chirp() {
        let dt = 1e-4;
        let n = 200_000;
        let (f0, f1, t_end) = (50.0, 100.0, n as f64 * dt); // sweeps < 1 bin per window
        let f = |t: f64| f0 + (f1 - f0) * t / t_end;
        let phase =
            |t: f64| 2.0 * std::f64::consts::PI * (f0 * t + 0.5 * (f1 - f0) * t * t / t_end);
        let x: Vec<f64> = (0..n).map(|i| 3.0 * phase(i as f64 * dt).sin()).collect();
        let spec = stft(&x, dt, 4096, 1024);
        let tr = track(&spec, f, 2);
        assert!(tr.len() > 100);
        // between the Hann window's scalloping bound (-1.42 dB) and the true amplitude
        for (_, _, a) in &tr[5..tr.len() - 5] {
            assert!(*a > 3.0 * 0.849 && *a < 3.0 * 1.01, "{a}");
        }
        let p = peak_to_peak_by_bin(&[0.0, 1.0, 2.0, 3.0], &[1.0, -1.0, 5.0, 2.0], 2);
        assert_eq!(p, vec![(0.75, 2.0), (2.25, 3.0)]);
    }
}
