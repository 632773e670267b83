//! The network between the operator's glove and the robot: delay, jitter and loss.
//!
//! Contract: [`Link::send`] stamps a packet with its send time and draws, from the generator
//! passed in, whether it is lost and how long it travels (a gamma distribution with the
//! configured mean and jitter, so delays are positive and right-skewed as on 4G). [`Link::receive`]
//! hands over, at time `t`, the newest packet (by send time) that has arrived; older packets that
//! arrive after a newer one are discarded, as a real-time receiver would. Counters say how many
//! packets were sent, lost and used, and the delays of those used.

use std::collections::VecDeque;

use rand::Rng;
use rand_distr::{Distribution, Gamma};

use crate::error::{SimError, SimResult, bad_input};

/// Network settings (each field documented and defaulted).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NetworkConfig {
    /// Glove sample and packet rate (Hz).
    pub rate: f64,
    /// Mean glove-to-robot delay (s): [glove-telemanip] measured ~70 ms round trip on 4G.
    pub mean_delay: f64,
    /// Standard deviation of the delay (s).
    pub jitter: f64,
    /// Probability that a packet is lost.
    pub loss: f64,
}

impl Default for NetworkConfig {
    fn default() -> Self {
        Self {
            rate: 100.0,
            mean_delay: 0.070,
            jitter: 0.015,
            loss: 0.02,
        }
    }
}

impl NetworkConfig {
    /// No delay, no jitter, no loss (the oracle's link).
    pub fn ideal(rate: f64) -> Self {
        Self {
            rate,
            mean_delay: 0.0,
            jitter: 0.0,
            loss: 0.0,
        }
    }

    /// Checks ranges; errors name the field.
    pub fn validate(&self) -> SimResult<()> {
        if !(1.0..=1000.0).contains(&self.rate) {
            return bad_input(
                "network.rate",
                format!("{} Hz: expected 1..1000", self.rate),
            );
        }
        // Below 0.1 ms (10 us of jitter) the delay distribution's shape under- or overflows.
        if !(self.mean_delay == 0.0 || (1e-4..=2.0).contains(&self.mean_delay)) {
            return bad_input(
                "network.mean_delay",
                format!("{:e} s: expected 0, or 1e-4..2", self.mean_delay),
            );
        }
        if !(self.jitter == 0.0 || (1e-5..=1.0).contains(&self.jitter))
            || (self.jitter > 0.0 && self.mean_delay == 0.0)
        {
            return bad_input(
                "network.jitter",
                format!(
                    "{:e} s: expected 0, or 1e-5..1 (and 0 when mean_delay is 0)",
                    self.jitter
                ),
            );
        }
        if !(0.0..1.0).contains(&self.loss) {
            return bad_input(
                "network.loss",
                format!("{}: expected 0 <= loss < 1", self.loss),
            );
        }
        Ok(())
    }
}

/// A glove packet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Packet<T> {
    /// When it was sent (s).
    pub sent: f64,
    /// When it arrives (s).
    pub arrives: f64,
    /// The glove reading.
    pub payload: T,
}

/// Link counters.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LinkStats {
    /// Packets sent.
    pub sent: usize,
    /// Packets lost.
    pub lost: usize,
    /// Packets handed to the robot.
    pub used: usize,
    /// Sum of the delays of the packets used (s).
    pub delay_sum: f64,
}

/// One direction of the network.
#[derive(Debug, Clone)]
pub struct Link<T> {
    cfg: NetworkConfig,
    delay: Option<Gamma<f64>>,
    in_flight: VecDeque<Packet<T>>,
    latest: Option<Packet<T>>,
    /// Counters.
    pub stats: LinkStats,
}

impl<T: Copy> Link<T> {
    /// A link with the given settings (validated).
    pub fn new(cfg: NetworkConfig) -> SimResult<Self> {
        cfg.validate()?;
        let delay = if cfg.jitter > 0.0 {
            let shape = (cfg.mean_delay / cfg.jitter).powi(2);
            let scale = cfg.jitter * cfg.jitter / cfg.mean_delay;
            Some(Gamma::new(shape, scale).map_err(|e| SimError::BadInput {
                what: "network",
                message: format!("delay distribution: {e}"),
            })?)
        } else {
            None
        };
        Ok(Self {
            cfg,
            delay,
            in_flight: VecDeque::new(),
            latest: None,
            stats: LinkStats::default(),
        })
    }

    /// The settings.
    pub fn config(&self) -> &NetworkConfig {
        &self.cfg
    }

    /// Sends `payload` at time `t`.
    pub fn send(&mut self, t: f64, payload: T, rng: &mut impl Rng) {
        self.stats.sent += 1;
        let lost = self.cfg.loss > 0.0 && rng.random::<f64>() < self.cfg.loss;
        let delay = match &self.delay {
            Some(d) => d.sample(rng),
            None => self.cfg.mean_delay,
        };
        if lost {
            self.stats.lost += 1;
            return;
        }
        self.in_flight.push_back(Packet {
            sent: t,
            arrives: t + delay,
            payload,
        });
    }

    /// The newest packet that has arrived by time `t`, if any.
    pub fn receive(&mut self, t: f64) -> Option<Packet<T>> {
        let mut newest = self.latest;
        self.in_flight.retain(|p| {
            if p.arrives <= t + 1e-12 {
                if newest.is_none_or(|n| p.sent > n.sent) {
                    newest = Some(*p);
                }
                false
            } else {
                true
            }
        });
        if let Some(p) = newest
            && self.latest.is_none_or(|l| l.sent < p.sent)
        {
            self.stats.used += 1;
            self.stats.delay_sum += p.arrives - p.sent;
            self.latest = Some(p);
        }
        self.latest
    }
}
