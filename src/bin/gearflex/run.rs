//! `gearflex run`: the run-up job, the torsional simulation and the contact path.

use super::common::load;
use gearflex::error::Result;
use gearflex::system::model::{ModelFile, SEED004_TOML};
use std::path::{Path, PathBuf};

/// The run-up job on `model` (default: the two built-in seed-004 cases).
pub fn runup(
    model: &Option<PathBuf>,
    out: &Path,
    quiet: bool,
    sets: &super::common::Sets,
) -> Result<()> {
    // the built-in job runs two cases: seed 004's damping, and beta = 5e-6 s
    let cases: gearflex::error::Result<Vec<(ModelFile, PathBuf)>> = match &model {
        Some(_) => load(model, sets).map(|m| vec![(m, out.to_path_buf())]),
        None => load(&None, sets).and_then(|m| {
            let text = SEED004_TOML
                .replace("rayleigh_beta_s = 1.5e-8", "rayleigh_beta_s = 5e-6")
                .replace(
                    "name = \"seed004_rigid_discs\"",
                    "name = \"seed004_rigid_discs_beta5e-6\"",
                );
            let m2 = ModelFile::parse_with(&text, "<built-in seed004.toml, beta = 5e-6 s>", sets)?;
            Ok(vec![
                (m.clone(), out.join(&m.name)),
                (m2.clone(), out.join(&m2.name)),
            ])
        }),
    };
    cases.and_then(|cases| {
                let mut lines = Vec::new();
                for (m, dir) in &cases {
                    let s = gearflex::job::run_job(m, dir, &gearflex::io::Reporter::terminal_if(!quiet))?;
                    for l in &s.tvms_labels {
                        println!("mesh stiffness: {l}");
                    }
                    for f in &s.files {
                        println!("wrote {}", f.display());
                    }
                    for n in &s.notes {
                        println!("note: case {}: {n}", s.case);
                    }
                    if let Some(r) = s.df_over_10_from_rpm {
                        println!(
                            "warning: case {}: the dynamic factor exceeds 10 from {r:.0} rpm: the mesh-stiffness variation \
                             drives a parametric instability at this damping. The refactorising reference solver agrees \
                             with the modal solver step by step, so this is the model, not the low-rank update; the onset \
                             speed is not converged in dt there. Add damping or a measured TVMS before reading DF there.",
                            s.case
                        );
                    }
                    lines.push(s.line());
                }
                for l in lines {
                    println!("{l}");
                }
                Ok(())
            })
}

