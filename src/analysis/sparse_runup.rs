//! Run-up of a system whose matrices are sparse and large (a full, unreduced
//! solid gear body in the system): the same generalised-alpha scheme and the
//! same contact logic as [`super::runup::run_modal`], in physical coordinates.
//!
//! The effective matrix `S = (1 - a_m) M + (1 - a_f)(gamma dt C + beta dt^2 K)`
//! (structure only, `C = alpha M + beta_R K`) is factored **once** by sparse
//! Cholesky; the time-varying mesh springs `k_j(t) g_j g_j^T` enter per step by
//! Sherman-Morrison-Woodbury with `z_j = S^-1 g_j` precomputed. A step costs
//! one sparse solve, one product with `K` and one with `M`.

use super::flanks::{correct_state, FlankSet};
use super::runup::{RunConfig, RunOutput};
use crate::error::{Error, Result};
use crate::fe::modal::shifted;
use crate::linalg::sparse::SparseCholesky;
use crate::linalg::Matrix;
use crate::system::builder::GearMesh;
pub use crate::system::sparse::{sparse_from_dense, SparseGearSystem, SparseProbe};
use std::f64::consts::PI;

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn mesh_position(m: &GearMesh, cfg: &RunConfig, t: f64) -> f64 {
    m.geometry.z1 as f64 * m.speed_ratio * cfg.angle_rad(t) / (2.0 * PI)
}

/// Wall-clock split of a sparse run.
#[derive(Debug, Clone, Copy, Default)]
pub struct SparseTiming {
    /// Factorisations and static solution [s].
    pub setup_s: f64,
    /// Time stepping [s].
    pub stepping_s: f64,
}

