//! The Jacobian blocks of the hybrid system's generalised forces: the linear
//! elements' once per mode, the meshes' and drives' by differences of the coordinates
//! they read (used by [`super::hybrid`]'s `EventSystem::jacobian`).

use super::hybrid::{mesh_load, Hybrid, Lock};
// the forward-difference step of a coordinate: the integrator's rule
use crate::integrate::implicit::difference_step as fd_step;

/// Nonzeros `(row, column, value)` of a Jacobian block.
type Entries = Vec<(usize, usize, f64)>;

impl Hybrid<'_> {
    /// `df/dth` and `df/dom` of the linear elements' generalised forces (`n x n`,
    /// row-major): the structure's `-K`, `-C`, shafts and damping to ground. They do
    /// not change within a mode; [`Self::mode_for`] projects them once.
    pub(super) fn linear_force_jacobian(&self) -> (Vec<f64>, Vec<f64>) {
        let n = self.n;
        let mut kf = vec![0.0; n * n];
        let mut cf = vec![0.0; n * n];
        for i in 0..n {
            cf[i * n + i] -= self.ground_c[i];
        }
        if let Some(b) = &self.block {
            let (o, ns) = (b.offset, b.ndof());
            for (i, row) in b.kc_rows.chunks_exact(2 * ns).enumerate() {
                let (kr, cr) = row.split_at(ns);
                let r = (o + i) * n + o;
                for j in 0..ns {
                    kf[r + j] -= kr[j];
                    cf[r + j] -= cr[j];
                }
            }
        }
        for &(a, b, k, c, r) in &self.shafts {
            // f_a -= r (k tw + c rate), f_b += k tw + c rate, tw = r th_a - th_b
            kf[a * n + a] -= r * r * k;
            cf[a * n + a] -= r * r * c;
            if let Some(b) = b {
                kf[a * n + b] += r * k;
                kf[b * n + a] += r * k;
                kf[b * n + b] -= k;
                cf[a * n + b] += r * c;
                cf[b * n + a] += r * c;
                cf[b * n + b] -= c;
            }
        }
        (kf, cf)
    }

    /// `df/dth`, `df/dom` and `df/dx` of the state-dependent elements at the current
    /// `self.th`, `self.om` and drive states `x`, as nonzeros: slip damping exactly,
    /// meshes and drives by differences of their own force laws over the few
    /// coordinates they read ([`MeshLine::support`]).
    pub(super) fn nonlinear_force_jacobian(
        &mut self,
        t: f64,
        x: &[f64],
    ) -> (Entries, Entries, Entries) {
        let (mut kf, mut cf, mut xf) = (Vec::new(), Vec::new(), Vec::new());
        for (e, el) in self.elements.iter().enumerate() {
            if let Lock::Slipping(_) = self.state[e] {
                let v = el.viscous;
                if v == 0.0 {
                    continue;
                }
                cf.push((el.a, el.a, -v));
                if let Some(b) = el.b {
                    cf.push((el.a, b, v));
                    cf.push((b, el.a, v));
                    cf.push((b, b, -v));
                }
            }
        }
        for (i, d, off) in &self.drives {
            let (i, off, k) = (*i, *off, d.n_states());
            let mut xs = x[off..off + k].to_vec();
            let (th, om) = (self.th[i], self.om[i]);
            let tq0 = d.torque_nm(t, th, om, &xs);
            let h = fd_step(th);
            kf.push((i, i, (d.torque_nm(t, th + h, om, &xs) - tq0) / h));
            let h = fd_step(om);
            cf.push((i, i, (d.torque_nm(t, th, om + h, &xs) - tq0) / h));
            for s in 0..k {
                let v = xs[s];
                let h = fd_step(v);
                xs[s] = v + h;
                xf.push((i, off + s, (d.torque_nm(t, th, om, &xs) - tq0) / h));
                xs[s] = v;
            }
        }
        let n = self.n;
        let mut base = vec![0.0; n];
        let mut pert = vec![0.0; n];
        let (th, om) = (&mut self.th, &mut self.om);
        for ml in &self.meshes {
            let sup = ml.support();
            base.iter_mut().for_each(|v| *v = 0.0);
            mesh_load(ml, th, om, |i, g| base[i] += g);
            for &s in &sup {
                for rate in [false, true] {
                    let v = if rate { om[s] } else { th[s] };
                    let h = fd_step(v);
                    if rate {
                        om[s] = v + h;
                    } else {
                        th[s] = v + h;
                    }
                    pert.iter_mut().for_each(|p| *p = 0.0);
                    mesh_load(ml, th, om, |i, g| pert[i] += g);
                    if rate {
                        om[s] = v;
                    } else {
                        th[s] = v;
                    }
                    let out = if rate { &mut cf } else { &mut kf };
                    for &r in &sup {
                        let d = (pert[r] - base[r]) / h;
                        if d != 0.0 {
                            out.push((r, s, d));
                        }
                    }
                }
            }
        }
        (kf, cf, xf)
    }
}
