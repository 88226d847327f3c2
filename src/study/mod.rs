//! Studies that compare model variants. [`web_flexibility`]: the seed-004 pair
//! with the driven gear as a Guyan-reduced solid body, thick web against thin
//! web (Bruzzone & Rosso 2022, section 3, Figures 9-12).

use crate::error::{Error, Result};
use crate::io::four_digits;
use crate::job::{run_job_full, JobResult};
use crate::signal::plot::{campbell_plot, points_plot, NaturalSet};
use crate::system::model::{ModelFile, SEED004_FE_THICK_TOML, SEED004_FE_THIN_TOML};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

pub mod ensemble;

/// Members of the round-off ensemble the web study runs per web by default.
pub const DEFAULT_MEMBERS: usize = 16;

/// One web variant's numbers.
#[derive(Debug, Clone)]
pub struct WebNumbers {
    /// `thick` or `thin`.
    pub web: String,
    /// Natural frequencies of the assembled system (mean mesh stiffness) [Hz].
    pub natural_hz: Vec<f64>,
    /// Largest peak-to-peak of the pinion-shaft torque in a speed band [N m].
    pub torque_ptp_max_nm: f64,
    /// Mean over speed bands of that peak-to-peak [N m].
    pub torque_ptp_mean_nm: f64,
    /// Largest peak-to-peak of the B1_1 radial force in a speed band [N].
    pub radial_ptp_max_n: f64,
    /// Mean over speed bands [N].
    pub radial_ptp_mean_n: f64,
    /// Largest dynamic factor and its speed [rpm].
    pub df_max: (f64, f64),
    /// Peak amplitude of the k-th mesh harmonic (k = 1..4) in the pinion torque
    /// [N m] and the speed where it occurs [rpm].
    pub harmonic_peaks: Vec<(f64, f64)>,
    /// Modes crossed by the 4th mesh harmonic inside the run-up: (Hz, rpm).
    pub crossings_h4: Vec<(f64, f64)>,
    /// Reduction: mesh DOFs, reduced DOFs, wall time [s].
    pub reduction: (usize, usize, f64),
    /// Run-up wall time [s] (500 000 steps).
    pub runup_wall_s: f64,
    /// The mode with the largest mesh strain energy and its damping ratios.
    pub mesh_mode: crate::system::checks::MeshMode,
    /// Rayleigh alpha [1/s] and beta [s], mesh damping [N s/m] of the run.
    pub damping: (f64, f64, f64),
    /// Share of the steps with a mesh fully separated [-].
    pub separated_fraction: f64,
}

/// Result of [`web_flexibility`].
pub struct WebFlexibility {
    /// Thick then thin.
    pub cases: Vec<WebNumbers>,
    /// Thick then thin: the round-off ensemble of each run-up
    /// ([`ensemble::ensemble`]; member 0 is the run in `cases`).
    pub ensembles: Vec<ensemble::Ensemble>,
    /// Text report (also written to `report.txt`).
    pub report: String,
    /// Files written.
    pub files: Vec<PathBuf>,
}

fn probe_index(r: &JobResult, name: &str) -> Result<usize> {
    r.system
        .probes
        .iter()
        .position(|p| p.name == name)
        .ok_or_else(|| Error::UnknownName {
            kind: "probe",
            name: name.into(),
            by: "web_flexibility".into(),
        })
}

/// Run thick and thin webs, write each case's outputs to `out/<case>/` and the
/// side-by-side comparison to `out/`. `duration_s` shortens the run-up (the same
/// speed ramp over a shorter time, [s]); `None` runs the built-in models' 5 s.
pub fn web_flexibility(
    out: &Path,
    duration_s: Option<f64>,
    progress: &crate::io::Reporter,
) -> Result<WebFlexibility> {
    web_flexibility_with(out, duration_s, &[], progress)
}

/// [`web_flexibility`] with parameters of both built-in models changed by path
/// (`damping.rayleigh_beta_s`, `gear_pairs.mesh1.damping_n_s_per_m`, ...; the same
/// paths as `gearflex run --set`), for example the paper's Rayleigh pair with a
/// mesh damping.
pub fn web_flexibility_with(
    out: &Path,
    duration_s: Option<f64>,
    changes: &[(String, toml::Value)],
    progress: &crate::io::Reporter,
) -> Result<WebFlexibility> {
    web_flexibility_ensemble(out, duration_s, changes, DEFAULT_MEMBERS, progress)
}

