//! Headless rendering through EGL (Mesa llvmpipe where there is no GPU).
//!
//! Contract: [`Renderer::new`] validates the camera name (an unknown one lists the valid ones) and
//! the image size against the model's offscreen buffer before any GL work; [`Renderer::render`]
//! returns the RGB image (row-major, top row first, 3 bytes a pixel) of the data's current state.
//! Shadows and reflections are off by default: they cost 3-4x on a CPU rasteriser. Both are model
//! fields that MuJoCo reads when it builds the scene, so [`RenderOptions::apply_to_model`] must
//! run on the model before it is shared. [`Renderer::render_overlay`] adds an
//! [`Overlay`]'s visual-only geoms (at most [`MAX_OVERLAY_GEOMS`]) after the scene update.

use mujoco_rs::prelude::*;
use mujoco_rs::renderer::MjRenderer;
use mujoco_rs::wrappers::mj_model::traits::ModelType;

use crate::error::{SimError, SimResult};
use crate::overlay::{Overlay, marker_radius};

fn scene_full(e: impl std::fmt::Display) -> SimError {
    SimError::Render(format!("overlay: {e}"))
}

fn sphere(scene: &mut MjvScene, pos: [f64; 3], radius: f64, rgba: [f32; 4]) -> SimResult<()> {
    // SAFETY: try_create_geom checks the geom count against the scene's capacity.
    unsafe {
        scene.try_create_geom(
            MjtGeom::mjGEOM_SPHERE,
            Some([radius, radius, radius]),
            Some(pos),
            Some([1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]),
            Some(rgba),
        )
    }
    .map_err(scene_full)?;
    Ok(())
}

fn segment(
    scene: &mut MjvScene,
    from: [f64; 3],
    to: [f64; 3],
    width: f64,
    rgba: [f32; 4],
) -> SimResult<()> {
    // SAFETY: as in `sphere`.
    let g = unsafe { scene.try_create_geom(MjtGeom::mjGEOM_CAPSULE, None, None, None, Some(rgba)) }
        .map_err(scene_full)?;
    g.connect(width, from, to);
    Ok(())
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Adds the overlay's geoms; the text sits 0.5 m in front of the camera, in the view's upper
/// left (a fixed share of the half-extents of a camera of `fovy` degrees and `aspect` width over
/// height, so narrow cameras show it too).
fn add_overlay(
    scene: &mut MjvScene,
    o: &Overlay,
    cam_pos: [f64; 3],
    cam_mat: [f64; 9],
    fovy: f64,
    aspect: f64,
) -> SimResult<()> {
    if let Some(p) = o.truth_goal {
        sphere(scene, p, 0.018, [0.1, 0.85, 0.2, 0.55])?;
    }
    if let Some(p) = o.truth_hold {
        sphere(scene, p, 0.006, [0.1, 0.85, 0.2, 0.9])?;
    }
    for g in &o.goals {
        let p = g.probability.clamp(0.0, 1.0) as f32;
        sphere(
            scene,
            g.pos,
            marker_radius(g.probability),
            [1.0, 0.5, 0.0, 0.3 + 0.7 * p],
        )?;
    }
    for w in o.path.windows(2) {
        segment(scene, w[0], w[1], 0.003, [0.15, 0.35, 1.0, 0.9])?;
    }
    if let Some((eye, fix)) = o.gaze {
        segment(scene, eye, fix, 0.002, [1.0, 0.9, 0.1, 0.8])?;
        sphere(scene, fix, 0.008, [1.0, 0.9, 0.1, 0.9])?;
    }
    if let Some(d) = &o.dial {
        // Marks just above the face, each a little higher so none hides another.
        let normal = cross(d.zero, d.quarter);
        // The intended mark is the widest, so it shows beside the others when they agree.
        for (k, (angle, width, rgba)) in [
            (d.intended, 0.005, [0.1, 0.85, 0.2, 1.0]),
            (d.received, 0.0025, [0.95, 0.95, 0.95, 1.0]),
            (d.predicted, 0.0025, [1.0, 0.5, 0.0, 1.0]),
        ]
        .into_iter()
        .enumerate()
        {
            if let Some(a) = angle {
                // Above the wider intended mark's capsule.
                let lift = 0.001 + 0.006 * k as f64;
                let up = |p: [f64; 3]| std::array::from_fn(|i| p[i] + lift * normal[i]);
                segment(scene, up(d.centre), up(d.tip(a)), width, rgba)?;
            }
        }
    }
    if let Some(text) = &o.text {
        // Camera frame columns: x right, y up, -z forward (MuJoCo's convention).
        let col = |c: usize| [cam_mat[c], cam_mat[3 + c], cam_mat[6 + c]];
        let (right, up, back) = (col(0), col(1), col(2));
        // 0.7243 of the half-extents: 0.2 m left and 0.15 m up for a 45-degree 4:3 camera.
        let half = 0.5 * (0.5 * fovy.to_radians()).tan() * 0.7243;
        let (dx, dy) = (half * aspect, half);
        let pos = [0, 1, 2].map(|i| cam_pos[i] - 0.5 * back[i] - dx * right[i] + dy * up[i]);
        // SAFETY: as in `sphere`.
        let g = unsafe {
            scene.try_create_geom(
                MjtGeom::mjGEOM_LABEL,
                Some([0.01, 0.01, 0.01]),
                Some(pos),
                None,
                Some([1.0, 1.0, 1.0, 1.0]),
            )
        }
        .map_err(scene_full)?;
        let ascii: String = text
            .chars()
            .filter(|c| c.is_ascii() && !c.is_ascii_control())
            .take(99)
            .collect();
        g.set_label(&ascii).map_err(scene_full)?;
    }
    Ok(())
}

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
    camera: usize,
}

