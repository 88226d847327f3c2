//! Time integration, independent of any model type: Newmark-family schemes, the
//! event-located stepping loop, adaptive Dormand-Prince and the implicit trapezoidal
//! rule. The gear-system run-ups that use them are in [`crate::analysis`].
pub mod dopri;
pub mod events;
pub mod implicit;
pub mod newmark;
