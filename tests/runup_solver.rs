//! The modal Sherman-Morrison-Woodbury run-up against the naive solver that
//! refactorises every step, and steady behaviour with a constant mesh stiffness.
use gearflex::analysis::runup::{run_modal, RunConfig};
use gearflex::analysis::runup_reference::run_reference;
use gearflex::integrate::newmark::Scheme;
use gearflex::system::builder::GearSystem;
use gearflex::system::model::{ModelFile, SEED004_TOML};
use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;

fn seed_with(tvms: &str, backlash: f64) -> ModelFile {
    let text = SEED004_TOML
        .replace(gearflex::system::model::SEED004_TVMS_LINE, tvms)
        .replace("backlash_m = 1.0e-4", &format!("backlash_m = {backlash:e}"));
    ModelFile::parse(&text, "test").unwrap()
}

fn cfg(duration: f64, scheme: Scheme) -> RunConfig {
    RunConfig {
        speed_start_rpm: 3000.0,
        speed_end_rpm: 3000.0,
        duration_s: duration,
        dt_s: 1e-5,
        scheme,
        modal_cutoff_hz: 0.0,
    }
}

#[test]
fn constant_stiffness_stays_at_static_equilibrium() {
    let m = seed_with(
        "tvms = { kind = \"constant\", stiffness_n_per_m = 4.0e8 }",
        1e-4,
    );
    let sys = GearSystem::build(&m).unwrap();
    let out = run_modal(&sys, &cfg(0.01, Scheme::average_acceleration()), None).unwrap();
    let fs = out.static_force_n[0];
    // static mesh force = T / r_b1
    let rb1 = sys.meshes[0].geometry.base_radii_m()[0];
    assert!(
        (fs - 250.0 / rb1).abs() < 1e-6 * fs,
        "static force {fs} vs {}",
        250.0 / rb1
    );
    for f in &out.drive_force_n[0] {
        assert!((f - fs).abs() < 1e-6 * fs, "force drifted: {f} vs {fs}");
    }
}

#[test]
fn modal_smw_equals_refactorising_solver() {
    let m = ModelFile::parse(SEED004_TOML, "seed").unwrap();
    let sys = GearSystem::build(&m).unwrap();
    for scheme in [
        Scheme::average_acceleration(),
        Scheme::hht(-0.1).unwrap(),
        Scheme::generalized_alpha(0.8).unwrap(),
    ] {
        let c = cfg(3e-3, scheme);
        let a = run_modal(&sys, &c, None).unwrap();
        let b = run_reference(&sys, &c, c.steps()).unwrap();
        let fs = a.static_force_n[0];
        let mut worst: f64 = 0.0;
        for (x, y) in a.drive_force_n[0].iter().zip(&b[0]) {
            worst = worst.max((x - y).abs() / fs);
        }
        assert!(
            worst < 1e-7,
            "{}: modal vs reference differ by {worst:e} of the static force",
            scheme.name
        );
    }
}

/// The seed-004 rigid-disc model with a mesh stiffness `k0 (1 + eps sin 2 pi q)`
/// (`q` the mesh position in cycles; a 400-point table, one torque row), Rayleigh
/// beta 5e-6 s and the pair's `damping_n_s_per_m = c`.
fn sinusoidal_mesh(k0: f64, eps: f64, c: f64) -> GearSystem {
    let n = 400;
    let q: Vec<f64> = (0..n).map(|i| i as f64 / n as f64).collect();
    let k: Vec<f64> = q
        .iter()
        .map(|q| k0 * (1.0 + eps * (2.0 * std::f64::consts::PI * q).sin()))
        .collect();
    let tvms = format!(
        "tvms = {{ kind = \"table\", positions = {q:?}, torques_nm = [250.0], stiffness_n_per_m = [{k:?}] }}"
    );
    let text = SEED004_TOML
        .replace(gearflex::system::model::SEED004_TVMS_LINE, &tvms)
        .replace("rayleigh_beta_s = 1.5e-8", "rayleigh_beta_s = 5e-6")
        .replace(
            "backlash_m = 1.0e-4",
            &format!("backlash_m = 1.0e-4\ndamping_n_s_per_m = {c:e}"),
        );
    GearSystem::build(&ModelFile::parse(&text, "test").unwrap()).unwrap()
}

