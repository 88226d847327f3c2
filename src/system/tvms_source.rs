//! A gear pair's mesh stiffness table from its `tvms` source (the tooth-contact
//! model, a table written by `gearflex ste`, the ISO 6336 stand-in, a constant, a
//! stiffness or STE table given in place).

use super::model::TvmsSpec;
use crate::error::{Error, Result};
use crate::tooth::geometry::PairGeometry;
use crate::tooth::iso6336;
use crate::tooth::tvms::TvmsTable;

/// Build the mesh stiffness table of a pair.
pub fn build_tvms(
    spec: &TvmsSpec,
    geom: &PairGeometry,
    what: &str,
    base_dir: Option<&std::path::Path>,
) -> Result<TvmsTable> {
    let resolve = |f: &str| match base_dir {
        Some(d) => d.join(f),
        None => std::path::PathBuf::from(f),
    };
    match spec {
        TvmsSpec::PotentialEnergy {
            pair_file,
            torques_nm,
            samples,
        } => {
            use crate::tooth::tables::{standard_pair_file, PairFile};
            let mut pf = match pair_file {
                Some(f) => {
                    let pf = if f == "builtin:seed004_pair" {
                        PairFile::parse(
                            crate::tooth::tables::SEED004_PAIR_TOML,
                            "<built-in seed004_pair.toml>",
                        )?
                    } else if f == "builtin:seed004_pair_fe_gear" {
                        PairFile::parse(
                            crate::tooth::tables::SEED004_PAIR_FE_GEAR_TOML,
                            "<built-in seed004_pair_fe_gear.toml>",
                        )?
                    } else {
                        PairFile::load(&resolve(f))?
                    };
                    if pf.pinion.teeth != geom.z1
                        || pf.gear.teeth != geom.z2
                        || (pf.module_m - geom.module_m).abs() > 1e-9 * geom.module_m
                    {
                        return Err(Error::param(
                            format!("{what}.tvms.pair_file"),
                            format!(
                                "{f}: teeth {}/{} and module {} m do not match the pair's {}/{} and {} m",
                                pf.pinion.teeth, pf.gear.teeth, pf.module_m, geom.z1, geom.z2, geom.module_m
                            ),
                        ));
                    }
                    pf
                }
                None => standard_pair_file(
                    geom.z1,
                    geom.z2,
                    geom.module_m,
                    geom.pressure_angle_rad.to_degrees(),
                    geom.helix_angle_rad.to_degrees(),
                    geom.face_width_m,
                ),
            };
            if let Some(n) = samples {
                pf.positions = Some(*n);
            }
            let (_, t) = pf
                .compute(torques_nm)
                .map_err(|e| Error::param(format!("{what}.tvms"), format!("tooth contact: {e}")))?;
            t.tvms(format!(
                "potential-energy TVMS ({what}: eps_alpha = {:.3}, torques {:?} N m)",
                t.contact_ratio, t.torques_nm
            ))
        }
        TvmsSpec::SteJson { file } => crate::tooth::tables::read_json(&resolve(file)),
        TvmsSpec::Iso6336Standin { samples } => {
            Ok(iso6336::standin_table(geom, samples.unwrap_or(200).max(4)))
        }
        TvmsSpec::Constant { stiffness_n_per_m } => {
            let k = *stiffness_n_per_m;
            if !(k > 0.0 && k.is_finite()) {
                return Err(Error::param(
                    format!("{what}.tvms.stiffness_n_per_m"),
                    "must be positive",
                ));
            }
            Ok(TvmsTable::constant(k))
        }
        TvmsSpec::Table {
            positions,
            torques_nm,
            stiffness_n_per_m,
        } => TvmsTable::new(
            positions.clone(),
            torques_nm.clone(),
            stiffness_n_per_m.clone(),
            format!("table ({what})"),
        ),
        TvmsSpec::SteTable {
            positions,
            torques_nm,
            ste_m,
        } => TvmsTable::from_ste(
            positions.clone(),
            torques_nm.clone(),
            ste_m,
            geom.base_radii_m()[0],
            format!("STE table via Eq. 6 ({what})"),
        ),
    }
}
