//! The gearflex command line.
use clap::{Parser, Subcommand};
use gearflex::system::builder::GearSystem;
use gearflex::system::model::{ModelFile, SEED004_TOML};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "gearflex",
    version,
    about = "Dynamics of gear transmissions: Timoshenko shafts, mesh springs, Newmark run-ups"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(clap::Args, Clone)]
struct SolidArgs {
    /// Unit of the mesh coordinates: m or mm.
    #[arg(long, default_value = "m")]
    mesh_unit: String,
    /// Young's modulus [Pa].
    #[arg(long, default_value_t = 200e9)]
    youngs_modulus_pa: f64,
    /// Poisson ratio [-].
    #[arg(long, default_value_t = 0.3)]
    poisson_ratio: f64,
    /// Density [kg/m^3].
    #[arg(long, default_value_t = 7800.0)]
    density_kg_m3: f64,
}

impl SolidArgs {
    fn load(
        &self,
        path: &std::path::Path,
    ) -> gearflex::error::Result<(gearflex::mesh::Mesh, gearflex::fe::material::Isotropic)> {
        let scale = match self.mesh_unit.as_str() {
            "m" => 1.0,
            "mm" => 1e-3,
            u => {
                return Err(gearflex::error::Error::param(
                    "--mesh-unit",
                    format!("`{u}`: use m or mm"),
                ))
            }
        };
        let mat = gearflex::fe::material::Isotropic::new(
            self.youngs_modulus_pa,
            self.poisson_ratio,
            self.density_kg_m3,
        )?;
        Ok((gearflex::mesh::Mesh::load(path, scale)?, mat))
    }
}

fn is_mesh(p: &Option<PathBuf>) -> bool {
    p.as_ref()
        .and_then(|p| p.extension())
        .and_then(|e| e.to_str())
        .map(|e| e == "msh" || e == "inp")
        .unwrap_or(false)
}

fn print_freqs(f: &[f64], json: bool) {
    if json {
        println!("{}", serde_json::json!({ "frequencies_hz": f }));
    } else {
        for (i, x) in f.iter().enumerate() {
            println!("{:4} {:14.4} Hz", i + 1, x);
        }
    }
}

fn mesh_modes(
    path: &std::path::Path,
    solid: &SolidArgs,
    bearings: bool,
    seats: &[String],
    clamped: &[String],
    count: usize,
) -> gearflex::error::Result<Vec<f64>> {
    use gearflex::fe::{assembly::SolidAssembly, modal};
    use gearflex::reduction::{CouplingKind, Master};
    let (mesh, mat) = solid.load(path)?;
    let asm = SolidAssembly::new(&mesh, &mat)?;
    let pairs = if !clamped.is_empty() {
        let masters = clamped
            .iter()
            .map(|s| Master::on_set(&mesh, s, s, CouplingKind::Rbe2))
            .collect::<gearflex::error::Result<Vec<_>>>()?;
        let (k, m) =
            modal::rigidly_constrained(&asm, &mesh, &masters, &vec![[false; 6]; masters.len()])?;
        modal::lowest_modes(&k, &m, count)?
    } else if bearings {
        let masters = seats
            .iter()
            .map(|s| Master::on_set(&mesh, s, s, CouplingKind::Rbe2))
            .collect::<gearflex::error::Result<Vec<_>>>()?;
        let (k, m) = modal::rigidly_constrained(
            &asm,
            &mesh,
            &masters,
            &vec![[false, false, false, true, true, true]; masters.len()],
        )?;
        modal::lowest_modes(&k, &m, count)?
    } else {
        modal::lowest_modes(&asm.stiffness, &asm.mass, count)?
    };
    Ok(modal::to_hz(&pairs.eigenvalues))
}

