//! Seed 000's energy-based equivalent damping of a reducer (Eqs. 2-7): the damping
//! that dissipates the vibratory power lost between the input and the output end.
//!
//! With the fluctuations about the means `dT_1 = T_1 - mean T_1`, `dw_1 = w_1 - mean
//! w_1` (input end), `dT_2`, `dw_2` (output end) and the relative speed `dw_21 = i dw_2
//! - dw_1` (`i = w_1 / w_2`, Eq. 6),
//!
//! `c_e = (rms(dT_2 dw_2) - rms(dT_1 dw_1)) / rms(dw_21 dw_21)` [N m s/rad] (Eq. 7),
//!
//! referred to the input side. The torques are internal torques at the two ends
//! [N m], the speeds [rad/s], all sampled at the same times.

use crate::error::{Error, Result};

/// The mean-power form of the same balance, the starting estimate gearflex uses:
/// `c_e = (mean(T_1 w_1) - mean(T_2 w_2)) / mean(w_21^2)` [N m s/rad] with
/// `w_21 = w_1 - i w_2`, the input torque and speed `(t1, w1)` and the output ones
/// `(t2, w2)` at the reducer's two ends (powers in the same sense: in at 1, out at 2)
/// and the ratio `i = w_1 / w_2`. Over a window long against the reducer's periods
/// the stored energy's change averages out and the power lost is the damper's
/// `c_e w_21^2`. Seed 000's Eq. 7 takes rms values of the fluctuating products
/// instead, which are not dissipated powers (an rms is positive whichever way the
/// power flows); on our signals it gave values of either sign (see docs/drivetrains.md).
pub fn mean_power_damping(
    t1: &[f64],
    w1: &[f64],
    t2: &[f64],
    w2: &[f64],
    ratio: f64,
) -> Result<f64> {
    let n = common_length(t1, w1, t2, w2)?;
    let p_in = (0..n).map(|k| t1[k] * w1[k]).sum::<f64>() / n as f64;
    let p_out = (0..n).map(|k| t2[k] * w2[k]).sum::<f64>() / n as f64;
    let d = (0..n).map(|k| (w1[k] - ratio * w2[k]).powi(2)).sum::<f64>() / n as f64;
    if !(d > 0.0) {
        return Err(Error::param("equivalent damping", "no relative speed"));
    }
    Ok((p_in - p_out) / d)
}

/// The common length of the four signals (an error unless they share one of at
/// least 2 samples).
fn common_length(t1: &[f64], w1: &[f64], t2: &[f64], w2: &[f64]) -> Result<usize> {
    let n = t1.len();
    if n < 2 || w1.len() != n || t2.len() != n || w2.len() != n {
        return Err(Error::param(
            "equivalent damping",
            "four signals of one common length (at least 2 samples)",
        ));
    }
    Ok(n)
}

fn rms(x: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for v in x {
        s += v * v;
        n += 1;
    }
    (s / n.max(1) as f64).sqrt()
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len().max(1) as f64
}

/// Eq. 7 from the input torque and speed `(t1, w1)` and the output torque and speed
/// `(t2, w2)`; `ratio` is `i = w_1 / w_2` (None: from the mean speeds).
pub fn energy_equivalent_damping(
    t1: &[f64],
    w1: &[f64],
    t2: &[f64],
    w2: &[f64],
    ratio: Option<f64>,
) -> Result<f64> {
    let n = common_length(t1, w1, t2, w2)?;
    let (mt1, mw1, mt2, mw2) = (mean(t1), mean(w1), mean(t2), mean(w2));
    let i = match ratio {
        Some(r) => r,
        None => {
            if mw2 == 0.0 {
                return Err(Error::param(
                    "equivalent damping",
                    "the output does not turn: give the ratio",
                ));
            }
            mw1 / mw2
        }
    };
    let p2 = rms((0..n).map(|k| (t2[k] - mt2) * (w2[k] - mw2)));
    let p1 = rms((0..n).map(|k| (t1[k] - mt1) * (w1[k] - mw1)));
    let d = rms((0..n).map(|k| {
        let r = i * (w2[k] - mw2) - (w1[k] - mw1);
        r * r
    }));
    if !(d > 0.0) {
        return Err(Error::param(
            "equivalent damping",
            "no relative speed fluctuation",
        ));
    }
    Ok((p2 - p1) / d)
}
