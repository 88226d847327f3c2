//! The complete and the simplified model of a train on one scenario, side by side:
//! the cost (DOFs, wall time, Newton iterations) and the error of the simplified
//! model against the complete one in the signals both have (motor speed,
//! connecting-shaft torque, the reserved pair's mesh force) and in the natural
//! frequencies.
//!
//! Scenario: steady running at the motor's rated point, then a load torque on the
//! output side `T_L(t) = T_0 [1 + sum_i a_i sin(2 pi f_i t)] (+ s T_0 after t_step)`
//! with `T_0` the rated output torque. The defaults take the two load components that
//! seed 000 measured on a shearer test rig (9.9 Hz and 48.3 Hz) and a 40 % load step
//! (a cutting shock). Both runs start from the static deflection under `T_0` at the
//! rated speed, so there is no start-up transient to settle.

use super::simplify::{self, SimplifyOptions};
use super::{Model, Train};
use crate::error::{Error, Result};
use std::sync::Arc;
use std::time::Instant;

/// Load history and integration settings.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Time step [s].
    pub dt_s: f64,
    /// Length of the run [s].
    pub duration_s: f64,
    /// Errors are measured from this time on [s].
    pub settle_s: f64,
    /// Load harmonics `(amplitude / T_0 [-], frequency [Hz])`.
    pub load_harmonics: Vec<(f64, f64)>,
    /// Load step `(time [s], size / T_0 [-])`.
    pub load_step: Option<(f64, f64)>,
    /// Keep every n-th step in the output signals.
    pub sample_every: usize,
}

impl Default for Scenario {
    fn default() -> Self {
        Scenario {
            dt_s: 2e-5,
            duration_s: 1.0,
            settle_s: 0.1,
            load_harmonics: vec![(0.3, 9.9), (0.15, 48.3)],
            load_step: Some((0.6, 0.4)),
            sample_every: 5,
        }
    }
}

impl Scenario {
    fn validate(&self) -> Result<()> {
        let pos = |v: f64, n: &str| -> Result<()> {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(Error::param(n, format!("must be positive, got {v}")))
            }
        };
        pos(self.dt_s, "dt_s")?;
        pos(self.duration_s, "duration_s")?;
        if !(self.settle_s >= 0.0 && self.settle_s < self.duration_s) {
            return Err(Error::param("settle_s", "must be in [0, duration_s)"));
        }
        let after =
            (self.duration_s - self.settle_s) / (self.dt_s * self.sample_every.max(1) as f64);
        if after < 100.0 {
            return Err(Error::param(
                "dt_s",
                format!(
                    "{} s leaves {after:.0} output samples after the settling time ({} s of {} s): the errors need 100 at least; give a shorter step",
                    self.dt_s, self.settle_s, self.duration_s
                ),
            ));
        }
        if self.sample_every == 0 {
            return Err(Error::param("sample_every", "must be >= 1"));
        }
        for (i, &(a, f)) in self.load_harmonics.iter().enumerate() {
            if !(a.is_finite() && f.is_finite() && f >= 0.0) {
                return Err(Error::param(
                    format!("load_harmonics[{i}]"),
                    "amplitude and frequency must be finite, frequency >= 0",
                ));
            }
        }
        Ok(())
    }

    /// `T_L(t)` [N m] for a mean output torque `t0_nm`.
    pub fn load_torque_nm(&self, t0_nm: f64, t_s: f64) -> f64 {
        let mut f = 1.0;
        for &(a, hz) in &self.load_harmonics {
            f += a * (std::f64::consts::TAU * hz * t_s).sin();
        }
        if let Some((ts, s)) = self.load_step {
            if t_s >= ts {
                f += s;
            }
        }
        t0_nm * f
    }
}

