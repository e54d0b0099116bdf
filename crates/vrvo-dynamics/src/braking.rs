//! Braking, and the braking-aware plan of the paper (Eqs. 5–7, 10).

use crate::model::clamp_length;
use crate::{ConvexRegion, DoubleIntegrator, KinematicState, Limits, StepMotion, EPSILON};
use glam::DVec2;

/// Distance travelled when braking from `speed` (m/s) at `max_accel` (m/s²): `speed² / (2 a)` (m).
pub fn stopping_distance(speed: f64, max_accel: f64) -> f64 {
    speed * speed / (2.0 * max_accel)
}

/// Where an agent in `state` stops when it brakes at `max_accel` now:
/// `p + v |v| / (2 a)` (m). Braking is straight, against the velocity.
pub fn stopping_point(state: &KinematicState, max_accel: f64) -> DVec2 {
    state.position + state.velocity * state.velocity.length() / (2.0 * max_accel)
}

/// Eq. 7 on one axis: the velocity `v_int` (m/s) to reach after `horizon` seconds of constant
/// acceleration from `v`, such that braking at `max_accel` from there stops after a total
/// displacement `s` (m).
///
/// With `s_int = (v + v_int) t_h / 2` and `s_stop = v_int² / (2 a)`, `s = s_int + s_stop` gives
/// `v_int² + a t_h v_int + a t_h v - 2 a s = 0` (the paper omits "= 0"). For `s >= 0` the root
/// taken is the non-negative one; for `s < 0` the axis is mirrored. `None` when there is no such
/// root: the agent is too fast to stop within `s` without reversing, and should brake.
pub fn intermediate_velocity(s: f64, v: f64, max_accel: f64, horizon: f64) -> Option<f64> {
    if s < 0.0 {
        return intermediate_velocity(-s, -v, max_accel, horizon).map(|x| -x);
    }
    let at = max_accel * horizon;
    let disc = at * at - 4.0 * (at * v - 2.0 * max_accel * s);
    if disc < 0.0 {
        return None;
    }
    let root = 0.5 * (disc.sqrt() - at);
    if root < -EPSILON {
        None
    } else {
        Some(root.max(0.0))
    }
}

/// A braking-aware plan: accelerate with `accel` for `horizon` seconds to reach `p_int` with
/// velocity `v_int`, then brake at `max_accel` to stop at `stop`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrakingPlan {
    /// Constant acceleration of the first phase (m/s²), `|accel| <= max_accel` (Eq. 10).
    pub accel: DVec2,
    /// Length of the first phase, `t_h` (s).
    pub horizon: f64,
    /// Position at the end of the first phase (m): `p_slow` of Algorithm 1.
    pub p_int: DVec2,
    /// Velocity at the end of the first phase (m/s): `v_slow` of Algorithm 1.
    pub v_int: DVec2,
    /// Where braking at `max_accel` from `p_int` stops (m).
    pub stop: DVec2,
}

impl BrakingPlan {
    /// The first phase as a motion.
    pub fn first_phase(&self, state: &KinematicState) -> StepMotion {
        StepMotion::ConstantAcceleration {
            start: state.position,
            velocity: state.velocity,
            accel: self.accel,
            duration: self.horizon,
        }
    }

    /// The rollout check of the paper: every position of the first phase and of the braking that
    /// follows lies in `cell` (up to `tolerance` m). Exact: the first phase is checked with
    /// [`StepMotion::stays_in`], and the braking path is the straight segment `[p_int, stop]`,
    /// inside the convex cell when both ends are.
    pub fn stays_in<R: ConvexRegion + ?Sized>(
        &self,
        state: &KinematicState,
        cell: &R,
        tolerance: f64,
    ) -> bool {
        cell.contains_motion(&self.first_phase(state), tolerance)
            && cell.contains_point(self.stop, tolerance)
    }
}

