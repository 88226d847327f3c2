//! The gearflex command line: argument parsing and dispatch; each subcommand lives in
//! its own file and is a thin layer over the library.
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

mod common;
mod identify;
mod mesh;
mod modes;
mod reduce;
mod run;
mod simplify;
mod ste;
mod sweep;

use common::{is_mesh, kind, sets, ModelKind, SolidArgs};

#[derive(Parser)]
#[command(
    name = "gearflex",
    version,
    about = "Dynamics of gear transmissions: Timoshenko shafts, mesh springs, Newmark run-ups"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
    /// No progress output (no bar on a terminal, no `progress:` lines in a log), for
    /// every command.
    #[arg(long, global = true)]
    quiet: bool,
}

#[derive(Subcommand)]
enum Cmd {
    /// Run the run-up of a model file (default: the built-in seed-004 pair) and write CSV and PNG outputs.
    /// With --contact, MODEL is a drivetrain file whose meshes carry `contact` tables
    /// (default: `models/seed001_space_drive.toml`), run as a chain on the rapier/parry
    /// contact path or on its spring model.
    Run {
        /// Model file (TOML). Omit for the built-in seed-004 model (or, with --contact,
        /// the built-in seed-001 space drive).
        model: Option<PathBuf>,
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// `rapier`: the contact path (3D involute teeth, IMPACT law, rapier's explicit
        /// step); `implicit`: the same contact path stepped by the trapezoidal rule
        /// with Newton iterations (10x the step); `spring`: the chain's spring model
        /// (TVMS + backlash), for the cross-check.
        #[arg(long)]
        contact: Option<String>,
        /// Drivetrain, train and contact runs: simulated time [s] (default 0.2). A
        /// run-up model's duration is its `run.duration_s` (`--set run.duration_s=...`).
        #[arg(long)]
        duration_s: Option<f64>,
        /// Contact runs: time step [s] (default 2e-6 for rapier, 2e-5 for implicit,
        /// 1e-5 for spring);
        /// train runs: Newmark step [s] (default 2e-5).
        #[arg(long)]
        step_s: Option<f64>,
        /// Drivetrain runs: output interval [s] (default 1e-4).
        #[arg(long)]
        output_step_s: Option<f64>,
        /// Old name: the step of contact and train runs, the output interval of
        /// drivetrain runs. Use --step-s or --output-step-s.
        #[arg(long, hide = true, conflicts_with_all = ["step_s", "output_step_s"])]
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
        /// Change a parameter of the model file by its path before the run, e.g.
        /// `--set structure.bearings.B1_1.radial_n_per_m=2e8` (lists by entry name;
        /// repeatable; see docs/model.md).
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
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
        /// Change a parameter of the model file by its path first (repeatable).
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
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
        /// Drivetrain model file with an [identify] section (positional, like every
        /// other command's model; `--model FILE` also works).
        #[arg(required_unless_present = "model_flag", conflicts_with = "model_flag")]
        model: Option<PathBuf>,
        /// The model file, the old way (`--model FILE`).
        #[arg(long = "model", id = "model_flag", value_name = "MODEL")]
        model_flag: Option<PathBuf>,
        /// Measured-data bundle (CSV: time, then `<quantity>:<element>` columns).
        /// With --synthesize, the file to write instead.
        #[arg(long)]
        data: PathBuf,
        /// Other records of the same channels (repeat the flag) that no decision of
        /// the loop sees: the identified model runs on each unchanged, and the NRMSE of
        /// the nominal and of the identified model on it are printed and written to
        /// report.json (`tests`).
        #[arg(long = "test-data", value_name = "CSV")]
        test_data: Vec<PathBuf>,
        /// Report directory (`--report` is the old name).
        #[arg(long = "out", alias = "report", default_value = "out/identify")]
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
    },
    /// Run a model for every point of a parameter grid and write one tidy table,
    /// DIR/sweep.csv: `variant`, one column per grid path, the run's summary figures
    /// (`name [unit]`), `error`. Variants run in parallel on this machine; the Python
    /// package runs the same variants on a Dask cluster.
    Sweep(sweep::Args),
    /// Print a built-in model file (default: the seed-004 run-up model), to start a
    /// model of your own from: `gearflex example seed001_space_drive > my.toml`, or by
    /// kind: `gearflex example runup|drivetrain|train|pair|identify`.
    Example {
        /// Built-in model name or kind; --list prints them.
        name: Option<String>,
        /// Print the names of the built-in models with their kind.
        #[arg(long)]
        list: bool,
    },
}