#[derive(Subcommand)]
enum Cmd {
    /// Run the run-up of a model file (default: the built-in seed-004 pair) and write CSV and PNG outputs.
    /// With --contact, MODEL is a gear-chain file (see `models/seed001_contact.toml`,
    /// the default) run on the rapier/parry contact path or on its spring model.
    Run {
        /// Model file (TOML). Omit for the built-in seed-004 model (or, with --contact,
        /// the built-in seed-001 chain).
        model: Option<PathBuf>,
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// `rapier`: the contact path (3D involute teeth, IMPACT law); `spring`: the
        /// chain's spring model (TVMS + backlash), for the cross-check.
        #[arg(long)]
        contact: Option<String>,
        /// Contact runs: simulated time [s].
        #[arg(long, default_value_t = 0.2)]
        duration_s: f64,
        /// Contact runs: time step [s] (default 2e-6 for rapier, 1e-5 for spring);
        /// torsional runs: output interval [s] (default 1e-4).
        #[arg(long)]
        dt_s: Option<f64>,
        /// MODEL is a torsional model: simulate it from its initial speeds with its
        /// loads, drives, clutch schedules and friction (adaptive Dormand-Prince with
        /// events) and write `torsional.csv` (`speed:<inertia>` [rad/s],
        /// `torque:<shaft|clutch|friction|drive>` [N m], `force:<mesh>` [N], ...) and
        /// `events.csv`.
        #[arg(long, conflicts_with = "contact")]
        torsional: bool,
        /// Torsional runs: use the implicit trapezoidal rule with this step [s]
        /// (stiff models) instead of Dormand-Prince.
        #[arg(long)]
        implicit_step_s: Option<f64>,
    },
    /// Print natural frequencies [Hz]: of a model file's assembled system (mean mesh
    /// stiffness), or of a solid mesh (.msh / .inp) with --free or --bearings.
    Modes {
        /// Model file (TOML) or mesh (.msh, .inp). Omit for the built-in seed-004 model.
        model: Option<PathBuf>,
        /// Print JSON: {"frequencies_hz": [...]}.
        #[arg(long)]
        json: bool,
        /// Print only the lowest N (meshes: default 12).
        #[arg(long)]
        count: Option<usize>,
        /// Mesh: free-free (six ~0 Hz rigid-body modes first).
        #[arg(long, conflicts_with = "bearings")]
        free: bool,
        /// Mesh: each bearing seat tied rigidly to a node on the axis at its centre,
        /// translations fixed, rotations free.
        #[arg(long)]
        bearings: bool,
        /// Mesh: node sets of the bearing seats for --bearings.
        #[arg(long, default_value = "seat_1,seat_2", value_delimiter = ',')]
        seats: Vec<String>,
        /// Mesh: node sets held fixed (all DOFs), for example `feet` of a housing.
        #[arg(long, value_delimiter = ',')]
        clamped: Vec<String>,
        /// MODEL is a torsional model graph (inertias, shafts, gears, clutches): its
        /// natural frequencies in every clutch state.
        #[arg(long)]
        torsional: bool,
        #[command(flatten)]
        solid: SolidArgs,
    },
    /// Reduce a solid mesh to master nodes and write K.mtx, M.mtx, dofs.json, body.dmig.
    Reduce {
        /// Mesh file (.msh Gmsh 4.1 ASCII, or .inp Abaqus/CalculiX).
        mesh: PathBuf,
        /// Masters: NAME:rbe2|rbe3:SET[@x,y,z],... (position [m] defaults to the set centroid).
        #[arg(long)]
        masters: String,
        /// `guyan`, `cb:N` (Craig-Bampton with the N lowest fixed-interface modes)
        /// or `cb-eim:N` (N modes chosen by effective interface mass).
        #[arg(long, default_value = "guyan")]
        method: String,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        #[command(flatten)]
        solid: SolidArgs,
    },
    /// Write a built-in parametric gear-body mesh (.msh or .inp by extension).
    Mesh {
        /// `seed004-gear-thick`, `seed004-gear-thin`, `housing` (the seed-004
        /// gearbox housing, or the one in --housing-spec), or `block` (a box for checks).
        body: String,
        /// housing: wall thickness [m] (seed-004 housing).
        #[arg(long, default_value_t = 0.02)]
        wall_m: f64,
        /// housing: target element edge in the wall planes [m].
        #[arg(long, default_value_t = 0.015)]
        element_size_m: f64,
        /// housing: elements through the wall.
        #[arg(long, default_value_t = 2)]
        layers: usize,
        /// housing: a TOML file with the housing parameters (see `mesh::housing::HousingSpec`);
        /// overrides --wall-m, --element-size-m and --layers.
        #[arg(long)]
        housing_spec: Option<PathBuf>,
        /// block: lengths [m] `lx,ly,lz`.
        #[arg(long, value_delimiter = ',', default_value = "0.2,0.02,0.03")]
        lengths_m: Vec<f64>,
        /// block: divisions `nx,ny,nz`.
        #[arg(long, value_delimiter = ',', default_value = "10,2,2")]
        divisions: Vec<usize>,
        /// block: element type tet4, tet10, hex8 or hex20.
        #[arg(long, default_value = "hex20")]
        element: String,
        /// Output file (.msh or .inp).
        #[arg(long)]
        out: PathBuf,
        /// Elements around the circumference.
        #[arg(long, default_value_t = 36)]
        n_theta: usize,
        /// Multiplier of radial/axial divisions.
        #[arg(long, default_value_t = 1)]
        refine: usize,
        /// Use hex8 instead of hex20.
        #[arg(long)]
        linear: bool,
    },
    /// Loaded static transmission error and mesh stiffness tables of a gear pair
    /// (potential-energy tooth model) at several pinion torques: ste.csv, ste.json
    /// (read by `tvms = {kind = "ste_json", file = ...}`) and plots.
    Ste {
        /// Pair file (TOML; see `models/seed004_pair.toml`).
        pair: PathBuf,
        /// Pinion torques [N m], comma separated.
        #[arg(
            long,
            value_delimiter = ',',
            allow_negative_numbers = true,
            default_value = "50,100,250"
        )]
        torques: Vec<f64>,
        /// Output directory.
        #[arg(long, default_value = "out/ste")]
        out: PathBuf,
        /// Print a JSON summary: contact_ratio, and per torque
        /// mean_mesh_stiffness_n_per_m and ste_peak_to_peak_m.
        #[arg(long)]
        json: bool,
        /// Include the compliance of the FE gear body of this model (its first gear
        /// pair's gear node, under the model's supports) in series: the STE of the
        /// pair including that body. Keep it off for tables a system with that FE
        /// body will use (no double counting).
        #[arg(long)]
        body_model: Option<PathBuf>,
    },
    /// Seed 002's simplified modelling of a parallel-shaft train: the complete lumped
    /// model and the one-reserved-pair model (as written, and with the support
    /// energy) on a common load scenario, cost and error side by side; writes
    /// comparison.csv and plots.
    Simplify {
        /// Train file (TOML; see `models/parallel_train.toml`). Omit for the built-in
        /// three-stage train with two idlers.
        train: Option<PathBuf>,
        /// Reserved mesh (default: the middle one).
        #[arg(long)]
        reserved: Option<String>,
        /// Energy transmission factor of the removed meshes, in (0, 1].
        #[arg(long, default_value_t = 1.0)]
        energy_transmission: f64,
        /// Length of the run [s].
        #[arg(long, default_value_t = 1.0)]
        duration_s: f64,
        /// Time step [s].
        #[arg(long, default_value_t = 2e-5)]
        dt_s: f64,
        /// Output directory.
        #[arg(long, default_value = "out/simplify")]
        out: PathBuf,
        /// Print the train file of the built-in train and exit.
        #[arg(long)]
        print_default: bool,
    },
    /// The closed loop on measured data: calibrate the torsional MODEL's declared
    /// parameters, analyse the residual, add the effects the data support, and report
    /// the error before and after (DIR/report.json, report.md, plots). The model's
    /// [identify] section names the input and output channels.
    Identify {
        /// Torsional model file with an [identify] section.
        #[arg(long)]
        model: PathBuf,
        /// Measured-data bundle (CSV: time, then `<quantity>:<element>` columns).
        /// With --synthesize, the file to write instead.
        #[arg(long)]
        data: PathBuf,
        /// Report directory.
        #[arg(long, default_value = "out/identify")]
        report: PathBuf,
        /// Instead: write synthetic data of MODEL to DATA (the high-fidelity path,
        /// sensor filter and noise; the demo inputs of models/identify_demo.toml) with
        /// this effect switched on, `kind:location:p1[,p2,...]` (for example
        /// `torque_ripple:motor:0.24,0.18,37`), or `none`.
        #[arg(long)]
        synthesize: Option<String>,
        /// Synthetic data: duration [s] and sampling rate [Hz].
        #[arg(long, default_value_t = 4.0)]
        duration_s: f64,
        /// See --duration-s.
        #[arg(long, default_value_t = 5000.0)]
        rate_hz: f64,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Print the built-in seed-004 model file.
    Example,
}

