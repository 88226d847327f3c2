//! Thick vs thin web of the seed-004 driven gear (Bruzzone & Rosso 2022): the gear
//! and its shaft as one Guyan-reduced solid body in the run-up, both variants side
//! by side. Writes into `out/web_flexibility/` (or the directory given as the first
//! argument): per-case outputs, comparison plots, a Campbell diagram,
//! `natural_frequencies.csv` and `report.txt`, which is also printed.
//!
//!     cargo run --release --example web_flexibility [OUT_DIR]
fn main() {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "out/web_flexibility".into());
    match gearflex::study::web_flexibility(
        std::path::Path::new(&out),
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
