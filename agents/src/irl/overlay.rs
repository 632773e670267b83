//! A MEDIRL or SMEIRL run's goal inference drawn over a synthetic reach (`hrigym render
//! --motion grasp --overlay --irl RUN`).
//!
//! Contract: [`IrlOverlay`] feeds the run's predictor the reach's wrist at 60 Hz from movement
//! onset on (the positions `eval-predictors` scores: the ground-truth wrist of the dataset's
//! `truth/` files) and, with `--gaze`, an eye tracker's samples of the reach's own gaze plan (the
//! dataset's gaze and tracker model, from a seeded generator). Each frame's [`Overlay`]: the
//! reach's goal (green; its wrist position as the run's dataset calibrated it), every goal with its
//! probability p(G | psi) (orange), the forecast path at 0.05 .. 0.5 s (blue), the tracker's gaze
//! ray (yellow) and a text line with the probabilities.

use std::path::Path;
use std::sync::Arc;

use hrigym_sim::human::dataset::{DatasetConfig, gaze_rng};
use hrigym_sim::human::gaze::{GazePlan, Tracker, track};
use hrigym_sim::human::grasp::GraspMovement;
use hrigym_sim::human::state::Motion;
use hrigym_sim::overlay::{GoalMarker, Overlay};
use rand_chacha::ChaCha8Rng;

use crate::error::Error;
use crate::irl::gaze_prior::{GazeCalibration, GazePrior};
use crate::irl::model::GoalModel;
use crate::irl::predictor::IrlPredictor;
use crate::irl::runs::{IrlData, IrlSetup};
use crate::irl::{MEDIRL, SMEIRL, medirl_run, smeirl_run};
use crate::predict::Predictor;
use crate::run::folder::run_algo_name;
use crate::trial::GazeObs;

/// Sample rate of the predictor's observations (the dataset's camera rate).
const RATE_HZ: f64 = 60.0;

/// The predictor of a run, fed from a reach, and what it draws.
pub struct IrlOverlay {
    predictor: IrlPredictor,
    goals: Vec<Vec<f64>>,
    truth: [f64; 3],
    plan: Option<(GazePlan, Tracker, ChaCha8Rng)>,
    gaze_cfg: hrigym_sim::human::gaze::GazeConfig,
    next_sample: u64,
    last_gaze: Option<GazeObs>,
}

fn load(run: &Path) -> Result<(Arc<GoalModel>, IrlData, IrlSetup, &'static str), Error> {
    Ok(match run_algo_name(run)?.as_str() {
        MEDIRL => {
            let (m, c, s) = medirl_run::load_model(run)?;
            (m, c.data, s, MEDIRL)
        }
        SMEIRL => {
            let (m, c, s) = smeirl_run::load_model(run)?;
            (m, c.data, s, SMEIRL)
        }
        other => {
            return Err(Error::path(
                run,
                format!("a {other} run, expected a medirl or smeirl run"),
            ));
        }
    })
}

impl IrlOverlay {
    /// The predictor of run `run` for a reach to `goal` of the grasp layout of `cfg` with a cube
    /// of edge `size`; with the gaze prior if `gaze`.
    pub fn new(
        run: &Path,
        gaze: bool,
        cfg: &DatasetConfig,
        goal: usize,
        size: f64,
        movement: &GraspMovement,
        seed: u64,
    ) -> Result<Self, Error> {
        let (model, data, setup, name) = load(run)?;
        if goal >= model.goals() {
            return Err(Error::bad(
                "goal",
                format!(
                    "{goal}: run {} knows {} goals",
                    run.display(),
                    model.goals()
                ),
            ));
        }
        let goals: Vec<Vec<f64>> = model.demos.goals.iter().map(|g| g.to_vec()).collect();
        let truth = model.demos.goals[goal];
        let (prior, plan, label) = if gaze {
            let cal = GazeCalibration::fit(&setup.train, model.goals())
                .map_err(|e| Error::bad("gaze", format!("with run {}: {e}", run.display())))?;
            let targets: Vec<[f64; 3]> = (0..cfg.grasp.goals.len())
                .map(|g| cfg.grasp.cube_center(g, size))
                .collect();
            let mut rng = gaze_rng(seed, 0);
            let plan = GazePlan::new(
                &cfg.gaze,
                cfg.grasp.start,
                &targets,
                goal,
                movement.truth.onset,
                &mut rng,
            );
            (
                Some(GazePrior::new(cal, data.gaze.clone())),
                Some((plan, Tracker::default(), rng)),
                format!("{name}-gaze"),
            )
        } else {
            (None, None, name.to_string())
        };
        Ok(Self {
            predictor: IrlPredictor::new(&label, model, data.inference.clone(), prior),
            goals,
            truth,
            plan,
            gaze_cfg: cfg.gaze.clone(),
            next_sample: 0,
            last_gaze: None,
        })
    }

    /// Feeds the reach up to time `t` and returns what to draw now.
    pub fn update(&mut self, t: f64, movement: &GraspMovement) -> Result<Overlay, Error> {
        while self.next_sample as f64 / RATE_HZ <= t {
            let ts = self.next_sample as f64 / RATE_HZ;
            self.next_sample += 1;
            if let Some((plan, tracker, rng)) = &mut self.plan {
                let truth = plan.sample(ts, rng);
                let obs = track(&self.gaze_cfg, tracker, &truth, rng);
                let g = GazeObs {
                    t: ts,
                    eye: self.gaze_cfg.eye,
                    direction: obs.direction,
                    confidence: obs.confidence,
                };
                self.predictor.observe_gaze(&g);
                self.last_gaze = Some(g);
            }
            let s = movement.at(ts.min(movement.end_time()));
            if s.phase > 0.0 && ts <= movement.end_time() {
                self.predictor.observe(ts, &s.wrist)?;
            }
        }
        let mut overlay = Overlay {
            truth_goal: Some(self.truth),
            ..Default::default()
        };
        if let Some(p) = self.predictor.predict(&self.goals) {
            overlay.goals = self
                .goals
                .iter()
                .zip(&p.goals)
                .map(|(g, q)| GoalMarker {
                    pos: [g[0], g[1], g[2]],
                    probability: *q,
                })
                .collect();
            overlay.path = (0..=10)
                .filter_map(|k| self.predictor.forecast(0.05 * k as f64))
                .map(|f| [f[0], f[1], f[2]])
                .collect();
            let probs: Vec<String> = p.goals.iter().map(|q| format!("{q:.2}")).collect();
            overlay.text = Some(format!(
                "{} p(G) = {}",
                self.predictor.name(),
                probs.join(" ")
            ));
        }
        if let Some(GazeObs {
            eye,
            direction: Some(d),
            ..
        }) = self.last_gaze
        {
            // The ray to the table top's height (or 1 m if it points up).
            let reach = if d[2] < -1e-6 {
                ((eye[2] - 0.75) / -d[2]).min(2.0)
            } else {
                1.0
            };
            overlay.gaze = Some((eye, [0, 1, 2].map(|k| eye[k] + reach * d[k])));
        }
        Ok(overlay)
    }
}
