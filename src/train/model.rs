//! The lumped model of a train (complete or simplified): bodies, equivalent meshes and
//! the assembled system with the DOFs its outputs are read from.

use super::{lumped, Train};
use crate::error::Result;
use crate::tooth::tvms::TvmsTable;
use std::f64::consts::PI;
use std::sync::Arc;

/// A rigid body of a lumped model (a shaft, or seed 002's equivalent shaft).
#[derive(Debug, Clone)]
pub struct Body {
    /// Name.
    pub name: String,
    /// Mass [kg].
    pub mass_kg: f64,
    /// Polar inertia [kg m^2].
    pub inertia_kg_m2: f64,
    /// Support stiffness in x and in y [N/m].
    pub support_n_per_m: [f64; 2],
    /// Speed relative to the motor [-].
    pub speed_ratio: f64,
}

/// A mesh of a lumped model between two bodies, with compliance parts
/// `(table, weight, cycles per radian of the driver body)`.
#[derive(Debug, Clone)]
pub struct EquivalentMesh {
    /// Name.
    pub name: String,
    /// Driver and driven body.
    pub bodies: [usize; 2],
    /// Driver and driven base radii [m].
    pub base_radii_m: [f64; 2],
    /// Unit line of action.
    pub line_of_action: [f64; 2],
    /// Backlash [m].
    pub backlash_m: f64,
    /// `(table, weight w, cycles per radian of the driver body's angle)`.
    pub parts: Vec<(Arc<TvmsTable>, f64, f64)>,
}

/// A lumped model of a train (complete or simplified) with the indices needed to read
/// its outputs.
#[derive(Clone)]
pub struct Model {
    /// "complete" or "simplified (...)".
    pub label: String,
    /// The system.
    pub system: lumped::LumpedSystem,
    /// Bodies (shafts or equivalent shafts).
    pub bodies: Vec<Body>,
    /// Meshes.
    pub meshes: Vec<EquivalentMesh>,
    /// DOF of the motor angle.
    pub motor_dof: usize,
    /// DOF of the load angle.
    pub load_dof: usize,
    /// `(DOF, ratio)` of the connecting shaft's train end: `theta_out = ratio * q[DOF]`.
    pub output_end: (usize, f64),
    /// Index of the mesh reported as "the reserved pair".
    pub reported_mesh: usize,
}

