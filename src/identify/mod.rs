//! The closed loop: residual -> missing effect -> added effect -> error before and after.
//!
//! A torsional model file with an `[identify]` section names the measured channels
//! that drive the model (`inputs`: a `torque:<x>` column applied on an inertia) and
//! the channels to match (`outputs`: `speed:<inertia>`, `torque:<shaft>`, ...; the
//! simulation's own column names). [`identify`] then
//! 1. simulates the nominal model driven by the measured inputs (the implicit
//!    trapezoidal rule, so that the residual is a smooth function of the parameters,
//!    at a step chosen from the model and verified by step halving, [`step`]) and
//!    calibrates the declared equivalent parameters
//!    (`calibrate`, effects of the catalogue at fixed locations);
//! 2. analyses the residual ([`residual`]: NRMSE per channel, spectral lines against
//!    the kinematics, time-domain signatures);
//! 3. builds the candidates of the effect catalogue ([`effects`]) at every location of
//!    the model (torque ripples at the frequencies of the residual's two strongest
//!    lines that neither the kinematics nor the inputs' own lines explain), screens
//!    each (one-parameter effects on a log-spaced grid over their plausible range,
//!    ripples by two Levenberg-Marquardt iterations), fits the best three fully
//!    ([`crate::calibrate::levenberg_marquardt`], clarabel trust-region steps), then
//!    the next three whose screening alone gains `dBIC > 10` while none fitted passes
//!    the acceptance tests (`search::full_fit_batches`), then every other place of
//!    the best passing kind whose screening gains `dBIC > 10` (a grid's error is
//!    alike at every place of a kind, so the screening cannot order the places), and
//!    ranks them by the Bayesian information criterion gain on the training window,
//!    `dBIC = N ln(SSR_0 / SSR_1) - k ln N` (N residuals, k parameters);
//! 4. accepts the best only if `dBIC > 10` ("very strong" evidence on the Kass-Raftery
//!    scale) and it lowers the squared error on the held-out window (the last
//!    `hold_out_fraction` of the record, never fitted) by at least
//!    `min_holdout_improvement` (default 10 %), both against the model without it and
//!    against that model's outputs rescaled per channel (a gain and an offset fitted
//!    on the training window). The rescaled control refuses a change that only shrinks
//!    the model's fluctuations: after a backlash is found, model and data both rattle
//!    chaotically, with the same statistics but not in step, so any damping or
//!    friction that makes the model rattle less lowers the squared error (for two
//!    uncorrelated signals it is the sum of their variances) without explaining
//!    anything; a rescale gains as much (measured: a friction fitted to the rattle
//!    gained 18 % on the held-out window at the verified step). The first guards against a spurious
//!    effect fitted to noise on the training window (that gains about `k` in
//!    `N ln(...)` and loses `k ln N`), the second against one that fits the training
//!    window and fails to predict. Measured on the synthetic cases of
//!    `tests/identify.rs`: the best spurious candidate on noise alone gains under 1 %
//!    on the held-out window, a small friction fitted to the chaotic rattle left
//!    after a backlash was found gains 8.7 %, and the true effects gain 84-99 %; 10 %
//!    of the squared error (5 % of the rms) separates them;
//! 5. repeats until nothing is accepted or `max_effects` are in, or until the
//!    residual is within twice the model's own unpredictability (the change of its
//!    outputs when the step is halved, plus, with Guyan-reduced FE bodies, their
//!    change when the bodies get 20 fixed-interface modes: chaos, integration or
//!    reduction error, which no effect can explain), then refits
//!    everything together and reports the error before and after.
//!
//! Residuals are scaled per channel by the channel's standard deviation on the
//! training window, so that speeds and torques weigh alike.

pub mod effects;
pub mod equation_error;
mod fitting;
mod places;
mod problem;
pub mod report;
pub mod residual;
mod search;
pub mod step;
pub mod synthetic;
pub mod validate;

pub use crate::model::identify::{IdentifySpec, InputSpec, ParameterSpec};
use effects::{Effect, EffectKind};
use serde::Serialize;

use fitting::Bounds;
pub use problem::Problem;
pub use search::{identify, IdentifySettings};

/// One candidate's outcome in a round.
#[derive(Debug, Clone, Serialize)]
pub struct CandidateScore {
    /// The effect as fitted.
    pub effect: Effect,
    /// Scaled `1/2 SSR` on the training window after the fit.
    pub cost: f64,
    /// BIC gain against the model without it.
    pub delta_bic: f64,
    /// Relative reduction of the held-out squared error (None if not fitted fully).
    pub holdout_improvement: Option<f64>,
    /// The same against the model without it whose outputs are rescaled per channel
    /// (gain and offset fitted on the training window; [`Problem::rescaled_holdout_ssr`]).
    pub holdout_over_rescaled: Option<f64>,
    /// The effective number of independent training residuals after its fit
    /// ([`Problem::effective_samples`]; None if not fitted fully).
    pub effective_samples: Option<f64>,
    /// The BIC gain with that count in place of the raw one (the acceptance test).
    pub delta_bic_effective: Option<f64>,
    /// Parameters that ended on a bound of their box in the full fit (such a
    /// candidate is not accepted).
    pub at_bound: Vec<String>,
    /// The bounds it was screened and fitted in.
    #[serde(skip)]
    bounds: Bounds,
    /// Standard deviations of its parameters from its own full fit (empty if not
    /// fitted fully).
    #[serde(skip)]
    sd: Vec<f64>,
}

