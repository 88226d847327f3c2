//! Implicit stepping of the contact path: the same chain, tooth solids, queries and
//! IMPACT law as [`super::run`], stepped by the trapezoidal rule (Newmark's average
//! acceleration, `gamma = 1/2`, `beta = 1/4`) with Newton iterations, instead of
//! rapier's explicit symplectic Euler step. ADAMS, whose contact-collision model the
//! path mimics, steps implicitly too (its GSTIFF and HHT integrators).
//!
//! With angles `q`, speeds `w`, inertias `J` and generalised torques `Q(q, w, t)`, one
//! step of length `h` solves
//!
//! `J (w1 - w0) / h = (Q(q0, w0, t0) + Q(q1, w1, t1)) / 2`, `q1 = q0 + h (w0 + w1) / 2`
//!
//! for `q1` (then `w1 = 2 (q1 - q0) / h - w0`) by Newton's method on the iteration
//! matrix `2 J / h^2 + K / 2 + C / h`, with the tangent stiffness `K = -dQ/dq` and
//! damping `C = -dQ/dw`. A tooth contact of depth `delta` carries `F(delta, d delta /
//! dt)` along its normal `n` at the point `p`; with the lever arms `a_i = ((p - c_i) x
//! n)_z` of the pinion and the gear, `d delta / dq = (a_p, -a_g)` (the same lever
//! arms give the depth rate from the speeds), the torques are `Q = -F (a_p, -a_g)` and
//! the tangent is `dF/d delta (a_p, -a_g) (a_p, -a_g)^T`, likewise with `dF/d rate` in
//! `C` (the lever arms' own change with `q` is left out of the tangent: it changes the
//! iteration count, not the converged step).
//!
//! The step no longer has to resolve the tooth-contact period for stability (the rule
//! is unconditionally stable for linear systems); it has to resolve what is read from
//! the run. The convergence and the agreement with the explicit path are tested in
//! `tests/contact_path.rs`; the step chosen for seed 001 is documented in
//! docs/contact_path.md.

use super::gear_solid::{QueryWork, ToothContact};
use super::loads::tooth_load;
use super::{Chain, MeshState, RunResult, RunSettings};
use crate::error::{Error, Result};
use crate::linalg::{Matrix, SmallLu};

/// The implicit path's default step [s] (`gearflex run --contact implicit`): 10x the
/// explicit path's; its figures on seed 001 beside the explicit path's are in
/// docs/contact_path.md.
pub const IMPLICIT_DEFAULT_DT_S: f64 = 2e-5;

/// Newton stops when no point of a gear moves by more than this in an iteration [m]
/// (the depths are micrometres, so this is about 1e-5 of them).
pub const NEWTON_TOLERANCE_M: f64 = 1e-11;

/// Newton iterations per step before the step is counted as unconverged (and kept).
/// The tooth sections are polygons: where a contact point crosses a vertex, the
/// normal and lever arm jump, and Newton can alternate between the two edges (seen in
/// 3 of the 2.5 M steps of a 50 s seed-001 run, as 2-cycles of 12-23 pm: kept, and
/// counted in `RunResult::unconverged_steps`).
pub const NEWTON_MAX_ITERATIONS: usize = 12;

/// The loads of the chain at one state.
struct Loads {
    /// Generalised torques [N m].
    q: Vec<f64>,
    /// Tangent stiffness `-dQ/dq` [N m/rad], row-major n x n.
    k: Vec<f64>,
    /// Tangent damping `-dQ/dw` [N m s/rad], row-major n x n.
    c: Vec<f64>,
    /// Per mesh: the total normal force and pairs in contact.
    states: Vec<MeshState>,
    /// Elastic energy of the contacts [J].
    contact_energy_j: f64,
    /// Power of the contact damping forces [W] (>= 0 dissipated).
    contact_damping_w: f64,
}

