//! Torsional model graphs (issue 5, first part): inertias, shafts and couplings,
//! geared shafts and rigid gear pairs, assembled into `M`, `C`, `K` and analysed for
//! natural frequencies and mode shapes. Angles are absolute [rad], one per inertia.
//!
//! - A shaft or coupling between inertias `a` and `b` with stiffness `k` [N m/rad] and
//!   damping `c` [N m s/rad] and speed ratio `r` (default 1: `b` turns `r` times as fast
//!   as `a`, the gear at `a`'s end) stores `k (r theta_a - theta_b)^2 / 2`: its twist is
//!   measured on the `b` side.
//! - A rigid gear pair `driver -> driven` with ratio `n` (the driven turns `n` times as
//!   fast, sense of rotation not tracked, as in torsional practice) is the constraint
//!   `theta_driven = n theta_driver`; constrained inertias are eliminated by the
//!   transformation `theta = T phi`, `M_r = T^T M T`, `K_r = T^T K T` (the same
//!   congruence as seed 004 Eq. 3).
//! - External damping to ground per inertia [N m s/rad].
//!
//! Natural frequencies: `K_r phi = omega^2 M_r phi`.

use crate::error::{Error, Result};
use crate::linalg::{congruence, generalized_eigen, Matrix};
use serde::Deserialize;

/// An inertia (disc, rotor, gear).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InertiaSpec {
    /// Name.
    pub name: String,
    /// Polar moment of inertia [kg m^2].
    pub inertia_kg_m2: f64,
    /// Viscous damping to ground [N m s/rad].
    #[serde(default)]
    pub damping_nm_s_per_rad: f64,
}

/// A shaft or coupling between two inertias.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShaftSpec {
    /// Name.
    pub name: String,
    /// The two inertias `[a, b]`.
    pub between: [String; 2],
    /// Torsional stiffness [N m/rad].
    pub stiffness_nm_per_rad: f64,
    /// Torsional damping [N m s/rad].
    #[serde(default)]
    pub damping_nm_s_per_rad: f64,
    /// Speed ratio `omega_b / omega_a` of a geared shaft (default 1).
    #[serde(default = "one")]
    pub ratio: f64,
}

fn one() -> f64 {
    1.0
}

/// A rigid gear pair.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GearPairSpec {
    /// Name.
    pub name: String,
    /// Driving inertia.
    pub driver: String,
    /// Driven inertia.
    pub driven: String,
    /// Speed ratio `omega_driven / omega_driver` [-] (> 0).
    pub ratio: f64,
}

/// A torsional model file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorsionalSpec {
    /// Case name.
    pub name: String,
    /// Inertias.
    pub inertias: Vec<InertiaSpec>,
    /// Shafts and couplings.
    #[serde(default)]
    pub shafts: Vec<ShaftSpec>,
    /// Rigid gear pairs.
    #[serde(default)]
    pub gears: Vec<GearPairSpec>,
}

/// The assembled model.
#[derive(Debug, Clone)]
pub struct TorsionalModel {
    /// Inertia names (the full coordinates).
    pub names: Vec<String>,
    /// Full mass, damping and stiffness matrices (one DOF per inertia).
    pub mass: Matrix,
    /// Damping [N m s/rad].
    pub damping: Matrix,
    /// Stiffness [N m/rad].
    pub stiffness: Matrix,
    /// `theta = T phi`: full from independent coordinates.
    pub transform: Matrix,
    /// The inertia each independent coordinate is (the constraint's root).
    pub independent: Vec<usize>,
}

impl TorsionalSpec {
    /// Parse TOML; `file` names the source in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self> {
        crate::system::model::parse_toml(text, file)
    }
}

