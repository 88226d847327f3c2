//! The identification problem: a model with its `[identify]` section and the data,
//! the simulation of the model with candidate effects, residuals, NRMSE and the
//! evidence measures (see the module doc of [`crate::identify`]; the parameter boxes
//! of the catalogue and the fits are in `fitting`).

use super::effects::Effect;
use crate::error::{Error, Result};
use crate::integrate::implicit::TrapezoidSettings;
use crate::model::identify::IdentifySpec;
use crate::signal::bundle::{nrmse_percent, Bundle};
use crate::torsional::load::LoadSpec;
use crate::torsional::sim::{simulate, Integrator, SimSettings};
use crate::torsional::TorsionalSpec;
use std::sync::atomic::{AtomicUsize, Ordering};

/// A model, its data and the windows.
pub struct Problem {
    /// The nominal model with the measured inputs as table loads.
    pub spec: TorsionalSpec,
    /// The model as read from its file (a `parameter_scale` changes its text by path
    /// and reads it again).
    pub file_spec: TorsionalSpec,
    /// The identify section.
    pub config: IdentifySpec,
    /// The data, time shifted to start at 0, uniformly sampled.
    pub data: Bundle,
    /// Measured output columns (aligned with `config.outputs`).
    pub measured: Vec<Vec<f64>>,
    /// Channel scales (standard deviation on the training window).
    pub scale: Vec<f64>,
    /// Decimated sample indices of the training and held-out windows.
    pub train: Vec<usize>,
    /// See `train`.
    pub hold: Vec<usize>,
    /// Samples the loop sees: the test window is `seen..` (the record's length without
    /// `test_fraction`).
    pub seen: usize,
    /// Sampling step [s].
    pub dt_s: f64,
    /// Integration step of every simulation [s] ([`super::step`]).
    pub step_s: f64,
    /// How `step_s` was chosen and verified.
    pub step: Option<super::step::StepCheck>,
    /// Frequencies of the inputs' own spectral lines [Hz] (a residual line there may
    /// be an error of the input path, not an excitation the model lacks).
    pub input_lines_hz: Vec<f64>,
    /// The largest measured input torque [N m] (the scale of torque parameters).
    pub input_peak_nm: f64,
    /// Samples a training simulation runs (to the last training index).
    pub(super) train_len: usize,
    /// Frequencies an added mode is searched in [Hz]: half the nominal model's lowest
    /// natural frequency to twice its highest, at most a fifth of the sampling rate.
    pub(super) mode_band_hz: (f64, f64),
    /// [`Problem::energy_damping_estimate`] of every inertia that has one (a function
    /// of the data alone, computed once).
    pub(super) damping_estimates: std::collections::BTreeMap<String, f64>,
    pub(super) sims: AtomicUsize,
}

/// Periods of a torque ripple the training window must hold at least.
pub(super) const MIN_RIPPLE_PERIODS: f64 = 2.0;

/// Samples a data bundle must have for identify.
pub const MIN_SAMPLES: usize = 200;

