//! The speed rule of the V-RVO controller (Eq. 9 of the paper, and a faster variant).

use glam::DVec2;

use crate::error::{non_negative, positive, VoError};

/// The speed rule of the V-RVO controller: maps the offset `d = p - p_i` (m) of a cell boundary
/// point `p` from the agent's position `p_i` to the commanded velocity (m/s).
///
/// `speed(|d|) = max_speed` if `|d| > saturation_distance`, else `min(max_speed, gain |d|)`; the
/// direction is `d / |d|` (zero velocity at `d = 0`).
///
/// ```
/// use glam::DVec2;
/// use vrvo_vo::SpeedRule;
/// // Eq. 9 of the paper: full speed beyond 1 m, speed = distance (in m/s per m) within 1 m.
/// let paper = SpeedRule::paper(2.0)?;
/// assert_eq!(paper.velocity(DVec2::new(0.5, 0.0)), DVec2::new(0.5, 0.0));
/// assert_eq!(paper.velocity(DVec2::new(3.0, 0.0)), DVec2::new(2.0, 0.0));
/// // The faster rule: reach the point within one step of 0.1 s, capped at 2 m/s.
/// let fast = SpeedRule::fast(2.0, 0.1)?;
/// assert!((fast.velocity(DVec2::new(0.05, 0.0)) - DVec2::new(0.5, 0.0)).length() < 1e-12);
/// # Ok::<(), vrvo_vo::VoError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedRule {
    max_speed: f64,
    gain: f64,
    saturation_distance: f64,
}

impl SpeedRule {
    /// A rule with maximum speed `max_speed` (m/s, finite, >= 0), proportional gain `gain` (1/s,
    /// finite, > 0) and saturation distance `saturation_distance` (m, > 0, may be `f64::INFINITY`).
    pub fn new(max_speed: f64, gain: f64, saturation_distance: f64) -> Result<Self, VoError> {
        non_negative("max_speed", max_speed)?;
        positive("gain", gain)?;
        if saturation_distance.is_nan() || saturation_distance <= 0.0 {
            return Err(VoError::NotPositive {
                name: "saturation_distance",
                value: saturation_distance,
            });
        }
        Ok(Self {
            max_speed,
            gain,
            saturation_distance,
        })
    }

    /// The paper's rule (Eq. 9): gain 1 /s and saturation distance 1 m, so the agent moves at
    /// `max_speed` towards points farther than 1 m and at `|d|` m/s (capped at `max_speed`) otherwise.
    pub fn paper(max_speed: f64) -> Result<Self, VoError> {
        Self::new(max_speed, 1.0, 1.0)
    }

    /// The faster rule `speed = min(max_speed, |d| / dt)`: gain `1/dt` (dt in s, > 0) and no
    /// saturation distance. It reaches a point closer than `max_speed dt` in one step of `dt`.
    pub fn fast(max_speed: f64, dt: f64) -> Result<Self, VoError> {
        positive("dt", dt)?;
        Self::new(max_speed, 1.0 / dt, f64::INFINITY)
    }

    /// The maximum speed (m/s).
    pub fn max_speed(&self) -> f64 {
        self.max_speed
    }

    /// The proportional gain (1/s).
    pub fn gain(&self) -> f64 {
        self.gain
    }

    /// The saturation distance (m); `f64::INFINITY` when there is none.
    pub fn saturation_distance(&self) -> f64 {
        self.saturation_distance
    }

    /// The distance (m) up to which the speed is `gain |d|` (linear); beyond it the speed is
    /// `max_speed`. It is `min(saturation_distance, max_speed / gain)`.
    pub fn linear_radius(&self) -> f64 {
        (self.max_speed / self.gain).min(self.saturation_distance)
    }

    /// The commanded speed (m/s) towards a point at `distance` (m).
    pub fn speed(&self, distance: f64) -> f64 {
        if distance > self.saturation_distance {
            self.max_speed
        } else {
            self.max_speed.min(self.gain * distance)
        }
    }

    /// The commanded velocity (m/s) towards the offset `d` (m): `speed(|d|) d / |d|`, zero at `d = 0`.
    pub fn velocity(&self, d: DVec2) -> DVec2 {
        let len = d.length();
        if len > 0.0 {
            d * (self.speed(len) / len)
        } else {
            DVec2::ZERO
        }
    }
}
