//! The fits of the closed loop: each effect kind's parameter box (start, bounds,
//! typical size, screening grid or scan), the training cost, the grid refinement and
//! the Levenberg-Marquardt fit (see the module doc of [`crate::identify`]).

use super::effects::{Effect, EffectKind};
use super::problem::{gear_teeth, ssr, Problem, MIN_RIPPLE_PERIODS};
use crate::calibrate::{levenberg_marquardt, Fit, LmSettings};
use crate::error::{Error, Result};
use rayon::prelude::*;

impl Problem {
    /// Start, bounds and typical size of an effect's parameters at `location`.
    pub(super) fn parameter_box(
        &self,
        kind: EffectKind,
        location: &str,
        freq_hz: f64,
    ) -> Result<Bounds> {
        let s = &self.spec;
        let inputs_max = self.input_peak_nm;
        let inertia = |name: &str| -> Result<f64> {
            let by = format!("{} at `{name}`", kind.name());
            Ok(s.inertias[s.inertia_index(name, by)?].inertia_kg_m2)
        };
        Ok(match kind {
            EffectKind::ViscousDamping => {
                // a fraction of the critical damping of the inertia on its shafts
                let j = inertia(location)?;
                let k: f64 = s
                    .shafts
                    .iter()
                    .filter(|sh| sh.between.iter().any(|b| b == location))
                    .map(|sh| sh.stiffness_nm_per_rad)
                    .sum::<f64>()
                    .max(1e-6);
                let crit = 2.0 * (k * j).sqrt();
                let mut b = Bounds::new(
                    vec![0.02 * crit],
                    vec![0.0],
                    vec![2.0 * crit],
                    vec![0.02 * crit],
                )
                .with_grid(1e-3 * crit, 0.3 * crit, 7);
                // the energy balance's estimate, where the data give one, is the
                // start (tried with the grid when the damping is declared in
                // `calibrate`; the search screens on the grid alone: there the
                // estimate, biased by the sensors' filtering of a rattle, let a
                // spurious damping take up the rattle left after a backlash fit)
                if let Some(&c) = self
                    .damping_estimates
                    .get(location)
                    .filter(|c| **c < 2.0 * crit)
                {
                    b.start = vec![c];
                }
                b
            }
            EffectKind::CoulombFriction => Bounds::new(
                vec![0.02 * inputs_max],
                vec![0.0],
                vec![inputs_max],
                vec![0.02 * inputs_max],
            )
            .with_grid(3e-3 * inputs_max, 0.3 * inputs_max, 7),
            EffectKind::Backlash => {
                Bounds::new(vec![1e-5], vec![0.0], vec![1e-3], vec![1e-5]).with_grid(3e-6, 3e-4, 7)
            }
            EffectKind::MeshStiffness
            | EffectKind::ShaftStiffness
            | EffectKind::BearingStiffness
            | EffectKind::ParameterScale => {
                Bounds::new(vec![1.0], vec![0.1], vec![10.0], vec![1.0]).with_grid(0.3, 3.0, 9)
            }
            EffectKind::Eccentricity => {
                // run-out up to 1 % of the gear's base radius
                let r = s
                    .meshes
                    .iter()
                    .find_map(|m| {
                        if m.driver == location {
                            Some(m.driver_base_radius_m)
                        } else if m.driven == location {
                            Some(m.driven_base_radius_m)
                        } else {
                            None
                        }
                    })
                    .unwrap_or(0.01);
                Bounds::new(
                    vec![0.0, 0.0],
                    vec![-0.01 * r, -0.01 * r],
                    vec![0.01 * r, 0.01 * r],
                    vec![1e-4 * r, 1e-4 * r],
                )
            }
            EffectKind::ToothDefect => {
                // one scan point per tooth of the gear, at a loss of a quarter
                let by = format!("tooth_defect at `{location}`");
                let z = gear_teeth(s, location).ok_or_else(|| {
                    Error::param(by, "not a gear of a mesh that gives driver_teeth")
                })?;
                let pitch = std::f64::consts::TAU / z;
                let mut b = Bounds::new(
                    vec![0.25, 0.0],
                    vec![0.0, -pitch],
                    vec![0.95, std::f64::consts::TAU],
                    vec![0.1, 0.25 * pitch],
                );
                b.scan = (0..z as usize)
                    .map(|k| vec![0.25, k as f64 * pitch])
                    .collect();
                b
            }
            EffectKind::ExtraMode => {
                // scanned first: the mode's inertia at 3, 10 and 30 % of its host's,
                // its frequency on 14 log-spaced points from half the model's lowest
                // natural frequency to twice its highest (at most a fifth of the
                // sampling rate); a mode the model lacks moves its neighbours, so the
                // residual's lines do not tell where it sits
                let j = inertia(location)?;
                let (f_lo, f_hi) = self.mode_band_hz;
                let mut b = Bounds::new(
                    vec![0.1 * j, (f_lo * f_hi).sqrt()],
                    vec![1e-4 * j, f_lo],
                    vec![2.0 * j, f_hi],
                    vec![0.05 * j, f_lo],
                );
                for rj in [0.03, 0.1, 0.3] {
                    for k in 0..14 {
                        b.scan
                            .push(vec![rj * j, f_lo * (f_hi / f_lo).powf(k as f64 / 13.0)]);
                    }
                }
                b
            }
            EffectKind::TorqueRipple => {
                // within 1.5 bins of its line, and at least two periods in the training
                // window (slower is a trend, which the spectrum does not resolve as a
                // line: a 0.18 Hz "ripple" fitted to a 0.7 s window was a false alarm)
                let df = 1.0 / (self.data.time_s[self.train_len - 1]).max(1e-9);
                let f_lo = (freq_hz - 1.5 * df).max(MIN_RIPPLE_PERIODS * df);
                Bounds::new(
                    vec![0.0, 0.0, freq_hz.max(f_lo)],
                    vec![-inputs_max, -inputs_max, f_lo],
                    vec![inputs_max, inputs_max, freq_hz + 1.5 * df],
                    vec![0.01 * inputs_max, 0.01 * inputs_max, freq_hz.max(1.0)],
                )
            }
        })
    }

