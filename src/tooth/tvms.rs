//! Time-varying mesh stiffness (TVMS) tables indexed by mesh position and torque.
//!
//! Seed 004, Eq. 6: `k = T / (r_b STE)` [N/m], with T the pinion torque [N m], `r_b`
//! the pinion base radius [m] and STE the loaded static transmission error measured
//! along the line of action [m]. Values between table points are found by bilinear
//! interpolation: periodic linear in mesh position (fraction of a mesh cycle, 0..1),
//! linear in torque, clamped outside the torque range.

use crate::error::{Error, Result};

/// A TVMS table `k(position, torque)`.
#[derive(Debug, Clone)]
pub struct TvmsTable {
    /// Mesh positions as fractions of one mesh cycle, ascending in [0, 1).
    pub positions: Vec<f64>,
    /// Pinion torques [N m], ascending.
    pub torques_nm: Vec<f64>,
    /// `stiffness_n_per_m[t][p]` [N/m].
    pub stiffness_n_per_m: Vec<Vec<f64>>,
    /// Free text shown in every output (for example "stand-in: ISO 6336 ...").
    pub label: String,
}

impl TvmsTable {
    /// Build from a static transmission error table via Eq. 6:
    /// `ste_m[t][p]` [m] at pinion torques `torques_nm` (all > 0), base radius `rb1_m` [m].
    pub fn from_ste(
        positions: Vec<f64>,
        torques_nm: Vec<f64>,
        ste_m: &[Vec<f64>],
        rb1_m: f64,
        label: String,
    ) -> Result<Self> {
        let mut k = Vec::with_capacity(torques_nm.len());
        for (i, (t, row)) in torques_nm.iter().zip(ste_m).enumerate() {
            if !(*t > 0.0) {
                return Err(Error::param(
                    format!("ste.torques_nm[{i}]"),
                    "torques for an STE table must be > 0",
                ));
            }
            let mut kr = Vec::with_capacity(row.len());
            for (j, s) in row.iter().enumerate() {
                if !(*s > 0.0 && s.is_finite()) {
                    return Err(Error::param(
                        format!("ste.ste_m[{i}][{j}]"),
                        "must be positive and finite",
                    ));
                }
                kr.push(t / (rb1_m * s));
            }
            k.push(kr);
        }
        Self::new(positions, torques_nm, k, label)
    }

    /// Validate and build.
    pub fn new(
        positions: Vec<f64>,
        torques_nm: Vec<f64>,
        stiffness: Vec<Vec<f64>>,
        label: String,
    ) -> Result<Self> {
        if positions.is_empty() || torques_nm.is_empty() {
            return Err(Error::param(
                "tvms",
                "table needs at least one position and one torque",
            ));
        }
        for (i, w) in positions.windows(2).enumerate() {
            if !(w[1] > w[0]) {
                return Err(Error::param(
                    format!("tvms.positions[{}]", i + 1),
                    "positions must ascend strictly",
                ));
            }
        }
        if positions[0] < 0.0 || *positions.last().unwrap() >= 1.0 {
            return Err(Error::param(
                "tvms.positions",
                "positions are fractions of a mesh cycle in [0, 1)",
            ));
        }
        for (i, w) in torques_nm.windows(2).enumerate() {
            if !(w[1] > w[0]) {
                return Err(Error::param(
                    format!("tvms.torques_nm[{}]", i + 1),
                    "torques must ascend strictly",
                ));
            }
        }
        if stiffness.len() != torques_nm.len() {
            return Err(Error::param(
                "tvms.stiffness_n_per_m",
                format!(
                    "has {} rows, expected one per torque ({})",
                    stiffness.len(),
                    torques_nm.len()
                ),
            ));
        }
        for (i, row) in stiffness.iter().enumerate() {
            if row.len() != positions.len() {
                return Err(Error::param(
                    format!("tvms.stiffness_n_per_m[{i}]"),
                    format!(
                        "has {} values, expected one per position ({})",
                        row.len(),
                        positions.len()
                    ),
                ));
            }
            for (j, v) in row.iter().enumerate() {
                if !(*v > 0.0 && v.is_finite()) {
                    return Err(Error::param(
                        format!("tvms.stiffness_n_per_m[{i}][{j}]"),
                        "must be positive and finite",
                    ));
                }
            }
        }
        Ok(TvmsTable {
            positions,
            torques_nm,
            stiffness_n_per_m: stiffness,
            label,
        })
    }

