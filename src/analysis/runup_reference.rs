//! The naive reference for the run-up of [`super::runup`]: Newmark in physical
//! coordinates that builds and factorises the effective matrix at every step, with the
//! same force law; the modal Sherman-Morrison-Woodbury solver is checked against it
//! (`tests/runup_solver.rs`) and timed beside it (`examples/runup_timing.rs`).
//!
//! Each step is a full Newton solve for `a_{n+1}` of the generalised-alpha equation
//! `(1 - a_m) M a + a_m M a_n + C ((1 - a_f) v + a_f v_n) + (1 - a_f) K_s u + a_f K_s u_n
//! + sum_k ((1 - a_f) F_k + a_f F_k,n) g_k = f`, `u = u* + beta dt^2 a`,
//! `v = v* + gamma dt a`, with `F_k` the mesh force law of
//! [`crate::parts::gear_mesh::contact_force`] of flank `k`'s deflection `g_k . u - gap_k`
//! and rate `g_k . v`, and the tangent
//! `(1 - a_m) M + (1 - a_f)(gamma dt C + beta dt^2 K_s)
//! + (1 - a_f) sum_k (F_k,delta beta dt^2 + F_k,rate gamma dt) g_k g_k^T`
//! refactorised at every iteration. Nothing of the small-system algebra of the
//! modal and sparse solvers is shared with it.

use super::runup::{
    add_rank1, flank_functionals, flanks, mesh_position, static_solution, RunConfig,
};
use crate::error::Result;
use crate::integrate::newmark::Scheme;
use crate::linalg::{dot, lu_solve, matvec, Matrix};
use crate::parts::gear_mesh::{contact_force, penetration, MeshForce};
use crate::system::builder::GearSystem;

