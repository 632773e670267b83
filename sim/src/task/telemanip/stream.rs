//! The robot side's view of the glove: packets over the network and the intent estimated from
//! them.
//!
//! Contract: a [`GloveStream`] owns one episode's glove, link and estimator. [`GloveStream::new`]
//! calibrates the estimator on the operator's zero pose (one glove sample at time 0).
//! [`GloveStream::advance`] to time `t` sends every glove sample due by `t` (one per network
//! period), updates the undelayed estimate from the newest sample, and takes the newest packet
//! that has arrived; the received estimate changes only when a newer packet arrives. It needs no
//! physics, so the telemanipulation task ([`super::Telemanip`]) and dataset generators that
//! record what the robot side sees share exactly this code and give identical series for the same
//! draws ([`draw_stream`]).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::network::{Link, LinkStats, NetworkConfig, Packet};
use super::operator::{GLOVE_CHANNELS, Glove, IntentEstimator, Operator};
use super::{MAX_AGE, TelemanipConfig};
use crate::error::SimResult;

/// A glove reading.
pub type Reading = [f64; GLOVE_CHANNELS];

/// One episode's glove as the robot side receives it.
#[derive(Debug, Clone)]
pub struct GloveStream {
    glove: Glove,
    link: Link<Reading>,
    estimator: IntentEstimator,
    noise: ChaCha8Rng,
    period: f64,
    next_send: f64,
    current: Reading,
    estimate_now: f64,
    received: Option<Packet<Reading>>,
    estimate_received: f64,
}

impl GloveStream {
    /// A stream of `glove` over a network with `network`'s settings; glove and network noise
    /// come from a generator seeded by `noise_seed`.
    pub fn new(glove: Glove, network: &NetworkConfig, noise_seed: u64) -> SimResult<Self> {
        let mut noise = ChaCha8Rng::seed_from_u64(noise_seed);
        // The operator's zero pose calibrates the robot-side estimator.
        let zero = glove.sample(0.0, &mut noise);
        Ok(Self {
            glove,
            link: Link::new(network.clone())?,
            estimator: IntentEstimator::new(zero),
            noise,
            period: 1.0 / network.rate,
            next_send: 0.0,
            current: zero,
            estimate_now: 0.0,
            received: None,
            estimate_received: 0.0,
        })
    }

    /// Advances to time `t` (s); see the module docs.
    pub fn advance(&mut self, t: f64) {
        while self.next_send <= t + 1e-9 {
            let g = self.glove.sample(self.next_send, &mut self.noise);
            self.current = g;
            self.link.send(self.next_send, g, &mut self.noise);
            self.next_send += self.period;
        }
        self.estimate_now = self.estimator.estimate(&self.current, self.estimate_now);
        if let Some(p) = self.link.receive(t) {
            if self.received.is_none_or(|r| r.sent < p.sent) {
                self.estimate_received =
                    self.estimator.estimate(&p.payload, self.estimate_received);
            }
            self.received = Some(p);
        }
    }

    /// The operator's glove (plan and operator).
    pub fn glove(&self) -> &Glove {
        &self.glove
    }

    /// The glove's newest reading, before the network.
    pub fn current(&self) -> &Reading {
        &self.current
    }

    /// The intent estimated from the newest reading, before the network (rad).
    pub fn estimate_now(&self) -> f64 {
        self.estimate_now
    }

    /// The intent estimated from the newest received packet (0 before the first; rad).
    pub fn estimate_received(&self) -> f64 {
        self.estimate_received
    }

    /// The newest received packet.
    pub fn received(&self) -> Option<&Packet<Reading>> {
        self.received.as_ref()
    }

    /// Age at time `t` of the newest received packet, capped at [`MAX_AGE`] (also its value
    /// before the first packet; s).
    pub fn age(&self, t: f64) -> f64 {
        self.received.map_or(MAX_AGE, |p| (t - p.sent).min(MAX_AGE))
    }

    /// The link's counters.
    pub fn stats(&self) -> LinkStats {
        self.link.stats
    }
}

/// Draws one episode's operator, plan, dial start angle and noise seed from `rng`, in the order
/// the task's reset draws them, and returns the stream and the start angle (rad). The operator
/// is `cfg.operator` of the pool when set, one drawn from the pool when `cfg.operators > 0`, and a
/// fresh one otherwise.
pub fn draw_stream(cfg: &TelemanipConfig, rng: &mut ChaCha8Rng) -> SimResult<(GloveStream, f64)> {
    let glove = if cfg.operators == 0 {
        Glove::draw(&cfg.operator, rng)
    } else {
        let index = match cfg.only_operator {
            Some(k) => k,
            None => rng.random_range(0..cfg.operators),
        };
        let who = Operator::of_pool(&cfg.operator, cfg.operator_seed, index);
        Glove::for_operator(who, &cfg.operator, rng)
    };
    let start_angle = rng.random_range(-cfg.start_angle..=cfg.start_angle);
    let noise_seed: u64 = rng.random();
    Ok((
        GloveStream::new(glove, &cfg.network, noise_seed)?,
        start_angle,
    ))
}