/// Visual-only geoms an overlay may add to one frame.
pub const MAX_OVERLAY_GEOMS: u32 = 256;

impl std::fmt::Debug for Renderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Renderer")
            .field("width", &self.width)
            .field("height", &self.height)
            .finish()
    }
}

impl RenderOptions {
    /// Checks the camera name and the image size against `model` (no GL work); returns the
    /// camera's id.
    pub fn validate(&self, model: &MjModel) -> SimResult<usize> {
        let cam = camera_id(model, &self.camera)?;
        let global = &model.vis().global;
        let (max_w, max_h) = (global.offwidth as u32, global.offheight as u32);
        if self.width == 0 || self.height == 0 || self.width > max_w || self.height > max_h {
            return Err(SimError::BadInput {
                what: "image size",
                message: format!(
                    "{}x{} is outside 1x1..{max_w}x{max_h} (the model's <visual><global offwidth offheight>)",
                    self.width, self.height
                ),
            });
        }
        Ok(cam)
    }
}

impl Renderer {
    /// Opens an EGL context and a renderer for `options.camera`.
    pub fn new(model: &MjModel, options: &RenderOptions) -> SimResult<Self> {
        let cam = options.validate(model)?;
        let inner = MjRenderer::builder()
            .width(options.width)
            .height(options.height)
            .camera(MjvCamera::new_fixed(cam))
            .rgb(true)
            .depth(false)
            .num_visual_user_geom(MAX_OVERLAY_GEOMS)
            .build(model)
            .map_err(|e| SimError::Render(format!("{e} ({e:?})")))?;
        Ok(Self {
            inner,
            width: options.width,
            height: options.height,
            camera: cam,
        })
    }

    /// Renders from camera `name` from now on (the error lists the valid cameras).
    pub fn set_camera(&mut self, model: &MjModel, name: &str) -> SimResult<()> {
        let cam = camera_id(model, name)?;
        self.inner.set_camera(MjvCamera::new_fixed(cam));
        self.camera = cam;
        Ok(())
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
        self.inner.user_scene_mut().clear_geom();
        self.draw(data)
    }

    /// Renders the current state of `data` with `overlay` drawn into the scene (visual-only
    /// geoms; see [`crate::overlay`]).
    pub fn render_overlay<M: ModelType>(
        &mut self,
        data: &mut MjData<M>,
        overlay: &Overlay,
    ) -> SimResult<&[u8]> {
        let cam_pos = data.cam_xpos()[self.camera];
        let cam_mat = data.cam_xmat()[self.camera];
        let scene = self.inner.user_scene_mut();
        scene.clear_geom();
        let fovy = data.model().cam_fovy()[self.camera];
        let aspect = f64::from(self.width) / f64::from(self.height);
        add_overlay(scene, overlay, cam_pos, cam_mat, fovy, aspect)?;
        self.draw(data)
    }

    fn draw<M: ModelType>(&mut self, data: &mut MjData<M>) -> SimResult<&[u8]> {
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
