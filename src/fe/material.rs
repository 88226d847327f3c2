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

    /// Reject non-physical values, naming `what` ([`check_solid`]).
    pub fn validate(&self, what: &str) -> Result<()> {
        check_solid(
            self.youngs_modulus_pa,
            self.poisson_ratio,
            self.density_kg_m3,
            what,
        )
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

/// Young's moduli accepted [Pa]: from elastomers (1e6) up to 1e25, far above
/// diamond (1.2e12) so that "rigid" limit models (x1e8 steel) pass, and below where the
/// stiffness matrices overflow or swamp the masses. A modulus in MPa (2e5 for steel,
/// 7e4 for aluminium) is refused with that hint.
pub const YOUNGS_MODULUS_RANGE_PA: (f64, f64) = (1e6, 1e25);
/// Densities accepted [kg/m^3]: 1e-6 (a "massless" limit part) to 1e8. A density in
/// t/mm^3 (7.85e-9 for steel, as mm-unit FE models write it) is refused with that hint.
pub const DENSITY_RANGE_KG_M3: (f64, f64) = (1e-6, 1e8);

/// Check an isotropic solid's constants, naming `what` in the error: `E` and `rho`
/// inside the ranges above, `nu` in (-1, 0.5).
pub fn check_solid(e: f64, nu: f64, rho: f64, what: &str) -> Result<()> {
    let (e0, e1) = YOUNGS_MODULUS_RANGE_PA;
    if !(e >= e0 && e <= e1) {
        return Err(Error::param(
            format!("{what}.youngs_modulus_pa"),
            format!(
                "{e:e} Pa lies outside {e0:e} .. {e1:e} Pa; the unit is Pa (steel 2.1e11; a value in MPa is 1e6 too small)"
            ),
        ));
    }
    if !(nu > -1.0 && nu < 0.5) {
        return Err(Error::param(
            format!("{what}.poisson_ratio"),
            format!("must lie in (-1, 0.5), got {nu}"),
        ));
    }
    let (r0, r1) = DENSITY_RANGE_KG_M3;
    if !(rho >= r0 && rho <= r1) {
        return Err(Error::param(
            format!("{what}.density_kg_m3"),
            format!(
                "{rho:e} kg/m^3 lies outside {r0:e} .. {r1:e}; the unit is kg/m^3 (steel 7850; a value in t/mm^3 is 1e12 too small)"
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod range_tests {
    #[test]
    fn values_in_other_units_are_refused_with_the_unit() {
        // steel in MPa, and in t/mm^3, as mm-unit FE decks write them
        let e = super::check_solid(2.1e5, 0.3, 7850.0, "materials.steel")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("materials.steel.youngs_modulus_pa") && e.contains("MPa"),
            "{e}"
        );
        let e = super::check_solid(2.1e11, 0.3, 7.85e-9, "materials.steel")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("materials.steel.density_kg_m3") && e.contains("t/mm^3"),
            "{e}"
        );
        let e = super::check_solid(1e300, 0.3, 7850.0, "m")
            .unwrap_err()
            .to_string();
        assert!(e.contains("1e300 Pa"), "{e}");
        assert!(super::check_solid(2.1e11, 0.3, 7850.0, "m").is_ok());
        // the limit models of the tests: rigid (2e19) and light (1e-3) parts
        assert!(super::check_solid(2e19, 0.3, 1e-3, "m").is_ok());
    }
}
