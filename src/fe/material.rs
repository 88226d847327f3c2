//! Isotropic linear-elastic material for solid elements.

use crate::error::{Error, Result};

/// Isotropic linear elasticity: Young's modulus [Pa], Poisson ratio [-], density [kg/m^3].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Isotropic {
    /// E [Pa].
    pub youngs_modulus_pa: f64,
    /// nu [-], in (-1, 0.5).
    pub poisson_ratio: f64,
    /// rho [kg/m^3].
    pub density_kg_m3: f64,
}

impl Isotropic {
    /// Steel of seed 004: E = 200 GPa, nu = 0.3, rho = 7800 kg/m^3.
    pub const STEEL: Isotropic = Isotropic {
        youngs_modulus_pa: 200e9,
        poisson_ratio: 0.3,
        density_kg_m3: 7800.0,
    };

    /// Checked constructor.
    pub fn new(youngs_modulus_pa: f64, poisson_ratio: f64, density_kg_m3: f64) -> Result<Self> {
        let m = Isotropic {
            youngs_modulus_pa,
            poisson_ratio,
            density_kg_m3,
        };
        m.validate("material")?;
        Ok(m)
    }

    /// Reject non-physical values, naming `what`.
    pub fn validate(&self, what: &str) -> Result<()> {
        if !(self.youngs_modulus_pa > 0.0 && self.youngs_modulus_pa.is_finite()) {
            return Err(Error::param(
                format!("{what}.youngs_modulus_pa"),
                "must be > 0",
            ));
        }
        if !(self.poisson_ratio > -1.0 && self.poisson_ratio < 0.5) {
            return Err(Error::param(
                format!("{what}.poisson_ratio"),
                "must be in (-1, 0.5)",
            ));
        }
        if !(self.density_kg_m3 > 0.0 && self.density_kg_m3.is_finite()) {
            return Err(Error::param(format!("{what}.density_kg_m3"), "must be > 0"));
        }
        Ok(())
    }

    /// Shear modulus `G = E / (2 (1 + nu))` [Pa].
    pub fn shear_modulus_pa(&self) -> f64 {
        self.youngs_modulus_pa / (2.0 * (1.0 + self.poisson_ratio))
    }

    /// Lame's first parameter `lambda = E nu / ((1 + nu)(1 - 2 nu))` [Pa].
    pub fn lame_lambda_pa(&self) -> f64 {
        let (e, nu) = (self.youngs_modulus_pa, self.poisson_ratio);
        e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
    }
}