/// `gearflex identify`.
fn identify_cmd(
    model: &std::path::Path,
    data: &std::path::Path,
    report: &std::path::Path,
    synthesize: Option<&str>,
    duration_s: f64,
    rate_hz: f64,
    quiet: bool,
) -> gearflex::error::Result<()> {
    use gearflex::error::Error;
    use gearflex::identify::effects::{Effect, EffectKind};
    use gearflex::identify::synthetic::{demo_inputs, synthesize as synth, SyntheticSettings};
    use gearflex::torsional::TorsionalSpec;
    let spec = TorsionalSpec::load(model)?;
    if let Some(what) = synthesize {
        if !(duration_s > 0.0 && rate_hz > 0.0) {
            return Err(Error::param("--duration-s / --rate-hz", "must be positive"));
        }
        let mut truth = spec.clone();
        if what != "none" {
            let parts: Vec<&str> = what.splitn(3, ':').collect();
            if parts.len() != 3 {
                return Err(Error::param(
                    "--synthesize",
                    format!("`{what}`: expected kind:location:p1[,p2,...] or none"),
                ));
            }
            let parameters = parts[2]
                .split(',')
                .map(|v| {
                    v.trim()
                        .parse::<f64>()
                        .map_err(|_| Error::param("--synthesize", format!("`{v}` is not a number")))
                })
                .collect::<gearflex::error::Result<Vec<f64>>>()?;
            let kind = EffectKind::parse(parts[0])?;
            if parameters.len() != kind.parameter_names().len() {
                return Err(Error::param(
                    "--synthesize",
                    format!(
                        "{} takes {} parameters ({})",
                        kind.name(),
                        kind.parameter_names().len(),
                        kind.parameter_names().join(", ")
                    ),
                ));
            }
            Effect {
                kind,
                location: parts[1].to_string(),
                parameters,
            }
            .apply(&mut truth)?;
        }
        let dt = 1.0 / rate_hz;
        let n = (duration_s / dt).round() as usize + 1;
        let inputs = demo_inputs(&truth, n, dt)?;
        let b = synth(
            &truth,
            &inputs,
            &SyntheticSettings {
                dt_s: dt,
                ..SyntheticSettings::default()
            },
        )?;
        gearflex::io::write_atomic(data, |w| w.write_all(b.to_csv().as_bytes()))?;
        println!(
            "wrote {} ({} samples at {rate_hz} Hz, channels {})",
            data.display(),
            n,
            b.names.join(", ")
        );
        return Ok(());
    }
    let bundle = gearflex::signal::bundle::Bundle::read(data)?;
    let r = gearflex::identify::identify(
        &spec,
        &bundle,
        &gearflex::identify::IdentifySettings {
            progress: gearflex::io::Reporter::terminal_if(!quiet),
        },
    )?;
    gearflex::identify::report::write_report(&r, report)?;
    println!("{:<24} {:>12} {:>12}", "NRMSE [%]", "nominal", "identified");
    for ch in &r.channels {
        println!(
            "{:<24} {:>12.3} {:>12.3}",
            ch, r.nrmse_before[ch], r.nrmse_after[ch]
        );
    }
    if r.effects.is_empty() {
        println!("effects added: none");
    }
    for e in &r.effects {
        let p: Vec<String> = e
            .parameters
            .iter()
            .map(|(k, v)| format!("{k} = {v:.4e}"))
            .collect();
        println!(
            "effect: {} at {}: {} (BIC gain {:.0}, held-out error -{:.1} %)",
            e.kind.name(),
            e.location,
            p.join(", "),
            e.delta_bic,
            100.0 * e.holdout_improvement
        );
    }
    println!(
        "{} simulations in {:.1} s; wrote {}/report.json, report.md and plots",
        r.simulations,
        r.wall_s,
        report.display()
    );
    Ok(())
}

