//! The gearflex command line.
use clap::{Parser, Subcommand};
use gearflex::system::builder::GearSystem;
use gearflex::system::model::{ModelFile, SEED004_TOML};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "gearflex", version, about = "Dynamics of gear transmissions: Timoshenko shafts, mesh springs, Newmark run-ups")]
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
        Cmd::Run { model, out, quiet } => load(&model).and_then(|m| {
            let s = gearflex::job::run_job(&m, &out, !quiet)?;
            for l in &s.tvms_labels {
                println!("mesh stiffness: {l}");
            }
            for f in &s.files {
                println!("wrote {}", f.display());
            }
            println!("{}", s.line());
            Ok(())
        }),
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