/// The axes Eq. 7 is solved on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PlanAxes {
    /// The paper's reading: the world's x and y axes, each solved on its own.
    World,
    /// The displacement's own frame: Eq. 7 along `target - p`, and the velocity across it brought to
    /// zero over `t_h`. Unlike the world axes, it does not depend on how the world is rotated, and
    /// an agent at rest heads straight for the target and stops on it; a lateral velocity makes it
    /// drift by up to `v⊥ t_h / 2`, which the rollout check sees.
    Displacement,
}

/// Plans, per axis with Eq. 7, to stop at `target` (m) from `state` with first phase `horizon` (s),
/// on the world axes (the paper's reading; see [`plan_stop_in`] for the other frame).
///
/// `v_int` is clamped to `max_speed` and the acceleration `(v_int - v) / t_h` (Eq. 10) to
/// `max_accel`; `v_int`, `p_int` and `stop` are then recomputed from the clamped acceleration, so
/// they describe what the agent will really do. Eq. 7 assumes braking at `max_accel` on each axis;
/// the agent brakes with `|u| <= max_accel` along its velocity, so `stop` can differ from `target`:
/// always check the plan against the cell ([`BrakingPlan::stays_in`]). `None` when an axis has no
/// root (see [`intermediate_velocity`]) or the inputs are not finite.
pub fn plan_stop_at(
    state: &KinematicState,
    target: DVec2,
    limits: &Limits,
    horizon: f64,
) -> Option<BrakingPlan> {
    plan_stop_in(state, target, limits, horizon, PlanAxes::World)
}

/// [`plan_stop_at`] with Eq. 7 solved on the given axes.
pub fn plan_stop_in(
    state: &KinematicState,
    target: DVec2,
    limits: &Limits,
    horizon: f64,
    axes: PlanAxes,
) -> Option<BrakingPlan> {
    if !(horizon.is_finite() && horizon > 0.0 && target.is_finite()) {
        return None;
    }
    let s = target - state.position;
    let a = limits.max_accel;
    let v_int = clamp_length(
        match axes {
            PlanAxes::World => DVec2::new(
                intermediate_velocity(s.x, state.velocity.x, a, horizon)?,
                intermediate_velocity(s.y, state.velocity.y, a, horizon)?,
            ),
            PlanAxes::Displacement => {
                let dist = s.length();
                if dist == 0.0 {
                    DVec2::ZERO
                } else {
                    let e = s / dist;
                    e * intermediate_velocity(dist, state.velocity.dot(e), a, horizon)?
                }
            }
        },
        limits.max_speed,
    );
    let accel = clamp_length((v_int - state.velocity) / horizon, a);
    let v_int = state.velocity + accel * horizon;
    let p_int = state.position + 0.5 * (state.velocity + v_int) * horizon;
    let stop = stopping_point(&KinematicState::new(p_int, v_int), a);
    Some(BrakingPlan {
        accel,
        horizon,
        p_int,
        v_int,
        stop,
    })
}

/// Factors applied to the nominal `t_h`, in order, when a plan leaves the cell.
///
/// The rule (the paper only says "`t_h` can be varied"): try `t_h`, then half of it (harder, shorter
/// manoeuvre), twice it (gentler), a quarter and four times; each at least one step `dt`. The first
/// plan that passes the rollout check is used; if none does, the agent brakes.
pub const HORIZON_SCHEDULE: [f64; 5] = [1.0, 0.5, 2.0, 0.25, 4.0];

/// [`plan_stop_at`] with the rollout check and the `t_h` schedule of [`HORIZON_SCHEDULE`]: for
/// each `t_h` of the schedule, the world axes (the paper's reading) and then the displacement's
/// frame ([`PlanAxes`]); the first plan that stays in the cell is returned.
pub fn plan_with_rollout<R: ConvexRegion + ?Sized>(
    state: &KinematicState,
    target: DVec2,
    limits: &Limits,
    horizon: f64,
    dt: f64,
    cell: &R,
    tolerance: f64,
) -> Option<BrakingPlan> {
    HORIZON_SCHEDULE.iter().find_map(|f| {
        let h = (horizon * f).max(dt);
        [PlanAxes::World, PlanAxes::Displacement]
            .into_iter()
            .find_map(|axes| {
                let plan = plan_stop_in(state, target, limits, h, axes)?;
                plan.stays_in(state, cell, tolerance).then_some(plan)
            })
    })
}

