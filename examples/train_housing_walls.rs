//! Seed 002's housing trend on the three-stage train in a solid FE housing
//! (`models/parallel_train_housing.toml`: hex20, Guyan-reduced to its 12 bearing holes,
//! `gearflex::train::housing`), walls from 10 to 50 mm, on the file's stiff preloaded
//! bearings and on the built-in train's 5x softer ones.
//! For every wall: the holes' radial stiffness, then the complete model (supports per
//! shaft, bearing and housing in series), the complete model with the supports coupled
//! through the housing, and seed 002's simplified model with the merged holes by Eq. 6
//! and tied on the housing; reported: the reserved pair's (M3) maximum and dynamic rms
//! mesh force, the first elastic natural frequency. Walls run in parallel (rayon).
//! Writes `out/train_housing_walls/walls.csv`.
//!
//! Run: `cargo run --release --example train_housing_walls [train.toml]` (default
//! `models/parallel_train_housing.toml`; its `[housing]` gives everything but the
//! wall); `--quick`: walls 10 and 50 mm only, 0.2 s runs, 28 mm elements.

#[path = "common/args.rs"]
mod args;

use gearflex::error::Result;
use gearflex::train::compare::{run_model, Scenario};
use gearflex::train::housing::TrainHousingSpec;
use gearflex::train::simplify::{reserved_index, simplified_model, MergedHoles, SimplifyOptions};
use gearflex::train::{Train, TrainSpec};
use rayon::prelude::*;

/// One wall and bearing set.
struct Row {
    bearings: &'static str,
    wall_mm: f64,
    nodes: usize,
    build_s: f64,
    /// housing stiffness of S1 and S4 (x, y) [N/m]
    kh: [[f64; 2]; 2],
    /// per model: (max, dynamic rms) reserved mesh force [N], first elastic mode [Hz]
    models: Vec<(f64, f64, f64)>,
}

const MODELS: [&str; 4] = [
    "complete",
    "complete, coupled",
    "simplified, Eq. 6",
    "simplified, tied",
];

fn run(
    base: &TrainSpec,
    scale: f64,
    bearings: &'static str,
    wall: f64,
    quick: bool,
    sc: &Scenario,
) -> Result<Row> {
    let mut spec = base.clone();
    for s in &mut spec.shafts {
        s.housing_stiffness_n_per_m = None;
        s.bearing_stiffness_n_per_m *= scale;
    }
    let mut h = spec
        .housing
        .clone()
        .unwrap_or_else(|| TrainHousingSpec::with_wall(wall));
    h.wall_m = wall;
    if quick {
        h.element_size_m = 0.028;
    }
    spec.housing = Some(h);
    let t0 = std::time::Instant::now();
    let train = Train::new(&spec)?;
    let build_s = t0.elapsed().as_secs_f64();
    let hs = train.housing.as_ref().expect("the spec has a housing");
    let opts = |m| SimplifyOptions {
        merged_holes: m,
        ..SimplifyOptions::default()
    };
    let r = reserved_index(&train, &opts(MergedHoles::Eq6))?;
    let complete = train.complete_model()?;
    let mut coupled = complete.clone();
    coupled.couple_supports(hs)?;
    let models = [
        (complete, r),
        (coupled, r),
        (simplified_model(&train, &opts(MergedHoles::Eq6))?, 0),
        (simplified_model(&train, &opts(MergedHoles::Housing))?, 0),
    ];
    let first = (sc.settle_s / sc.dt_s / sc.sample_every as f64).ceil() as usize;
    let mut out = Vec::new();
    for (model, mesh) in &models {
        let res = run_model(&train, model, sc)?;
        let f = &res.mesh_force_n[*mesh][first..];
        let max = f.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let mean = f.iter().sum::<f64>() / f.len() as f64;
        let rms = (f.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / f.len() as f64).sqrt();
        out.push((max, rms, res.natural_frequencies_hz[1]));
    }
    let n = hs.housing_n_per_m.len();
    Ok(Row {
        bearings,
        wall_mm: wall * 1e3,
        nodes: hs.nodes,
        build_s,
        kh: [hs.housing_n_per_m[0], hs.housing_n_per_m[n - 1]],
        models: out,
    })
}

