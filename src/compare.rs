//! Several drivers on one task and seed, side by side in one video (`render --compare`, and the
//! benchmark's videos).
//!
//! Contract: each driver runs its own env (the same task, config and seed) on a thread of its
//! own, recorded by [`EpisodeRecorder`] with the driver's name as the tile's label; every tile
//! renders through one [`RenderThread`] (one GL context in the process; with one context per
//! tile thread, a benchmark test once died without a message under CI's parallel load, and
//! contexts made and freed on several threads at once are the likely cause, not reproduced). Frames come back over bounded
//! channels and are tiled in driver order ([`grid`] layout, [`blit`]); a tile whose episode has
//! ended keeps its final frame (with its outcome line) until the longest has ended, and the whole
//! frame is then held `hold` frames. Each episode is the one `eval-controllers` runs on that seed
//! (the same env, driver and [`run_episode`]), so the tiles' outcomes are its outcomes.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

use anyhow::Context;
use hrigym_sim::SimResult;
use hrigym_sim::contact_sheet::ContactSheet;
use hrigym_sim::env::{Env, EnvConfig, TaskConfig};
use hrigym_sim::error::SimError;
use hrigym_sim::handles::SceneHandles;
use hrigym_sim::mujoco_rs::prelude::MjModel;
use hrigym_sim::render::RenderOptions;
use hrigym_sim::render_thread::RenderThread;
use hrigym_sim::rollout::{EpisodeEnd, run_episode};
use hrigym_sim::scene::load_model_with;
use hrigym_sim::tiles::{MAX_TILES, blit, grid};
use hrigym_sim::video::VideoWriter;

use crate::controllers_cmd::Named;
use crate::episode_video::{EpisodeRecorder, FrameSink, Frames, Look};

/// Frames a tile's thread may run ahead of the writer.
const AHEAD: usize = 4;

/// What a comparison runs: the task, its settings, the drivers and how each tile looks.
pub struct Comparison<'a> {
    /// Task name.
    pub task: &'a str,
    /// The task's settings.
    pub config: TaskConfig,
    /// The drivers, one tile each, in order.
    pub drivers: Vec<Named>,
    /// Each tile's label, in driver order (none: the drivers' own labels, [`Named::label`]).
    pub labels: Option<Vec<String>>,
    /// The run folder that named policies which learn from one (bip, ebip) load it from.
    pub policy_run: Option<PathBuf>,
    /// Episode seed.
    pub seed: u64,
    /// Each tile's camera and size.
    pub options: RenderOptions,
    /// Frames per second.
    pub fps: u32,
    /// Draw the drivers' overlays; `hold` = copies of the last frame; no status line if clean.
    pub look: Look,
}

/// One tile's episode: frames over the channel, the episode's end returned.
struct ChannelSink(SyncSender<Vec<u8>>);

impl FrameSink for ChannelSink {
    fn push(&mut self, rgb: &[u8]) -> SimResult<()> {
        self.0
            .send(rgb.to_vec())
            .map_err(|_| SimError::Render("compare: the video writer stopped".into()))
    }
}

fn run_tile(
    model: Arc<MjModel>,
    handles: Arc<SceneHandles>,
    c: &TileJob,
    renderer: Arc<RenderThread>,
    frames: SyncSender<Vec<u8>>,
) -> anyhow::Result<EpisodeEnd> {
    let mut env = Env::new(
        model,
        handles,
        &c.task,
        c.config.clone(),
        EnvConfig::default(),
    )?;
    let mut driver = c.named.driver(&env, c.policy_run.as_deref())?;
    let mut renderer = Frames::Shared(renderer, Vec::new());
    let mut sink = ChannelSink(frames);
    let mut hook = EpisodeRecorder::new(
        &mut renderer,
        &mut sink,
        c.fps,
        c.look.clone(),
        Box::new(|| {}),
    );
    Ok(run_episode(&mut env, &mut driver, c.seed, &mut hook)?)
}

/// What one tile's thread needs (owned, so it can move there).
struct TileJob {
    task: String,
    config: TaskConfig,
    named: Named,
    policy_run: Option<PathBuf>,
    seed: u64,
    fps: u32,
    look: Look,
}

/// A running tile: its frames and its thread.
struct Tile {
    frames: Receiver<Vec<u8>>,
    worker: Option<JoinHandle<anyhow::Result<EpisodeEnd>>>,
    last: Option<Vec<u8>>,
    end: Option<EpisodeEnd>,
}

impl Tile {
    /// The next frame, or `None` once the episode has ended (its thread joined; its error
    /// returned).
    fn next(&mut self, label: &str) -> anyhow::Result<bool> {
        if self.end.is_some() {
            return Ok(false);
        }
        match self.frames.recv() {
            Ok(f) => {
                self.last = Some(f);
                Ok(true)
            }
            Err(_) => {
                let worker = self.worker.take().context("tile joined twice")?;
                let end = worker
                    .join()
                    .map_err(|_| anyhow::anyhow!("{label}: its episode's thread panicked"))?
                    .with_context(|| label.to_string())?;
                self.end = Some(end);
                Ok(false)
            }
        }
    }
}