/// One step of `accel` (clamped as [`DoubleIntegrator`] does) for `dt` seconds, and the point where
/// braking at `max_accel` from the end of that step stops (m).
pub fn step_then_brake(
    state: &KinematicState,
    accel: DVec2,
    limits: &Limits,
    dt: f64,
) -> (StepMotion, DVec2) {
    let motion = StepMotion::ConstantAcceleration {
        start: state.position,
        velocity: state.velocity,
        accel: DoubleIntegrator::applied_accel(state.velocity, accel, limits, dt),
        duration: dt,
    };
    let stop = stopping_point(&motion.end_state(), limits.max_accel);
    (motion, stop)
}

/// Whether one step of `accel` and then braking keeps the agent in `cell`: the step's arc, and the
/// straight braking segment from the state at the end of the step (see [`step_then_brake`]). This
/// is the per-step condition of recursive feasibility for the braking-segment cells.
pub fn step_then_brake_stays_in<R: ConvexRegion + ?Sized>(
    state: &KinematicState,
    accel: DVec2,
    limits: &Limits,
    dt: f64,
    cell: &R,
    tolerance: f64,
) -> bool {
    let (motion, stop) = step_then_brake(state, accel, limits, dt);
    cell.contains_motion(&motion, tolerance) && cell.contains_point(stop, tolerance)
}

/// Directions of the sampled accelerations of [`track_velocity`].
pub const TRACK_DIRECTIONS: usize = 16;

/// Magnitudes of the sampled accelerations of [`track_velocity`], as fractions of `max_accel`.
pub const TRACK_MAGNITUDES: [f64; 3] = [1.0 / 3.0, 2.0 / 3.0, 1.0];

/// The acceleration (m/s²) that brings the velocity nearest `desired` (m/s) after one step of
/// `dt` (s) among those whose step and the braking after it stay in `region`
/// ([`step_then_brake_stays_in`], exact, no tolerance), or `None` when none does.
///
/// The candidates: the acceleration that reaches `desired` in one step, clamped to `max_accel`
/// (tried first, and taken whenever it passes); then [`TRACK_DIRECTIONS`] directions at each of the
/// [`TRACK_MAGNITUDES`] of `max_accel` (the first at angle 0, then counter-clockwise), and zero.
/// "Nearest" is the distance between the velocity after the step and `desired`; ties keep the
/// earlier candidate. Every candidate is clamped as [`DoubleIntegrator`] applies it (`|u| <=
/// max_accel`, end speed at most `max_speed`), so the check sees the motion the agent will make.
///
/// This is a dynamic-window choice (a fixed window of sampled accelerations scored by a desired
/// velocity): whatever is chosen keeps the agent's braking path in the region, which is what
/// passive safety needs; the desired velocity only decides how fast it gets where it goes.
///
/// ```
/// use vrvo_dynamics::{track_velocity, KinematicState, Limits};
/// use vrvo_geometry::{Aabb, ConvexPolygon, DVec2};
///
/// let limits = Limits::new(2.0, 1.0)?;
/// let cell = ConvexPolygon::from_aabb(&Aabb::new(DVec2::new(-1.0, -1.0), DVec2::new(1.0, 1.0))?);
/// // At rest in the middle: full acceleration towards the desired velocity.
/// let rest = KinematicState::new(DVec2::ZERO, DVec2::ZERO);
/// let u = track_velocity(&rest, DVec2::new(2.0, 0.0), &limits, 0.1, &cell).unwrap();
/// assert!((u - DVec2::new(1.0, 0.0)).length() < 1e-12);
/// // 1.2 m/s towards the wall 0.9 m ahead, asked for 2 m/s: full acceleration would leave it
/// // unable to stop before the wall, so it takes the most that still lets it (a third of a_max).
/// let fast = KinematicState::new(DVec2::new(0.1, 0.0), DVec2::new(1.2, 0.0));
/// let u = track_velocity(&fast, DVec2::new(2.0, 0.0), &limits, 0.1, &cell).unwrap();
/// assert!((u - DVec2::new(1.0 / 3.0, 0.0)).length() < 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn track_velocity<R: ConvexRegion + ?Sized>(
    state: &KinematicState,
    desired: DVec2,
    limits: &Limits,
    dt: f64,
    region: &R,
) -> Option<DVec2> {
    let v = state.velocity;
    let passes = |u: DVec2| step_then_brake_stays_in(state, u, limits, dt, region, 0.0);
    let exact = DoubleIntegrator::applied_accel(v, (desired - v) / dt, limits, dt);
    if passes(exact) {
        return Some(exact);
    }
    let ring = TRACK_MAGNITUDES.iter().flat_map(|&m| {
        (0..TRACK_DIRECTIONS).map(move |k| {
            let angle = k as f64 * std::f64::consts::TAU / TRACK_DIRECTIONS as f64;
            DVec2::from_angle(angle) * (m * limits.max_accel)
        })
    });
    let mut best: Option<(f64, DVec2)> = None;
    for u in ring.chain(std::iter::once(DVec2::ZERO)) {
        let u = DoubleIntegrator::applied_accel(v, u, limits, dt);
        let miss = (v + u * dt - desired).length_squared();
        if best.is_none_or(|(m, _)| miss < m) && passes(u) {
            best = Some((miss, u));
        }
    }
    best.map(|(_, u)| u)
}