/// Reference solver in physical coordinates that builds and factorises the effective
/// matrix at every step (the naive approach), for `steps` steps. Same contact logic.
/// Returns the drive-flank force history of every mesh (one per step incl. t = 0).
pub fn run_reference(sys: &GearSystem, cfg: &RunConfig, steps: usize) -> Result<Vec<Vec<f64>>> {
    cfg.validate()?;
    let n = sys.ndof();
    let Scheme {
        beta,
        gamma,
        alpha_m: am,
        alpha_f: af,
        ..
    } = cfg.scheme;
    let dt = cfg.dt_s;
    let (al, be) = (sys.rayleigh_alpha_per_s, sys.rayleigh_beta_s);
    let m = &sys.mass;
    let ks = &sys.stiffness;
    let c = Matrix::from_fn(n, n, |i, j| al * m[(i, j)] + be * ks[(i, j)]);
    let fl = flanks(sys);
    let gs = flank_functionals(sys, &fl);
    let rb1: Vec<f64> = sys
        .meshes
        .iter()
        .map(|m| m.geometry.base_radii_m()[0])
        .collect();
    let mut u = static_solution(sys, cfg)?;
    let mut v = vec![0.0; n];
    let mut torque = vec![0.0; sys.meshes.len()];
    for (j, me) in sys.meshes.iter().enumerate() {
        torque[j] = me.tvms.stiffness(mesh_position(sys, cfg, j, 0.0), 0.0)
            * dot(&me.g_drive, &u).max(0.0)
            * rb1[j];
    }
    let mut kvals: Vec<f64> = sys
        .meshes
        .iter()
        .enumerate()
        .map(|(j, me)| {
            me.tvms
                .stiffness(mesh_position(sys, cfg, j, 0.0), torque[j])
        })
        .collect();
    // the law of each flank at (u, v): force and the tangents (d/d delta, d/d rate)
    let law = |u: &[f64], v: &[f64], kv: &[f64]| -> Vec<MeshForce> {
        fl.iter()
            .enumerate()
            .map(|(k, f)| {
                let d = dot(gs[k], u) - f.gap;
                let (p, s) = penetration(d, f64::INFINITY);
                contact_force(
                    p,
                    s,
                    dot(gs[k], v),
                    kv[f.mesh],
                    sys.meshes[f.mesh].damping_n_s_per_m,
                )
            })
            .collect()
    };
    let mut force: Vec<f64> = law(&u, &v, &kvals).iter().map(|f| f.force_n).collect();
    let fvec = |force: &[f64]| -> Vec<f64> {
        let mut r = vec![0.0; n];
        for (k, g) in gs.iter().enumerate() {
            for i in 0..n {
                r[i] += force[k] * g[i];
            }
        }
        r
    };
    let a0rhs: Vec<f64> = {
        let ku = matvec(ks, &u);
        let fm = fvec(&force);
        (0..n).map(|i| sys.load[i] - ku[i] - fm[i]).collect()
    };
    let mut a = lu_solve(m, &a0rhs);
    let mut hist: Vec<Vec<f64>> = (0..sys.meshes.len()).map(|j| vec![force[2 * j]]).collect();
    for step in 1..=steps {
        let t1 = step as f64 * dt;
        for (j, me) in sys.meshes.iter().enumerate() {
            kvals[j] = me.tvms.stiffness(mesh_position(sys, cfg, j, t1), torque[j]);
        }
        let (mut us, mut vs) = (vec![0.0; n], vec![0.0; n]);
        cfg.scheme.predict(dt, &u, &v, &a, &mut us, &mut vs);
        let fm_n = fvec(&force);
        // the residual's parts that do not depend on a_{n+1}
        let cv: Vec<f64> = {
            let vd: Vec<f64> = (0..n).map(|i| (1.0 - af) * vs[i] + af * v[i]).collect();
            matvec(&c, &vd)
        };
        let ku_s = matvec(ks, &us);
        let ku_n = matvec(ks, &u);
        let ma_n = matvec(m, &a);
        let fixed: Vec<f64> = (0..n)
            .map(|i| {
                am * ma_n[i] + cv[i] + (1.0 - af) * ku_s[i] + af * (ku_n[i] + fm_n[i]) - sys.load[i]
            })
            .collect();
        let s_lin = Matrix::from_fn(n, n, |i, j| {
            (1.0 - am) * m[(i, j)]
                + (1.0 - af) * (gamma * dt * c[(i, j)] + beta * dt * dt * ks[(i, j)])
        });
        let mut anew = a.clone();
        let (mut unew, mut vnew) = (vec![0.0; n], vec![0.0; n]);
        // Newton from a_n: stop when the residual is at round-off of its largest term
        // (one factorisation per step while no flank changes state, as the active-set
        // reference had)
        for _ in 0..30 {
            cfg.scheme
                .correct(dt, &us, &vs, &anew, &mut unew, &mut vnew);
            let f_law = law(&unew, &vnew, &kvals);
            let sa = matvec(&s_lin, &anew);
            let mut res = vec![0.0; n];
            let mut scale = 0.0f64;
            for i in 0..n {
                res[i] = sa[i] + fixed[i];
                scale = scale.max(sa[i].abs()).max(fixed[i].abs());
            }
            for (k, fk) in f_law.iter().enumerate() {
                if fk.force_n != 0.0 {
                    for i in 0..n {
                        let t = (1.0 - af) * fk.force_n * gs[k][i];
                        res[i] += t;
                        scale = scale.max(t.abs());
                    }
                }
            }
            if res.iter().all(|r| r.abs() <= 1e-11 * scale) {
                break;
            }
            let mut tangent = s_lin.clone();
            for (k, fk) in f_law.iter().enumerate() {
                let w = (1.0 - af)
                    * (fk.d_delta_n_per_m * beta * dt * dt + fk.d_rate_n_s_per_m * gamma * dt);
                if w != 0.0 {
                    add_rank1(&mut tangent, w, gs[k]);
                }
            }
            let da = lu_solve(&tangent, &res);
            for i in 0..n {
                anew[i] -= da[i];
            }
        }
        cfg.scheme
            .correct(dt, &us, &vs, &anew, &mut unew, &mut vnew);
        v = vnew;
        u = unew;
        a = anew;
        force = law(&u, &v, &kvals).iter().map(|f| f.force_n).collect();
        for j in 0..sys.meshes.len() {
            torque[j] = force[2 * j] * rb1[j];
            hist[j].push(force[2 * j]);
        }
    }
    Ok(hist)
}
