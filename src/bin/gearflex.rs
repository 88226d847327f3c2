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

#[derive(Subcommand)]
enum Cmd {
    /// Run the run-up of a model file (default: the built-in seed-004 pair) and write CSV and PNG outputs.
    Run {
        /// Model file (TOML). Omit for the built-in seed-004 model.
        model: Option<PathBuf>,
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Print the natural frequencies [Hz] of the assembled system (mean mesh stiffness).
    Modes {
        /// Model file (TOML). Omit for the built-in seed-004 model.
        model: Option<PathBuf>,
        /// Print JSON: {"frequencies_hz": [...]}.
        #[arg(long)]
        json: bool,
        /// Print only the lowest N.
        #[arg(long)]
        count: Option<usize>,
    },
    /// Print the built-in seed-004 model file.
    Example,
}

fn load(model: &Option<PathBuf>) -> gearflex::error::Result<ModelFile> {
    match model {
        Some(p) => ModelFile::load(p),
        None => ModelFile::parse(SEED004_TOML, "<built-in seed004.toml>"),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let r = match cli.cmd {
        Cmd::Run { model, out, quiet } => {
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
                    let s = gearflex::job::run_job(m, dir, !quiet)?;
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
        Cmd::Modes { model, json, count } => load(&model).and_then(|m| {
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