/// One model's run.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// Model label.
    pub label: String,
    /// Number of DOFs.
    pub dofs: usize,
    /// Natural frequencies [Hz] (linearised, meshes at mean stiffness), rigid mode first.
    pub natural_frequencies_hz: Vec<f64>,
    /// Wall time of the integration [s].
    pub wall_s: f64,
    /// Newton iterations in all.
    pub newton_iterations: usize,
    /// Steps with some mesh in its dead zone.
    pub steps_with_contact_loss: usize,
    /// Sample times [s].
    pub t_s: Vec<f64>,
    /// Motor speed [rad/s].
    pub motor_speed_rad_s: Vec<f64>,
    /// Connecting-shaft torque [N m].
    pub connecting_torque_nm: Vec<f64>,
    /// Mesh forces [N], one signal per mesh of the model.
    pub mesh_force_n: Vec<Vec<f64>>,
}

/// Error of one signal of the simplified model against the complete one, over the
/// samples after `settle_s`.
#[derive(Debug, Clone, Copy)]
pub struct SignalError {
    /// `(mean_s - mean_c) / |mean_c|` [-].
    pub mean: f64,
    /// `rms(s - c) / rms(c - mean_c)`: the error relative to the complete model's
    /// dynamic part [-].
    pub dynamic_rms: f64,
    /// `(max_s - max_c) / |max_c|` [-].
    pub peak: f64,
    /// `(p2p_s - p2p_c) / p2p_c`, peak-to-peak [-].
    pub peak_to_peak: f64,
}

/// One simplified model against the complete one.
#[derive(Debug, Clone)]
pub struct Variant {
    /// The options it was built with.
    pub options: SimplifyOptions,
    /// Name of the reserved mesh.
    pub reserved_mesh: String,
    /// Index of the reserved mesh in the complete model.
    pub reserved_index: usize,
    /// Its run.
    pub result: RunResult,
    /// Connecting-shaft torque error.
    pub connecting_torque: SignalError,
    /// Reserved-mesh force error.
    pub mesh_force: SignalError,
    /// Motor-speed error.
    pub motor_speed: SignalError,
    /// Content of the reserved mesh force at every mesh frequency of the train, from
    /// `settle_s` to the load step: `(mesh, frequency [Hz], amplitude complete [N],
    /// amplitude simplified [N])`.
    pub mesh_harmonics: Vec<(String, f64, f64, f64)>,
}

/// The comparison: the complete model and one or more simplified ones.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// Complete model.
    pub complete: RunResult,
    /// Simplified models.
    pub variants: Vec<Variant>,
    /// Index of the first sample after `settle_s`.
    pub first_sample: usize,
}

/// Amplitude [same unit as `x`] of the component of `x(t)` at `f_hz`: Hann-windowed
/// single-bin DFT, `2 |sum w x e^{-i w t}| / sum w`.
pub fn amplitude_at(t: &[f64], x: &[f64], f_hz: f64) -> f64 {
    let n = x.len();
    if n < 2 {
        return 0.0;
    }
    let w = std::f64::consts::TAU * f_hz;
    let (mut re, mut im, mut ws) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let h = 0.5 - 0.5 * (std::f64::consts::TAU * i as f64 / (n - 1) as f64).cos();
        re += h * x[i] * (w * t[i]).cos();
        im -= h * x[i] * (w * t[i]).sin();
        ws += h;
    }
    2.0 * (re * re + im * im).sqrt() / ws
}

fn signal_error(c: &[f64], s: &[f64]) -> SignalError {
    let n = c.len() as f64;
    let mean = |x: &[f64]| x.iter().sum::<f64>() / n;
    let (mc, ms) = (mean(c), mean(s));
    let rms_d = (c.iter().zip(s).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / n).sqrt();
    let rms_c = (c.iter().map(|a| (a - mc).powi(2)).sum::<f64>() / n).sqrt();
    let max = |x: &[f64]| x.iter().cloned().fold(f64::MIN, f64::max);
    let min = |x: &[f64]| x.iter().cloned().fold(f64::MAX, f64::min);
    SignalError {
        mean: (ms - mc) / mc.abs(),
        dynamic_rms: rms_d / rms_c,
        peak: (max(s) - max(c)) / max(c).abs(),
        peak_to_peak: ((max(s) - min(s)) - (max(c) - min(c))) / (max(c) - min(c)),
    }
}

