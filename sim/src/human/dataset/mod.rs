//! Synthetic datasets in the layout of the source studies.
//!
//! Contract: [`generate`] writes a dataset folder atomically (into a temporary sibling that is
//! renamed at the end; an existing non-empty output folder is an error). Grasp and handover data:
//! one OpenPose-layout CSV per movement in `movements/` (sequence number, timestamp, then
//! probability, x, y for each of the 22 keypoints, with a header naming them), `manifest.csv`
//! (file, participant, object size, goal, seed), per movement a ground-truth CSV in metres in
//! `truth/` (3-D wrist, aperture, phase per frame) and `truth/summary.csv` (movement time, MGA and
//! its time, contact time, index of difficulty), and per movement a gaze CSV in `gaze/` (one row
//! per camera frame: the true point of regard and fixated goal, then the eye tracker's
//! observation; columns in [`GAZE_HEADER`]; datasets written before gaze existed have no `gaze/`
//! and still load); where the `reach` section is active, `truth/variation.csv` lists each
//! movement's goal switch, hesitation and offsets ([`VARIATION_HEADER`]), and where the 3-D
//! detector is active `detections/` holds each movement's detected wrist (timestamp, wrist_x,
//! wrist_y, wrist_z; dropped frames left out; its own stream, [`detector_rng`]). Walking data: `paths/` CSVs of (t, x, y)
//! detections and a manifest with the destination. The resolved config is saved as `config.toml`.
//! Movement `m` draws only from its own generator stream `(seed, m)` (its gaze from a second
//! stream, [`gaze_rng`], so adding gaze left the movement files unchanged), so the files are
//! byte-identical for a seed whatever the thread count.
//!
//! The settings are [`config`], the files' schemas and writers [`files`], the size check
//! [`mod@estimate`]; this module runs the generation.

pub mod config;
pub mod estimate;
pub mod files;

pub use config::{DatasetConfig, DatasetKind, size_label, validate};
pub use estimate::{
    BYTES_PER_MOVEMENT, BYTES_PER_PATH, DatasetEstimate, MAX_MOVEMENTS, check_free_space, estimate,
};
pub use files::{GAZE_HEADER, KEYPOINT_LABELS, VARIATION_HEADER, movement_header};

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_model::traits::ModelType;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::camera::{Frame, SensorCamera, observe};
use super::gaze::GazePlan;
use super::grasp::{GraspMovement, GraspTruth};
use super::hand::HumanHand;
use super::handover::HandoverMotion;
use super::variation::ReachVariation;
use super::walk::walk;
use crate::error::SimResult;
use crate::math::rotate;
use files::{io_err, write_gaze_csv, write_movement_csv, write_truth_csv};

/// What one movement's job wrote: its file, frames, and for grasps its truth and variation.
type Written = (String, usize, Option<GraspTruth>, Option<ReachVariation>);

/// One movement to generate.
#[derive(Debug, Clone, Copy)]
struct Job {
    index: usize,
    participant: usize,
    size_index: usize,
    goal: usize,
    rep: usize,
}

/// What [`generate`] wrote.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DatasetSummary {
    /// Output folder.
    pub dir: PathBuf,
    /// Movements (or paths) written.
    pub movements: usize,
    /// Camera frames (or detections) written.
    pub frames: usize,
}

/// The generator of movement `index` for a seed (its own stream).
pub fn job_rng(seed: u64, index: usize) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed ^ 0x0da7_a5e7);
    r.set_stream(1000 + index as u64);
    r
}

/// The generator of movement `index`'s gaze for a seed (a stream of its own, apart from
/// [`job_rng`]'s).
pub fn gaze_rng(seed: u64, index: usize) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed ^ 0x6a2e_0001);
    r.set_stream(1_000_000 + index as u64);
    r
}

/// The generator of movement `index`'s 3-D detections for a seed (a stream of its own).
pub fn detector_rng(seed: u64, index: usize) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed ^ 0x3d3d_0001);
    r.set_stream(2_000_000 + index as u64);
    r
}

