//! The velocity program solved by the interior-point conic solver `clarabel`, as a cross-check of
//! [`crate::IncrementalLp`].

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use glam::DVec2;

use crate::solver::{check_solve_args, Solution, VelocitySolver};
use crate::{Line, VoError};

/// How close (m/s) a constraint must be to clarabel's optimum to take part in the polish.
const ACTIVE_BAND: f64 = 1e-5;
/// How far (m/s) the polished optimum may lie from clarabel's.
const POLISH_RADIUS: f64 = 1e-4;
/// Relative slack with which a polish candidate counts as feasible (rounding of the candidate's
/// own construction, ~1e-16 relative, with margin).
const POLISH_FEASIBILITY: f64 = 1e-12;

/// One clarabel problem kept for reuse, with the number of half-plane rows it was built for.
struct Cached {
    solver: DefaultSolver<f64>,
    num_lines: usize,
}

/// The velocity program as conic programs for `clarabel`:
///
/// * feasible case (QP): minimise `|v - v_pref|²` subject to every line (`NonnegativeConeT`) and
///   `|v| <= max_speed` (`SecondOrderConeT(3)`);
/// * when clarabel reports the QP primal infeasible (LP, RVO2's fallback): variables `(v, delta)`,
///   minimise `delta` subject to `violation_i(v) <= delta` for the agent lines, `violation_i(v) <= 0`
///   for the obstacle lines, `delta >= 0` and `|v| <= max_speed`. If that is infeasible too (the
///   obstacle lines and the speed disc exclude each other), all lines are made soft.
///
/// **Polish.** Where the preferred velocity lies almost on a constraint, that constraint is active
/// with a near-zero multiplier and the interior-point optimum is only accurate to about the square
/// root of the duality gap (measured: up to 3e-5 m/s with clarabel's defaults, 2e-6 m/s at a gap
/// of 1e-14). So, as OSQP does, the optimum of a feasible program is polished on the constraints
/// that clarabel finds (nearly) active: see [`ClarabelSolver::set_polish`]. The fallback is not
/// polished (its largest violation is accurate to ~1e-9 m/s).
///
/// The solver of each kind is kept and its data updated in place (`update_A/b/q`, presolve off)
/// while the number of lines stays the same; otherwise it is rebuilt. It prints nothing. About two
/// orders of magnitude slower than [`crate::IncrementalLp`]; it is the reference, not the default.
///
/// The fallback's minimiser need not be unique (any point with the least largest violation solves
/// it), so only the largest violation is comparable with [`crate::IncrementalLp`], not the velocity.
///
/// ```
/// use glam::DVec2;
/// use vrvo_vo::{ClarabelSolver, Line, VelocitySolver};
/// let lines = [Line { point: DVec2::new(0.0, 1.0), direction: DVec2::new(1.0, 0.0) }]; // y >= 1
/// let sol = ClarabelSolver::new().solve(&lines, 0, 2.0, DVec2::new(1.0, 0.0))?;
/// assert!(sol.feasible);
/// assert!((sol.velocity - DVec2::new(1.0, 1.0)).length() < 1e-6);
/// # Ok::<(), vrvo_vo::VoError>(())
/// ```
pub struct ClarabelSolver {
    settings: DefaultSettings<f64>,
    polish: bool,
    near: Vec<usize>,
    qp: Option<Cached>,
    lp: Option<Cached>,
    a_values: Vec<f64>,
    b: Vec<f64>,
    q: Vec<f64>,
}

impl std::fmt::Debug for ClarabelSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ClarabelSolver")
            .field("qp_lines", &self.qp.as_ref().map(|c| c.num_lines))
            .field("lp_lines", &self.lp.as_ref().map(|c| c.num_lines))
            .finish_non_exhaustive()
    }
}

impl Default for ClarabelSolver {
    fn default() -> Self {
        Self::new()
    }
}

