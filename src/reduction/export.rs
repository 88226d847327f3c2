//! Export and import of reduced bodies.
//!
//! - **Matrix Market** (`K.mtx`, `M.mtx`, coordinate real general, written and
//!   read by sprs) plus `dofs.json` naming each row (`B2_1.ux` ... `q1`...),
//!   the master positions [m] and couplings.
//! - **Nastran DMIG** punch cards (`body.dmig`), large-field format: matrices
//!   `KAAX` and `MAAX`, symmetric (IFO = 6), real double (TIN = 2), upper
//!   triangle. Master `k` is GRID `k + 1` with components 1-6; modal
//!   coordinate `q_j` is SPOINT `1000 + j`, component 0. Values carry 9
//!   significant digits (a 16-character field). The GRID* cards of the masters
//!   (basic system, [m]) and the SPOINT card of the modal coordinates come first.
//!
//! Units are SI (N, m, kg, s): set Nastran/Adams/Simpack units accordingly.

use super::guyan::{MasterInfo, ReducedBody};
use crate::error::{Error, Result};
use crate::fe::coupling::CouplingKind;
use crate::io::write_text_atomic;
use crate::linalg::Matrix;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

#[derive(Serialize, Deserialize)]
struct DofFile {
    units: String,
    masters: Vec<MasterJson>,
    n_modes: usize,
    dofs: Vec<String>,
    fixed_interface_hz: Vec<f64>,
}

#[derive(Serialize, Deserialize)]
struct MasterJson {
    name: String,
    position_m: [f64; 3],
    coupling: String,
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |e| Error::Io {
        path: path.display().to_string(),
        source: e,
    }
}

fn to_csmat(a: &Matrix) -> sprs::CsMat<f64> {
    let mut t = sprs::TriMat::new((a.nrows(), a.ncols()));
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            if a[(i, j)] != 0.0 {
                t.add_triplet(i, j, a[(i, j)]);
            }
        }
    }
    t.to_csc()
}

fn check_finite(a: &Matrix, what: &str) -> Result<()> {
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            if !a[(i, j)].is_finite() {
                return Err(Error::Numerical(format!(
                    "{what}[{i},{j}] is not finite; nothing written"
                )));
            }
        }
    }
    Ok(())
}

/// Write `K.mtx`, `M.mtx`, `dofs.json` and `body.dmig` into `dir`.
pub fn write_reduced(body: &ReducedBody, dir: &Path) -> Result<()> {
    check_finite(&body.stiffness, "K")?;
    check_finite(&body.mass, "M")?;
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    for (name, m) in [("K.mtx", &body.stiffness), ("M.mtx", &body.mass)] {
        let path = dir.join(name);
        let tmp = dir.join(format!("{name}.partial"));
        sprs::io::write_matrix_market(&tmp, &to_csmat(m)).map_err(io(&tmp))?;
        std::fs::rename(&tmp, &path).map_err(io(&path))?;
    }
    let dofs = DofFile {
        units: "SI: N, m, kg, s, rad".into(),
        masters: body
            .masters
            .iter()
            .map(|m| MasterJson {
                name: m.name.clone(),
                position_m: m.position_m,
                coupling: match m.kind {
                    CouplingKind::Rbe2 => "rbe2".into(),
                    CouplingKind::Rbe3 => "rbe3".into(),
                },
            })
            .collect(),
        n_modes: body.n_modes,
        dofs: body.dof_labels(),
        fixed_interface_hz: body.fixed_interface_hz.clone(),
    };
    write_text_atomic(
        &dir.join("dofs.json"),
        &serde_json::to_string_pretty(&dofs).expect("serialisable"),
    )?;
    write_text_atomic(&dir.join("body.dmig"), &to_dmig(body))?;
    Ok(())
}

