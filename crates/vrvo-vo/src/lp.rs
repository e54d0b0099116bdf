//! RVO2's incremental linear programs (`linearProgram1/2/3` of `Agent.cc`), ported line by line in
//! f64 with the same epsilon, branches and order (lines are processed in the given order, no
//! shuffle).

use glam::DVec2;

use crate::solver::{check_solve_args, Solution, VelocitySolver};
use crate::vecmath::{det, normalize};
use crate::{Line, VoError, RVO_EPSILON};

/// RVO2's solver: `linearProgram2` on all lines with the speed disc, and on failure
/// `linearProgram3`, the 3-D program that minimises the largest violation of the agent lines with
/// the obstacle lines kept hard.
///
/// It keeps one scratch buffer (the projected lines of `linearProgram3`), so a reused solver does
/// not allocate in the steady state. This is the default solver.
///
/// RVO2's behaviour is kept where it is questionable, for conformance: lines within
/// `|det| <= RVO_EPSILON` of parallel are treated as parallel; where several lines meet exactly
/// at the optimum, rounding can make `linearProgram1` call a feasible program infeasible (the
/// fallback then still returns the optimum when those are agent lines); and when that happens
/// among *obstacle* lines, `linearProgram3` cannot recover and keeps a point that violates one
/// of them (see the unit tests of this module).
///
/// ```
/// use glam::DVec2;
/// use vrvo_vo::{IncrementalLp, Line, VelocitySolver};
/// // Permitted: y >= 1 (m/s). Preferred: (1, 0). Speed limit 2 m/s.
/// let lines = [Line { point: DVec2::new(0.0, 1.0), direction: DVec2::new(1.0, 0.0) }];
/// let sol = IncrementalLp::new().solve(&lines, 0, 2.0, DVec2::new(1.0, 0.0))?;
/// assert!(sol.feasible);
/// assert!((sol.velocity - DVec2::new(1.0, 1.0)).length() < 1e-12);
/// # Ok::<(), vrvo_vo::VoError>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct IncrementalLp {
    proj_lines: Vec<Line>,
}

impl IncrementalLp {
    /// A solver with an empty scratch buffer.
    pub fn new() -> Self {
        Self::default()
    }
}

impl VelocitySolver for IncrementalLp {
    fn solve(
        &mut self,
        lines: &[Line],
        num_obstacle_lines: usize,
        max_speed: f64,
        pref_velocity: DVec2,
    ) -> Result<Solution, VoError> {
        check_solve_args(lines, num_obstacle_lines, max_speed, pref_velocity)?;
        // The 3-D fallback's program has at most as many lines: sized on the common path, so
        // that the rare fallback does not allocate.
        self.proj_lines.reserve(lines.len());
        let mut result = DVec2::ZERO;
        let line_fail = linear_program2(lines, max_speed, pref_velocity, false, &mut result);
        let feasible = line_fail >= lines.len();
        if !feasible {
            linear_program3(
                lines,
                num_obstacle_lines,
                line_fail,
                max_speed,
                &mut result,
                &mut self.proj_lines,
            );
        }
        Ok(Solution {
            velocity: result,
            feasible,
        })
    }
}

/// RVO2's `linearProgram1`: the 1-D program on line `line_no` subject to lines `0..line_no` and the
/// disc of radius `radius`. Returns `false` if it is infeasible (and leaves `result` unchanged).
fn linear_program1(
    lines: &[Line],
    line_no: usize,
    radius: f64,
    opt_velocity: DVec2,
    direction_opt: bool,
    result: &mut DVec2,
) -> bool {
    let line = lines[line_no];
    let dot_product = line.point.dot(line.direction);
    let discriminant = dot_product * dot_product + radius * radius - line.point.dot(line.point);

    if discriminant < 0.0 {
        // The speed disc fully invalidates line line_no.
        return false;
    }

    let sqrt_discriminant = discriminant.sqrt();
    let mut t_left = -dot_product - sqrt_discriminant;
    let mut t_right = -dot_product + sqrt_discriminant;

    for other in &lines[..line_no] {
        let denominator = det(line.direction, other.direction);
        let numerator = det(other.direction, line.point - other.point);

        if denominator.abs() <= RVO_EPSILON {
            // Lines line_no and i are (almost) parallel.
            if numerator < 0.0 {
                return false;
            }
            continue;
        }

        let t = numerator / denominator;

        if denominator >= 0.0 {
            // Line i bounds line line_no on the right.
            t_right = t_right.min(t);
        } else {
            // Line i bounds line line_no on the left.
            t_left = t_left.max(t);
        }

        if t_left > t_right {
            return false;
        }
    }

    *result = if direction_opt {
        if opt_velocity.dot(line.direction) > 0.0 {
            line.point + t_right * line.direction
        } else {
            line.point + t_left * line.direction
        }
    } else {
        let t = line.direction.dot(opt_velocity - line.point);
        if t < t_left {
            line.point + t_left * line.direction
        } else if t > t_right {
            line.point + t_right * line.direction
        } else {
            line.point + t * line.direction
        }
    };
    true
}