impl Problem {
    /// Set up from a model (with `[identify]`) and a data bundle.
    pub fn new(spec: &TorsionalSpec, data: &Bundle) -> Result<Self> {
        let config = spec.identify.clone().ok_or_else(|| {
            Error::param(
                "identify",
                format!(
                    "model `{}` has no [identify] section naming its inputs and outputs",
                    spec.name
                ),
            )
        })?;
        if !(config.hold_out_fraction > 0.0 && config.hold_out_fraction < 0.9) {
            return Err(Error::param(
                "identify.hold_out_fraction",
                "must lie in (0, 0.9)",
            ));
        }
        if !(config.test_fraction >= 0.0 && config.test_fraction < 0.5) {
            return Err(Error::param(
                "identify.test_fraction",
                format!("{} must lie in [0, 0.5)", config.test_fraction),
            ));
        }
        if let Some(f) = config.sensor_filter_hz {
            if !(f > 0.0 && f.is_finite()) {
                return Err(Error::param(
                    "identify.sensor_filter_hz",
                    format!("must be > 0 Hz, got {f}"),
                ));
            }
        }
        if !(config.halving_tolerance > 0.0 && config.halving_tolerance.is_finite()) {
            return Err(Error::param(
                "identify.halving_tolerance",
                format!(
                    "must be > 0 (a fraction of the noise floor), got {}",
                    config.halving_tolerance
                ),
            ));
        }
        if config.outputs.is_empty() {
            return Err(Error::param("identify.outputs", "names no channel"));
        }
        // channel names against the model
        let known = |q: &str, e: &str| match q {
            // an inertia or a structure DOF (`B1_1.rz`)
            "speed" | "angle" => spec.inertia_index(e, String::new()).is_ok(),
            "torque" => {
                spec.shafts.iter().any(|s| s.name == e)
                    || spec.inertias.iter().any(|j| j.name == e)
                    || spec.frictions.iter().any(|f| f.name == e)
                    || spec.clutches.iter().any(|c| c.name == e)
                    || spec.drives.iter().any(|d| d.name() == e)
            }
            "force" => {
                spec.meshes.iter().any(|m| m.name == e)
                    || spec.structure.as_ref().is_some_and(|s| {
                        s.bearings.iter().any(|b| b.name == e)
                            || s.gear_pairs.iter().any(|g| g.name == e)
                    })
            }
            _ => true,
        };
        // an input channel is the data's (a dynamometer's `torque:dyno`): `inputs`
        // maps it to an inertia, so it need not name a model element
        let is_input = |q: &str, e: &str| {
            config
                .inputs
                .iter()
                .any(|i| i.channel == format!("{q}:{e}"))
        };
        data.check_channels(|q, e| is_input(q, e) || known(q, e))?;
        // uniform sampling from t = 0
        let t = &data.time_s;
        let n = t.len();
        if n < MIN_SAMPLES {
            return Err(Error::param(
                format!("data `{}`", data.source),
                format!(
                    "{n} samples: identify needs {MIN_SAMPLES} at least (a training window and a held-out one, each with room for the residual's spectrum)"
                ),
            ));
        }
        let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
        let uniform = (1..n).all(|i| ((t[i] - t[i - 1]) - dt).abs() < 1e-6 * dt);
        let mut data = if uniform {
            data.clone()
        } else {
            data.resample(dt)?
        };
        let t0 = data.time_s[0];
        for v in data.time_s.iter_mut() {
            *v -= t0;
        }
        let nominal = with_inputs(
            spec.clone(),
            spec,
            &config,
            &data,
            config.step_s.unwrap_or(dt),
        )?;
        let measured: Vec<Vec<f64>> = config
            .outputs
            .iter()
            .map(|c| data.column(c).map(|v| v.to_vec()))
            .collect::<Result<_>>()?;
        // the loop sees the first `seen` samples: training `..split`, held-out
        // `split..seen`; the test window `seen..` is for the report alone
        let n = data.time_s.len();
        let seen = n - (config.test_fraction * n as f64) as usize;
        if seen < MIN_SAMPLES {
            return Err(Error::param(
                "identify.test_fraction",
                format!(
                    "{} leaves {seen} of {n} samples to the loop; it needs {MIN_SAMPLES}",
                    config.test_fraction
                ),
            ));
        }
        let split = ((1.0 - config.hold_out_fraction) * seen as f64) as usize;
        let stride = |len: usize| (len / config.samples_per_channel.max(10)).max(1);
        let train: Vec<usize> = (0..split).step_by(stride(split)).collect();
        let hold: Vec<usize> = (split..seen).step_by(stride(seen - split)).collect();
        let scale = measured
            .iter()
            .zip(&config.outputs)
            .map(|(m, name)| {
                let w = &m[..split];
                let mean = w.iter().sum::<f64>() / w.len() as f64;
                let sd =
                    (w.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / w.len() as f64).sqrt();
                if sd > 0.0 {
                    Ok(sd)
                } else {
                    Err(Error::param(
                        format!("channel `{name}`"),
                        "is constant on the training window: nothing to match",
                    ))
                }
            })
            .collect::<Result<Vec<f64>>>()?;
        // the inputs' lines: peaks far above their spectrum's median
        let mut input_lines_hz = Vec::new();
        for inp in &config.inputs {
            let x = &data.column(&inp.channel)?[..split];
            let (f, a) = crate::signal::spectrum::amplitude_spectrum(x, dt);
            if f.len() > 4 {
                let mut sorted = a.clone();
                sorted.sort_by(f64::total_cmp);
                let median = sorted[sorted.len() / 2].max(1e-300);
                for (fp, ap) in crate::signal::spectrum::peaks(&f, &a, 20, 0.0, 3.0 * f[1]) {
                    if ap > 30.0 * median {
                        input_lines_hz.push(fp);
                    }
                }
            }
        }
        let input_peak_nm = nominal
            .loads
            .iter()
            .filter_map(|l| match l {
                LoadSpec::Table { torque_nm, .. } => {
                    Some(torque_nm.iter().fold(0.0f64, |m, v| m.max(v.abs())))
                }
                _ => None,
            })
            .fold(0.0f64, f64::max)
            .max(1e-6);
        let train_len = train.last().copied().unwrap_or(1) + 1;
        let f_top = 0.2 / dt;
        let mode_band_hz = crate::torsional::TorsionalModel::new(&nominal)
            .and_then(|m| m.modes())
            .ok()
            .and_then(|(f, _)| {
                let elastic: Vec<f64> = f.into_iter().filter(|v| *v > 0.1).collect();
                let lo = elastic.first()?;
                let hi = elastic.last()?;
                Some(((0.5 * lo).min(0.5 * f_top), (2.0 * hi).min(f_top)))
            })
            .unwrap_or((1.0, f_top));
        let first_step_s = config.step_s.unwrap_or(dt);
        let mut pb = Problem {
            mode_band_hz,
            damping_estimates: Default::default(),
            input_lines_hz,
            input_peak_nm,
            train_len,
            spec: nominal,
            file_spec: spec.clone(),
            config,
            data,
            measured,
            scale,
            train,
            hold,
            seen,
            dt_s: dt,
            step_s: first_step_s,
            step: None,
            sims: AtomicUsize::new(0),
        };
        // the step: from the model's own natural frequencies (its file, without the
        // inputs' servos), verified by halving
        let modes_hz = crate::torsional::TorsionalModel::new(spec)
            .and_then(|m| m.modes())
            .map(|(f, _)| f)
            .unwrap_or_default();
        let check = super::step::choose(&pb, &modes_hz)?;
        pb.step_s = check.step_s;
        pb.spec = with_inputs(spec.clone(), spec, &pb.config, &pb.data, pb.step_s)?;
        pb.step = Some(check);
        pb.damping_estimates = pb
            .spec
            .inertias
            .iter()
            .filter_map(|j| Some((j.name.clone(), pb.energy_damping_estimate(&j.name)?)))
            .collect();
        Ok(pb)
    }

