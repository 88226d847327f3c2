#![allow(dead_code)] // each example that includes this file uses part of it
//! The Aalto test bench's published model and its logs, shared by the
//! `aalto_baseline` and `aalto_identify` examples (the data stay outside the
//! repository).

use gearflex::signal::bundle::Bundle;
use std::path::{Path, PathBuf};

/// The published 22-inertia model's parameters (`parameters.toml` of the data).
pub struct Published {
    /// [kg m^2].
    pub inertia: Vec<f64>,
    /// [N m/rad].
    pub stiffness: Vec<f64>,
    /// [N m s/rad].
    pub damping: Vec<f64>,
    /// External damping per inertia [N m s/rad].
    pub external: Vec<f64>,
    /// Gear ratio per shaft.
    pub ratio: Vec<f64>,
}

/// The data directory (`$GEARFLEX_AALTO` or `../shared/measured/aalto_testbench`).
pub fn data_dir() -> PathBuf {
    std::env::var("GEARFLEX_AALTO")
        .map(PathBuf::from)
        .unwrap_or_else(|_| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/measured/aalto_testbench")
        })
}

/// The data directory and its published model, or None (after saying SKIPPED) when the
/// data are absent.
pub fn open() -> gearflex::error::Result<Option<(PathBuf, Published)>> {
    let dir = data_dir();
    match published(&dir)? {
        Some(p) => Ok(Some((dir, p))),
        None => {
            println!(
                "SKIPPED: {} is absent (the Aalto data are not in the repository)",
                dir.display()
            );
            Ok(None)
        }
    }
}

/// Read `parameters.toml`; None when the data are absent.
pub fn published(dir: &Path) -> gearflex::error::Result<Option<Published>> {
    let Ok(text) = std::fs::read_to_string(dir.join("parameters.toml")) else {
        return Ok(None);
    };
    let p: toml::Value = toml::from_str(&text).map_err(|e| gearflex::error::Error::ModelFile {
        file: dir.join("parameters.toml").display().to_string(),
        reason: e.to_string(),
    })?;
    let arr = |k: &str| -> Vec<f64> {
        p[k].as_array()
            .map(|a| {
                a.iter()
                    .filter_map(|x| x.as_float().or(x.as_integer().map(|i| i as f64)))
                    .collect()
            })
            .unwrap_or_default()
    };
    let ratio: Vec<f64> = p["gear_ratio"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|r| r.as_str())
                .map(|s| match s.split_once('/') {
                    Some((x, y)) => {
                        x.parse::<f64>().unwrap_or(f64::NAN) / y.parse::<f64>().unwrap_or(f64::NAN)
                    }
                    None => s.parse().unwrap_or(f64::NAN),
                })
                .collect()
        })
        .unwrap_or_default();
    Ok(Some(Published {
        inertia: arr("inertia_kgm2"),
        stiffness: arr("shaft_stiffness_Nm_per_rad"),
        damping: arr("shaft_damping_Nms_per_rad"),
        external: arr("external_damping_Nms_per_rad"),
        ratio,
    }))
}

impl Published {
    /// The model as TOML (inertias `J0..J21`, shafts `k0..k20`), in rigid rotation at
    /// `w0` [rad/s] of J0 at the start.
    pub fn model_toml(&self, name: &str, w0: f64) -> String {
        let mut toml = format!("name = \"{name}\"\n");
        let mut speed = w0;
        for (i, ji) in self.inertia.iter().enumerate() {
            toml.push_str(&format!(
                "[[inertias]]\nname = \"J{i}\"\ninertia_kg_m2 = {ji:e}\ndamping_nm_s_per_rad = {:e}\ninitial_speed_rad_s = {speed:e}\n",
                self.external.get(i).copied().unwrap_or(0.0)
            ));
            if i < self.ratio.len() {
                speed *= self.ratio[i];
            }
        }
        for (i, ki) in self.stiffness.iter().enumerate() {
            toml.push_str(&format!(
                "[[shafts]]\nname = \"k{i}\"\nbetween = [\"J{i}\", \"J{}\"]\nstiffness_nm_per_rad = {ki:e}\ndamping_nm_s_per_rad = {:e}\nratio = {:e}\n",
                i + 1,
                self.damping[i],
                self.ratio[i]
            ));
        }
        toml
    }
}

/// The lag `L` [s] in -1..1 s maximising the correlation of `b(t + L)` with `a(t)`.
pub fn best_lag(ta: &[f64], a: &[f64], tb: &[f64], b: &[f64]) -> f64 {
    let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
    let (ma, mb) = (mean(a), mean(b));
    let mut corr = Vec::new();
    for k in -1000..=1000 {
        let lag = k as f64 * 1e-3;
        let mut hint = 0;
        let (mut s, mut n) = (0.0, 0usize);
        for (i, &t) in ta.iter().enumerate().step_by(4) {
            let tt = t + lag;
            if tt < tb[0] || tt > tb[tb.len() - 1] {
                continue;
            }
            let v = gearflex::signal::bundle::interpolate(tb, b, tt, &mut hint);
            s += (a[i] - ma) * (v - mb);
            n += 1;
        }
        corr.push((lag, s / n.max(1) as f64));
    }
    corr.iter()
        .max_by(|x, y| x.1.total_cmp(&y.1))
        .map_or(0.0, |c| c.0)
}

