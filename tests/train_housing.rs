//! The train's FE housing (seed 002's housing workflow, `gearflex::train::housing`):
//! limits and laws the reduced housing must obey, whatever its mesh, and clear errors
//! on bad input. Coarse meshes (28 mm elements): the checks are exact relations, not
//! converged values.

use gearflex::train::housing::TrainHousingSpec;
use gearflex::train::simplify::{simplified_model, MergedHoles, SimplifyOptions};
use gearflex::train::{Train, TrainSpec};

/// `models/parallel_train_housing.toml` in the housing `h`.
fn housed(h: TrainHousingSpec) -> TrainSpec {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("models")
        .join("parallel_train_housing.toml");
    let mut spec = TrainSpec::load(&path).unwrap();
    spec.housing = Some(h);
    spec
}

fn coarse(wall_m: f64) -> TrainHousingSpec {
    let mut h = TrainHousingSpec::with_wall(wall_m);
    h.element_size_m = 0.028;
    h
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// A housing a million times stiffer than steel leaves the bearings alone: every
/// support, the coupled matrix and both merged-hole rules equal the bearings' closed
/// forms (k_b per shaft, the sum over the merged shafts).
#[test]
fn rigid_housing_leaves_the_bearings() {
    let mut h = coarse(0.02);
    h.youngs_modulus_pa = 2.1e17;
    let spec = housed(h);
    let train = Train::new(&spec).unwrap();
    let hs = train.housing.as_ref().unwrap();
    let kb: Vec<f64> = spec
        .shafts
        .iter()
        .map(|s| s.bearing_stiffness_n_per_m)
        .collect();
    for (s, sh) in train.shafts.iter().enumerate() {
        for d in 0..2 {
            assert!(
                rel(sh.support_n_per_m[d], kb[s]) < 1e-5,
                "{} dir {d}: {} vs k_b {}",
                sh.name,
                sh.support_n_per_m[d],
                kb[s]
            );
        }
    }
    let n = kb.len();
    for i in 0..2 * n {
        for j in 0..2 * n {
            let want = if i == j { kb[i / 2] } else { 0.0 };
            let got = hs.effective_n_per_m[(i, j)];
            assert!(
                (got - want).abs() < 1e-5 * kb[i / 2],
                "K_eff[{i},{j}] = {got}, want {want}"
            );
        }
    }
    // the reserved pair is M3 (index 2): A = S1+I1+S2, B = I2+S3+S4
    let sum_a: f64 = kb[..3].iter().sum();
    let sum_b: f64 = kb[3..].iter().sum();
    for merged in [MergedHoles::Eq6, MergedHoles::Housing] {
        let m = simplified_model(
            &train,
            &SimplifyOptions {
                merged_holes: merged,
                ..SimplifyOptions::default()
            },
        )
        .unwrap();
        for d in 0..2 {
            assert!(
                rel(m.bodies[0].support_n_per_m[d], sum_a) < 1e-5,
                "{merged:?}"
            );
            assert!(
                rel(m.bodies[1].support_n_per_m[d], sum_b) < 1e-5,
                "{merged:?}"
            );
        }
    }
}

/// Seed 002 Eq. 5: each shaft's support is its bearings in series with its two holes,
/// `k = k_b k_h / (k_b + k_h)`, for the box symmetric about the mid-plane between its
/// bearing planes (the equal split of the load between the holes); and a thinner
/// wall gives softer holes at every shaft, in x and in y.
#[test]
fn series_law_and_thinner_walls_are_softer() {
    let thin = Train::new(&housed(coarse(0.012))).unwrap();
    let thick = Train::new(&housed(coarse(0.03))).unwrap();
    for t in [&thin, &thick] {
        let hs = t.housing.as_ref().unwrap();
        for (s, sh) in t.shafts.iter().enumerate() {
            let kb = hs.bearing_n_per_m[s];
            for d in 0..2 {
                let kh = hs.housing_n_per_m[s][d];
                let series = kb * kh / (kb + kh);
                assert!(
                    rel(sh.support_n_per_m[d], series) < 1e-6,
                    "{} dir {d}: support {} vs Eq. 5 {}",
                    sh.name,
                    sh.support_n_per_m[d],
                    series
                );
                // the two holes of one shaft are as stiff as each other (mirror symmetry)
                let [h1, h2] = [hs.hole_n_per_m[s][0][d], hs.hole_n_per_m[s][1][d]];
                assert!(
                    rel(h1, h2) < 1e-6,
                    "{} dir {d}: holes {h1} vs {h2}",
                    sh.name
                );
            }
        }
    }
    let (a, b) = (
        thin.housing.as_ref().unwrap(),
        thick.housing.as_ref().unwrap(),
    );
    for s in 0..thin.shafts.len() {
        for d in 0..2 {
            assert!(
                a.housing_n_per_m[s][d] < b.housing_n_per_m[s][d],
                "{} dir {d}: 12 mm wall {} N/m not softer than 30 mm {} N/m",
                thin.shafts[s].name,
                a.housing_n_per_m[s][d],
                b.housing_n_per_m[s][d]
            );
        }
    }
}

/// Tied merged holes need an FE housing; both a `[housing]` table and a shaft's
/// `housing_stiffness_n_per_m` is refused naming the shaft; unknown keys, an unknown
/// shaft and a bore that does not fit are refused naming the key or bore.
#[test]
fn housing_input_errors_name_their_cause() {
    let plain = Train::new(&TrainSpec::builtin()).unwrap();
    let err = simplified_model(
        &plain,
        &SimplifyOptions {
            merged_holes: MergedHoles::Housing,
            ..SimplifyOptions::default()
        },
    )
    .err()
    .unwrap()
    .to_string();
    assert!(
        err.contains("merged_holes") && err.contains("[housing]"),
        "{err}"
    );

    let mut both = housed(coarse(0.02));
    both.shafts[1].housing_stiffness_n_per_m = Some(1.5e9);
    let err = Train::new(&both).err().unwrap().to_string();
    assert!(
        err.contains("shafts[1] (I1).housing_stiffness_n_per_m"),
        "{err}"
    );

    // the built-in train's layout (centre lines at 0, 30, -20, 10, 45 deg) puts bores
    // neither on common rows or columns nor clear of each other: the mesher says so
    let mut skew = TrainSpec::builtin();
    for s in &mut skew.shafts {
        s.housing_stiffness_n_per_m = None;
    }
    skew.housing = Some(coarse(0.02));
    let err = Train::new(&skew).err().unwrap().to_string();
    assert!(err.contains("housing") && err.contains("bore"), "{err}");

    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("models")
        .join("parallel_train_housing.toml");
    let text = std::fs::read_to_string(path).unwrap();
    // the file ends in its [housing] table
    let bad_key = format!("{text}\nwall_thickness = 0.02\n");
    let err = TrainSpec::parse(&bad_key, "t.toml")
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("t.toml") && err.contains("wall_thickness"),
        "{err}"
    );

    let mut h = coarse(0.02);
    h.bore_radii_m.insert("S9".into(), 0.03);
    let err = Train::new(&housed(h)).err().unwrap().to_string();
    assert!(err.contains("S9") && err.contains("bore_radii_m"), "{err}");

    let mut h = coarse(0.02);
    h.bore_radii_m.insert("I1".into(), 0.2);
    let err = Train::new(&housed(h)).err().unwrap().to_string();
    assert!(err.contains("I1"), "{err}");

    let err = Train::new(&housed(coarse(-0.01)))
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("housing.wall_m"), "{err}");
}
