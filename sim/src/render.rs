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
use crate::overlay::{Overlay, colour, marker_radius};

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

/// Where a camera looks from, for placing screen-fixed marks (text, status, legend).
struct View {
    pos: [f64; 3],
    mat: [f64; 9],
    /// Vertical field of view (degrees).
    fovy: f64,
    /// Image size in pixels.
    width: f64,
    height: f64,
}

/// Distance in front of the camera at which screen-fixed marks sit (m).
const SCREEN_DEPTH: f64 = 0.5;

impl View {
    /// Half the view's height at [`SCREEN_DEPTH`] (m).
    fn half_height(&self) -> f64 {
        SCREEN_DEPTH * (0.5 * self.fovy.to_radians()).tan()
    }

    /// World metres per pixel at [`SCREEN_DEPTH`].
    fn metres_per_pixel(&self) -> f64 {
        self.half_height() / (0.5 * self.height)
    }

    /// The world point at pixel offsets `(px, py)` from the image centre (x right, y up).
    fn at_pixel(&self, px: f64, py: f64) -> [f64; 3] {
        // Camera frame columns: x right, y up, -z forward (MuJoCo's convention).
        let col = |c: usize| [self.mat[c], self.mat[3 + c], self.mat[6 + c]];
        let (right, up, back) = (col(0), col(1), col(2));
        let m = self.metres_per_pixel();
        [0, 1, 2].map(|i| self.pos[i] - SCREEN_DEPTH * back[i] + m * px * right[i] + m * py * up[i])
    }

    /// The point of the upper-left text block: 0.7243 of the half-extents from the centre (0.2 m
    /// left and 0.15 m up at 0.5 m for a 45-degree 4:3 camera), so narrow cameras show it too.
    fn text_corner(&self) -> (f64, f64) {
        let k = 0.7243;
        (-k * 0.5 * self.width, k * 0.5 * self.height)
    }
}

/// Pixel height of one line of overlay text (MuJoCo's normal font with a gap).
const LINE_PX: f64 = 18.0;

/// Adds a text label at `pos` (ASCII printable characters only, at most 99).
fn label(scene: &mut MjvScene, pos: [f64; 3], text: &str, rgba: [f32; 4]) -> SimResult<()> {
    // SAFETY: as in `sphere`.
    let g = unsafe {
        scene.try_create_geom(
            MjtGeom::mjGEOM_LABEL,
            Some([0.01, 0.01, 0.01]),
            Some(pos),
            None,
            Some(rgba),
        )
    }
    .map_err(scene_full)?;
    let ascii: String = text
        .chars()
        .filter(|c| c.is_ascii() && !c.is_ascii_control())
        .take(99)
        .collect();
    g.set_label(&ascii).map_err(scene_full)?;
    Ok(())
}

/// Adds the overlay's geoms: the marks where they are in the world; the text, its status line
/// under it (upper left) and the legend (lower left, one swatch and label a line, first entry
/// on top) at [`SCREEN_DEPTH`] in front of the camera.
fn add_overlay(scene: &mut MjvScene, o: &Overlay, view: &View) -> SimResult<()> {
    if let Some(p) = o.truth_goal {
        sphere(scene, p, 0.018, colour::TRUTH)?;
    }
    if let Some(p) = o.truth_hold {
        sphere(scene, p, 0.006, colour::HOLD)?;
    }
    for g in &o.goals {
        let p = g.probability.clamp(0.0, 1.0) as f32;
        let [r, gr, b, _] = colour::PREDICTED;
        sphere(
            scene,
            g.pos,
            marker_radius(g.probability),
            [r, gr, b, 0.3 + 0.7 * p],
        )?;
    }
    for w in o.path.windows(2) {
        segment(scene, w[0], w[1], 0.003, colour::PATH)?;
    }
    if let Some((eye, fix)) = o.gaze {
        let [r, g, b, _] = colour::GAZE;
        segment(scene, eye, fix, 0.002, [r, g, b, 0.8])?;
        sphere(scene, fix, 0.008, colour::GAZE)?;
    }
    if let Some(d) = &o.dial {
        // Marks just above the face, each a little higher so none hides another.
        let normal = cross(d.zero, d.quarter);
        // The intended mark is the widest, so it shows beside the others when they agree.
        for (k, (angle, width, rgba)) in [
            (d.intended, 0.005, colour::INTENDED),
            (d.received, 0.0025, colour::RECEIVED),
            (d.predicted, 0.0025, colour::COMMANDED),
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
    let white = [1.0, 1.0, 1.0, 1.0];
    let (x0, y0) = view.text_corner();
    if let Some(text) = &o.text {
        label(scene, view.at_pixel(x0, y0), text, white)?;
    }
    if let Some(status) = &o.status {
        let lines = if o.text.is_some() { 1.0 } else { 0.0 };
        label(
            scene,
            view.at_pixel(x0, y0 - lines * LINE_PX),
            status,
            white,
        )?;
    }
    if o.legend {
        let entries = o.legend_entries();
        let (left, bottom) = (12.0 - 0.5 * view.width, 12.0 - 0.5 * view.height);
        let swatch = 5.0 * view.metres_per_pixel();
        for (k, e) in entries.iter().enumerate() {
            let y = bottom + (entries.len() - 1 - k) as f64 * LINE_PX;
            let [r, g, b, _] = e.rgba;
            sphere(scene, view.at_pixel(left, y), swatch, [r, g, b, 1.0])?;
            label(scene, view.at_pixel(left + 10.0, y - 5.0), e.label, white)?;
        }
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
        let view = View {
            pos: data.cam_xpos()[self.camera],
            mat: data.cam_xmat()[self.camera],
            fovy: data.model().cam_fovy()[self.camera],
            width: f64::from(self.width),
            height: f64::from(self.height),
        };
        let scene = self.inner.user_scene_mut();
        scene.clear_geom();
        add_overlay(scene, overlay, &view)?;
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
