//! Deterministic network faults in a receive path: loss, delay and jitter, drawn from a seeded
//! generator, so a test or a `vrvo fleet --seed N` run can be repeated.

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Which faults a receive path injects. Delays are in ticks (planning steps).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Faults {
    /// Probability that a received message is dropped, in `[0, 1]`.
    pub loss: f64,
    /// Every kept message is delivered this many ticks after it arrived.
    pub delay: u64,
    /// Plus a number of ticks drawn uniformly from `0..=jitter`, so messages can be reordered.
    pub jitter: u64,
    /// Seed of the draws.
    pub seed: u64,
}

impl Faults {
    /// No faults.
    pub fn none() -> Self {
        Self::default()
    }

    /// Checks the loss probability.
    pub fn validate(&self) -> Result<(), FaultError> {
        if !(0.0..=1.0).contains(&self.loss) {
            return Err(FaultError::Loss(self.loss));
        }
        Ok(())
    }

    /// Whether it injects anything.
    pub fn is_none(&self) -> bool {
        self.loss == 0.0 && self.delay == 0 && self.jitter == 0
    }
}

/// An invalid fault setting.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FaultError {
    /// The loss is not a probability.
    #[error("loss {0} is not a probability in [0, 1]")]
    Loss(f64),
}

/// At most this many messages are held in a receive path's delay: a flood beyond it is dropped
/// (and counted), so no sender can grow a receiver's memory without bound.
pub const MAX_HELD: usize = 1 << 16;

/// A receive path with [`Faults`]: messages are [offered](FaultInjector::offer) as they arrive at
/// some tick and [delivered](FaultInjector::deliver) at the tick their delay ends, in order of
/// that tick and then of arrival. Dropped messages are counted.
#[derive(Debug, Clone)]
pub struct FaultInjector<T> {
    faults: Faults,
    rng: ChaCha8Rng,
    held: Vec<(u64, u64, T)>,
    arrivals: u64,
    dropped: u64,
}

impl<T> FaultInjector<T> {
    /// A receive path with `faults` (checked).
    pub fn new(faults: Faults) -> Result<Self, FaultError> {
        faults.validate()?;
        Ok(Self {
            faults,
            rng: ChaCha8Rng::seed_from_u64(faults.seed),
            held: Vec::new(),
            arrivals: 0,
            dropped: 0,
        })
    }

    /// A message arrived during `tick`: dropped, or held until its delay ends (dropped too when
    /// [`MAX_HELD`] are held).
    pub fn offer(&mut self, tick: u64, message: T) {
        self.arrivals += 1;
        if self.faults.loss > 0.0 && unit_draw(&mut self.rng) < self.faults.loss {
            self.dropped += 1;
            return;
        }
        if self.held.len() >= MAX_HELD {
            self.dropped += 1;
            return;
        }
        let jitter = if self.faults.jitter > 0 {
            draw_up_to(&mut self.rng, self.faults.jitter)
        } else {
            0
        };
        let due = tick
            .saturating_add(self.faults.delay)
            .saturating_add(jitter);
        self.held.push((due, self.arrivals, message));
    }

    /// Passes every held message due by `tick` to `f`, earliest due first, then in order of
    /// arrival.
    pub fn deliver(&mut self, tick: u64, mut f: impl FnMut(T)) {
        if self.held.iter().all(|h| h.0 > tick) {
            return;
        }
        self.held.sort_by_key(|h| (h.0, h.1));
        let due = self.held.partition_point(|h| h.0 <= tick);
        for (_, _, m) in self.held.drain(..due) {
            f(m);
        }
    }

    /// Messages dropped so far.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    /// Messages offered so far.
    pub fn offered(&self) -> u64 {
        self.arrivals
    }

    /// Messages held, not yet delivered.
    pub fn held(&self) -> usize {
        self.held.len()
    }
}