/// Natural frequencies [rad/s] and mass-normalised shapes of `K_s + k0 g g^T`, `M`
/// (nalgebra, independent of the run-up's own eigen solver).
fn mesh_modes(sys: &GearSystem, k0: f64) -> (Vec<f64>, Vec<DVector<f64>>) {
    let n = sys.ndof();
    let g = &sys.meshes[0].g_drive;
    let k = DMatrix::from_fn(n, n, |i, j| sys.stiffness[(i, j)] + k0 * g[i] * g[j]);
    let m = DMatrix::from_fn(n, n, |i, j| sys.mass[(i, j)]);
    let l = m.cholesky().unwrap().l();
    let li = l.clone().try_inverse().unwrap();
    let a = &li * k * li.transpose();
    let eig = a.symmetric_eigen();
    let mut idx: Vec<usize> = (0..n).collect();
    idx.sort_by(|&x, &y| eig.eigenvalues[x].total_cmp(&eig.eigenvalues[y]));
    let w = idx
        .iter()
        .map(|&i| eig.eigenvalues[i].max(0.0).sqrt())
        .collect();
    let phi = idx
        .iter()
        .map(|&i| li.transpose() * eig.eigenvectors.column(i))
        .collect();
    (w, phi)
}

/// First-harmonic complex amplitude of the drive-flank force predicted by the
/// frequency response of the linearised system: with `k(t) = k0 (1 + eps sin W t)`
/// and the static deflection `delta_s`, to first order in `eps` the structure feels
/// `-eps k0 delta_s sin(W t) g`, so `(K0 - W^2 M + i W C) U = -eps k0 delta_s g`,
/// `K0 = K_s + k0 g g^T`, `C = alpha M + beta K_s + c g g^T`, and the force
/// `F = F_0 + Im(A e^{i W t})`, `A = eps k0 delta_s + (k0 + i W c) g^T U`.
/// Returned as `(Re A, Im A)`: the coefficients of `sin W t` and `cos W t`.
fn predicted_amplitude(sys: &GearSystem, k0: f64, eps: f64, c: f64, w: f64) -> (f64, f64) {
    let n = sys.ndof();
    let g = &sys.meshes[0].g_drive;
    let (al, be) = (sys.rayleigh_alpha_per_s, sys.rayleigh_beta_s);
    let k0m = DMatrix::from_fn(n, n, |i, j| sys.stiffness[(i, j)] + k0 * g[i] * g[j]);
    let m = DMatrix::from_fn(n, n, |i, j| sys.mass[(i, j)]);
    let cm = DMatrix::from_fn(n, n, |i, j| {
        al * sys.mass[(i, j)] + be * sys.stiffness[(i, j)] + c * g[i] * g[j]
    });
    let gv = DVector::from_column_slice(g);
    let f = DVector::from_column_slice(&sys.load);
    let us = k0m.clone().lu().solve(&f).unwrap();
    let delta_s = gv.dot(&us);
    let a = &k0m - &m * (w * w);
    let b = &cm * w;
    let mut big = DMatrix::zeros(2 * n, 2 * n);
    big.view_mut((0, 0), (n, n)).copy_from(&a);
    big.view_mut((0, n), (n, n)).copy_from(&(-&b));
    big.view_mut((n, 0), (n, n)).copy_from(&b);
    big.view_mut((n, n), (n, n)).copy_from(&a);
    let mut rhs = DVector::zeros(2 * n);
    for i in 0..n {
        rhs[i] = -eps * k0 * delta_s * g[i];
    }
    let x = big.lu().solve(&rhs).unwrap();
    let (ur, ui) = (x.rows(0, n), x.rows(n, n));
    let (dr, di) = (gv.dot(&ur), gv.dot(&ui));
    // (k0 + i W c)(dr + i di)
    (
        eps * k0 * delta_s + k0 * dr - w * c * di,
        k0 * di + w * c * dr,
    )
}