impl Model {
    /// Assemble the lumped system. `motor_end = (body, ratio)`: the motor shaft twists
    /// by `theta_m - ratio theta_body`; `output_end = (body, ratio)`: the connecting
    /// shaft by `ratio theta_body - theta_load` (ratios from referring a removed shaft's
    /// angle to the body that replaces it).
    pub(crate) fn assemble(
        train: &Train,
        label: &str,
        bodies: Vec<Body>,
        meshes: Vec<EquivalentMesh>,
        motor_end: (usize, f64),
        output_end: (usize, f64),
        reported_mesh: usize,
    ) -> Result<Model> {
        use crate::linalg::Matrix;
        let nb = bodies.len();
        let n = 2 + 3 * nb;
        let (motor, load) = (0, n - 1);
        let x = |b: usize| 1 + 3 * b;
        let y = |b: usize| 2 + 3 * b;
        let th = |b: usize| 3 + 3 * b;
        let mut names = vec!["motor.theta".to_string()];
        for b in &bodies {
            names.push(format!("{}.x", b.name));
            names.push(format!("{}.y", b.name));
            names.push(format!("{}.theta", b.name));
        }
        names.push("load.theta".into());
        let mut mass = Matrix::zeros(n, n);
        let mut k = Matrix::zeros(n, n);
        let mut c = Matrix::zeros(n, n);
        let spec = &train.spec;
        mass[(motor, motor)] = spec.motor.inertia_kg_m2;
        mass[(load, load)] = spec.output.load_inertia_kg_m2;
        let zs = train.damping.support_ratio;
        for (i, b) in bodies.iter().enumerate() {
            for (e, d) in [x(i), y(i)].into_iter().enumerate() {
                mass[(d, d)] = b.mass_kg;
                k[(d, d)] += b.support_n_per_m[e];
                c[(d, d)] += 2.0 * zs * (b.support_n_per_m[e] * b.mass_kg).sqrt();
            }
            mass[(th(i), th(i))] = b.inertia_kg_m2;
        }
        let spring = |m: &mut Matrix, a: &[(usize, f64)], s: f64| {
            for &(i, ai) in a {
                for &(j, aj) in a {
                    m[(i, j)] += s * ai * aj;
                }
            }
        };
        let mb = [(motor, 1.0), (th(motor_end.0), -motor_end.1)];
        spring(&mut k, &mb, spec.motor.shaft_stiffness_nm_per_rad);
        spring(&mut c, &mb, spec.motor.shaft_damping_nm_s_per_rad);
        let ob = [(th(output_end.0), output_end.1), (load, -1.0)];
        spring(&mut k, &ob, spec.output.connecting_stiffness_nm_per_rad);
        spring(&mut c, &ob, spec.output.connecting_damping_nm_s_per_rad);
        // motor line: T = slope (w_s - w) = slope w_s - slope w
        let slope = train.motor_slope_nm_s_per_rad();
        c[(motor, motor)] += slope;
        let mut constant_load = vec![0.0; n];
        constant_load[motor] = slope * spec.motor.synchronous_speed_rpm * PI / 30.0;
        let zm = train.damping.mesh_ratio;
        let elements = meshes
            .iter()
            .map(|me| {
                let [a, b] = me.bodies;
                let [ra, rb] = me.base_radii_m;
                let nv = me.line_of_action;
                let coeffs = vec![
                    (th(a), ra),
                    (th(b), -rb),
                    (x(a), nv[0]),
                    (y(a), nv[1]),
                    (x(b), -nv[0]),
                    (y(b), -nv[1]),
                ];
                let parts: Vec<lumped::CompliancePart> = me
                    .parts
                    .iter()
                    .map(|(t, w, cpr)| lumped::CompliancePart {
                        table: t.clone(),
                        weight: *w,
                        phase_dof: th(a),
                        cycles_per_rad: *cpr,
                        base_radius_m: ra,
                    })
                    .collect();
                let mut el = lumped::MeshElement {
                    name: me.name.clone(),
                    coeffs,
                    parts,
                    backlash_m: me.backlash_m,
                    damping_n_s_per_m: 0.0,
                };
                let me_mass =
                    1.0 / (ra * ra / bodies[a].inertia_kg_m2 + rb * rb / bodies[b].inertia_kg_m2);
                el.damping_n_s_per_m = 2.0 * zm * (el.mean_stiffness_n_per_m() * me_mass).sqrt();
                el
            })
            .collect();
        let system = lumped::LumpedSystem {
            dof_names: names,
            mass,
            damping: c,
            stiffness: k,
            meshes: elements,
            constant_load,
            loads: vec![],
        };
        Ok(Model {
            label: label.to_string(),
            system,
            bodies,
            meshes,
            motor_dof: motor,
            load_dof: load,
            output_end: (th(output_end.0), output_end.1),
            reported_mesh,
        })
    }

    /// Number of DOFs.
    pub fn n_dofs(&self) -> usize {
        self.system.n_dofs()
    }

    /// Connecting-shaft torque [N m] at a state (stiffness part plus damping part).
    pub fn connecting_torque_nm(&self, train: &Train, q: &[f64], v: &[f64]) -> f64 {
        let (d, r) = self.output_end;
        let o = &train.spec.output;
        o.connecting_stiffness_nm_per_rad * (r * q[d] - q[self.load_dof])
            + o.connecting_damping_nm_s_per_rad * (r * v[d] - v[self.load_dof])
    }

    /// The DOF of a body's angle.
    pub fn theta_dof(&self, body: usize) -> usize {
        3 + 3 * body
    }
}