/// Run `cfg` on a sparse system from its static equilibrium at t = 0.
pub fn run_sparse(sys: &SparseGearSystem, cfg: &RunConfig) -> Result<(RunOutput, SparseTiming)> {
    cfg.validate()?;
    let t_setup = std::time::Instant::now();
    let n = sys.ndof();
    let steps = cfg.steps();
    let nmesh = sys.meshes.len();
    super::runup::ensure_output_fits(steps, nmesh, sys.probes.len())?;
    // flanks: drive then coast of each mesh
    let gs: Vec<&[f64]> = sys
        .meshes
        .iter()
        .flat_map(|m| [m.g_drive.as_slice(), m.g_coast.as_slice()])
        .collect();
    let gap: Vec<f64> = sys
        .meshes
        .iter()
        .flat_map(|m| [0.0, m.backlash_m])
        .collect();
    let nf = gs.len();
    let rb1: Vec<f64> = sys
        .meshes
        .iter()
        .map(|m| m.geometry.base_radii_m()[0])
        .collect();
    // static equilibrium: drive flanks loaded, torque-dependent stiffness iterated
    let mut torque = vec![0.0; nmesh];
    let mut u = vec![0.0; n];
    for _ in 0..20 {
        let terms: Vec<(f64, &[f64])> = sys
            .meshes
            .iter()
            .enumerate()
            .map(|(j, m)| {
                (
                    m.tvms.stiffness(mesh_position(m, cfg, 0.0), torque[j]),
                    m.g_drive.as_slice(),
                )
            })
            .collect();
        let k = SparseGearSystem::with_rank1(&sys.stiffness, &terms);
        let ch = SparseCholesky::new(&k, "static stiffness with the mesh springs")?;
        u = sys.load.clone();
        ch.try_solve_vec(&mut u)?;
        let new: Vec<f64> = (0..nmesh)
            .map(|j| terms[j].0 * dot(gs[2 * j], &u).max(0.0) * rb1[j])
            .collect();
        let d = new
            .iter()
            .zip(&torque)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        torque = new;
        if d <= 1e-10 * torque.iter().fold(1.0f64, |m, t| m.max(t.abs())) {
            break;
        }
    }
    if u.iter().any(|x| !x.is_finite()) {
        return Err(Error::Numerical("static solution is not finite".into()));
    }
    let crate::integrate::newmark::Scheme {
        beta,
        gamma,
        alpha_m: am,
        alpha_f: af,
        ..
    } = cfg.scheme;
    let dt = cfg.dt_s;
    let (al, be) = (sys.rayleigh_alpha_per_s, sys.rayleigh_beta_s);
    // S = (1-am) M + (1-af)(gamma dt (al M + be K) + beta dt^2 K)
    let cm = (1.0 - am) + (1.0 - af) * gamma * dt * al;
    let ck = (1.0 - af) * (gamma * dt * be + beta * dt * dt);
    let mut s = sys.mass.clone();
    for v in s.values.iter_mut() {
        *v *= cm;
    }
    let s = shifted(&s, &sys.stiffness, ck);
    let s_ch = SparseCholesky::new(&s, "Newmark effective matrix")?;
    let mut zmat = Matrix::from_fn(n, nf, |i, k| gs[k][i]);
    s_ch.try_solve(&mut zmat)?;
    let z: Vec<Vec<f64>> = (0..nf)
        .map(|k| (0..n).map(|i| zmat[(i, k)]).collect())
        .collect();
    let gmat: Vec<Vec<f64>> = (0..nf)
        .map(|k| (0..nf).map(|l| dot(gs[k], &z[l])).collect())
        .collect();
    // initial state
    let mut kvals: Vec<f64> = (0..nmesh)
        .map(|j| {
            sys.meshes[j]
                .tvms
                .stiffness(mesh_position(&sys.meshes[j], cfg, 0.0), torque[j])
        })
        .collect();
    let mut fs = FlankSet::new(
        gap,
        sys.meshes
            .iter()
            .flat_map(|m| [m.damping_n_s_per_m; 2])
            .collect(),
    );
    // at rest in static equilibrium: the flanks' rates are zero, so is their damping
    for k in 0..nf {
        let d = dot(gs[k], &u) - fs.gap[k];
        fs.active[k] = d > 0.0;
        fs.force[k] = if fs.active[k] { kvals[k / 2] * d } else { 0.0 };
        fs.sol[k] = (1.0 - af) * fs.force[k];
    }
    let damped = fs.damped();
    let mut v = vec![0.0; n];
    let mut ku = vec![0.0; n];
    sys.stiffness.mul_vec(&u, &mut ku);
    let mut a: Vec<f64> = (0..n)
        .map(|i| sys.load[i] - ku[i] - (0..nf).map(|k| fs.force[k] * gs[k][i]).sum::<f64>())
        .collect();
    let m_ch = SparseCholesky::new(&sys.mass, "mass matrix")?;
    m_ch.try_solve_vec(&mut a)?;
    let setup_s = t_setup.elapsed().as_secs_f64();

    let mut out = RunOutput {
        time_s: Vec::with_capacity(steps + 1),
        speed_rpm: Vec::with_capacity(steps + 1),
        mesh_position: vec![Vec::with_capacity(steps + 1); nmesh],
        drive_force_n: vec![Vec::with_capacity(steps + 1); nmesh],
        coast_force_n: vec![Vec::with_capacity(steps + 1); nmesh],
        stiffness_n_per_m: vec![Vec::with_capacity(steps + 1); nmesh],
        probes: vec![Vec::with_capacity(steps + 1); sys.probes.len()],
        ..Default::default()
    };
    out.static_force_n = (0..nmesh)
        .map(|j| fs.force[2 * j] - fs.force[2 * j + 1])
        .collect();
    let record = |out: &mut RunOutput,
                  t: f64,
                  u: &[f64],
                  v: &[f64],
                  a: &[f64],
                  force: &[f64],
                  kvals: &[f64]| {
        out.time_s.push(t);
        out.speed_rpm.push(cfg.speed_rad_s(t) * 30.0 / PI);
        for j in 0..nmesh {
            out.mesh_position[j].push(mesh_position(&sys.meshes[j], cfg, t));
            out.drive_force_n[j].push(force[2 * j]);
            out.coast_force_n[j].push(force[2 * j + 1]);
            out.stiffness_n_per_m[j].push(kvals[j]);
        }
        for (pi, (_, p)) in sys.probes.iter().enumerate() {
            let val = match p {
                SparseProbe::Lin(r) => dot(r, u),
                SparseProbe::Radial { k_rows, m_rows } => {
                    let mut r = [0.0; 2];
                    for d in 0..2 {
                        for i in 0..u.len() {
                            if k_rows[d][i] != 0.0 || m_rows[d][i] != 0.0 {
                                r[d] += k_rows[d][i] * (u[i] + be * v[i])
                                    + m_rows[d][i] * (a[i] + al * v[i]);
                            }
                        }
                    }
                    (r[0] * r[0] + r[1] * r[1]).sqrt()
                }
            };
            out.probes[pi].push(val);
        }
    };
    record(&mut out, 0.0, &u, &v, &a, &fs.force, &kvals);
    let t_step = std::time::Instant::now();
    let (mut us, mut vs, mut w, mut kin, mut mw, mut kw, mut y) = (
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
    );
    let mut separated = 0;
    let mut unconverged = 0;
    for step in 1..=steps {
        let t1 = step as f64 * dt;
        for j in 0..nmesh {
            kvals[j] = sys.meshes[j]
                .tvms
                .stiffness(mesh_position(&sys.meshes[j], cfg, t1), torque[j]);
        }
        cfg.scheme.predict(dt, &u, &v, &a, &mut us, &mut vs);
        for i in 0..n {
            w[i] = (1.0 - af) * vs[i] + af * v[i];
        }
        // r = f - am M a - C w - (1-af) K us - af (K u + f_mesh,n), C = al M + be K
        for i in 0..n {
            mw[i] = am * a[i] + al * w[i];
            kin[i] = be * w[i] + (1.0 - af) * us[i] + af * u[i];
        }
        // the residual r is built in y (no allocation per step), then y = S^-1 r
        sys.mass.mul_vec(&mw, &mut kw);
        for i in 0..n {
            y[i] = sys.load[i] - kw[i];
        }
        sys.stiffness.mul_vec(&kin, &mut kw);
        for i in 0..n {
            y[i] -= kw[i];
        }
        for k in 0..nf {
            if fs.force[k] != 0.0 {
                for (ri, gi) in y.iter_mut().zip(gs[k]) {
                    *ri -= af * fs.force[k] * gi;
                }
            }
        }
        s_ch.try_solve_vec(&mut y)?;
        for k in 0..nf {
            fs.psi_us[k] = dot(gs[k], &us);
            if damped {
                fs.psi_vs[k] = dot(gs[k], &vs);
            }
            fs.psi_y[k] = dot(gs[k], &y);
            fs.kf[k] = kvals[k / 2];
        }
        if !fs.solve(&gmat, &cfg.scheme, dt) {
            unconverged += 1;
        }
        correct_state(
            &y,
            &z,
            &fs.sol,
            &us,
            &vs,
            &cfg.scheme,
            dt,
            &mut u,
            &mut v,
            &mut a,
        );
        if fs.forces(&rb1, &mut torque) {
            separated += 1;
        }
        if !u.iter().all(|x| x.is_finite()) {
            return Err(Error::Diverged {
                time_s: t1,
                step,
                reason: "non-finite displacements".into(),
            });
        }
        record(&mut out, t1, &u, &v, &a, &fs.force, &kvals);
    }
    out.separated_steps = separated;
    out.unconverged_steps = unconverged;
    out.modes_used = 0;
    out.dofs = n;
    Ok((
        out,
        SparseTiming {
            setup_s,
            stepping_s: t_step.elapsed().as_secs_f64(),
        },
    ))
}
