//! The synthetic operator: a sigmoidal rotation intent and the 11-DoF glove that records it.
//!
//! Contract: [`IntentPlan::draw`] draws, from the generator passed in, a sequence of rotations of
//! the held object about the viewing axis. Each rotation follows a logistic profile (slow start,
//! long fast middle, slow end, as [glove-telemanip] observed) from the current angle to a new one, with
//! pauses between; [`IntentPlan::at`] is a pure function of time. The operator's hand turns a
//! virtual knob: [`GloveModel::reading`] gives the glove's 11 channels (thumb rotation, thumb
//! flexion, thumb interphalangeal; split and bend of index, middle, ring and little) for an
//! angle, from the geometry of fingertips on the knob's rim with the operator's own hand sizes,
//! plus tremor and sensor noise ([`Glove::sample`]). An [`Operator`] is one person: hand sizes,
//! tremor and tempo (how fast they turn, scaling every rotation and pause); it is drawn fresh from
//! the episode's generator or taken from a seeded pool ([`Operator::of_pool`]), so datasets can
//! be split by operator. Optional reversals ([`IntentPlan::with_reversals`]) and glove faults
//! ([`GloveFaults`]: a re-grasp that offsets every channel, a tremor burst, calibration drift)
//! draw from a generator of their own, only where the config sets them. [`IntentEstimator`] is
//! the robot side of
//! [glove-telemanip]'s eq. 2: it inverts the nominal glove model (Gauss-Newton on the angle, the glove
//! twist mapped back through the object Jacobian) relative to the reading at the start of the
//! episode (the operator's zero pose), so different hands give different estimation errors.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::error::{SimResult, bad_input};
use crate::human::tremor::Tremor;

/// Number of glove channels.
pub const GLOVE_CHANNELS: usize = 11;

/// Settings of the operator and the glove (each field documented and defaulted).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OperatorConfig {
    /// Earliest and latest start of the first rotation (s).
    pub onset: [f64; 2],
    /// Fewest and most rotations per episode.
    pub rotations: [usize; 2],
    /// Shortest and longest rotation (s).
    pub duration: [f64; 2],
    /// Shortest and longest pause between rotations (s).
    pub pause: [f64; 2],
    /// Largest intended angle either way from the start (rad).
    pub max_angle: f64,
    /// Smallest change of angle of one rotation (rad).
    pub min_step: f64,
    /// Glove tremor, RMS per channel (rad).
    pub tremor: f64,
    /// Glove sensor noise, standard deviation per channel and sample (rad).
    pub sensor_noise: f64,
    /// Spread of the operator's hand sizes (relative standard deviation).
    pub hand_spread: f64,
    /// Spread of the operators' tempo (relative standard deviation of the factor scaling their
    /// rotations' durations and pauses; clamped to 0.6-1.6).
    pub tempo_spread: f64,
    /// Share of rotations the operator abandons at 30-70 % of the way and turns back to where
    /// the rotation began (an abrupt reversal of the intent; 0 to 1).
    pub reversal_probability: f64,
    /// Share of episodes with a re-grasp at a random time after onset: from then on every glove
    /// channel is offset by a draw of `regrasp_offset` (0 to 1).
    pub regrasp_probability: f64,
    /// Standard deviation of a re-grasp's offset per channel (rad).
    pub regrasp_offset: f64,
    /// Share of episodes with a tremor burst (0 to 1).
    pub burst_probability: f64,
    /// How much a burst multiplies the tremor.
    pub burst_gain: f64,
    /// How long a burst lasts (s).
    pub burst_duration: f64,
    /// Standard deviation of each channel's calibration drift (rad/s; linear in time).
    pub drift: f64,
}

impl Default for OperatorConfig {
    fn default() -> Self {
        Self {
            onset: [0.3, 0.6],
            rotations: [1, 3],
            duration: [0.8, 1.6],
            pause: [0.2, 0.6],
            max_angle: 0.6,
            min_step: 0.2,
            tremor: 0.004,
            sensor_noise: 0.003,
            hand_spread: 0.05,
            tempo_spread: 0.15,
            reversal_probability: 0.0,
            regrasp_probability: 0.0,
            regrasp_offset: 0.05,
            burst_probability: 0.0,
            burst_gain: 5.0,
            burst_duration: 0.8,
            drift: 0.0,
        }
    }
}

