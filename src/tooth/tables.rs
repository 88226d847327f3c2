//! STE/TVMS tables on disk: the pair file read by `gearflex ste`, the CSV and
//! JSON it writes, the JSON the mesh spring reads back (`tvms = {kind =
//! "ste_json", file = ...}`), and the plots.
//!
//! Pair file (TOML, SI units, unknown keys rejected):
//!
//! ```toml
//! module_m = 2.625e-3
//! pressure_angle_deg = 20.0
//! helix_angle_deg = 0.0          # optional
//! face_width_m = 0.025
//! youngs_modulus_pa = 200e9      # optional, default steel
//! poisson_ratio = 0.3            # optional
//! positions = 100                # optional, per mesh cycle
//! slices = 1                     # optional, across the face (helical default 40)
//! body_compliance_m_per_n = 0.0  # optional, a gear body outside the FE model
//! extended_contact = false       # optional, pairs outside A-E join under load
//! body_coupling = false          # optional, the bodies' rotation in series
//! [pinion]
//! teeth = 19                     # + profile_shift, addendum_coeff, dedendum_coeff,
//! [gear]                         #   root_fillet_coeff, tip_relief_m,
//! teeth = 100                    #   tip_relief_length_m, bore_radius_m, foundation
//! ```

use super::compliance::Elastic;
use super::involute::{GearSpec, Pair, PairSpec};
use super::ste::{compute, SteOptions, SteTable};
use super::tvms::TvmsTable;
use crate::error::{Error, Result};
use crate::io::write_text_atomic;
use crate::signal::plot::{line_plot, points_plot, Series};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The seed-004 pair file (`models/seed004_pair.toml`), `builtin:seed004_pair`.
pub const SEED004_PAIR_TOML: &str = include_str!("../../models/seed004_pair.toml");

/// The seed-004 pair without the gear's foundation term, for a model whose gear body
/// is an FE body that gives it (`models/seed004_pair_fe_gear.toml`),
/// `builtin:seed004_pair_fe_gear`.
pub const SEED004_PAIR_FE_GEAR_TOML: &str = include_str!("../../models/seed004_pair_fe_gear.toml");

/// Contents of a pair file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PairFile {
    /// Normal module [m].
    pub module_m: f64,
    /// Normal pressure angle [deg].
    pub pressure_angle_deg: f64,
    /// Helix angle [deg].
    #[serde(default)]
    pub helix_angle_deg: f64,
    /// Face width [m].
    pub face_width_m: f64,
    /// Operating centre distance [m] (default: zero backlash).
    pub centre_distance_m: Option<f64>,
    /// Young's modulus [Pa] (default 200e9).
    pub youngs_modulus_pa: Option<f64>,
    /// Poisson's ratio (default 0.3).
    pub poisson_ratio: Option<f64>,
    /// Mesh positions per cycle (default 100).
    pub positions: Option<usize>,
    /// Slices across the face width (default 1 spur, 40 helical).
    pub slices: Option<usize>,
    /// Series body compliance along the line of action [m/N] (default 0).
    pub body_compliance_m_per_n: Option<f64>,
    /// Extended contact ([`SteOptions::extended_contact`]; default false).
    #[serde(default)]
    pub extended_contact: bool,
    /// Body coupling ([`SteOptions::body_coupling`]; default false).
    #[serde(default)]
    pub body_coupling: bool,
    /// Pinion.
    pub pinion: GearSpec,
    /// Gear.
    pub gear: GearSpec,
}

/// Mesh positions per cycle a pair file may ask for (10 000 take minutes per torque).
pub const MAX_POSITIONS: usize = 10_000;
/// Slices across the face width a pair file may ask for.
pub const MAX_SLICES: usize = 1000;

