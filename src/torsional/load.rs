//! External torques on inertias as functions of time [N m] (positive in the positive
//! sense of rotation: a drive torque is positive, a braking load negative).
//!
//! | `kind` | torque `T(t)` |
//! |---|---|
//! | `constant` | `torque_nm` |
//! | `step` | `before_nm` until `at_s`, then `after_nm` (a linear ramp over `rise_s` if given) |
//! | `pulse` | `base_nm + peak_nm sin(pi (t - start_s) / duration_s)` inside the pulse (a half-sine shock), `base_nm` outside |
//! | `sines` | `mean_nm + sum a_k sin(2 pi f_k t + phi_k)` |
//! | `table` | `torque_nm` at `time_s`, linear between (in place; measured inputs) |
//! | `csv` | `scale * column(t) + offset_nm`, linear between samples, from a bundle file (a header row, time [s] first; or `headerless = true` with columns `c1` = time, `c2`, ...) |
//!
//! Several loads on one inertia add.

use crate::error::{Error, Result};
use crate::signal::bundle::{interpolate, Bundle};
use serde::Deserialize;

/// One sine component.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SineSpec {
    /// Amplitude [N m].
    pub amplitude_nm: f64,
    /// Frequency [Hz].
    pub frequency_hz: f64,
    /// Phase [rad].
    #[serde(default)]
    pub phase_rad: f64,
}

/// A load from a file: which column, scaled how.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CsvLoadSpec {
    /// Inertia it acts on.
    pub inertia: String,
    /// Bundle file (relative to the model file).
    pub file: String,
    /// Column name.
    pub column: String,
    /// Factor from the column's unit to N m (default 1).
    #[serde(default = "one")]
    pub scale: f64,
    /// Added after scaling [N m].
    #[serde(default)]
    pub offset_nm: f64,
    /// The file has no header row: its columns are named `c1` (time), `c2`, ...
    #[serde(default)]
    pub headerless: bool,
}

fn one() -> f64 {
    1.0
}

/// An external torque on an inertia.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum LoadSpec {
    /// `T = torque_nm`.
    Constant {
        /// Inertia it acts on.
        inertia: String,
        /// [N m].
        torque_nm: f64,
    },
    /// A step at `at_s` from `before_nm` to `after_nm` (ramped over `rise_s`).
    Step {
        /// Inertia it acts on.
        inertia: String,
        /// [N m].
        #[serde(default)]
        before_nm: f64,
        /// [N m].
        after_nm: f64,
        /// [s].
        at_s: f64,
        /// Ramp time [s] (0: a jump).
        #[serde(default)]
        rise_s: f64,
    },
    /// A half-sine shock pulse on a base level.
    Pulse {
        /// Inertia it acts on.
        inertia: String,
        /// [N m].
        #[serde(default)]
        base_nm: f64,
        /// [N m].
        peak_nm: f64,
        /// [s].
        start_s: f64,
        /// [s].
        duration_s: f64,
    },
    /// A mean plus sines.
    Sines {
        /// Inertia it acts on.
        inertia: String,
        /// [N m].
        #[serde(default)]
        mean_nm: f64,
        /// The components.
        components: Vec<SineSpec>,
    },
    /// A channel of a bundle file.
    Csv(CsvLoadSpec),
    /// A sampled torque given in place (linear between samples; `gearflex identify`
    /// passes measured input channels this way).
    Table {
        /// Inertia it acts on.
        inertia: String,
        /// Sample times [s], increasing.
        time_s: Vec<f64>,
        /// [N m].
        torque_nm: Vec<f64>,
    },
}

impl LoadSpec {
    /// The inertia it acts on.
    pub fn inertia(&self) -> &str {
        match self {
            LoadSpec::Constant { inertia, .. }
            | LoadSpec::Step { inertia, .. }
            | LoadSpec::Pulse { inertia, .. }
            | LoadSpec::Sines { inertia, .. }
            | LoadSpec::Table { inertia, .. } => inertia,
            LoadSpec::Csv(c) => &c.inertia,
        }
    }
}

/// A load ready to evaluate.
#[derive(Debug, Clone)]
pub struct Load {
    /// Inertia index.
    pub inertia: usize,
    kind: LoadSpec,
    data: Option<(Vec<f64>, Vec<f64>, String)>,
    hint: usize,
}

