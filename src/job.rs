//! The run-up job: model file -> assembled system -> modal SMW integration -> CSV,
//! dynamic factor, PNG plots, spectrogram, and a one-line summary.
//!
//! Files are written under a temporary name and renamed when complete, so a file that
//! exists under its final name is whole.

use crate::analysis::runup::{run_modal, RunConfig, RunOutput};
use crate::error::{Error, Result};
use crate::integrate::newmark::Scheme;
use crate::io::{plot_atomic, write_atomic, Reporter};
use crate::signal::dynamic_factor::{per_cycle, CycleDf};
use crate::signal::plot::{
    line_plot, line_plot_within, log_points_plot, spectrogram_plot, Overlay, Series,
};
use crate::signal::stft::stft;
use crate::system::builder::GearSystem;
use crate::system::model::ModelFile;
use std::path::{Path, PathBuf};

/// What a finished job reports.
#[derive(Debug, Clone)]
pub struct JobSummary {
    /// Case name.
    pub case: String,
    /// Steps integrated.
    pub steps: usize,
    /// Wall time of the integration [s].
    pub wall_s: f64,
    /// Largest dynamic factor of the first mesh [-].
    pub df_max: f64,
    /// Speed at which it occurs [rpm].
    pub df_max_rpm: f64,
    /// Speed [rpm] of the first mesh cycle whose DF exceeds 10, if any: a sign that the
    /// response has become parametrically unstable and is held only by contact loss.
    pub df_over_10_from_rpm: Option<f64>,
    /// Fraction of steps with a mesh fully separated [-].
    pub separated_fraction: f64,
    /// Modes used / free DOFs.
    pub modes: (usize, usize),
    /// TVMS labels.
    pub tvms_labels: Vec<String>,
    /// Files written.
    pub files: Vec<PathBuf>,
    /// What the job left out, and why (for example a spectrogram of a run shorter
    /// than one STFT window); the CLI prints each as a `note:` line.
    pub notes: Vec<String>,
    /// Set when the run-up is chaotic ([`twin_check`]); the CLI prints a `warning:`.
    pub chaos: Option<Chaos>,
}

/// A run-up and its twin, whose applied loads are `1 + TWIN_STEP` times the model's,
/// ending apart: the response amplifies round-off, so each number of the run is one
/// sample (docs/runup.md, "Chaos"; `study::ensemble` gives the statistics).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chaos {
    /// Largest dynamic factor of the first mesh, the run and its twin [-].
    pub df_max: (f64, f64),
    /// Largest difference of the first mesh's drive-flank force between the two,
    /// over the static mesh force [-].
    pub force_difference: f64,
}

/// Relative change of the loads of the twin run of [`twin_check`] [-].
pub const TWIN_STEP: f64 = 1e-9;

/// Run the twin of a run-up that lost contact (a linear response cannot be chaotic)
/// and compare: a response that is not chaotic moves by ~`TWIN_STEP` times its
/// sensitivity, a chaotic one by order one (measured on the seed-004 thin web with
/// seed 004's damping: 0.74 of the static force within 3000 steps;
/// `tests/sparse_runup.rs`). `Some` when the first mesh's force differs by more than
/// 1e-3 of the static force. Costs one more run-up, only after contact loss.
pub fn twin_check(c: &Computed) -> Result<Option<Chaos>> {
    if c.output.separated_steps == 0 || c.system.meshes.is_empty() {
        return Ok(None);
    }
    let mut twin = c.system.clone();
    for l in &mut twin.load {
        *l *= 1.0 + TWIN_STEP;
    }
    let o = run_modal(&twin, &c.config, None)?;
    let fs = c.output.static_force_n[0].abs().max(1e-300);
    let force_difference = c.output.drive_force_n[0]
        .iter()
        .zip(&o.drive_force_n[0])
        .map(|(a, b)| (a - b).abs() / fs)
        .fold(0.0f64, f64::max);
    if !(force_difference > 1e-3) {
        return Ok(None);
    }
    let twin_df = cycle_dynamic_factors(&o, 0)
        .iter()
        .fold(0.0f64, |m, c| m.max(c.dynamic_factor));
    Ok(Some(Chaos {
        df_max: (c.df_max().0, twin_df),
        force_difference,
    }))
}

