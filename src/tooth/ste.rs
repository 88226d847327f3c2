//! Loaded static transmission error (STE) and time-varying mesh stiffness tables
//! from the tooth compliances of [`super::compliance`].
//!
//! Mesh position `q` in [0, 1) is the fraction of a mesh cycle since a tooth pair
//! entered contact at A; the pairs in contact sit at `s = (q + k) p_bt`,
//! `k = 0, 1, ...`, while `s <= g_alpha` along the path of contact. A helical
//! face is cut into `n` transverse slices of width `b/n` (thin-slice model, no
//! coupling between slices), slice `j` at axial position `z_j` shifted along the
//! path by `z_j tan beta_b`.
//!
//! Load sharing by deflection compatibility: every contact `i` (pair x slice) has
//! compliance `c_i` [m/N] and an initial separation `e_i` [m] (the tip reliefs of
//! both flanks, along the line of action); under the transverse force
//! `F = T / r_b1` all contacts share one approach `delta`:
//! `F_i = max(0, (delta - e_i) / c_i)`, `sum F_i = F`. The STE is `delta` along the
//! transverse line of action [m]; the mesh stiffness of seed 004 Eq. 6 is
//! `k_t = T / (r_b1 STE)` (a secant stiffness that carries the relief), and the
//! stiffness along the tooth normal, which the mesh spring of the system uses, is
//! `k_n = k_t / cos^2 beta_b`.

use super::compliance::{pair as pair_compliance, Elastic};
use super::involute::Pair;
use super::tvms::TvmsTable;
use crate::error::{Error, Result};

/// Options of an STE computation.
#[derive(Debug, Clone, Copy)]
pub struct SteOptions {
    /// Mesh positions per cycle (default 100).
    pub positions: usize,
    /// Slices across the face width (default 1 for spur, 40 for helical).
    pub slices: usize,
    /// Extra series compliance of the gear bodies along the line of action
    /// [m/N] (a body that is not an FE body of the system; 0 when it is).
    pub body_compliance_m_per_n: f64,
    /// Extended contact: the tooth pair before A and the one after E join the load
    /// sharing with their rigid-body separation
    /// ([`Pair::outside_separation_m`]) as initial separation, so that under load
    /// more pairs carry than `eps_alpha` says (default false).
    pub extended_contact: bool,
    /// Body coupling: the rigid-rotation part of each gear's foundation is taken out
    /// of every pair's compliance and put in series with all of them (default
    /// false). Below the teeth a gear is an annulus `r_int..r_f` held at its bore;
    /// the zeroth Fourier term of its deflection under the pair forces is a rotation
    /// set by the total torque alone (plane elasticity: `theta = T (1/r_int^2 -
    /// 1/r_f^2) / (4 pi G b)`), so along the line of action
    /// `c_0 = r_b^2 (1/r_int^2 - 1/r_f^2) / (4 pi G b)` [m/N] per gear. Sainsot's
    /// per-tooth foundation term holds it for a tooth loaded alone; with two pairs
    /// loaded, each pair also turns the body under the other, which independent
    /// pairs miss: `delta = (c_i - c_0) F_i + c_0 F`.
    pub body_coupling: bool,
}

impl SteOptions {
    /// Defaults for this pair.
    pub fn for_pair(p: &Pair) -> Self {
        SteOptions {
            positions: 100,
            slices: if p.beta > 0.0 { 40 } else { 1 },
            body_compliance_m_per_n: 0.0,
            extended_contact: false,
            body_coupling: false,
        }
    }
}

