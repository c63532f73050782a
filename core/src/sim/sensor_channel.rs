//! What lies between the cup's sampled forces and the controller in the
//! simulator's robustness studies: additive chamber noise and a
//! delivery latency the controller does not know. Both default to 0, and
//! then the channel is bypassed entirely, so every earlier result stays
//! bit for bit.
//!
//! The noise is deterministic (a SplitMix64 hash of the sample index and
//! chamber), uniform with standard deviation σ, so a run is reproducible
//! and independent of the order runs are made in. The latency holds each
//! sample in a fixed ring of [`MAX_IN_FLIGHT`] slots (no allocation: the
//! world steps in a real-time thread too).

use serde::{Deserialize, Serialize};

/// Samples in flight at most: latency × rate must stay below this.
pub const MAX_IN_FLIGHT: usize = 32;

/// The noise and delay between sensor and controller.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SensorChannel {
    /// σ (N) of the uniform noise added to each chamber of each sample.
    pub noise_n: f64,
    /// Delivery latency (s) of each sample.
    pub latency_s: f64,
    /// Samples taken so far (the noise's index).
    taken: u64,
    /// Ring of (delivery time, forces), `len` of them from `head`.
    slots: [(f64, [f64; 4]); MAX_IN_FLIGHT],
    head: usize,
    len: usize,
    /// The last delivered sample (N).
    pub held_n: [f64; 4],
}

impl SensorChannel {
    /// A channel with `noise_n` σ and `latency_s`.
    #[must_use]
    pub fn new(noise_n: f64, latency_s: f64) -> Self {
        Self {
            noise_n,
            latency_s,
            ..Self::default()
        }
    }

    /// No noise and no latency: the world bypasses the channel.
    #[must_use]
    pub fn is_transparent(&self) -> bool {
        self.noise_n == 0.0 && self.latency_s == 0.0
    }

    /// A sample `f_n` taken at `t_s`: noise added, queued for `t_s +
    /// latency`. A full ring drops the oldest in flight (validation keeps
    /// latency × rate below [`MAX_IN_FLIGHT`], so it does not happen).
    pub fn push(&mut self, t_s: f64, f_n: &[f64; 4]) {
        let mut f = *f_n;
        if self.noise_n > 0.0 {
            let amplitude = self.noise_n * 3f64.sqrt();
            for (i, fi) in f.iter_mut().enumerate() {
                *fi += amplitude * unit_uniform(self.taken * 4 + i as u64);
            }
        }
        self.taken += 1;
        if self.len == MAX_IN_FLIGHT {
            self.head = (self.head + 1) % MAX_IN_FLIGHT;
            self.len -= 1;
        }
        let tail = (self.head + self.len) % MAX_IN_FLIGHT;
        self.slots[tail] = (t_s + self.latency_s, f);
        self.len += 1;
    }

    /// Delivers every sample due by `t_s` (the last one is held); returns
    /// whether one arrived.
    pub fn deliver(&mut self, t_s: f64) -> bool {
        let mut arrived = false;
        while self.len > 0 && self.slots[self.head].0 <= t_s + super::cup::SAMPLE_SLACK_S {
            self.held_n = self.slots[self.head].1;
            self.head = (self.head + 1) % MAX_IN_FLIGHT;
            self.len -= 1;
            arrived = true;
        }
        arrived
    }
}

/// A uniform value in [−1, 1) from a SplitMix64 hash of `n`.
fn unit_uniform(n: u64) -> f64 {
    let mut z = n.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^= z >> 31;
    // The top 53 bits as a fraction in [0, 1).
    #[allow(clippy::cast_precision_loss)]
    let unit = (z >> 11) as f64 / (1u64 << 53) as f64;
    2.0 * unit - 1.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn latency_delivers_each_sample_late_and_in_order() {
        let mut c = SensorChannel::new(0.0, 0.03);
        c.push(0.0, &[1.0; 4]);
        c.push(0.02, &[2.0; 4]);
        assert!(!c.deliver(0.028));
        assert!(c.deliver(0.030));
        assert_eq!(c.held_n, [1.0; 4]);
        assert!(!c.deliver(0.048));
        assert!(c.deliver(0.050));
        assert_eq!(c.held_n, [2.0; 4]);
    }

    #[test]
    fn noise_has_its_sigma_and_no_bias_and_repeats() {
        let mut c = SensorChannel::new(1.5, 0.0);
        let n = 20_000;
        let (mut sum, mut sq) = (0.0, 0.0);
        for k in 0..n {
            c.push(f64::from(k), &[0.0; 4]);
            assert!(c.deliver(f64::from(k)));
            for x in c.held_n {
                assert!(x.abs() <= 1.5 * 3f64.sqrt());
                sum += x;
                sq += x * x;
            }
        }
        let m = f64::from(4 * n);
        assert!((sum / m).abs() < 0.03, "mean {}", sum / m);
        assert!(
            ((sq / m).sqrt() - 1.5).abs() < 0.03,
            "σ {}",
            (sq / m).sqrt()
        );
        let mut again = SensorChannel::new(1.5, 0.0);
        again.push(0.0, &[0.0; 4]);
        again.deliver(0.0);
        let mut first = SensorChannel::new(1.5, 0.0);
        first.push(0.0, &[0.0; 4]);
        first.deliver(0.0);
        assert_eq!(again.held_n, first.held_n);
    }
}
