//! The reduction benchmark of a large tet10 body (issue 22, item 2): Guyan and
//! Craig-Bampton with 20 fixed-interface modes of a Gmsh mesh to three RBE2 masters
//! (`O2` on `rim_outer`, `B2_1` on `seat_1`, `B2_2` on `seat_2`), each in its own
//! process, printing wall and CPU time, peak RSS, `nnz(L)`, the factor's flops and the ratio to the
//! goals (Guyan < 12 s, CB-20 < 40 s, RSS < 3 GB), and the machine load.
//!
//!     python3 meshes/seed004_gear_thick_tet10_h6mm.py --out /tmp/gear_h6.msh   # ~188 000 DOF
//!     cargo run --release --example tet10_reduction_timing -- /tmp/gear_h6.msh
//!
//! Without a mesh argument it says how to make one (the mesh is not committed:
//! Gmsh is not needed by the suite). A second argument `guyan` runs Guyan alone: the
//! 1.5 M-DOF body (`--size-mm 2.8`) against the goal of fitting in 23 GB,
//!
//!     cargo run --release --example tet10_reduction_timing -- /tmp/gear_h2.8.msh guyan
//! `--quick` reduces the committed hex20 thick-web
//! body (`meshes/seed004_gear_thick_hex20_nt36.msh`, 20 000 DOF) the same way.

#[path = "common/args.rs"]
mod args;
#[path = "common/machine.rs"]
mod machine;
use machine::*;

use std::process::Command;
use std::time::Instant;

/// Goals of the issue [s] and [GB].
const GUYAN_GOAL_S: f64 = 12.0;
const CB_GOAL_S: f64 = 40.0;
const RSS_GOAL_GB: f64 = 3.0;
/// The memory a 1.5 M-DOF body's reduction must fit in [GB] (this machine's).
const LARGE_GOAL_GB: f64 = 23.0;
const MASTERS: &str = "O2:rbe2:rim_outer,B2_1:rbe2:seat_1,B2_2:rbe2:seat_2";

/// The child: one reduction, one result line `result <method> <dofs> <wall> <cpu>
/// <rss>`; the library's `GEARFLEX_TIMING` lines (with `nnz(L)`) go to stderr.
fn child(mesh: &str, method: &str) -> gearflex::error::Result<()> {
    let t = Instant::now();
    let r = gearflex::api::reduce_mesh(
        std::path::Path::new(mesh),
        "m",
        &gearflex::fe::material::Isotropic::STEEL,
        MASTERS,
        method,
        &gearflex::io::progress::Reporter::silent(),
    )?;
    println!(
        "result {method} {} {:.3} {:.3} {:.3} {}",
        r.mesh_dofs,
        t.elapsed().as_secs_f64(),
        cpu_s(),
        peak_rss_mib() / 1024.0,
        r.body.ndof()
    );
    Ok(())
}

fn main() -> gearflex::error::Result<()> {
    let args = args::ExampleArgs::parse();
    if args.nth(0).as_deref() == Some("child") {
        let (mesh, method) = (
            args.nth(1).unwrap_or_default(),
            args.nth(2).unwrap_or_default(),
        );
        return child(&mesh, &method);
    }
    // `guyan` alone (Guyan only) is not a mesh path
    let mesh_arg = args.positional.iter().find(|a| *a != "guyan").cloned();
    let mesh = match (mesh_arg, args.quick) {
        (_, true) => format!(
            "{}/meshes/seed004_gear_thick_hex20_nt36.msh",
            env!("CARGO_MANIFEST_DIR")
        ),
        (Some(m), false) => m,
        (None, false) => {
            println!(
                "SKIPPED: no mesh given. Make the 188 000-DOF body with\n  python3 meshes/seed004_gear_thick_tet10_h6mm.py --out /tmp/gear_h6.msh   (pip install gmsh)\nthen: cargo run --release --example tet10_reduction_timing -- /tmp/gear_h6.msh"
            );
            return Ok(());
        }
    };
    let exe = std::env::current_exe().map_err(|e| gearflex::error::Error::Io {
        path: "current_exe".into(),
        source: e,
    })?;
    println!("mesh {mesh}; masters {MASTERS}; load before {}", load());
    println!(
        "{:>7} {:>9} {:>9} {:>9} {:>8} {:>12} {:>7} {:>7}",
        "method", "DOF", "wall [s]", "CPU [s]", "RSS [GB]", "nnz(L)", "goal", "ratio"
    );
    let guyan_only = args.positional.iter().any(|a| a == "guyan");
    let methods: &[(&str, f64)] = if guyan_only {
        &[("guyan", GUYAN_GOAL_S)]
    } else {
        &[("guyan", GUYAN_GOAL_S), ("cb:20", CB_GOAL_S)]
    };
    for &(method, goal) in methods {
        let out = Command::new(&exe)
            .args(["child", &mesh, method])
            .env("GEARFLEX_TIMING", "1")
            .output()
            .map_err(|e| gearflex::error::Error::Io {
                path: exe.display().to_string(),
                source: e,
            })?;
        let (so, se) = (
            String::from_utf8_lossy(&out.stdout).to_string(),
            String::from_utf8_lossy(&out.stderr).to_string(),
        );
        let Some(line) = so.lines().find(|l| l.starts_with("result ")) else {
            return Err(gearflex::error::Error::Numerical(format!(
                "the {method} reduction failed:\n{se}"
            )));
        };
        let f: Vec<&str> = line.split_whitespace().collect();
        let num = |i: usize| {
            f.get(i)
                .and_then(|s| s.parse::<f64>().ok())
                .unwrap_or(f64::NAN)
        };
        // nnz(L) of the K_ii factor, from the library's timing line
        let nnz_l = se
            .lines()
            .find(|l| l.contains("Cholesky of stiffness"))
            .and_then(|l| l.split("nnz(L) ").nth(1))
            .and_then(|s| s.split_whitespace().next())
            .unwrap_or("-")
            .to_string();
        let flops = se
            .lines()
            .find(|l| l.contains("Cholesky of stiffness"))
            .and_then(|l| l.split(" flops;").next())
            .and_then(|s| s.rsplit(' ').next())
            .unwrap_or("-")
            .to_string();
        let (wall, rss) = (num(3), num(5));
        println!(
            "{method:>7} {:>9} {wall:>9.2} {:>9.2} {rss:>8.2} {nnz_l:>12} {:>7} {:>7.2}",
            f[2],
            num(4),
            format!("{goal:.0} s"),
            wall / goal
        );
        let precision = if se.contains("single precision, solves refined") {
            "single precision, refined"
        } else {
            "double precision"
        };
        println!(
            "        RSS ratio to {RSS_GOAL_GB} GB: {:.2}, to {LARGE_GOAL_GB} GB: {:.2}; factor {flops} multiply-adds ({precision}); reduced to {} DOF",
            rss / RSS_GOAL_GB,
            rss / LARGE_GOAL_GB,
            f.get(6).unwrap_or(&"?")
        );
    }
    println!("load after {}", load());
    Ok(())
}