impl JobSummary {
    /// `summary: case=<name> steps=<n> wall_s=<s> df_max=<x> ...`
    pub fn line(&self) -> String {
        format!(
            "summary: case={} steps={} wall_s={:.3} steps_per_s={:.0} df_max={:.4} df_max_rpm={:.0} df_over_10_from_rpm={} separated_fraction={:.4} modes={}/{} tvms={}",
            self.case,
            self.steps,
            self.wall_s,
            self.steps as f64 / self.wall_s.max(1e-12),
            self.df_max,
            self.df_max_rpm,
            self.df_over_10_from_rpm.map(|r| format!("{r:.0}")).unwrap_or_else(|| "none".into()),
            self.separated_fraction,
            self.modes.0,
            self.modes.1,
            if self.tvms_labels.iter().any(|l| l.contains("STAND-IN")) {
                "stand-in(ISO6336)"
            } else if self.tvms_labels.iter().all(|l| l.starts_with("potential-energy")) {
                "potential-energy"
            } else {
                "table"
            }
        )
    }
}

/// Run configuration from a model's `[run]` table.
pub fn run_config(model: &ModelFile) -> Result<(RunConfig, usize)> {
    let r = model
        .run
        .as_ref()
        .ok_or_else(|| Error::param("run", "the model has no [run] table"))?;
    let scheme = Scheme::from_name(&r.integrator, r.hht_alpha, r.rho_infinity)?;
    if r.csv_every == 0 {
        return Err(Error::param("run.csv_every", "must be >= 1"));
    }
    let cfg = RunConfig {
        speed_start_rpm: r.speed_start_rpm,
        speed_end_rpm: r.speed_end_rpm,
        duration_s: r.duration_s,
        dt_s: r.dt_s,
        scheme,
        modal_cutoff_hz: r.modal_cutoff_hz,
    };
    cfg.validate()?;
    Ok((cfg, r.csv_every))
}

/// Everything a run produced, for studies that compare cases.
pub struct JobResult {
    /// The summary line and written files.
    pub summary: JobSummary,
    /// The assembled system.
    pub system: GearSystem,
    /// The run settings.
    pub config: RunConfig,
    /// Time histories.
    pub output: crate::analysis::runup::RunOutput,
}

/// Run a model and write all outputs to `out_dir`, reporting the steps to `progress`.
pub fn run_job(model: &ModelFile, out_dir: &Path, progress: &Reporter) -> Result<JobSummary> {
    Ok(run_job_full(model, out_dir, progress)?.summary)
}

/// A run-up computed in memory: the assembled system, its run settings, the time
/// histories and each mesh's dynamic factor per mesh cycle. Nothing is written.
pub struct Computed {
    /// The assembled system.
    pub system: GearSystem,
    /// The run settings.
    pub config: RunConfig,
    /// Every `csv_every`-th step is written and returned to callers.
    pub csv_every: usize,
    /// Time histories (every step).
    pub output: RunOutput,
    /// Per mesh: the dynamic factor of each mesh cycle (net force over the static
    /// force at t = 0).
    pub dynamic_factor: Vec<Vec<CycleDf>>,
    /// Wall time of the integration [s].
    pub wall_s: f64,
}

impl Computed {
    /// Net mesh force (drive minus coast flank) of mesh `j` [N], every step.
    pub fn net_force_n(&self, j: usize) -> Vec<f64> {
        self.output.drive_force_n[j]
            .iter()
            .zip(&self.output.coast_force_n[j])
            .map(|(d, c)| d - c)
            .collect()
    }

    /// The largest dynamic factor of the first mesh and its speed [rpm] ((0, 0)
    /// without meshes).
    pub fn df_max(&self) -> (f64, f64) {
        self.dynamic_factor
            .first()
            .map(|df| {
                df.iter().fold((0.0f64, 0.0), |(m, r), c| {
                    if c.dynamic_factor > m {
                        (c.dynamic_factor, c.speed_rpm)
                    } else {
                        (m, r)
                    }
                })
            })
            .unwrap_or((0.0, 0.0))
    }
}

