//! Smooth one-dimensional motion profiles shared by the motion models.
//!
//! Contract: pure functions of normalised time `u` (clamped to [0, 1]).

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

/// Linear interpolation of two points.
pub fn lerp3(a: [f64; 3], b: [f64; 3], s: f64) -> [f64; 3] {
    [
        a[0] + s * (b[0] - a[0]),
        a[1] + s * (b[1] - a[1]),
        a[2] + s * (b[2] - a[2]),
    ]
}

/// Euclidean distance of two points.
pub fn dist3(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Spherical linear interpolation of unit quaternions (w, x, y, z).
pub fn slerp(a: [f64; 4], b: [f64; 4], s: f64) -> [f64; 4] {
    let mut dot: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
    let mut b = b;
    if dot < 0.0 {
        dot = -dot;
        b = b.map(|v| -v);
    }
    let (wa, wb) = if dot > 0.9995 {
        (1.0 - s, s)
    } else {
        let th = dot.acos();
        (((1.0 - s) * th).sin() / th.sin(), (s * th).sin() / th.sin())
    };
    let q = [0, 1, 2, 3].map(|i| wa * a[i] + wb * b[i]);
    let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    q.map(|v| v / n)
}

/// Quaternion (w, x, y, z) of a rotation by `angle` about a unit `axis`.
pub fn axis_angle(axis: [f64; 3], angle: f64) -> [f64; 4] {
    let (s, c) = (0.5 * angle).sin_cos();
    [c, s * axis[0], s * axis[1], s * axis[2]]
}

/// Rotates vector `v` by unit quaternion `q` (w, x, y, z).
pub fn rotate(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    let p = quat_mul(
        quat_mul(q, [0.0, v[0], v[1], v[2]]),
        [q[0], -q[1], -q[2], -q[3]],
    );
    [p[1], p[2], p[3]]
}

/// Hamilton product a * b.
pub fn quat_mul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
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