#[cfg(test)]
mod tests {
    use super::*;
    use vrvo_geometry::{Aabb, ConvexPolygon};

    fn limits() -> Limits {
        Limits::new(2.0, 1.0).unwrap()
    }

    #[test]
    fn stopping_distance_and_point_by_hand() {
        assert!((stopping_distance(2.0, 1.0) - 2.0).abs() < 1e-15);
        let s = KinematicState::new(DVec2::new(1.0, 1.0), DVec2::new(0.0, -1.0));
        assert!(stopping_point(&s, 2.0).distance(DVec2::new(1.0, 0.75)) < 1e-15);
    }

    #[test]
    fn eq7_from_rest_by_hand() {
        // v = 0, a = 1, t_h = 1, s = 1.5: v² + v − 3 = 0, v = (−1 + √13)/2.
        let v = intermediate_velocity(1.5, 0.0, 1.0, 1.0).unwrap();
        assert!((v - (13f64.sqrt() - 1.0) / 2.0).abs() < 1e-15);
        // And it satisfies s = (v0 + v) t_h / 2 + v² / (2a).
        assert!((0.5 * v + 0.5 * v * v - 1.5).abs() < 1e-14);
    }

    #[test]
    fn eq7_negative_displacement_mirrors_the_axis() {
        let a = intermediate_velocity(1.5, 0.3, 1.0, 1.0).unwrap();
        let b = intermediate_velocity(-1.5, -0.3, 1.0, 1.0).unwrap();
        assert_eq!(a, -b);
        assert!(b < 0.0);
    }

    #[test]
    fn eq7_has_no_root_when_too_fast_to_stop() {
        // Moving at 2 m/s towards a point 0.5 m ahead: even braking from now stops after 2 m.
        assert_eq!(intermediate_velocity(0.5, 2.0, 1.0, 1.0), None);
        // Zero displacement from rest: stay at rest.
        assert_eq!(intermediate_velocity(0.0, 0.0, 1.0, 1.0), Some(0.0));
    }

    #[test]
    fn plan_along_an_axis_stops_exactly_at_the_target() {
        let s = KinematicState::new(DVec2::ZERO, DVec2::new(0.2, 0.0));
        let plan = plan_stop_at(&s, DVec2::new(1.0, 0.0), &limits(), 1.0).unwrap();
        assert!(plan.accel.length() <= 1.0 + 1e-15);
        assert!(plan.stop.distance(DVec2::new(1.0, 0.0)) < 1e-12);
    }