/// The dynamic factor of each mesh cycle of mesh `j` of a run: its net force (drive
/// minus coast flank) over the static force at t = 0 ([`per_cycle`]).
pub fn cycle_dynamic_factors(o: &RunOutput, j: usize) -> Vec<CycleDf> {
    let net: Vec<f64> = o.drive_force_n[j]
        .iter()
        .zip(&o.coast_force_n[j])
        .map(|(d, c)| d - c)
        .collect();
    per_cycle(&o.mesh_position[j], &o.speed_rpm, &net, o.static_force_n[j])
}

/// Assemble `model` and integrate its run-up, reporting the steps to `progress`.
pub fn compute(model: &ModelFile, progress: &Reporter) -> Result<Computed> {
    let sys = GearSystem::build(model)?;
    let (cfg, csv_every) = run_config(model)?;
    let steps = cfg.steps();
    progress.stage(&model.name, steps as u64, "steps");
    let t0 = std::time::Instant::now();
    let mut cb = |done: usize, _total: usize| progress.set(done as u64);
    let out = run_modal(&sys, &cfg, Some(&mut cb))?;
    let wall = t0.elapsed().as_secs_f64();
    progress.finish();
    let dynamic_factor = (0..sys.meshes.len())
        .map(|j| cycle_dynamic_factors(&out, j))
        .collect();
    Ok(Computed {
        system: sys,
        config: cfg,
        csv_every,
        output: out,
        dynamic_factor,
        wall_s: wall,
    })
}