/// The settings used: quiet, presolve off (so that data may be updated), structural zeros kept,
/// no equilibration, and tolerances tighter than clarabel's defaults (1e-8) so that the optimum is
/// accurate to well below 1e-6 m/s.
fn settings() -> DefaultSettings<f64> {
    DefaultSettings::<f64> {
        verbose: false,
        presolve_enable: false,
        input_sparse_dropzeros: false,
        tol_gap_abs: 1e-13,
        tol_gap_rel: 1e-13,
        tol_feas: 1e-12,
        tol_ktratio: 1e-10,
        // Every row already has unit norm. With clarabel's equilibration some programs stalled at
        // a relative gap of ~1e-8 (AlmostSolved, 3e-5 m/s off).
        equilibrate_enable: false,
        // Where the preferred velocity lies almost on a constraint the multiplier is nearly zero
        // and the interior-point error is about the square root of the gap, so the gap must reach
        // ~1e-14: a smaller static regularisation and more iterative refinement let it get there.
        static_regularization_constant: 1e-13,
        iterative_refinement_reltol: 1e-15,
        iterative_refinement_abstol: 1e-15,
        iterative_refinement_max_iter: 10,
        max_iter: 100,
        ..DefaultSettings::default()
    }
}

impl ClarabelSolver {
    /// A solver with no problem built yet.
    pub fn new() -> Self {
        Self {
            settings: settings(),
            polish: true,
            near: Vec::new(),
            qp: None,
            lp: None,
            a_values: Vec::new(),
            b: Vec::new(),
            q: Vec::new(),
        }
    }

    /// Turns the polishing of feasible optima on (the default) or off; see the type's docs.
    pub fn set_polish(&mut self, on: bool) {
        self.polish = on;
    }

    /// Refines clarabel's optimum `x` of a feasible program: every point that the constraints
    /// within [`ACTIVE_BAND`] of `x` define exactly (the preferred velocity, its projections on
    /// those lines and on the speed circle, their pairwise intersections) is a candidate; the
    /// feasible candidate with the least objective, if it lies within [`POLISH_RADIUS`] of `x`,
    /// replaces `x`. The optimum is unique, so if its active set is among the candidates it is
    /// that least feasible candidate; otherwise `x` is kept.
    fn polish(&mut self, lines: &[Line], max_speed: f64, pref: DVec2, x: DVec2) -> DVec2 {
        self.near.clear();
        self.near.extend(
            lines
                .iter()
                .enumerate()
                .filter(|(_, l)| l.violation(x).abs() <= ACTIVE_BAND)
                .map(|(i, _)| i),
        );
        let on_circle = (x.length() - max_speed).abs() <= ACTIVE_BAND;
        let feasible = |v: DVec2| {
            v.length() <= max_speed * (1.0 + POLISH_FEASIBILITY)
                && lines
                    .iter()
                    .all(|l| l.violation(v) <= POLISH_FEASIBILITY * (1.0 + l.point.length()))
        };
        let objective = |v: DVec2| (v - pref).length_squared();
        let mut best: Option<(f64, DVec2)> = None;
        let mut consider = |v: DVec2| {
            if v.is_finite() && feasible(v) {
                let f = objective(v);
                if best.is_none_or(|(g, _)| f < g) {
                    best = Some((f, v));
                }
            }
        };
        consider(pref);
        if on_circle && pref.length() > 0.0 {
            consider(pref * (max_speed / pref.length()));
        }
        for (k, &i) in self.near.iter().enumerate() {
            let li = lines[i];
            consider(li.point + li.direction * li.direction.dot(pref - li.point));
            if on_circle {
                // |p + t d|² = r²
                let b = li.point.dot(li.direction);
                let disc = b * b - (li.point.length_squared() - max_speed * max_speed);
                if disc >= 0.0 {
                    let s = disc.sqrt();
                    consider(li.point + (-b - s) * li.direction);
                    consider(li.point + (-b + s) * li.direction);
                }
            }
            for &j in &self.near[..k] {
                let lj = lines[j];
                let den = li.direction.perp_dot(lj.direction);
                if den != 0.0 {
                    let t = lj.direction.perp_dot(li.point - lj.point) / den;
                    consider(li.point + t * li.direction);
                }
            }
        }
        match best {
            Some((_, v)) if (v - x).length() <= POLISH_RADIUS => v,
            _ => x,
        }
    }