    /// Run every later simulation at the step `h_s` [s] (the inputs' servos tuned for
    /// it, as [`Problem::new`] does for the chosen step).
    pub(super) fn set_step(&mut self, h_s: f64) -> Result<()> {
        self.spec = with_inputs(
            self.file_spec.clone(),
            &self.file_spec,
            &self.config,
            &self.data,
            h_s,
        )?;
        self.step_s = h_s;
        if let Some(c) = self.step.as_mut() {
            c.step_s = h_s;
        }
        Ok(())
    }

    /// The model with `effects` added.
    pub fn model_with(&self, effects: &[Effect]) -> Result<TorsionalSpec> {
        super::effects::apply_all(&self.spec, &self.file_spec, effects, &|changed| {
            self.with_measured_inputs(changed)
        })
    }

    /// A model read again from its changed file, with the measured inputs added as
    /// the loop's models have them.
    fn with_measured_inputs(&self, changed: TorsionalSpec) -> Result<TorsionalSpec> {
        with_inputs(
            changed,
            &self.file_spec,
            &self.config,
            &self.data,
            self.step_s,
        )
    }

    /// The outputs of the model with `effects` whose Guyan-reduced FE bodies are
    /// reduced by Craig-Bampton with `n_modes` fixed-interface modes instead, over the
    /// whole record at the chosen step: the model's own reduction error, beside its
    /// integration error. None when the model's structure has no Guyan-reduced body
    /// built from a mesh.
    pub fn simulate_with_body_modes(
        &self,
        effects: &[Effect],
        n_modes: usize,
    ) -> Result<Option<Vec<Vec<f64>>>> {
        let Some(st) = &self.file_spec.structure else {
            return Ok(None);
        };
        let sets: Vec<(String, toml::Value)> = st
            .fe_bodies
            .iter()
            .filter(|b| b.reduced.is_none() && b.method == "guyan")
            .map(|b| {
                (
                    format!("structure.fe_bodies.{}.method", b.name),
                    toml::Value::String(format!("cb:{n_modes}")),
                )
            })
            .collect();
        if sets.is_empty() {
            return Ok(None);
        }
        let finer_file = self.file_spec.with_changes(&sets)?;
        let finer = self.with_measured_inputs(finer_file.clone())?;
        let s = super::effects::apply_all(&finer, &finer_file, effects, &|changed| {
            self.with_measured_inputs(changed)
        })?;
        Ok(Some(self.run(&s, self.data.time_s.len(), self.step_s)?))
    }

