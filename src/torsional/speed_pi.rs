//! The sampled PI speed controller shared by the PI drive ([`super::drive`]) and the
//! induction machine's speed loop ([`super::induction`]).

/// A sampled PI speed controller with a torque clamp: `T = kp e + ki int e` clamped
/// to `+-limit`; the integral stops while the output is clamped in the direction of
/// the error (anti-windup by conditional integration).
#[derive(Debug, Clone)]
pub struct SpeedPi {
    /// [N m s/rad].
    pub kp: f64,
    /// [N m/rad].
    pub ki: f64,
    /// [N m].
    pub limit: f64,
    /// Sampling period [s].
    pub sample: f64,
    /// Integral of the speed error [rad].
    pub integral: f64,
}

impl SpeedPi {
    /// The torque for speed error `e` [rad/s] at one sample.
    pub fn update(&mut self, e: f64) -> f64 {
        let trial = self.kp * e + self.ki * (self.integral + e * self.sample);
        if trial.abs() < self.limit || trial.signum() != e.signum() {
            self.integral += e * self.sample;
        }
        (self.kp * e + self.ki * self.integral).clamp(-self.limit, self.limit)
    }
}
