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
