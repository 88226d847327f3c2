//! Synthetic "measured" data from the project's high-fidelity path, for testing the
//! closed loop on data with an effect the nominal model lacks.
//!
//! The true model (the nominal one with an effect switched on) is driven by the given
//! input samples and integrated by adaptive Dormand-Prince at a tight tolerance
//! (identify itself uses the trapezoidal rule at its own verified step, so the
//! integrators differ), sampled `oversample` times finer than the data. Each output passes a
//! first-order low-pass sensor filter (`tau = 1 / (2 pi filter_hz)`, discretised
//! exactly for piecewise-constant input), is decimated to the data step, and gets
//! Gaussian noise of `noise_fraction` times the channel's standard deviation
//! (seeded). Inputs are recorded as given (noise-free: an output-error setting).

use crate::error::{Error, Result};
use crate::signal::bundle::Bundle;
use crate::torsional::load::LoadSpec;
use crate::torsional::sim::{simulate, SimSettings};
use crate::torsional::TorsionalSpec;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

/// How the data are made.
#[derive(Debug, Clone, Copy)]
pub struct SyntheticSettings {
    /// Data sampling step [s].
    pub dt_s: f64,
    /// Simulation output this many times finer (the sensor filter runs there).
    pub oversample: usize,
    /// Sensor bandwidth [Hz].
    pub filter_hz: f64,
    /// Noise sd over the channel's sd [-].
    pub noise_fraction: f64,
    /// Noise seed.
    pub seed: u64,
    /// Dormand-Prince relative tolerance.
    pub rtol: f64,
}

impl Default for SyntheticSettings {
    fn default() -> Self {
        SyntheticSettings {
            dt_s: 2e-4,
            oversample: 4,
            filter_hz: 1000.0,
            noise_fraction: 0.01,
            seed: 1,
            rtol: 1e-9,
        }
    }
}

/// Data of `truth` (which has an `[identify]` section) driven by `inputs` (one sample
/// vector per `identify.inputs` entry, at `k dt_s`), its outputs as the section names.
pub fn synthesize(
    truth: &TorsionalSpec,
    inputs: &[Vec<f64>],
    settings: &SyntheticSettings,
) -> Result<Bundle> {
    let id = truth
        .identify
        .as_ref()
        .ok_or_else(|| Error::param("synthesize", "the model has no [identify] section"))?;
    if inputs.len() != id.inputs.len() || inputs.is_empty() {
        return Err(Error::param(
            "synthesize",
            format!(
                "{} input signals for {} inputs",
                inputs.len(),
                id.inputs.len()
            ),
        ));
    }
    let n = inputs[0].len();
    if n < 4 || inputs.iter().any(|x| x.len() != n) {
        return Err(Error::param(
            "synthesize",
            "inputs of unequal or too short length",
        ));
    }
    let time_s: Vec<f64> = (0..n).map(|k| k as f64 * settings.dt_s).collect();
    let mut spec = truth.clone();
    spec.identify = None;
    for (inp, x) in id.inputs.iter().zip(inputs) {
        if !inp.channel.starts_with("torque:") {
            return Err(Error::param(
                format!("synthesize: input `{}`", inp.channel),
                "synthetic data are driven by torque inputs only",
            ));
        }
        spec.loads.push(LoadSpec::Table {
            inertia: inp.inertia.clone(),
            time_s: time_s.clone(),
            torque_nm: x.iter().map(|v| v * inp.scale).collect(),
        });
    }
    let fine = settings.dt_s / settings.oversample as f64;
    let duration = time_s[n - 1];
    let r = simulate(&spec, &SimSettings::dopri(duration, fine, settings.rtol))?;
    let mut rng = rand::rngs::StdRng::seed_from_u64(settings.seed);
    let tau = 1.0 / (std::f64::consts::TAU * settings.filter_hz);
    let alpha = 1.0 - (-fine / tau).exp();
    let mut names: Vec<String> = id.inputs.iter().map(|i| i.channel.clone()).collect();
    let mut columns: Vec<Vec<f64>> = inputs.to_vec();
    for out in &id.outputs {
        let x = r.column(out)?;
        let mut y = x[0];
        let mut filtered = Vec::with_capacity(x.len());
        for v in x {
            y += alpha * (v - y);
            filtered.push(y);
        }
        let dec: Vec<f64> = (0..n)
            .map(|k| filtered[(k * settings.oversample).min(filtered.len() - 1)])
            .collect();
        let mean = dec.iter().sum::<f64>() / n as f64;
        let sd = (dec.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
        let noise = Normal::new(0.0, (settings.noise_fraction * sd).max(1e-300))
            .map_err(|e| Error::param("noise_fraction", e.to_string()))?;
        columns.push(dec.iter().map(|v| v + noise.sample(&mut rng)).collect());
        names.push(out.clone());
    }
    Ok(Bundle {
        source: format!("synthetic data of `{}`", truth.name),
        time_s,
        names,
        columns,
    })
}

/// A multisine `mean + sum a sin(2 pi f_k t + phi_k)` with seeded random phases,
/// sampled at `k dt_s` for `n` samples: a broadband test input.
pub fn multisine(mean: f64, components: &[(f64, f64)], n: usize, dt_s: f64, seed: u64) -> Vec<f64> {
    use rand::Rng;
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let phases: Vec<f64> = components
        .iter()
        .map(|_| rng.random_range(0.0..std::f64::consts::TAU))
        .collect();
    (0..n)
        .map(|k| {
            let t = k as f64 * dt_s;
            mean + components
                .iter()
                .zip(&phases)
                .map(|((a, f), p)| a * (std::f64::consts::TAU * f * t + p).sin())
                .sum::<f64>()
        })
        .collect()
}

/// The demo inputs of `models/identify_demo.toml` for `n` samples at `dt_s`: the first
/// input (the motor torque) `1 N m` plus a multisine of eight lines from 1.3 to 71.3 Hz
/// (1.5 down to 0.2 N m, seeded phases) whose peaks reverse the mesh torque; the
/// second (the load torque) `-0.5 - 0.3 sin(2 pi 2.3 t + phi)` N m; any others zero.
pub fn demo_inputs(truth: &TorsionalSpec, n: usize, dt_s: f64) -> Result<Vec<Vec<f64>>> {
    let id = truth
        .identify
        .as_ref()
        .ok_or_else(|| Error::param("synthesize", "the model has no [identify] section"))?;
    Ok((0..id.inputs.len())
        .map(|i| match i {
            0 => multisine(
                1.0,
                &[
                    (1.5, 1.3),
                    (0.8, 3.7),
                    (0.5, 7.9),
                    (0.4, 13.1),
                    (0.3, 21.7),
                    (0.25, 33.3),
                    (0.2, 47.9),
                    (0.2, 71.3),
                ],
                n,
                dt_s,
                7,
            ),
            1 => multisine(-0.5, &[(0.3, 2.3)], n, dt_s, 8),
            _ => vec![0.0; n],
        })
        .collect())
}