/// Writes movement `index`'s 3-D wrist detections (`detections/<file>`: timestamp and wrist
/// position of every detected camera frame) where the config's detector is active.
fn detections_file(
    cfg: &DatasetConfig,
    dir: &Path,
    file: &str,
    frames: &[Frame],
    motion: &impl crate::human::state::Motion,
    index: usize,
) -> SimResult<()> {
    if !cfg.detector.is_active() {
        return Ok(());
    }
    let truth: Vec<(f64, [f64; 3])> = frames
        .iter()
        .map(|f| (f.t, motion.at(f.t.min(motion.end_time())).wrist))
        .collect();
    let obs = cfg
        .detector
        .observe(&truth, &mut detector_rng(cfg.seed, index));
    let path = dir.join("detections").join(file);
    let mut w = csv::Writer::from_path(&path).map_err(|e| io_err(&path, e))?;
    w.write_record(["timestamp", "wrist_x", "wrist_y", "wrist_z"])
        .map_err(|e| io_err(&path, e))?;
    for (t, p) in obs {
        w.write_record([t, p[0], p[1], p[2]].map(|v| format!("{v:.6}")))
            .map_err(|e| io_err(&path, e))?;
    }
    w.flush().map_err(|e| io_err(&path, e))
}

/// A grasp movement of a job (the same function the dataset and the tests use).
pub fn grasp_movement<M: ModelType>(
    cfg: &DatasetConfig,
    hand: &HumanHand,
    data: &mut MjData<M>,
    participant: usize,
    size_index: usize,
    goal: usize,
    rng: &mut ChaCha8Rng,
) -> GraspMovement {
    let p = cfg.population.participant(cfg.seed, participant);
    let size = cfg.sizes[size_index];
    let center = cfg.grasp.cube_center(goal, size);
    let mid = rotate(cfg.grasp.grasp_quat, hand.tip_midpoint(data, size));
    let wrist_goal = [center[0] - mid[0], center[1] - mid[1], center[2] - mid[2]];
    let onset = cfg.camera.still_frames as f64 / cfg.camera.rate_hz;
    let mut m = GraspMovement::new(
        &p,
        goal,
        cfg.grasp.start,
        wrist_goal,
        cfg.grasp.start_quat,
        cfg.grasp.grasp_quat,
        size,
        onset,
        cfg.grasp.end_before_contact,
        rng,
    );
    if cfg.reach.is_active() {
        // The variation draws from a generator of its own, seeded from the movement's only when
        // the section is active, so datasets without it are unchanged.
        let mut vr = ChaCha8Rng::seed_from_u64(rng.random());
        let aims: Vec<[f64; 3]> = (0..cfg.grasp.goals.len())
            .map(|g| {
                let c = cfg.grasp.cube_center(g, size);
                [c[0] - mid[0], c[1] - mid[1], c[2] - mid[2]]
            })
            .collect();
        let v = cfg.reach.draw(cfg.grasp.start, &aims, goal, &mut vr);
        m.vary(&v, &cfg.reach, v.switch.map(|s| aims[s.first_goal]));
    }
    m
}

/// Generates a dataset into `out`; see the module docs.
pub fn generate(cfg: &DatasetConfig, out: &Path) -> SimResult<DatasetSummary> {
    generate_with_progress(cfg, out, &|_| {})
}

/// [`generate`], calling `progress(done)` after each movement (from worker threads). Before
/// anything is written the size is estimated ([`fn@estimate`]) and a dataset that would not fit
/// on the disk is refused, saying how much it would need.
pub fn generate_with_progress(
    cfg: &DatasetConfig,
    out: &Path,
    progress: &(dyn Fn(u64) + Sync),
) -> SimResult<DatasetSummary> {
    validate(cfg)?;
    let est = estimate(cfg)?;
    check_free_space(out, est.bytes, &format!("{} movements", est.movements))?;
    let (movements, frames) = crate::publish::publish_dir(out, io_err, |tmp| {
        let counts = match cfg.kind {
            DatasetKind::Walk => generate_walk(cfg, tmp, progress),
            DatasetKind::Grasp | DatasetKind::Handover => generate_hand(cfg, tmp, progress),
        }?;
        let toml = toml::to_string_pretty(cfg).map_err(|e| io_err(tmp, e))?;
        fs::write(tmp.join("config.toml"), toml).map_err(|e| io_err(tmp, e))?;
        Ok(counts)
    })?;
    Ok(DatasetSummary {
        dir: out.to_path_buf(),
        movements,
        frames,
    })
}

/// Writes movement `job`'s gaze CSV (`gaze/<file>`) from its own generator stream.
#[allow(clippy::too_many_arguments)]
fn gaze_file(
    cfg: &DatasetConfig,
    dir: &Path,
    file: &str,
    frames: &[Frame],
    start: [f64; 3],
    goals: &[[f64; 3]],
    job: &Job,
    onset: f64,
) -> SimResult<()> {
    let mut rng = gaze_rng(cfg.seed, job.index);
    let plan = GazePlan::new(&cfg.gaze, start, goals, job.goal, onset, &mut rng);
    write_gaze_csv(
        &dir.join("gaze").join(file),
        frames,
        &cfg.gaze,
        &plan,
        &mut rng,
    )
}

