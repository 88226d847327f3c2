//! Two-node, 12-DOF Timoshenko beam element along the global z axis.
//!
//! DOF order per node: `ux, uy, uz, rx, ry, rz` [m, m, m, rad, rad, rad].
//! Element DOFs: node 1 (0..6) then node 2 (6..12).
//!
//! Bending in the x-z plane uses `(ux, ry)` with slope `dux/dz = ry`; bending in the y-z
//! plane uses `(uy, rx)` with slope `duy/dz = -rx` (right-hand rotations).
//!
//! Stiffness (Przemieniecki, *Theory of Matrix Structural Analysis*, 1968, sec. 5.6),
//! with the shear parameter `Phi = 12 E I / (kappa G A L^2)`:
//!
//! `K_b = E I / (L^3 (1 + Phi)) * [[12, 6L, -12, 6L], [6L, (4+Phi)L^2, -6L, (2-Phi)L^2], ...]`
//!
//! Consistent mass with rotary inertia: translational and rotary parts of the
//! Timoshenko interpolation (Przemieniecki eq. 11.41; also Friedman & Kosmatka,
//! Computers & Structures 47 (1993)), both divided by `(1 + Phi)^2`.
//! Axial and torsional parts are the linear two-node bar.
//!
//! Shear coefficients after Cowper (1966, J. Appl. Mech. 33:335), cited by seed 004 [29]:
//! solid circle `kappa = 6(1+nu)/(7+6nu)`; hollow circle with `m = d_i/d_o`,
//! `kappa = 6(1+nu)(1+m^2)^2 / ((7+6nu)(1+m^2)^2 + (20+12nu) m^2)`.

use crate::error::Result;

/// Isotropic linear-elastic material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// Young's modulus E [Pa].
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio nu [-].
    pub poisson_ratio: f64,
    /// Density rho [kg/m^3].
    pub density_kg_m3: f64,
}

impl Material {
    /// Steel as in seed 004 Table 1: E = 200 GPa, nu = 0.3, rho = 7800 kg/m^3.
    pub const STEEL: Material = Material {
        youngs_modulus_pa: 200e9,
        poisson_ratio: 0.3,
        density_kg_m3: 7800.0,
    };

    /// Shear modulus G = E / (2 (1 + nu)) [Pa].
    pub fn shear_modulus_pa(&self) -> f64 {
        self.youngs_modulus_pa / (2.0 * (1.0 + self.poisson_ratio))
    }

    /// Check ranges; `what` names the material in the error
    /// ([`crate::fe::material::check_solid`]).
    pub fn validate(&self, what: &str) -> Result<()> {
        crate::fe::material::check_solid(
            self.youngs_modulus_pa,
            self.poisson_ratio,
            self.density_kg_m3,
            what,
        )
    }
}

/// Circular (solid or hollow) cross-section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CircularSection {
    /// Outer diameter [m].
    pub outer_diameter_m: f64,
    /// Inner diameter [m]; 0 for a solid shaft.
    pub inner_diameter_m: f64,
}

impl CircularSection {
    /// Area A [m^2].
    pub fn area_m2(&self) -> f64 {
        std::f64::consts::PI / 4.0 * (self.outer_diameter_m.powi(2) - self.inner_diameter_m.powi(2))
    }
    /// Second moment of area about a diameter, I [m^4].
    pub fn second_moment_m4(&self) -> f64 {
        std::f64::consts::PI / 64.0
            * (self.outer_diameter_m.powi(4) - self.inner_diameter_m.powi(4))
    }
    /// Polar moment J = 2 I [m^4] (torsion constant of a circular section).
    pub fn polar_moment_m4(&self) -> f64 {
        2.0 * self.second_moment_m4()
    }
    /// Cowper's shear coefficient kappa [-] (solid or hollow circle).
    pub fn cowper_shear_coefficient(&self, poisson_ratio: f64) -> f64 {
        let nu = poisson_ratio;
        let m = self.inner_diameter_m / self.outer_diameter_m;
        let m2 = m * m;
        let a = (1.0 + m2).powi(2);
        6.0 * (1.0 + nu) * a / ((7.0 + 6.0 * nu) * a + (20.0 + 12.0 * nu) * m2)
    }
}

/// How transverse shear is treated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShearModel {
    /// Timoshenko: shear deformation with Cowper's coefficient, rotary inertia.
    Timoshenko,
    /// Euler-Bernoulli limit: `Phi = 0` (rotary inertia kept).
    EulerBernoulli,
}

/// Element matrices (12 x 12, row-major) of one Timoshenko beam element.
#[derive(Debug, Clone)]
pub struct BeamMatrices {
    /// Stiffness [N/m, N, N m/rad] blocks.
    pub stiffness: [[f64; 12]; 12],
    /// Consistent mass [kg, kg m, kg m^2] blocks.
    pub mass: [[f64; 12]; 12],
}

