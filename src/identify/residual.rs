//! Residual analysis: per-channel NRMSE, residual spectra with their peaks tested
//! against the model's kinematics, and time-domain signatures.
//!
//! A peak of a residual spectrum is labelled, in this order, as
//! - `natural frequency` if within the tolerance of one of the model's natural
//!   frequencies (all clutch states as given),
//! - `order k of <inertia>` if within it of `k` times an inertia's mean rotation
//!   frequency `|mean omega| / 2 pi` (k = 1..4),
//! - `mesh order k of <mesh>` (and `sideband`, +- one rotation frequency of the driver)
//!   if the mesh has `driver_teeth`,
//! - else `fixed line`: a line that no kinematic source of the model explains, the
//!   signature of an external excitation (a drive's torque ripple) or of a
//!   structural mode the model lacks.
//!
//! The tolerance is two frequency bins `2 / T` (Hann main lobe) or 2 % of the
//! frequency, whichever is larger. With rotation speeds that sweep, an order smears
//! over the band the speed covers; the mean speed labels its centre only.

use crate::signal::spectrum::{amplitude_spectrum, peaks};
use crate::torsional::TorsionalSpec;
use serde::Serialize;

/// A labelled peak of a residual spectrum.
#[derive(Debug, Clone, Serialize)]
pub struct ResidualLine {
    /// Channel.
    pub channel: String,
    /// [Hz].
    pub frequency_hz: f64,
    /// Amplitude (channel units).
    pub amplitude: f64,
    /// Its ratio to the median amplitude of the spectrum (how far above the floor).
    pub prominence: f64,
    /// What the model's kinematics say it is.
    pub label: String,
}

/// Time-domain signatures of one channel's residual.
#[derive(Debug, Clone, Serialize)]
pub struct Signature {
    /// Channel.
    pub channel: String,
    /// rms of the residual where `|measured|` is above its median, over rms where
    /// below (amplitude dependence: about 1 for an additive error; far from 1 for
    /// a level-dependent one such as a stiffness error or friction).
    pub amplitude_dependence: f64,
    /// Mean delay of the measured zero crossings behind the model's [s] (speed
    /// channels; a dead time at reversals from backlash or sticking), if any.
    pub reversal_delay_s: Option<f64>,
    /// Lag-1 autocorrelation of the residual (about 0 for white noise; near 1 for a
    /// structured, slowly varying error).
    pub autocorrelation: f64,
}

/// The model's natural frequencies and mean rotation frequencies for labelling.
pub struct Kinematics {
    /// [Hz].
    pub natural_hz: Vec<f64>,
    /// `(inertia, mean rotation frequency [Hz])`.
    pub rotation_hz: Vec<(String, f64)>,
    /// `(mesh, driver teeth, driver rotation frequency [Hz])`.
    pub meshes: Vec<(String, u32, f64)>,
}

impl Kinematics {
    /// From a model and the mean speeds of its inertias (`speed:<inertia>` columns of
    /// a simulation).
    pub fn new(spec: &TorsionalSpec, mean_speed: &dyn Fn(&str) -> Option<f64>) -> Self {
        let natural_hz = crate::torsional::TorsionalModel::new(spec)
            .and_then(|m| m.modes())
            .map(|(f, _)| f.into_iter().filter(|f| *f > 0.5).collect())
            .unwrap_or_default();
        let rotation_hz: Vec<(String, f64)> = spec
            .inertias
            .iter()
            .filter_map(|j| {
                mean_speed(&j.name).map(|w| (j.name.clone(), w.abs() / std::f64::consts::TAU))
            })
            .collect();
        let meshes = spec
            .meshes
            .iter()
            .filter_map(|m| {
                let z = m.driver_teeth?;
                let f = rotation_hz.iter().find(|(n, _)| n == &m.driver)?.1;
                Some((m.name.clone(), z, f))
            })
            .collect();
        Kinematics {
            natural_hz,
            rotation_hz,
            meshes,
        }
    }