fn generate_hand(
    cfg: &DatasetConfig,
    dir: &Path,
    progress: &(dyn Fn(u64) + Sync),
) -> SimResult<(usize, usize)> {
    let model = crate::scene::load_model(&cfg.scene)?;
    let hand = HumanHand::new(&model)?;
    let camera = {
        let mut d = model.make_data();
        d.forward();
        SensorCamera::from_data(&d, &cfg.camera.camera, cfg.camera.width, cfg.camera.height)?
    };
    let (goals, sizes) = match cfg.kind {
        DatasetKind::Grasp => (cfg.grasp.goals.len(), cfg.sizes.len()),
        _ => (cfg.handover.goals.len(), cfg.sizes.len()),
    };
    // Jobs in participant, size, goal, repetition order, decoded from their index (no list of
    // all jobs is held).
    let n = cfg.participants * sizes * goals * cfg.per_goal;
    let job = |index: usize| Job {
        index,
        participant: index / (sizes * goals * cfg.per_goal),
        size_index: index / (goals * cfg.per_goal) % sizes,
        goal: index / cfg.per_goal % goals,
        rep: index % cfg.per_goal,
    };
    let done = std::sync::atomic::AtomicU64::new(0);
    for sub in ["movements", "truth", "gaze"] {
        fs::create_dir_all(dir.join(sub)).map_err(|e| io_err(dir, e))?;
    }
    if cfg.detector.is_active() {
        fs::create_dir_all(dir.join("detections")).map_err(|e| io_err(dir, e))?;
    }
    let results: Vec<SimResult<Written>> = (0..n)
        .into_par_iter()
        .map_init(
            || model.make_data(),
            |data, index| {
                let job = &job(index);
                let mut rng = job_rng(cfg.seed, job.index);
                let file = format!(
                    "p{:02}_{}_g{}_{:03}.csv",
                    job.participant,
                    size_label(job.size_index),
                    job.goal,
                    job.rep
                );
                let (frames, truth) = match cfg.kind {
                    DatasetKind::Grasp => {
                        let m = grasp_movement(
                            cfg,
                            &hand,
                            data,
                            job.participant,
                            job.size_index,
                            job.goal,
                            &mut rng,
                        );
                        let frames = observe(&hand, data, &camera, &m, &cfg.camera, &mut rng);
                        write_truth_csv(&dir.join("truth").join(&file), &frames, &m)?;
                        detections_file(cfg, dir, &file, &frames, &m, job.index)?;
                        let size = cfg.sizes[job.size_index];
                        let goals: Vec<[f64; 3]> = (0..cfg.grasp.goals.len())
                            .map(|g| cfg.grasp.cube_center(g, size))
                            .collect();
                        let onset = cfg.camera.still_frames as f64 / cfg.camera.rate_hz;
                        gaze_file(
                            cfg,
                            dir,
                            &file,
                            &frames,
                            cfg.grasp.start,
                            &goals,
                            job,
                            onset,
                        )?;
                        (frames, Some((m.truth, m.variation)))
                    }
                    _ => {
                        let p = cfg.population.participant(cfg.seed, job.participant);
                        let onset = cfg.camera.still_frames as f64 / cfg.camera.rate_hz;
                        let m = HandoverMotion::new(
                            &p,
                            &cfg.handover,
                            job.goal,
                            cfg.sizes[job.size_index],
                            onset,
                            &mut rng,
                        );
                        let frames = observe(&hand, data, &camera, &m, &cfg.camera, &mut rng);
                        write_truth_csv(&dir.join("truth").join(&file), &frames, &m)?;
                        detections_file(cfg, dir, &file, &frames, &m, job.index)?;
                        let start = cfg.handover.start;
                        gaze_file(
                            cfg,
                            dir,
                            &file,
                            &frames,
                            start,
                            &cfg.handover.goals,
                            job,
                            onset,
                        )?;
                        (frames, None)
                    }
                };
                write_movement_csv(&dir.join("movements").join(&file), &frames)?;
                progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
                let (truth, variation) = truth.map_or((None, None), |(t, v)| (Some(t), v));
                Ok((file, frames.len(), truth, variation))
            },
        )
        .collect();
    let manifest_path = dir.join("manifest.csv");
    let mut manifest =
        csv::Writer::from_path(&manifest_path).map_err(|e| io_err(&manifest_path, e))?;
    manifest
        .write_record(["file", "participant", "object_size", "goal", "seed"])
        .map_err(|e| io_err(&manifest_path, e))?;
    let summary_path = dir.join("truth").join("summary.csv");
    let mut summary =
        csv::Writer::from_path(&summary_path).map_err(|e| io_err(&summary_path, e))?;
    summary
        .write_record([
            "file",
            "movement_time",
            "index_of_difficulty",
            "mga",
            "t_mga",
            "onset",
            "contact_time",
        ])
        .map_err(|e| io_err(&summary_path, e))?;
    let variation_path = dir.join("truth").join("variation.csv");
    let mut variations = match (cfg.kind, cfg.reach.is_active()) {
        (DatasetKind::Grasp, true) => {
            let mut w =
                csv::Writer::from_path(&variation_path).map_err(|e| io_err(&variation_path, e))?;
            w.write_record(files::VARIATION_HEADER)
                .map_err(|e| io_err(&variation_path, e))?;
            Some(w)
        }
        _ => None,
    };
    let mut frames_total = 0;
    for (index, r) in results.into_iter().enumerate() {
        let job = job(index);
        let (file, n, truth, variation) = r?;
        if let (Some(w), Some(v)) = (variations.as_mut(), variation) {
            w.write_record(files::variation_record(&file, &v))
                .map_err(|e| io_err(&variation_path, e))?;
        }
        frames_total += n;
        manifest
            .write_record([
                format!("movements/{file}"),
                job.participant.to_string(),
                format!("{}", cfg.sizes[job.size_index]),
                job.goal.to_string(),
                cfg.seed.to_string(),
            ])
            .map_err(|e| io_err(&manifest_path, e))?;
        if let Some(t) = truth {
            summary
                .write_record([
                    file,
                    format!("{:.6}", t.movement_time),
                    format!("{:.6}", t.index_of_difficulty),
                    format!("{:.6}", t.mga),
                    format!("{:.6}", t.t_mga),
                    format!("{:.6}", t.onset),
                    format!("{:.6}", t.contact_time),
                ])
                .map_err(|e| io_err(&summary_path, e))?;
        }
    }
    manifest.flush().map_err(|e| io_err(&manifest_path, e))?;
    summary.flush().map_err(|e| io_err(&summary_path, e))?;
    if let Some(mut w) = variations {
        w.flush().map_err(|e| io_err(&variation_path, e))?;
    }
    Ok((n, frames_total))
}