/// RVO2's `linearProgram2`: the 2-D program. Returns the index of the line on which it fails, or
/// `lines.len()` on success.
fn linear_program2(
    lines: &[Line],
    radius: f64,
    opt_velocity: DVec2,
    direction_opt: bool,
    result: &mut DVec2,
) -> usize {
    *result = if direction_opt {
        // The optimisation velocity is a unit direction here.
        opt_velocity * radius
    } else if opt_velocity.dot(opt_velocity) > radius * radius {
        normalize(opt_velocity) * radius
    } else {
        opt_velocity
    };

    for (i, line) in lines.iter().enumerate() {
        if det(line.direction, line.point - *result) > 0.0 {
            // The result does not satisfy constraint i: compute a new optimum on line i.
            let temp_result = *result;
            if !linear_program1(lines, i, radius, opt_velocity, direction_opt, result) {
                *result = temp_result;
                return i;
            }
        }
    }
    lines.len()
}

/// RVO2's `linearProgram3`: minimises the largest violation of lines `num_obst_lines..` starting
/// at `begin_line`, keeping lines `..num_obst_lines` and the disc hard. `proj_lines` is scratch.
fn linear_program3(
    lines: &[Line],
    num_obst_lines: usize,
    begin_line: usize,
    radius: f64,
    result: &mut DVec2,
    proj_lines: &mut Vec<Line>,
) {
    let mut distance = 0.0;

    for i in begin_line..lines.len() {
        if det(lines[i].direction, lines[i].point - *result) > distance {
            // The result does not satisfy constraint of line i.
            proj_lines.clear();
            proj_lines.extend_from_slice(&lines[..num_obst_lines]);

            for j in num_obst_lines..i {
                let determinant = det(lines[i].direction, lines[j].direction);
                let point = if determinant.abs() <= RVO_EPSILON {
                    // Line i and line j are parallel.
                    if lines[i].direction.dot(lines[j].direction) > 0.0 {
                        // Same direction.
                        continue;
                    }
                    // Opposite direction.
                    0.5 * (lines[i].point + lines[j].point)
                } else {
                    lines[i].point
                        + (det(lines[j].direction, lines[i].point - lines[j].point) / determinant)
                            * lines[i].direction
                };
                proj_lines.push(Line {
                    point,
                    direction: normalize(lines[j].direction - lines[i].direction),
                });
            }

            let temp_result = *result;
            let opt = DVec2::new(-lines[i].direction.y, lines[i].direction.x);
            if linear_program2(proj_lines, radius, opt, true, result) < proj_lines.len() {
                // In principle this does not happen: the result is by definition already in the
                // feasible region of this program. If it fails, it is due to small floating point
                // error, and the current result is kept.
                *result = temp_result;
            }

            distance = det(lines[i].direction, lines[i].point - *result);
        }
    }
}

#[cfg(test)]
#[allow(clippy::too_many_lines)]
mod tests {
    use super::*;

    fn line(px: f64, py: f64, dx: f64, dy: f64) -> Line {
        let d = DVec2::new(dx, dy).normalize();
        Line {
            point: DVec2::new(px, py),
            direction: d,
        }
    }

    #[test]
    fn unconstrained_program_returns_preferred_velocity_clipped_to_speed_disc() {
        let mut lp = IncrementalLp::new();
        let s = lp.solve(&[], 0, 2.0, DVec2::new(0.5, 0.5)).unwrap();
        assert_eq!(s.velocity, DVec2::new(0.5, 0.5));
        let s = lp.solve(&[], 0, 2.0, DVec2::new(3.0, 4.0)).unwrap();
        assert!((s.velocity - DVec2::new(1.2, 1.6)).length() < 1e-12);
        assert!(s.feasible);
    }