impl Comparison<'_> {
    /// Tile `k`'s label.
    fn label(&self, k: usize) -> String {
        match &self.labels {
            Some(l) => l[k].clone(),
            None => self.drivers[k].label(),
        }
    }
}

/// The width and height of a comparison of `n` tiles of `options`' size.
pub fn frame_size(n: usize, options: &RenderOptions) -> (u32, u32) {
    let (cols, rows) = grid(n);
    (cols as u32 * options.width, rows as u32 * options.height)
}

/// Runs the comparison into a new MP4 at `out` (refused if it exists) with the scene at
/// `scene`; returns what [`record`] returns.
pub fn write_video(
    c: &Comparison<'_>,
    scene: &Path,
    out: &Path,
) -> anyhow::Result<Vec<(String, EpisodeEnd)>> {
    anyhow::ensure!(!out.exists(), "{} exists", out.display());
    let mut model = load_model_with(scene, c.config.settings().physics())?;
    c.options.apply_to_model(&mut model);
    let model = Arc::new(model);
    let handles = Arc::new(SceneHandles::resolve(&model).context("not an hrigym scene")?);
    let (w, h) = frame_size(c.drivers.len(), &c.options);
    let mut video = VideoWriter::create(out, w, h, c.fps)?;
    let ends = record(c, &model, &handles, &mut video, None, || {})?;
    video.finish()?;
    Ok(ends)
}

/// Runs the comparison into `video` (and `sheet`); returns each driver's label and episode end,
/// in tile order. See the module docs.
pub fn record(
    c: &Comparison<'_>,
    model: &Arc<MjModel>,
    handles: &Arc<SceneHandles>,
    video: &mut VideoWriter,
    mut sheet: Option<&mut ContactSheet>,
    mut tick: impl FnMut(),
) -> anyhow::Result<Vec<(String, EpisodeEnd)>> {
    let n = c.drivers.len();
    anyhow::ensure!(
        (2..=MAX_TILES).contains(&n),
        "--compare needs 2 to {MAX_TILES} drivers (--controller and --policy), got {n}"
    );
    anyhow::ensure!(
        c.labels.as_ref().is_none_or(|l| l.len() == n),
        "{} tile labels for {n} drivers",
        c.labels.as_ref().map_or(0, Vec::len)
    );
    // Every driver and the camera resolve before any thread starts.
    c.options.validate(model)?;
    let probe = Env::new(
        model.clone(),
        handles.clone(),
        c.task,
        c.config.clone(),
        EnvConfig::default(),
    )?;
    for (k, d) in c.drivers.iter().enumerate() {
        d.driver(&probe, c.policy_run.as_deref())
            .with_context(|| c.label(k))?;
    }
    drop(probe);
    let look = Look {
        hold: 0,
        ..c.look.clone()
    };
    let shared = Arc::new(RenderThread::spawn(model.clone(), c.options.clone())?);
    let mut tiles: Vec<Tile> = Vec::with_capacity(n);
    for (k, d) in c.drivers.iter().enumerate() {
        let (tx, rx) = sync_channel(AHEAD);
        let job = TileJob {
            task: c.task.to_string(),
            config: c.config.clone(),
            named: d.clone(),
            policy_run: c.policy_run.clone(),
            seed: c.seed,
            fps: c.fps,
            look: Look {
                label: Some(c.label(k)),
                ..look.clone()
            },
        };
        let (m, h, r) = (model.clone(), handles.clone(), shared.clone());
        let worker = std::thread::Builder::new()
            .name(format!("hrigym-compare-{}", tiles.len()))
            .spawn(move || run_tile(m, h, &job, r, tx))
            .context("cannot start a comparison thread")?;
        tiles.push(Tile {
            frames: rx,
            worker: Some(worker),
            last: None,
            end: None,
        });
    }
    let (cols, _) = grid(n);
    let tile = (c.options.width as usize, c.options.height as usize);
    let (w, h) = frame_size(n, &c.options);
    let mut frame = vec![0u8; w as usize * h as usize * 3];
    loop {
        let mut fresh = false;
        for (k, t) in tiles.iter_mut().enumerate() {
            fresh |= t.next(&c.label(k))?;
        }
        if !fresh {
            break;
        }
        for (k, t) in tiles.iter().enumerate() {
            if let Some(rgb) = &t.last {
                blit(&mut frame, cols, tile, k, rgb);
            }
        }
        video.push(&frame)?;
        if let Some(s) = sheet.as_deref_mut() {
            s.push(&frame)?;
        }
        tick();
    }
    for _ in 0..c.look.hold {
        video.push(&frame)?;
        tick();
    }
    tiles
        .into_iter()
        .enumerate()
        .map(|(k, t)| {
            let end = t
                .end
                .with_context(|| format!("{}: no episode end", c.label(k)))?;
            Ok((c.label(k), end))
        })
        .collect()
}