/// The two logs of a set, headerless.
pub fn logs(dir: &Path, set: &str) -> gearflex::error::Result<(Bundle, Bundle)> {
    Ok((
        Bundle::read_headerless(&dir.join(format!("{set}_sensor.csv")))?,
        Bundle::read_headerless(&dir.join(format!("{set}_motor.csv")))?,
    ))
}

/// Sampling step of the merged bundles [s] (the logs are at ~1 kHz).
pub const DT: f64 = 2e-3;

/// One experiment as identify sees it: the motor and sensor logs of `set` merged on
/// the motor log's clock (inputs from the motor log, outputs from the sensor log
/// shifted by the sensor lag found by cross-correlation), at most `t_max` [s] long,
/// and the published model with an `[identify]` section of `inputs`, `outputs` and
/// `kinds` (`drive` names the model). Returns the bundle, the model, the record's
/// length [s] and the lag [s].
#[allow(clippy::too_many_arguments)]
pub fn experiment(
    dir: &Path,
    published: &Published,
    set: &str,
    drive: &str,
    inputs: &str,
    outputs: &str,
    kinds: &str,
    t_max: Option<f64>,
) -> gearflex::error::Result<(Bundle, gearflex::torsional::TorsionalSpec, f64, f64)> {
    use gearflex::signal::bundle::interpolate;
    let (sensor, motor) = logs(dir, set)?;
    let lag = best_lag(
        &motor.time_s,
        motor.column("c5")?,
        &sensor.time_s,
        sensor.column("c5")?,
    );
    let mut t_end = (motor.time_s[motor.time_s.len() - 1])
        .min(sensor.time_s[sensor.time_s.len() - 1] - lag)
        - 1e-3;
    if let Some(t) = t_max {
        t_end = t_end.min(t);
    }
    let n = (t_end / DT) as usize + 1;
    let time_s: Vec<f64> = (0..n).map(|k| k as f64 * DT).collect();
    let resampled = |b: &Bundle, col: &str, shift: f64| -> gearflex::error::Result<Vec<f64>> {
        let x = b.column(col)?;
        let mut hint = 0;
        Ok(time_s
            .iter()
            .map(|t| interpolate(&b.time_s, x, t + shift, &mut hint))
            .collect())
    };
    let data = Bundle {
        source: format!(
            "Aalto test bench, set `{set}` (motor and sensor logs merged, sensor lag {lag:.3} s)"
        ),
        time_s: time_s.clone(),
        names: [
            "torque:J0",
            "torque:J21",
            "speed:J6",
            "speed:J7",
            "torque:k8",
            "torque:k18",
        ]
        .map(String::from)
        .to_vec(),
        columns: vec![
            resampled(&motor, "c3", 0.0)?,
            resampled(&motor, "c5", 0.0)?,
            resampled(&sensor, "c2", lag)?,
            resampled(&sensor, "c3", lag)?,
            resampled(&sensor, "c4", lag)?,
            resampled(&sensor, "c5", lag)?,
        ],
    };
    let w0 = data.columns[2][0];
    let mut toml = published.model_toml(&format!("aalto_{set}_{drive}"), w0);
    toml.push_str(&format!(
        r#"
[identify]
inputs = [
{inputs}
  {{ channel = "torque:J21", inertia = "J21", scale = -1.0 }},
]
outputs = {outputs}
kinds = {kinds}
samples_per_channel = 800
"#
    ));
    let spec = gearflex::torsional::TorsionalSpec::parse(&toml, "aalto (generated)")?;
    Ok((data, spec, t_end, lag))
}

/// The `[identify]` inputs and outputs of a drive formulation: `speed` (the measured
/// speed 1 imposed on J6, the motor torque on J0; matched: speed 2, torque 1, torque
/// 2) or `torque` (the motor torque alone; matched: both speeds and both torques).
pub fn drive_channels(drive: &str) -> gearflex::error::Result<(&'static str, &'static str)> {
    match drive {
        "speed" => Ok((
            r#"  { channel = "torque:J0", inertia = "J0" },
  { channel = "speed:J6", inertia = "J6" },"#,
            r#"["speed:J7", "torque:k8", "torque:k18"]"#,
        )),
        "torque" => Ok((
            r#"  { channel = "torque:J0", inertia = "J0" },"#,
            r#"["speed:J6", "speed:J7", "torque:k8", "torque:k18"]"#,
        )),
        other => Err(gearflex::error::Error::param(
            "drive (second argument)",
            format!("`{other}`: use `speed` or `torque`"),
        )),
    }
}

/// The record's length at most [s] and the effect kinds: the first 3 s and viscous
/// damping alone for `--quick`, else the whole record and four kinds.
pub fn size(quick: bool) -> (Option<f64>, &'static str) {
    if quick {
        (Some(3.0), r#"["viscous_damping"]"#)
    } else {
        (
            None,
            r#"["viscous_damping", "coulomb_friction", "shaft_stiffness", "torque_ripple"]"#,
        )
    }
}
