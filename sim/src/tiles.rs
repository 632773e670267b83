//! Several cameras in one frame: the tiles of `render --view a,b,c`.
//!
//! Contract: a [`TiledRenderer`] renders each of its cameras at the tile size with one
//! [`Renderer`] (switching its camera, so one GL context serves every tile) and copies the
//! tiles row-major into one RGB frame: one row for up to 3 cameras, else a grid of
//! ceil(sqrt(n)) columns, unused tiles black. Each tile carries its camera's name as the
//! overlay's text line (`name: text` when the overlay has text of its own), so a tile is exactly
//! what a single-camera render of that camera with that text gives (a test checks it).

use crate::error::{SimError, SimResult};
use crate::overlay::Overlay;
use crate::render::{RenderOptions, Renderer, camera_id};
use mujoco_rs::prelude::{MjData, MjModel};
use mujoco_rs::wrappers::mj_model::traits::ModelType;

/// Most tiles in a frame.
pub const MAX_TILES: usize = 9;

/// Renders several cameras into one frame; see the module docs.
pub struct TiledRenderer {
    renderer: Renderer,
    cameras: Vec<String>,
    cols: usize,
    rows: usize,
    tile: (usize, usize),
    frame: Vec<u8>,
}

/// Copies tile `k` (`tile` = width, height; RGB) into `frame`, a grid `cols` tiles wide, row-major.
pub fn blit(frame: &mut [u8], cols: usize, tile: (usize, usize), k: usize, rgb: &[u8]) {
    let (tw, th) = tile;
    let (cx, cy) = (k % cols, k / cols);
    for y in 0..th {
        let at = ((cy * th + y) * cols * tw + cx * tw) * 3;
        frame[at..at + tw * 3].copy_from_slice(&rgb[y * tw * 3..(y + 1) * tw * 3]);
    }
}

/// Columns and rows of a grid of `n` tiles.
pub fn grid(n: usize) -> (usize, usize) {
    let cols = if n <= 3 {
        n
    } else {
        (n as f64).sqrt().ceil() as usize
    };
    (cols, n.div_ceil(cols.max(1)))
}

impl TiledRenderer {
    /// Tiles of `options`' size, one per camera of `cameras` (1 to [`MAX_TILES`], each a camera
    /// of `model`, none twice).
    pub fn new(model: &MjModel, options: &RenderOptions, cameras: &[String]) -> SimResult<Self> {
        if cameras.is_empty() || cameras.len() > MAX_TILES {
            return Err(SimError::BadInput {
                what: "views",
                message: format!("{} cameras: expected 1 to {MAX_TILES}", cameras.len()),
            });
        }
        for (i, c) in cameras.iter().enumerate() {
            camera_id(model, c)?;
            if cameras[..i].contains(c) {
                return Err(SimError::BadInput {
                    what: "views",
                    message: format!("camera '{c}' is named twice"),
                });
            }
        }
        let (cols, rows) = grid(cameras.len());
        let first = RenderOptions {
            camera: cameras[0].clone(),
            ..options.clone()
        };
        let renderer = Renderer::new(model, &first)?;
        let tile = (options.width as usize, options.height as usize);
        Ok(Self {
            renderer,
            cameras: cameras.to_vec(),
            cols,
            rows,
            tile,
            frame: vec![0; cols * rows * tile.0 * tile.1 * 3],
        })
    }

    /// Frame width in pixels.
    pub fn width(&self) -> u32 {
        (self.cols * self.tile.0) as u32
    }

    /// Frame height in pixels.
    pub fn height(&self) -> u32 {
        (self.rows * self.tile.1) as u32
    }

    /// The frame of `data` with `overlay` drawn in every tile; see the module docs.
    pub fn render<M: ModelType>(
        &mut self,
        data: &mut MjData<M>,
        overlay: &Overlay,
    ) -> SimResult<&[u8]> {
        for (k, cam) in self.cameras.iter().enumerate() {
            self.renderer.set_camera(data.model(), cam)?;
            let labelled = Overlay {
                text: Some(match &overlay.text {
                    Some(t) => format!("{cam}: {t}"),
                    None => cam.clone(),
                }),
                ..overlay.clone()
            };
            let rgb = self.renderer.render_overlay(data, &labelled)?;
            blit(&mut self.frame, self.cols, self.tile, k, rgb);
        }
        Ok(&self.frame)
    }
}