impl OperatorConfig {
    /// Checks ranges; errors name the field.
    pub fn validate(&self) -> SimResult<()> {
        let ordered =
            |r: [f64; 2]| r[0].is_finite() && r[1].is_finite() && 0.0 <= r[0] && r[0] <= r[1];
        if !ordered(self.onset) {
            return bad_input(
                "operator.onset",
                format!("{:?}: expected 0 <= earliest <= latest", self.onset),
            );
        }
        if !ordered(self.duration) || self.duration[0] < 0.1 {
            return bad_input(
                "operator.duration",
                format!("{:?}: expected 0.1 <= shortest <= longest", self.duration),
            );
        }
        if !ordered(self.pause) {
            return bad_input(
                "operator.pause",
                format!("{:?}: expected 0 <= shortest <= longest", self.pause),
            );
        }
        if self.rotations[0] == 0 || self.rotations[0] > self.rotations[1] || self.rotations[1] > 10
        {
            return bad_input(
                "operator.rotations",
                format!("{:?}: expected 1 <= fewest <= most <= 10", self.rotations),
            );
        }
        if !(0.05..=1.0).contains(&self.max_angle) {
            return bad_input(
                "operator.max_angle",
                format!("{} rad: expected 0.05..1", self.max_angle),
            );
        }
        if !(0.0..=self.max_angle).contains(&self.min_step) {
            return bad_input(
                "operator.min_step",
                format!("{} rad: expected 0..max_angle", self.min_step),
            );
        }
        for (what, v) in [
            ("operator.reversal_probability", self.reversal_probability),
            ("operator.regrasp_probability", self.regrasp_probability),
            ("operator.burst_probability", self.burst_probability),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return bad_input(what, format!("{v}: expected a probability in 0..1"));
            }
        }
        for (what, v, hi) in [
            ("operator.regrasp_offset", self.regrasp_offset, 0.5),
            ("operator.burst_gain", self.burst_gain, 50.0),
            ("operator.burst_duration", self.burst_duration, 10.0),
            ("operator.drift", self.drift, 0.01),
        ] {
            if !(0.0..=hi).contains(&v) {
                return bad_input(what, format!("{v}: expected 0..{hi}"));
            }
        }
        for (what, v) in [
            ("operator.tremor", self.tremor),
            ("operator.sensor_noise", self.sensor_noise),
            ("operator.hand_spread", self.hand_spread),
            ("operator.tempo_spread", self.tempo_spread),
        ] {
            if !(0.0..=0.2).contains(&v) {
                return bad_input(what, format!("{v}: expected 0..0.2"));
            }
        }
        Ok(())
    }

    /// The longest plan this config can draw (s), at the slowest tempo (a reversal ends no
    /// later than the rotation it abandons would have).
    pub fn longest_plan(&self) -> f64 {
        self.onset[1] + self.rotations[1] as f64 * MAX_TEMPO * (self.duration[1] + self.pause[1])
    }

    /// Whether reversals, re-grasps, bursts or drift are set: without them no extra draw is
    /// made, so episodes are unchanged by their existence.
    pub fn has_extras(&self) -> bool {
        self.reversal_probability > 0.0
            || self.regrasp_probability > 0.0
            || self.burst_probability > 0.0
            || self.drift > 0.0
    }
}

/// Slowest and fastest tempo factors.
pub const MIN_TEMPO: f64 = 0.6;
/// See [`MIN_TEMPO`].
pub const MAX_TEMPO: f64 = 1.6;

/// One logistic rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Rotation {
    start: f64,
    duration: f64,
    from: f64,
    to: f64,
}

/// Logistic steepness: the profile goes from 1 % to 99 % over the rotation's duration.
const LOGISTIC_SPAN: f64 = 2.0 * 4.59511985013459; // 2 ln 99

impl Rotation {
    fn at(&self, t: f64) -> f64 {
        let x = (t - self.start) / self.duration;
        if x <= 0.0 {
            return self.from;
        }
        if x >= 1.0 {
            return self.to;
        }
        // Logistic, rescaled to reach exactly 0 and 1 at the ends.
        let s = |u: f64| 1.0 / (1.0 + (-LOGISTIC_SPAN * (u - 0.5)).exp());
        let (s0, s1) = (s(0.0), s(1.0));
        self.from + (self.to - self.from) * (s(x) - s0) / (s1 - s0)
    }
}

/// The operator's plan: intended object angle (rad, relative to the start) over time.
#[derive(Debug, Clone, PartialEq)]
pub struct IntentPlan {
    rotations: Vec<Rotation>,
}

