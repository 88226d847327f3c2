//! Quadrature rules on the reference hexahedron `[-1, 1]^3` and the reference
//! tetrahedron `{xi, eta, zeta >= 0, xi + eta + zeta <= 1}`.
//!
//! Hexahedra: tensor Gauss-Legendre, `n` points per direction, exact for
//! polynomials of degree `2n - 1` in each variable.
//! Tetrahedra: the 1- and 4-point rules (degrees 1 and 2) and a Stroud conical
//! product rule (Gauss-Legendre on the unit cube collapsed by the Duffy map
//! `x = u, y = v (1 - u), z = w (1 - u)(1 - v)`, Jacobian `(1 - u)^2 (1 - v)`);
//! with 4 points per direction it integrates degree 5 exactly, which covers the
//! degree-4 consistent mass of the 10-node tetrahedron.

/// A quadrature point: reference coordinates and weight.
pub type QuadPoint = ([f64; 3], f64);

/// Gauss-Legendre points and weights on `[-1, 1]` for `n = 1..=4`.
pub fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    match n {
        1 => vec![(0.0, 2.0)],
        2 => {
            let a = 1.0 / 3f64.sqrt();
            vec![(-a, 1.0), (a, 1.0)]
        }
        3 => {
            let a = (0.6f64).sqrt();
            vec![(-a, 5.0 / 9.0), (0.0, 8.0 / 9.0), (a, 5.0 / 9.0)]
        }
        4 => {
            let s = (6.0f64 / 5.0).sqrt();
            let a = ((3.0 - 2.0 * s) / 7.0).sqrt();
            let b = ((3.0 + 2.0 * s) / 7.0).sqrt();
            let wa = (18.0 + 30f64.sqrt()) / 36.0;
            let wb = (18.0 - 30f64.sqrt()) / 36.0;
            vec![(-b, wb), (-a, wa), (a, wa), (b, wb)]
        }
        _ => panic!("gauss_legendre: n = {n} not tabulated (1..=4)"),
    }
}

/// Tensor Gauss rule on `[-1, 1]^3` with `n` points per direction.
pub fn hex_gauss(n: usize) -> Vec<QuadPoint> {
    let g = gauss_legendre(n);
    let mut out = Vec::with_capacity(n * n * n);
    for &(z, wz) in &g {
        for &(y, wy) in &g {
            for &(x, wx) in &g {
                out.push(([x, y, z], wx * wy * wz));
            }
        }
    }
    out
}

/// One-point centroid rule on the unit tetrahedron (degree 1); weights sum to 1/6.
pub fn tet_1() -> Vec<QuadPoint> {
    vec![([0.25, 0.25, 0.25], 1.0 / 6.0)]
}

/// Four-point rule on the unit tetrahedron (degree 2); weights sum to 1/6.
pub fn tet_4() -> Vec<QuadPoint> {
    let a = 0.585_410_196_624_968_5;
    let b = 0.138_196_601_125_010_5;
    let w = 1.0 / 24.0;
    vec![
        ([b, b, b], w),
        ([a, b, b], w),
        ([b, a, b], w),
        ([b, b, a], w),
    ]
}

/// Stroud conical product rule on the unit tetrahedron with `n` Gauss points
/// per collapsed direction (`n^3` points, degree `2n - 3` or better).
pub fn tet_conical(n: usize) -> Vec<QuadPoint> {
    let g: Vec<(f64, f64)> = gauss_legendre(n)
        .into_iter()
        .map(|(x, w)| (0.5 * (x + 1.0), 0.5 * w))
        .collect();
    let mut out = Vec::with_capacity(n * n * n);
    for &(u, wu) in &g {
        for &(v, wv) in &g {
            for &(w, ww) in &g {
                let x = u;
                let y = v * (1.0 - u);
                let z = w * (1.0 - u) * (1.0 - v);
                let jac = (1.0 - u) * (1.0 - u) * (1.0 - v);
                out.push(([x, y, z], wu * wv * ww * jac));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exact integral of x^a y^b z^c over the unit tetrahedron: a! b! c! / (a+b+c+3)!.
    fn tet_monomial(a: u32, b: u32, c: u32) -> f64 {
        let f = |n: u32| (1..=n).map(|k| k as f64).product::<f64>();
        f(a) * f(b) * f(c) / f(a + b + c + 3)
    }

    #[test]
    fn tet_rules_integrate_their_degree() {
        for (rule, deg) in [(tet_1(), 1), (tet_4(), 2), (tet_conical(4), 5)] {
            for a in 0..=deg {
                for b in 0..=(deg - a) {
                    for c in 0..=(deg - a - b) {
                        let q: f64 = rule
                            .iter()
                            .map(|(p, w)| {
                                w * p[0].powi(a as i32) * p[1].powi(b as i32) * p[2].powi(c as i32)
                            })
                            .sum();
                        let e = tet_monomial(a, b, c);
                        assert!((q - e).abs() < 1e-14, "x^{a} y^{b} z^{c}: {q} vs {e}");
                    }
                }
            }
        }
    }

    #[test]
    fn gauss_rules_integrate_degree_2n_minus_1() {
        for n in 1..=4 {
            for p in 0..(2 * n) {
                let q: f64 = gauss_legendre(n)
                    .iter()
                    .map(|(x, w)| w * x.powi(p as i32))
                    .sum();
                let e = if p % 2 == 1 {
                    0.0
                } else {
                    2.0 / (p as f64 + 1.0)
                };
                assert!((q - e).abs() < 1e-14, "n={n} p={p}");
            }
        }
    }
}
