//! Range checks for config fields: each error names the field by its full path
//! (`walk.ramp`, `camera.drop_probability`) and says what was expected.
//!
//! Contract: every check refuses NaN; bounds are inclusive unless the name says otherwise.

use crate::error::{SimResult, bad_input};

/// A number as messages show it: plainly where that is short (0, or 1e-4 <= |x| < 1e9),
/// in scientific notation otherwise, so 1e308 is not printed as 309 digits.
#[derive(Debug, Clone, Copy)]
pub struct Shown(pub f64);

impl std::fmt::Display for Shown {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let x = self.0;
        if x.is_finite() && (x == 0.0 || (1e-4..1e9).contains(&x.abs())) {
            write!(f, "{x}")
        } else {
            write!(f, "{x:e}")
        }
    }
}

/// Longest run of digits a message shows as it is; a longer number is rewritten by
/// [`short_numbers`].
const MAX_DIGITS: usize = 24;

/// `text` with every decimal number of more than 24 digits (such as serde's "invalid type:
/// floating point `1000...0`", which prints a float's every digit) rewritten in scientific
/// notation, so a message never carries a 309-digit number. Other text is unchanged.
pub fn short_numbers(text: &str) -> String {
    let b = text.as_bytes();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < b.len() {
        if !b[i].is_ascii_digit() {
            // Copy up to the next digit (char boundaries: digits are ASCII).
            let next = b[i..]
                .iter()
                .position(u8::is_ascii_digit)
                .map_or(b.len(), |k| i + k);
            out.push_str(&text[i..next]);
            i = next;
            continue;
        }
        // A number: digits, optionally a point and more digits.
        let mut end = i;
        while end < b.len() && b[end].is_ascii_digit() {
            end += 1;
        }
        if end + 1 < b.len() && b[end] == b'.' && b[end + 1].is_ascii_digit() {
            end += 1;
            while end < b.len() && b[end].is_ascii_digit() {
                end += 1;
            }
        }
        let number = &text[i..end];
        let digits = number.bytes().filter(u8::is_ascii_digit).count();
        match number.parse::<f64>() {
            Ok(x) if digits > MAX_DIGITS => out.push_str(&format!("{x:e}")),
            _ => out.push_str(number),
        }
        i = end;
    }
    out
}

/// `v` is finite.
pub fn finite(what: &'static str, v: f64) -> SimResult<()> {
    if v.is_finite() {
        Ok(())
    } else {
        bad_input(what, format!("{}: expected a finite number", Shown(v)))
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
        bad_input(what, format!("{}: expected {lo}..{hi}", Shown(v)))
    }
}

/// `0 <= v < 1`: a probability that must leave something (a drop probability of 1 drops all).
pub fn probability_below_one(what: &'static str, v: f64) -> SimResult<()> {
    if (0.0..1.0).contains(&v) {
        Ok(())
    } else {
        bad_input(
            what,
            format!("{}: expected a probability in 0..1 (1 excluded)", Shown(v)),
        )
    }
}

/// `0 < v <= hi`.
pub fn positive(what: &'static str, v: f64, hi: f64) -> SimResult<()> {
    if v > 0.0 && v <= hi {
        Ok(())
    } else {
        bad_input(
            what,
            format!("{}: expected a positive number up to {hi}", Shown(v)),
        )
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
    fn long_numbers_are_shown_short_and_the_rest_is_kept() {
        let long = format!("floating point `{}`, expected usize", 1e308);
        assert!(long.len() > 300);
        assert_eq!(
            short_numbers(&long),
            "floating point `1e308`, expected usize"
        );
        let tiny = format!("got -{}", 1e-300);
        assert_eq!(short_numbers(&tiny), "got -1e-300");
        let kept = "line 12, column 10: 0.5 and 9223372036854775807 (\u{e9}) 1.";
        assert_eq!(short_numbers(kept), kept);
    }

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

    #[test]
    fn large_and_tiny_numbers_are_shown_short() {
        assert_eq!(Shown(0.03).to_string(), "0.03");
        assert_eq!(Shown(0.0).to_string(), "0");
        assert_eq!(Shown(1e308).to_string(), "1e308");
        assert_eq!(Shown(-1e-308).to_string(), "-1e-308");
        assert_eq!(Shown(f64::NAN).to_string(), "NaN");
        let e = super::finite("walk.ramp", f64::INFINITY)
            .unwrap_err()
            .to_string();
        assert!(e.contains("inf") && e.len() < 80, "{e}");
        let e = super::in_range("x", 1e308, 0.0, 1.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("1e308") && e.len() < 80, "{e}");
    }
}