/// Read a body written by [`write_reduced`] (Matrix Market + `dofs.json`).
/// The basis is not stored: `basis` is empty.
pub fn read_reduced(dir: &Path) -> Result<ReducedBody> {
    let jpath = dir.join("dofs.json");
    let text = std::fs::read_to_string(&jpath).map_err(io(&jpath))?;
    let dofs: DofFile = serde_json::from_str(&text).map_err(|e| Error::ModelFile {
        file: jpath.display().to_string(),
        reason: e.to_string(),
    })?;
    let n = dofs.dofs.len();
    if n != 6 * dofs.masters.len() + dofs.n_modes {
        return Err(Error::ModelFile {
            file: jpath.display().to_string(),
            reason: format!(
                "{n} DOF labels for {} masters and {} modes",
                dofs.masters.len(),
                dofs.n_modes
            ),
        });
    }
    let read = |name: &str| -> Result<Matrix> {
        let p = dir.join(name);
        let t: sprs::TriMat<f64> =
            sprs::io::read_matrix_market(&p).map_err(|e| Error::ModelFile {
                file: p.display().to_string(),
                reason: e.to_string(),
            })?;
        if t.rows() != n || t.cols() != n {
            return Err(Error::ModelFile {
                file: p.display().to_string(),
                reason: format!(
                    "matrix is {}x{}, dofs.json names {n} DOFs",
                    t.rows(),
                    t.cols()
                ),
            });
        }
        let mut m = Matrix::zeros(n, n);
        for (v, (i, j)) in t.triplet_iter() {
            if !v.is_finite() {
                return Err(Error::ModelFile {
                    file: p.display().to_string(),
                    reason: format!("entry ({}, {}) is not finite", i + 1, j + 1),
                });
            }
            m[(i, j)] += *v;
        }
        Ok(m)
    };
    let masters = dofs
        .masters
        .iter()
        .map(|m| {
            Ok(MasterInfo {
                name: m.name.clone(),
                position_m: m.position_m,
                kind: CouplingKind::from_name(&m.coupling).ok_or_else(|| Error::ModelFile {
                    file: jpath.display().to_string(),
                    reason: format!("master `{}`: coupling `{}`", m.name, m.coupling),
                })?,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(ReducedBody {
        masters,
        n_modes: dofs.n_modes,
        stiffness: read("K.mtx")?,
        mass: read("M.mtx")?,
        basis: Matrix::zeros(0, 0),
        fixed_interface_hz: dofs.fixed_interface_hz,
    })
}

fn grid_of(dof: usize, n_masters: usize) -> (u64, u32) {
    if dof < 6 * n_masters {
        ((dof / 6 + 1) as u64, (dof % 6 + 1) as u32)
    } else {
        ((1000 + dof - 6 * n_masters + 1) as u64, 0)
    }
}

/// A value in a 16-character Nastran double field, e.g. `-1.234567890D+08`.
fn fmt_d(v: f64) -> String {
    if v == 0.0 {
        return format!("{:>16}", "0.0D+00");
    }
    let e = v.abs().log10().floor() as i32;
    let mut mant = v / 10f64.powi(e);
    let mut e = e;
    // guard against 9.9999999995 rounding to 10
    if format!("{:.8}", mant.abs()).starts_with("10") {
        mant /= 10.0;
        e += 1;
    }
    let s = format!(
        "{:.8}D{}{:02}",
        mant,
        if e < 0 { '-' } else { '+' },
        e.abs()
    );
    format!("{s:>16}")
}

/// A coordinate in a 16-character Nastran real field (`-1.23456789E-02`).
fn fmt_e(v: f64) -> String {
    format!("{:>16}", fmt_d(v).trim().replace('D', "E"))
}

/// DMIG punch text for `KAAX` and `MAAX`, with the GRID* and SPOINT cards of the
/// points they connect.
pub fn to_dmig(body: &ReducedBody) -> String {
    let nm = body.masters.len();
    let mut s = String::new();
    let _ = writeln!(s, "$ gearflex reduced body, SI units (N, m, kg, s). GRID k = master k, SPOINT 1000+j = modal q_j");
    // the points the matrices connect, as bulk-data cards, so that the file can be
    // included as it is: one large-field GRID* per master (basic system, [m]) and the
    // SPOINTs of the modal coordinates
    for (k, m) in body.masters.iter().enumerate() {
        let _ = writeln!(s, "$ GRID {} = master {}", k + 1, m.name);
        let _ = writeln!(
            s,
            "{:<8}{:>16}{:>16}{}{}",
            "GRID*",
            k + 1,
            "",
            fmt_e(m.position_m[0]),
            fmt_e(m.position_m[1])
        );
        let _ = writeln!(s, "{:<8}{}{:>16}", "*", fmt_e(m.position_m[2]), "");
    }
    if body.n_modes > 0 {
        let _ = writeln!(
            s,
            "{:<8}{:>8}{:>8}{:>8}",
            "SPOINT",
            1001,
            "THRU",
            1000 + body.n_modes
        );
    }
    for (name, a) in [("KAAX", &body.stiffness), ("MAAX", &body.mass)] {
        let _ = writeln!(
            s,
            "{:<8}{:<8}{:>8}{:>8}{:>8}{:>8}",
            "DMIG", name, 0, 6, 2, 0
        );
        for j in 0..a.ncols() {
            let (gj, cj) = grid_of(j, nm);
            let _ = writeln!(s, "{:<8}{:<16}{:>16}{:>16}", "DMIG*", name, gj, cj);
            for i in 0..=j {
                let v = a[(i, j)];
                if v != 0.0 {
                    let (gi, ci) = grid_of(i, nm);
                    let _ = writeln!(s, "{:<8}{:>16}{:>16}{}", "*", gi, ci, fmt_d(v));
                }
            }
        }
    }
    s
}

/// Parse DMIG text (large-field, as written by [`to_dmig`] or a Nastran punch):
/// returns the named symmetric matrices, with DOFs ordered by (grid, component).
pub fn parse_dmig(text: &str, file: &str) -> Result<Vec<(String, Vec<(u64, u32)>, Matrix)>> {
    let err = |ln: usize, r: String| Error::mesh(format!("{file}:{ln}"), r);
    let field = |line: &str, a: usize, b: usize| -> String {
        line.get(a..b.min(line.len()))
            .unwrap_or("")
            .trim()
            .to_string()
    };
    let mut mats: Vec<(String, Vec<(u64, u32, u64, u32, f64)>)> = vec![];
    let mut col: Option<(u64, u32)> = None;
    // inside a GRID* card: its `*` continuation belongs to it, not to a DMIG column
    let mut in_grid = false;
    for (i, line) in text.lines().enumerate() {
        let ln = i + 1;
        if line.starts_with('$') || line.trim().is_empty() {
            continue;
        }
        if line.starts_with("GRID") || line.starts_with("SPOINT") {
            in_grid = line.starts_with("GRID*");
            col = None;
            continue;
        }
        if in_grid && line.starts_with('*') {
            in_grid = false;
            continue;
        }
        in_grid = false;
        if line.starts_with("DMIG*") {
            let name = field(line, 8, 24);
            let gj = field(line, 24, 40)
                .parse::<u64>()
                .map_err(|_| err(ln, "DMIG* column card: bad GJ".into()))?;
            let cj = field(line, 40, 56)
                .parse::<u32>()
                .map_err(|_| err(ln, "DMIG* column card: bad CJ".into()))?;
            if !mats.iter().any(|m| m.0 == name) {
                return Err(err(
                    ln,
                    format!("column of matrix `{name}` before its DMIG header"),
                ));
            }
            col = Some((gj, cj));
            let _ = name;
        } else if line.starts_with("DMIG") {
            let name = field(line, 8, 16);
            let ifo = field(line, 24, 32);
            if ifo != "6" {
                return Err(err(
                    ln,
                    format!("matrix `{name}`: IFO = {ifo}; only symmetric (6) is read"),
                ));
            }
            mats.push((name, vec![]));
            col = None;
        } else if line.starts_with('*') {
            let (gj, cj) =
                col.ok_or_else(|| err(ln, "continuation line without a DMIG* column card".into()))?;
            let gi = field(line, 8, 24)
                .parse::<u64>()
                .map_err(|_| err(ln, "bad GI".into()))?;
            let ci = field(line, 24, 40)
                .parse::<u32>()
                .map_err(|_| err(ln, "bad CI".into()))?;
            let v = field(line, 40, 56)
                .replace(['D', 'd'], "E")
                .parse::<f64>()
                .map_err(|_| err(ln, format!("bad value `{}`", field(line, 40, 56))))?;
            if !v.is_finite() {
                return Err(err(ln, "value is not finite".into()));
            }
            mats.last_mut().unwrap().1.push((gj, cj, gi, ci, v));
        } else {
            return Err(err(ln, format!("unexpected card `{}`", field(line, 0, 8))));
        }
    }
    let mut out = vec![];
    for (name, entries) in mats {
        let mut dofs: Vec<(u64, u32)> = entries
            .iter()
            .flat_map(|e| [(e.0, e.1), (e.2, e.3)])
            .collect();
        dofs.sort_unstable();
        dofs.dedup();
        let n = dofs.len();
        let mut m = Matrix::zeros(n, n);
        for (gj, cj, gi, ci, v) in entries {
            let j = dofs.binary_search(&(gj, cj)).unwrap();
            let i = dofs.binary_search(&(gi, ci)).unwrap();
            m[(i, j)] = v;
            m[(j, i)] = v;
        }
        out.push((name, dofs, m));
    }
    Ok(out)
}
