//! Headless rendering through EGL (Mesa llvmpipe where there is no GPU).
//!
//! Contract: [`Renderer::new`] validates the camera name (an unknown one lists the valid ones) and
//! the image size against the model's offscreen buffer before any GL work; [`Renderer::render`]
//! returns the RGB image (row-major, top row first, 3 bytes a pixel) of the data's current state.
//! Shadows and reflections are off by default: they cost 3-4x on a CPU rasteriser. Both are model
//! fields that MuJoCo reads when it builds the scene, so [`RenderOptions::apply_to_model`] must
//! run on the model before it is shared.

use mujoco_rs::prelude::*;
use mujoco_rs::renderer::MjRenderer;
use mujoco_rs::wrappers::mj_model::traits::ModelType;

use crate::error::{SimError, SimResult};

/// What to render and how.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RenderOptions {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Name of a camera of the model.
    pub camera: String,
    /// Render shadows (slow on CPU).
    pub shadows: bool,
    /// Render reflections (slow on CPU).
    pub reflections: bool,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            width: 640,
            height: 480,
            camera: "front".into(),
            shadows: false,
            reflections: false,
        }
    }
}

impl RenderOptions {
    /// Turns the model's shadows and reflections off where these options say so. Touches only
    /// visual fields; the physics is unchanged.
    pub fn apply_to_model(&self, model: &mut MjModel) {
        if !self.shadows {
            // SAFETY: plain scalar field of the visual settings; no pointer is changed.
            unsafe { model.ffi_mut().vis.quality.shadowsize = 0 };
            model
                .light_castshadow_mut()
                .iter_mut()
                .for_each(|c| *c = false as _);
        }
        if !self.reflections {
            model
                .mat_reflectance_mut()
                .iter_mut()
                .for_each(|r| *r = 0.0);
        }
    }
}

/// The model's camera names, in id order.
pub fn camera_names(model: &MjModel) -> Vec<String> {
    (0..model.ffi().ncam as usize)
        .map(|i| {
            model
                .id_to_name(MjtObjBase::mjOBJ_CAMERA, i)
                .unwrap_or("")
                .to_string()
        })
        .collect()
}

/// The id of a named camera, or an error listing the valid ones.
pub fn camera_id(model: &MjModel, name: &str) -> SimResult<usize> {
    model
        .name_to_id(MjtObjBase::mjOBJ_CAMERA, name)
        .ok_or_else(|| SimError::UnknownCamera {
            name: name.to_string(),
            valid: camera_names(model),
        })
}

/// An offscreen RGB renderer for one camera.
pub struct Renderer {
    inner: MjRenderer,
    width: u32,
    height: u32,
}

impl std::fmt::Debug for Renderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Renderer")
            .field("width", &self.width)
            .field("height", &self.height)
            .finish()
    }
}

impl Renderer {
    /// Opens an EGL context and a renderer for `options.camera`.
    pub fn new(model: &MjModel, options: &RenderOptions) -> SimResult<Self> {
        let cam = camera_id(model, &options.camera)?;
        let global = &model.vis().global;
        let (max_w, max_h) = (global.offwidth as u32, global.offheight as u32);
        if options.width == 0
            || options.height == 0
            || options.width > max_w
            || options.height > max_h
        {
            return Err(SimError::BadInput {
                what: "image size",
                message: format!(
                    "{}x{} is outside 1x1..{max_w}x{max_h} (the model's <visual><global offwidth offheight>)",
                    options.width, options.height
                ),
            });
        }
        let inner = MjRenderer::builder()
            .width(options.width)
            .height(options.height)
            .camera(MjvCamera::new_fixed(cam))
            .rgb(true)
            .depth(false)
            .build(model)
            .map_err(|e| SimError::Render(format!("{e} ({e:?})")))?;
        Ok(Self {
            inner,
            width: options.width,
            height: options.height,
        })
    }

    /// Image width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Image height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Renders the current state of `data`; returns `width * height * 3` RGB bytes.
    pub fn render<M: ModelType>(&mut self, data: &mut MjData<M>) -> SimResult<&[u8]> {
        self.inner
            .sync_data(data)
            .map_err(|e| SimError::Render(e.to_string()))?;
        self.inner
            .render()
            .map_err(|e| SimError::Render(e.to_string()))?;
        self.inner
            .rgb_flat()
            .ok_or_else(|| SimError::Render("RGB output is disabled".into()))
    }
}