    /// A single/double-contact wave, independent of torque: `k_single` [N/m] for a share
    /// `2 - eps` of the mesh cycle, `k_double` for `eps - 1`, double contact starting at
    /// position 0, with linear ramps of `ramp_cycles` centred on the transitions (the
    /// ramps keep the mean), sampled at `n` positions per cycle.
    pub fn single_double_wave(
        k_single: f64,
        k_double: f64,
        contact_ratio: f64,
        ramp_cycles: f64,
        n: usize,
        label: String,
    ) -> Self {
        let dz = (contact_ratio - 1.0).clamp(0.0, 1.0);
        let positions: Vec<f64> = (0..n).map(|i| i as f64 / n as f64).collect();
        let h = 0.5 * ramp_cycles;
        // fraction of double contact: ramps centred at q = 0 (up) and q = dz (down)
        let row: Vec<f64> = positions
            .iter()
            .map(|&p| {
                let q = if p > 0.5 * (1.0 + dz) { p - 1.0 } else { p };
                let up = ((q + h) / (2.0 * h)).clamp(0.0, 1.0);
                let down = ((dz + h - q) / (2.0 * h)).clamp(0.0, 1.0);
                k_single + (k_double - k_single) * up.min(down)
            })
            .collect();
        TvmsTable {
            positions,
            torques_nm: vec![0.0],
            stiffness_n_per_m: vec![row],
            label,
        }
    }

    /// A constant stiffness `k` [N/m].
    pub fn constant(k_n_per_m: f64) -> Self {
        TvmsTable {
            positions: vec![0.0],
            torques_nm: vec![0.0],
            stiffness_n_per_m: vec![vec![k_n_per_m]],
            label: format!("constant {k_n_per_m:.4e} N/m"),
        }
    }

    fn row_at(&self, row: &[f64], pos: f64) -> f64 {
        let n = self.positions.len();
        if n == 1 {
            return row[0];
        }
        let p = pos.rem_euclid(1.0);
        // find interval [p_i, p_{i+1}) periodically (positions ascend strictly): the
        // last i with p_i <= p, or the last point when p is below the first (a wrap).
        // Guessed from the grid's spacing and walked to (exact on an even grid, a few
        // steps on another; a binary search here was 15 % of a geared chain's run)
        let ps = &self.positions;
        let (first, last) = (ps[0], ps[n - 1]);
        let i = if p < first || p >= last {
            n - 1
        } else {
            let guess = ((p - first) / (last - first) * (n - 1) as f64) as usize;
            let mut i = guess.min(n - 2);
            while ps[i] > p {
                i -= 1; // stops: ps[0] <= p
            }
            while ps[i + 1] <= p {
                i += 1; // stops: ps[n - 1] > p
            }
            i
        };
        let (p0, k0) = (self.positions[i], row[i]);
        let (p1, k1) = if i + 1 < n {
            (self.positions[i + 1], row[i + 1])
        } else {
            (self.positions[0] + 1.0, row[0])
        };
        let pp = if p < p0 { p + 1.0 } else { p };
        k0 + (k1 - k0) * (pp - p0) / (p1 - p0)
    }

    /// Stiffness [N/m] at mesh position `pos` (cycles; any real, wrapped) and pinion torque [N m].
    pub fn stiffness(&self, pos: f64, torque_nm: f64) -> f64 {
        let nt = self.torques_nm.len();
        if nt == 1 {
            return self.row_at(&self.stiffness_n_per_m[0], pos);
        }
        let t = torque_nm
            .abs()
            .clamp(self.torques_nm[0], self.torques_nm[nt - 1]);
        let j = self
            .torques_nm
            .iter()
            .rposition(|&x| x <= t)
            .unwrap()
            .min(nt - 2);
        let w = (t - self.torques_nm[j]) / (self.torques_nm[j + 1] - self.torques_nm[j]);
        let a = self.row_at(&self.stiffness_n_per_m[j], pos);
        let b = self.row_at(&self.stiffness_n_per_m[j + 1], pos);
        a + w * (b - a)
    }

    /// Mean over the mesh cycle at a torque [N/m] (trapezoidal on the periodic samples
    /// of the piecewise-linear interpolant, exact for it).
    pub fn mean_stiffness(&self, torque_nm: f64) -> f64 {
        let n = 2000;
        (0..n)
            .map(|i| self.stiffness((i as f64 + 0.5) / n as f64, torque_nm))
            .sum::<f64>()
            / n as f64
    }
}