    /// Fills `a_values` (CSC order) and `b` of the QP: rows `0..m` the lines, then the cone
    /// `(max_speed, vx, vy)`.
    fn fill_qp(&mut self, lines: &[Line], max_speed: f64) {
        let m = lines.len();
        self.a_values.clear();
        self.a_values.extend(lines.iter().map(|l| l.direction.y));
        self.a_values.push(-1.0);
        self.a_values.extend(lines.iter().map(|l| -l.direction.x));
        self.a_values.push(-1.0);
        self.b.clear();
        self.b.extend(lines.iter().map(rhs));
        self.b.extend([max_speed, 0.0, 0.0]);
        debug_assert_eq!(self.b.len(), m + 3);
    }

    /// Fills `a_values` and `b` of the fallback LP: rows `0..m` the lines (`-delta` on the soft
    /// ones), row `m` `delta >= 0`, then the cone `(max_speed, vx, vy)`.
    fn fill_lp(&mut self, lines: &[Line], num_hard: usize, max_speed: f64) {
        let m = lines.len();
        self.a_values.clear();
        self.a_values.extend(lines.iter().map(|l| l.direction.y));
        self.a_values.push(-1.0);
        self.a_values.extend(lines.iter().map(|l| -l.direction.x));
        self.a_values.push(-1.0);
        self.a_values
            .extend((0..m).map(|i| if i < num_hard { 0.0 } else { -1.0 }));
        self.a_values.push(-1.0);
        self.b.clear();
        self.b.extend(lines.iter().map(rhs));
        self.b.extend([0.0, max_speed, 0.0, 0.0]);
    }

    /// Runs the QP; `Ok(Some(v))` if solved, `Ok(None)` if primal infeasible.
    fn run_qp(
        &mut self,
        lines: &[Line],
        max_speed: f64,
        pref: DVec2,
    ) -> Result<Option<DVec2>, VoError> {
        let m = lines.len();
        self.fill_qp(lines, max_speed);
        self.q.clear();
        self.q.extend([-2.0 * pref.x, -2.0 * pref.y]);
        let reuse = matches!(&self.qp, Some(c) if c.num_lines == m);
        if reuse {
            if let Some(cached) = self.qp.as_mut() {
                let s = &mut cached.solver;
                s.update_A(&self.a_values).map_err(setup_err)?;
                s.update_b(&self.b).map_err(setup_err)?;
                s.update_q(&self.q).map_err(setup_err)?;
            }
        } else {
            let p = CscMatrix::new(2, 2, vec![0, 1, 2], vec![0, 1], vec![2.0, 2.0]);
            let mut rows: Vec<usize> = (0..m).collect();
            rows.push(m + 1);
            rows.extend(0..m);
            rows.push(m + 2);
            let a = CscMatrix::new(
                m + 3,
                2,
                vec![0, m + 1, 2 * m + 2],
                rows,
                self.a_values.clone(),
            );
            let mut cones = Vec::with_capacity(2);
            if m > 0 {
                cones.push(SupportedConeT::NonnegativeConeT(m));
            }
            cones.push(SupportedConeT::SecondOrderConeT(3));
            let solver =
                DefaultSolver::new(&p, &self.q, &a, &self.b, &cones, self.settings.clone())
                    .map_err(setup_err)?;
            self.qp = Some(Cached {
                solver,
                num_lines: m,
            });
        }
        let Some(cached) = self.qp.as_mut() else {
            return Err(VoError::ClarabelSetup("no QP solver".into()));
        };
        cached.solver.solve();
        classify(&cached.solver, 2)
    }

