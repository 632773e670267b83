//! The grasp study's features and NaN handling ([infogail-thesis], section 4.2), exactly.
//!
//! Contract:
//! - [`frame_features`]: wrist x, y (the RWrist point) and the thumb-index aperture, the
//!   Euclidean pixel distance of RThumb4FingerTip and RIndex4FingerTip. Thumb and index points
//!   under the confidence threshold (0.6) are removed, and the aperture is kept only where the
//!   study's pixel rule holds: the smaller of the x and y distances between the two points is at
//!   most 10 px. Otherwise the aperture is NaN; the frame itself stays.
//! - [`trim`]: the movement starts at the 10th frame (the first 9 only serve the wrist-y s.d.).
//! - [`fill_ends`] then [`interpolate`]: a NaN first (last) aperture is replaced by a sample of
//!   the real first (last) apertures of the same participant and size, or, where there is none
//!   (the study's Figure 4.9), by all participants' mean for that size; every remaining NaN a_x
//!   (1 < x < n) is linearly interpolated between its nearest real neighbours.

use rand::Rng;

use super::io::RawFrame;

/// Keypoint indices in the CSV.
pub const WRIST: usize = 0;
/// Thumb tip.
pub const THUMB_TIP: usize = 5;
/// Index fingertip.
pub const INDEX_TIP: usize = 9;

/// Wrist x, wrist y, aperture (px; aperture NaN where unavailable).
pub type Features = [f64; 3];

/// The features of one frame.
pub fn frame_features(frame: &RawFrame, min_confidence: f64, max_pixel_distance: f64) -> Features {
    let w = frame.points[WRIST];
    let (t, i) = (frame.points[THUMB_TIP], frame.points[INDEX_TIP]);
    let usable = t[0] >= min_confidence && i[0] >= min_confidence;
    let (dx, dy) = ((t[1] - i[1]).abs(), (t[2] - i[2]).abs());
    let aperture = if usable && dx.min(dy) <= max_pixel_distance {
        (dx * dx + dy * dy).sqrt()
    } else {
        f64::NAN
    };
    [w[1], w[2], aperture]
}

/// Drops the first `still_frames` frames (9 in the study).
pub fn trim(features: &[Features], still_frames: usize) -> Vec<Features> {
    features.iter().skip(still_frames).copied().collect()
}

/// Share of NaN apertures.
pub fn nan_share(features: &[Features]) -> f64 {
    if features.is_empty() {
        return 0.0;
    }
    features.iter().filter(|f| f[2].is_nan()).count() as f64 / features.len() as f64
}

/// Replaces a NaN first aperture with a draw from `start_pool` and a NaN last aperture with a
/// draw from `end_pool` (the real starting / ending apertures of the same participant and size);
/// an empty pool falls back to `fallback` ([start mean, end mean] over all participants).
pub fn fill_ends(
    features: &mut [Features],
    start_pool: &[f64],
    end_pool: &[f64],
    fallback: [f64; 2],
    rng: &mut impl Rng,
) {
    let n = features.len();
    if n == 0 {
        return;
    }
    let mut draw = |pool: &[f64], fb: f64| {
        if pool.is_empty() {
            fb
        } else {
            pool[rng.random_range(0..pool.len())]
        }
    };
    if features[0][2].is_nan() {
        features[0][2] = draw(start_pool, fallback[0]);
    }
    if features[n - 1][2].is_nan() {
        features[n - 1][2] = draw(end_pool, fallback[1]);
    }
}

/// Linear interpolation of interior NaN apertures: a_x = a_i + (x - i)(a_j - a_i)/(j - i).
pub fn interpolate(features: &mut [Features]) {
    let known: Vec<usize> = (0..features.len())
        .filter(|&k| !features[k][2].is_nan())
        .collect();
    for w in known.windows(2) {
        let (i, j) = (w[0], w[1]);
        let (ai, aj) = (features[i][2], features[j][2]);
        for (x, f) in features.iter_mut().enumerate().take(j).skip(i + 1) {
            f[2] = ai + (x - i) as f64 * (aj - ai) / (j - i) as f64;
        }
    }
}
