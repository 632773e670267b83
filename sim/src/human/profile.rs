//! Smooth one-dimensional motion profiles shared by the motion models.
//!
//! Contract: pure functions of normalised time `u` (clamped to [0, 1]). Point and quaternion
//! helpers live in [`crate::math`].

/// Minimum-jerk position profile 10u^3 - 15u^4 + 6u^5 (Flash & Hogan 1985): 0 -> 1 with zero
/// velocity and acceleration at both ends.
pub fn min_jerk(u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    u * u * u * (10.0 - 15.0 * u + 6.0 * u * u)
}

/// Derivative of [`min_jerk`] with respect to `u`.
pub fn min_jerk_rate(u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    30.0 * u * u * (1.0 - u) * (1.0 - u)
}

/// Time warp that lengthens the deceleration phase: w(u) = 1 - (1 - u)^skew. With `skew` > 1
/// the warped profile `min_jerk(w(u))` peaks before mid-movement and ends more slowly, as
/// accuracy-constrained human reaches do (MacKenzie & Iberall, ch. 5); `skew` = 1 is plain
/// minimum jerk.
pub fn decel_warp(u: f64, skew: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    1.0 - (1.0 - u).powf(skew)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_jerk_peak_speed_is_1_875_at_half_time() {
        assert!((min_jerk_rate(0.5) - 1.875).abs() < 1e-12);
        assert_eq!(min_jerk(0.0), 0.0);
        assert!((min_jerk(1.0) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn skewed_profile_peaks_early() {
        let speed = |u: f64, k: f64| min_jerk_rate(decel_warp(u, k)) * k * (1.0 - u).powf(k - 1.0);
        let peak = (1..1000)
            .map(|i| i as f64 / 1000.0)
            .max_by(|a, b| speed(*a, 1.3).total_cmp(&speed(*b, 1.3)))
            .unwrap();
        assert!(peak < 0.48 && peak > 0.35, "peak at {peak}");
    }
}