/// A draw in `[0, 1)` with 53 random bits: `rand`'s `random::<f64>()`, the same value from the
/// same generator, without depending on `rand` (a robot's build has only `rand_core`).
fn unit_draw(rng: &mut impl RngCore) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A draw in `0..=high`: `rand`'s `random_range(0..=high)` for `u64` (a widening multiply, with
/// one more draw when the first may be biased), the same value from the same generator.
fn draw_up_to(rng: &mut impl RngCore, high: u64) -> u64 {
    let range = high.wrapping_add(1);
    if range == 0 {
        return rng.next_u64();
    }
    let wide = u128::from(rng.next_u64()) * u128::from(range);
    let (mut result, low) = ((wide >> 64) as u64, wide as u64);
    if low > range.wrapping_neg() {
        let next = ((u128::from(rng.next_u64()) * u128::from(range)) >> 64) as u64;
        result += u64::from(low.checked_add(next).is_none());
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    fn delivered(inj: &mut FaultInjector<u32>, tick: u64) -> Vec<u32> {
        let mut out = Vec::new();
        inj.deliver(tick, |m| out.push(m));
        out
    }

    #[test]
    fn the_draws_are_rands_draws_from_the_same_generator() {
        use rand::Rng;
        for seed in 0..200u64 {
            let (mut ours, mut theirs) = (
                ChaCha8Rng::seed_from_u64(seed),
                ChaCha8Rng::seed_from_u64(seed),
            );
            for k in 0..50u64 {
                assert_eq!(unit_draw(&mut ours), theirs.random::<f64>());
                // Small ranges, one that needs the second draw often, and the full range.
                for high in [k, 2, u64::MAX / 3 + k, u64::MAX] {
                    assert_eq!(draw_up_to(&mut ours, high), theirs.random_range(0..=high));
                }
            }
        }
    }

    #[test]
    fn without_faults_messages_pass_at_once_in_order() {
        let mut inj = FaultInjector::new(Faults::none()).unwrap();
        inj.offer(3, 1);
        inj.offer(3, 2);
        assert_eq!(delivered(&mut inj, 3), [1, 2]);
        assert_eq!(inj.dropped(), 0);
    }

    #[test]
    fn a_delay_of_one_step_delivers_at_the_next_tick() {
        let faults = Faults {
            delay: 1,
            ..Faults::none()
        };
        let mut inj = FaultInjector::new(faults).unwrap();
        inj.offer(5, 7);
        assert!(delivered(&mut inj, 5).is_empty());
        assert_eq!(delivered(&mut inj, 6), [7]);
    }

    #[test]
    fn the_same_seed_drops_the_same_messages() {
        let faults = Faults {
            loss: 0.2,
            seed: 42,
            ..Faults::none()
        };
        let run = || {
            let mut inj = FaultInjector::new(faults).unwrap();
            (0..1000)
                .flat_map(|k| {
                    inj.offer(k, k as u32);
                    delivered(&mut inj, k)
                })
                .collect::<Vec<_>>()
        };
        let (a, b) = (run(), run());
        assert_eq!(a, b);
        // 20 % of 1,000: within 4.5 standard deviations (sd = 12.6).
        let lost = 1000 - a.len();
        assert!((143..=257).contains(&lost), "{lost} lost");
    }

    #[test]
    fn jitter_reorders_messages() {
        let faults = Faults {
            jitter: 3,
            seed: 1,
            ..Faults::none()
        };
        let mut inj = FaultInjector::new(faults).unwrap();
        let mut out = Vec::new();
        for k in 0..50u64 {
            inj.offer(k, k as u32);
            inj.deliver(k, |m| out.push(m));
        }
        inj.deliver(100, |m| out.push(m));
        assert_eq!(out.len(), 50);
        assert!(
            out.windows(2).any(|w| w[0] > w[1]),
            "no reordering: {out:?}"
        );
    }

    #[test]
    fn a_loss_outside_zero_to_one_is_refused() {
        let faults = Faults {
            loss: 1.5,
            ..Faults::none()
        };
        assert_eq!(
            FaultInjector::<u32>::new(faults).unwrap_err().to_string(),
            "loss 1.5 is not a probability in [0, 1]"
        );
    }
}