    /// Scaled `1/2 SSR` on the training window with `effects`.
    pub(super) fn train_cost(&self, effects: &[Effect]) -> Option<f64> {
        let sim = self.simulate_samples(effects, self.train_len).ok()?;
        Some(0.5 * ssr(&self.residuals(&sim, &self.train)))
    }

    /// A one-parameter effect refined `levels` times on a grid of 7 log-spaced values
    /// between the neighbours (on its current grid) of its best value.
    pub(super) fn refine_on_grids(
        &self,
        base: &[Effect],
        e: &Effect,
        b: &Bounds,
        levels: usize,
    ) -> Effect {
        let mut grid = b.grid.clone();
        let mut best = e.clone();
        for _ in 0..levels {
            let v = best.parameters[0];
            let k = grid
                .iter()
                .enumerate()
                .min_by(|x, y| (x.1 - v).abs().total_cmp(&(y.1 - v).abs()))
                .map_or(0, |(k, _)| k);
            let lo = grid[k.saturating_sub(1)].max(1e-300);
            let hi = grid[(k + 1).min(grid.len() - 1)];
            grid = (0..7)
                .map(|i| lo * (hi / lo).powf(i as f64 / 6.0))
                .collect();
            let scored: Vec<(f64, f64)> = grid
                .par_iter()
                .filter_map(|v| {
                    let mut with = base.to_vec();
                    with.push(Effect {
                        parameters: vec![*v],
                        ..e.clone()
                    });
                    self.train_cost(&with).map(|c| (*v, c))
                })
                .collect();
            if let Some((v, _)) = scored.into_iter().min_by(|a, b| a.1.total_cmp(&b.1)) {
                best.parameters = vec![v];
            }
        }
        best
    }