    /// The label of a line at `f` [Hz] with tolerance `tol` [Hz].
    pub fn label(&self, f: f64, tol: f64) -> String {
        if let Some(n) = self.natural_hz.iter().find(|n| (*n - f).abs() <= tol) {
            return format!("natural frequency {n:.2} Hz");
        }
        for (name, fr) in &self.rotation_hz {
            if *fr > tol {
                for k in 1..=4 {
                    if (k as f64 * fr - f).abs() <= tol {
                        return format!("order {k} of {name} ({fr:.3} Hz)");
                    }
                }
            }
        }
        for (name, z, fr) in &self.meshes {
            for k in 1..=3 {
                let fm = k as f64 * *z as f64 * fr;
                if (fm - f).abs() <= tol {
                    return format!("mesh order {k} of {name} ({fm:.2} Hz)");
                }
                if (fm - fr - f).abs() <= tol || (fm + fr - f).abs() <= tol {
                    return format!("sideband of mesh order {k} of {name}");
                }
            }
        }
        "fixed line".into()
    }
}

/// The `count` largest peaks of the residual spectrum of each channel above
/// `min_hz`, labelled.
pub fn residual_lines(
    channels: &[String],
    residuals: &[Vec<f64>],
    dt_s: f64,
    kin: &Kinematics,
    count: usize,
    min_hz: f64,
) -> Vec<ResidualLine> {
    let mut out = Vec::new();
    for (ch, r) in channels.iter().zip(residuals) {
        let (f, a) = amplitude_spectrum(r, dt_s);
        if f.len() < 4 {
            continue;
        }
        let mut sorted = a.clone();
        sorted.sort_by(f64::total_cmp);
        let median = sorted[sorted.len() / 2].max(1e-300);
        let df = f[1] - f[0];
        for (fp, ap) in peaks(&f, &a, count, min_hz, 3.0 * df) {
            let tol = (2.0 * df).max(0.02 * fp);
            out.push(ResidualLine {
                channel: ch.clone(),
                frequency_hz: fp,
                amplitude: ap,
                prominence: ap / median,
                label: kin.label(fp, tol),
            });
        }
    }
    out
}

/// Time-domain signatures of `residual = model - measured` of a channel.
pub fn signature(channel: &str, time_s: &[f64], model: &[f64], measured: &[f64]) -> Signature {
    let n = measured.len();
    let r: Vec<f64> = (0..n).map(|i| model[i] - measured[i]).collect();
    let mut mags: Vec<f64> = measured.iter().map(|v| v.abs()).collect();
    mags.sort_by(f64::total_cmp);
    let med = mags[n / 2];
    let (mut hi, mut nh, mut lo, mut nl) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for i in 0..n {
        if measured[i].abs() > med {
            hi += r[i] * r[i];
            nh += 1.0;
        } else {
            lo += r[i] * r[i];
            nl += 1.0;
        }
    }
    let amplitude_dependence = ((hi / nh.max(1.0)) / (lo / nl.max(1.0)).max(1e-300)).sqrt();
    let mean = r.iter().sum::<f64>() / n as f64;
    let var: f64 = r.iter().map(|v| (v - mean).powi(2)).sum();
    let cov: f64 = (1..n).map(|i| (r[i] - mean) * (r[i - 1] - mean)).sum();
    let autocorrelation = if var > 0.0 { cov / var } else { 0.0 };
    let reversal_delay_s = if channel.starts_with("speed:") {
        let crossings = |x: &[f64]| -> Vec<f64> {
            (1..x.len())
                .filter(|&i| x[i - 1] != 0.0 && x[i - 1].signum() != x[i].signum())
                .map(|i| {
                    let w = x[i - 1] / (x[i - 1] - x[i]);
                    time_s[i - 1] + w * (time_s[i] - time_s[i - 1])
                })
                .collect()
        };
        let (cm, cd) = (crossings(model), crossings(measured));
        let lags: Vec<f64> = cd
            .iter()
            .filter_map(|t| {
                cm.iter()
                    .map(|u| t - u)
                    .min_by(|a, b| a.abs().total_cmp(&b.abs()))
            })
            .collect();
        (!lags.is_empty()).then(|| lags.iter().sum::<f64>() / lags.len() as f64)
    } else {
        None
    };
    Signature {
        channel: channel.to_string(),
        amplitude_dependence,
        reversal_delay_s,
        autocorrelation,
    }
}
