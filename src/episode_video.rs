//! Recording a task episode to frames: the one recorder behind `render --task` and
//! `render --compare`.
//!
//! Contract: [`EpisodeRecorder`] is the [`EpisodeHook`] that renders a frame whenever
//! simulated time reaches the next frame time (from the reset on), and the final state; each
//! frame goes to a [`FrameSink`]. Unless the look is `clean`, every frame carries a status
//! line (`t 1.23 s`, and on the final frame the episode's outcome line,
//! [`hrigym_sim::rollout::outcome_line`]) and, with the driver's overlay, a legend of its
//! marks; the final frame is pushed `1 + hold` times so a viewer can read the outcome. A
//! `label` (the driver's name in a comparison) prefixes the overlay's text line (unless that
//! line starts with it).

use hrigym_sim::SimResult;
use hrigym_sim::env::{Env, Step};
use std::sync::Arc;

use hrigym_sim::mujoco_rs::prelude::{MjData, MjModel};
use hrigym_sim::overlay::Overlay;
use hrigym_sim::render::{RenderOptions, Renderer};
use hrigym_sim::render_thread::RenderThread;
use hrigym_sim::rollout::{EpisodeHook, outcome_line};
use hrigym_sim::tiles::TiledRenderer;

/// One camera, several tiled ([`TiledRenderer`]), or one camera of a renderer shared with
/// other threads ([`RenderThread`], the one GL context of a comparison's tiles).
pub enum Frames {
    /// One camera.
    Single(Renderer),
    /// Several cameras in one frame.
    Tiled(TiledRenderer),
    /// A shared render thread, and the last image it returned.
    Shared(Arc<RenderThread>, Vec<u8>),
}

impl Frames {
    /// A renderer for `options.camera`, or tiles of `view`'s cameras when it names any.
    pub fn new(model: &MjModel, options: &RenderOptions, view: &[String]) -> SimResult<Self> {
        Ok(if view.is_empty() {
            Self::Single(Renderer::new(model, options)?)
        } else {
            Self::Tiled(TiledRenderer::new(model, options, view)?)
        })
    }

    /// The frame of `data`, with `overlay` where given (tiles always carry their labels).
    pub fn render(
        &mut self,
        data: &mut MjData<Arc<MjModel>>,
        overlay: Option<&Overlay>,
    ) -> SimResult<&[u8]> {
        match (self, overlay) {
            (Self::Single(r), Some(o)) => r.render_overlay(data, o),
            (Self::Single(r), None) => r.render(data),
            (Self::Tiled(t), o) => t.render(data, o.unwrap_or(&Overlay::default())),
            (Self::Shared(t, image), o) => {
                *image = t.render(data, o.cloned())?;
                Ok(image)
            }
        }
    }

    /// Frame width and height in pixels (a shared renderer's: unknown here, so 0 x 0).
    pub fn size(&self) -> (u32, u32) {
        match self {
            Self::Single(r) => (r.width(), r.height()),
            Self::Tiled(t) => (t.width(), t.height()),
            Self::Shared(..) => (0, 0),
        }
    }
}

/// Where recorded frames go.
pub trait FrameSink {
    /// Takes one RGB frame.
    fn push(&mut self, rgb: &[u8]) -> SimResult<()>;
}

/// What a recorded frame shows besides the scene.
#[derive(Debug, Clone, Default)]
pub struct Look {
    /// Draw the driver's and the task's overlay (goals, forecasts, dial marks).
    pub overlay: bool,
    /// No status line and no legend.
    pub clean: bool,
    /// Prefix of the text line (a comparison tile's driver).
    pub label: Option<String>,
    /// Extra copies of the final frame.
    pub hold: usize,
}

/// Records an episode; see the module docs.
pub struct EpisodeRecorder<'a> {
    renderer: &'a mut Frames,
    sink: &'a mut dyn FrameSink,
    look: Look,
    frame_dt: f64,
    next_frame: f64,
    /// Called after every frame (a progress bar's tick).
    tick: Box<dyn FnMut() + 'a>,
}

impl<'a> EpisodeRecorder<'a> {
    /// Frames at `fps` into `sink`.
    pub fn new(
        renderer: &'a mut Frames,
        sink: &'a mut dyn FrameSink,
        fps: u32,
        look: Look,
        tick: Box<dyn FnMut() + 'a>,
    ) -> Self {
        Self {
            renderer,
            sink,
            look,
            frame_dt: 1.0 / f64::from(fps),
            next_frame: 0.0,
            tick,
        }
    }

