//! The per-step flank algebra shared by the modal ([`super::runup`]) and the sparse
//! ([`super::sparse_runup`]) run-up solvers: the active-set solve of the flank
//! contact within a step, the state correction after it, and the flank forces.

use crate::integrate::newmark::Scheme;

/// Work arrays of [`solve_flanks`]: the active flanks and their dense system, sized
/// for every flank once, so that a step allocates and clears nothing.
#[derive(Debug, Default)]
pub(crate) struct FlankWork {
    ids: Vec<usize>,
    amat: Vec<f64>,
    b: Vec<f64>,
}

impl FlankWork {
    fn fit(&mut self, nf: usize) {
        if self.ids.len() < nf {
            self.ids.resize(nf, 0);
            self.amat.resize(nf * nf, 0.0);
            self.b.resize(nf, 0.0);
        }
    }
}

/// End of a generalised-alpha step, after [`solve_flanks`]; shared by the modal and
/// the sparse solver. Acceleration `a = y - sum_k x_k z_k` (`z_k = S^-1 g_k`), then
/// the scheme's Newmark corrector ([`Scheme::correct`]) from the predictors `u*`, `v*`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn correct_state(
    y: &[f64],
    z: &[Vec<f64>],
    sol: &[f64],
    us: &[f64],
    vs: &[f64],
    scheme: &Scheme,
    dt: f64,
    u: &mut [f64],
    v: &mut [f64],
    a: &mut [f64],
) {
    a.copy_from_slice(y);
    for (zk, &sk) in z.iter().zip(sol) {
        if sk != 0.0 {
            for (ai, zi) in a.iter_mut().zip(zk) {
                *ai -= sk * zi;
            }
        }
    }
    scheme.correct(dt, us, vs, a, u, v);
}

/// Flank forces `k_k max(delta_k, 0)` of the active flanks (drive, coast per mesh)
/// and the pinion torques `F_drive r_b1` [N m] they give; `true` if some mesh is
/// fully separated. Shared by the modal and the sparse solver.
pub(crate) fn flank_forces(
    active: &[bool],
    kf: &[f64],
    defl: &[f64],
    rb1: &[f64],
    force: &mut [f64],
    torque: &mut [f64],
) -> bool {
    for k in 0..force.len() {
        force[k] = if active[k] {
            kf[k] * defl[k].max(0.0)
        } else {
            0.0
        };
    }
    let mut separated = false;
    for j in 0..torque.len() {
        torque[j] = force[2 * j] * rb1[j];
        separated |= force[2 * j] == 0.0 && force[2 * j + 1] == 0.0;
    }
    separated
}

/// Contact state of the flanks within one step (drive then coast flank of each
/// mesh). Unknowns `x_k = (1 - a_f) k_k (delta_k - gap_k)` of the active flanks
/// solve `x_k / ((1 - a_f) k_k) + bdt2 sum_l G_kl x_l = psi_us_k + bdt2 psi_y_k - gap_k`,
/// the flank deflection at n+1 is `delta_k = psi_us_k + bdt2 (psi_y_k - sum_l G_kl x_l)`
/// (`bdt2 = beta dt^2`, `G_kl = g_k . S^-1 g_l`), and the active set is iterated
/// until every flank with `delta_k > gap_k` is active and no other. Returns
/// `x` in `sol`, `delta - gap` of every flank in `defl`, and whether it
/// converged (20 passes).
/// Shared by the modal and the sparse solver; `work` holds the small dense system
/// (made once per run, not per step).
#[allow(clippy::too_many_arguments)]
pub(crate) fn solve_flanks(
    psi_us: &[f64],
    psi_y: &[f64],
    g: &[Vec<f64>],
    k_flank: &[f64],
    gap: &[f64],
    bdt2: f64,
    af: f64,
    active: &mut [bool],
    sol: &mut [f64],
    defl: &mut [f64],
    work: &mut FlankWork,
) -> bool {
    let nf = psi_us.len();
    work.fit(nf);
    let (ids, amat, b) = (&mut work.ids, &mut work.amat, &mut work.b);
    for _ in 0..=20 {
        let mut na = 0;
        for k in 0..nf {
            if active[k] {
                ids[na] = k;
                na += 1;
            }
        }
        sol.iter_mut().for_each(|v| *v = 0.0);
        if na > 0 {
            for (r, &k) in ids[..na].iter().enumerate() {
                for (c, &l) in ids[..na].iter().enumerate() {
                    amat[r * na + c] = bdt2 * g[k][l];
                }
                amat[r * na + r] += 1.0 / ((1.0 - af) * k_flank[k]);
                b[r] = psi_us[k] + bdt2 * psi_y[k] - gap[k];
            }
            gauss_solve(&mut amat[..na * na], &mut b[..na]);
            for (r, &k) in ids[..na].iter().enumerate() {
                sol[k] = b[r];
            }
        }
        if !update_active(psi_us, psi_y, g, gap, bdt2, active, sol, defl) {
            return true;
        }
    }
    false
}

/// The flank deflections `defl = psi_us + bdt2 (psi_y - G sol) - gap` and the active
/// set they imply; `true` if the set changed.
#[allow(clippy::too_many_arguments)]
fn update_active(
    psi_us: &[f64],
    psi_y: &[f64],
    g: &[Vec<f64>],
    gap: &[f64],
    bdt2: f64,
    active: &mut [bool],
    sol: &[f64],
    defl: &mut [f64],
) -> bool {
    let nf = psi_us.len();
    let mut changed = false;
    for k in 0..nf {
        let psi_a = psi_y[k] - (0..nf).map(|l| g[k][l] * sol[l]).sum::<f64>();
        defl[k] = psi_us[k] + bdt2 * psi_a - gap[k];
        let want = defl[k] > 0.0;
        if want != active[k] {
            active[k] = want;
            changed = true;
        }
    }
    changed
}

/// Gaussian elimination with partial pivoting of the small dense system `a x = b`
/// (`a` row-major, overwritten; `b` becomes `x`). The flank system is symmetric
/// positive definite (compliances on the diagonal plus `bdt2 G`, `G` a Gram matrix),
/// so the pivots are positive.
fn gauss_solve(a: &mut [f64], b: &mut [f64]) {
    let n = b.len();
    if n == 1 {
        b[0] /= a[0];
        return;
    }
    for c in 0..n {
        let p = (c..n)
            .max_by(|&i, &j| a[i * n + c].abs().total_cmp(&a[j * n + c].abs()))
            .unwrap_or(c);
        if p != c {
            for j in 0..n {
                a.swap(c * n + j, p * n + j);
            }
            b.swap(c, p);
        }
        let d = a[c * n + c];
        for r in c + 1..n {
            let f = a[r * n + c] / d;
            if f != 0.0 {
                for j in c..n {
                    a[r * n + j] -= f * a[c * n + j];
                }
                b[r] -= f * b[c];
            }
        }
    }
    for c in (0..n).rev() {
        let s: f64 = (c + 1..n).map(|j| a[c * n + j] * b[j]).sum();
        b[c] = (b[c] - s) / a[c * n + c];
    }
}
