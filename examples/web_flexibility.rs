//! Thick vs thin web of the seed-004 driven gear (Bruzzone & Rosso 2022): the gear
//! and its shaft as one Guyan-reduced solid body in the run-up, both variants side
//! by side. Writes into `out/web_flexibility/` (or the directory given as the first
//! argument): per-case outputs, comparison plots, a Campbell diagram,
//! `natural_frequencies.csv` and `report.txt`, which is also printed.
//!
//!     cargo run --release --example web_flexibility [OUT_DIR]
//!
//! `--quick`: a 0.1 s run-up over the same speed range, into
//! `out/quick/web_flexibility/` by default.

#[path = "common/args.rs"]
mod args;

fn main() {
    let args = args::ExampleArgs::parse();
    let out = args
        .nth(0)
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| args.out_dir("web_flexibility"));
    match gearflex::study::web_flexibility(
        &out,
        args.quick.then_some(0.1),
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