/// The system of `model` with the scenario's load, and its initial state: rigid
/// rotation at the rated speed (every body at its speed ratio times the motor's) on
/// the static deflection under the loads at t = 0 `(system, q0, v0)`.
pub fn initial_state(
    train: &Train,
    model: &Model,
    sc: &Scenario,
) -> Result<(super::lumped::LumpedSystem, Vec<f64>, Vec<f64>)> {
    sc.validate()?;
    let mut sys = model.system.clone();
    let t0 = train.rated_output_torque_nm();
    let sc2 = sc.clone();
    sys.loads.push(super::lumped::TimeLoad {
        dof: model.load_dof,
        f: Arc::new(move |t| -sc2.load_torque_nm(t0, t)),
    });
    let n = sys.n_dofs();
    let w = train.rated_speed_rad_s();
    let mut v0 = vec![0.0; n];
    v0[model.motor_dof] = w;
    for (b, body) in model.bodies.iter().enumerate() {
        v0[model.theta_dof(b)] = w * body.speed_ratio;
    }
    v0[model.load_dof] = w * train.shafts.last().unwrap().speed_ratio;
    // static deflection under the loads at t = 0, less the damping forces of the rigid
    // rotation (the motor line's speed term)
    let mut f = sys.external_load(0.0);
    let cv = crate::linalg::matvec(&sys.damping, &v0);
    for i in 0..n {
        f[i] -= cv[i];
    }
    let q0 = sys.static_deflection(&f, model.motor_dof)?;
    Ok((sys, q0, v0))
}

/// Run one model on the scenario.
pub fn run_model(train: &Train, model: &Model, sc: &Scenario) -> Result<RunResult> {
    let (sys, q0, v0) = initial_state(train, model, sc)?;
    let n = sys.n_dofs();
    let steps = (sc.duration_s / sc.dt_s).round() as usize;
    let cap = steps / sc.sample_every + 2;
    let mut out = RunResult {
        label: model.label.clone(),
        dofs: n,
        natural_frequencies_hz: sys.natural_frequencies_hz()?,
        wall_s: 0.0,
        newton_iterations: 0,
        steps_with_contact_loss: 0,
        t_s: Vec::with_capacity(cap),
        motor_speed_rad_s: Vec::with_capacity(cap),
        connecting_torque_nm: Vec::with_capacity(cap),
        mesh_force_n: vec![Vec::with_capacity(cap); sys.meshes.len()],
    };
    let start = Instant::now();
    let stats = sys.integrate(q0, v0, 0.0, sc.dt_s, steps, |step, s| {
        if step % sc.sample_every == 0 {
            out.t_s.push(s.t_s);
            out.motor_speed_rad_s.push(s.v[model.motor_dof]);
            out.connecting_torque_nm
                .push(model.connecting_torque_nm(train, &s.q, &s.v));
            for (o, f) in out.mesh_force_n.iter_mut().zip(&s.mesh_force_n) {
                o.push(*f);
            }
        }
    })?;
    out.wall_s = start.elapsed().as_secs_f64();
    out.newton_iterations = stats.newton_iterations;
    out.steps_with_contact_loss = stats.steps_with_contact_loss;
    Ok(out)
}

/// Build the complete model and one simplified model per entry of `variants`, run
/// them all on the scenario and compare.
pub fn compare(train: &Train, variants: &[SimplifyOptions], sc: &Scenario) -> Result<Comparison> {
    if variants.is_empty() {
        return Err(Error::param("variants", "give at least one simplification"));
    }
    let complete_model = train.complete_model()?;
    let c = run_model(train, &complete_model, sc)?;
    let first = c.t_s.iter().position(|&t| t >= sc.settle_s).unwrap_or(0);
    // steady window for the spectra: settle to the load step
    let last = match sc.load_step {
        Some((ts, _)) => c.t_s.iter().position(|&t| t >= ts).unwrap_or(c.t_s.len()),
        None => c.t_s.len(),
    };
    let e = |a: &[f64], b: &[f64]| signal_error(&a[first..], &b[first..]);
    let mut out = Vec::new();
    for opts in variants {
        let r = simplify::reserved_index(train, opts)?;
        let model = simplify::simplified_model(train, opts)?;
        let s = run_model(train, &model, sc)?;
        let fc = &c.mesh_force_n[r];
        let fs = &s.mesh_force_n[0];
        let w_mean =
            c.motor_speed_rad_s[first..last].iter().sum::<f64>() / (last - first).max(1) as f64;
        let mesh_harmonics = train
            .meshes
            .iter()
            .map(|m| {
                let f = m.teeth[0] as f64 * train.shafts[m.shafts[0]].speed_ratio * w_mean
                    / std::f64::consts::TAU;
                let tw = &c.t_s[first..last];
                (
                    m.name.clone(),
                    f,
                    amplitude_at(tw, &fc[first..last], f),
                    amplitude_at(tw, &fs[first..last], f),
                )
            })
            .collect();
        out.push(Variant {
            options: opts.clone(),
            reserved_mesh: train.meshes[r].name.clone(),
            reserved_index: r,
            connecting_torque: e(&c.connecting_torque_nm, &s.connecting_torque_nm),
            mesh_force: e(fc, fs),
            motor_speed: e(&c.motor_speed_rad_s, &s.motor_speed_rad_s),
            mesh_harmonics,
            result: s,
        });
    }
    Ok(Comparison {
        complete: c,
        variants: out,
        first_sample: first,
    })
}