    /// The output channels of the model with `effects`, at the data's times.
    pub fn simulate(&self, effects: &[Effect]) -> Result<Vec<Vec<f64>>> {
        self.simulate_samples(effects, self.data.time_s.len())
    }

    /// The same for the first `n` samples only (the fits need the training window).
    pub(super) fn simulate_samples(&self, effects: &[Effect], n: usize) -> Result<Vec<Vec<f64>>> {
        let s = self.model_with(effects)?;
        self.run(&s, n, self.step_s)
    }

    /// The outputs of the model with `effects` over the whole record at the step `h_s`
    /// [s] instead of the chosen one (its speed inputs' servos unchanged): the
    /// model's own predictability, compared with the chosen step's run.
    pub fn simulate_at_step(&self, effects: &[Effect], h_s: f64) -> Result<Vec<Vec<f64>>> {
        let s = self.model_with(effects)?;
        self.run(&s, self.data.time_s.len(), h_s)
    }

    /// The nominal model's outputs over the whole record at the step `h_s` [s], its
    /// speed inputs' servos tuned for the step `servo_h_s` [s] (the step-halving check
    /// compares two steps on the same model).
    pub(super) fn simulate_nominal_at(&self, h_s: f64, servo_h_s: f64) -> Result<Vec<Vec<f64>>> {
        let s = with_inputs(
            self.file_spec.clone(),
            &self.file_spec,
            &self.config,
            &self.data,
            servo_h_s,
        )?;
        self.run(&s, self.data.time_s.len(), h_s)
    }

