//! Validation on another experiment (issue 20, items 3 and 10): the model the loop
//! returned, run unchanged on a record that no decision of the loop saw. Only the
//! integration step and the servos of the speed inputs are chosen again, on that
//! record's own nominal model, as [`super::Problem::new`] chooses them; nothing is
//! fitted.

use super::effects::Effect;
use super::{FoundEffect, Problem, Report};
use crate::error::Result;
use crate::signal::bundle::{nrmse_percent, Bundle};
use crate::torsional::TorsionalSpec;
use serde::Serialize;
use std::collections::BTreeMap;

/// The NRMSE of the nominal and of the identified model on one other record.
#[derive(Debug, Clone, Serialize)]
pub struct Validation {
    /// The record's source.
    pub data: String,
    /// NRMSE [% of the measured range] of the nominal model per channel (whole record).
    pub nrmse_before: BTreeMap<String, f64>,
    /// The same of the identified model.
    pub nrmse_after: BTreeMap<String, f64>,
}

impl FoundEffect {
    /// The effect as [`Effect`] (parameters in
    /// [`super::effects::EffectKind::parameter_names`] order); an error naming the
    /// parameter if one is missing (a report edited by hand).
    pub fn effect(&self) -> Result<Effect> {
        let parameters = self
            .kind
            .parameter_names()
            .iter()
            .map(|n| {
                self.parameters.get(*n).copied().ok_or_else(|| {
                    crate::error::Error::param(
                        format!("{} at {}", self.kind.name(), self.location),
                        format!("has no parameter `{n}`"),
                    )
                })
            })
            .collect::<Result<Vec<f64>>>()?;
        Ok(Effect {
            kind: self.kind,
            location: self.location.clone(),
            parameters,
        })
    }
}

impl Report {
    /// The calibrations and effects found, in the order they were added.
    pub fn found_effects(&self) -> Result<Vec<Effect>> {
        self.calibrated
            .iter()
            .chain(&self.effects)
            .map(FoundEffect::effect)
            .collect()
    }
}

/// Run `spec` (the nominal model of the identification) and the model `report`
/// identified on the record `data`, and compare both with it.
pub fn validate(spec: &TorsionalSpec, report: &Report, data: &Bundle) -> Result<Validation> {
    let pb = Problem::new(spec, data)?;
    let found = report.found_effects()?;
    let (nominal, identified) = (pb.simulate(&[])?, pb.simulate(&found)?);
    let mut nrmse_before = BTreeMap::new();
    let mut nrmse_after = BTreeMap::new();
    for (c, ch) in pb.config.outputs.iter().enumerate() {
        let measured = data.column(ch)?;
        nrmse_before.insert(ch.clone(), nrmse_percent(&nominal[c], measured));
        nrmse_after.insert(ch.clone(), nrmse_percent(&identified[c], measured));
    }
    Ok(Validation {
        data: data.source.clone(),
        nrmse_before,
        nrmse_after,
    })
}