/// [`web_flexibility_with`] with `members` run-ups per web in the round-off ensemble
/// ([`ensemble`]: member `i` with the pinion torque times `1 + i 1e-9`; 1 runs the
/// model alone). The
/// report says whether the run-up is deterministic and, if it is not, compares the
/// webs by their ensemble means.
pub fn web_flexibility_ensemble(
    out: &Path,
    duration_s: Option<f64>,
    changes: &[(String, toml::Value)],
    members: usize,
    progress: &crate::io::Reporter,
) -> Result<WebFlexibility> {
    if members == 0 {
        return Err(Error::param(
            "members",
            "the ensemble needs at least one run-up (1 = the model alone)",
        ));
    }
    if let Some(d) = duration_s {
        if !(d.is_finite() && d > 0.0) {
            return Err(Error::param(
                "duration_s",
                format!("the run-up's length must be positive and finite, got {d}"),
            ));
        }
    }
    std::fs::create_dir_all(out).map_err(|e| Error::Io {
        path: out.display().to_string(),
        source: e,
    })?;
    let mut results = Vec::new();
    for (web, text) in [
        ("thick", SEED004_FE_THICK_TOML),
        ("thin", SEED004_FE_THIN_TOML),
    ] {
        let file = format!("<built-in seed004_fe_{web}.toml>");
        let text = crate::model::path::apply(text, changes, &file)?;
        let mut model = ModelFile::parse(&text, &file)?;
        if let (Some(d), Some(run)) = (duration_s, model.run.as_mut()) {
            run.duration_s = d;
        }
        let r = run_job_full(&model, &out.join(&model.name), progress)?;
        results.push((web.to_string(), r));
    }
    let mut files: Vec<PathBuf> = results
        .iter()
        .flat_map(|(_, r)| r.summary.files.clone())
        .collect();
    let (r0, cfg) = (&results[0].1, results[0].1.config.clone());
    let m0 = &r0.system.meshes[0];
    // what the plots and the report say about the mesh stiffness they were made with
    let tvms_tag = if m0.tvms.label.contains("STAND-IN") {
        "STAND-IN TVMS"
    } else if m0.tvms.label.starts_with("potential-energy") {
        "potential-energy TVMS"
    } else {
        "user TVMS"
    };
    let z1 = m0.geometry.z1 as f64 * m0.speed_ratio;
    let rpm_range = (
        cfg.speed_start_rpm.min(cfg.speed_end_rpm),
        cfg.speed_start_rpm.max(cfg.speed_end_rpm),
    );
    let slope = z1 / 60.0; // mesh frequency per rpm [Hz/rpm]
    let fmax = 4.2 * slope * rpm_range.1;
    let mut cases = Vec::new();
    let mut torque_ptp = Vec::new();
    let mut radial_ptp = Vec::new();
    let mut dfs = Vec::new();
    let mut h4 = Vec::new();
    let mut ensembles = Vec::new();
    for (web, r) in &results {
        let ti = probe_index(r, "pinion_torque_Nm")?;
        let bi = probe_index(r, "B1_1_radial_force_N")?;
        let o = &r.output;
        let an = ensemble::analyse(o, &r.config, ti, bi, z1);
        let [tmax, tmean, rmax, rmean, _, _] = an.figures.values;
        ensembles.push(ensemble::ensemble(
            &r.system,
            &r.config,
            an.figures,
            members,
            (ti, bi, z1),
            (&format!("{web} web: round-off ensemble"), progress),
        )?);
        let natural_hz = r.system.natural_frequencies_hz()?;
        let crossings_h4: Vec<(f64, f64)> = natural_hz
            .iter()
            .filter(|&&f| f > 1.0)
            .map(|&f| (f, f / (4.0 * slope)))
            .filter(|&(_, n)| n >= rpm_range.0 && n <= rpm_range.1)
            .collect();
        let fe = r.system.fe_bodies.first();
        cases.push(WebNumbers {
            web: web.clone(),
            natural_hz,
            torque_ptp_max_nm: tmax,
            torque_ptp_mean_nm: tmean,
            radial_ptp_max_n: rmax,
            radial_ptp_mean_n: rmean,
            df_max: (r.summary.df_max, r.summary.df_max_rpm),
            harmonic_peaks: an.harmonic_peaks,
            crossings_h4,
            reduction: fe
                .map(|b| (b.mesh_dofs, b.reduced_dofs, b.reduce_wall_s))
                .unwrap_or((0, 0, 0.0)),
            runup_wall_s: r.summary.wall_s,
            mesh_mode: r.system.mesh_mode()?,
            damping: (
                r.system.rayleigh_alpha_per_s,
                r.system.rayleigh_beta_s,
                r.system.meshes[0].damping_n_s_per_m,
            ),
            separated_fraction: o.separated_steps as f64 / (o.time_s.len().max(2) - 1) as f64,
        });
        torque_ptp.push(an.torque_ptp);
        radial_ptp.push(an.radial_ptp);
        dfs.push(an.dynamic_factor);
        h4.push(an.h4_track);
    }
    // plots
    let plot = |name: &str, f: &dyn Fn(&Path) -> Result<()>| -> Result<PathBuf> {
        let p = out.join(name);
        let tmp = p.with_extension("partial.png");
        f(&tmp)?;
        std::fs::rename(&tmp, &p).map_err(|e| Error::Io {
            path: p.display().to_string(),
            source: e,
        })?;
        Ok(p)
    };
    files.push(plot("compare_pinion_torque_ptp.png", &|p| {
        points_plot(
            p,
            &format!(
                "Pinion-shaft torque: peak-to-peak per speed band, thick vs thin web [{tvms_tag}]"
            ),
            "pinion speed [rpm]",
            "torque peak-to-peak [N m]",
            &[("thick web", &torque_ptp[0]), ("thin web", &torque_ptp[1])],
        )
    })?);
    files.push(plot("compare_B1_1_radial_force_ptp.png", &|p| {
        points_plot(
            p,
            &format!("Radial force on bearing B1,1: peak-to-peak per speed band [{tvms_tag}]"),
            "pinion speed [rpm]",
            "force peak-to-peak [N]",
            &[("thick web", &radial_ptp[0]), ("thin web", &radial_ptp[1])],
        )
    })?);
    files.push(plot("compare_dynamic_factor.png", &|p| {
        points_plot(
            p,
            &format!("Dynamic factor per mesh cycle, thick vs thin web [{tvms_tag}]"),
            "pinion speed [rpm]",
            "DF [-]",
            &[("thick web", &dfs[0]), ("thin web", &dfs[1])],
        )
    })?);
    files.push(plot("compare_4th_harmonic_torque.png", &|p| {
        points_plot(
            p,
            "Order tracking: 4th mesh harmonic of the pinion torque (STFT amplitude)",
            "pinion speed [rpm]",
            "amplitude [N m]",
            &[("thick web", &h4[0]), ("thin web", &h4[1])],
        )
    })?);
    let harmonics: Vec<(String, f64)> = (1..=4)
        .map(|k| (format!("{k} x mesh"), k as f64 * slope))
        .collect();
    files.push(plot("campbell.png", &|p| {
        campbell_plot(
            p,
            "Campbell diagram: system modes (mean mesh stiffness) vs mesh harmonics; circles = crossings",
            rpm_range,
            fmax,
            &harmonics,
            &[
                NaturalSet { label: "thick web modes", freqs_hz: &cases[0].natural_hz, color: 0 },
                NaturalSet { label: "thin web modes", freqs_hz: &cases[1].natural_hz, color: 1 },
            ],
        )
    })?);
    // natural frequency table
    let nf = out.join("natural_frequencies.csv");
    {
        let mut s = String::from("mode,thick_hz,thin_hz\n");
        let n = cases[0].natural_hz.len().max(cases[1].natural_hz.len());
        for i in 0..n {
            let g = |c: &WebNumbers| {
                c.natural_hz
                    .get(i)
                    .map(|f| format!("{f:.3}"))
                    .unwrap_or_default()
            };
            let _ = writeln!(s, "{},{},{}", i + 1, g(&cases[0]), g(&cases[1]));
        }
        crate::io::write_text_atomic(&nf, &s)?;
    }
    files.push(nf);
    let mut report = report_text(&cases, &ensembles, fmax, rpm_range, &m0.tvms.label);
    report.push_str(&coupling_text()?);
    let rp = out.join("report.txt");
    crate::io::write_text_atomic(&rp, &report)?;
    files.push(rp);
    Ok(WebFlexibility {
        cases,
        ensembles,
        report,
        files,
    })
}

