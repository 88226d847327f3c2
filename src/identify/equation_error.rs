//! Equation-error calibration of viscous dampings: with every inertia's angle and
//! speed measured, the equations of motion are linear in the dampings,
//!
//! `J_i alpha_i - f_i + (K theta)_i = - sum_e c_e g_e,i(omega)`,
//!
//! where `alpha` is the angular acceleration (central differences of the measured
//! speeds), `f` the applied torques, `K` the shafts' stiffness, and `g_e` the damping
//! pattern of element `e`: a shaft between `a` and `b` gives `omega_a - omega_b` on
//! `a` and its negative on `b`; a damper to ground gives `omega_i` on `i`. Stacked over
//! all samples and inertias this is `A c = b`, solved as the bounded least squares
//! `min |A c - b|^2, c >= 0` (a QP, [`crate::calibrate::bounded_lsq`]). It needs
//! models of inertias and shafts only (no gears or meshes, whose constraint or
//! contact forces are not measured) and is the quick estimate before an output-error
//! fit.

use crate::calibrate::bounded_lsq;
use crate::error::{Error, Result};
use crate::torsional::{TorsionalSpec, GROUND};

/// A fitted damping: the element (a shaft, or an inertia for its damping to ground)
/// and its coefficient [N m s/rad].
#[derive(Debug, Clone, PartialEq)]
pub struct Damping {
    /// Shaft or inertia name.
    pub element: String,
    /// [N m s/rad].
    pub c_nm_s_per_rad: f64,
}

/// Fit every shaft's damping and every inertia's damping to ground of `spec` to the
/// measured `angles_rad[i]`, `speeds_rad_s[i]` of its inertias and the applied
/// torques `applied_nm[i]` [N m], all sampled every `dt_s`.
pub fn fit_dampings(
    spec: &TorsionalSpec,
    dt_s: f64,
    angles_rad: &[Vec<f64>],
    speeds_rad_s: &[Vec<f64>],
    applied_nm: &[Vec<f64>],
) -> Result<Vec<Damping>> {
    if !spec.gears.is_empty() || !spec.meshes.is_empty() || !spec.planetary.is_empty() {
        return Err(Error::param(
            "equation-error fit",
            "only inertias and shafts: gears and meshes carry forces that are not measured",
        ));
    }
    let n = spec.inertias.len();
    if angles_rad.len() != n || speeds_rad_s.len() != n || applied_nm.len() != n {
        return Err(Error::param(
            "equation-error fit",
            format!("one angle, speed and torque signal per inertia ({n})"),
        ));
    }
    let m = speeds_rad_s[0].len();
    if m < 3
        || speeds_rad_s
            .iter()
            .chain(angles_rad)
            .chain(applied_nm)
            .any(|x| x.len() != m)
    {
        return Err(Error::param(
            "equation-error fit",
            "signals of one common length, at least 3 samples",
        ));
    }
    let index = |name: &str| spec.inertias.iter().position(|j| j.name == name);
    let shafts: Vec<(Option<usize>, Option<usize>, f64)> = spec
        .shafts
        .iter()
        .map(|s| {
            let a = if s.between[0] == GROUND {
                None
            } else {
                index(&s.between[0])
            };
            let b = if s.between[1] == GROUND {
                None
            } else {
                index(&s.between[1])
            };
            (a, b, s.stiffness_nm_per_rad)
        })
        .collect();
    let unknowns = shafts.len() + n;
    let mut a_rows = Vec::new();
    let mut rhs = Vec::new();
    for k in 1..m - 1 {
        for i in 0..n {
            let alpha = (speeds_rad_s[i][k + 1] - speeds_rad_s[i][k - 1]) / (2.0 * dt_s);
            let mut b = spec.inertias[i].inertia_kg_m2 * alpha - applied_nm[i][k];
            let mut row = vec![0.0; unknowns];
            for (s, (sa, sb, ks)) in shafts.iter().enumerate() {
                let th = |x: &Option<usize>| x.map_or(0.0, |j| angles_rad[j][k]);
                let om = |x: &Option<usize>| x.map_or(0.0, |j| speeds_rad_s[j][k]);
                let (strain, rate) = (th(sa) - th(sb), om(sa) - om(sb));
                if *sa == Some(i) {
                    b += ks * strain;
                    row[s] = -rate;
                } else if *sb == Some(i) {
                    b -= ks * strain;
                    row[s] = rate;
                }
            }
            row[shafts.len() + i] = -speeds_rad_s[i][k];
            a_rows.extend(row);
            rhs.push(b);
        }
    }
    let lo = vec![0.0; unknowns];
    let hi = vec![f64::INFINITY; unknowns];
    let c = bounded_lsq(&a_rows, &rhs, &lo, &hi)?;
    Ok(spec
        .shafts
        .iter()
        .map(|s| s.name.clone())
        .chain(spec.inertias.iter().map(|j| j.name.clone()))
        .zip(c)
        .map(|(element, c)| Damping {
            element,
            c_nm_s_per_rad: c,
        })
        .collect())
}
