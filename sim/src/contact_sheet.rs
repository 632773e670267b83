//! A contact sheet: N frames of a clip in one PNG grid, for reports.
//!
//! Contract: [`ContactSheet::push`] sees every frame of a clip whose length is not known in
//! advance and keeps a bounded sample: the frames at multiples of a stride (at most 2N: when
//! there are more the stride doubles and every second one goes, so they stay evenly spaced) and
//! the newest frame. [`ContactSheet::finish`] shows, for N targets evenly spaced over the clip
//! (the first and the last frame among them), the nearest sampled frame (all of them if fewer), tiles them row-major on
//! the grid of [`crate::tiles::grid`] (unused tiles black) and writes the PNG atomically
//! ([`crate::video::write_png`]).

use std::path::Path;

use crate::error::{SimError, SimResult};

/// Most frames on a sheet.
pub const MAX_SHEET_FRAMES: usize = 64;

/// Collects frames for a contact sheet; see the module docs.
#[derive(Debug)]
pub struct ContactSheet {
    n: usize,
    size: (usize, usize),
    stride: usize,
    seen: usize,
    kept: Vec<(usize, Vec<u8>)>,
    last: Option<(usize, Vec<u8>)>,
}

impl ContactSheet {
    /// A sheet of `n` (1 to [`MAX_SHEET_FRAMES`]) frames of `width x height` RGB.
    pub fn new(n: usize, width: u32, height: u32) -> SimResult<Self> {
        if !(1..=MAX_SHEET_FRAMES).contains(&n) || width == 0 || height == 0 {
            return Err(SimError::BadInput {
                what: "contact sheet",
                message: format!(
                    "{n} frames of {width}x{height}: expected 1 to {MAX_SHEET_FRAMES} frames of a positive size"
                ),
            });
        }
        Ok(Self {
            n,
            size: (width as usize, height as usize),
            stride: 1,
            seen: 0,
            kept: Vec::new(),
            last: None,
        })
    }

    /// Offers the clip's next frame.
    pub fn push(&mut self, rgb: &[u8]) -> SimResult<()> {
        let (w, h) = self.size;
        if rgb.len() != w * h * 3 {
            return Err(SimError::BadInput {
                what: "contact sheet frame",
                message: format!("{} bytes, expected {}", rgb.len(), w * h * 3),
            });
        }
        if self.seen.is_multiple_of(self.stride) {
            self.kept.push((self.seen, rgb.to_vec()));
            if self.kept.len() > 2 * self.n {
                self.stride *= 2;
                let stride = self.stride;
                self.kept.retain(|(i, _)| i.is_multiple_of(stride));
            }
        }
        // The newest frame, so the sheet ends with the clip's last.
        match &mut self.last {
            Some((i, buf)) => {
                *i = self.seen;
                buf.copy_from_slice(rgb);
            }
            None => self.last = Some((self.seen, rgb.to_vec())),
        }
        self.seen += 1;
        Ok(())
    }

    /// The kept frames, the newest included, in clip order.
    fn sample(&self) -> Vec<&(usize, Vec<u8>)> {
        let mut v: Vec<&(usize, Vec<u8>)> = self.kept.iter().collect();
        if let Some(l) = &self.last
            && v.last().is_none_or(|k| k.0 != l.0)
        {
            v.push(l);
        }
        v
    }

    /// The indices (in the clip) of the frames the sheet shows.
    pub fn chosen(&self) -> Vec<usize> {
        let s = self.sample();
        let k = s.len();
        if k <= self.n {
            return s.iter().map(|f| f.0).collect();
        }
        // For each of n evenly spaced targets over the clip, the nearest sampled frame.
        let last = s[k - 1].0;
        let mut out: Vec<usize> = Vec::with_capacity(self.n);
        for j in 0..self.n {
            let target = if self.n == 1 {
                0.0
            } else {
                j as f64 * last as f64 / (self.n - 1) as f64
            };
            let best = s
                .iter()
                .map(|f| f.0)
                .min_by(|a, b| {
                    let (da, db) = ((*a as f64 - target).abs(), (*b as f64 - target).abs());
                    da.total_cmp(&db)
                })
                .expect("a non-empty sample");
            if out.last() != Some(&best) {
                out.push(best);
            }
        }
        out
    }

    /// Writes the sheet to `out` (PNG); returns its size in pixels.
    pub fn finish(&self, out: &Path) -> SimResult<(u32, u32)> {
        if self.last.is_none() {
            return Err(SimError::BadInput {
                what: "contact sheet",
                message: "no frames were rendered".into(),
            });
        }
        let chosen = self.chosen();
        let (cols, rows) = crate::tiles::grid(chosen.len());
        let (w, h) = self.size;
        let mut sheet = vec![0u8; cols * rows * w * h * 3];
        let sample = self.sample();
        for (t, idx) in chosen.iter().enumerate() {
            let frame = sample
                .iter()
                .find(|f| f.0 == *idx)
                .expect("chosen from the sample");
            crate::tiles::blit(&mut sheet, cols, self.size, t, &frame.1);
        }
        let size = ((cols * w) as u32, (rows * h) as u32);
        crate::video::write_png(out, size.0, size.1, &sheet)?;
        Ok(size)
    }
}
