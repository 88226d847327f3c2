//! Thick vs thin web of the seed-004 driven gear (Bruzzone & Rosso 2022): the gear
//! and its shaft as one Guyan-reduced solid body in the run-up, both variants side
//! by side. Writes into `out/web_flexibility/` (or the directory given as the first
//! argument): per-case outputs, comparison plots, a Campbell diagram,
//! `natural_frequencies.csv` and `report.txt`, which is also printed.
//!
//!     cargo run --release --example web_flexibility [OUT_DIR] [PATH=VALUE ...]
//!
//! `PATH=VALUE` changes both models as `gearflex run --set` does, for example the
//! paper's Rayleigh pair with a mesh damping:
//!
//!     cargo run --release --example web_flexibility out/web_paper_damping \
//!         damping.rayleigh_beta_s=1.5e-8 gear_pairs.mesh1.damping_n_s_per_m=1600
//!
//! `--quick`: a 0.1 s run-up over the same speed range, into
//! `out/quick/web_flexibility/` by default.

#[path = "common/args.rs"]
mod args;

fn main() {
    let args = args::ExampleArgs::parse();
    let (sets, dirs): (Vec<&String>, Vec<&String>) =
        args.positional.iter().partition(|a| a.contains('='));
    let out = dirs
        .first()
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| args.out_dir("web_flexibility"));
    let mut changes = Vec::new();
    for s in sets {
        let (path, value) = s.split_once('=').expect("partitioned on '='");
        let parsed: toml::Value = match format!("v = {value}").parse::<toml::Table>() {
            Ok(mut t) => t.remove("v").expect("the key just written"),
            Err(e) => {
                eprintln!("error: `{s}`: the value is not a TOML value: {e}");
                std::process::exit(2);
            }
        };
        changes.push((path.to_string(), parsed));
    }
    match gearflex::study::web_flexibility_with(
        &out,
        args.quick.then_some(0.1),
        &changes,
        &gearflex::io::Reporter::terminal(),
    ) {
        Ok(r) => {
            for f in &r.files {
                println!("wrote {}", f.display());
            }
            println!("\n{}", r.report);
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