    #[test]
    fn from_rest_the_displacement_frame_stops_on_a_diagonal_target() {
        let s = KinematicState::new(DVec2::ZERO, DVec2::ZERO);
        let target = DVec2::new(0.3, 0.4);
        let along = plan_stop_in(&s, target, &limits(), 1.0, PlanAxes::Displacement).unwrap();
        assert!(along.stop.distance(target) < 1e-12);
        // On the world axes, per-axis braking assumptions overshoot the diagonal target.
        let world = plan_stop_in(&s, target, &limits(), 1.0, PlanAxes::World).unwrap();
        assert!(world.stop.length() > 0.5 + 0.05, "{:?}", world.stop);
        // Rotating the world rotates the displacement-frame plan with it.
        let r = DVec2::from_angle(0.7);
        let rotated =
            plan_stop_in(&s, r.rotate(target), &limits(), 1.0, PlanAxes::Displacement).unwrap();
        assert!(rotated.accel.distance(r.rotate(along.accel)) < 1e-12);
    }

    #[test]
    fn plan_clamps_acceleration_and_stays_consistent() {
        let s = KinematicState::new(DVec2::ZERO, DVec2::ZERO);
        let plan = plan_stop_at(&s, DVec2::new(30.0, 0.0), &limits(), 0.5).unwrap();
        assert!((plan.accel.length() - 1.0).abs() < 1e-15);
        assert!((plan.v_int.x - 0.5).abs() < 1e-15);
        assert!((plan.p_int.x - 0.125).abs() < 1e-15);
        assert!(
            plan.stop.x < 30.0,
            "clamped acceleration stops short of the target"
        );
    }

    #[test]
    fn rollout_rejects_a_plan_whose_braking_leaves_the_cell_and_shortens_t_h() {
        let cell = ConvexPolygon::from_aabb(&Aabb::around(DVec2::ZERO, 1.0).unwrap());
        // Fast towards the right wall, with a target on it.
        // At 1.8 m/s, 0.8 m short of it: even decelerating to zero over t_h overshoots.
        let s = KinematicState::new(DVec2::new(0.2, 0.0), DVec2::new(1.8, 0.0));
        assert!(plan_stop_at(&s, DVec2::new(1.0, 0.0), &limits(), 1.0).is_none());
        // Near the left wall, moving away from the target: the nominal plan leaves the cell,
        // t_h / 2 turns round in time.
        let s = KinematicState::new(DVec2::new(-0.9, 0.5), DVec2::new(-0.4, 0.4));
        let target = DVec2::new(0.9, 1.0);
        let nominal = plan_stop_at(&s, target, &limits(), 1.0).unwrap();
        assert!(!nominal.stays_in(&s, &cell, 1e-9));
        let chosen = plan_with_rollout(&s, target, &limits(), 1.0, 0.1, &cell, 1e-9).unwrap();
        assert_eq!(chosen.horizon, 0.5);
        assert!(chosen.stays_in(&s, &cell, 1e-9));
    }

    #[test]
    fn step_then_brake_detects_a_braking_path_through_the_wall() {
        let cell = ConvexPolygon::from_aabb(&Aabb::around(DVec2::ZERO, 1.0).unwrap());
        let s = KinematicState::new(DVec2::new(0.5, 0.0), DVec2::new(0.9, 0.0));
        // Braking now stops at 0.905 m: fine. Accelerating first stops at 1.095 m, past the wall.
        assert!(step_then_brake_stays_in(
            &s,
            DVec2::new(-1.0, 0.0),
            &limits(),
            0.1,
            &cell,
            1e-9
        ));
        assert!(!step_then_brake_stays_in(
            &s,
            DVec2::new(1.0, 0.0),
            &limits(),
            0.1,
            &cell,
            1e-9
        ));
    }
}
