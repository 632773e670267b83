//! `hrigym render`: simulate a scene's showcase motion, a synthetic reach or a whole task
//! episode (any controller or policy, through the library's episode runner, optionally with
//! prediction overlays) and write an MP4.

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::Context;
use hrigym_agents::policies::{make_driver_with, make_run_driver};
use hrigym_sim::env::{Env, EnvConfig, Step};
use hrigym_sim::handles::SceneHandles;
use hrigym_sim::human::dataset::{DatasetConfig, grasp_movement, job_rng};
use hrigym_sim::human::grasp::GraspMovement;
use hrigym_sim::human::hand::HumanHand;
use hrigym_sim::human::playback::Playback;
use hrigym_sim::overlay::Overlay;
use hrigym_sim::render::{RenderOptions, Renderer};
use hrigym_sim::rollout::{EpisodeHook, run_episode};
use hrigym_sim::scene::load_model;
use hrigym_sim::showcase::Showcase;
use hrigym_sim::video::{VideoWriter, check_writable};
use hrigym_sim::{SimResult, World};
use indicatif::{ProgressBar, ProgressStyle};

/// Arguments of `hrigym render`.
#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// MJCF scene file.
    #[arg(long, default_value = hrigym_sim::DEFAULT_SCENE)]
    pub scene: PathBuf,
    /// Camera name.
    #[arg(long, default_value = "front")]
    pub camera: String,
    /// Clip length in seconds of simulated time.
    #[arg(long, default_value_t = 3.0)]
    pub seconds: f64,
    /// Frames per second.
    #[arg(long, default_value_t = 30)]
    pub fps: u32,
    /// Image width.
    #[arg(long, default_value_t = 640)]
    pub width: u32,
    /// Image height.
    #[arg(long, default_value_t = 480)]
    pub height: u32,
    /// Output MP4 path.
    #[arg(long, default_value = "out.mp4")]
    pub out: PathBuf,
    /// Render shadows (3-4x slower on CPU).
    #[arg(long)]
    pub shadows: bool,
    /// Render reflections (slower on CPU).
    #[arg(long)]
    pub reflections: bool,
    /// What moves: the scripted showcase, or a synthetic human reach-to-grasp.
    #[arg(long, value_enum, default_value = "showcase")]
    pub motion: MotionKind,
    /// Grasp motion: participant index.
    #[arg(long, default_value_t = 0)]
    pub participant: usize,
    /// Grasp motion: cube (0 small, 1 medium, 2 large).
    #[arg(long, default_value_t = 1)]
    pub cube: usize,
    /// Grasp motion: goal index of the grasp layout.
    #[arg(long, default_value_t = 1)]
    pub goal: usize,
    /// Grasp motion or task episode: seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Render a whole episode of this task (handover-h2r, handover-r2h, telemanip) instead of a
    /// motion.
    #[arg(long)]
    pub task: Option<String>,
    /// Controller or policy of the task episode (scripted: oracle, reactive; telemanip: naive,
    /// oracle; observation-only policies such as kalman-ca).
    #[arg(long, default_value = "oracle")]
    pub controller: String,
    /// Run the policy trained in this run folder instead of --controller.
    #[arg(long)]
    pub policy: Option<PathBuf>,
    /// The run folder that a named policy which learns from one (fbip, ebip) loads it from.
    #[arg(long)]
    pub policy_run: Option<PathBuf>,
    /// Task config of the episode (TOML).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Draw the true goal, the driver's predictions (goals, forecast path, gaze) and a text
    /// line into the scene.
    #[arg(long)]
    pub overlay: bool,
}

/// Records an episode to video: a frame whenever simulated time reaches the next frame time,
/// and the final state; with overlays when asked.
struct VideoHook<'a> {
    renderer: &'a mut Renderer,
    video: &'a mut VideoWriter,
    frame_dt: f64,
    next_frame: f64,
    overlay: bool,
    bar: ProgressBar,
}

impl VideoHook<'_> {
    fn frame(&mut self, env: &mut Env, overlay: &Overlay) -> SimResult<()> {
        let data = env.world_mut().data_mut();
        let rgb = if self.overlay {
            self.renderer.render_overlay(data, overlay)?
        } else {
            self.renderer.render(data)?
        };
        self.video.push(rgb)?;
        self.bar.tick();
        Ok(())
    }

    fn due_frames(&mut self, env: &mut Env, overlay: &Overlay) -> SimResult<()> {
        while env.world().time() >= self.next_frame - 1e-9 {
            self.frame(env, overlay)?;
            self.next_frame += self.frame_dt;
        }
        Ok(())
    }
}

impl EpisodeHook for VideoHook<'_> {
    fn wants_overlay(&self) -> bool {
        self.overlay
    }

    fn on_reset(&mut self, env: &mut Env, _obs: &[f64], overlay: &Overlay) -> SimResult<()> {
        self.due_frames(env, overlay)
    }

    fn on_step(&mut self, env: &mut Env, step: &Step, overlay: &Overlay) -> SimResult<()> {
        if step.terminated || step.truncated {
            self.frame(env, overlay)
        } else {
            self.due_frames(env, overlay)
        }
    }
}