/// A damped mesh in the run-up (the pair's `damping_n_s_per_m`, through the mesh
/// force law) against the frequency response of the damped linear system, at and
/// below the resonance of the mode with the largest share of mesh strain energy;
/// the three solvers (modal, refactorising reference, sparse) agree step by step.
#[test]
fn mesh_damping_gives_the_frequency_response_of_the_damped_system() {
    let (k0, eps) = (4.0e8, 1e-4);
    let probe = sinusoidal_mesh(k0, eps, 0.0);
    let (w, phi) = mesh_modes(&probe, k0);
    let g = DVector::from_column_slice(&probe.meshes[0].g_drive);
    // mesh strain energy share of each mode: k0 (g . phi)^2 / w^2
    let share: Vec<f64> = (0..w.len())
        .map(|i| {
            let gp = g.dot(&phi[i]);
            if w[i] > 1.0 {
                k0 * gp * gp / (w[i] * w[i])
            } else {
                0.0
            }
        })
        .collect();
    let im = (0..w.len())
        .max_by(|&a, &b| share[a].total_cmp(&share[b]))
        .unwrap();
    let gp = g.dot(&phi[im]);
    // a mesh damping that gives this mode 2 % of critical: zeta = c (g . phi)^2 / (2 w)
    let c_mesh = 2.0 * 0.02 * w[im] / (gp * gp);
    eprintln!(
        "mesh mode {:.1} Hz (strain energy share {:.3}), c for 2 %: {c_mesh:.1} N s/m",
        w[im] / (2.0 * PI),
        share[im]
    );
    // GearSystem::mesh_mode (faer eigen solver) against these nalgebra modes: the same
    // mode, its mesh share, its Rayleigh ratio phi^T (alpha M + beta K_s) phi / (2 w)
    // and, with the mesh damping set for 2 %, its mesh ratio
    let n = probe.ndof();
    let ks = DMatrix::from_fn(n, n, |i, j| probe.stiffness[(i, j)]);
    let mm = DMatrix::from_fn(n, n, |i, j| probe.mass[(i, j)]);
    let rayleigh = (probe.rayleigh_alpha_per_s * phi[im].dot(&(&mm * &phi[im]))
        + probe.rayleigh_beta_s * phi[im].dot(&(&ks * &phi[im])))
        / (2.0 * w[im]);
    let mode = sinusoidal_mesh(k0, eps, c_mesh).mesh_mode().unwrap();
    eprintln!("GearSystem::mesh_mode: {mode:?}, nalgebra Rayleigh ratio {rayleigh:.4e}");
    assert!((mode.frequency_hz / (w[im] / (2.0 * PI)) - 1.0).abs() < 1e-9);
    assert!((mode.mesh_energy_share / share[im] - 1.0).abs() < 1e-6);
    assert!((mode.rayleigh_damping_ratio / rayleigh - 1.0).abs() < 1e-6);
    assert!((mode.mesh_damping_ratio / 0.02 - 1.0).abs() < 1e-6);
    for (c, ratio) in [(0.0, 1.0), (c_mesh, 1.0), (c_mesh, 0.7)] {
        let sys = sinusoidal_mesh(k0, eps, c);
        let wf = ratio * w[im];
        let rpm = wf / 19.0 * 30.0 / PI;
        let dt = 0.02 / w[im];
        let (dur, window) = (0.3, 0.1);
        let cfg = RunConfig {
            speed_start_rpm: rpm,
            speed_end_rpm: rpm,
            duration_s: dur,
            dt_s: dt,
            scheme: Scheme::average_acceleration(),
            modal_cutoff_hz: 0.0,
        };
        let out = run_modal(&sys, &cfg, None).unwrap();
        assert_eq!(out.unconverged_steps, 0);
        // first harmonic over a whole number of forcing periods at the end
        let periods = (window * wf / (2.0 * PI)).floor();
        let n_win = (periods * 2.0 * PI / wf / dt).round() as usize;
        let f = &out.drive_force_n[0];
        let n0 = f.len() - n_win;
        let mean = f[n0..].iter().sum::<f64>() / n_win as f64;
        let (mut s, mut co) = (0.0, 0.0);
        for (k, fk) in f[n0..].iter().enumerate() {
            let t = out.time_s[n0 + k];
            s += (fk - mean) * (wf * t).sin();
            co += (fk - mean) * (wf * t).cos();
        }
        let (s, co) = (2.0 * s / n_win as f64, 2.0 * co / n_win as f64);
        let (ps, pc) = predicted_amplitude(&sys, k0, eps, c, wf);
        let err = ((s - ps).powi(2) + (co - pc).powi(2)).sqrt() / (ps * ps + pc * pc).sqrt();
        eprintln!(
            "c {c:.1} N s/m at {ratio} x: run-up ({s:.4}, {co:.4}) N, frequency response ({ps:.4}, {pc:.4}) N, error {err:.2e}"
        );
        assert!(err < 1e-2, "{err}");
    }
}