    #[test]
    fn active_line_projects_preferred_velocity_onto_line() {
        // Permitted: x <= 0.5 (line through (0.5, 0) pointing +y has x <= 0.5 on its left).
        let lines = [line(0.5, 0.0, 0.0, 1.0)];
        let s = IncrementalLp::new()
            .solve(&lines, 0, 2.0, DVec2::new(1.0, 0.3))
            .unwrap();
        assert!((s.velocity - DVec2::new(0.5, 0.3)).length() < 1e-12);
    }

    #[test]
    fn two_lines_meet_at_the_corner_nearest_the_preferred_velocity() {
        // x <= 0.5 and y <= 0.25.
        let lines = [line(0.5, 0.0, 0.0, 1.0), line(0.0, 0.25, -1.0, 0.0)];
        let s = IncrementalLp::new()
            .solve(&lines, 0, 2.0, DVec2::new(1.0, 1.0))
            .unwrap();
        assert!((s.velocity - DVec2::new(0.5, 0.25)).length() < 1e-12);
    }

    #[test]
    fn line_outside_speed_disc_makes_program_infeasible_and_fallback_minimises_violation() {
        // Permitted: x >= 3, but |v| <= 2: the fallback goes as far as it can, v = (2, 0).
        let lines = [line(3.0, 0.0, 0.0, -1.0)];
        let s = IncrementalLp::new()
            .solve(&lines, 0, 2.0, DVec2::new(0.0, 1.0))
            .unwrap();
        assert!(!s.feasible);
        assert!((s.velocity - DVec2::new(2.0, 0.0)).length() < 1e-12);
    }

    #[test]
    fn opposite_lines_without_gap_fall_back_to_the_middle() {
        // x >= 1 and x <= -1: the minimax point has x = 0 (violation 1 for both).
        let lines = [line(1.0, 0.0, 0.0, -1.0), line(-1.0, 0.0, 0.0, 1.0)];
        let s = IncrementalLp::new()
            .solve(&lines, 0, 2.0, DVec2::new(0.0, 0.0))
            .unwrap();
        assert!(!s.feasible);
        assert!(s.velocity.x.abs() < 1e-12);
        let worst = lines
            .iter()
            .map(|l| l.violation(s.velocity))
            .fold(f64::MIN, f64::max);
        assert!((worst - 1.0).abs() < 1e-12);
    }

    #[test]
    fn obstacle_lines_stay_hard_in_the_fallback() {
        // Obstacle line: x <= -0.5 (hard). Agent lines: x >= 1 and y >= 3 (both impossible).
        let lines = [
            line(-0.5, 0.0, 0.0, 1.0),
            line(1.0, 0.0, 0.0, -1.0),
            line(0.0, 3.0, 1.0, 0.0),
        ];
        let s = IncrementalLp::new()
            .solve(&lines, 1, 2.0, DVec2::new(0.0, 0.0))
            .unwrap();
        assert!(!s.feasible);
        assert!(lines[0].violation(s.velocity) <= 1e-12);
    }

    #[test]
    fn nearly_parallel_lines_are_treated_as_parallel_as_rvo2_does() {
        // Line 0: y <= 0.5. Line 1: y >= 0.5 - 1e-7 + x tan(1e-6), nearly parallel to line 0 and
        // opposite. |det| = sin(1e-6) <= RVO_EPSILON, so linearProgram1 treats the pair as parallel
        // with a gap (numerator 1e-7 >= 0) and ignores line 0 as a bound on line 1. RVO2 then
        // reports a feasible program whose optimum violates line 0 by about 9e-7 m/s.
        let a = 1e-6_f64;
        let lines = [
            line(0.0, 0.5, -1.0, 0.0),
            Line {
                point: DVec2::new(0.0, 0.5 - 1e-7),
                direction: DVec2::new(a.cos(), a.sin()),
            },
        ];
        let s = IncrementalLp::new()
            .solve(&lines, 0, 2.0, DVec2::new(1.0, 0.0))
            .unwrap();
        assert!(s.feasible);
        let v0 = lines[0].violation(s.velocity);
        assert!(v0 > 8e-7 && v0 < 1e-6, "violation of line 0: {v0}");
        assert!(lines[1].violation(s.velocity).abs() < 1e-12);
    }