/// `gearflex run --contact rapier|spring`: a gear chain on the contact path or its
/// spring model; writes `contact.csv` (columns `speed:<member>` [rad/s],
/// `force:<stage>` [N]) and plots, atomically.
pub fn contact(
    model: &Option<PathBuf>,
    out: &std::path::Path,
    quiet: bool,
    kind: &str,
    duration_s: f64,
    dt_s: Option<f64>,
    sets: &super::common::Sets,
) -> gearflex::error::Result<()> {
    use gearflex::contact::{cross_check, Chain, ChainSpec, RunSettings};
    use gearflex::error::Error;
    // one file for both paths: the drivetrain model, its meshes' springs replaced by
    // the tooth solids of their `contact` tables
    let drivetrain = match model {
        Some(p) => {
            let kind = gearflex::model::kind::ModelKind::of_file(p)?;
            if kind != gearflex::model::kind::ModelKind::Drivetrain {
                return Err(Error::param(
                    p.display().to_string(),
                    format!(
                        "is {}; the contact path runs a drivetrain file whose meshes have `contact` tables",
                        kind.describe()
                    ),
                ));
            }
            gearflex::torsional::TorsionalSpec::load_with(p, sets)?
        }
        None => gearflex::torsional::TorsionalSpec::parse(
            gearflex::contact::SEED001_TOML,
            "<built-in models/seed001_space_drive.toml>",
        )?,
    };
    let spec = ChainSpec::from_drivetrain(&drivetrain).map_err(|e| match model {
        Some(p) => Error::param(
            p.display().to_string(),
            format!("cannot run on the contact path: {e}"),
        ),
        None => e,
    })?;
    let chain = Chain::new(&spec)?;
    let (dt, label) = match kind {
        "rapier" => (dt_s.unwrap_or(2e-6), "contact path (rapier/parry, IMPACT)"),
        "implicit" => (
            dt_s.unwrap_or(gearflex::contact::IMPLICIT_DEFAULT_DT_S),
            "contact path stepped implicitly (parry, IMPACT, trapezoidal rule)",
        ),
        "spring" => (dt_s.unwrap_or(1e-5), "spring model (TVMS + backlash)"),
        other => {
            return Err(Error::param(
                "--contact",
                format!("`{other}`: say `rapier`, `implicit` or `spring`"),
            ))
        }
    };
    let steps = (duration_s / dt).round() as usize;
    let every = (steps / 20000).max(1);
    let settings = RunSettings {
        dt_s: dt,
        duration_s,
        sample_every: every,
    };
    println!(
        "{}: {label}, {duration_s} s at dt {dt} s ({steps} steps)",
        spec.name
    );
    let signals = if kind == "rapier" || kind == "implicit" {
        // the library's reporter: a bar with ETA on a terminal, `progress:` lines in a log
        let progress = gearflex::io::Reporter::terminal_if(!quiet);
        progress.stage("contact path", steps as u64, "steps");
        let report = |f: f64| progress.set((f * steps as f64) as u64);
        let r = if kind == "rapier" {
            gearflex::contact::run(&chain, &settings, report)?
        } else {
            gearflex::contact::run_implicit(&chain, &settings, report)?
        };
        progress.finish();
        println!(
            "wall {:.2} s: {:.2} us per step, {:.2} us per tooth-pair query, {:.2} queries per step ({:.2} skipped), {} shaft(s) implicit",
            r.wall_s,
            1e6 * r.wall_s / r.steps as f64,
            1e6 * r.contact_wall_s / r.queries.max(1) as f64,
            r.queries as f64 / r.steps as f64,
            r.skipped_queries as f64 / r.steps as f64,
            r.implicit_shafts
        );
        if kind == "implicit" {
            println!(
                "Newton: {:.2} iterations per step, {} step(s) unconverged after {}",
                r.newton_iterations as f64 / r.steps as f64,
                r.unconverged_steps,
                gearflex::contact::NEWTON_MAX_ITERATIONS
            );
        }
        cross_check::Signals::from_contact_run(r)
    } else {
        let (s, model) = cross_check::spring_signals(&chain, &settings)?;
        for (i, (k1, k2, eps)) in model.stiffness.iter().enumerate() {
            println!(
                "stage {}: single {k1:.4e} N/m, double {k2:.4e} N/m, contact ratio {eps:.3}",
                i + 1
            );
        }
        println!("wall {:.2} s", s.wall_s);
        s
    };
    std::fs::create_dir_all(out).map_err(|e| Error::Io {
        path: out.display().to_string(),
        source: e,
    })?;
    // one CSV form for every run (`signal::bundle::csv_text`, time column `time`)
    let mut names: Vec<String> = chain.names.iter().map(|n| format!("speed:{n}")).collect();
    names.extend(chain.stage_names().iter().map(|n| format!("force:{n}")));
    let columns: Vec<Vec<f64>> = signals
        .speeds_rad_s
        .iter()
        .chain(&signals.mesh_force_n)
        .cloned()
        .collect();
    gearflex::io::ensure_finite(
        &spec.name,
        names
            .iter()
            .map(String::as_str)
            .zip(columns.iter().map(|c| &c[..])),
    )?;
    let csv = gearflex::signal::bundle::csv_text(&signals.t_s, &names, &columns);
    let path = out.join("contact.csv");
    gearflex::io::write_atomic(&path, |w| w.write_all(csv.as_bytes()))?;
    println!("wrote {}", path.display());
    lines_plot(
        &out.join("speeds.png"),
        &format!("{}: member speeds", spec.name),
        "speed [rad/s]",
        &chain.names,
        &signals.t_s,
        &signals.speeds_rad_s,
    )?;
    lines_plot(
        &out.join("mesh_force.png"),
        &format!("{}: tooth force per stage", spec.name),
        "force [N]",
        &chain.stage_names(),
        &signals.t_s,
        &signals.mesh_force_n,
    )?;
    Ok(())
}

/// One line per member: speed [rad/s] against time [s], drawn atomically.
/// One line per signal against time, written atomically: `y_label` names the quantity
/// with its unit.
fn lines_plot(
    path: &std::path::Path,
    title: &str,
    y_label: &str,
    names: &[String],
    t_s: &[f64],
    ys: &[Vec<f64>],
) -> gearflex::error::Result<()> {
    use gearflex::signal::plot::{line_plot, Series};
    let series: Vec<Series> = names
        .iter()
        .zip(ys)
        .map(|(l, y)| Series {
            label: l,
            x: t_s,
            y,
        })
        .collect();
    gearflex::io::plot_atomic(path, |tmp| {
        line_plot(tmp, title, "time [s]", y_label, &series)
    })?;
    println!("wrote {}", path.display());
    Ok(())
}