/// STE and mesh stiffness over one mesh cycle, one row per torque.
#[derive(Debug, Clone)]
pub struct SteTable {
    /// Mesh positions, fractions of a cycle in [0, 1).
    pub positions: Vec<f64>,
    /// Pinion torques [N m].
    pub torques_nm: Vec<f64>,
    /// STE along the transverse line of action [m], `ste_m[t][p]`.
    pub ste_m: Vec<Vec<f64>>,
    /// Mesh stiffness along the tooth normal [N/m], `k_n[t][p]`.
    pub k_n_per_m: Vec<Vec<f64>>,
    /// Number of tooth pairs carrying load (spur: per position; helical: mean
    /// over slices), `loaded_pairs[t][p]`.
    pub loaded_pairs: Vec<Vec<f64>>,
    /// Transverse contact ratio and overlap ratio [-].
    pub contact_ratio: f64,
    /// Overlap ratio [-].
    pub overlap_ratio: f64,
    /// Pinion base radius [m] (Eq. 6).
    pub rb1_m: f64,
    /// Base helix angle [rad].
    pub beta_b: f64,
}

impl SteTable {
    /// Mean of `k_n` over the cycle at torque row `t` [N/m].
    pub fn mean_stiffness(&self, t: usize) -> f64 {
        mean(&self.k_n_per_m[t])
    }
    /// Peak-to-peak STE at torque row `t` [m].
    pub fn ste_peak_to_peak(&self, t: usize) -> f64 {
        let r = &self.ste_m[t];
        r.iter().cloned().fold(f64::MIN, f64::max) - r.iter().cloned().fold(f64::MAX, f64::min)
    }
    /// Mean STE at torque row `t` [m].
    pub fn ste_mean(&self, t: usize) -> f64 {
        mean(&self.ste_m[t])
    }
    /// The table as the mesh spring reads it (normal stiffness vs position and torque).
    pub fn tvms(&self, label: String) -> Result<TvmsTable> {
        TvmsTable::new(
            self.positions.clone(),
            self.torques_nm.clone(),
            self.k_n_per_m.clone(),
            label,
        )
    }
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// Approach `delta` [m] and the number of loaded contacts for total force `f` [N]
/// over contacts `(c_i [m/N], e_i [m])`.
pub fn share_load(contacts: &mut [(f64, f64)], f: f64) -> (f64, usize) {
    contacts.sort_by(|a, b| a.1.partial_cmp(&b.1).unwrap_or(std::cmp::Ordering::Equal));
    let (mut sum_k, mut sum_ke) = (0.0, 0.0);
    for m in 0..contacts.len() {
        let (c, e) = contacts[m];
        sum_k += 1.0 / c;
        sum_ke += e / c;
        let delta = (f + sum_ke) / sum_k;
        if m + 1 == contacts.len() || delta <= contacts[m + 1].1 {
            return (delta, m + 1);
        }
    }
    (f64::NAN, 0)
}

/// Rigid-rotation compliance of both gear bodies along the line of action [m/N]:
/// `sum r_b^2 (1/r_int^2 - 1/r_f^2) / (4 pi G b)`, `G = E / (2 (1 + nu))` (the
/// torsion of an annulus held at its bore, the same in plane stress and plane
/// strain); see [`SteOptions::body_coupling`]. A gear without the foundation term
/// ([`super::involute::GearSpec::foundation`] false) has none here either.
pub fn body_rotation_compliance(pair: &Pair, mat: Elastic) -> f64 {
    let g = mat.e_pa / (2.0 * (1.0 + mat.nu));
    pair.gears
        .iter()
        .filter(|r| r.foundation)
        .map(|r| {
            r.r_b.powi(2) * (1.0 / r.r_int.powi(2) - 1.0 / r.r_f.powi(2))
                / (4.0 * std::f64::consts::PI * g * pair.b)
        })
        .sum()
}

/// Compute the STE table of `pair` for pinion torques [N m] (each > 0).
pub fn compute(
    pair: &Pair,
    mat: Elastic,
    torques_nm: &[f64],
    opts: SteOptions,
) -> Result<SteTable> {
    if torques_nm.is_empty() {
        return Err(Error::param("torques", "give at least one torque"));
    }
    for (i, t) in torques_nm.iter().enumerate() {
        if !(*t > 0.0 && t.is_finite()) {
            return Err(Error::param(
                format!("torques[{i}]"),
                format!("must be positive [N m], got {t}"),
            ));
        }
    }
    if opts.positions < 4 {
        return Err(Error::param("positions", "at least 4 per mesh cycle"));
    }
    if opts.slices == 0 {
        return Err(Error::param("slices", "at least 1"));
    }
    if !(opts.body_compliance_m_per_n >= 0.0) {
        return Err(Error::param("body_compliance_m_per_n", "must be >= 0"));
    }
    let n = opts.slices;
    let w = pair.b / n as f64;
    let rb1 = pair.gears[0].r_b;
    let positions: Vec<f64> = (0..opts.positions)
        .map(|i| i as f64 / opts.positions as f64)
        .collect();
    // contact compliances on a fine grid of the path, per slice width, reused
    let n_grid = 600;
    let grid: Vec<f64> = (0..=n_grid)
        .map(|i| pair_compliance(pair, pair.g_alpha * i as f64 / n_grid as f64, w, mat))
        .collect();
    let c_at = |s: f64| {
        let u = (s / pair.g_alpha * n_grid as f64).clamp(0.0, n_grid as f64);
        let i = (u.floor() as usize).min(n_grid - 1);
        let f = u - i as f64;
        grid[i] * (1.0 - f) + grid[i + 1] * f
    };
    let c_0 = if opts.body_coupling {
        body_rotation_compliance(pair, mat)
    } else {
        0.0
    };
    // each contact's share of it: the slice's foundation holds the rotation of a
    // body of the slice's width
    let c_0_slice = c_0 * n as f64;
    if opts.body_coupling {
        let lowest = grid.iter().cloned().fold(f64::MAX, f64::min);
        if !(lowest > c_0_slice) {
            return Err(Error::param(
                "body_coupling",
                format!("the bodies' rigid-rotation compliance {c_0:.3e} m/N exceeds a pair's compliance; check bore_radius_m"),
            ));
        }
    }
    let cos2 = pair.beta_b.cos().powi(2);
    let mut ste = vec![];
    let mut kn = vec![];
    let mut loaded = vec![];
    for &t in torques_nm {
        let f = t / rb1;
        let mut row_s = Vec::with_capacity(positions.len());
        let mut row_k = Vec::with_capacity(positions.len());
        let mut row_n = Vec::with_capacity(positions.len());
        for &q in &positions {
            let mut contacts = vec![];
            for j in 0..n {
                let zj = (j as f64 + 0.5) * w;
                let s0 = (q * pair.p_bt + zj * pair.beta_b.tan()).rem_euclid(pair.p_bt);
                let mut s = s0;
                while s <= pair.g_alpha {
                    contacts.push((c_at(s) - c_0_slice, pair.relief_m(s)));
                    s += pair.p_bt;
                }
                if opts.extended_contact {
                    // the pair after E and the one before A, at their end-point compliance
                    for so in [s, s0 - pair.p_bt] {
                        if let Some(e) = pair.outside_separation_m(so) {
                            contacts.push((c_at(so) - c_0_slice, e));
                        }
                    }
                }
            }
            if contacts.is_empty() {
                return Err(Error::Numerical(format!(
                    "no tooth pair in contact at mesh position {q}"
                )));
            }
            let (delta, m) = share_load(&mut contacts, f);
            let delta = delta + f * (opts.body_compliance_m_per_n + c_0);
            if !(delta > 0.0 && delta.is_finite()) {
                return Err(Error::Numerical(format!(
                    "STE not positive at mesh position {q}, torque {t} N m"
                )));
            }
            row_s.push(delta);
            row_k.push(f / delta / cos2);
            row_n.push(m as f64 / n as f64);
        }
        ste.push(row_s);
        kn.push(row_k);
        loaded.push(row_n);
    }
    Ok(SteTable {
        positions,
        torques_nm: torques_nm.to_vec(),
        ste_m: ste,
        k_n_per_m: kn,
        loaded_pairs: loaded,
        contact_ratio: pair.eps_alpha,
        overlap_ratio: pair.eps_beta,
        rb1_m: rb1,
        beta_b: pair.beta_b,
    })
}
