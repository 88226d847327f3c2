//! Dynamic factor: `DF = max F_dyn / F_static` over each mesh cycle [-], seed 004 Sec. 1.

/// One mesh cycle.
#[derive(Debug, Clone, Copy)]
pub struct CycleDf {
    /// Mean reference speed over the cycle [rpm].
    pub speed_rpm: f64,
    /// Largest mesh force over the cycle / static mesh force [-].
    pub dynamic_factor: f64,
    /// Smallest mesh force over the cycle / static mesh force [-] (0 = contact lost).
    pub min_factor: f64,
}

/// Split by whole mesh cycles (`mesh_position` in cycles, increasing) and compute the DF.
pub fn per_cycle(
    mesh_position: &[f64],
    speed_rpm: &[f64],
    force_n: &[f64],
    static_force_n: f64,
) -> Vec<CycleDf> {
    let mut out = Vec::new();
    if mesh_position.is_empty() || static_force_n == 0.0 {
        return out;
    }
    let mut cur = mesh_position[0].floor();
    let (mut fmax, mut fmin, mut ssum, mut cnt) = (f64::MIN, f64::MAX, 0.0, 0usize);
    for i in 0..mesh_position.len() {
        let c = mesh_position[i].floor();
        if c != cur && cnt > 0 {
            out.push(CycleDf {
                speed_rpm: ssum / cnt as f64,
                dynamic_factor: fmax / static_force_n,
                min_factor: fmin / static_force_n,
            });
            fmax = f64::MIN;
            fmin = f64::MAX;
            ssum = 0.0;
            cnt = 0;
            cur = c;
        }
        fmax = fmax.max(force_n[i]);
        fmin = fmin.min(force_n[i]);
        ssum += speed_rpm[i];
        cnt += 1;
    }
    out
}
