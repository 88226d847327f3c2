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

/// A line of the final model's residual: what stays unexplained, with what is near it.
#[derive(Debug, Clone, Serialize)]
pub struct Unexplained {
    /// The line with its label.
    pub line: ResidualLine,
    /// The model's natural frequency nearest to it [Hz] (None: the model has none).
    pub nearest_natural_hz: Option<f64>,
    /// The inertia whose rotation it is nearest to an integer order of, with the order
    /// `f / f_rot` [-] (None without rotation frequencies).
    pub nearest_order: Option<(String, f64)>,
}

/// Each line of `lines` with the nearest natural frequency and the rotation order
/// nearest an integer (orders 0.5 to 50 of the rotation frequencies `kin` knows).
pub fn unexplained(lines: &[ResidualLine], kin: &Kinematics) -> Vec<Unexplained> {
    lines
        .iter()
        .map(|l| {
            let f = l.frequency_hz;
            let nearest_natural_hz = kin
                .natural_hz
                .iter()
                .copied()
                .min_by(|a, b| (a - f).abs().total_cmp(&(b - f).abs()));
            let nearest_order = kin
                .rotation_hz
                .iter()
                .filter(|(_, fr)| *fr > 0.0)
                .map(|(n, fr)| (n.clone(), f / fr))
                .filter(|(_, k)| (0.5..=50.0).contains(k))
                .min_by(|a, b| {
                    (a.1 - a.1.round())
                        .abs()
                        .total_cmp(&(b.1 - b.1.round()).abs())
                });
            Unexplained {
                line: l.clone(),
                nearest_natural_hz,
                nearest_order,
            }
        })
        .collect()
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
        let rotation_hz = rotation_frequencies(spec, mean_speed);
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

/// Mean rotation frequency of every inertia the model's kinematics reach from the
/// measured ones, `(inertia, |mean omega| / 2 pi [Hz])` in the model's order: a
/// measured mean speed where there is one, else propagated along geared shafts
/// (`omega_b = ratio omega_a`), rigid gear pairs (`omega_driven = ratio omega_driver`)
/// and meshes (`omega_driven = omega_driver r_driver / r_driven`, the base radii),
/// breadth first from the measured inertias (the first speed to reach an inertia
/// wins; clutches and frictions do not carry speed). Without this, the orders of an
/// unmeasured shaft were never labelled, and a run-out line of an intermediate shaft
/// was taken for a fixed line.
pub fn rotation_frequencies(
    spec: &TorsionalSpec,
    mean_speed: &dyn Fn(&str) -> Option<f64>,
) -> Vec<(String, f64)> {
    let n = spec.inertias.len();
    let index = |name: &str| spec.inertias.iter().position(|j| j.name == name);
    // (a, b, omega_b / omega_a)
    let mut links: Vec<(usize, usize, f64)> = Vec::new();
    for sh in &spec.shafts {
        if let (Some(a), Some(b)) = (index(&sh.between[0]), index(&sh.between[1])) {
            links.push((a, b, sh.ratio));
        }
    }
    for g in &spec.gears {
        if let (Some(a), Some(b)) = (index(&g.driver), index(&g.driven)) {
            links.push((a, b, g.ratio));
        }
    }
    for m in &spec.meshes {
        if let (Some(a), Some(b)) = (index(&m.driver), index(&m.driven)) {
            if m.driven_base_radius_m > 0.0 {
                links.push((a, b, m.driver_base_radius_m / m.driven_base_radius_m));
            }
        }
    }
    let mut speed: Vec<Option<f64>> = spec.inertias.iter().map(|j| mean_speed(&j.name)).collect();
    let mut queue: std::collections::VecDeque<usize> =
        (0..n).filter(|&i| speed[i].is_some()).collect();
    while let Some(i) = queue.pop_front() {
        let w = speed[i].expect("queued with a speed");
        for &(a, b, r) in &links {
            let (other, w_other) = if a == i {
                (b, w * r)
            } else if b == i && r != 0.0 {
                (a, w / r)
            } else {
                continue;
            };
            if speed[other].is_none() {
                speed[other] = Some(w_other);
                queue.push_back(other);
            }
        }
    }
    spec.inertias
        .iter()
        .zip(speed)
        .filter_map(|(j, w)| w.map(|w| (j.name.clone(), w.abs() / std::f64::consts::TAU)))
        .collect()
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unmeasured_speeds_follow_from_the_kinematics() {
        // motor -> input shaft -> pinion (r 20 mm) = mesh = wheel (r 50 mm) -> output
        // shaft -> hub, a geared shaft of ratio 0.5 to a flywheel; only the motor's
        // speed measured (100 rad/s): pinion 100, wheel 100 * 0.02 / 0.05 = 40, hub
        // 40, flywheel 20 rad/s; an inertia joined by nothing gets none
        let spec = TorsionalSpec::parse(
            r#"
name = "k"
inertias = [
  { name = "motor", inertia_kg_m2 = 0.05 }, { name = "pinion", inertia_kg_m2 = 0.002 },
  { name = "wheel", inertia_kg_m2 = 0.012 }, { name = "hub", inertia_kg_m2 = 0.02 },
  { name = "flywheel", inertia_kg_m2 = 0.3 }, { name = "loose", inertia_kg_m2 = 0.1 },
]
shafts = [
  { name = "input", between = ["motor", "pinion"], stiffness_nm_per_rad = 3.0e3 },
  { name = "output", between = ["wheel", "hub"], stiffness_nm_per_rad = 6.0e3 },
  { name = "geared", between = ["hub", "flywheel"], stiffness_nm_per_rad = 8.0e3, ratio = 0.5 },
]
meshes = [
  { name = "gears", driver = "pinion", driven = "wheel", driver_base_radius_m = 0.02,
    driven_base_radius_m = 0.05, stiffness_n_per_m = 2.0e7 },
]
"#,
            "k.toml",
        )
        .unwrap();
        // what stays unexplained: a line at 31 Hz next to natural frequencies 18, 28
        // and 118 Hz is nearest 28 Hz; with the pinion at 10 Hz and the wheel at 4 Hz
        // it is order 3.1 of the pinion (7.75 of the wheel is further from an integer)
        let kin = Kinematics {
            natural_hz: vec![18.0, 28.0, 118.0],
            rotation_hz: vec![("pinion".into(), 10.0), ("wheel".into(), 4.0)],
            meshes: vec![],
        };
        let line = ResidualLine {
            channel: "torque:input".into(),
            frequency_hz: 31.0,
            amplitude: 1.0,
            prominence: 10.0,
            label: kin.label(31.0, 0.5),
        };
        let u = &unexplained(&[line], &kin)[0];
        assert_eq!(u.line.label, "fixed line");
        assert_eq!(u.nearest_natural_hz, Some(28.0));
        let (n, k) = u.nearest_order.clone().unwrap();
        assert!(n == "pinion" && (k - 3.1).abs() < 1e-12, "{n} {k}");

        let f = rotation_frequencies(&spec, &|n| (n == "motor").then_some(100.0));
        let at = |n: &str| {
            f.iter()
                .find(|(m, _)| m == n)
                .map(|x| x.1 * std::f64::consts::TAU)
        };
        for (n, w) in [
            ("motor", 100.0),
            ("pinion", 100.0),
            ("wheel", 40.0),
            ("hub", 40.0),
            ("flywheel", 20.0),
        ] {
            assert!((at(n).unwrap() - w).abs() < 1e-9, "{n}: {:?}", at(n));
        }
        assert_eq!(at("loose"), None);
        // a measured speed downstream takes the reverse direction: the flywheel at
        // 20 rad/s gives the motor 100
        let f = rotation_frequencies(&spec, &|n| (n == "flywheel").then_some(-20.0));
        let w = f.iter().find(|(m, _)| m == "motor").unwrap().1 * std::f64::consts::TAU;
        assert!((w - 100.0).abs() < 1e-9, "{w}");
    }
}