fn main() -> Result<()> {
    let args = args::ExampleArgs::parse();
    let file = args
        .nth(0)
        .unwrap_or_else(|| "models/parallel_train_housing.toml".into());
    let base = TrainSpec::load(std::path::Path::new(&file))?;
    let walls: Vec<f64> = if args.quick {
        vec![0.010, 0.050]
    } else {
        vec![0.010, 0.015, 0.020, 0.030, 0.050]
    };
    let mut sc = Scenario::default();
    if args.quick {
        sc.duration_s = 0.2;
        sc.settle_s = 0.05;
        sc.load_step = Some((0.15, 0.4));
    }
    let t0 = std::time::Instant::now();
    let mut jobs = Vec::new();
    for (name, s) in [("stiff", 1.0), ("soft", 0.2)] {
        for &w in &walls {
            jobs.push((name, s, w));
        }
    }
    let rows: Vec<Row> = jobs
        .par_iter()
        .map(|&(name, s, w)| run(&base, s, name, w, args.quick, &sc))
        .collect::<Result<_>>()?;
    println!(
        "{file} in its FE housing, bearings: the file's (stiff) and x0.2 (soft, the built-in train's); \
         reserved pair M3; scenario {} s at dt {} s; {:.1} s wall for {} variants",
        sc.duration_s,
        sc.dt_s,
        t0.elapsed().as_secs_f64(),
        rows.len()
    );
    println!(
        "{:<9} {:>5} {:>6} {:>7} {:>17} {:>17}   per model: max F_M3 [N] / dyn rms [N] / f1 [Hz]",
        "bearings", "wall", "nodes", "build", "k_h S1 x,y [N/m]", "k_h S4 x,y [N/m]"
    );
    for r in &rows {
        print!(
            "{:<9} {:>3.0}mm {:>6} {:>6.1}s {:>8.2e},{:>8.2e} {:>8.2e},{:>8.2e}",
            r.bearings,
            r.wall_mm,
            r.nodes,
            r.build_s,
            r.kh[0][0],
            r.kh[0][1],
            r.kh[1][0],
            r.kh[1][1]
        );
        for m in &r.models {
            print!("  {:>7.0}/{:>5.0}/{:>6.1}", m.0, m.1, m.2);
        }
        println!();
    }
    println!("max reserved mesh force, thinnest vs thickest wall (seed 002 Fig. 18: +5 % and +6.5 % for 10 vs 50 mm):");
    for b in ["stiff", "soft"] {
        let of = |w: f64| {
            rows.iter()
                .find(|r| r.bearings == b && r.wall_mm == w * 1e3)
        };
        if let (Some(thin), Some(thick)) = (of(walls[0]), of(*walls.last().unwrap())) {
            for (i, name) in MODELS.iter().enumerate() {
                println!(
                    "  {b:<8} bearings, {name:<18}: {:+.2} % max, {:+.2} % dynamic rms, f1 {:+.2} %",
                    100.0 * (thin.models[i].0 / thick.models[i].0 - 1.0),
                    100.0 * (thin.models[i].1 / thick.models[i].1 - 1.0),
                    100.0 * (thin.models[i].2 / thick.models[i].2 - 1.0)
                );
            }
        }
    }
    let dir = args.out_dir("train_housing_walls");
    std::fs::create_dir_all(&dir).map_err(|e| gearflex::error::Error::Io {
        path: dir.display().to_string(),
        source: e,
    })?;
    let path = dir.join("walls.csv");
    let mut text = String::from(
        "bearings,wall_m,nodes,kh_s1_x_n_per_m,kh_s1_y_n_per_m,kh_s4_x_n_per_m,kh_s4_y_n_per_m",
    );
    for m in MODELS {
        let m = m.replace([',', ' ', '.'], "_");
        text += &format!(",{m}_max_n,{m}_rms_n,{m}_f1_hz");
    }
    text.push('\n');
    for r in &rows {
        text += &format!(
            "{},{},{},{},{},{},{}",
            r.bearings,
            r.wall_mm / 1e3,
            r.nodes,
            r.kh[0][0],
            r.kh[0][1],
            r.kh[1][0],
            r.kh[1][1]
        );
        for m in &r.models {
            text += &format!(",{},{},{}", m.0, m.1, m.2);
        }
        text.push('\n');
    }
    gearflex::io::write_text_atomic(&path, &text)?;
    println!("wrote {}", path.display());
    Ok(())
}
