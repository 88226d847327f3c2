//! The per-step flank algebra shared by the modal ([`super::runup`]) and the sparse
//! ([`super::sparse_runup`]) run-up solvers: the contact solve of the flanks within a
//! step (an active-set solve for spring flanks, a Newton solve of the mesh force law
//! of [`crate::parts::gear_mesh`] when the mesh is damped), the state correction
//! after it, and the flank forces.

use crate::integrate::newmark::Scheme;
use crate::parts::gear_mesh::{contact_force, penetration};

/// The flanks of a run (drive then coast flank of each mesh) and everything a step
/// needs of them, sized once per run so that a step allocates nothing. The runner
/// fills `psi_us`, `psi_vs`, `psi_y` (the functionals `g_k` applied to the
/// predictors `u*`, `v*` and to `y = S^-1 r`) and `kf` (this step's stiffness) and
/// calls [`FlankSet::solve`], then [`correct_state`] with `sol`, then
/// [`FlankSet::forces`].
#[derive(Debug, Default)]
pub(crate) struct FlankSet {
    /// Gap of each flank [m] (0 on the drive flank, the backlash on the coast flank).
    pub(crate) gap: Vec<f64>,
    /// Mesh damping of each flank [N s/m] (the pair's `damping_n_s_per_m`).
    pub(crate) cf: Vec<f64>,
    /// Stiffness of each flank this step [N/m].
    pub(crate) kf: Vec<f64>,
    /// `g_k . u*` [m].
    pub(crate) psi_us: Vec<f64>,
    /// `g_k . v*` [m/s].
    pub(crate) psi_vs: Vec<f64>,
    /// `g_k . y` [m/s^2].
    pub(crate) psi_y: Vec<f64>,
    /// Contact state: the flank carries force.
    pub(crate) active: Vec<bool>,
    /// Unknowns `x_k = (1 - a_f) F_k` [N] (warm start: the previous step's).
    pub(crate) sol: Vec<f64>,
    /// `delta_k - gap_k` at n+1 [m].
    pub(crate) defl: Vec<f64>,
    /// `delta_k'` at n+1 [m/s] (only computed for damped flanks).
    pub(crate) rate: Vec<f64>,
    /// Flank forces at n+1 [N] (>= 0).
    pub(crate) force: Vec<f64>,
    /// Some flank is damped (fixed at [`FlankSet::new`]).
    damped: bool,
    work: FlankWork,
}

impl FlankSet {
    /// Flanks with these gaps [m] and dampings [N s/m], none active, no force.
    pub(crate) fn new(gap: Vec<f64>, cf: Vec<f64>) -> Self {
        let nf = gap.len();
        let damped = cf.iter().any(|&c| c != 0.0);
        FlankSet {
            damped,
            gap,
            cf,
            kf: vec![0.0; nf],
            psi_us: vec![0.0; nf],
            psi_vs: vec![0.0; nf],
            psi_y: vec![0.0; nf],
            active: vec![false; nf],
            sol: vec![0.0; nf],
            defl: vec![0.0; nf],
            rate: vec![0.0; nf],
            force: vec![0.0; nf],
            work: FlankWork::default(),
        }
    }

    /// Whether some flank is damped (then [`FlankSet::solve`] takes the Newton path).
    pub(crate) fn damped(&self) -> bool {
        self.damped
    }

    /// The contact solve of one step (`g` the Gram matrix `G_kl = g_k . S^-1 g_l`):
    /// [`solve_flanks`] for spring flanks, [`solve_damped_flanks`] when some flank
    /// is damped. `false` if it did not converge.
    pub(crate) fn solve(&mut self, g: &[Vec<f64>], scheme: &Scheme, dt: f64) -> bool {
        let (bdt2, gdt, af) = (scheme.beta * dt * dt, scheme.gamma * dt, scheme.alpha_f);
        if self.damped {
            solve_damped_flanks(self, g, bdt2, gdt, af)
        } else {
            let FlankSet {
                gap,
                kf,
                psi_us,
                psi_y,
                active,
                sol,
                defl,
                work,
                ..
            } = self;
            solve_flanks(psi_us, psi_y, g, kf, gap, bdt2, af, active, sol, defl, work)
        }
    }

    /// The flank forces at n+1 by the mesh force law and the pinion torques
    /// `F_drive r_b1` [N m] they give; `true` if some mesh is fully separated.
    pub(crate) fn forces(&mut self, rb1: &[f64], torque: &mut [f64]) -> bool {
        for k in 0..self.force.len() {
            self.force[k] = if !self.active[k] {
                0.0
            } else if self.damped {
                let d = self.defl[k];
                let (p, s) = penetration(d, f64::INFINITY);
                contact_force(p, s, self.rate[k], self.kf[k], self.cf[k]).force_n
            } else {
                // the law without damping: k p, as `contact_force` gives it with c = 0
                self.kf[k] * self.defl[k].max(0.0)
            };
        }
        let mut separated = false;
        for j in 0..torque.len() {
            torque[j] = self.force[2 * j] * rb1[j];
            separated |= self.force[2 * j] == 0.0 && self.force[2 * j + 1] == 0.0;
        }
        separated
    }
}