/// [`run_job`], also returning the system and the time histories.
pub fn run_job_full(model: &ModelFile, out_dir: &Path, progress: &Reporter) -> Result<JobResult> {
    // the output directory first: a run is not started that cannot be written
    run_config(model)?;
    std::fs::create_dir_all(out_dir).map_err(|e| Error::Io {
        path: out_dir.display().to_string(),
        source: e,
    })?;
    let c = compute(model, progress)?;
    {
        let o = &c.output;
        let mut cols: Vec<(&str, &[f64])> =
            vec![("time_s", &o.time_s[..]), ("speed_rpm", &o.speed_rpm[..])];
        for (j, m) in c.system.meshes.iter().enumerate() {
            cols.push((&m.name, &o.drive_force_n[j][..]));
            cols.push((&m.name, &o.coast_force_n[j][..]));
            cols.push((&m.name, &o.stiffness_n_per_m[j][..]));
        }
        for (p, v) in c.system.probes.iter().zip(&o.probes) {
            cols.push((&p.name, &v[..]));
        }
        crate::io::ensure_finite(&model.name, cols)?;
    }
    let (sys, cfg, csv_every, out, wall) = (&c.system, &c.config, c.csv_every, &c.output, c.wall_s);
    let steps = cfg.steps();
    let mut files = Vec::new();
    let mut notes: Vec<String> = Vec::new();
    let tvms_labels: Vec<String> = sys.meshes.iter().map(|m| m.tvms.label.clone()).collect();
    // what the CSVs cannot say in their header row goes beside them, so that the CSVs
    // have no comment lines (numpy, pandas and the csv module read them as they are)
    let info = out_dir.join("run_info.json");
    let meshes: Vec<serde_json::Value> = sys
        .meshes
        .iter()
        .zip(&out.static_force_n)
        .map(|(m, f)| {
            serde_json::json!({
                "name": m.name,
                "mesh_stiffness": m.tvms.label,
                "static_mesh_force_n": f,
            })
        })
        .collect();
    let info_text = serde_json::to_string_pretty(&serde_json::json!({
        "case": model.name,
        "steps": steps,
        "csv_every": csv_every,
        "meshes": meshes,
    }))
    .map_err(|e| Error::param("run_info.json", e.to_string()))?;
    write_atomic(&info, |w| w.write_all(info_text.as_bytes()))?;
    files.push(info);

    // time histories
    let th = out_dir.join("time_history.csv");
    write_atomic(&th, |w| {
        write!(w, "time,speed_rpm")?;
        for m in &sys.meshes {
            write!(
                w,
                ",{0}_mesh_force_N,{0}_drive_force_N,{0}_coast_force_N,{0}_stiffness_N_per_m",
                m.name
            )?;
        }
        for p in &sys.probes {
            write!(w, ",{}", p.name)?;
        }
        writeln!(w)?;
        for i in (0..out.time_s.len()).step_by(csv_every) {
            write!(w, "{:.7e},{:.3}", out.time_s[i], out.speed_rpm[i])?;
            for j in 0..sys.meshes.len() {
                let d = out.drive_force_n[j][i];
                let c = out.coast_force_n[j][i];
                write!(
                    w,
                    ",{:.6e},{:.6e},{:.6e},{:.6e}",
                    d - c,
                    d,
                    c,
                    out.stiffness_n_per_m[j][i]
                )?;
            }
            for p in &out.probes {
                write!(w, ",{:.6e}", p[i])?;
            }
            writeln!(w)?;
        }
        Ok(())
    })?;
    files.push(th);

    // dynamic factor of each mesh
    for (j, m) in sys.meshes.iter().enumerate() {
        let df = &c.dynamic_factor[j];
        let p = out_dir.join(format!("dynamic_factor_{}.csv", m.name));
        write_atomic(&p, |w| {
            writeln!(w, "speed_rpm,dynamic_factor,min_force_ratio")?;
            for c in df {
                writeln!(
                    w,
                    "{:.3},{:.6},{:.6}",
                    c.speed_rpm, c.dynamic_factor, c.min_factor
                )?;
            }
            Ok(())
        })?;
        files.push(p);
        let pp = out_dir.join(format!("dynamic_factor_{}.png", m.name));
        let xs: Vec<f64> = df.iter().map(|c| c.speed_rpm).collect();
        let ys: Vec<f64> = df.iter().map(|c| c.dynamic_factor).collect();
        let title = format!(
            "{}: dynamic factor per mesh cycle, {} [{}]",
            model.name,
            m.name,
            short_label(&m.tvms.label)
        );
        let df_peak = ys.iter().copied().fold(0.0f64, f64::max);
        plot_atomic(&pp, |tmp| {
            if df_peak > RUNAWAY_DF {
                // a diverging run spans decades: a log axis keeps the start readable
                let pts: Vec<(f64, f64)> = xs.iter().copied().zip(ys.iter().copied()).collect();
                log_points_plot(
                    tmp,
                    &format!("{title} (log scale: DF reaches {df_peak:.1e})"),
                    "pinion speed [rpm]",
                    "DF = max F / F_static [-]",
                    &[("DF", &pts)],
                )
            } else {
                line_plot(
                    tmp,
                    &title,
                    "pinion speed [rpm]",
                    "DF = max F / F_static [-]",
                    &[Series {
                        label: "DF",
                        x: &xs,
                        y: &ys,
                    }],
                )
            }
        })?;
        files.push(pp);
    }
    // time-history plots against speed; a run whose DF runs away (the parametric
    // instability of seed 004's damping) has its y axes fixed to the range before
    // DF first passes 10, widened by half of it each way, the rest drawn at the edge
    let no_df = Vec::new();
    let df_first = c.dynamic_factor.first().unwrap_or(&no_df);
    // the summary's `df_over_10_from_rpm` (the CLI warns from it)
    let df_over_10_from_rpm = df_first
        .iter()
        .find(|c| c.dynamic_factor > 10.0)
        .map(|c| c.speed_rpm);
    let onset_rpm =
        df_over_10_from_rpm.filter(|_| df_first.iter().any(|x| x.dynamic_factor > RUNAWAY_DF));
    let clip = |y: &[f64]| -> Option<(f64, f64)> {
        let onset = onset_rpm?;
        let (lo, hi) = y
            .iter()
            .zip(&out.speed_rpm)
            .filter(|(_, r)| **r < onset)
            .fold((f64::MAX, f64::MIN), |(a, b), (v, _)| {
                (a.min(*v), b.max(*v))
            });
        (hi > lo).then(|| (lo - 0.5 * (hi - lo), hi + 0.5 * (hi - lo)))
    };
    let clipped_note = |title: String| match onset_rpm {
        Some(r) => format!("{title} [clipped: DF passes 10 at {r:.0} rpm, then the run diverges]"),
        None => title,
    };
    for j in 0..sys.meshes.len() {
        let net = c.net_force_n(j);
        let pp = out_dir.join(format!("mesh_force_{}.png", sys.meshes[j].name));
        plot_atomic(&pp, |tmp| {
            line_plot_within(
                tmp,
                &clipped_note(format!(
                    "{}: dynamic mesh force {} [{}]",
                    model.name,
                    sys.meshes[j].name,
                    short_label(&sys.meshes[j].tvms.label)
                )),
                "pinion speed [rpm]",
                "mesh force [N]",
                &[Series {
                    label: "mesh force",
                    x: &out.speed_rpm,
                    y: &net,
                }],
                clip(&net),
            )
        })?;
        files.push(pp);
    }
    for (pi, p) in sys.probes.iter().enumerate() {
        let pp = out_dir.join(format!("{}.png", p.name));
        // a y label in words with its unit; displacements drawn in um, not m
        let (ylabel, scale) = match model.probes.iter().find(|q| q.name() == p.name) {
            Some(crate::system::model::ProbeSpec::Displacement { node, dof, .. }) => {
                if dof.starts_with('r') {
                    (format!("rotation {dof} of {node} [urad]"), 1e6)
                } else {
                    (format!("displacement {dof} of {node} [um]"), 1e6)
                }
            }
            Some(crate::system::model::ProbeSpec::TangentialDisplacement { node, .. }) => {
                (format!("tangential displacement of {node} [um]"), 1e6)
            }
            Some(crate::system::model::ProbeSpec::ShaftTorque { node, .. }) => {
                (format!("shaft torque at {node} [N m]"), 1.0)
            }
            Some(crate::system::model::ProbeSpec::BearingRadialForce { node, .. }) => {
                (format!("radial force on {node} [N]"), 1.0)
            }
            None => (p.name.clone(), 1.0),
        };
        let y: Vec<f64> = out.probes[pi].iter().map(|v| v * scale).collect();
        plot_atomic(&pp, |tmp| {
            line_plot_within(
                tmp,
                &clipped_note(format!("{}: {}", model.name, p.name)),
                "pinion speed [rpm]",
                &ylabel,
                &[Series {
                    label: &p.name,
                    x: &out.speed_rpm,
                    y: &y,
                }],
                clip(&y),
            )
        })?;
        files.push(pp);
    }
    // spectrogram
    if let Some(name) = &model.report.spectrogram_probe {
        let pi = sys
            .probes
            .iter()
            .position(|p| &p.name == name)
            .ok_or_else(|| Error::UnknownName {
                kind: "probe",
                name: name.clone(),
                by: "report.spectrogram_probe".into(),
            })?;
        let pp = out_dir.join(format!("spectrogram_{name}.png"));
        let window = stft_window(cfg.dt_s);
        if out.probes[pi].len() < window {
            notes.push(format!(
                "no spectrogram: the run has {} samples, one STFT window is {window} ({:.3} s); run longer for it",
                out.probes[pi].len(),
                window as f64 * cfg.dt_s
            ));
        } else {
            spectrogram_file(&pp, model, &sys, &cfg, &out, pi)?;
            files.push(pp);
        }
    }
    let (df_max, df_max_rpm) = c.df_max();
    let chaos = twin_check(&c)?;
    let summary = JobSummary {
        notes,
        chaos,
        case: model.name.clone(),
        steps,
        wall_s: wall,
        df_max,
        df_max_rpm,
        df_over_10_from_rpm,
        separated_fraction: out.separated_steps as f64 / steps as f64,
        modes: (out.modes_used, out.dofs),
        tvms_labels,
        files,
    };
    let Computed {
        system,
        config,
        output,
        ..
    } = c;
    Ok(JobResult {
        summary,
        system,
        config,
        output,
    })
}