/// Matrices of a beam element of length `length_m` along +z.
pub fn beam_matrices(
    length_m: f64,
    section: &CircularSection,
    material: &Material,
    shear: ShearModel,
) -> BeamMatrices {
    let l = length_m;
    let e = material.youngs_modulus_pa;
    let g = material.shear_modulus_pa();
    let rho = material.density_kg_m3;
    let a = section.area_m2();
    let i = section.second_moment_m4();
    let j = section.polar_moment_m4();
    let phi = match shear {
        ShearModel::Timoshenko => {
            let kappa = section.cowper_shear_coefficient(material.poisson_ratio);
            12.0 * e * i / (kappa * g * a * l * l)
        }
        ShearModel::EulerBernoulli => 0.0,
    };

    // 4x4 bending blocks in (w1, s1, w2, s2) with s = dw/dz.
    let c = e * i / (l.powi(3) * (1.0 + phi));
    let kb = [
        [12.0, 6.0 * l, -12.0, 6.0 * l],
        [6.0 * l, (4.0 + phi) * l * l, -6.0 * l, (2.0 - phi) * l * l],
        [-12.0, -6.0 * l, 12.0, -6.0 * l],
        [6.0 * l, (2.0 - phi) * l * l, -6.0 * l, (4.0 + phi) * l * l],
    ]
    .map(|r| r.map(|v| v * c));

    let p2 = phi * phi;
    let d2 = (1.0 + phi).powi(2);
    let mt = rho * a * l / d2;
    let m11 = 13.0 / 35.0 + 7.0 * phi / 10.0 + p2 / 3.0;
    let m12 = (11.0 / 210.0 + 11.0 * phi / 120.0 + p2 / 24.0) * l;
    let m13 = 9.0 / 70.0 + 3.0 * phi / 10.0 + p2 / 6.0;
    let m14 = -(13.0 / 420.0 + 3.0 * phi / 40.0 + p2 / 24.0) * l;
    let m22 = (1.0 / 105.0 + phi / 60.0 + p2 / 120.0) * l * l;
    let m24 = -(1.0 / 140.0 + phi / 60.0 + p2 / 120.0) * l * l;
    let mtr = [
        [m11, m12, m13, m14],
        [m12, m22, -m14, m24],
        [m13, -m14, m11, -m12],
        [m14, m24, -m12, m22],
    ]
    .map(|r| r.map(|v| v * mt));
    let mr = rho * i / (l * d2);
    let r12 = (1.0 / 10.0 - phi / 2.0) * l;
    let r22 = (2.0 / 15.0 + phi / 6.0 + p2 / 3.0) * l * l;
    let r24 = (-1.0 / 30.0 - phi / 6.0 + p2 / 6.0) * l * l;
    let mrot = [
        [6.0 / 5.0, r12, -6.0 / 5.0, r12],
        [r12, r22, -r12, r24],
        [-6.0 / 5.0, -r12, 6.0 / 5.0, -r12],
        [r12, r24, -r12, r22],
    ]
    .map(|r| r.map(|v| v * mr));

    let mut k = [[0.0; 12]; 12];
    let mut m = [[0.0; 12]; 12];
    // x-z plane: (ux1, ry1, ux2, ry2), slope = +ry
    let xz = [(0usize, 1.0), (4, 1.0), (6, 1.0), (10, 1.0)];
    // y-z plane: (uy1, rx1, uy2, rx2), slope = -rx
    let yz = [(1usize, 1.0), (3, -1.0), (7, 1.0), (9, -1.0)];
    for plane in [xz, yz] {
        for (p, &(ip, sp)) in plane.iter().enumerate() {
            for (q, &(iq, sq)) in plane.iter().enumerate() {
                k[ip][iq] += sp * sq * kb[p][q];
                m[ip][iq] += sp * sq * (mtr[p][q] + mrot[p][q]);
            }
        }
    }
    // axial (uz) and torsion (rz): two-node bars
    let ka = e * a / l;
    let kt = g * j / l;
    let ma = rho * a * l / 6.0;
    let mj = rho * j * l / 6.0;
    for (d, kk, mm) in [(2usize, ka, ma), (5usize, kt, mj)] {
        k[d][d] += kk;
        k[d + 6][d + 6] += kk;
        k[d][d + 6] -= kk;
        k[d + 6][d] -= kk;
        m[d][d] += 2.0 * mm;
        m[d + 6][d + 6] += 2.0 * mm;
        m[d][d + 6] += mm;
        m[d + 6][d] += mm;
    }
    BeamMatrices {
        stiffness: k,
        mass: m,
    }
}
