//! Single-sided amplitude spectra (rustfft) and their peaks.
//!
//! `amplitude_spectrum(x, dt)`: the mean removed, a Hann window `w`, then
//! `A_k = 2 |X_k| / sum w` so that a sine of amplitude `a` on a bin shows `a`
//! (the window's coherent gain divided out); frequencies `k / (N dt)` [Hz].

use rustfft::{num_complex::Complex, FftPlanner};

/// Frequencies [Hz] and amplitudes (unit of `x`) of `x` sampled every `dt_s`.
pub fn amplitude_spectrum(x: &[f64], dt_s: f64) -> (Vec<f64>, Vec<f64>) {
    let n = x.len();
    if n < 2 {
        return (vec![], vec![]);
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let w: Vec<f64> = (0..n)
        .map(|i| 0.5 - 0.5 * (std::f64::consts::TAU * i as f64 / n as f64).cos())
        .collect();
    let gain: f64 = w.iter().sum();
    let mut buf: Vec<Complex<f64>> = x
        .iter()
        .zip(&w)
        .map(|(v, w)| Complex::new((v - mean) * w, 0.0))
        .collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    let half = n / 2 + 1;
    let f = (0..half).map(|k| k as f64 / (n as f64 * dt_s)).collect();
    let a = (0..half).map(|k| 2.0 * buf[k].norm() / gain).collect();
    (f, a)
}

/// The `count` largest local maxima of `a` above `min_hz`, at least
/// `separation_hz` apart, as `(frequency [Hz], amplitude)`, largest first.
pub fn peaks(
    f: &[f64],
    a: &[f64],
    count: usize,
    min_hz: f64,
    separation_hz: f64,
) -> Vec<(f64, f64)> {
    let mut cand: Vec<(f64, f64)> = (1..a.len().saturating_sub(1))
        .filter(|&k| f[k] >= min_hz && a[k] >= a[k - 1] && a[k] > a[k + 1])
        .map(|k| (f[k], a[k]))
        .collect();
    cand.sort_by(|x, y| y.1.total_cmp(&x.1));
    let mut out: Vec<(f64, f64)> = Vec::new();
    for c in cand {
        if out.iter().all(|o| (o.0 - c.0).abs() >= separation_hz) {
            out.push(c);
            if out.len() == count {
                break;
            }
        }
    }
    out
}

/// The largest amplitude within `+-half_width_hz` of `f0_hz`.
pub fn amplitude_near(f: &[f64], a: &[f64], f0_hz: f64, half_width_hz: f64) -> f64 {
    f.iter()
        .zip(a)
        .filter(|(fk, _)| (**fk - f0_hz).abs() <= half_width_hz)
        .map(|(_, ak)| *ak)
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sine_on_a_bin_shows_its_amplitude() {
        // 2 s at 1 kHz: bins every 0.5 Hz; 30 Hz and 48.5 Hz lie on bins
        let dt = 1e-3;
        let x: Vec<f64> = (0..2000)
            .map(|i| {
                let t = i as f64 * dt;
                5.0 + 3.0 * (std::f64::consts::TAU * 30.0 * t).sin()
                    + 0.5 * (std::f64::consts::TAU * 48.5 * t + 1.0).sin()
            })
            .collect();
        let (f, a) = amplitude_spectrum(&x, dt);
        let p = peaks(&f, &a, 2, 1.0, 2.0);
        assert!(
            (p[0].0 - 30.0).abs() < 1e-9 && (p[0].1 - 3.0).abs() < 1e-9,
            "{p:?}"
        );
        assert!(
            (p[1].0 - 48.5).abs() < 1e-9 && (p[1].1 - 0.5).abs() < 1e-9,
            "{p:?}"
        );
        assert!(a[0] < 1e-9, "mean removed");
    }
}