impl Comparison {
    /// A plain-text table: cost, natural frequencies, signal errors and the reserved
    /// mesh force's content at every mesh frequency, one column per model.
    pub fn table(&self) -> String {
        use std::fmt::Write;
        let c = &self.complete;
        let mut o = String::new();
        for (i, v) in self.variants.iter().enumerate() {
            let _ = writeln!(o, "[{}] {}", i + 1, v.result.label);
        }
        let w = 14;
        let row = |o: &mut String, name: &str, cells: Vec<String>| {
            let _ = write!(o, "{name:<34}");
            for cell in cells {
                let _ = write!(o, " {cell:>w$}");
            }
            let _ = writeln!(o);
        };
        let mut head = vec!["complete".to_string()];
        head.extend((1..=self.variants.len()).map(|i| format!("[{i}]")));
        row(&mut o, "", head);
        let all: Vec<&RunResult> = std::iter::once(c)
            .chain(self.variants.iter().map(|v| &v.result))
            .collect();
        row(
            &mut o,
            "DOFs",
            all.iter().map(|r| r.dofs.to_string()).collect(),
        );
        row(
            &mut o,
            "integration wall time [s]",
            all.iter().map(|r| format!("{:.3}", r.wall_s)).collect(),
        );
        row(
            &mut o,
            "Newton iterations",
            all.iter()
                .map(|r| r.newton_iterations.to_string())
                .collect(),
        );
        row(
            &mut o,
            "steps with contact loss",
            all.iter()
                .map(|r| r.steps_with_contact_loss.to_string())
                .collect(),
        );
        let nf = self
            .variants
            .iter()
            .map(|v| v.result.natural_frequencies_hz.len())
            .min()
            .unwrap_or(0)
            .min(6);
        for i in 1..nf {
            let fc = c.natural_frequencies_hz[i];
            let mut cells = vec![format!("{fc:.2}")];
            cells.extend(self.variants.iter().map(|v| {
                let f = v.result.natural_frequencies_hz[i];
                format!("{f:.2} ({:+.1}%)", 100.0 * (f / fc - 1.0))
            }));
            row(&mut o, &format!("natural frequency {i} [Hz]"), cells);
        }
        let _ = writeln!(o, "errors against the complete model after settling (mean / dynamic rms / peak / peak-to-peak):");
        for (name, pick) in [
            ("connecting torque", 0usize),
            ("reserved mesh force", 1),
            ("motor speed", 2),
        ] {
            for (i, v) in self.variants.iter().enumerate() {
                let e = [v.connecting_torque, v.mesh_force, v.motor_speed][pick];
                let _ = writeln!(
                    o,
                    "  {:<24} [{}] {:>+8.2}% {:>8.2}% {:>+8.2}% {:>+8.2}%",
                    name,
                    i + 1,
                    100.0 * e.mean,
                    100.0 * e.dynamic_rms,
                    100.0 * e.peak,
                    100.0 * e.peak_to_peak
                );
            }
        }
        let _ = writeln!(
            o,
            "reserved mesh force at the mesh frequencies, steady window [N]:"
        );
        for (k, h) in self.variants[0].mesh_harmonics.iter().enumerate() {
            let mut line = format!("  {:<6} {:>8.1} Hz   complete {:>9.1}", h.0, h.1, h.2);
            for (i, v) in self.variants.iter().enumerate() {
                line.push_str(&format!("   [{}] {:>9.1}", i + 1, v.mesh_harmonics[k].3));
            }
            let _ = writeln!(o, "{line}");
        }
        o
    }