impl PairFile {
    /// Parse TOML text; `file` names the source in errors (with line and column).
    pub fn parse(text: &str, file: &str) -> Result<Self> {
        crate::io::parse_toml(text, file)
    }
    /// Read a pair file.
    pub fn load(path: &Path) -> Result<Self> {
        crate::io::load_toml(path)
    }
    /// The pair geometry.
    pub fn spec(&self) -> PairSpec {
        PairSpec {
            module_m: self.module_m,
            pressure_angle_deg: self.pressure_angle_deg,
            helix_angle_deg: self.helix_angle_deg,
            face_width_m: self.face_width_m,
            centre_distance_m: self.centre_distance_m,
            pinion: self.pinion.clone(),
            gear: self.gear.clone(),
        }
    }
    /// Material (default steel, 200 GPa, 0.3).
    pub fn elastic(&self) -> Result<Elastic> {
        let e = self.youngs_modulus_pa.unwrap_or(200e9);
        let nu = self.poisson_ratio.unwrap_or(0.3);
        if !(e > 0.0 && e.is_finite()) {
            return Err(Error::param("youngs_modulus_pa", "must be positive"));
        }
        if !(nu > -1.0 && nu < 0.5) {
            return Err(Error::param("poisson_ratio", "must lie in (-1, 0.5)"));
        }
        Ok(Elastic { e_pa: e, nu })
    }
    /// Build the pair and compute its table at these pinion torques [N m].
    pub fn compute(&self, torques_nm: &[f64]) -> Result<(Pair, SteTable)> {
        let pair = Pair::new(&self.spec())?;
        let mut o = SteOptions::for_pair(&pair);
        if let Some(n) = self.positions {
            if !(4..=MAX_POSITIONS).contains(&n) {
                return Err(Error::param(
                    "positions",
                    format!("{n} mesh positions per cycle: give 4 to {MAX_POSITIONS} (each is a contact solve per torque)"),
                ));
            }
            o.positions = n;
        }
        if let Some(n) = self.slices {
            if !(1..=MAX_SLICES).contains(&n) {
                return Err(Error::param(
                    "slices",
                    format!("{n} slices across the face: give 1 to {MAX_SLICES}"),
                ));
            }
            o.slices = n;
        }
        if let Some(c) = self.body_compliance_m_per_n {
            o.body_compliance_m_per_n = c;
        }
        o.extended_contact = self.extended_contact;
        o.body_coupling = self.body_coupling;
        let t = compute(&pair, self.elastic()?, torques_nm, o)?;
        Ok((pair, t))
    }
}

/// Per-torque summary: torque, mean normal mesh stiffness, mean and
/// peak-to-peak STE (what `gearflex ste --json` prints).
pub fn torque_summary(t: &SteTable, i: usize) -> serde_json::Value {
    serde_json::json!({
        "torque_nm": t.torques_nm[i],
        "mean_mesh_stiffness_n_per_m": t.mean_stiffness(i),
        "ste_mean_m": t.ste_mean(i),
        "ste_peak_to_peak_m": t.ste_peak_to_peak(i),
    })
}

/// The JSON document `gearflex ste` writes: the summary of each torque plus
/// its rows.
pub fn to_json(pair: &Pair, t: &SteTable) -> serde_json::Value {
    let torques: Vec<serde_json::Value> = (0..t.torques_nm.len())
        .map(|i| {
            let mut v = torque_summary(t, i);
            v["ste_m"] = serde_json::json!(t.ste_m[i]);
            v["k_n_per_m"] = serde_json::json!(t.k_n_per_m[i]);
            v["loaded_pairs"] = serde_json::json!(t.loaded_pairs[i]);
            v
        })
        .collect();
    serde_json::json!({
        "format": "gearflex-ste-1",
        "contact_ratio": t.contact_ratio,
        "overlap_ratio": t.overlap_ratio,
        "pinion_base_radius_m": t.rb1_m,
        "base_helix_angle_rad": t.beta_b,
        "path_of_contact_m": pair.g_alpha,
        "single_contact_fraction": pair.single_contact_fraction(),
        "base_pitch_m": pair.p_bt,
        "centre_distance_m": pair.a,
        "backlash_normal_m": pair.backlash_n,
        "working_pressure_angle_deg": pair.alpha_wt.to_degrees(),
        "positions": t.positions,
        "per_torque": torques,
        "warnings": warnings(pair),
        "k_n_note": "k_n: mesh stiffness along the tooth normal; STE along the transverse line of action; k_n = T / (r_b1 STE cos^2 beta_b)",
    })
}

/// Warnings about the model's validity for this pair (Sainsot's fit extrapolated).
pub fn warnings(pair: &Pair) -> Vec<String> {
    ["pinion", "gear"]
        .iter()
        .zip(&pair.gears)
        .filter(|(_, g)| g.foundation)
        .filter_map(|(w, g)| super::compliance::sainsot_warning(g, w))
        .collect()
}