fn report_text(
    c: &[WebNumbers],
    ens: &[ensemble::Ensemble],
    fmax: f64,
    rpm: (f64, f64),
    tvms: &str,
) -> String {
    let (a, b) = (&c[0], &c[1]);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Web flexibility, seed-004 pair (driven gear + shaft as one Guyan-reduced hex20 body)."
    );
    let _ = writeln!(
        s,
        "Mesh stiffness: {tvms} (not the paper's GeDy TrAss TVMS); Rayleigh alpha = {:e} 1/s, beta = {:e} s; mesh damping {} N s/m.",
        a.damping.0, a.damping.1, a.damping.2
    );
    for c in [a, b] {
        let m = &c.mesh_mode;
        let _ = writeln!(
            s,
            "{} web: mesh mode {:.0} Hz ({:.0} % of its strain energy in the mesh), damping ratio {:.2e} Rayleigh + {:.2e} mesh; contact lost in {:.2} % of the steps.",
            c.web,
            m.frequency_hz,
            100.0 * m.mesh_energy_share,
            m.rayleigh_damping_ratio,
            m.mesh_damping_ratio,
            100.0 * c.separated_fraction
        );
    }
    let _ = writeln!(
        s,
        "Run-up {:.0} -> {:.0} rpm of the pinion.\n",
        rpm.0, rpm.1
    );
    let _ = writeln!(s, "reduction: thick {} -> {} DOF in {:.2} s, thin {} -> {} DOF in {:.2} s; run-up wall time thick {:.2} s, thin {:.2} s",
        a.reduction.0, a.reduction.1, a.reduction.2, b.reduction.0, b.reduction.1, b.reduction.2, a.runup_wall_s, b.runup_wall_s);
    let _ = writeln!(
        s,
        "\nnatural frequencies of the assembled systems below {:.0} Hz [Hz]:",
        fmax
    );
    let _ = writeln!(
        s,
        "{:>5} {:>11} {:>11} {:>8}",
        "mode", "thick", "thin", "thin/thick"
    );
    let n = a
        .natural_hz
        .iter()
        .filter(|&&f| f < fmax)
        .count()
        .max(b.natural_hz.iter().filter(|&&f| f < fmax).count());
    for i in 0..n {
        let (fa, fb) = (
            a.natural_hz.get(i).copied().unwrap_or(f64::NAN),
            b.natural_hz.get(i).copied().unwrap_or(f64::NAN),
        );
        let _ = writeln!(s, "{:>5} {:>11.1} {:>11.1} {:>8.3}", i + 1, fa, fb, fb / fa);
    }
    let ratio = |x: f64, y: f64| y / x;
    let _ = writeln!(
        s,
        "\n{:<44} {:>12} {:>12} {:>10}",
        "quantity", "thick", "thin", "thin/thick"
    );
    let row = |s: &mut String, name: &str, x: f64, y: f64| {
        let _ = writeln!(
            s,
            "{:<44} {:>12.3} {:>12.3} {:>10.3}",
            name,
            x,
            y,
            ratio(x, y)
        );
    };
    row(
        &mut s,
        "pinion torque p-p, max over speed [N m]",
        a.torque_ptp_max_nm,
        b.torque_ptp_max_nm,
    );
    row(
        &mut s,
        "pinion torque p-p, mean over speed [N m]",
        a.torque_ptp_mean_nm,
        b.torque_ptp_mean_nm,
    );
    row(
        &mut s,
        "B1,1 radial force p-p, max [N]",
        a.radial_ptp_max_n,
        b.radial_ptp_max_n,
    );
    row(
        &mut s,
        "B1,1 radial force p-p, mean [N]",
        a.radial_ptp_mean_n,
        b.radial_ptp_mean_n,
    );
    row(&mut s, "dynamic factor, max [-]", a.df_max.0, b.df_max.0);
    let _ = writeln!(
        s,
        "{:<44} {:>12.0} {:>12.0}",
        "  at pinion speed [rpm]", a.df_max.1, b.df_max.1
    );
    for k in 0..4 {
        row(
            &mut s,
            &format!("torque, {} x mesh harmonic peak [N m]", k + 1),
            a.harmonic_peaks[k].0,
            b.harmonic_peaks[k].0,
        );
        let _ = writeln!(
            s,
            "{:<44} {:>12.0} {:>12.0}",
            "  at pinion speed [rpm]", a.harmonic_peaks[k].1, b.harmonic_peaks[k].1
        );
    }
    let cross = |c: &WebNumbers| {
        c.crossings_h4
            .iter()
            .map(|(f, n)| format!("{f:.0} Hz @ {n:.0} rpm"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let _ = writeln!(
        s,
        "\nmodes crossed by the 4th mesh harmonic:\n  thick: {}\n  thin:  {}",
        cross(a),
        cross(b)
    );
    let n_members = ens[0].members.len();
    let chaotic = !ens.iter().all(|e| e.deterministic());
    if n_members > 1 && !chaotic {
        let _ = writeln!(
            s,
            "\nround-off ensemble: {n_members} run-ups per web, their pinion torque 1e-9 apart, give the same figures to 1e-4: the run-up is deterministic and the numbers above stand."
        );
    } else if chaotic {
        let _ = writeln!(
            s,
            "\nround-off ensemble: {n_members} run-ups per web, their pinion torque 1e-9 apart, give DIFFERENT figures: the run-up is chaotic (contact is lost and regained), so each number above is one sample. Ensemble means +- standard error, and the range of the single runs:"
        );
        let _ = writeln!(
            s,
            "{:<44} {:>18} {:>18} {:>14} {:>19} {:>19}",
            "quantity", "thick", "thin", "thin/thick", "thick runs", "thin runs"
        );
        for (q, name) in ensemble::FIGURE_NAMES.iter().enumerate() {
            let ((ma, sa), (mb, sb)) = (ens[0].mean_sd(q), ens[1].mean_sd(q));
            let rn = (n_members as f64).sqrt();
            let (r, se) = ensemble::ratio_of_means(&ens[0], &ens[1], q);
            let (ra, rb) = (ens[0].range(q), ens[1].range(q));
            let _ = writeln!(
                s,
                "{:<44} {:>18} {:>18} {:>14} {:>19} {:>19}",
                name,
                format!("{} +- {}", four_digits(ma), four_digits(sa / rn)),
                format!("{} +- {}", four_digits(mb), four_digits(sb / rn)),
                format!("{r:.3} +- {se:.3}"),
                format!("{} - {}", four_digits(ra.0), four_digits(ra.1)),
                format!("{} - {}", four_digits(rb.0), four_digits(rb.1)),
            );
        }
    }
    let _ = writeln!(s, "\nseed 004 expects the thin web to show higher oscillation of torque and bearing force and a mode crossing the 4th mesh harmonic more strongly{}:",
        if chaotic { " (read from the ensemble means: a difference counts when it exceeds 5 % and two standard errors)" } else { "" });
    // (ratio, its standard error: 0 for a deterministic run)
    let verdict = |name: &str, q: usize, x: f64, y: f64| {
        let (r, se) = if chaotic {
            ensemble::ratio_of_means(&ens[0], &ens[1], q)
        } else {
            (y / x, 0.0)
        };
        let v = if r > 1.05 && r - 2.0 * se > 1.0 {
            "thin higher, as seed 004 expects"
        } else if r < 0.95 && r + 2.0 * se < 1.0 {
            "thin LOWER: not what seed 004 reports"
        } else if chaotic {
            "no difference beyond 5 % and the ensemble's scatter: not the contrast seed 004 reports"
        } else {
            "no clear difference (within 5 %): not the contrast seed 004 reports"
        };
        if chaotic {
            format!("  {name}: thin/thick = {r:.3} +- {se:.3} ({v})")
        } else {
            format!("  {name}: thin/thick = {r:.3} ({v})")
        }
    };
    let _ = writeln!(
        s,
        "{}",
        verdict(
            "torque p-p (mean)",
            1,
            a.torque_ptp_mean_nm,
            b.torque_ptp_mean_nm
        )
    );
    let _ = writeln!(
        s,
        "{}",
        verdict(
            "radial force p-p (mean)",
            3,
            a.radial_ptp_mean_n,
            b.radial_ptp_mean_n
        )
    );
    let _ = writeln!(
        s,
        "{}",
        verdict(
            "4th-harmonic torque peak",
            5,
            a.harmonic_peaks[3].0,
            b.harmonic_peaks[3].0
        )
    );
    s
}

/// Stiffness of the gear node O2 against clamped bearings B2_1, B2_2 when O2 is
/// tied to the base circle by RBE2 (rigid ring) or RBE3 (no added stiffness):
/// `(web, diag K_RBE2, diag K_RBE3)` in ux uy uz [N/m], rx ry rz [N m/rad].
pub fn coupling_comparison() -> Result<Vec<(String, [f64; 6], [f64; 6])>> {
    use crate::fe::assembly::SolidAssembly;
    use crate::fe::material::Isotropic;
    use crate::mesh::generate::{seed004_gear_body, Resolution, Web};
    use crate::reduction::{guyan, CouplingKind, Master};
    let mut out = Vec::new();
    for web in [Web::Thick, Web::Thin] {
        let mesh = seed004_gear_body(web, Resolution::default())?;
        let asm = SolidAssembly::new(&mesh, &Isotropic::STEEL)?;
        let mut diag = [[0.0; 6]; 2];
        for (k, kind) in [CouplingKind::Rbe2, CouplingKind::Rbe3]
            .into_iter()
            .enumerate()
        {
            let ms = vec![
                Master::on_set(&mesh, "B2_1", "seat_1", CouplingKind::Rbe2)?,
                Master::on_set(&mesh, "B2_2", "seat_2", CouplingKind::Rbe2)?,
                Master::on_set(&mesh, "O2", "base_circle", kind)?,
            ];
            let red = guyan(&asm, &mesh, &ms)?;
            for d in 0..6 {
                diag[k][d] = red.stiffness[(12 + d, 12 + d)];
            }
        }
        out.push((web.name().to_string(), diag[0], diag[1]));
    }
    Ok(out)
}

fn coupling_text() -> Result<String> {
    let mut s = String::from("\nGear node O2 on the base circle, bearings B2_1 and B2_2 clamped: stiffness of O2 (Guyan)\n");
    let _ = writeln!(
        s,
        "{:<6} {:<8} {:>12} {:>12} {:>12} {:>12} {:>12} {:>12}",
        "web",
        "coupling",
        "ux [N/m]",
        "uy [N/m]",
        "uz [N/m]",
        "rx [Nm/rad]",
        "ry [Nm/rad]",
        "rz [Nm/rad]"
    );
    for (web, k2, k3) in coupling_comparison()? {
        for (name, k) in [("RBE2", k2), ("RBE3", k3)] {
            let _ = writeln!(
                s,
                "{:<6} {:<8} {:>12.4e} {:>12.4e} {:>12.4e} {:>12.4e} {:>12.4e} {:>12.4e}",
                web, name, k[0], k[1], k[2], k[3], k[4], k[5]
            );
        }
        let _ = writeln!(
            s,
            "{:<6} {:<8} {:>12.3} {:>12.3} {:>12.3} {:>12.3} {:>12.3} {:>12.3}",
            web,
            "ratio",
            k2[0] / k3[0],
            k2[1] / k3[1],
            k2[2] / k3[2],
            k2[3] / k3[3],
            k2[4] / k3[4],
            k2[5] / k3[5]
        );
    }
    s.push_str("RBE2 makes the base-circle ring rigid: O2 gets stiffer in translation and tilt (most axially, where the ring\nwould otherwise dish); in torsion the ring hardly deforms under a distributed tangential load, so both agree.\nRBE3 only averages the ring's motion and adds no stiffness (its compliance equals the full model's under the\ndistributed load: tests/reduction.rs). The thin web is 9-12x softer than the thick one in tilt (rx, ry) and\naxially (uz) but only ~20 % softer radially (ux, uy) and ~9 % in torsion (rz): the in-plane load of a spur mesh\nat the mid-plane hardly engages the web's out-of-plane compliance.\n");
    Ok(s)
}