impl TorsionalModel {
    /// Check and assemble: inertias > 0 and named once; shafts between two known,
    /// different inertias with `k > 0`, `c >= 0`, `ratio > 0`; gear pairs with
    /// `ratio > 0` whose loops are consistent (the product of ratios round a loop is 1).
    pub fn new(spec: &TorsionalSpec) -> Result<Self> {
        let n = spec.inertias.len();
        if n == 0 {
            return Err(Error::param("inertias", "at least one inertia"));
        }
        for (i, j) in spec.inertias.iter().enumerate() {
            let p = format!("inertias[{i}] ({})", j.name);
            if spec.inertias[..i].iter().any(|o| o.name == j.name) {
                return Err(Error::param(p, "duplicate name"));
            }
            if !(j.inertia_kg_m2 > 0.0 && j.inertia_kg_m2.is_finite()) {
                return Err(Error::param(
                    format!("{p}.inertia_kg_m2"),
                    format!("must be > 0, got {}", j.inertia_kg_m2),
                ));
            }
            if !(j.damping_nm_s_per_rad >= 0.0 && j.damping_nm_s_per_rad.is_finite()) {
                return Err(Error::param(
                    format!("{p}.damping_nm_s_per_rad"),
                    "must be >= 0",
                ));
            }
        }
        let index = |name: &str, by: String| -> Result<usize> {
            spec.inertias
                .iter()
                .position(|j| j.name == name)
                .ok_or_else(|| Error::UnknownName {
                    kind: "inertia",
                    name: name.to_string(),
                    by,
                })
        };
        let mut mass = Matrix::zeros(n, n);
        let mut damping = Matrix::zeros(n, n);
        let mut stiffness = Matrix::zeros(n, n);
        for (i, j) in spec.inertias.iter().enumerate() {
            mass[(i, i)] = j.inertia_kg_m2;
            damping[(i, i)] += j.damping_nm_s_per_rad;
        }
        for (s, sh) in spec.shafts.iter().enumerate() {
            let p = format!("shafts[{s}] ({})", sh.name);
            let a = index(&sh.between[0], p.clone())?;
            let b = index(&sh.between[1], p.clone())?;
            if a == b {
                return Err(Error::param(p, "joins an inertia to itself"));
            }
            if !(sh.stiffness_nm_per_rad > 0.0 && sh.stiffness_nm_per_rad.is_finite()) {
                return Err(Error::param(
                    format!("{p}.stiffness_nm_per_rad"),
                    "must be > 0",
                ));
            }
            if !(sh.damping_nm_s_per_rad >= 0.0 && sh.damping_nm_s_per_rad.is_finite()) {
                return Err(Error::param(
                    format!("{p}.damping_nm_s_per_rad"),
                    "must be >= 0",
                ));
            }
            if !(sh.ratio > 0.0 && sh.ratio.is_finite()) {
                return Err(Error::param(format!("{p}.ratio"), "must be > 0"));
            }
            // energy k (r theta_a - theta_b)^2 / 2
            let r = sh.ratio;
            for (m, v) in [
                (&mut stiffness, sh.stiffness_nm_per_rad),
                (&mut damping, sh.damping_nm_s_per_rad),
            ] {
                m[(a, a)] += v * r * r;
                m[(b, b)] += v;
                m[(a, b)] -= v * r;
                m[(b, a)] -= v * r;
            }
        }
        // rigid gears: each inertia expressed as ratio x its root's angle
        let mut root: Vec<(usize, f64)> = (0..n).map(|i| (i, 1.0)).collect();
        fn find(root: &mut Vec<(usize, f64)>, i: usize) -> (usize, f64) {
            let (p, f) = root[i];
            if p == i {
                return (i, 1.0);
            }
            let (r, g) = find(root, p);
            root[i] = (r, f * g);
            (r, f * g)
        }
        for (g, gp) in spec.gears.iter().enumerate() {
            let p = format!("gears[{g}] ({})", gp.name);
            let a = index(&gp.driver, format!("{p}.driver"))?;
            let b = index(&gp.driven, format!("{p}.driven"))?;
            if a == b {
                return Err(Error::param(p, "driver and driven are the same inertia"));
            }
            if !(gp.ratio > 0.0 && gp.ratio.is_finite()) {
                return Err(Error::param(format!("{p}.ratio"), "must be > 0"));
            }
            let (ra, fa) = find(&mut root, a); // theta_a = fa theta_ra
            let (rb, fb) = find(&mut root, b); // theta_b = fb theta_rb
            if ra == rb {
                // theta_b must equal ratio theta_a: fb = ratio fa
                if ((fb / (gp.ratio * fa)) - 1.0).abs() > 1e-9 {
                    return Err(Error::param(
                        p,
                        format!(
                            "closes a loop of gear pairs with inconsistent ratios: the loop already \
                             makes `{}` turn {:.6} times as fast as `{}`, this pair says {:.6}",
                            gp.driven,
                            fb / fa,
                            gp.driver,
                            gp.ratio
                        ),
                    ));
                }
                continue;
            }
            // attach rb under ra: theta_rb = (ratio fa / fb) theta_ra
            root[rb] = (ra, gp.ratio * fa / fb);
        }
        let mut independent = Vec::new();
        let mut col = vec![usize::MAX; n];
        for i in 0..n {
            if find(&mut root, i).0 == i {
                col[i] = independent.len();
                independent.push(i);
            }
        }
        let mut transform = Matrix::zeros(n, independent.len());
        for i in 0..n {
            let (r, f) = find(&mut root, i);
            transform[(i, col[r])] = f;
        }
        Ok(TorsionalModel {
            names: spec.inertias.iter().map(|j| j.name.clone()).collect(),
            mass,
            damping,
            stiffness,
            transform,
            independent,
        })
    }

    /// Reduced matrices `(M_r, C_r, K_r)` in the independent coordinates.
    pub fn reduced(&self) -> (Matrix, Matrix, Matrix) {
        (
            congruence(&self.transform, &self.mass),
            congruence(&self.transform, &self.damping),
            congruence(&self.transform, &self.stiffness),
        )
    }

    /// Undamped natural frequencies [Hz], ascending (rigid-body modes ~0), and the mode
    /// shapes in the full coordinates (one column per mode, mass-normalised).
    pub fn modes(&self) -> Result<(Vec<f64>, Matrix)> {
        let (m, _, k) = self.reduced();
        let basis = generalized_eigen(&k, &m)?;
        let shapes = &self.transform * &basis.shapes;
        Ok((basis.frequencies_hz(), shapes))
    }
}
