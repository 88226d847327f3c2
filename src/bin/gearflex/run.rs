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
                    if let Some(ch) = &s.chaos {
                        println!(
                            "warning: case {}: the run-up is chaotic: a twin run whose loads differ by 1e-9 ends {} of the \
                             static mesh force apart, with DF max {} against {}; each number of this run is one sample \
                             (docs/runup.md, \"Chaos\"; the web study reports ensemble means)",
                            s.case,
                            gearflex::io::four_digits(ch.force_difference),
                            gearflex::io::four_digits(ch.df_max.1),
                            gearflex::io::four_digits(ch.df_max.0)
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

/// `gearflex run --contact rapier|implicit|spring`: the drivetrain's chain on the
/// contact path or its spring model, through `gearflex::api::Model::run`; writes
/// `contact.csv` (columns `speed:<member>` [rad/s], `force:<stage>` [N]) and plots,
/// atomically.
pub fn contact(
    model: &Option<PathBuf>,
    out: &std::path::Path,
    quiet: bool,
    kind: &str,
    duration_s: f64,
    dt_s: Option<f64>,
    sets: &super::common::Sets,
) -> gearflex::error::Result<()> {
    use gearflex::api::{ContactPath, Model, RunOptions};
    // one file for both paths: the drivetrain model, its meshes' springs replaced by
    // the tooth solids of their `contact` tables
    let path = ContactPath::parse(kind)?;
    let m = match model {
        Some(p) => Model::load(p)?,
        None => Model::builtin("seed001_space_drive")?,
    }
    .with_changes_from(sets, "--set")?;
    let dt = dt_s.unwrap_or(path.default_step_s());
    println!(
        "{}: {}, {duration_s} s at dt {dt} s ({} steps)",
        m.name(),
        path.describe(),
        (duration_s / dt).round() as usize
    );
    let r = m.run(&RunOptions {
        duration_s: Some(duration_s),
        step_s: Some(dt),
        contact: Some(path),
        progress: gearflex::io::Reporter::terminal_if(!quiet),
        ..Default::default()
    })?;
    let d = |name: &str| diagnostic(&r, name);
    match path {
        ContactPath::Rapier | ContactPath::Implicit => {
            println!(
                "wall {:.2} s: {:.2} us per step, {:.2} us per tooth-pair query, {:.2} queries per step ({:.2} skipped), {} shaft(s) implicit",
                r.wall_s,
                d("us_per_step"),
                d("us_per_query"),
                d("queries_per_step"),
                d("skipped_queries_per_step"),
                d("implicit_shafts")
            );
            if path == ContactPath::Implicit {
                println!(
                    "Newton: {:.2} iterations per step, {} step(s) unconverged after {}",
                    d("newton_iterations_per_step"),
                    d("unconverged_steps"),
                    gearflex::contact::NEWTON_MAX_ITERATIONS
                );
            }
        }
        ContactPath::Spring => {
            let stages: Vec<String> = r
                .summary
                .iter()
                .filter_map(|f| f.name.strip_prefix("contact_ratio:").map(str::to_string))
                .collect();
            for (i, st) in stages.iter().enumerate() {
                let f = |q: &str| r.figure(&format!("{q}:{st}")).unwrap_or(f64::NAN);
                println!(
                    "stage {}: single {:.4e} N/m, double {:.4e} N/m, contact ratio {:.3}",
                    i + 1,
                    f("single_stiffness"),
                    f("double_stiffness"),
                    f("contact_ratio")
                );
            }
            println!("wall {:.2} s", r.wall_s);
        }
    }
    let csv_path = write_csv(&r, out, "contact.csv")?;
    println!("wrote {}", csv_path.display());
    for (quantity, file, title, label) in [
        ("speed:", "speeds.png", "member speeds", "speed [rad/s]"),
        (
            "force:",
            "mesh_force.png",
            "tooth force per stage",
            "force [N]",
        ),
    ] {
        let (names, ys) = columns_of(&r, quantity);
        lines_plot(
            &out.join(file),
            &format!("{}: {title}", r.model),
            label,
            &names,
            &r.columns[0].values,
            &ys,
        )?;
    }
    Ok(())
}

/// The diagnostic `name` of a run (NaN when the run has none: printed, never written).
fn diagnostic(r: &gearflex::api::Run, name: &str) -> f64 {
    r.diagnostics
        .iter()
        .find(|f| f.name == name)
        .map_or(f64::NAN, |f| f.value)
}

/// The columns `<quantity><name>` of a run: their names without the quantity, and
/// their values.
fn columns_of(r: &gearflex::api::Run, quantity: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    r.columns
        .iter()
        .filter_map(|c| {
            c.name
                .strip_prefix(quantity)
                .map(|n| (n.to_string(), c.values.clone()))
        })
        .unzip()
}

/// The run's columns as `out/file` (`Run::to_csv`: time column `time`), atomically.
fn write_csv(r: &gearflex::api::Run, out: &Path, file: &str) -> Result<PathBuf> {
    std::fs::create_dir_all(out).map_err(|e| gearflex::error::Error::Io {
        path: out.display().to_string(),
        source: e,
    })?;
    let p = out.join(file);
    gearflex::io::write_atomic(&p, |w| w.write_all(r.to_csv().as_bytes()))?;
    Ok(p)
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
/// (`torsional::sim`) through `gearflex::api::Model::run`: `torsional.csv` (`time`,
/// `speed:<inertia>`, `angle:<inertia>`, `torque:<shaft | clutch | friction | drive>`,
/// `force:<mesh>`, `current:<drive>`, `flux:<drive>`), `events.csv`, a speed plot,
/// written atomically.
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
    let path = model
        .as_ref()
        .ok_or_else(|| Error::param("run --torsional", "give the torsional model file"))?;
    if !(duration_s > 0.0 && dt_s > 0.0) {
        return Err(Error::param("--duration-s / --dt-s", "must be positive"));
    }
    let m = gearflex::api::Model::load(path)?.with_changes_from(sets, "--set")?;
    let r = m.run(&gearflex::api::RunOptions {
        duration_s: Some(duration_s),
        output_step_s: Some(dt_s),
        step_s: implicit_step_s,
        progress: gearflex::io::Reporter::terminal_if(!quiet),
        ..Default::default()
    })?;
    let d = |name: &str| diagnostic(&r, name);
    if !quiet && r.diagnostics.iter().any(|f| f.name == "implicit_step_s") {
        println!(
            "integrator: implicit trapezoidal rule, step {:e} s",
            d("implicit_step_s")
        );
    }
    let p = write_csv(&r, out, "torsional.csv")?;
    let mut ev = String::from("time,event\n");
    for (t, what) in &r.events {
        ev.push_str(&format!("{t:.9},{what}\n"));
    }
    gearflex::io::write_atomic(&out.join("events.csv"), |w| w.write_all(ev.as_bytes()))?;
    println!(
        "{}: {duration_s} s simulated in {:.2} s ({} steps, {} rejected, {} located events, {} transitions); wrote {}",
        r.model,
        r.wall_s,
        d("steps"),
        d("rejected_steps"),
        d("located_events"),
        r.events.len(),
        p.display()
    );
    let e = |name: &str| r.figure(name).unwrap_or(f64::NAN);
    println!(
        "energy: input {:.6e} J = dissipated {:.6e} + clutch impacts {:.6e} + stored change {:.6e} (residual {:.2e} J)",
        e("energy_input"),
        e("energy_dissipated"),
        e("energy_impact_loss"),
        e("energy_stored_change"),
        e("energy_residual")
    );
    let (names, speeds) = columns_of(&r, "speed:");
    lines_plot(
        &out.join("speeds.png"),
        &format!("{}: speeds", r.model),
        "speed [rad/s]",
        &names,
        &r.columns[0].values,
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
    let p = write_csv(&r, out, "train.csv")?;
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