/// Run the chain on the contact path with implicit steps (see the module doc).
///
/// `settings.dt_s` is the step; `RunResult::queries` counts every tooth-pair query
/// of every Newton iteration, and `RunResult::unconverged_steps` the steps that kept
/// their last iterate after [`NEWTON_MAX_ITERATIONS`].
pub fn run_implicit(
    chain: &Chain,
    settings: &RunSettings,
    mut progress: impl FnMut(f64),
) -> Result<RunResult> {
    settings.validate()?;
    let n = chain.names.len();
    let nm = chain.meshes.len();
    let h = settings.dt_s;
    let steps = (settings.duration_s / h).round() as usize;
    let speed_drive = chain.drive_speed(0.0).is_some();
    // the free coordinates (a speed drive prescribes member 0)
    let free: Vec<usize> = (usize::from(speed_drive)..n).collect();
    let nf = free.len();
    let (drive_torque, load_torque) = chain.external_torques_nm();
    // the largest radius of each member (its tip circle where it is a gear): an angle
    // change moves no point of it further than this times the change
    let mut reach = vec![0.0f64; n];
    for (g, ip, ig, _) in &chain.meshes {
        reach[*ip] = reach[*ip].max(g.gears[0].tip_radius_m);
        reach[*ig] = reach[*ig].max(g.gears[1].tip_radius_m);
    }
    let mut out = RunResult::empty(chain, settings, steps, chain.springs.len());
    let start = std::time::Instant::now();
    let mut work: Vec<QueryWork> = (0..nm).map(|_| QueryWork::default()).collect();
    let mut cs: Vec<ToothContact> = Vec::new();
    let mut q0 = vec![0.0; n];
    let mut w0 = vec![0.0; n];
    if let Some(ws) = chain.drive_speed(0.0) {
        w0[0] = ws;
    }
    let mut eval = |q: &[f64], w: &[f64], out: &mut RunResult| -> Loads {
        let tc = std::time::Instant::now();
        let l = loads(
            chain,
            q,
            w,
            drive_torque,
            load_torque,
            &mut work,
            &mut cs,
            out,
        );
        out.contact_wall_s += tc.elapsed().as_secs_f64();
        l
    };
    let mut l0 = eval(&q0, &w0, &mut out);
    let mut q1 = vec![0.0; n];
    let mut w1 = vec![0.0; n];
    for step in 0..=steps {
        let t = step as f64 * h;
        if step % settings.sample_every == 0 {
            out.sample(t, &w0, &q0, &l0.states);
            progress(t / settings.duration_s);
        }
        if step == steps {
            break;
        }
        // the prescribed member, by the same trapezoid
        if let Some(ws) = chain.drive_speed(t + h) {
            w1[0] = ws;
            q1[0] = q0[0] + 0.5 * h * (w0[0] + ws);
        }
        // predictor: constant acceleration over the step
        for &i in &free {
            let a = l0.q[i] / chain.inertias_kg_m2[i];
            q1[i] = q0[i] + h * w0[i] + 0.5 * h * h * a;
        }
        let mut converged = false;
        let mut l1;
        let mut iterations = 0;
        loop {
            for &i in &free {
                w1[i] = 2.0 * (q1[i] - q0[i]) / h - w0[i];
            }
            l1 = eval(&q1, &w1, &mut out);
            iterations += 1;
            // residual and iteration matrix on the free coordinates
            let mut a = Matrix::zeros(nf, nf);
            let mut r = vec![0.0; nf];
            for (fi, &i) in free.iter().enumerate() {
                let j = chain.inertias_kg_m2[i];
                r[fi] = -(j * (w1[i] - w0[i]) / h - 0.5 * (l0.q[i] + l1.q[i]));
                for (fk, &k) in free.iter().enumerate() {
                    a[(fi, fk)] = 0.5 * l1.k[i * n + k] + l1.c[i * n + k] / h;
                }
                a[(fi, fi)] += 2.0 * j / (h * h);
            }
            SmallLu::new(a).solve_in_place(&mut r);
            let mut moved: f64 = 0.0;
            for (fi, &i) in free.iter().enumerate() {
                q1[i] += r[fi];
                moved = moved.max(r[fi].abs() * reach[i].max(1e-3));
            }
            if !moved.is_finite() {
                return Err(Error::Diverged {
                    time_s: t,
                    step,
                    reason: "non-finite Newton update on the implicit contact path (reduce dt_s)"
                        .into(),
                });
            }
            if moved < NEWTON_TOLERANCE_M {
                converged = true;
                // the last update is below the tolerance: the loads follow it to first
                // order (no further query)
                for &i in &free {
                    w1[i] = 2.0 * (q1[i] - q0[i]) / h - w0[i];
                }
                for &i in &free {
                    let mut dq = 0.0;
                    for (fk, &k) in free.iter().enumerate() {
                        dq += (l1.k[i * n + k] + 2.0 / h * l1.c[i * n + k]) * r[fk];
                    }
                    l1.q[i] -= dq;
                }
                break;
            }
            if iterations == NEWTON_MAX_ITERATIONS {
                break;
            }
        }
        out.newton_iterations += iterations;
        if !converged {
            out.unconverged_steps += 1;
            for &i in &free {
                w1[i] = 2.0 * (q1[i] - q0[i]) / h - w0[i];
            }
            l1 = eval(&q1, &w1, &mut out);
        }
        // energy bookkeeping by the same trapezoid
        out.input_work_j += drive_torque * (q1[0] - q0[0]) + load_torque * (q1[n - 1] - q0[n - 1]);
        out.contact_dissipation_j += 0.5 * h * (l0.contact_damping_w + l1.contact_damping_w);
        for &(a, b, _, c) in &chain.springs {
            let d0 = w0[a] - w0[b];
            let d1 = w1[a] - w1[b];
            out.shaft_dissipation_j += c * 0.5 * (d0 * d0 + d1 * d1) * h;
        }
        if w1.iter().any(|x| !x.is_finite()) {
            return Err(Error::Diverged {
                time_s: t + h,
                step,
                reason: "non-finite speed on the implicit contact path (reduce dt_s)".into(),
            });
        }
        q0.copy_from_slice(&q1);
        w0.copy_from_slice(&w1);
        l0 = l1;
    }
    out.wall_s = start.elapsed().as_secs_f64();
    out.skipped_queries = work.iter().map(|q| q.skipped).sum();
    out.final_energy_j = chain.stored_energy_j(&q0, &w0) + l0.contact_energy_j;
    Ok(out)
}

