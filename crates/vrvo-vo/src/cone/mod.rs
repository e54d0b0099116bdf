//! Truncated RVO cones (Eq. 2 of the V-RVO paper), the speed rule that turns a cell boundary point
//! into a commanded velocity (Eq. 9), and the exact blocked parameter intervals of a cell edge.

use glam::DVec2;
use smallvec::SmallVec;

use crate::error::{finite_vec, non_negative, positive, VoError};
use crate::vecmath::det;

mod edge;
mod sectors;
mod speed;

pub use sectors::{
    blocked_sectors_union, diamond_angle, diamond_direction, merge_intervals, wrap_diamond,
};
pub use speed::SpeedRule;

/// A sorted list of disjoint closed parameter intervals `[t0, t1]` within `[0, 1]`.
///
/// Inline storage for four intervals; a buffer that once held more keeps its heap capacity, so a
/// reused buffer does not allocate in the steady state.
pub type IntervalBuf = SmallVec<[(f64, f64); 4]>;

/// Breakpoints of one piece of an edge: at most 2 end points + 8 crossings + 1 closest approach.
type Breakpoints = SmallVec<[f64; 16]>;

/// The geometry of the cone in relative-velocity space.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Shape {
    /// `|p| > R`: the truncated cone `W ∩ (H ∪ D)` with the wedge `W` tangent to `D(p, R)`, the
    /// half-plane `H = { w : axis·w >= chord }` beyond the chord through the tangent points of the
    /// cut-off disc, and the cut-off disc `D = D(p/tau, R/tau)`.
    Truncated {
        /// `p / |p|`.
        axis: DVec2,
        /// Outward unit normal of the left leg (`W` has `left_normal·w <= 0`).
        left_normal: DVec2,
        /// Outward unit normal of the right leg (`W` has `right_normal·w <= 0`).
        right_normal: DVec2,
        /// `(|p|² - R²) / (tau |p|)` (m/s).
        chord: f64,
        /// `p / tau` (m/s).
        center: DVec2,
        /// `R / tau` (m/s).
        radius: f64,
        /// `(|p| - R) / tau` (m/s): how far along the axis the cone starts.
        near: f64,
    },
    /// `|p| <= R`: the discs already overlap. Blocked: `p·w > 0` (open half-plane).
    Overlapping {
        /// `p` (m).
        normal: DVec2,
    },
}

/// The truncated RVO cone of one neighbour (Eq. 2 of the paper):
/// `{ w : exists t in [0, tau] with t w in D(p_ji, R_ij) }`, the cone from the origin tangent to the
/// disc `D(p_ji, R_ij)`, cut off by the disc `D(p_ji / tau, R_ij / tau)`. The set is closed and convex.
///
/// A candidate velocity `v` (m/s) of agent `i` is tested through the relative velocity
/// `w = 2 v - v_i - v_j` for a neighbour that also avoids ([`RvoCone::reciprocal`], Van den Berg
/// 2008), and `w = v - v_j` for a non-reactive moving obstacle ([`RvoCone::non_reactive`]).
///
/// **Overlapping discs.** When `|p_ji| <= R_ij`, Eq. 2 holds for every `w` (take `t = 0`), which
/// would block every velocity. This crate blocks instead exactly the relative velocities that
/// approach the neighbour, `w · p_ji > 0`, and permits every velocity that keeps the distance or
/// increases it (an open half-plane; nothing is blocked when the centres coincide).
///
/// ```
/// use glam::DVec2;
/// use vrvo_vo::RvoCone;
/// // A neighbour 2 m ahead on +x, combined radius 0.5 m, horizon 2 s, both at rest.
/// let cone = RvoCone::reciprocal(DVec2::new(2.0, 0.0), 0.5, 2.0, DVec2::ZERO, DVec2::ZERO)?;
/// assert!(cone.contains(DVec2::new(1.0, 0.0)));   // w = (2, 0): head-on
/// assert!(!cone.contains(DVec2::new(0.0, 1.0)));  // sideways
/// assert!(!cone.contains(DVec2::new(0.3, 0.0)));  // too slow to arrive within 2 s
/// # Ok::<(), vrvo_vo::VoError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RvoCone {
    rel_pos: DVec2,
    combined_radius: f64,
    tau: f64,
    /// `w = scale v - offset`.
    scale: f64,
    offset: DVec2,
    shape: Shape,
}

impl RvoCone {
    /// The reciprocal cone of a neighbour that also avoids: `w = 2 v - v_i - v_j`.
    ///
    /// `rel_pos = p_j - p_i` (m), `combined_radius = R_i + R_j` (m, >= 0), `tau` the time horizon
    /// (s, > 0), `v_i` and `v_j` the current velocities (m/s). All finite.
    #[inline]
    pub fn reciprocal(
        rel_pos: DVec2,
        combined_radius: f64,
        tau: f64,
        v_i: DVec2,
        v_j: DVec2,
    ) -> Result<Self, VoError> {
        finite_vec("v_i", v_i)?;
        finite_vec("v_j", v_j)?;
        Self::build(rel_pos, combined_radius, tau, 2.0, v_i + v_j)
    }

    /// [`RvoCone::reciprocal`] for inputs the caller has already checked, once for all its cones
    /// (every vector finite, `combined_radius >= 0`, `tau > 0` and finite): the same cone, without
    /// the checks. Input that breaks those gives a cone of NaNs or infinities whose answers mean
    /// nothing; it never panics.
    ///
    /// ```
    /// use glam::DVec2;
    /// use vrvo_vo::RvoCone;
    /// let (p, v_i, v_j) = (DVec2::new(2.0, 0.5), DVec2::new(0.3, 0.0), DVec2::ZERO);
    /// let checked = RvoCone::reciprocal(p, 0.5, 2.0, v_i, v_j)?;
    /// assert_eq!(RvoCone::reciprocal_prechecked(p, 0.5, 2.0, v_i, v_j), checked);
    /// # Ok::<(), vrvo_vo::VoError>(())
    /// ```
    #[inline]
    pub fn reciprocal_prechecked(
        rel_pos: DVec2,
        combined_radius: f64,
        tau: f64,
        v_i: DVec2,
        v_j: DVec2,
    ) -> Self {
        Self::from_checked(rel_pos, combined_radius, tau, 2.0, v_i + v_j)
    }