/// An effect accepted into the model, with its evidence.
#[derive(Debug, Clone, Serialize)]
pub struct FoundEffect {
    /// Kind.
    pub kind: EffectKind,
    /// Location.
    pub location: String,
    /// Parameters by name [SI].
    pub parameters: std::collections::BTreeMap<String, f64>,
    /// Their standard deviations (linearised).
    pub sd: std::collections::BTreeMap<String, f64>,
    /// BIC gain when it was accepted.
    pub delta_bic: f64,
    /// Held-out squared-error reduction when it was accepted.
    pub holdout_improvement: f64,
    /// Residual lines it explains (their labels before).
    pub explained_lines: Vec<residual::ResidualLine>,
    /// Parameters on a bound of their box (a declared parameter is kept and flagged;
    /// a searched effect there is not accepted).
    pub at_bound: Vec<String>,
    /// Other candidates of its round that explain the data nearly as well (a BIC
    /// gain within 1 % of its own, fitted fully): where the data cannot tell the
    /// locations or kinds apart, for example two shafts in series with a light
    /// inertia between them.
    pub alternatives: Vec<CandidateScore>,
}

/// What [`identify`] found.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// The model's name.
    pub model: String,
    /// The data's source.
    pub data: String,
    /// Output channels.
    pub channels: Vec<String>,
    /// NRMSE [% of the measured range] of the nominal model, per channel (whole record).
    pub nrmse_before: std::collections::BTreeMap<String, f64>,
    /// After calibration and the added effects.
    pub nrmse_after: std::collections::BTreeMap<String, f64>,
    /// On the held-out window only.
    pub nrmse_holdout_before: std::collections::BTreeMap<String, f64>,
    /// See `nrmse_holdout_before`.
    pub nrmse_holdout_after: std::collections::BTreeMap<String, f64>,
    /// The record's test window, which no decision saw (`identify.test_fraction`);
    /// None without one.
    pub test_window: Option<TestWindow>,
    /// The calibrated equivalent parameters.
    pub calibrated: Vec<FoundEffect>,
    /// The effects added, in order.
    pub effects: Vec<FoundEffect>,
    /// Every round's ranking (best first).
    pub rounds: Vec<Vec<CandidateScore>>,
    /// Per round: the candidates of the default catalogue's gated kinds that were not
    /// screened, with the reason ([`crate::model::identify::EffectKind::gated`]).
    pub not_screened: Vec<Vec<String>>,
    /// Labelled residual lines of the nominal model.
    pub lines_before: Vec<residual::ResidualLine>,
    /// And of the final model.
    pub lines_after: Vec<residual::ResidualLine>,
    /// What stays unexplained: the final residual's lines with the nearest natural
    /// frequency and rotation order.
    pub unexplained: Vec<residual::Unexplained>,
    /// Time-domain signatures, nominal.
    pub signatures_before: Vec<residual::Signature>,
    /// And final.
    pub signatures_after: Vec<residual::Signature>,
    /// Energy-balance estimates of a viscous loss to ground per inertia [N m s/rad]
    /// where the data allow one (see [`Problem::energy_damping_estimate`]): the start
    /// of that inertia's viscous-damping candidate.
    pub damping_estimates: std::collections::BTreeMap<String, f64>,
    /// Per round (as tried): the training residual's rms and the model's own
    /// unpredictability, the rms change of its outputs when the step is halved, both
    /// over the channels' sd [-].
    pub predictability: Vec<[f64; 2]>,
    /// Why the search stopped.
    pub stop_reason: String,
    /// The integration step and its step-halving check ([`step`]).
    pub step: Option<step::StepCheck>,
    /// Simulations run.
    pub simulations: usize,
    /// Wall time [s].
    pub wall_s: f64,
    /// The identified model on other records no decision saw (`gearflex identify
    /// --test-data`, [`validate::validate`]); empty unless asked for.
    pub tests: Vec<validate::Validation>,
    /// The time series behind the plots (not in the JSON).
    #[serde(skip)]
    pub series: ReportSeries,
}

/// The NRMSE on the last `identify.test_fraction` of the record, which the loop never
/// sees: the model's prediction of data no decision used.
#[derive(Debug, Clone, Serialize)]
pub struct TestWindow {
    /// Start and end of the window [s] (the data's time, shifted to start at 0).
    pub from_s: f64,
    /// See `from_s`.
    pub to_s: f64,
    /// NRMSE [% of the measured range] of the nominal model, per channel.
    pub nrmse_before: std::collections::BTreeMap<String, f64>,
    /// Of the identified model.
    pub nrmse_after: std::collections::BTreeMap<String, f64>,
}

/// Measured and simulated channels at the data's times.
#[derive(Debug, Clone, Default)]
pub struct ReportSeries {
    /// [s], from 0.
    pub time_s: Vec<f64>,
    /// Per output channel.
    pub measured: Vec<Vec<f64>>,
    /// The nominal model.
    pub before: Vec<Vec<f64>>,
    /// The identified model.
    pub after: Vec<Vec<f64>>,
}