/// Work arrays of [`solve_flanks`]: the active flanks and their dense system, sized
/// for every flank once, so that a step allocates and clears nothing.
#[derive(Debug, Default)]
pub(crate) struct FlankWork {
    ids: Vec<usize>,
    amat: Vec<f64>,
    b: Vec<f64>,
    res: Vec<f64>,
    trial: Vec<f64>,
    diag: Vec<f64>,
}

impl FlankWork {
    fn fit(&mut self, nf: usize) {
        if self.ids.len() < nf {
            self.ids.resize(nf, 0);
            self.amat.resize(nf * nf, 0.0);
            self.b.resize(nf, 0.0);
            self.res.resize(nf, 0.0);
            self.trial.resize(nf, 0.0);
            self.diag.resize(nf, 0.0);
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
fn solve_flanks(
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

/// Contact solve of one step with damped flanks. The force of flank `k` at n+1 is
/// the mesh force law [`contact_force`] (spring, damping fading in over the first
/// 0.1 um of penetration, no tension) of its deflection and rate, both linear in the
/// unknowns `x_l = (1 - a_f) F_l` through the Newmark corrector:
///
/// `psi_a_k = psi_y_k - sum_l G_kl x_l` (`g_k . a_{n+1}`),
/// `delta_k - gap_k = psi_us_k + beta dt^2 psi_a_k - gap_k`,
/// `delta_k' = psi_vs_k + gamma dt psi_a_k`,
///
/// so that with a spring and a damper in contact the flank is a spring of
/// `k + c gamma / (beta dt)` with a shifted gap. The small system
/// `R_k(x) = x_k - (1 - a_f) F_k(delta_k(x), delta_k'(x)) = 0` is solved by Newton's
/// method from the previous step's `x`, Jacobian
/// `J_kl = d_kl + (1 - a_f)(dF_k/d delta beta dt^2 + dF_k/d delta' gamma dt) G_kl`,
/// with step halving on `|R|`; converged when `max |R_k| <= 1e-10 max(1 N, max |x|)`
/// (50 iterations). Returns `x` in `sol`, `delta - gap` in `defl`, `delta'` in `rate`,
/// the flanks with force in `active`.
fn solve_damped_flanks(fs: &mut FlankSet, g: &[Vec<f64>], bdt2: f64, gdt: f64, af: f64) -> bool {
    let nf = fs.gap.len();
    fs.work.fit(nf);
    let tol = |x: &[f64]| 1e-10 * x.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    let mut norm = damped_residual(fs, g, bdt2, gdt, af, false);
    for _ in 0..50 {
        if norm <= tol(&fs.sol) {
            return true;
        }
        // Newton direction: J dx = -R
        {
            let w = &mut fs.work;
            for r in 0..nf {
                for c in 0..nf {
                    w.amat[r * nf + c] = w.diag[r] * g[r][c] + if r == c { 1.0 } else { 0.0 };
                }
                w.b[r] = -w.res[r];
            }
            gauss_solve(&mut w.amat[..nf * nf], &mut w.b[..nf]);
        }
        let mut t = 1.0;
        let mut accepted = false;
        for _ in 0..30 {
            for k in 0..nf {
                fs.work.trial[k] = fs.sol[k] + t * fs.work.b[k];
            }
            let trial_norm = damped_residual(fs, g, bdt2, gdt, af, true);
            if trial_norm < (1.0 - 1e-4 * t) * norm || trial_norm <= tol(&fs.work.trial) {
                norm = trial_norm;
                accepted = true;
                break;
            }
            t *= 0.5;
        }
        let FlankSet { sol, work, .. } = fs;
        sol[..nf].copy_from_slice(&work.trial[..nf]);
        if !accepted {
            norm = damped_residual(fs, g, bdt2, gdt, af, false);
        }
    }
    norm <= tol(&fs.sol)
}

/// The residual `R(x)` of [`solve_damped_flanks`] at `x` = `sol` (or the trial
/// point), into `work.res`, the law's tangents `(1 - a_f)(F_delta beta dt^2 + F_rate
/// gamma dt)` into `work.diag`, and `defl`, `rate`, `active` at that point;
/// returns `max |R_k|` [N].
fn damped_residual(
    fs: &mut FlankSet,
    g: &[Vec<f64>],
    bdt2: f64,
    gdt: f64,
    af: f64,
    at_trial: bool,
) -> f64 {
    let FlankSet {
        gap,
        cf,
        kf,
        psi_us,
        psi_vs,
        psi_y,
        active,
        sol,
        defl,
        rate,
        work,
        ..
    } = fs;
    let FlankWork {
        res, trial, diag, ..
    } = work;
    let x: &[f64] = if at_trial { trial } else { sol };
    let mut worst = 0.0f64;
    for k in 0..gap.len() {
        let psi_a = psi_y[k] - g[k].iter().zip(x).map(|(a, b)| a * b).sum::<f64>();
        let d = psi_us[k] + bdt2 * psi_a - gap[k];
        let r = psi_vs[k] + gdt * psi_a;
        let (p, s) = penetration(d, f64::INFINITY);
        let f = contact_force(p, s, r, kf[k], cf[k]);
        defl[k] = d;
        rate[k] = r;
        active[k] = f.force_n != 0.0;
        res[k] = x[k] - (1.0 - af) * f.force_n;
        diag[k] = (1.0 - af) * (f.d_delta_n_per_m * bdt2 + f.d_rate_n_s_per_m * gdt);
        worst = worst.max(res[k].abs());
    }
    worst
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