    /// Runs the fallback LP with the first `num_hard` lines hard.
    fn run_lp(
        &mut self,
        lines: &[Line],
        num_hard: usize,
        max_speed: f64,
    ) -> Result<Option<DVec2>, VoError> {
        let m = lines.len();
        self.fill_lp(lines, num_hard, max_speed);
        let q = [0.0, 0.0, 1.0];
        let reuse = matches!(&self.lp, Some(c) if c.num_lines == m);
        if reuse {
            if let Some(cached) = self.lp.as_mut() {
                let s = &mut cached.solver;
                s.update_A(&self.a_values).map_err(setup_err)?;
                s.update_b(&self.b).map_err(setup_err)?;
            }
        } else {
            let p = CscMatrix::new(3, 3, vec![0, 0, 0, 0], vec![], vec![]);
            let mut rows: Vec<usize> = (0..m).collect();
            rows.push(m + 2);
            rows.extend(0..m);
            rows.push(m + 3);
            rows.extend(0..=m);
            let colptr = vec![0, m + 1, 2 * m + 2, 3 * m + 3];
            let a = CscMatrix::new(m + 4, 3, colptr, rows, self.a_values.clone());
            let cones = [
                SupportedConeT::NonnegativeConeT(m + 1),
                SupportedConeT::SecondOrderConeT(3),
            ];
            let solver = DefaultSolver::new(&p, &q, &a, &self.b, &cones, self.settings.clone())
                .map_err(setup_err)?;
            self.lp = Some(Cached {
                solver,
                num_lines: m,
            });
        }
        let Some(cached) = self.lp.as_mut() else {
            return Err(VoError::ClarabelSetup("no LP solver".into()));
        };
        cached.solver.solve();
        classify(&cached.solver, 3)
    }
}

/// The right-hand side of a line's row: `[d.y, -d.x] v <= d.y p.x - d.x p.y`, which is
/// `violation(v) <= 0`.
fn rhs(l: &Line) -> f64 {
    l.direction.y * l.point.x - l.direction.x * l.point.y
}

fn setup_err(e: impl std::fmt::Display) -> VoError {
    VoError::ClarabelSetup(e.to_string())
}

/// `Ok(Some(v))` for a solved program, `Ok(None)` for a primal infeasible one, an error otherwise.
fn classify(solver: &DefaultSolver<f64>, n: usize) -> Result<Option<DVec2>, VoError> {
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            let x = &solver.solution.x;
            if x.len() >= n {
                Ok(Some(DVec2::new(x[0], x[1])))
            } else {
                Err(VoError::ClarabelStatus("solution vector too short".into()))
            }
        }
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => Ok(None),
        other => Err(VoError::ClarabelStatus(other.to_string())),
    }
}

impl VelocitySolver for ClarabelSolver {
    fn solve(
        &mut self,
        lines: &[Line],
        num_obstacle_lines: usize,
        max_speed: f64,
        pref_velocity: DVec2,
    ) -> Result<Solution, VoError> {
        check_solve_args(lines, num_obstacle_lines, max_speed, pref_velocity)?;
        if let Some(x) = self.run_qp(lines, max_speed, pref_velocity)? {
            let velocity = if self.polish {
                self.polish(lines, max_speed, pref_velocity, x)
            } else {
                x
            };
            return Ok(Solution {
                velocity,
                feasible: true,
            });
        }
        let velocity = match self.run_lp(lines, num_obstacle_lines, max_speed)? {
            Some(v) => v,
            None => self
                .run_lp(lines, 0, max_speed)?
                .ok_or_else(|| VoError::ClarabelStatus("fallback infeasible".into()))?,
        };
        Ok(Solution {
            velocity,
            feasible: false,
        })
    }
}