/// Renders one task episode; returns a line on its outcome.
fn render_episode(
    args: &RenderArgs,
    task: &str,
    model: Arc<hrigym_sim::mujoco_rs::prelude::MjModel>,
    handles: Arc<SceneHandles>,
    renderer: &mut Renderer,
    video: &mut VideoWriter,
) -> anyhow::Result<String> {
    let cfg = crate::controllers_cmd::task_config(task, args.config.as_deref())?;
    let mut env = Env::new(model, handles, task, cfg, EnvConfig::default())?;
    let mut driver = match &args.policy {
        Some(run) => make_run_driver(run, &env)?,
        None => make_driver_with(&args.controller, &env, args.policy_run.as_deref())?,
    };
    let bar = ProgressBar::new_spinner();
    bar.set_message(format!("rendering {task} episode (seed {})", args.seed));
    let mut hook = VideoHook {
        renderer,
        video,
        frame_dt: 1.0 / f64::from(args.fps),
        next_frame: 0.0,
        overlay: args.overlay,
        bar,
    };
    let end = run_episode(&mut env, &mut driver, args.seed, &mut hook)?;
    hook.bar.finish_and_clear();
    Ok(end.describe())
}

/// Motions `hrigym render` can show.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum MotionKind {
    /// Arm sway, hand closing, human reaching (exercises every actuator group).
    Showcase,
    /// A synthetic human reach-to-grasp of one cube (seed 001's movements).
    Grasp,
}

/// Puts the chosen cube on the goal and the others out of the way; returns the playback.
fn grasp_playback(args: &RenderArgs, world: &mut World) -> anyhow::Result<Playback<GraspMovement>> {
    let cfg = DatasetConfig {
        seed: args.seed,
        ..Default::default()
    };
    anyhow::ensure!(args.cube < 3, "--cube must be 0, 1 or 2, got {}", args.cube);
    anyhow::ensure!(
        args.goal < cfg.grasp.goals.len(),
        "--goal must be below {}, got {}",
        cfg.grasp.goals.len(),
        args.goal
    );
    let hand = HumanHand::new(world.model())?;
    let mut rng = job_rng(args.seed, args.participant);
    let movement = grasp_movement(
        &cfg,
        &hand,
        world.data_mut(),
        args.participant,
        args.cube,
        args.goal,
        &mut rng,
    );
    let aside = [[-0.3, 0.3], [-0.3, -0.3]];
    let mut k = 0;
    for i in 0..3 {
        let edge = cfg.sizes[i];
        let pos = if i == args.cube {
            cfg.grasp.cube_center(args.goal, edge)
        } else {
            k += 1;
            [
                aside[k - 1][0],
                aside[k - 1][1],
                cfg.grasp.table_height + 0.5 * edge,
            ]
        };
        world.set_cube_pose(i, &pos, &[1.0, 0.0, 0.0, 0.0])?;
    }
    // Park the arm leaning back, out of the human's workspace.
    let parked = [0.0, -0.6, 0.0, -1.3, 0.0, 0.6, 0.0];
    world.set_robot_qpos(&parked, &[0.0; 16])?;
    world.set_arm_targets(&parked)?;
    let playback = Playback::new(world, movement, 0.0)?;
    playback.place(world)?;
    Ok(playback)
}

/// Runs the command.
pub fn run(args: &RenderArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        args.seconds.is_finite() && args.seconds > 0.0,
        "--seconds must be a positive number, got {}",
        args.seconds
    );
    check_writable(&args.out)?;
    let options = RenderOptions {
        width: args.width,
        height: args.height,
        camera: args.camera.clone(),
        shadows: args.shadows,
        reflections: args.reflections,
    };
    let mut model = load_model(&args.scene)?;
    options.apply_to_model(&mut model);
    let model = Arc::new(model);
    let handles = Arc::new(
        SceneHandles::resolve(&model)
            .with_context(|| format!("'{}' is not an hrigym scene", args.scene.display()))?,
    );
    let mut renderer = Renderer::new(&model, &options)?;
    if let Some(task) = &args.task {
        let mut video = VideoWriter::create(&args.out, args.width, args.height, args.fps)?;
        let outcome = render_episode(args, task, model, handles, &mut renderer, &mut video)?;
        let n = video.frames();
        let out = video.finish()?;
        let driver = match &args.policy {
            Some(run) => run.display().to_string(),
            None => args.controller.clone(),
        };
        println!(
            "wrote {} ({n} frames, {task} with {driver}, seed {}: {outcome})",
            out.display(),
            args.seed
        );
        return Ok(());
    }
    let mut world = World::with_handles(model, handles);
    if world.keyframe_names().iter().any(|k| k == "arm/home") {
        world.reset_keyframe("arm/home")?;
    }
    let frames = (args.seconds * f64::from(args.fps)).round() as u64;
    let mut video = VideoWriter::create(&args.out, args.width, args.height, args.fps)?;
    let bar = ProgressBar::new(frames).with_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} frames ({per_sec}, eta {eta})")
            .expect("static template"),
    );
    bar.set_message(format!("rendering {}", args.out.display()));
    let showcase = Showcase;
    let grasp = match args.motion {
        MotionKind::Grasp => Some(grasp_playback(args, &mut world)?),
        MotionKind::Showcase => None,
    };
    for k in 0..frames {
        let t_frame = k as f64 / f64::from(args.fps);
        while world.time() < t_frame - 1e-9 {
            match &grasp {
                Some(p) => p.apply(&mut world)?,
                None => {
                    let t = world.time();
                    showcase.apply(&mut world, t)?;
                }
            }
            world.step()?;
        }
        let rgb = renderer.render(world.data_mut())?;
        video.push(rgb)?;
        bar.inc(1);
    }
    bar.finish_and_clear();
    let n = video.frames();
    let out = video.finish()?;
    println!(
        "wrote {} ({n} frames, {}x{} @ {} fps)",
        out.display(),
        args.width,
        args.height,
        args.fps
    );
    Ok(())
}
