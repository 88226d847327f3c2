//! Newmark family: energy conservation, second-order convergence, analytic forced response.
use gearflex::integrate::newmark::{integrate_linear, Scheme};
use gearflex::linalg::{dot, matvec, Matrix};

fn two_dof() -> (Matrix, Matrix, Matrix) {
    let m = Matrix::from_fn(2, 2, |i, j| if i == j { [2.0, 1.0][i] } else { 0.0 });
    let k = Matrix::from_fn(2, 2, |i, j| [[3000.0, -1000.0], [-1000.0, 1000.0]][i][j]);
    (m, Matrix::zeros(2, 2), k)
}

#[test]
fn average_acceleration_conserves_energy_of_an_undamped_system() {
    let (m, c, k) = two_dof();
    let energy = |u: &[f64], v: &[f64]| 0.5 * dot(v, &matvec(&m, v)) + 0.5 * dot(u, &matvec(&k, u));
    let e0 = energy(&[0.01, -0.02], &[0.3, 0.0]);
    let mut worst: f64 = 0.0;
    integrate_linear(
        &m,
        &c,
        &k,
        |_| vec![0.0; 2],
        vec![0.01, -0.02],
        vec![0.3, 0.0],
        2e-3,
        20_000,
        Scheme::average_acceleration(),
        |_, _, s| {
            worst = worst.max((energy(&s.u, &s.v) - e0).abs() / e0);
        },
    )
    .unwrap();
    assert!(worst < 1e-10, "energy drift {worst:e}");
    // HHT dissipates: energy must decrease
    let mut last = e0;
    integrate_linear(
        &m,
        &c,
        &k,
        |_| vec![0.0; 2],
        vec![0.01, -0.02],
        vec![0.3, 0.0],
        0.05,
        200,
        Scheme::hht(-0.3).unwrap(),
        |_, _, s| {
            last = energy(&s.u, &s.v);
        },
    )
    .unwrap();
    assert!(
        last < 0.99 * e0,
        "HHT-alpha should damp the high mode: {last} vs {e0}"
    );
}

fn sdof_error(dt: f64, scheme: Scheme) -> f64 {
    // u'' + 2 z w u' + w^2 u = 0, u(0) = 1, v(0) = 0
    let (w, z) = (10.0, 0.05);
    let m = Matrix::from_fn(1, 1, |_, _| 1.0);
    let c = Matrix::from_fn(1, 1, |_, _| 2.0 * z * w);
    let k = Matrix::from_fn(1, 1, |_, _| w * w);
    let tend = 1.0;
    let steps = (tend / dt).round() as usize;
    let s = integrate_linear(
        &m,
        &c,
        &k,
        |_| vec![0.0],
        vec![1.0],
        vec![0.0],
        dt,
        steps,
        scheme,
        |_, _, _| {},
    )
    .unwrap();
    let wd = w * (1.0 - z * z).sqrt();
    let exact = (-z * w * tend).exp() * ((wd * tend).cos() + z * w / wd * (wd * tend).sin());
    (s.u[0] - exact).abs()
}

#[test]
fn second_order_accuracy_when_dt_is_halved() {
    for scheme in [
        Scheme::average_acceleration(),
        Scheme::hht(-0.1).unwrap(),
        Scheme::generalized_alpha(0.8).unwrap(),
    ] {
        let e1 = sdof_error(1e-3, scheme);
        let e2 = sdof_error(5e-4, scheme);
        let order = (e1 / e2).log2();
        assert!(
            (order - 2.0).abs() < 0.15,
            "{}: observed order {order}",
            scheme.name
        );
    }
}

#[test]
fn forced_response_from_rest_matches_the_closed_form() {
    // u'' + 2 z w u' + w^2 u = F sin(W t), u(0) = v(0) = 0
    let (w, z, f0, ww): (f64, f64, f64, f64) = (50.0, 0.02, 3.0, 35.0);
    let m = Matrix::from_fn(1, 1, |_, _| 1.0);
    let c = Matrix::from_fn(1, 1, |_, _| 2.0 * z * w);
    let k = Matrix::from_fn(1, 1, |_, _| w * w);
    // steady state X sin(W t - phi); transient from the initial conditions
    let den = ((w * w - ww * ww).powi(2) + (2.0 * z * w * ww).powi(2)).sqrt();
    let x = f0 / den;
    let phi = (2.0 * z * w * ww).atan2(w * w - ww * ww);
    let wd = w * (1.0 - z * z).sqrt();
    let a = x * phi.sin(); // u(0) = -X sin(-phi) + A = 0
    let b = (z * w * a - x * ww * phi.cos()) / wd;
    let exact = |t: f64| {
        x * (ww * t - phi).sin() + (-z * w * t).exp() * (a * (wd * t).cos() + b * (wd * t).sin())
    };
    let dt = 1e-4;
    let mut worst: f64 = 0.0;
    integrate_linear(
        &m,
        &c,
        &k,
        |t| vec![f0 * (ww * t).sin()],
        vec![0.0],
        vec![0.0],
        dt,
        20_000,
        Scheme::average_acceleration(),
        |_, t, s| {
            worst = worst.max((s.u[0] - exact(t)).abs());
        },
    )
    .unwrap();
    assert!(worst < 1e-3 * x, "max error {worst:e} vs amplitude {x:e}");
}

#[test]
fn non_positive_dt_is_rejected() {
    let (m, c, k) = two_dof();
    for dt in [0.0, -1e-3, f64::NAN] {
        let r = integrate_linear(
            &m,
            &c,
            &k,
            |_| vec![0.0; 2],
            vec![0.0; 2],
            vec![0.0; 2],
            dt,
            10,
            Scheme::average_acceleration(),
            |_, _, _| {},
        );
        assert!(r.is_err());
    }
}
