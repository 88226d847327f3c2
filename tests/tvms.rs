//! TVMS tables: bilinear interpolation, periodic wrap, Eq. 6, and the ISO 6336 stand-in.
use gearflex::tooth::geometry::PairGeometry;
use gearflex::tooth::iso6336::{
    mean_mesh_stiffness, single_pair_stiffness_per_width, standin_table,
};
use gearflex::tooth::tvms::TvmsTable;

#[test]
fn bilinear_interpolation_periodic_in_position_clamped_in_torque() {
    let t = TvmsTable::new(
        vec![0.0, 0.5],
        vec![100.0, 300.0],
        vec![vec![1e8, 3e8], vec![2e8, 6e8]],
        "t".into(),
    )
    .unwrap();
    assert_eq!(t.stiffness(0.25, 100.0), 2e8); // halfway 1e8 -> 3e8
    assert_eq!(t.stiffness(0.75, 100.0), 2e8); // halfway 3e8 -> back to 1e8 (wrap)
    assert_eq!(t.stiffness(1.25, 100.0), 2e8); // positions are periodic
    assert!((t.stiffness(0.25, 200.0) - 3e8).abs() < 1.0); // mean of 2e8 and 4e8
    assert_eq!(t.stiffness(0.0, 50.0), 1e8); // clamped below
    assert_eq!(t.stiffness(0.0, 900.0), 2e8); // clamped above
    assert_eq!(t.stiffness(0.0, -100.0), 1e8); // |T| is used
}

#[test]
fn eq6_stiffness_from_ste() {
    // k = T / (r_b STE): 250 N m, r_b 23.43 mm, STE 20 um -> 5.335e8 N/m
    let t = TvmsTable::from_ste(
        vec![0.0],
        vec![250.0],
        &[vec![20e-6]],
        23.43e-3,
        "ste".into(),
    )
    .unwrap();
    assert!((t.stiffness(0.3, 250.0) - 250.0 / (23.43e-3 * 20e-6)).abs() < 1.0);
    assert!(
        TvmsTable::from_ste(vec![0.0], vec![250.0], &[vec![0.0]], 23.43e-3, "bad".into()).is_err()
    );
    assert!(TvmsTable::new(
        vec![0.5, 0.2],
        vec![0.0],
        vec![vec![1.0, 1.0]],
        "bad".into()
    )
    .is_err());
}

#[test]
fn iso_standin_keeps_the_iso_mean_and_a_plausible_single_pair_stiffness() {
    let g = PairGeometry {
        z1: 19,
        z2: 100,
        module_m: 2.625e-3,
        pressure_angle_rad: 20f64.to_radians(),
        helix_angle_rad: 0.0,
        face_width_m: 0.025,
    };
    // ISO 6336-1 quotes c' ~ 14 N/(mm um) for solid standard spur gears
    let c = single_pair_stiffness_per_width(&g) * 1e-9;
    assert!((12.0..16.0).contains(&c), "c' = {c} N/(mm um)");
    let t = standin_table(&g, 400);
    let mean = t.mean_stiffness(250.0);
    assert!(
        (mean - mean_mesh_stiffness(&g)).abs() / mean < 5e-3,
        "{mean} vs {}",
        mean_mesh_stiffness(&g)
    );
    // double contact is twice single contact
    let kmax = t.stiffness_n_per_m[0].iter().cloned().fold(0.0, f64::max);
    let kmin = t.stiffness_n_per_m[0]
        .iter()
        .cloned()
        .fold(f64::MAX, f64::min);
    assert!((kmax / kmin - 2.0).abs() < 1e-9);
    assert!(t.label.contains("STAND-IN"));
}

#[test]
fn stiffness_interpolates_periodically_on_an_uneven_grid() {
    // positions uneven and not starting at 0: between two points the stiffness is
    // linear, past the last point it runs linearly to the first point one cycle on
    let positions = vec![0.05, 0.1, 0.15, 0.5, 0.9];
    let k = vec![1.0e8, 3.0e8, 2.0e8, 5.0e8, 4.0e8];
    let t = gearflex::tooth::tvms::TvmsTable {
        positions: positions.clone(),
        torques_nm: vec![100.0],
        stiffness_n_per_m: vec![k.clone()],
        label: "uneven".into(),
    };
    for s in 0..2000 {
        let pos = -1.3 + s as f64 * 0.0017;
        let p = pos.rem_euclid(1.0);
        // the interval by a linear scan, wrapping through 1
        let mut want = None;
        for i in 0..positions.len() {
            let (p0, p1) = (
                positions[i],
                if i + 1 < positions.len() {
                    positions[i + 1]
                } else {
                    positions[0] + 1.0
                },
            );
            let k1 = k[(i + 1) % k.len()];
            for q in [p, p + 1.0] {
                if p0 <= q && q < p1 && want.is_none() {
                    want = Some(k[i] + (k1 - k[i]) * (q - p0) / (p1 - p0));
                }
            }
        }
        let (got, want) = (t.stiffness(pos, 100.0), want.unwrap());
        assert!((got - want).abs() < 1e-6 * want, "{pos}: {got} vs {want}");
    }
}
