//! Shafts built from segments of circular section, discretised into Timoshenko
//! elements ([`super::timoshenko`]), with named nodes at given axial positions
//! (bearing seats, gear seats, torque input).
//!
//! Every shaft is parallel to the global z axis; its axis passes through
//! `(axis_x_m, axis_y_m)`. Positions are in metres.

use super::timoshenko::{CircularSection, Material};
use crate::error::{Error, Result};

/// One segment of constant section.
#[derive(Debug, Clone)]
pub struct Segment {
    /// Length [m].
    pub length_m: f64,
    /// Section.
    pub section: CircularSection,
    /// Material.
    pub material: Material,
}

/// A shaft definition before discretisation.
#[derive(Debug, Clone)]
pub struct ShaftSpec {
    /// Shaft name (used in error messages and outputs).
    pub name: String,
    /// Axis position in the global x-y plane [m].
    pub axis_xy_m: [f64; 2],
    /// Axial coordinate of the shaft's first end [m].
    pub z_start_m: f64,
    /// Segments, from `z_start_m` towards +z.
    pub segments: Vec<Segment>,
    /// Named nodes at axial positions [m] (absolute z).
    pub named_nodes: Vec<(String, f64)>,
    /// Largest element length [m].
    pub max_element_length_m: f64,
}

/// A discretised shaft: node positions and elements.
#[derive(Debug, Clone)]
pub struct DiscreteShaft {
    /// Shaft name.
    pub name: String,
    /// Axis position [m].
    pub axis_xy_m: [f64; 2],
    /// Node z positions [m], ascending.
    pub node_z_m: Vec<f64>,
    /// Names attached to node indices (local to this shaft).
    pub node_names: Vec<(String, usize)>,
    /// Elements: (local node a, local node b, segment index).
    pub elements: Vec<(usize, usize, usize)>,
    /// The segments.
    pub segments: Vec<Segment>,
}

const POS_TOL_M: f64 = 1e-9;

/// Timoshenko elements a shaft may have: 6 DOFs per node, and the system matrices of
/// the modal run-up are dense (2000 elements are 12 000 DOFs, 1.2 GB a matrix).
pub const MAX_ELEMENTS_PER_SHAFT: usize = 2000;

impl ShaftSpec {
    /// Validate dimensions and positions, then discretise.
    pub fn discretise(&self) -> Result<DiscreteShaft> {
        let p = format!("shaft `{}`", self.name);
        if self.segments.is_empty() {
            return Err(Error::param(
                format!("{p}.segments"),
                "a shaft needs at least one segment",
            ));
        }
        if !(self.max_element_length_m > 0.0 && self.max_element_length_m.is_finite()) {
            return Err(Error::param(
                format!("{p}.max_element_length_m"),
                "must be positive",
            ));
        }
        let length: f64 = self.segments.iter().map(|s| s.length_m.max(0.0)).sum();
        let elements = length / self.max_element_length_m;
        if elements > MAX_ELEMENTS_PER_SHAFT as f64 {
            return Err(Error::param(
                format!("{p}.max_element_length_m"),
                format!(
                    "{} m gives {elements:.3e} elements on the {length} m shaft; a shaft takes at most {MAX_ELEMENTS_PER_SHAFT} (its system matrices are dense): lengthen it",
                    self.max_element_length_m
                ),
            ));
        }
        for (i, s) in self.segments.iter().enumerate() {
            let sp = format!("{p}.segments[{i}]");
            if !(s.length_m > 0.0 && s.length_m.is_finite()) {
                return Err(Error::param(
                    format!("{sp}.length_m"),
                    format!("must be positive, got {}", s.length_m),
                ));
            }
            if !(s.section.outer_diameter_m > 0.0 && s.section.outer_diameter_m.is_finite()) {
                return Err(Error::param(
                    format!("{sp}.outer_diameter_m"),
                    format!("must be positive, got {}", s.section.outer_diameter_m),
                ));
            }
            if !(s.section.inner_diameter_m >= 0.0
                && s.section.inner_diameter_m < s.section.outer_diameter_m)
            {
                return Err(Error::param(
                    format!("{sp}.inner_diameter_m"),
                    format!(
                        "must lie in [0, outer diameter {}), got {}",
                        s.section.outer_diameter_m, s.section.inner_diameter_m
                    ),
                ));
            }
            s.material.validate(&format!("{sp}.material"))?;
        }
        let z0 = self.z_start_m;
        let mut bounds = vec![z0];
        for s in &self.segments {
            bounds.push(bounds.last().unwrap() + s.length_m);
        }
        let z1 = *bounds.last().unwrap();
        for (name, z) in &self.named_nodes {
            if !(z.is_finite() && *z >= z0 - POS_TOL_M && *z <= z1 + POS_TOL_M) {
                return Err(Error::param(
                    format!("{p}.nodes.{name}.z_m"),
                    format!("position {z} m lies outside the shaft ({z0} .. {z1} m)"),
                ));
            }
        }
        // key points: segment bounds + named positions
        let mut keys: Vec<f64> = bounds.clone();
        keys.extend(self.named_nodes.iter().map(|(_, z)| z.clamp(z0, z1)));
        keys.sort_by(|a, b| a.partial_cmp(b).unwrap());
        keys.dedup_by(|a, b| (*a - *b).abs() < POS_TOL_M);
        // subdivide
        let mut zs = vec![keys[0]];
        for w in keys.windows(2) {
            let n = ((w[1] - w[0]) / self.max_element_length_m).ceil().max(1.0) as usize;
            for k in 1..=n {
                zs.push(w[0] + (w[1] - w[0]) * k as f64 / n as f64);
            }
        }
        let mut elements = Vec::with_capacity(zs.len() - 1);
        for e in 0..zs.len() - 1 {
            let mid = 0.5 * (zs[e] + zs[e + 1]);
            let seg = bounds
                .windows(2)
                .position(|b| mid >= b[0] && mid <= b[1])
                .unwrap();
            elements.push((e, e + 1, seg));
        }
        let node_names = self
            .named_nodes
            .iter()
            .map(|(n, z)| {
                let idx = zs
                    .iter()
                    .enumerate()
                    .min_by(|a, b| (a.1 - z).abs().partial_cmp(&(b.1 - z).abs()).unwrap())
                    .unwrap()
                    .0;
                (n.clone(), idx)
            })
            .collect();
        Ok(DiscreteShaft {
            name: self.name.clone(),
            axis_xy_m: self.axis_xy_m,
            node_z_m: zs,
            node_names,
            elements,
            segments: self.segments.clone(),
        })
    }
}
