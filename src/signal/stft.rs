//! Short-time Fourier transform (Hann window) with rustfft.

use rustfft::{num_complex::Complex, FftPlanner};

/// Spectrogram: `amplitude[frame][bin]` (single-sided amplitude of the windowed
/// segment, window-gain corrected, same unit as the signal).
#[derive(Debug, Clone)]
pub struct Spectrogram {
    /// Frame centre times [s].
    pub times_s: Vec<f64>,
    /// Bin frequencies [Hz].
    pub freqs_hz: Vec<f64>,
    /// Amplitudes.
    pub amplitude: Vec<Vec<f64>>,
}

/// STFT of `x` sampled at `dt_s` with window `nwin` (power of two is fastest) and hop `hop`.
/// The mean of each segment is removed before windowing.
pub fn stft(x: &[f64], dt_s: f64, nwin: usize, hop: usize) -> Spectrogram {
    let mut planner = FftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(nwin);
    let win: Vec<f64> = (0..nwin)
        .map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / nwin as f64).cos())
        .collect();
    let gain: f64 = win.iter().sum::<f64>() / 2.0;
    let nb = nwin / 2 + 1;
    let freqs_hz = (0..nb).map(|k| k as f64 / (nwin as f64 * dt_s)).collect();
    let mut times_s = Vec::new();
    let mut amplitude = Vec::new();
    let mut buf = vec![Complex::new(0.0, 0.0); nwin];
    let mut start = 0;
    while start + nwin <= x.len() {
        let seg = &x[start..start + nwin];
        let mean = seg.iter().sum::<f64>() / nwin as f64;
        for i in 0..nwin {
            buf[i] = Complex::new((seg[i] - mean) * win[i], 0.0);
        }
        fft.process(&mut buf);
        amplitude.push((0..nb).map(|k| buf[k].norm() / gain).collect());
        times_s.push((start as f64 + nwin as f64 / 2.0) * dt_s);
        start += hop;
    }
    Spectrogram {
        times_s,
        freqs_hz,
        amplitude,
    }
}