fn short_label(l: &str) -> &str {
    if l.contains("STAND-IN") {
        "STAND-IN TVMS"
    } else {
        "TVMS table"
    }
}

/// A dynamic factor above this is a run-away (a parametric instability, not a
/// response): the job's plots switch to a log DF axis and clipped time histories.
const RUNAWAY_DF: f64 = 1e3;

/// Samples per STFT window of a run-up's spectrogram at step `dt_s` [s]: about 40 ms,
/// a power of two in 256..=65536.
fn stft_window(dt_s: f64) -> usize {
    ((0.04 / dt_s) as usize)
        .next_power_of_two()
        .clamp(256, 1 << 16)
}

/// Draw the spectrogram of probe `pi` with mesh-harmonic lines 1..4 and the natural
/// frequencies (mean mesh stiffness) as horizontal lines.
pub fn spectrogram_file(
    path: &Path,
    model: &ModelFile,
    sys: &GearSystem,
    cfg: &RunConfig,
    out: &RunOutput,
    pi: usize,
) -> Result<()> {
    let dt = cfg.dt_s;
    let nwin = stft_window(dt);
    let spec = stft(&out.probes[pi], dt, nwin, (nwin / 4).max(1));
    let m0 = &sys.meshes[0];
    let z1 = m0.geometry.z1 as f64 * m0.speed_ratio;
    let fmesh_max = z1 * cfg.speed_end_rpm.max(cfg.speed_start_rpm) / 60.0;
    let nyquist = 0.5 / dt;
    let fmax = (4.5 * fmesh_max).min(nyquist);
    let times: Vec<f64> = (0..=100)
        .map(|i| cfg.duration_s * i as f64 / 100.0)
        .collect();
    let harmonic =
        |h: usize, t: f64| h as f64 * z1 * cfg.speed_rad_s(t) / (2.0 * std::f64::consts::PI);
    let mut overlays: Vec<Overlay> = (1..=4)
        .map(|h| Overlay {
            label: format!("{h} x mesh"),
            points: times.iter().map(|&t| (t, harmonic(h, t))).collect(),
            color: h - 1,
            dashed: false,
        })
        .collect();
    // a harmonic above the Nyquist frequency shows folded back into the band, at
    // |f - k / dt|: drawn dashed where it lands, so that no one reads it as a mode
    for h in 1..=4 {
        let folded: Vec<(f64, f64)> = times
            .iter()
            .map(|&t| (t, harmonic(h, t)))
            .filter(|&(_, f)| f > nyquist)
            .map(|(t, f)| {
                let r = f.rem_euclid(2.0 * nyquist);
                (t, if r > nyquist { 2.0 * nyquist - r } else { r })
            })
            .collect();
        if folded.len() >= 2 {
            overlays.push(Overlay {
                label: format!("{h} x mesh, aliased (above Nyquist)"),
                points: folded,
                color: h - 1,
                dashed: true,
            });
        }
    }
    if fmax >= nyquist {
        overlays.push(Overlay {
            label: format!("Nyquist {} Hz", crate::signal::plot::tick_label(&nyquist)),
            points: vec![(0.0, 0.999 * nyquist), (cfg.duration_s, 0.999 * nyquist)],
            color: 5,
            dashed: true,
        });
    }
    let nat = sys.natural_frequencies_hz()?;
    for (i, f) in nat.iter().filter(|&&f| f > 1.0 && f < fmax).enumerate() {
        overlays.push(Overlay {
            label: if i == 0 {
                "natural freq. (mean k)".into()
            } else {
                String::new()
            },
            points: vec![(0.0, *f), (cfg.duration_s, *f)],
            color: 4,
            dashed: false,
        });
    }
    let to_rpm = |t: f64| cfg.speed_rad_s(t) * 30.0 / std::f64::consts::PI;
    plot_atomic(path, |tmp| {
        spectrogram_plot(
            tmp,
            &format!(
                "{}: STFT of {} (dB re max) [{}]",
                model.name,
                sys.probes[pi].name,
                short_label(&m0.tvms.label)
            ),
            &spec,
            fmax,
            "pinion speed [rpm]",
            &to_rpm,
            &overlays,
        )
    })
}