    /// The overlay of one frame: the driver's where drawn, the label and the status line.
    fn decorate(&self, overlay: &Overlay, status: String) -> Option<Overlay> {
        let mut o = if self.look.overlay {
            overlay.clone()
        } else {
            Overlay::default()
        };
        if let Some(l) = &self.look.label {
            o.text = Some(match o.text.take() {
                // A driver whose own line starts with its name is not named twice.
                Some(t) if t.starts_with(l.as_str()) => t,
                Some(t) => format!("{l}: {t}"),
                None => l.clone(),
            });
        }
        if !self.look.clean {
            o.status = Some(status);
            o.legend = self.look.overlay;
        }
        (self.look.overlay || !o.is_empty()).then_some(o)
    }

    fn frame(
        &mut self,
        env: &mut Env,
        overlay: &Overlay,
        status: String,
        copies: usize,
    ) -> SimResult<()> {
        let drawn = self.decorate(overlay, status);
        let data = env.world_mut().data_mut();
        let rgb = self.renderer.render(data, drawn.as_ref())?;
        for _ in 0..copies {
            self.sink.push(rgb)?;
            (self.tick)();
        }
        Ok(())
    }

    fn due_frames(&mut self, env: &mut Env, overlay: &Overlay) -> SimResult<()> {
        while env.world().time() >= self.next_frame - 1e-9 {
            let status = format!("t {:.2} s", env.world().time());
            self.frame(env, overlay, status, 1)?;
            self.next_frame += self.frame_dt;
        }
        Ok(())
    }
}

impl EpisodeHook for EpisodeRecorder<'_> {
    fn wants_overlay(&self) -> bool {
        self.look.overlay
    }

    fn on_reset(&mut self, env: &mut Env, _obs: &[f64], overlay: &Overlay) -> SimResult<()> {
        self.due_frames(env, overlay)
    }

    fn on_step(&mut self, env: &mut Env, step: &Step, overlay: &Overlay) -> SimResult<()> {
        if step.terminated || step.truncated {
            let line = outcome_line(&step.info.metrics, step.info.failure, step.info.time);
            self.frame(env, overlay, line, 1 + self.look.hold)
        } else {
            self.due_frames(env, overlay)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hrigym_sim::env::TaskConfig;
    use hrigym_sim::handles::SceneHandles;
    use hrigym_sim::rollout::run_episode;
    use std::sync::Arc;

    struct Collect(Vec<Vec<u8>>);

    impl FrameSink for Collect {
        fn push(&mut self, rgb: &[u8]) -> SimResult<()> {
            self.0.push(rgb.to_vec());
            Ok(())
        }
    }

    /// The frames of r2h seed 3 under the oracle at 5 fps, 160x120, from the side camera.
    fn record(look: Look) -> Vec<Vec<u8>> {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scene.xml");
        let model = Arc::new(hrigym_sim::scene::load_model(path).unwrap());
        let handles = Arc::new(SceneHandles::resolve(&model).unwrap());
        let cfg = TaskConfig::default_for("handover-r2h").unwrap();
        let mut env = Env::new(
            model.clone(),
            handles,
            "handover-r2h",
            cfg,
            Default::default(),
        )
        .unwrap();
        let named = crate::controllers_cmd::Named::Name("oracle".into());
        let mut driver = named.driver(&env, None).unwrap();
        let options = RenderOptions {
            width: 160,
            height: 120,
            camera: "side".into(),
            ..Default::default()
        };
        let mut frames = Frames::new(&model, &options, &[]).unwrap();
        let mut sink = Collect(Vec::new());
        let mut hook = EpisodeRecorder::new(&mut frames, &mut sink, 5, look, Box::new(|| {}));
        run_episode(&mut env, &mut driver, 3, &mut hook).unwrap();
        drop(hook);
        sink.0
    }

    #[test]
    fn the_final_frame_is_held_and_the_status_line_is_all_that_differs() {
        let captioned = record(Look {
            hold: 3,
            ..Default::default()
        });
        let clean = record(Look {
            hold: 3,
            clean: true,
            ..Default::default()
        });
        assert_eq!(captioned.len(), clean.len());
        let n = captioned.len();
        assert!(n > 8, "{n} frames");
        for frames in [&captioned, &clean] {
            assert!(frames[n - 4..].iter().all(|f| *f == frames[n - 1]));
            assert_ne!(
                frames[n - 5],
                frames[n - 1],
                "the episode moved before its end"
            );
        }
        // The status line sits in the upper-left text block (from 0.7243 of the half-extents);
        // every frame differs from the clean one there and nowhere in the lower half.
        for (a, b) in captioned.iter().zip(&clean) {
            let (mut upper, mut lower) = (0, 0);
            for y in 0..120 {
                for x in 0..160 {
                    let i = 3 * (y * 160 + x);
                    if a[i..i + 3] != b[i..i + 3] {
                        if y < 60 { upper += 1 } else { lower += 1 }
                    }
                }
            }
            assert!(upper > 20, "status line pixels: {upper}");
            assert_eq!(lower, 0);
        }
        // The last frame's line (the outcome) is not the line of a running frame (a time).
        assert_ne!(captioned[n - 1], captioned[n - 5]);
    }
}