/// Torques, tangents and contact states of the chain at angles `q`, speeds `w`.
#[allow(clippy::too_many_arguments)]
fn loads(
    chain: &Chain,
    q: &[f64],
    w: &[f64],
    drive_torque: f64,
    load_torque: f64,
    work: &mut [QueryWork],
    cs: &mut Vec<ToothContact>,
    out: &mut RunResult,
) -> Loads {
    let n = q.len();
    let mut l = Loads {
        q: vec![0.0; n],
        k: vec![0.0; n * n],
        c: vec![0.0; n * n],
        states: vec![MeshState::default(); chain.meshes.len()],
        contact_energy_j: 0.0,
        contact_damping_w: 0.0,
    };
    l.q[0] += drive_torque;
    l.q[n - 1] += load_torque;
    // a coupling of stiffness k and damping c along the generalised direction g
    // (sparse: (index, component) pairs)
    let couple = |l: &mut Loads, g: &[(usize, f64)], k: f64, c: f64| {
        for &(i, gi) in g {
            for &(j, gj) in g {
                l.k[i * n + j] += k * gi * gj;
                l.c[i * n + j] += c * gi * gj;
            }
        }
    };
    for &(a, b, k, c) in &chain.springs {
        let t = k * (q[a] - q[b]) + c * (w[a] - w[b]);
        l.q[a] -= t;
        l.q[b] += t;
        couple(&mut l, &[(a, 1.0), (b, -1.0)], k, c);
    }
    for (m, (geom, ip, ig, law)) in chain.meshes.iter().enumerate() {
        out.queries += geom.contacts_with([q[*ip], q[*ig]], &mut work[m], cs);
        for c in cs.iter() {
            let tl = tooth_load(geom, c, w[*ip], w[*ig], law);
            l.q[*ip] -= tl.f * tl.ap;
            l.q[*ig] += tl.f * tl.ag;
            couple(
                &mut l,
                &[(*ip, tl.ap), (*ig, -tl.ag)],
                tl.df_ddepth,
                tl.df_drate,
            );
            l.contact_energy_j += tl.energy_j;
            l.contact_damping_w += (tl.f - tl.elastic) * tl.rate;
            l.states[m].force_n += tl.f;
            l.states[m].pairs += 1;
        }
    }
    l
}