/// `gearflex identify`.

/// The file's kind, or a drivetrain model when `--torsional` says so.
fn kind_or_drivetrain(
    model: &Option<PathBuf>,
    torsional: bool,
) -> gearflex::error::Result<Option<ModelKind>> {
    if torsional {
        Ok(Some(ModelKind::Drivetrain))
    } else {
        kind(model)
    }
}

/// The command as typed (arguments with spaces quoted), for manifests.
fn command_line() -> String {
    std::env::args()
        .map(|a| {
            if a.contains(' ') || a.is_empty() {
                format!("'{a}'")
            } else {
                a
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

fn main() -> ExitCode {
    // a closed pipe (`gearflex example | head`) ends the process quietly, as it does
    // any Unix tool, instead of panicking in println!
    #[cfg(unix)]
    // SAFETY: called first in main, before any thread exists; SIG_DFL is a valid action.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    let quiet = cli.quiet;
    // the folder a command writes into gets manifest.json (and CSV sidecars) when it
    // succeeds; a `mesh --out FILE` or a printing command has none
    let out_dir: Option<PathBuf> = match &cli.cmd {
        Cmd::Run { out, .. }
        | Cmd::Ste { out, .. }
        | Cmd::Reduce { out, .. }
        | Cmd::Simplify { out, .. } => Some(out.clone()),
        Cmd::Identify {
            report,
            synthesize: None,
            ..
        } => Some(report.clone()),
        Cmd::Sweep(a) => Some(a.out.clone()),
        _ => None,
    };
    let before = out_dir
        .as_deref()
        .map(gearflex::io::manifest::Snapshot::of)
        .unwrap_or_default();
    let r = match cli.cmd {
        Cmd::Run {
            model,
            out,
            contact: Some(path_kind),
            duration_s,
            step_s,
            dt_s,
            set,
            ..
        } => sets(&set).and_then(|s| {
            run::contact(&model, &out, quiet, &path_kind, duration_s.unwrap_or(0.2), step_s.or(dt_s), &s)
        }),
        Cmd::Run {
            model,
            out,
            duration_s,
            step_s,
            output_step_s,
            dt_s,
            torsional,
            implicit_step_s,
            set,
            ..
        } => sets(&set).and_then(|s| {
            let kind = kind_or_drivetrain(&model, torsional)?;
            let not_for = |flag: &str, given: bool, what: &str| -> gearflex::error::Result<()> {
                if given {
                    Err(gearflex::error::Error::param(
                        flag,
                        format!("not an option for {}: {what}", kind.unwrap_or(ModelKind::Runup).describe()),
                    ))
                } else {
                    Ok(())
                }
            };
            match kind {
                Some(ModelKind::Drivetrain) => {
                    not_for("--step-s", step_s.is_some(), "its integrator chooses its steps (see --implicit-step-s)")?;
                    run::torsional(&model, &out, quiet, duration_s.unwrap_or(0.2), output_step_s.or(dt_s).unwrap_or(1e-4), implicit_step_s, &s)
                }
                Some(ModelKind::Train) => {
                    not_for("--output-step-s", output_step_s.is_some(), "every step is written")?;
                    run::train(model.as_deref().unwrap(), &out, quiet, duration_s.unwrap_or(0.2), step_s.or(dt_s), &s)
                }
                Some(ModelKind::Pair) => {
                    if !s.is_empty() {
                        return Err(gearflex::error::Error::param("--set", "not available for pair files (`gearflex ste`)"));
                    }
                    not_for("--duration-s", duration_s.is_some(), "a pair is not run in time")?;
                    ste::run(model.as_deref().unwrap(), &[50.0, 100.0, 250.0], &out, false, &None, quiet)
                }
                Some(ModelKind::Runup) | None => {
                    not_for("--duration-s", duration_s.is_some(), "set its `run.duration_s` (`--set run.duration_s=0.5`)")?;
                    not_for("--step-s", step_s.or(dt_s).or(output_step_s).is_some(), "set its `run.dt_s` and `run.csv_every`")?;
                    run::runup(&model, &out, quiet, &s)
                }
            }
        }),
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
        } if is_mesh(&model) => modes::mesh(
            &model, json, count, free, bearings, &seats, &clamped, &solid, quiet,
        ),
        Cmd::Identify {
            model,
            model_flag,
            data,
            test_data,
            report,
            synthesize,
            duration_s,
            rate_hz,
        } => identify::run(
            model.or(model_flag).as_deref().expect("clap requires one of them"),
            &data,
            &test_data,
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
            torsional,
            set,
            ..
        } => sets(&set).and_then(|s| match kind_or_drivetrain(&model, torsional)? {
            Some(ModelKind::Pair) => Err(gearflex::error::Error::param(
                model.as_ref().unwrap().display().to_string(),
                "a gear-pair file holds teeth, not masses: it has no modes. `gearflex run FILE` (or `gearflex ste FILE`) \
                 writes its STE and mesh-stiffness tables; name the table in a drivetrain mesh (`tvms_table`) to get modes",
            )),
            _ => modes::model(&model, json, count, &s, torsional.then_some(ModelKind::Drivetrain), quiet),
        }),
        Cmd::Ste {
            pair,
            torques,
            out,
            json,
            body_model,
        } => ste::run(&pair, &torques, &out, json, &body_model, quiet),
        Cmd::Reduce {
            mesh,
            masters,
            method,
            out,
            solid,
        } => reduce::run(&mesh, &masters, &method, &out, &solid, quiet),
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
        } => mesh::run(
            &body,
            &out,
            n_theta,
            refine,
            linear,
            &lengths_m,
            &divisions,
            &element,
            wall_m,
            element_size_m,
            layers,
            &housing_spec,
            quiet,
        ),
        Cmd::Simplify {
            train,
            reserved,
            energy_transmission,
            duration_s,
            dt_s,
            out,
            print_default,
        } => {
            if print_default {
                print!("{}", gearflex::train::DEFAULT_TRAIN_TOML);
                return ExitCode::SUCCESS;
            }
            simplify::run(
                &train,
                &reserved,
                energy_transmission,
                duration_s,
                dt_s,
                &out,
                quiet,
            )
        }
        Cmd::Sweep(a) => sweep::run(&a, quiet),
        Cmd::Example { name, list } => {
            if list {
                println!("kinds: runup (seed004), drivetrain (seed001_space_drive), train (parallel_train), pair (seed004_pair), identify (identify_demo)");
                for n in gearflex::api::builtin_names() {
                    match gearflex::api::Model::builtin(n) {
                        Ok(m) => println!("{n:<24} {}", m.kind().describe()),
                        Err(e) => println!("{n:<24} ({e})"),
                    }
                }
                Ok(())
            } else {
                // a kind names its starting file: one built-in model of that kind
                let n = match name.as_deref().unwrap_or("seed004") {
                    "runup" | "run-up" => "seed004",
                    "drivetrain" => "seed001_space_drive",
                    "train" => "parallel_train",
                    "pair" => "seed004_pair",
                    "identify" => "identify_demo",
                    other => other,
                };
                gearflex::api::BUILTIN
                    .iter()
                    .find(|(b, _)| *b == n)
                    .map(|(_, text)| print!("{text}"))
                    .ok_or_else(|| {
                        gearflex::error::Error::param(
                            "example",
                            format!("`{n}`: the built-in models are {}", gearflex::api::builtin_names().join(", ")),
                        )
                    })
            }
        }
    };
    let r = r.and_then(|()| match &out_dir {
        Some(dir) => {
            gearflex::io::manifest::write_manifest(dir, &before, &command_line()).map(|_| ())
        }
        None => Ok(()),
    });
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
