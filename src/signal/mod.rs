//! Signals: dynamic factor per mesh cycle, short-time Fourier transform, plots.
pub mod bundle;
pub mod dynamic_factor;
mod legend;
pub mod orders;
pub mod plot;
pub mod spectrum;
pub mod stft;