    /// The outputs of the model `s` at the first `n` data times, integrated at `h_s`
    /// (and passed through the sensors' low-pass, `identify.sensor_filter_hz`, run at
    /// the integration step `dt / m` on the outputs held over each step: the exact
    /// discretisation `y_k = y_(k-1) + (1 - exp(-h / tau)) (x_k - y_(k-1))`).
    fn run(&self, s: &TorsionalSpec, n: usize, h_s: f64) -> Result<Vec<Vec<f64>>> {
        let duration = self.data.time_s[n - 1];
        let m = match self.config.sensor_filter_hz {
            Some(_) => ((self.dt_s / h_s).round() as usize).max(1),
            None => 1,
        };
        let mut set = SimSettings::dopri(duration, self.dt_s / m as f64, 1e-8);
        set.integrator = Integrator::Trapezoid(TrapezoidSettings {
            h_s,
            ..TrapezoidSettings::default()
        });
        self.sims.fetch_add(1, Ordering::Relaxed);
        let r = simulate(s, &set)?;
        let alpha = self.config.sensor_filter_hz.map(|f| {
            let tau = 1.0 / (std::f64::consts::TAU * f);
            1.0 - (-(self.dt_s / m as f64) / tau).exp()
        });
        self.config
            .outputs
            .iter()
            .map(|c| {
                let col = r.column(c)?;
                let at = |k: usize| col[k.min(col.len() - 1)];
                Ok(match alpha {
                    None => (0..n).map(at).collect(),
                    Some(a) => {
                        let mut y = at(0);
                        let mut out = Vec::with_capacity(n);
                        for k in 0..n * m - (m - 1) {
                            y += a * (at(k) - y);
                            if k % m == 0 {
                                out.push(y);
                            }
                        }
                        out
                    }
                })
            })
            .collect()
    }

    /// Scaled residuals `(model - measured) / scale` at the indices `idx`.
    pub fn residuals(&self, sim: &[Vec<f64>], idx: &[usize]) -> Vec<f64> {
        let mut out = Vec::with_capacity(idx.len() * sim.len());
        for (c, col) in sim.iter().enumerate() {
            for &i in idx {
                out.push((col[i] - self.measured[c][i]) / self.scale[c]);
            }
        }
        out
    }

    /// The held-out squared error (scaled, as [`Problem::residuals`]) of the outputs
    /// `sim` rescaled per channel, `a_c y_c + b_c`, with `a_c`, `b_c` the least-squares
    /// fit of the measured channel on the training window: the control an added effect
    /// must beat (see the module doc of [`crate::identify`], step 4).
    pub fn rescaled_holdout_ssr(&self, sim: &[Vec<f64>]) -> f64 {
        let mut total = 0.0;
        for (c, y) in sim.iter().enumerate() {
            let d = &self.measured[c];
            let n = self.train.len() as f64;
            let (my, md) = self
                .train
                .iter()
                .fold((0.0, 0.0), |(a, b), &i| (a + y[i] / n, b + d[i] / n));
            let (syy, syd) = self.train.iter().fold((0.0, 0.0), |(a, b), &i| {
                (a + (y[i] - my).powi(2), b + (y[i] - my) * (d[i] - md))
            });
            let a = if syy > 0.0 { syd / syy } else { 0.0 };
            let b = md - a * my;
            total += self
                .hold
                .iter()
                .map(|&i| ((a * y[i] + b - d[i]) / self.scale[c]).powi(2))
                .sum::<f64>();
        }
        total
    }

    /// The effective number of independent residuals of `sim` on the training window:
    /// `sum_c n (1 - rho_c) / (1 + rho_c)`, with `rho_c` the lag-1 autocorrelation of
    /// channel `c`'s residual at the training indices (clamped to [0, 0.999]) and `n`
    /// their count (the variance-inflation factor of an AR(1) residual's mean). White
    /// residuals count fully; a residual that is still a smooth, structured signal
    /// counts as few samples, so an information criterion on it does not take a
    /// structured misfit for thousands of independent observations.
    pub fn effective_samples(&self, sim: &[Vec<f64>]) -> f64 {
        let n = self.train.len();
        (0..sim.len())
            .map(|c| {
                let r: Vec<f64> = self
                    .train
                    .iter()
                    .map(|&i| sim[c][i] - self.measured[c][i])
                    .collect();
                let m = r.iter().sum::<f64>() / n as f64;
                let var: f64 = r.iter().map(|v| (v - m).powi(2)).sum();
                let cov: f64 = r.windows(2).map(|w| (w[0] - m) * (w[1] - m)).sum();
                let rho = if var > 0.0 {
                    (cov / var).clamp(0.0, 0.999)
                } else {
                    0.0
                };
                n as f64 * (1.0 - rho) / (1.0 + rho)
            })
            .sum()
    }