    /// The plain velocity obstacle of a non-reactive moving obstacle: `w = v - v_j`.
    ///
    /// `rel_pos = p_j - p_i` (m), `combined_radius` (m, >= 0), `tau` (s, > 0), `v_j` the obstacle's
    /// velocity (m/s). All finite.
    pub fn non_reactive(
        rel_pos: DVec2,
        combined_radius: f64,
        tau: f64,
        v_j: DVec2,
    ) -> Result<Self, VoError> {
        finite_vec("v_j", v_j)?;
        Self::build(rel_pos, combined_radius, tau, 1.0, v_j)
    }

    #[inline]
    fn build(
        rel_pos: DVec2,
        combined_radius: f64,
        tau: f64,
        scale: f64,
        offset: DVec2,
    ) -> Result<Self, VoError> {
        finite_vec("rel_pos", rel_pos)?;
        non_negative("combined_radius", combined_radius)?;
        positive("tau", tau)?;
        Ok(Self::from_checked(
            rel_pos,
            combined_radius,
            tau,
            scale,
            offset,
        ))
    }

    /// The cone of checked inputs (see [`RvoCone::build`]).
    #[inline]
    fn from_checked(
        rel_pos: DVec2,
        combined_radius: f64,
        tau: f64,
        scale: f64,
        offset: DVec2,
    ) -> Self {
        let dist_sq = rel_pos.length_squared();
        let r_sq = combined_radius * combined_radius;
        let shape = if dist_sq <= r_sq {
            Shape::Overlapping { normal: rel_pos }
        } else {
            let dist = dist_sq.sqrt();
            let leg = (dist_sq - r_sq).sqrt();
            let (p, r) = (rel_pos, combined_radius);
            // The legs rotated by +-alpha from p, sin(alpha) = R/|p|, as RVO2 writes them.
            let left = DVec2::new(p.x * leg - p.y * r, p.x * r + p.y * leg) / dist_sq;
            let right = DVec2::new(p.x * leg + p.y * r, -p.x * r + p.y * leg) / dist_sq;
            Shape::Truncated {
                axis: rel_pos / dist,
                left_normal: DVec2::new(-left.y, left.x),
                right_normal: DVec2::new(right.y, -right.x),
                chord: (dist_sq - r_sq) / (tau * dist),
                center: rel_pos / tau,
                radius: combined_radius / tau,
                near: (dist - combined_radius) / tau,
            }
        };
        Self {
            rel_pos,
            combined_radius,
            tau,
            scale,
            offset,
            shape,
        }
    }

    /// The relative position `p_j - p_i` (m).
    pub fn rel_pos(&self) -> DVec2 {
        self.rel_pos
    }

    /// The combined radius `R_i + R_j` (m).
    pub fn combined_radius(&self) -> f64 {
        self.combined_radius
    }

    /// The time horizon (s).
    pub fn tau(&self) -> f64 {
        self.tau
    }

    /// Whether the discs already overlap (`|p_ji| <= R_ij`); see the type's docs for what is blocked then.
    pub fn is_overlapping(&self) -> bool {
        matches!(self.shape, Shape::Overlapping { .. })
    }

    /// The relative velocity `w` (m/s) that a candidate velocity `v` (m/s) of agent `i` is tested with.
    pub fn relative_velocity(&self, v: DVec2) -> DVec2 {
        self.scale * v - self.offset
    }

    /// Whether the relative velocity `w` (m/s) lies in the closed truncated cone (or, for overlapping
    /// discs, approaches the neighbour).
    pub fn contains_relative(&self, w: DVec2) -> bool {
        match self.shape {
            Shape::Truncated {
                axis,
                left_normal,
                right_normal,
                chord,
                center,
                radius,
                ..
            } => {
                left_normal.dot(w) <= 0.0
                    && right_normal.dot(w) <= 0.0
                    && (axis.dot(w) >= chord || (w - center).length_squared() <= radius * radius)
            }
            Shape::Overlapping { normal } => normal.dot(w) > 0.0,
        }
    }

    /// Whether the candidate velocity `v` (m/s) of agent `i` is blocked by this cone.
    pub fn contains(&self, v: DVec2) -> bool {
        self.contains_relative(self.relative_velocity(v))
    }
}

#[cfg(test)]
mod diamond_tests {
    use super::*;

    #[test]
    fn diamond_angle_inverts_and_orders_like_the_angle() {
        let mut last = -1.0;
        for k in 0..3600 {
            let a = (k as f64 / 10.0).to_radians();
            let v = DVec2::new(a.cos(), a.sin()) * 3.7;
            let d = diamond_angle(v);
            assert!(d > last && (0.0..4.0).contains(&d), "{a}: {d} after {last}");
            last = d;
            let u = diamond_direction(d);
            assert!((u.x.abs() + u.y.abs() - 1.0).abs() < 1e-12);
            assert!(
                u.perp_dot(v).abs() < 1e-9 && u.dot(v) > 0.0,
                "same direction at {a}"
            );
        }
        assert_eq!(diamond_angle(DVec2::ZERO), 0.0);
        assert_eq!(diamond_direction(4.5), diamond_direction(0.5));
    }
}