impl IntentPlan {
    /// Draws a plan at tempo 1.
    pub fn draw(cfg: &OperatorConfig, rng: &mut impl Rng) -> Self {
        Self::draw_at_tempo(cfg, 1.0, rng)
    }

    /// Draws a plan whose rotation durations and pauses are scaled by `tempo`.
    pub fn draw_at_tempo(cfg: &OperatorConfig, tempo: f64, rng: &mut impl Rng) -> Self {
        let n = rng.random_range(cfg.rotations[0]..=cfg.rotations[1]);
        let mut t = rng.random_range(cfg.onset[0]..=cfg.onset[1]);
        let mut angle = 0.0;
        let mut rotations = Vec::with_capacity(n);
        for _ in 0..n {
            // A new target at least `min_step` away, within the range.
            let mut to = angle;
            for _ in 0..32 {
                to = rng.random_range(-cfg.max_angle..=cfg.max_angle);
                if (to - angle).abs() >= cfg.min_step {
                    break;
                }
            }
            let duration = tempo * rng.random_range(cfg.duration[0]..=cfg.duration[1]);
            rotations.push(Rotation {
                start: t,
                duration,
                from: angle,
                to,
            });
            angle = to;
            t += duration + tempo * rng.random_range(cfg.pause[0]..=cfg.pause[1]);
        }
        Self { rotations }
    }

    /// Abandons each rotation with probability `p` at 30-70 % of its duration and turns back to
    /// where it began in the time the rotation had left; later rotations start from there. The
    /// plan's times are unchanged (the reversal ends when the rotation would have).
    pub fn with_reversals(mut self, p: f64, rng: &mut impl Rng) -> Self {
        let mut out = Vec::with_capacity(self.rotations.len() * 2);
        let mut from_override = None;
        for mut r in self.rotations.drain(..) {
            if let Some(f) = from_override.take() {
                r.from = f;
            }
            let (u, cut): (f64, f64) = (rng.random(), rng.random_range(0.3..0.7));
            if u < p {
                let at = r.start + cut * r.duration;
                let angle = r.at(at);
                let back = Rotation {
                    start: at,
                    duration: (1.0 - cut) * r.duration,
                    from: angle,
                    to: r.from,
                };
                from_override = Some(r.from);
                out.push(r);
                out.push(back);
            } else {
                out.push(r);
            }
        }
        self.rotations = out;
        self
    }

    /// How many rotations the plan has (a reversal counts as one more).
    pub fn rotations(&self) -> usize {
        self.rotations.len()
    }

    /// Intended angle at time `t` (s).
    pub fn at(&self, t: f64) -> f64 {
        let mut angle = 0.0;
        for r in &self.rotations {
            if t < r.start {
                break;
            }
            angle = r.at(t);
        }
        angle
    }

    /// When the last rotation ends (s).
    pub fn end(&self) -> f64 {
        self.rotations.last().map_or(0.0, |r| r.start + r.duration)
    }
}

/// The operator's hand on the virtual knob: sizes that set how the glove reads an angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GloveModel {
    /// Knob radius the operator imagines (m).
    knob_radius: f64,
    /// Lateral position of each finger's base (index, middle, ring, little; m).
    finger_base: [f64; 4],
    /// Distance from the finger bases to the knob centre along the hand (m).
    reach: f64,
    /// Phalanx length of the two-link finger model (m).
    phalanx: f64,
    /// Contact angle of each finger on the knob (rad).
    contact: [f64; 4],
    /// Thumb base, lateral and along the hand (m).
    thumb_base: [f64; 2],
    /// Thumb phalanx length (m).
    thumb_phalanx: f64,
}

impl Default for GloveModel {
    /// The nominal hand (the one the robot side is calibrated for).
    fn default() -> Self {
        Self {
            knob_radius: 0.035,
            finger_base: [0.027, 0.005, -0.015, -0.033],
            reach: 0.065,
            phalanx: 0.065,
            contact: [0.55, 0.1, -0.35, -0.8],
            thumb_base: [0.045, -0.06],
            thumb_phalanx: 0.065,
        }
    }
}