    /// A feasible program (drawn by the cross-check) whose lines 0, 5, 11 and 15 pass exactly
    /// through one point, with lines 0..16 obstacle lines. linearProgram2 fails on obstacle line 15
    /// through rounding; linearProgram3 keeps the obstacle lines hard, its projected program fails
    /// on the same rounding, and RVO2 keeps the point where linearProgram2 stopped, which violates
    /// line 15 by 0.14 m/s. The port reproduces this; clarabel solves the program.
    #[test]
    #[cfg(feature = "clarabel")]
    fn rounding_infeasible_concurrent_obstacle_lines_defeat_the_fallback_as_in_rvo2() {
        let raw = [
            [
                0.6642826690127126,
                0.7922979835305971,
                0.08286640871029284,
                0.9965606646398696,
            ],
            [
                0.6890843367038383,
                -0.7799892429153922,
                0.6923253506206816,
                -0.7215854827308753,
            ],
            [
                0.6012046995741609,
                1.9928910874982413,
                -0.9309305894067056,
                -0.3651961633244299,
            ],
            [
                0.6576015954350496,
                -0.22141469253843596,
                0.9307040498076382,
                -0.3657731150203104,
            ],
            [
                -0.37799931836629247,
                -0.1894304674808995,
                0.05373159727631324,
                -0.9985554143131647,
            ],
            [
                -0.236024171476754,
                0.7259700603602087,
                0.9914188866546527,
                -0.13072333833118244,
            ],
            [
                0.11756714655665554,
                0.25835074647023704,
                0.3000027619279515,
                -0.9539383328263944,
            ],
            [
                -1.3637272319405525,
                1.0067343259230377,
                0.58426922805686,
                -0.811559898680215,
            ],
            [
                1.5614564460042595,
                0.04301687865799314,
                0.9413789062257856,
                -0.33735108553722415,
            ],
            [
                0.7816896848031494,
                0.1838320999068883,
                -0.26281549654317976,
                0.9648461093753562,
            ],
            [
                0.67466288043452,
                -1.753822642812093,
                0.4446825625691239,
                -0.895688237361057,
            ],
            [
                1.1195709826776221,
                -0.27508191411569677,
                0.46969809317716593,
                -0.8828271072331968,
            ],
            [
                1.1814790707718175,
                -0.006094243486783113,
                -0.5994956904102917,
                0.8003779839422669,
            ],
            [
                0.704471496732567,
                0.7848282084697458,
                -0.6867709478197731,
                0.726873899126066,
            ],
            [
                0.5452878674429127,
                -1.058202626528371,
                0.18344384129625552,
                0.9830301913422976,
            ],
            [
                -0.09919571441474906,
                1.2279656427106502,
                -0.7706725698902216,
                0.637231347329054,
            ],
            [
                0.8818733550603104,
                1.022665094888432,
                0.49069947253606155,
                0.8713288860429401,
            ],
            [
                1.0367593609998098,
                0.4715452824144864,
                -0.942311136175739,
                0.3347382897715584,
            ],
            [
                1.0943660296669886,
                1.2679845786418216,
                -0.8065427990294978,
                0.5911757042822914,
            ],
            [
                -0.07873008728493358,
                1.3539115509440407,
                -0.75886588126779,
                0.6512469379948442,
            ],
        ];
        let lines: Vec<Line> = raw
            .iter()
            .map(|r| Line {
                point: DVec2::new(r[0], r[1]),
                direction: DVec2::new(r[2], r[3]),
            })
            .collect();
        let (max_speed, pref) = (
            2.919306373962629,
            DVec2::new(-0.34978019376151714, 4.443734718641602),
        );
        let s = IncrementalLp::new()
            .solve(&lines, 16, max_speed, pref)
            .unwrap();
        assert!(!s.feasible);
        assert!(lines[15].violation(s.velocity) > 0.1);
        let c = crate::ClarabelSolver::new()
            .solve(&lines, 16, max_speed, pref)
            .unwrap();
        assert!(c.feasible);
        assert!(lines.iter().all(|l| l.violation(c.velocity) <= 1e-9));
    }

    #[test]
    fn obstacle_line_count_larger_than_line_count_is_an_error() {
        let r = IncrementalLp::new().solve(&[], 1, 2.0, DVec2::ZERO);
        assert!(matches!(r, Err(VoError::TooManyObstacleLines { .. })));
    }
}