    /// Samples of the training simulations (to the last training index).
    pub(super) fn train_len(&self) -> usize {
        self.train_len
    }

    /// Simulations run so far.
    pub fn simulations(&self) -> usize {
        self.sims.load(Ordering::Relaxed)
    }

    /// NRMSE per channel over the samples `from..to`.
    pub(super) fn nrmse(
        &self,
        sim: &[Vec<f64>],
        from: usize,
        to: usize,
    ) -> std::collections::BTreeMap<String, f64> {
        self.config
            .outputs
            .iter()
            .enumerate()
            .map(|(c, name)| {
                (
                    name.clone(),
                    nrmse_percent(&sim[c][from..to], &self.measured[c][from..to]),
                )
            })
            .collect()
    }

    /// Seed 000's energy balance (Eqs. 2-7, in the mean-power form of
    /// [`crate::torsional::equivalent_damping::mean_power_damping`]) for a viscous loss
    /// to ground at the inertia `location`: with its speed `w` and every torque `T_k`
    /// on it measured (the shafts' `torque:` channels, torque inputs), over the
    /// training window of length `T`,
    ///
    /// `c = (mean(sum_k s_k T_k w) - J (w(T)^2 - w(0)^2) / (2 T)) / mean(w^2) - c_0`
    /// [N m s/rad],
    ///
    /// `s_k` the torque's sign on the inertia (`+1` at a shaft's second end, `-r` at
    /// its first, `+1` for an input) and `c_0` the model's own damping there. None
    /// where a torque on it is not measured (a mesh, friction, clutch, drive or speed
    /// input acts on it, or a shaft torque is missing) or the balance is not positive.
    pub fn energy_damping_estimate(&self, location: &str) -> Option<f64> {
        let s = &self.spec;
        let j = s.inertias.iter().find(|j| j.name == location)?;
        let busy = s
            .meshes
            .iter()
            .any(|m| m.driver == location || m.driven == location)
            || s.frictions
                .iter()
                .any(|f| f.inertia == location || f.other.as_deref() == Some(location))
            || s.clutches
                .iter()
                .any(|c| c.between.iter().any(|b| b == location))
            || s.drives.iter().any(|d| d.inertia() == location)
            || s.loads
                .iter()
                .any(|l| !matches!(l, LoadSpec::Table { .. }) && l.inertia() == location);
        if busy {
            return None;
        }
        let n = self.hold.first().copied()?;
        let w = self.data.column(&format!("speed:{location}")).ok()?;
        let mut torques: Vec<(&[f64], f64)> = Vec::new();
        for sh in &s.shafts {
            let sign = if sh.between[1] == location {
                1.0
            } else if sh.between[0] == location {
                -sh.ratio
            } else {
                continue;
            };
            torques.push((self.data.column(&format!("torque:{}", sh.name)).ok()?, sign));
        }
        for inp in self.config.inputs.iter().filter(|i| i.inertia == location) {
            torques.push((self.data.column(&inp.channel).ok()?, inp.scale));
        }
        let power: f64 = (0..n)
            .map(|k| torques.iter().map(|(t, sg)| sg * t[k]).sum::<f64>() * w[k])
            .sum::<f64>()
            / n as f64;
        let duration = self.data.time_s[n - 1] - self.data.time_s[0];
        let stored =
            0.5 * j.inertia_kg_m2 * (w[n - 1].powi(2) - w[0].powi(2)) / duration.max(1e-300);
        let w2 = (0..n).map(|k| w[k] * w[k]).sum::<f64>() / n as f64;
        let c = (power - stored) / w2.max(1e-300) - j.damping_nm_s_per_rad;
        (c > 0.0 && c.is_finite()).then_some(c)
    }
}