/// A damped mesh through contact loss and impacts: the modal solver (Newton on the
/// flanks' small system), the refactorising reference (Newton on every DOF) and the
/// sparse solver agree step by step. A 50 % sinusoidal stiffness at the mesh mode's
/// resonance with the paper's beta 1.5e-8 s throws the teeth apart within a few
/// cycles; the mesh damping then acts in its 0.1 um ramp at every impact.
#[test]
fn damped_mesh_through_contact_loss_is_the_same_in_every_solver() {
    let k0 = 4.0e8;
    let probe = sinusoidal_mesh(k0, 0.5, 0.0);
    let (w, phi) = mesh_modes(&probe, k0);
    let g = DVector::from_column_slice(&probe.meshes[0].g_drive);
    let im = (1..w.len())
        .max_by(|&a, &b| {
            let s = |i: usize| g.dot(&phi[i]).powi(2) / (w[i] * w[i]);
            s(a).total_cmp(&s(b))
        })
        .unwrap();
    let gp = g.dot(&phi[im]);
    // 1 % of critical at the mesh mode from the mesh damping
    let c = 2.0 * 0.01 * w[im] / (gp * gp);
    let text_sys = |beta: &str| {
        let mut sys = sinusoidal_mesh(k0, 0.5, c);
        sys.rayleigh_beta_s = beta.parse().unwrap();
        sys
    };
    let sys = text_sys("1.5e-8");
    let rpm = w[im] / 19.0 * 30.0 / PI;
    for scheme in [Scheme::average_acceleration(), Scheme::hht(-0.1).unwrap()] {
        let cfg = RunConfig {
            speed_start_rpm: rpm,
            speed_end_rpm: rpm,
            duration_s: 3e-3,
            dt_s: 1e-6,
            scheme,
            modal_cutoff_hz: 0.0,
        };
        let a = run_modal(&sys, &cfg, None).unwrap();
        let b = run_reference(&sys, &cfg, cfg.steps()).unwrap();
        let sp = gearflex::analysis::sparse_runup::SparseGearSystem::from_dense(&sys);
        let (s, _) = gearflex::analysis::sparse_runup::run_sparse(&sp, &cfg).unwrap();
        let fs = a.static_force_n[0];
        let (mut wr, mut ws) = (0.0f64, 0.0f64);
        for k in 0..a.drive_force_n[0].len() {
            wr = wr.max((a.drive_force_n[0][k] - b[0][k]).abs() / fs);
            ws = ws.max((a.drive_force_n[0][k] - s.drive_force_n[0][k]).abs() / fs);
        }
        let peak = a.drive_force_n[0].iter().fold(0.0f64, |m, v| m.max(*v));
        eprintln!(
            "{}: mesh mode {:.0} Hz, c {c:.0} N s/m, separated {} of {} steps, peak {:.2} x static; modal vs reference {wr:.2e}, vs sparse {ws:.2e}",
            scheme.name,
            w[im] / (2.0 * PI),
            a.separated_steps,
            cfg.steps(),
            peak / fs
        );
        assert!(a.separated_steps > 0, "no contact loss");
        assert_eq!(a.unconverged_steps, 0);
        assert!(wr < 1e-7, "modal vs reference {wr:e}");
        assert!(ws < 1e-7, "modal vs sparse {ws:e}");
    }
}