impl GloveModel {
    /// A hand drawn around the nominal one with relative spread `spread`.
    pub fn draw(spread: f64, rng: &mut impl Rng) -> Self {
        let n = Normal::new(0.0, 1.0).expect("finite");
        let mut scale = || (1.0 + spread * n.sample(rng)).clamp(0.7, 1.3);
        let nom = Self::default();
        let s = scale();
        Self {
            knob_radius: nom.knob_radius * scale(),
            finger_base: nom.finger_base.map(|b| b * s),
            reach: nom.reach * scale(),
            phalanx: nom.phalanx * s,
            contact: nom.contact,
            thumb_base: nom.thumb_base.map(|b| b * s),
            thumb_phalanx: nom.thumb_phalanx * scale(),
        }
    }

    /// Noise-free glove channels (rad) with the knob turned by `psi` (rad).
    pub fn reading(&self, psi: f64) -> [f64; GLOVE_CHANNELS] {
        let mut g = [0.0; GLOVE_CHANNELS];
        let r = self.knob_radius;
        // Two-link finger reaching distance d: bend = 2 acos(d / 2l) (both joints equal).
        let bend = |d: f64, l: f64| 2.0 * (d / (2.0 * l)).clamp(-1.0, 1.0).acos();
        // Thumb: opposite side of the knob.
        let (ty, tx) = (
            r * (psi + std::f64::consts::PI).sin(),
            self.reach + r * (psi + std::f64::consts::PI).cos(),
        );
        let (dy, dx) = (ty - self.thumb_base[0], tx - self.thumb_base[1]);
        let d = (dx * dx + dy * dy).sqrt();
        g[0] = dy.atan2(dx);
        let b = bend(d, self.thumb_phalanx);
        g[1] = 0.55 * b;
        g[2] = 0.45 * b;
        for f in 0..4 {
            let a = self.contact[f] + psi;
            let (y, x) = (r * a.sin() - self.finger_base[f], self.reach + r * a.cos());
            g[3 + 2 * f] = y.atan2(x);
            g[4 + 2 * f] = bend((x * x + y * y).sqrt(), self.phalanx);
        }
        g
    }
}

/// One operator: hand sizes, tremor and tempo.
#[derive(Debug, Clone, PartialEq)]
pub struct Operator {
    /// The operator's hand.
    pub hand: GloveModel,
    /// Tremor of the thumb and the three Allegro fingers' channels.
    tremor: [Tremor; 4],
    /// Factor on the durations and pauses of the operator's rotations (1: the config's ranges).
    pub tempo: f64,
}

impl Operator {
    /// Draws an operator from `rng`.
    pub fn draw(cfg: &OperatorConfig, rng: &mut impl Rng) -> Self {
        let hand = GloveModel::draw(cfg.hand_spread, rng);
        let tremor = std::array::from_fn(|_| Tremor::draw(cfg.tremor, rng));
        let n: f64 = Normal::new(0.0, 1.0).expect("finite").sample(rng);
        Self {
            hand,
            tremor,
            tempo: (1.0 + cfg.tempo_spread * n).clamp(MIN_TEMPO, MAX_TEMPO),
        }
    }

    /// Operator `index` of the pool seeded by `pool_seed`: the same pair gives the same person
    /// whatever else is drawn (its own generator, on stream `index` of the pool's seed).
    pub fn of_pool(cfg: &OperatorConfig, pool_seed: u64, index: usize) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(pool_seed);
        rng.set_stream(index as u64);
        Self::draw(cfg, &mut rng)
    }
}

/// An episode's glove faults: a re-grasp's offsets, a tremor burst, calibration drift.
#[derive(Debug, Clone, PartialEq)]
pub struct GloveFaults {
    /// Re-grasp time (s) and the offset of every channel from then on (rad).
    pub regrasp: Option<(f64, [f64; GLOVE_CHANNELS])>,
    /// Burst start and end (s), and its gain on the tremor.
    pub burst: Option<(f64, f64, f64)>,
    /// Drift of each channel (rad/s).
    pub drift: [f64; GLOVE_CHANNELS],
}

/// The operator's glove over one episode: the operator, their plan and the sensor noise.
#[derive(Debug, Clone)]
pub struct Glove {
    /// The intent.
    pub plan: IntentPlan,
    /// Who wears the glove.
    pub operator: Operator,
    /// The episode's faults (none unless the config sets them).
    pub faults: Option<GloveFaults>,
    sensor_noise: f64,
}

impl Glove {
    /// A fresh operator and their plan for one episode, drawn from `rng`.
    pub fn draw(cfg: &OperatorConfig, rng: &mut impl Rng) -> Self {
        let operator = Operator::draw(cfg, rng);
        Self::for_operator(operator, cfg, rng)
    }