fn generate_walk(
    cfg: &DatasetConfig,
    dir: &Path,
    progress: &(dyn Fn(u64) + Sync),
) -> SimResult<(usize, usize)> {
    fs::create_dir_all(dir.join("paths")).map_err(|e| io_err(dir, e))?;
    let manifest_path = dir.join("manifest.csv");
    let mut manifest =
        csv::Writer::from_path(&manifest_path).map_err(|e| io_err(&manifest_path, e))?;
    manifest
        .write_record([
            "file",
            "participant",
            "destination",
            "length",
            "duration",
            "seed",
        ])
        .map_err(|e| io_err(&manifest_path, e))?;
    let mut index = 0;
    let mut frames = 0;
    for participant in 0..cfg.participants {
        let p = cfg.population.participant(cfg.seed, participant);
        for dest in 0..cfg.walk.destinations.len() {
            for rep in 0..cfg.per_goal {
                let mut rng = job_rng(cfg.seed, index);
                index += 1;
                let path = walk(&p, &cfg.walk, dest, &mut rng);
                let file = format!("paths/p{participant:02}_d{dest}_{rep:03}.csv");
                let full = dir.join(&file);
                let mut f =
                    std::io::BufWriter::new(fs::File::create(&full).map_err(|e| io_err(&full, e))?);
                writeln!(f, "t,x,y").map_err(|e| io_err(&full, e))?;
                for s in &path.samples {
                    writeln!(f, "{:.4},{:.5},{:.5}", s[0], s[1], s[2])
                        .map_err(|e| io_err(&full, e))?;
                }
                f.flush().map_err(|e| io_err(&full, e))?;
                frames += path.samples.len();
                progress(index as u64);
                manifest
                    .write_record([
                        file,
                        participant.to_string(),
                        dest.to_string(),
                        format!("{:.4}", path.length),
                        format!("{:.4}", path.duration),
                        cfg.seed.to_string(),
                    ])
                    .map_err(|e| io_err(&manifest_path, e))?;
            }
        }
    }
    manifest.flush().map_err(|e| io_err(&manifest_path, e))?;
    Ok((index, frames))
}
