//! STAND-IN mesh stiffness from ISO 6336-1 (method B), used until the tooth-contact
//! model lands. Every output made with it is labelled "stand-in".
//!
//! Single-pair stiffness (ISO 6336-1:2019, 9.2 and 9.3, no profile shift, solid gears):
//!
//! `q' = 0.04723 + 0.15551/z_n1 + 0.25791/z_n2`  [mm um / N],  `c'_th = 1/q'`,
//! `c' = c'_th C_M C_R C_B cos(beta)` with `C_M = 0.8`, `C_R = 1`,
//! `C_B = [1 + 0.5 (1.2 - h_fP/m_n)] [1 - 0.02 (20 deg - alpha_n)]`, `h_fP = 1.25 m_n`.
//!
//! Mean mesh stiffness `c_gamma_alpha = c' (0.75 eps_alpha + 0.25)` [N/(mm um)].
//!
//! The square wave keeps that mean: one pair in contact for a fraction `2 - eps` of the
//! mesh cycle with `k_1`, two pairs for `eps - 1` with `2 k_1`, so that
//! `k_mean = k_1 eps`, `k_1 = c_gamma_alpha b / eps`.
//! Mesh position 0 is the start of a double-contact zone.

use super::geometry::PairGeometry;
use super::tvms::TvmsTable;

/// Single-pair stiffness c' per unit face width [N/(m m)] = [Pa] (ISO 6336-1).
pub fn single_pair_stiffness_per_width(g: &PairGeometry) -> f64 {
    let beta = g.helix_angle_rad;
    let zn = |z: u32| z as f64 / (beta.cos().powi(2) * beta.cos()); // virtual tooth number (approx. z / cos^3 beta)
    let q = 0.04723 + 0.15551 / zn(g.z1) + 0.25791 / zn(g.z2);
    let c_th = 1.0 / q; // N/(mm um)
    let c_b =
        (1.0 + 0.5 * (1.2 - 1.25)) * (1.0 - 0.02 * (20.0 - g.pressure_angle_rad.to_degrees()));
    let c = c_th * 0.8 * 1.0 * c_b * beta.cos();
    c * 1e9 // N/(mm um) -> N/m per m of face width
}

/// Mean mesh stiffness `c_gamma_alpha b` [N/m].
pub fn mean_mesh_stiffness(g: &PairGeometry) -> f64 {
    single_pair_stiffness_per_width(g)
        * (0.75 * g.transverse_contact_ratio() + 0.25)
        * g.face_width_m
}

/// Width of the linear ramps between single and double contact [fraction of a mesh
/// cycle]: a stand-in for the gradual load transfer that tip relief and tooth bending
/// give a real pair; a sharp jump makes the undamped response depend on where the
/// jump falls between time steps.
pub const STANDIN_RAMP_CYCLES: f64 = 0.05;

/// The stand-in TVMS table: single/double square wave with the ISO mean, independent
/// of torque, sampled at `n` positions per mesh cycle, with linear ramps of
/// [`STANDIN_RAMP_CYCLES`] centred on the transitions (the ramps keep the mean).
pub fn standin_table(g: &PairGeometry, n: usize) -> TvmsTable {
    let eps = g.transverse_contact_ratio();
    let k1 = mean_mesh_stiffness(g) / eps;
    TvmsTable::single_double_wave(
        k1,
        2.0 * k1,
        eps,
        STANDIN_RAMP_CYCLES,
        n,
        format!(
            "STAND-IN TVMS (ISO 6336-1 mean c_gamma_alpha, single/double square wave, eps_alpha = {eps:.3}, k1 = {k1:.4e} N/m)"
        ),
    )
}