    /// Fit the parameters of `free` (with `fixed` effects in the model too) on the
    /// training window.
    pub(super) fn fit(
        &self,
        fixed: &[Effect],
        free: &[Effect],
        boxes: &[Bounds],
        iterations: usize,
    ) -> Result<(Vec<Effect>, Fit)> {
        let mut p0 = Vec::new();
        let (mut lo, mut hi, mut typ) = (Vec::new(), Vec::new(), Vec::new());
        for (e, b) in free.iter().zip(boxes) {
            for k in 0..e.parameters.len() {
                p0.push(e.parameters[k].clamp(b.lo[k], b.hi[k]));
                lo.push(b.lo[k]);
                hi.push(b.hi[k]);
                typ.push(b.typical[k]);
            }
        }
        let build = |p: &[f64]| -> Vec<Effect> {
            let mut out: Vec<Effect> = fixed.to_vec();
            let mut k = 0;
            for e in free {
                let n = e.parameters.len();
                out.push(Effect {
                    parameters: p[k..k + n].to_vec(),
                    ..e.clone()
                });
                k += n;
            }
            out
        };
        let fit = levenberg_marquardt(
            |p: &[f64]| {
                let sim = self.simulate_samples(&build(p), self.train_len)?;
                Ok(self.residuals(&sim, &self.train))
            },
            &p0,
            &lo,
            &hi,
            &typ,
            &LmSettings {
                max_iterations: iterations,
                // differences over 1e-3 of a parameter's size: event-driven models
                // (backlash, friction) are only piecewise smooth in their parameters,
                // and an event located to 1e-10 s makes smaller differences noise
                fd_relative: 1e-3,
                ..LmSettings::default()
            },
        )?;
        let effects = build(&fit.p)[fixed.len()..].to_vec();
        Ok((effects, fit))
    }
}

/// Start, bounds, typical magnitudes of an effect's parameters.
#[derive(Debug, Clone, Default)]
pub(super) struct Bounds {
    pub(super) start: Vec<f64>,
    pub(super) lo: Vec<f64>,
    pub(super) hi: Vec<f64>,
    pub(super) typical: Vec<f64>,
    /// Screening values of a one-parameter effect (log-spaced over its plausible
    /// range; empty: screen by Levenberg-Marquardt iterations instead).
    pub(super) grid: Vec<f64>,
    /// Starts tried before those iterations (the best one is iterated from): for
    /// costs with many minima, such as in the angle of a defective tooth or the
    /// frequency of a mode.
    pub(super) scan: Vec<Vec<f64>>,
}

impl Bounds {
    pub(super) fn new(start: Vec<f64>, lo: Vec<f64>, hi: Vec<f64>, typical: Vec<f64>) -> Self {
        Bounds {
            start,
            lo,
            hi,
            typical,
            grid: vec![],
            scan: vec![],
        }
    }

    /// Names (from `names`) of the parameters of `values` that sit on a bound of the
    /// box: within `1e-6` of its width from `lo` or `hi`. A fit that ends there has
    /// not found an interior optimum: the data ask for a value the box excludes (a
    /// stiffness scale at 0.1 x), or for no effect at all (a friction at 0).
    pub(super) fn at_bound(&self, values: &[f64], names: &[&str]) -> Vec<String> {
        values
            .iter()
            .zip(self.lo.iter().zip(&self.hi))
            .zip(names)
            .filter(|((v, (lo, hi)), _)| {
                let tol = 1e-6 * (*hi - *lo).abs();
                *hi > *lo && ((*v - *lo).abs() <= tol || (*hi - *v).abs() <= tol)
            })
            .map(|(_, n)| n.to_string())
            .collect()
    }

    /// With `points` log-spaced screening values from `a` to `b`.
    pub(super) fn with_grid(mut self, a: f64, b: f64, points: usize) -> Self {
        self.grid = (0..points)
            .map(|i| a * (b / a).powf(i as f64 / (points - 1) as f64))
            .collect();
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameters_on_their_box_bounds_are_named() {
        let b = Bounds::new(
            vec![1.0, 0.0],
            vec![0.1, 0.0],
            vec![10.0, 5.0],
            vec![1.0, 1.0],
        );
        assert!(b.at_bound(&[1.0, 2.0], &["scale", "c"]).is_empty());
        assert_eq!(b.at_bound(&[0.1, 2.0], &["scale", "c"]), vec!["scale"]);
        assert_eq!(
            b.at_bound(&[0.1 + 5e-6, 5.0], &["scale", "c"]),
            vec!["scale", "c"]
        );
        // 1e-4 of the width inside is not on it
        assert!(b
            .at_bound(&[10.0 - 1e-3, 0.001], &["scale", "c"])
            .is_empty());
    }
}