/// Write `ste.csv`, `ste.json`, `ste_vs_position.png`, `ste_p2p_vs_torque.png`
/// into `dir` (each written whole under a temporary name, then renamed).
pub fn write(pair: &Pair, t: &SteTable, dir: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| Error::Io {
        path: dir.display().to_string(),
        source: e,
    })?;
    let mut files = vec![];
    let mut csv = String::from("mesh_position");
    for tq in &t.torques_nm {
        csv.push_str(&format!(
            ",ste_m_at_{tq}nm,k_n_per_m_at_{tq}nm,loaded_pairs_at_{tq}nm"
        ));
    }
    csv.push('\n');
    for (p, q) in t.positions.iter().enumerate() {
        csv.push_str(&format!("{q}"));
        for i in 0..t.torques_nm.len() {
            csv.push_str(&format!(
                ",{:.6e},{:.6e},{}",
                t.ste_m[i][p], t.k_n_per_m[i][p], t.loaded_pairs[i][p]
            ));
        }
        csv.push('\n');
    }
    let f = dir.join("ste.csv");
    write_text_atomic(&f, &csv)?;
    files.push(f);
    let f = dir.join("ste.json");
    let text = serde_json::to_string_pretty(&to_json(pair, t))
        .map_err(|e| Error::Numerical(format!("JSON: {e}")))?;
    write_text_atomic(&f, &text)?;
    files.push(f);
    let um: Vec<Vec<f64>> = t
        .ste_m
        .iter()
        .map(|r| r.iter().map(|x| x * 1e6).collect())
        .collect();
    let labels: Vec<String> = t.torques_nm.iter().map(|q| format!("{q} N m")).collect();
    let series: Vec<Series> = um
        .iter()
        .zip(&labels)
        .map(|(y, l)| Series {
            label: l,
            x: &t.positions,
            y,
        })
        .collect();
    let f = dir.join("ste_vs_position.png");
    line_plot(
        &f,
        &format!(
            "Loaded static transmission error (eps_alpha = {:.3}, eps_beta = {:.3})",
            t.contact_ratio, t.overlap_ratio
        ),
        "mesh position [fraction of a mesh cycle]",
        "STE along the line of action [um]",
        &series,
    )?;
    files.push(f);
    let p2p: Vec<(f64, f64)> = (0..t.torques_nm.len())
        .map(|i| (t.torques_nm[i], t.ste_peak_to_peak(i) * 1e6))
        .collect();
    let f = dir.join("ste_p2p_vs_torque.png");
    points_plot(
        &f,
        "Peak-to-peak STE vs pinion torque",
        "pinion torque [N m]",
        "STE peak-to-peak [um]",
        &[("peak-to-peak", &p2p)],
    )?;
    files.push(f);
    Ok(files)
}

/// Read a `ste.json` written by [`write`] as the mesh spring's table (normal
/// stiffness vs position and torque).
pub fn read_json(path: &Path) -> Result<TvmsTable> {
    let what = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
        path: what.clone(),
        source: e,
    })?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| Error::ModelFile {
        file: what.clone(),
        reason: format!("not JSON: {e}"),
    })?;
    let bad = |r: &str| Error::ModelFile {
        file: what.clone(),
        reason: r.to_string(),
    };
    if v["format"] != "gearflex-ste-1" {
        return Err(bad(
            "`format` is not \"gearflex-ste-1\" (write it with `gearflex ste`)",
        ));
    }
    let nums = |x: &serde_json::Value, name: &str| -> Result<Vec<f64>> {
        x.as_array()
            .ok_or_else(|| bad(&format!("`{name}` must be an array of numbers")))?
            .iter()
            .enumerate()
            .map(|(i, e)| {
                e.as_f64()
                    .ok_or_else(|| bad(&format!("`{name}[{i}]` is not a number")))
            })
            .collect()
    };
    let positions = nums(&v["positions"], "positions")?;
    let per = v["per_torque"]
        .as_array()
        .ok_or_else(|| bad("`per_torque` must be an array"))?;
    let mut torques = vec![];
    let mut rows = vec![];
    for (i, e) in per.iter().enumerate() {
        torques.push(
            e["torque_nm"]
                .as_f64()
                .ok_or_else(|| bad(&format!("`per_torque[{i}].torque_nm` missing")))?,
        );
        rows.push(nums(
            &e["k_n_per_m"],
            &format!("per_torque[{i}].k_n_per_m"),
        )?);
    }
    TvmsTable::new(
        positions,
        torques,
        rows,
        format!("potential-energy STE table {what}"),
    )
    .map_err(|e| bad(&e.to_string()))
}

/// A pair file for the standard gears of a system gear pair.
pub fn standard_pair_file(
    z1: u32,
    z2: u32,
    module_m: f64,
    pressure_angle_deg: f64,
    helix_angle_deg: f64,
    face_width_m: f64,
) -> PairFile {
    PairFile {
        module_m,
        pressure_angle_deg,
        helix_angle_deg,
        face_width_m,
        centre_distance_m: None,
        youngs_modulus_pa: None,
        poisson_ratio: None,
        positions: None,
        slices: None,
        body_compliance_m_per_n: None,
        extended_contact: false,
        body_coupling: false,
        pinion: GearSpec::standard(z1),
        gear: GearSpec::standard(z2),
    }
}