/// `gearflex run --torsional MODEL`: the hybrid simulation of a torsional model
/// (`torsional::sim`): `torsional.csv` (`time`, `speed:<inertia>`, `angle:<inertia>`,
/// `torque:<shaft | clutch | friction | drive>`, `force:<mesh>`, `current:<drive>`,
/// `flux:<drive>`), `events.csv`, a speed plot, written atomically.
pub fn torsional(
    model: &Option<PathBuf>,
    out: &std::path::Path,
    quiet: bool,
    duration_s: f64,
    dt_s: f64,
    implicit_step_s: Option<f64>,
    sets: &super::common::Sets,
) -> gearflex::error::Result<()> {
    use gearflex::error::Error;
    use gearflex::torsional::sim::{simulate, Integrator, SimSettings};
    use gearflex::torsional::TorsionalSpec;
    let path = model
        .as_ref()
        .ok_or_else(|| Error::param("run --torsional", "give the torsional model file"))?;
    let spec = TorsionalSpec::load_with(path, sets)?;
    if !(duration_s > 0.0 && dt_s > 0.0) {
        return Err(Error::param("--duration-s / --dt-s", "must be positive"));
    }
    let mut settings = SimSettings::for_model(&spec, duration_s, dt_s, implicit_step_s);
    settings.progress = gearflex::io::Reporter::terminal_if(!quiet);
    if let (Integrator::Trapezoid(ts), false) = (&settings.integrator, quiet) {
        println!("integrator: implicit trapezoidal rule, step {:e} s", ts.h_s);
    }
    let wall = std::time::Instant::now();
    let r = simulate(&spec, &settings).map_err(|e| match e {
        Error::Diverged { .. } => Error::ModelFile {
            file: path.display().to_string(),
            reason: e.to_string(),
        },
        other => other,
    })?;
    let wall = wall.elapsed().as_secs_f64();
    gearflex::io::ensure_finite(
        &path.display().to_string(),
        std::iter::once(("time", &r.time_s[..])).chain(
            r.names
                .iter()
                .map(String::as_str)
                .zip(r.columns.iter().map(|c| &c[..])),
        ),
    )?;
    std::fs::create_dir_all(out).map_err(|e| Error::Io {
        path: out.display().to_string(),
        source: e,
    })?;
    let p = out.join("torsional.csv");
    gearflex::io::write_atomic(&p, |w| w.write_all(r.to_csv().as_bytes()))?;
    let mut ev = String::from("time,event\n");
    for (t, what) in &r.events {
        ev.push_str(&format!("{t:.9},{what}\n"));
    }
    gearflex::io::write_atomic(&out.join("events.csv"), |w| w.write_all(ev.as_bytes()))?;
    let e = r.energy;
    println!(
        "{}: {duration_s} s simulated in {wall:.2} s ({} steps, {} rejected, {} located events, {} transitions); wrote {}",
        spec.name,
        r.stats.accepted,
        r.stats.rejected,
        r.stats.events_s.len(),
        r.events.len(),
        p.display()
    );
    println!(
        "energy: input {:.6e} J = dissipated {:.6e} + clutch impacts {:.6e} + stored change {:.6e} (residual {:.2e} J)",
        e.input_j,
        e.dissipated_j,
        e.impact_loss_j,
        e.stored_end_j - e.stored_start_j,
        e.residual_j()
    );
    let names: Vec<String> = r
        .names
        .iter()
        .filter_map(|n| n.strip_prefix("speed:").map(str::to_string))
        .collect();
    let speeds: Vec<Vec<f64>> = names
        .iter()
        .map(|n| r.column(&format!("speed:{n}")).map(|c| c.to_vec()))
        .collect::<gearflex::error::Result<_>>()?;
    lines_plot(
        &out.join("speeds.png"),
        &format!("{}: speeds", spec.name),
        "speed [rad/s]",
        &names,
        &r.time_s,
        &speeds,
    )?;
    Ok(())
}

/// `gearflex run TRAIN.toml`: seed 002's parallel train, its complete lumped model on
/// the comparison scenario of `gearflex simplify` (rated torque with two load
/// harmonics and a step) for `duration_s`, Newmark step `dt_s` (default 2e-5 s), run
/// through `gearflex::api::Model::run`; writes `train.csv` (`time` [s], `speed:motor`
/// [rad/s], `torque:connecting` [N m], `force:<mesh>` [N]) and a plot.
pub fn train(
    path: &Path,
    out: &Path,
    quiet: bool,
    duration_s: f64,
    dt_s: Option<f64>,
    sets: &super::common::Sets,
) -> Result<()> {
    use gearflex::error::Error;
    let m = gearflex::api::Model::load(path)?.with_changes_from(sets, "--set")?;
    println!(
        "{}: complete lumped model, {duration_s} s at dt {} s",
        m.name(),
        dt_s.unwrap_or(gearflex::train::compare::Scenario::default().dt_s)
    );
    let bar = super::common::busy("running the complete lumped model", quiet);
    let r = m.run(&gearflex::api::RunOptions {
        duration_s: Some(duration_s),
        step_s: dt_s,
        ..Default::default()
    });
    bar.finish();
    let r = r?;
    println!("wall {:.2} s", r.wall_s);
    std::fs::create_dir_all(out).map_err(|e| Error::Io {
        path: out.display().to_string(),
        source: e,
    })?;
    let p = out.join("train.csv");
    gearflex::io::write_atomic(&p, |w| w.write_all(r.to_csv().as_bytes()))?;
    println!("wrote {}", p.display());
    let forces: Vec<&gearflex::api::Column> = r
        .columns
        .iter()
        .filter(|c| c.name.starts_with("force:"))
        .collect();
    let labels: Vec<String> = forces
        .iter()
        .map(|c| c.name.trim_start_matches("force:").to_string())
        .collect();
    let ys: Vec<Vec<f64>> = forces.iter().map(|c| c.values.clone()).collect();
    lines_plot(
        &out.join("mesh_force.png"),
        &format!("{}: mesh forces", r.model),
        "mesh force [N]",
        &labels,
        &r.columns[0].values,
        &ys,
    )?;
    Ok(())
}
