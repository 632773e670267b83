//! Range checks for config fields: each error names the field by its full path
//! (`walk.ramp`, `camera.drop_probability`) and says what was expected.
//!
//! Contract: every check refuses NaN; bounds are inclusive unless the name says otherwise.

use crate::error::{SimResult, bad_input};

/// `v` is finite.
pub fn finite(what: &'static str, v: f64) -> SimResult<()> {
    if v.is_finite() {
        Ok(())
    } else {
        bad_input(what, format!("{v}: expected a finite number"))
    }
}

/// Every element of `v` is finite.
pub fn all_finite(what: &'static str, v: &[f64]) -> SimResult<()> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        bad_input(what, format!("{v:?}: expected finite numbers"))
    }
}

/// `lo <= v <= hi`.
pub fn in_range(what: &'static str, v: f64, lo: f64, hi: f64) -> SimResult<()> {
    if (lo..=hi).contains(&v) {
        Ok(())
    } else {
        bad_input(what, format!("{v}: expected {lo}..{hi}"))
    }
}

/// `0 <= v < 1`: a probability that must leave something (a drop probability of 1 drops all).
pub fn probability_below_one(what: &'static str, v: f64) -> SimResult<()> {
    if (0.0..1.0).contains(&v) {
        Ok(())
    } else {
        bad_input(
            what,
            format!("{v}: expected a probability in 0..1 (1 excluded)"),
        )
    }
}

/// `0 < v <= hi`.
pub fn positive(what: &'static str, v: f64, hi: f64) -> SimResult<()> {
    if v > 0.0 && v <= hi {
        Ok(())
    } else {
        bad_input(what, format!("{v}: expected a positive number up to {hi}"))
    }
}

/// A quaternion of finite, non-zero norm.
pub fn quaternion(what: &'static str, q: &[f64; 4]) -> SimResult<()> {
    let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
    if q.iter().all(|x| x.is_finite()) && n > 1e-9 {
        Ok(())
    } else {
        bad_input(
            what,
            format!("{q:?}: expected a non-zero quaternion (w, x, y, z)"),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nan_fails_every_check_and_messages_name_the_field() {
        assert!(finite("a.b", f64::NAN).is_err());
        assert!(in_range("a.b", f64::NAN, 0.0, 1.0).is_err());
        assert!(positive("a.b", f64::NAN, 1.0).is_err());
        assert!(probability_below_one("a.b", f64::NAN).is_err());
        let e = probability_below_one("camera.drop_probability", 1.0).unwrap_err();
        assert!(
            e.to_string().starts_with("camera.drop_probability: 1"),
            "{e}"
        );
        assert!(in_range("x", 1.0, 0.0, 1.0).is_ok() && positive("x", 1.0, 1.0).is_ok());
        assert!(quaternion("q", &[0.0; 4]).is_err());
    }
}