    /// Write `comparison.csv` and plots of the connecting torque and the reserved mesh
    /// force (whole run, and the last 20 ms) into `dir`; returns the files written.
    pub fn write(&self, dir: &std::path::Path) -> Result<Vec<std::path::PathBuf>> {
        use crate::io::plot_atomic;
        use crate::signal::plot::{line_plot, Series};
        std::fs::create_dir_all(dir).map_err(|e| Error::Io {
            path: dir.display().to_string(),
            source: e,
        })?;
        let c = &self.complete;
        let r = self.variants[0].reserved_index;
        let mut csv = String::from(
            "t_s,motor_speed_complete_rad_s,connecting_torque_complete_nm,mesh_force_complete_n",
        );
        for i in 1..=self.variants.len() {
            csv.push_str(&format!(
                ",motor_speed_{i}_rad_s,connecting_torque_{i}_nm,mesh_force_{i}_n"
            ));
        }
        csv.push('\n');
        for k in 0..c.t_s.len() {
            csv.push_str(&format!(
                "{:.6},{:.6},{:.3},{:.3}",
                c.t_s[k], c.motor_speed_rad_s[k], c.connecting_torque_nm[k], c.mesh_force_n[r][k]
            ));
            for v in &self.variants {
                let s = &v.result;
                csv.push_str(&format!(
                    ",{:.6},{:.3},{:.3}",
                    s.motor_speed_rad_s[k], s.connecting_torque_nm[k], s.mesh_force_n[0][k]
                ));
            }
            csv.push('\n');
        }
        let path = dir.join("comparison.csv");
        crate::io::write_atomic(&path, |w| w.write_all(csv.as_bytes()))?;
        let mut files = vec![path];
        let labels: Vec<String> = self
            .variants
            .iter()
            .enumerate()
            .map(|(i, v)| format!("[{}] {}", i + 1, v.result.label))
            .collect();
        let k = self.first_sample;
        let t_end = *c.t_s.last().unwrap();
        let z = c.t_s.iter().position(|&t| t >= t_end - 0.02).unwrap_or(0);
        let plots: [(&str, String, &str, usize, bool); 3] = [
            (
                "connecting_torque.png",
                "connecting-shaft torque".to_string(),
                "torque [N m]",
                k,
                false,
            ),
            (
                "mesh_force.png",
                format!(
                    "mesh force of {} (envelope)",
                    self.variants[0].reserved_mesh
                ),
                "force [N]",
                k,
                true,
            ),
            (
                "mesh_force_zoom.png",
                format!(
                    "mesh force of {}: last 20 ms",
                    self.variants[0].reserved_mesh
                ),
                "force [N]",
                z,
                true,
            ),
        ];
        for (file, title, ylabel, from, force) in plots {
            let pick = |run: &RunResult, m: usize| -> Vec<f64> {
                if force {
                    run.mesh_force_n[m][from..].to_vec()
                } else {
                    run.connecting_torque_nm[from..].to_vec()
                }
            };
            let yc = pick(c, r);
            let ys: Vec<Vec<f64>> = self.variants.iter().map(|v| pick(&v.result, 0)).collect();
            let mut series = vec![Series {
                label: "complete",
                x: &c.t_s[from..],
                y: &yc,
            }];
            for (i, y) in ys.iter().enumerate() {
                series.push(Series {
                    label: &labels[i],
                    x: &c.t_s[from..],
                    y,
                });
            }
            let p = dir.join(file);
            plot_atomic(&p, |tmp| {
                line_plot(tmp, &title, "time [s]", ylabel, &series)
            })?;
            files.push(p);
        }
        Ok(files)
    }
}