/// Teeth of the gear `name` of a mesh that gives `driver_teeth`, if any.
pub(super) fn gear_teeth(spec: &TorsionalSpec, name: &str) -> Option<f64> {
    spec.meshes.iter().find_map(|m| m.teeth_of(name))
}

pub(super) fn ssr(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// `model` with the measured inputs of `config` from `data`: torque channels as table
/// loads, speed channels as servo drives (their stiffness from the nominal model
/// `spec`, so that a changed parameter does not change the servo, and the integration
/// step `h_s` [s], which sets their default servo frequency).
fn with_inputs(
    mut model: TorsionalSpec,
    spec: &TorsionalSpec,
    config: &IdentifySpec,
    data: &Bundle,
    h_s: f64,
) -> Result<TorsionalSpec> {
    model.identify = None;
    let nominal = &mut model;
    for inp in &config.inputs {
        let col = data.column(&inp.channel)?;
        if !spec.inertias.iter().any(|j| j.name == inp.inertia) {
            return Err(Error::param(
                format!("identify.inputs `{}`", inp.channel),
                format!("no inertia `{}` in the model", inp.inertia),
            ));
        }
        let values: Vec<f64> = col.iter().map(|v| v * inp.scale).collect();
        if inp.channel.starts_with("speed:") {
            let f = inp.servo_hz.unwrap_or(1.0 / (std::f64::consts::PI * h_s));
            if !(f > 0.0 && f.is_finite()) {
                return Err(Error::param(
                    format!("identify.inputs `{}`.servo_hz", inp.channel),
                    format!("must be > 0, got {f}"),
                ));
            }
            let j = spec.inertias[spec.inertia_index(&inp.inertia, String::new())?].inertia_kg_m2;
            // the servo must also dominate the elements at the inertia (a light
            // inertia between stiff shafts would not follow a servo tuned on its
            // own inertia): 100 times their stiffness at least, so that it follows
            // the measured speed's angle within about 1 %
            let at = &inp.inertia;
            let k_shafts: f64 = spec
                .shafts
                .iter()
                .map(|sh| {
                    if &sh.between[0] == at {
                        sh.stiffness_nm_per_rad * sh.ratio * sh.ratio
                    } else if &sh.between[1] == at {
                        sh.stiffness_nm_per_rad
                    } else {
                        0.0
                    }
                })
                .sum::<f64>()
                + spec
                    .meshes
                    .iter()
                    .map(|m| {
                        if &m.driver == at {
                            m.stiffness_n_per_m * m.driver_base_radius_m.powi(2)
                        } else if &m.driven == at {
                            m.stiffness_n_per_m * m.driven_base_radius_m.powi(2)
                        } else {
                            0.0
                        }
                    })
                    .sum::<f64>();
            let k = (j * (std::f64::consts::TAU * f).powi(2)).max(100.0 * k_shafts);
            nominal
                .drives
                .push(crate::torsional::drive::DriveSpec::SpeedTable {
                    name: format!("input_{}", inp.inertia),
                    inertia: inp.inertia.clone(),
                    time_s: data.time_s.clone(),
                    speed_rad_s: values,
                    stiffness_nm_per_rad: k,
                    damping_nm_s_per_rad: 2.0 * (k * j).sqrt(),
                });
        } else if inp.channel.starts_with("torque:") {
            nominal.loads.push(LoadSpec::Table {
                inertia: inp.inertia.clone(),
                time_s: data.time_s.clone(),
                torque_nm: values,
            });
        } else {
            return Err(Error::param(
                format!("identify.inputs `{}`", inp.channel),
                "an input is a `torque:` or a `speed:` channel",
            ));
        }
    }
    Ok(model)
}