impl Load {
    /// Check `spec` (named `by` in errors) and read its file (relative to `model`'s
    /// file).
    pub fn new(
        spec: &LoadSpec,
        inertia: usize,
        by: &str,
        model: &super::TorsionalSpec,
    ) -> Result<Self> {
        let finite = |v: f64, n: &str| -> Result<()> {
            if v.is_finite() {
                Ok(())
            } else {
                Err(Error::param(format!("{by}.{n}"), "must be finite"))
            }
        };
        let mut data = None;
        match spec {
            LoadSpec::Constant { torque_nm, .. } => finite(*torque_nm, "torque_nm")?,
            LoadSpec::Step {
                before_nm,
                after_nm,
                at_s,
                rise_s,
                ..
            } => {
                finite(*before_nm, "before_nm")?;
                finite(*after_nm, "after_nm")?;
                finite(*at_s, "at_s")?;
                if !(*rise_s >= 0.0 && rise_s.is_finite()) {
                    return Err(Error::param(format!("{by}.rise_s"), "must be >= 0"));
                }
            }
            LoadSpec::Pulse {
                base_nm,
                peak_nm,
                start_s,
                duration_s,
                ..
            } => {
                finite(*base_nm, "base_nm")?;
                finite(*peak_nm, "peak_nm")?;
                finite(*start_s, "start_s")?;
                if !(*duration_s > 0.0 && duration_s.is_finite()) {
                    return Err(Error::param(format!("{by}.duration_s"), "must be > 0"));
                }
            }
            LoadSpec::Sines {
                mean_nm,
                components,
                ..
            } => {
                finite(*mean_nm, "mean_nm")?;
                for (k, c) in components.iter().enumerate() {
                    if !(c.amplitude_nm.is_finite()
                        && c.phase_rad.is_finite()
                        && c.frequency_hz >= 0.0
                        && c.frequency_hz.is_finite())
                    {
                        return Err(Error::param(
                            format!("{by}.components[{k}]"),
                            "amplitude and phase finite, frequency >= 0",
                        ));
                    }
                }
            }
            LoadSpec::Csv(c) => {
                finite(c.scale, "scale")?;
                finite(c.offset_nm, "offset_nm")?;
                let path = model.resolve(&c.file);
                let b = if c.headerless {
                    Bundle::read_headerless(&path)?
                } else {
                    Bundle::read(&path)?
                };
                let col = b
                    .column(&c.column)
                    .map_err(|e| Error::param(format!("{by}.column"), e.to_string()))?
                    .to_vec();
                data = Some((b.time_s, col, path.display().to_string()));
            }
            LoadSpec::Table {
                time_s, torque_nm, ..
            } => {
                if time_s.len() != torque_nm.len() || time_s.len() < 2 {
                    return Err(Error::param(
                        by,
                        format!(
                            "a table needs as many torques as times, at least two ({} / {})",
                            torque_nm.len(),
                            time_s.len()
                        ),
                    ));
                }
                for k in 0..time_s.len() {
                    if !(time_s[k].is_finite() && torque_nm[k].is_finite())
                        || (k > 0 && time_s[k] <= time_s[k - 1])
                    {
                        return Err(Error::param(
                            format!("{by}[{k}]"),
                            "times must increase and values be finite",
                        ));
                    }
                }
                data = Some((time_s.clone(), torque_nm.clone(), format!("{by} (table)")));
            }
        }
        Ok(Load {
            inertia,
            kind: spec.clone(),
            data,
            hint: 0,
        })
    }

    /// The time span a file load covers `[t0, t1]` [s] and the file (None otherwise).
    pub fn data_span(&self) -> Option<(f64, f64, &str)> {
        self.data
            .as_ref()
            .map(|(t, _, f)| (t[0], t[t.len() - 1], f.as_str()))
    }

    /// The torque at time `t` [N m].
    pub fn torque_nm(&mut self, t: f64) -> f64 {
        match &self.kind {
            LoadSpec::Constant { torque_nm, .. } => *torque_nm,
            LoadSpec::Step {
                before_nm,
                after_nm,
                at_s,
                rise_s,
                ..
            } => {
                if t < *at_s {
                    *before_nm
                } else if *rise_s > 0.0 && t < at_s + rise_s {
                    before_nm + (after_nm - before_nm) * (t - at_s) / rise_s
                } else {
                    *after_nm
                }
            }
            LoadSpec::Pulse {
                base_nm,
                peak_nm,
                start_s,
                duration_s,
                ..
            } => {
                let s = (t - start_s) / duration_s;
                if (0.0..=1.0).contains(&s) {
                    base_nm + peak_nm * (std::f64::consts::PI * s).sin()
                } else {
                    *base_nm
                }
            }
            LoadSpec::Sines {
                mean_nm,
                components,
                ..
            } => {
                mean_nm
                    + components
                        .iter()
                        .map(|c| {
                            c.amplitude_nm
                                * (2.0 * std::f64::consts::PI * c.frequency_hz * t + c.phase_rad)
                                    .sin()
                        })
                        .sum::<f64>()
            }
            LoadSpec::Csv(c) => {
                let (ts, vs, _) = self.data.as_ref().expect("csv data read in Load::new");
                c.scale * interpolate(ts, vs, t, &mut self.hint) + c.offset_nm
            }
            LoadSpec::Table { .. } => {
                let (ts, vs, _) = self.data.as_ref().expect("table data checked in Load::new");
                interpolate(ts, vs, t, &mut self.hint)
            }
        }
    }

    /// Times where the torque has a jump or a kink [s] (integrators stop there).
    pub fn breakpoints_s(&self) -> Vec<f64> {
        match &self.kind {
            LoadSpec::Step { at_s, rise_s, .. } => {
                if *rise_s > 0.0 {
                    vec![*at_s, at_s + rise_s]
                } else {
                    vec![*at_s]
                }
            }
            LoadSpec::Pulse {
                start_s,
                duration_s,
                ..
            } => vec![*start_s, start_s + duration_s],
            _ => vec![],
        }
    }
}