fn load(model: &Option<PathBuf>) -> gearflex::error::Result<ModelFile> {
    match model {
        Some(p) => ModelFile::load(p),
        None => ModelFile::parse(SEED004_TOML, "<built-in seed004.toml>"),
    }
}

fn spinner(msg: &'static str, quiet: bool) -> indicatif::ProgressBar {
    if quiet {
        return indicatif::ProgressBar::hidden();
    }
    let b = indicatif::ProgressBar::new_spinner();
    b.set_message(msg);
    b.enable_steady_tick(std::time::Duration::from_millis(120));
    b
}

/// `gearflex run --contact rapier|spring`: a gear chain on the contact path or its
/// spring model; writes `contact.csv` (columns `speed:<member>` [rad/s],
/// `force:<stage>` [N]) and plots, atomically.
fn run_contact(
    model: &Option<PathBuf>,
    out: &std::path::Path,
    quiet: bool,
    kind: &str,
    duration_s: f64,
    dt_s: Option<f64>,
) -> gearflex::error::Result<()> {
    use gearflex::contact::{cross_check, Chain, ChainSpec, RunSettings};
    use gearflex::error::Error;
    let spec = match model {
        Some(p) => ChainSpec::load(p)?,
        None => ChainSpec::seed001(),
    };
    let chain = Chain::new(&spec)?;
    let (dt, label) = match kind {
        "rapier" => (dt_s.unwrap_or(2e-6), "contact path (rapier/parry, IMPACT)"),
        "spring" => (dt_s.unwrap_or(1e-5), "spring model (TVMS + backlash)"),
        other => {
            return Err(Error::param(
                "--contact",
                format!("`{other}`: say `rapier` or `spring`"),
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
    let signals = if kind == "rapier" {
        let bar = if quiet {
            indicatif::ProgressBar::hidden()
        } else {
            indicatif::ProgressBar::new(1000)
        };
        let r =
            gearflex::contact::run(&chain, &settings, |f| bar.set_position((f * 1000.0) as u64))?;
        bar.finish_and_clear();
        println!(
            "wall {:.2} s: {:.2} us per step, {:.2} us per tooth-pair query, {:.2} queries per step, {} shaft(s) as rapier joint motors",
            r.wall_s,
            1e6 * r.wall_s / r.steps as f64,
            1e6 * r.contact_wall_s / r.queries.max(1) as f64,
            r.queries as f64 / r.steps as f64,
            r.implicit_shafts
        );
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
    let mut csv = String::from("t_s");
    for n in &chain.names {
        csv.push_str(&format!(",speed:{n}"));
    }
    for i in 0..chain.meshes.len() {
        csv.push_str(&format!(",force:stage{}", i + 1));
    }
    csv.push('\n');
    for k in 0..signals.t_s.len() {
        csv.push_str(&format!("{:.9}", signals.t_s[k]));
        for w in &signals.speeds_rad_s {
            csv.push_str(&format!(",{:.9e}", w[k]));
        }
        for f in &signals.mesh_force_n {
            csv.push_str(&format!(",{:.6e}", f[k]));
        }
        csv.push('\n');
    }
    let path = out.join("contact.csv");
    gearflex::io::write_atomic(&path, |w| w.write_all(csv.as_bytes()))?;
    println!("wrote {}", path.display());
    use gearflex::signal::plot::{line_plot, Series};
    speeds_plot(
        &out.join("speeds.png"),
        &format!("{}: member speeds", spec.name),
        &chain.names,
        &signals.t_s,
        &signals.speeds_rad_s,
    )?;
    let labels: Vec<String> = (1..=chain.meshes.len())
        .map(|i| format!("stage {i}"))
        .collect();
    let series: Vec<Series> = labels
        .iter()
        .zip(&signals.mesh_force_n)
        .map(|(l, f)| Series {
            label: l,
            x: &signals.t_s,
            y: f,
        })
        .collect();
    let p = out.join("mesh_force.png");
    gearflex::io::plot_atomic(&p, |tmp| {
        line_plot(
            tmp,
            &format!("{}: tooth force per stage", spec.name),
            "time [s]",
            "force [N]",
            &series,
        )
    })?;
    println!("wrote {}", p.display());
    Ok(())
}

/// One line per member: speed [rad/s] against time [s], drawn atomically.
fn speeds_plot(
    path: &std::path::Path,
    title: &str,
    names: &[String],
    t_s: &[f64],
    speeds: &[Vec<f64>],
) -> gearflex::error::Result<()> {
    use gearflex::signal::plot::{line_plot, Series};
    let series: Vec<Series> = names
        .iter()
        .zip(speeds)
        .map(|(l, y)| Series {
            label: l,
            x: t_s,
            y,
        })
        .collect();
    gearflex::io::plot_atomic(path, |tmp| {
        line_plot(tmp, title, "time [s]", "speed [rad/s]", &series)
    })?;
    println!("wrote {}", path.display());
    Ok(())
}

/// `gearflex run --torsional MODEL`: the hybrid simulation of a torsional model
/// (`torsional::sim`): `torsional.csv` (`time`, `speed:<inertia>`, `angle:<inertia>`,
/// `torque:<shaft | clutch | friction | drive>`, `force:<mesh>`, `current:<drive>`,
/// `flux:<drive>`), `events.csv`, a speed plot, written atomically.
fn run_torsional(
    model: &Option<PathBuf>,
    out: &std::path::Path,
    quiet: bool,
    duration_s: f64,
    dt_s: f64,
    implicit_step_s: Option<f64>,
) -> gearflex::error::Result<()> {
    use gearflex::error::Error;
    use gearflex::torsional::sim::{simulate, Integrator, SimSettings};
    use gearflex::torsional::TorsionalSpec;
    let path = model
        .as_ref()
        .ok_or_else(|| Error::param("run --torsional", "give the torsional model file"))?;
    let spec = TorsionalSpec::load(path)?;
    if !(duration_s > 0.0 && dt_s > 0.0) {
        return Err(Error::param("--duration-s / --dt-s", "must be positive"));
    }
    let mut settings = SimSettings::dopri(duration_s, dt_s, 1e-8);
    settings.progress = gearflex::io::Reporter::terminal_if(!quiet);
    if let Some(h) = implicit_step_s {
        settings.integrator =
            Integrator::Trapezoid(gearflex::integrate::implicit::TrapezoidSettings {
                h_s: h,
                ..Default::default()
            });
    }
    let wall = std::time::Instant::now();
    let r = simulate(&spec, &settings)?;
    let wall = wall.elapsed().as_secs_f64();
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
    let names: Vec<String> = spec.inertias.iter().map(|j| j.name.clone()).collect();
    let speeds: Vec<Vec<f64>> = names
        .iter()
        .map(|n| r.column(&format!("speed:{n}")).map(|c| c.to_vec()))
        .collect::<gearflex::error::Result<_>>()?;
    speeds_plot(
        &out.join("speeds.png"),
        &format!("{}: speeds", spec.name),
        &names,
        &r.time_s,
        &speeds,
    )?;
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let r = match cli.cmd {
        Cmd::Run {
            model,
            out,
            quiet,
            contact: Some(path_kind),
            duration_s,
            dt_s,
            ..
        } => run_contact(&model, &out, quiet, &path_kind, duration_s, dt_s),
        Cmd::Run {
            model,
            out,
            quiet,
            duration_s,
            dt_s,
            torsional: true,
            implicit_step_s,
            ..
        } => run_torsional(
            &model,
            &out,
            quiet,
            duration_s,
            dt_s.unwrap_or(1e-4),
            implicit_step_s,
        ),
        Cmd::Run {
            model, out, quiet, ..
        } => {
            // the built-in job runs two cases: seed 004's damping, and beta = 5e-6 s
            let cases: gearflex::error::Result<Vec<(ModelFile, PathBuf)>> = match &model {
                Some(_) => load(&model).map(|m| vec![(m, out.clone())]),
                None => load(&None).and_then(|m| {
                    let text = SEED004_TOML
                        .replace("rayleigh_beta_s = 1.5e-8", "rayleigh_beta_s = 5e-6")
                        .replace(
                            "name = \"seed004_rigid_discs\"",
                            "name = \"seed004_rigid_discs_beta5e-6\"",
                        );
                    let m2 = ModelFile::parse(&text, "<built-in seed004.toml, beta = 5e-6 s>")?;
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
        Cmd::Modes {
            model,
            json,
            count,
            free,
            bearings,
            seats,
            clamped,
            solid,
            ..
        } if is_mesh(&model) => {
            if !free && !bearings && clamped.is_empty() {
                Err(gearflex::error::Error::param(
                    "modes",
                    "for a mesh, say --free, --bearings or --clamped SETS",
                ))
            } else {
                let bar = spinner("assembling and solving the eigenproblem", json);
                let r = mesh_modes(
                    model.as_ref().unwrap(),
                    &solid,
                    bearings,
                    &seats,
                    &clamped,
                    count.unwrap_or(12),
                );
                bar.finish_and_clear();
                r.map(|f| print_freqs(&f, json))
            }
        }
        Cmd::Identify {
            model,
            data,
            report,
            synthesize,
            duration_s,
            rate_hz,
            quiet,
        } => identify_cmd(
            &model,
            &data,
            &report,
            synthesize.as_deref(),
            duration_s,
            rate_hz,
            quiet,
        ),
        Cmd::Modes {
            model,
            json,
            count,
            torsional: true,
            ..
        } => (|| -> gearflex::error::Result<()> {
            use gearflex::torsional::{TorsionalModel, TorsionalSpec};
            let path = model.as_ref().ok_or_else(|| {
                gearflex::error::Error::param("modes --torsional", "give the torsional model file")
            })?;
            let text = std::fs::read_to_string(path).map_err(|e| gearflex::error::Error::Io {
                path: path.display().to_string(),
                source: e,
            })?;
            let spec = TorsionalSpec::parse(&text, &path.display().to_string())?;
            let states = TorsionalModel::modes_per_clutch_state(&spec)?;
            let names: Vec<&str> = spec.clutches.iter().map(|c| c.name.as_str()).collect();
            let mut out = Vec::new();
            for (state, mut f) in states {
                if let Some(c) = count {
                    f.truncate(c);
                }
                let closed: Vec<&str> = names
                    .iter()
                    .zip(&state)
                    .filter(|(_, s)| **s)
                    .map(|(n, _)| *n)
                    .collect();
                if !json {
                    println!(
                        "clutches closed: [{}]{}",
                        closed.join(", "),
                        if f.is_empty() {
                            " (locks the train)"
                        } else {
                            ""
                        }
                    );
                    for (i, x) in f.iter().enumerate() {
                        println!("{:4} {:14.4} Hz", i + 1, x);
                    }
                }
                out.push(serde_json::json!({ "closed": closed, "frequencies_hz": f }));
            }
            if json {
                if out.len() == 1 {
                    println!(
                        "{}",
                        serde_json::json!({ "frequencies_hz": out[0]["frequencies_hz"] })
                    );
                } else {
                    println!("{}", serde_json::json!({ "states": out }));
                }
            }
            Ok(())
        })(),
        Cmd::Modes {
            model, json, count, ..
        } => load(&model).and_then(|m| {
            let sys = GearSystem::build(&m)?;
            let mut f = sys.natural_frequencies_hz()?;
            if let Some(c) = count {
                f.truncate(c);
            }
            if json {
                println!("{}", serde_json::json!({ "frequencies_hz": f }));
            } else {
                for (i, x) in f.iter().enumerate() {
                    println!("{:4} {:14.4} Hz", i + 1, x);
                }
            }
            Ok(())
        }),
        Cmd::Ste {
            pair,
            torques,
            out,
            json,
            body_model,
        } => (|| {
            let mut pf = gearflex::tooth::tables::PairFile::load(&pair)?;
            if let Some(bm) = &body_model {
                let m = ModelFile::load(bm)?;
                let bar = spinner("reducing the FE gear body", json);
                let c = gearflex::system::fe_body::pair_body_compliance(&m, 0);
                bar.finish_and_clear();
                let c = c?;
                if !json {
                    println!(
                        "body compliance along the line of action from {}: {c:.4e} m/N",
                        bm.display()
                    );
                }
                pf.body_compliance_m_per_n = Some(pf.body_compliance_m_per_n.unwrap_or(0.0) + c);
            }
            let (p, t) = pf.compute(&torques).map_err(|e| match e {
                gearflex::error::Error::Parameter { name, reason } => {
                    gearflex::error::Error::Parameter {
                        name: format!("{}: {name}", pair.display()),
                        reason,
                    }
                }
                other => other,
            })?;
            let files = gearflex::tooth::tables::write(&p, &t, &out)?;
            for w in gearflex::tooth::tables::warnings(&p) {
                eprintln!("warning: {w}");
            }
            if json {
                let per: Vec<serde_json::Value> = (0..t.torques_nm.len())
                    .map(|i| gearflex::tooth::tables::torque_summary(&t, i))
                    .collect();
                println!(
                    "{}",
                    serde_json::json!({
                        "contact_ratio": t.contact_ratio,
                        "overlap_ratio": t.overlap_ratio,
                        "per_torque": per,
                        "files": files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>(),
                    })
                );
            } else {
                println!(
                    "contact ratio {:.4}, overlap ratio {:.4}, single contact over {:.1} % of a mesh cycle, path of contact {:.4} mm, base pitch {:.4} mm, normal backlash {:.3e} m",
                    t.contact_ratio,
                    t.overlap_ratio,
                    100.0 * p.single_contact_fraction(),
                    p.g_alpha * 1e3,
                    p.p_bt * 1e3,
                    p.backlash_n
                );
                println!(
                    "{:>10} {:>16} {:>14} {:>16}",
                    "T [N m]", "mean k_n [N/m]", "mean STE [um]", "STE p2p [um]"
                );
                for i in 0..t.torques_nm.len() {
                    println!(
                        "{:>10.2} {:>16.4e} {:>14.4} {:>16.4}",
                        t.torques_nm[i],
                        t.mean_stiffness(i),
                        t.ste_mean(i) * 1e6,
                        t.ste_peak_to_peak(i) * 1e6
                    );
                }
                for f in &files {
                    println!("wrote {}", f.display());
                }
            }
            Ok(())
        })(),
        Cmd::Reduce {
            mesh,
            masters,
            method,
            out,
            solid,
        } => (|| {
            use gearflex::reduction::{
                coupling::parse_masters, export::write_reduced, reduce, Method,
            };
            let method = Method::from_name(&method)?;
            let (m, mat) = solid.load(&mesh)?;
            let masters = parse_masters(&m, &masters)?;
            let bar = spinner("reducing", false);
            let asm = gearflex::fe::assembly::SolidAssembly::new(&m, &mat)?;
            let body = reduce(&asm, &m, &masters, method);
            bar.finish_and_clear();
            let body = body?;
            write_reduced(&body, &out)?;
            println!(
                "reduced {} ({} DOF) to {} DOF: {}",
                mesh.display(),
                m.ndof(),
                body.ndof(),
                body.dof_labels().join(" ")
            );
            for f in ["K.mtx", "M.mtx", "dofs.json", "body.dmig"] {
                println!("wrote {}", out.join(f).display());
            }
            let hz = body.frequencies_hz()?;
            println!(
                "free-free frequencies of the reduced body [Hz]: {}",
                hz.iter()
                    .map(|f| format!("{f:.1}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            );
            Ok(())
        })(),
        Cmd::Mesh {
            body,
            out,
            n_theta,
            refine,
            linear,
            lengths_m,
            divisions,
            element,
            wall_m,
            element_size_m,
            layers,
            housing_spec,
        } => (|| {
            use gearflex::fe::element::ElementKind;
            use gearflex::mesh::generate::{block, seed004_gear_body, Resolution, Web};
            let web = match body.as_str() {
                "seed004-gear-thick" => Some(Some(Web::Thick)),
                "seed004-gear-thin" => Some(Some(Web::Thin)),
                "housing" => Some(None),
                "block" => None,
                b => {
                    return Err(gearflex::error::Error::param(
                        "body",
                        format!(
                            "`{b}`: use seed004-gear-thick, seed004-gear-thin, housing or block"
                        ),
                    ))
                }
            };
            let m = match web {
                Some(None) => {
                    let spec = match &housing_spec {
                        Some(p) => {
                            gearflex::io::load_toml::<gearflex::mesh::housing::HousingSpec>(p)?
                        }
                        None => gearflex::mesh::housing::HousingSpec {
                            element_size_m,
                            layers_through_wall: layers,
                            quadratic: !linear,
                            ..gearflex::mesh::housing::HousingSpec::seed004(wall_m)
                        },
                    };
                    spec.mesh()?
                }
                Some(Some(web)) => seed004_gear_body(
                    web,
                    Resolution {
                        n_theta,
                        refine,
                        quadratic: !linear,
                    },
                )?,
                None => {
                    let kind = match element.as_str() {
                        "tet4" => ElementKind::Tet4,
                        "tet10" => ElementKind::Tet10,
                        "hex8" => ElementKind::Hex8,
                        "hex20" => ElementKind::Hex20,
                        e => {
                            return Err(gearflex::error::Error::param(
                                "--element",
                                format!("`{e}`: tet4, tet10, hex8 or hex20"),
                            ))
                        }
                    };
                    if lengths_m.len() != 3 || divisions.len() != 3 {
                        return Err(gearflex::error::Error::param(
                            "--lengths-m/--divisions",
                            "give three values each",
                        ));
                    }
                    block(
                        [lengths_m[0], lengths_m[1], lengths_m[2]],
                        [divisions[0], divisions[1], divisions[2]],
                        kind,
                    )?
                }
            };
            let text = match out.extension().and_then(|e| e.to_str()) {
                Some("msh") => gearflex::mesh::gmsh::write(&m),
                Some("inp") => gearflex::mesh::abaqus::write(&m),
                _ => {
                    return Err(gearflex::error::Error::param(
                        "--out",
                        "extension must be .msh or .inp",
                    ))
                }
            };
            gearflex::io::write_text_atomic(&out, &text)?;
            println!(
                "wrote {} ({} nodes, {} elements, {} DOF, metres)",
                out.display(),
                m.nodes.len(),
                m.elements.len(),
                m.ndof()
            );
            Ok(())
        })(),
        Cmd::Simplify {
            train,
            reserved,
            energy_transmission,
            duration_s,
            dt_s,
            out,
            print_default,
        } => {
            use gearflex::train::{compare, simplify::SimplifyOptions, Train, TrainSpec};
            if print_default {
                print!("{}", gearflex::train::DEFAULT_TRAIN_TOML);
                return ExitCode::SUCCESS;
            }
            (|| -> gearflex::error::Result<()> {
                let spec = match &train {
                    Some(p) => TrainSpec::load(p)?,
                    None => TrainSpec::builtin(),
                };
                let t = Train::new(&spec)?;
                println!(
                    "{}: {} shafts, {} meshes, ratio {:.4}, {:.1} N m out at the rated point",
                    spec.name,
                    t.shafts.len(),
                    t.meshes.len(),
                    t.overall_ratio(),
                    t.rated_output_torque_nm()
                );
                let base = SimplifyOptions {
                    reserved_mesh: reserved.clone(),
                    energy_transmission,
                    support_energy: false,
                };
                let variants = [
                    base.clone(),
                    SimplifyOptions {
                        support_energy: true,
                        ..base
                    },
                ];
                let sc = compare::Scenario {
                    duration_s,
                    dt_s,
                    ..compare::Scenario::default()
                };
                let bar = spinner("running the complete and the simplified models", false);
                let cmp = compare::compare(&t, &variants, &sc);
                bar.finish_and_clear();
                let cmp = cmp?;
                print!("{}", cmp.table());
                for f in cmp.write(&out)? {
                    println!("wrote {}", f.display());
                }
                Ok(())
            })()
        }
        Cmd::Example => {
            print!("{SEED004_TOML}");
            Ok(())
        }
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