    /// `operator`'s plan for one episode, drawn from `rng`; reversals and faults, where the
    /// config sets them, come from a generator seeded once from `rng` after the plan.
    pub fn for_operator(operator: Operator, cfg: &OperatorConfig, rng: &mut impl Rng) -> Self {
        let mut plan = IntentPlan::draw_at_tempo(cfg, operator.tempo, rng);
        let mut faults = None;
        if cfg.has_extras() {
            let mut x = ChaCha8Rng::seed_from_u64(rng.random());
            plan = plan.with_reversals(cfg.reversal_probability, &mut x);
            let n = Normal::new(0.0, 1.0).expect("finite");
            let end = plan.end().max(cfg.onset[1] + 0.1);
            let (u, t_re) = (x.random::<f64>(), x.random_range(cfg.onset[0]..end));
            let offsets: [f64; GLOVE_CHANNELS] =
                std::array::from_fn(|_| cfg.regrasp_offset * n.sample(&mut x));
            let (v, t_b) = (x.random::<f64>(), x.random_range(0.0..end));
            let drift = std::array::from_fn(|_| cfg.drift * n.sample(&mut x));
            faults = Some(GloveFaults {
                regrasp: (u < cfg.regrasp_probability).then_some((t_re, offsets)),
                burst: (v < cfg.burst_probability).then_some((
                    t_b,
                    t_b + cfg.burst_duration,
                    cfg.burst_gain,
                )),
                drift,
            });
        }
        Self {
            plan,
            operator,
            faults,
            sensor_noise: cfg.sensor_noise,
        }
    }

    /// The glove's reading at time `t`, with tremor and sensor noise (and the episode's faults).
    pub fn sample(&self, t: f64, rng: &mut impl Rng) -> [f64; GLOVE_CHANNELS] {
        let mut g = self.operator.hand.reading(self.plan.at(t));
        let n = Normal::new(0.0, 1.0).expect("finite");
        let Some(f) = &self.faults else {
            for (i, v) in g.iter_mut().enumerate() {
                *v += self.operator.tremor[i / 3].at(t)[i % 3] + self.sensor_noise * n.sample(rng);
            }
            return g;
        };
        let gain = match f.burst {
            Some((a, b, k)) if (a..b).contains(&t) => k,
            _ => 1.0,
        };
        for (i, v) in g.iter_mut().enumerate() {
            let offset = match f.regrasp {
                Some((at, o)) if t >= at => o[i],
                _ => 0.0,
            };
            *v += gain * self.operator.tremor[i / 3].at(t)[i % 3]
                + self.sensor_noise * n.sample(rng)
                + offset
                + f.drift[i] * t;
        }
        g
    }
}

/// Channels the estimator uses: the thumb and the three fingers the Allegro hand has (the little
/// finger's split and bend are dropped).
const USED: [usize; 9] = [0, 1, 2, 3, 4, 5, 6, 7, 8];

/// Robot-side intent estimate from glove readings ([glove-telemanip], eq. 2 with `J_o^+`).
#[derive(Debug, Clone, PartialEq)]
pub struct IntentEstimator {
    nominal: GloveModel,
    /// The nominal hand's reading at angle 0.
    base: [f64; GLOVE_CHANNELS],
    /// The operator's zero-pose reading.
    zero: [f64; GLOVE_CHANNELS],
}

impl IntentEstimator {
    /// An estimator calibrated on the operator's zero-pose reading `zero`.
    pub fn new(zero: [f64; GLOVE_CHANNELS]) -> Self {
        let nominal = GloveModel::default();
        Self {
            base: nominal.reading(0.0),
            nominal,
            zero,
        }
    }

    /// The angle (rad) whose nominal glove change best explains `g - zero`, by Gauss-Newton
    /// from `guess`.
    pub fn estimate(&self, g: &[f64; GLOVE_CHANNELS], guess: f64) -> f64 {
        let mut psi = guess;
        for _ in 0..4 {
            let h = 1e-4;
            let (r0, r1) = (self.nominal.reading(psi), self.nominal.reading(psi + h));
            let (mut num, mut den) = (0.0, 0.0);
            for &c in &USED {
                let residual = (g[c] - self.zero[c]) - (r0[c] - self.base[c]);
                let j = (r1[c] - r0[c]) / h;
                num += j * residual;
                den += j * j;
            }
            if den < 1e-12 {
                break;
            }
            psi = (psi + num / den).clamp(-1.5, 1.5);
        }
        psi
    }
}
