//! Buffered Voronoi cells: [`bvc`] (Eq. 1), the braking-aware [`babvc`] (Eq. 8) and the
//! passive-safe [`braking_cell`] built from braking segments.

use glam::DVec2;
use smallvec::SmallVec;

use crate::error::{check_accel, check_finite, check_radius};
use crate::{
    closest_points_segments, Bounds, ConvexPolygon, EmptyCellReason, GeometryError, HalfPlane,
    StaticObstacle, EPSILON,
};

/// A disc: an agent or neighbour as the cell construction sees it (centre in m, radius in m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disc {
    /// Centre (m).
    pub center: DVec2,
    /// Radius (m), positive.
    pub radius: f64,
}

impl Disc {
    /// A disc with centre `center` (m) and radius `radius` (m).
    pub fn new(center: DVec2, radius: f64) -> Self {
        Self { center, radius }
    }

    fn validate(&self, what: impl Fn() -> String) -> Result<(), GeometryError> {
        check_finite(self.center, || format!("{} position", what()))?;
        check_radius(self.radius, || format!("{} radius", what()))
    }
}

/// A disc that moves and can brake: a double-integrator agent or a moving obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MovingDisc {
    /// Centre (m).
    pub center: DVec2,
    /// Velocity (m/s).
    pub velocity: DVec2,
    /// Radius (m), positive.
    pub radius: f64,
    /// Largest deceleration it can brake with (m/s²), positive.
    pub max_accel: f64,
}

impl MovingDisc {
    /// The disc at its current position.
    pub fn disc(&self) -> Disc {
        Disc::new(self.center, self.radius)
    }

    /// Distance it travels when braking at `max_accel` from now until it stops: `|v|² / (2 a)` (m).
    pub fn stopping_distance(&self) -> f64 {
        self.velocity.length_squared() / (2.0 * self.max_accel)
    }

    /// Where it stops when braking at `max_accel` now: `p + v |v| / (2 a)` (m).
    pub fn stopping_point(&self) -> DVec2 {
        self.center + self.velocity * self.velocity.length() / (2.0 * self.max_accel)
    }

    fn validate(&self, what: impl Fn() -> String) -> Result<(), GeometryError> {
        self.disc().validate(&what)?;
        check_finite(self.velocity, || format!("{} velocity", what()))?;
        check_accel(self.max_accel, || format!("{} max acceleration", what()))?;
        // A tiny deceleration (5e-324 m/s², say) puts the stopping point at infinity.
        check_finite(self.stopping_point(), || {
            format!("{} stopping point", what())
        })
    }
}

/// What a cell constraint comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ConstraintSource {
    /// A side of the bounding box.
    Bounds,
    /// The neighbour with this index in the slice given.
    Neighbour(usize),
    /// The static obstacle with this index.
    StaticObstacle(usize),
    /// The moving obstacle with this index.
    MovingObstacle(usize),
}

/// One half-plane of a cell and where it comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constraint {
    /// The half-plane.
    pub plane: HalfPlane,
    /// Where it comes from.
    pub source: ConstraintSource,
}

/// The constraints of a cell, stored inline for up to 32.
pub type Constraints = SmallVec<[Constraint; 32]>;

/// A cell: the convex polygon an agent's centre must stay in, with the half-planes that cut it.
///
/// The default is the empty cell (no vertices, no constraints), a buffer for [`bvc_into`] and
/// its siblings.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Cell {
    /// The polygon (m), counter-clockwise; always contains the agent's position.
    pub polygon: ConvexPolygon,
    /// Every half-plane intersected, bounds first.
    pub constraints: Constraints,
}

impl Cell {
    /// Whether `p` is in the cell, up to `tolerance` metres outside.
    pub fn contains(&self, p: DVec2, tolerance: f64) -> bool {
        self.polygon.contains(p, tolerance)
    }

    /// Whether `p` is within `tolerance` metres of the cell's boundary.
    pub fn on_boundary(&self, p: DVec2, tolerance: f64) -> bool {
        self.polygon.boundary_distance(p) <= tolerance
    }

    /// The sources whose half-plane carries part of the boundary (within `tolerance` m): for a BVC
    /// these are the Voronoi neighbours, `N̄_i` in the paper.
    pub fn touching(&self, tolerance: f64) -> impl Iterator<Item = ConstraintSource> + '_ {
        self.constraints.iter().filter_map(move |c| {
            let on_line = self
                .polygon
                .vertices()
                .iter()
                .filter(|v| c.plane.signed_distance(**v).abs() <= tolerance)
                .count();
            (on_line >= 2 || (on_line == 1 && self.polygon.len() == 1)).then_some(c.source)
        })
    }
}

/// The box's sides: the first constraints of every cell, which the box itself satisfies.
const BOX_SIDES: usize = 4;

/// Collects the half-planes of a cell and clips the box by them, in a cell it borrows.
///
/// The half-planes are only recorded as they come; [`Builder::finish`] clips the box by them in
/// the same order. Computing every plane before any clip lets the square roots and divisions of
/// the planes run independently of the clips (the clips depend on one another; the planes do
/// not), and gives the same polygon as clipping each plane at once.
struct Builder<'a> {
    position: DVec2,
    cell: &'a mut Cell,
}

impl<'a> Builder<'a> {
    /// Resets `cell` to the bounding box of the agent at `position`.
    fn start(
        cell: &'a mut Cell,
        position: DVec2,
        radius: f64,
        bounds: &Bounds,
    ) -> Result<Self, GeometryError> {
        let b = bounds.clip_box(position, radius)?;
        cell.constraints.clear();
        let sides: [_; BOX_SIDES] = [
            (DVec2::X, b.max().x),
            (-DVec2::X, -b.min().x),
            (DVec2::Y, b.max().y),
            (-DVec2::Y, -b.min().y),
        ];
        for (n, c) in sides {
            cell.constraints.push(Constraint {
                plane: HalfPlane::from_unit(n, c),
                source: ConstraintSource::Bounds,
            });
        }
        cell.polygon.set_aabb(&b);
        Ok(Self { position, cell })
    }

    /// Adds the half-plane with unit normal `n` whose boundary is `slack` metres beyond `from`
    /// along `n`. A negative slack (contact within [`EPSILON`]) counts as zero.
    fn push(&mut self, n: DVec2, from: DVec2, slack: f64, source: ConstraintSource) {
        let plane = HalfPlane::from_unit(n, n.dot(from) + slack.max(0.0));
        self.cell.constraints.push(Constraint { plane, source });
    }

    /// Adds the separating half-plane of two discs: normal from `from` towards `to`, the boundary
    /// `share` of the gap `|to - from| - r_self - r_other` beyond `from`. Errors as `overlap` when
    /// the gap is negative beyond [`EPSILON`] or the centres coincide.
    fn push_pair(
        &mut self,
        from: DVec2,
        to: DVec2,
        radii: f64,
        share: f64,
        source: ConstraintSource,
        overlap: impl FnOnce(f64) -> GeometryError,
    ) -> Result<(), GeometryError> {
        let d = to - from;
        let dist = d.length();
        if dist < radii - EPSILON || dist == 0.0 {
            return Err(overlap(dist));
        }
        self.push(d / dist, from, share * (dist - radii), source);
        Ok(())
    }

    /// Clips the box by the recorded half-planes, in order, and checks the cell: every half-plane
    /// contains the agent's position, so the polygon does too unless rounding or overflow broke the
    /// construction (input far beyond the scales of a robot).
    fn finish(self) -> Result<(), GeometryError> {
        // Each cut writes the polygon into the other buffer; only the last one is copied back.
        let mut spare = ConvexPolygon::default();
        let mut in_spare = false;
        for c in &self.cell.constraints[BOX_SIDES..] {
            let cut = if in_spare {
                spare.clip_into(&c.plane, &mut self.cell.polygon)
            } else {
                self.cell.polygon.clip_into(&c.plane, &mut spare)
            };
            in_spare ^= cut;
        }
        if in_spare {
            self.cell.polygon.clone_from(&spare);
        }
        if !self.cell.polygon.contains(self.position, 1e-7) {
            return Err(GeometryError::AgentOutsideCell {
                position: self.position.to_array(),
            });
        }
        Ok(())
    }
}

/// Adds one half-plane per static obstacle: through the obstacle's point closest to the agent,
/// shifted by the agent's radius (the obstacle does not move, so the agent gets the whole gap).
fn push_static(
    b: &mut Builder<'_>,
    agent: &Disc,
    obstacles: &[StaticObstacle],
) -> Result<(), GeometryError> {
    for (k, o) in obstacles.iter().enumerate() {
        let (c, inside) = o.closest_point(agent.center);
        let dist = c.distance(agent.center);
        if inside || dist < agent.radius - EPSILON || dist == 0.0 {
            return Err(GeometryError::ObstacleOverlap {
                obstacle: k,
                clearance: if inside { -dist } else { dist - agent.radius },
            });
        }
        let n = (c - agent.center) / dist;
        b.push(
            n,
            agent.center,
            dist - agent.radius,
            ConstraintSource::StaticObstacle(k),
        );
    }
    Ok(())
}

fn push_neighbours(
    b: &mut Builder<'_>,
    agent: &Disc,
    neighbours: &[Disc],
) -> Result<(), GeometryError> {
    for (k, nb) in neighbours.iter().enumerate() {
        nb.validate(|| format!("neighbour {k}"))?;
        b.push_pair(
            agent.center,
            nb.center,
            agent.radius + nb.radius,
            0.5,
            ConstraintSource::Neighbour(k),
            |distance| {
                if distance == 0.0 {
                    GeometryError::CoincidentAgents { neighbour: k }
                } else {
                    GeometryError::Overlap {
                        neighbour: k,
                        distance,
                        min_distance: agent.radius + nb.radius,
                    }
                }
            },
        )?;
    }
    Ok(())
}

/// The buffered Voronoi cell of `agent` (Eq. 1, read with `p_ij = p_j - p_i`).
///
/// One half-plane per neighbour, one per static obstacle, clipped by `bounds`:
/// - **Neighbour `j`**: normal `n = (p_j - p_i)/|p_j - p_i|`, boundary at
///   `n · (p - p_i) <= (|p_j - p_i| - R_i - R_j) / 2`: each agent gets half of the free gap between
///   the two discs. With equal radii this is Zhou et al.'s `(p - (p_i+p_j)/2) · n + R |p_ij| <= 0`;
///   with unequal radii it keeps both agents' own positions in their cells whenever the discs do not
///   overlap, and the line between the two cells is the same for both agents, so discs anywhere in
///   their own cells never overlap. Both agents must use this rule.
/// - **Static obstacle**: through the obstacle point `c` closest to `p_i`, normal `(c - p_i)/|c - p_i|`,
///   shifted by `R_i` towards the agent (the whole gap is the agent's).
///
/// The result always contains `p_i`. Errors: non-finite or non-positive inputs, coincident agents,
/// overlapping discs (centre distance below `R_i + R_j - EPSILON`), an agent overlapping an obstacle,
/// an agent whose disc is not inside workspace bounds.
pub fn bvc(
    agent: &Disc,
    neighbours: &[Disc],
    obstacles: &[StaticObstacle],
    bounds: &Bounds,
) -> Result<Cell, GeometryError> {
    let mut cell = Cell::default();
    bvc_into(agent, neighbours, obstacles, bounds, &mut cell)?;
    Ok(cell)
}

/// [`bvc`], written into `out`: a caller that keeps one [`Cell`] and rebuilds it each step copies
/// no cell (its inline buffers take about 1.8 kB). On an error `out` holds no valid cell.
pub fn bvc_into(
    agent: &Disc,
    neighbours: &[Disc],
    obstacles: &[StaticObstacle],
    bounds: &Bounds,
    out: &mut Cell,
) -> Result<(), GeometryError> {
    agent.validate(|| "agent".into())?;
    let mut b = Builder::start(out, agent.center, agent.radius, bounds)?;
    push_neighbours(&mut b, agent, neighbours)?;
    push_static(&mut b, agent, obstacles)?;
    b.finish()
}

/// The braking-aware buffered Voronoi cell (baBVC) of the paper's reading (Eq. 8).
///
/// The [`bvc`] of `agent`, where each moving obstacle first counts as a neighbour (its half of the
/// gap) and then has its half-plane moved towards the agent by the obstacle's stopping distance
/// `|v_o|² / (2 a_o)`, so that an obstacle that brakes now stops before it reaches the agent's region.
/// The paper uses the obstacle's maximum speed; we use its current speed, which is what it has to
/// brake from now.
///
/// When that shift removes `p_i` from the cell (the paper assumes it does not), or the agent
/// overlaps the obstacle, the cell is empty and the error says which obstacle:
/// [`GeometryError::EmptyCell`] with [`EmptyCellReason::MovingObstacleTooClose`]. The agent should
/// brake. Other errors as for [`bvc`].
pub fn babvc(
    agent: &Disc,
    neighbours: &[Disc],
    obstacles: &[StaticObstacle],
    moving: &[MovingDisc],
    bounds: &Bounds,
) -> Result<Cell, GeometryError> {
    let mut cell = Cell::default();
    babvc_into(agent, neighbours, obstacles, moving, bounds, &mut cell)?;
    Ok(cell)
}

/// [`babvc`], written into `out` (see [`bvc_into`]). On an error `out` holds no valid cell.
pub fn babvc_into(
    agent: &Disc,
    neighbours: &[Disc],
    obstacles: &[StaticObstacle],
    moving: &[MovingDisc],
    bounds: &Bounds,
    out: &mut Cell,
) -> Result<(), GeometryError> {
    agent.validate(|| "agent".into())?;
    let mut b = Builder::start(out, agent.center, agent.radius, bounds)?;
    push_neighbours(&mut b, agent, neighbours)?;
    push_static(&mut b, agent, obstacles)?;
    for (k, o) in moving.iter().enumerate() {
        o.validate(|| format!("moving obstacle {k}"))?;
        let too_close =
            GeometryError::EmptyCell(EmptyCellReason::MovingObstacleTooClose { obstacle: k });
        let d = o.center - agent.center;
        let dist = d.length();
        let slack = 0.5 * (dist - agent.radius - o.radius) - o.stopping_distance();
        if dist == 0.0 || slack < -EPSILON {
            return Err(too_close);
        }
        b.push(
            d / dist,
            agent.center,
            slack,
            ConstraintSource::MovingObstacle(k),
        );
    }
    b.finish()
}

/// The passive-safe cell of a double-integrator agent, built from braking segments.
///
/// Each agent `k` brakes along the straight segment `S_k = [p_k, p_k + v_k |v_k| / (2 a_k)]`. For each
/// neighbour the separating line is the perpendicular bisector of the closest points `c_i`, `c_j` of
/// `S_i` and `S_j`, shifted by the radii (half of the gap `|c_j - c_i| - R_i - R_j` each).
///
/// A moving obstacle does not brake for anyone: it may keep going for as long as the agent needs to
/// stop. Over `obstacle_horizon` seconds `T` (the caller's bound on the time until the agent stands
/// still, for example a step plus its stopping time), an obstacle with velocity `v_o` and
/// acceleration bound `a_o` stays within `a_o T² / 2` of the segment `[p_o, p_o + v_o T]`; the agent's
/// braking segment is separated from that region with the whole gap on the agent's side (the
/// obstacle keeps no cell). A static obstacle likewise gets the whole gap.
///
/// Because the closest points are those of two convex sets, `S_i` lies entirely on the agent's
/// side, so **the agent's whole braking path is in its cell**; cells of two agents are `R_i + R_j`
/// apart. If every agent keeps its next step and its next braking segment inside this cell, the
/// next cells again contain the braking segments: full braking stays collision-free forever
/// (recursive feasibility), and an obstacle can only reach an agent once it stands still (passive
/// safety). With zero velocities and no moving obstacles this is exactly [`bvc`].
///
/// Errors as [`bvc`] (and for a negative or non-finite `obstacle_horizon`), and
/// [`GeometryError::EmptyCell`] when a braking path already comes closer than that allows (the
/// reason names the neighbour or obstacle): the guarantee was lost before this step, and the agent
/// should brake.
pub fn braking_cell(
    agent: &MovingDisc,
    neighbours: &[MovingDisc],
    obstacles: &[StaticObstacle],
    moving: &[MovingDisc],
    obstacle_horizon: f64,
    bounds: &Bounds,
) -> Result<Cell, GeometryError> {
    let mut cell = Cell::default();
    braking_cell_into(
        agent,
        neighbours,
        obstacles,
        moving,
        obstacle_horizon,
        bounds,
        &mut cell,
    )?;
    Ok(cell)
}

/// [`braking_cell`], written into `out` (see [`bvc_into`]). On an error `out` holds no valid cell.
pub fn braking_cell_into(
    agent: &MovingDisc,
    neighbours: &[MovingDisc],
    obstacles: &[StaticObstacle],
    moving: &[MovingDisc],
    obstacle_horizon: f64,
    bounds: &Bounds,
    out: &mut Cell,
) -> Result<(), GeometryError> {
    agent.validate(|| "agent".into())?;
    if !(obstacle_horizon.is_finite() && obstacle_horizon >= 0.0) {
        return Err(GeometryError::NonFinite {
            what: format!(
                "obstacle horizon {obstacle_horizon} s (must be finite and non-negative)"
            ),
        });
    }
    let (pi, si) = (agent.center, agent.stopping_point());
    let mut b = Builder::start(out, pi, agent.radius, bounds)?;
    for (k, nb) in neighbours.iter().enumerate() {
        nb.validate(|| format!("neighbour {k}"))?;
        let (ci, cj) = closest_points_segments(pi, si, nb.center, nb.stopping_point());
        let reason = EmptyCellReason::BrakingPathsTooClose { neighbour: k };
        b.push_pair(
            ci,
            cj,
            agent.radius + nb.radius,
            0.5,
            ConstraintSource::Neighbour(k),
            |_| GeometryError::EmptyCell(reason),
        )?;
    }
    let t = obstacle_horizon;
    for (k, o) in moving.iter().enumerate() {
        o.validate(|| format!("moving obstacle {k}"))?;
        let (ci, co) = closest_points_segments(pi, si, o.center, o.center + o.velocity * t);
        let reach = agent.radius + o.radius + 0.5 * o.max_accel * t * t;
        let reason = EmptyCellReason::BrakingPathObstacleTooClose { obstacle: k };
        b.push_pair(
            ci,
            co,
            reach,
            1.0,
            ConstraintSource::MovingObstacle(k),
            |_| GeometryError::EmptyCell(reason),
        )?;
    }
    for (k, o) in obstacles.iter().enumerate() {
        let hit = GeometryError::EmptyCell(EmptyCellReason::BrakingPathHitsStaticObstacle {
            obstacle: k,
        });
        let (ci, co) = o.closest_to_segment(pi, si).ok_or(hit.clone())?;
        b.push_pair(
            ci,
            co,
            agent.radius,
            1.0,
            ConstraintSource::StaticObstacle(k),
            |_| hit,
        )?;
    }
    b.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Aabb;

    const R: f64 = 0.25;
    const LOCAL: Bounds = Bounds::Local { half_extent: 5.0 };

    fn disc(x: f64, y: f64) -> Disc {
        Disc::new(DVec2::new(x, y), R)
    }

    fn still(x: f64, y: f64) -> MovingDisc {
        MovingDisc {
            center: DVec2::new(x, y),
            velocity: DVec2::ZERO,
            radius: R,
            max_accel: 1.0,
        }
    }

    #[test]
    fn a_cell_rebuilt_in_place_equals_a_new_one() {
        // One buffer through a big cell, a small one, a failed build and a braking cell.
        let mut out = Cell::default();
        let ring: Vec<Disc> = (0..12)
            .map(|k| {
                let u = DVec2::from_angle(k as f64 * 0.5);
                Disc::new(u * (1.0 + 0.1 * k as f64), R)
            })
            .collect();
        bvc_into(&disc(0.0, 0.0), &[], &[], &LOCAL, &mut out).unwrap();
        assert_eq!(out, bvc(&disc(0.0, 0.0), &[], &[], &LOCAL).unwrap());
        bvc_into(&disc(0.0, 0.0), &ring, &[], &LOCAL, &mut out).unwrap();
        assert_eq!(out, bvc(&disc(0.0, 0.0), &ring, &[], &LOCAL).unwrap());
        assert!(bvc_into(&disc(0.0, 0.0), &[disc(0.1, 0.0)], &[], &LOCAL, &mut out).is_err());
        let movers: Vec<MovingDisc> = ring
            .iter()
            .map(|d| MovingDisc {
                center: d.center,
                velocity: DVec2::new(0.1, 0.0),
                radius: d.radius,
                max_accel: 1.0,
            })
            .collect();
        let me = still(0.0, 0.0);
        braking_cell_into(&me, &movers, &[], &[], 0.5, &LOCAL, &mut out).unwrap();
        assert_eq!(
            out,
            braking_cell(&me, &movers, &[], &[], 0.5, &LOCAL).unwrap()
        );
        babvc_into(
            &disc(0.0, 0.0),
            &ring[..3],
            &[],
            &movers[3..5],
            &LOCAL,
            &mut out,
        )
        .unwrap();
        assert_eq!(
            out,
            babvc(&disc(0.0, 0.0), &ring[..3], &[], &movers[3..5], &LOCAL).unwrap()
        );
    }

    #[test]
    fn no_neighbours_gives_the_bounding_box() {
        let cell = bvc(&disc(1.0, 1.0), &[], &[], &LOCAL).unwrap();
        assert!((cell.polygon.area() - 100.0).abs() < 1e-9);
        assert_eq!(cell.touching(1e-9).count(), 4);
    }

    #[test]
    fn one_neighbour_cuts_at_half_the_gap() {
        let cell = bvc(&disc(0.0, 0.0), &[disc(2.0, 0.0)], &[], &LOCAL).unwrap();
        let right = cell
            .polygon
            .vertices()
            .iter()
            .map(|v| v.x)
            .fold(f64::MIN, f64::max);
        assert!((right - 0.75).abs() < 1e-12);
        assert!(cell
            .touching(1e-9)
            .any(|s| s == ConstraintSource::Neighbour(0)));
    }

    #[test]
    fn neighbour_exactly_at_two_radii_puts_agent_on_boundary() {
        let cell = bvc(&disc(0.0, 0.0), &[disc(2.0 * R, 0.0)], &[], &LOCAL).unwrap();
        assert!(cell.contains(DVec2::ZERO, 0.0));
        assert!(cell.on_boundary(DVec2::ZERO, 1e-12));
        assert!(!cell.contains(DVec2::new(1e-6, 0.0), 1e-9));
    }

    #[test]
    fn neighbours_touching_on_both_sides_leave_a_segment_only() {
        let cell = bvc(
            &disc(0.0, 0.0),
            &[disc(2.0 * R, 0.0), disc(-2.0 * R, 0.0)],
            &[],
            &LOCAL,
        )
        .unwrap();
        assert!(cell.polygon.is_degenerate());
        assert!(cell.contains(DVec2::new(0.0, 1.0), 1e-9));
        assert!(!cell.contains(DVec2::new(0.1, 1.0), 1e-9));
        assert!(!cell.contains(DVec2::new(3.0, 3.0), 1e-9));
    }

    #[test]
    fn four_touching_neighbours_leave_a_point() {
        let nbs = [
            disc(0.5, 0.0),
            disc(-0.5, 0.0),
            disc(0.0, 0.5),
            disc(0.0, -0.5),
        ];
        let cell = bvc(&disc(0.0, 0.0), &nbs, &[], &LOCAL).unwrap();
        assert_eq!(cell.polygon.len(), 1);
        assert!(cell.contains(DVec2::ZERO, 1e-12));
        assert!(!cell.contains(DVec2::new(0.0, 1e-6), 1e-9));
        assert_eq!(cell.touching(1e-9).count(), 4);
    }

    #[test]
    fn regression_tiny_squeezed_cell_still_contains_its_agent() {
        // Random scene seed 54 (N = 56): three neighbours leave a triangle 3e-5 m across. It is
        // degenerate for planning, yet the agent inside it is in it.
        let p = DVec2::new(-1.979268299465464, 0.3900682010846233);
        let planes = [
            (
                DVec2::new(-0.9429103330307463, 0.3330466992237679),
                6.171220688022672e-6,
            ),
            (
                DVec2::new(0.9347849866889676, 0.35521406033673114),
                1.6396339595825538e-5,
            ),
            (
                DVec2::new(-0.6048347160101222, -0.7963510320888364),
                2.7105148152628544e-6,
            ),
        ];
        let mut poly = ConvexPolygon::from_aabb(&Aabb::around(p, 5.0).unwrap());
        for (n, slack) in planes {
            poly.clip(&HalfPlane::new(n, n.dot(p) + slack).unwrap());
        }
        assert_eq!(poly.len(), 3);
        assert!(poly.is_degenerate());
        assert!(poly.contains(p, 0.0));
        assert!(!poly.contains(p + DVec2::new(1e-4, 0.0), 1e-7));
    }

    #[test]
    fn collinear_neighbours_only_the_nearest_cuts() {
        let cell = bvc(
            &disc(0.0, 0.0),
            &[disc(1.0, 0.0), disc(2.0, 0.0), disc(3.0, 0.0)],
            &[],
            &LOCAL,
        )
        .unwrap();
        let touching: Vec<_> = cell
            .touching(1e-9)
            .filter(|s| *s != ConstraintSource::Bounds)
            .collect();
        assert_eq!(touching, vec![ConstraintSource::Neighbour(0)]);
    }

    #[test]
    fn many_neighbours_on_a_ring_give_a_regular_polygon() {
        let n = 20;
        let nbs: Vec<Disc> = (0..n)
            .map(|k| {
                let p = 2.0 * DVec2::from_angle(k as f64 * std::f64::consts::TAU / n as f64);
                disc(p.x, p.y)
            })
            .collect();
        let cell = bvc(&disc(0.0, 0.0), &nbs, &[], &LOCAL).unwrap();
        assert_eq!(cell.polygon.len(), n);
        for v in cell.polygon.vertices() {
            // Apothem 0.75 m (half of 2 m minus R), circumradius 0.75 / cos(pi / n).
            assert!((v.length() - 0.75 / (std::f64::consts::PI / n as f64).cos()).abs() < 1e-9);
        }
    }

    #[test]
    fn unequal_radii_split_the_free_gap_evenly() {
        let agent = Disc::new(DVec2::ZERO, 0.5);
        let small = Disc::new(DVec2::new(1.0, 0.0), 0.1);
        let cell = bvc(&agent, &[small], &[], &LOCAL).unwrap();
        let other = bvc(&small, &[agent], &[], &LOCAL).unwrap();
        let right = cell
            .polygon
            .vertices()
            .iter()
            .map(|v| v.x)
            .fold(f64::MIN, f64::max);
        let left = other
            .polygon
            .vertices()
            .iter()
            .map(|v| v.x)
            .fold(f64::MAX, f64::min);
        // Gap 0.4 m: 0.2 m each; the two cells are R_i + R_j = 0.6 m apart.
        assert!((right - 0.2).abs() < 1e-12);
        assert!((left - 0.8).abs() < 1e-12);
    }

    #[test]
    fn agent_on_the_workspace_edge_is_in_its_cell() {
        let ws = Bounds::Workspace(Aabb::new(DVec2::ZERO, DVec2::splat(4.0)).unwrap());
        let cell = bvc(&disc(R, 2.0), &[disc(1.0, 2.0)], &[], &ws).unwrap();
        assert!(cell.contains(DVec2::new(R, 2.0), 0.0));
        assert!(cell.on_boundary(DVec2::new(R, 2.0), 1e-12));
        assert!(!cell.contains(DVec2::new(0.2, 2.0), 1e-9));
    }

    #[test]
    fn bad_inputs_are_errors_not_panics() {
        let a = disc(0.0, 0.0);
        assert_eq!(
            bvc(&a, &[disc(0.0, 0.0)], &[], &LOCAL),
            Err(GeometryError::CoincidentAgents { neighbour: 0 })
        );
        assert!(matches!(
            bvc(&a, &[disc(3.0, 0.0), disc(0.3, 0.0)], &[], &LOCAL),
            Err(GeometryError::Overlap { neighbour: 1, .. })
        ));
        assert!(matches!(
            bvc(&disc(f64::NAN, 0.0), &[], &[], &LOCAL),
            Err(GeometryError::NonFinite { .. })
        ));
        assert!(matches!(
            bvc(&a, &[disc(f64::INFINITY, 0.0)], &[], &LOCAL),
            Err(GeometryError::NonFinite { .. })
        ));
        assert!(matches!(
            bvc(&Disc::new(DVec2::ZERO, 0.0), &[], &[], &LOCAL),
            Err(GeometryError::NonPositiveRadius { .. })
        ));
        assert!(matches!(
            bvc(&a, &[Disc::new(DVec2::X, -1.0)], &[], &LOCAL),
            Err(GeometryError::NonPositiveRadius { .. })
        ));
        let ws = Bounds::Workspace(Aabb::new(DVec2::ONE, DVec2::splat(4.0)).unwrap());
        assert!(matches!(
            bvc(&a, &[], &[], &ws),
            Err(GeometryError::OutsideBounds { .. })
        ));
    }

    #[test]
    fn static_obstacle_cuts_through_its_closest_point_minus_radius() {
        let wall = StaticObstacle::new(&[
            DVec2::new(1.0, -1.0),
            DVec2::new(2.0, -1.0),
            DVec2::new(2.0, 1.0),
            DVec2::new(1.0, 1.0),
        ])
        .unwrap();
        let cell = bvc(&disc(0.0, 0.0), &[], std::slice::from_ref(&wall), &LOCAL).unwrap();
        assert!(cell.contains(DVec2::new(0.75, 0.0), 1e-12));
        assert!(!cell.contains(DVec2::new(0.76, 0.0), 1e-9));
        assert!(matches!(
            bvc(&disc(0.9, 0.0), &[], std::slice::from_ref(&wall), &LOCAL),
            Err(GeometryError::ObstacleOverlap { obstacle: 0, .. })
        ));
        assert!(matches!(
            bvc(&disc(1.5, 0.0), &[], &[wall], &LOCAL),
            Err(GeometryError::ObstacleOverlap { obstacle: 0, .. })
        ));
    }

    #[test]
    fn babvc_moves_the_obstacle_plane_by_its_stopping_distance() {
        let o = MovingDisc {
            center: DVec2::new(3.0, 0.0),
            velocity: DVec2::new(-1.0, 0.0),
            radius: R,
            max_accel: 2.0,
        };
        let cell = babvc(&disc(0.0, 0.0), &[], &[], &[o], &LOCAL).unwrap();
        let right = cell
            .polygon
            .vertices()
            .iter()
            .map(|v| v.x)
            .fold(f64::MIN, f64::max);
        // Half of the 2.5 m gap, minus 1² / (2 · 2) = 0.25 m.
        assert!((right - 1.0).abs() < 1e-12);
        let plain = bvc(&disc(0.0, 0.0), &[o.disc()], &[], &LOCAL).unwrap();
        assert!(cell.polygon.area() < plain.polygon.area());
    }

    #[test]
    fn babvc_says_which_obstacle_empties_the_cell() {
        let fast = MovingDisc {
            center: DVec2::new(1.0, 0.0),
            velocity: DVec2::new(0.0, 2.0),
            radius: R,
            max_accel: 1.0,
        };
        assert_eq!(
            babvc(&disc(0.0, 0.0), &[], &[], &[still(0.0, 3.0), fast], &LOCAL),
            Err(GeometryError::EmptyCell(
                EmptyCellReason::MovingObstacleTooClose { obstacle: 1 }
            ))
        );
    }

    #[test]
    fn braking_cell_with_zero_velocities_is_the_bvc() {
        let agent = still(0.0, 0.0);
        let nbs = [still(1.0, 0.2), still(-0.7, 0.9), still(0.1, -1.3)];
        let a = braking_cell(&agent, &nbs, &[], &[], 0.0, &LOCAL).unwrap();
        let discs: Vec<Disc> = nbs.iter().map(MovingDisc::disc).collect();
        let b = bvc(&agent.disc(), &discs, &[], &LOCAL).unwrap();
        assert_eq!(a.polygon, b.polygon);
    }

    #[test]
    fn braking_cell_contains_the_whole_braking_segment() {
        let agent = MovingDisc {
            center: DVec2::ZERO,
            velocity: DVec2::new(1.5, 0.0),
            radius: R,
            max_accel: 1.0,
        };
        let oncoming = MovingDisc {
            center: DVec2::new(2.5, 0.3),
            velocity: DVec2::new(-1.0, 0.0),
            radius: R,
            max_accel: 1.0,
        };
        let cell = braking_cell(&agent, &[oncoming], &[], &[], 0.0, &LOCAL).unwrap();
        assert!(cell.contains(agent.center, 1e-12));
        assert!(cell.contains(agent.stopping_point(), 1e-12));
        let plain = bvc(&agent.disc(), &[oncoming.disc()], &[], &LOCAL).unwrap();
        assert!(
            !plain.contains(agent.stopping_point(), 1e-9),
            "the plain BVC cuts the braking path"
        );
    }

    #[test]
    fn braking_cell_reports_braking_paths_that_cross() {
        let agent = MovingDisc {
            center: DVec2::ZERO,
            velocity: DVec2::new(2.0, 0.0),
            radius: R,
            max_accel: 1.0,
        };
        let crossing = MovingDisc {
            center: DVec2::new(1.0, -1.0),
            velocity: DVec2::new(0.0, 2.0),
            radius: R,
            max_accel: 1.0,
        };
        assert_eq!(
            braking_cell(&agent, &[crossing], &[], &[], 0.0, &LOCAL),
            Err(GeometryError::EmptyCell(
                EmptyCellReason::BrakingPathsTooClose { neighbour: 0 }
            ))
        );
        assert_eq!(
            braking_cell(&agent, &[], &[], &[crossing], 2.0, &LOCAL),
            Err(GeometryError::EmptyCell(
                EmptyCellReason::BrakingPathObstacleTooClose { obstacle: 0 }
            ))
        );
        let wall = StaticObstacle::new(&[
            DVec2::new(1.5, -1.0),
            DVec2::new(3.0, -1.0),
            DVec2::new(3.0, 1.0),
            DVec2::new(1.5, 1.0),
        ])
        .unwrap();
        assert_eq!(
            braking_cell(&agent, &[], &[wall], &[], 0.0, &LOCAL),
            Err(GeometryError::EmptyCell(
                EmptyCellReason::BrakingPathHitsStaticObstacle { obstacle: 0 }
            ))
        );
    }

    #[test]
    fn braking_cell_keeps_clear_of_where_a_moving_obstacle_can_be_before_the_agent_stops() {
        let agent = still(0.0, 0.0);
        // An obstacle 4 m away coming at 1 m/s (it may accelerate at 0.5 m/s²).
        let o = MovingDisc {
            center: DVec2::new(4.0, 0.0),
            velocity: DVec2::new(-1.0, 0.0),
            radius: R,
            max_accel: 0.5,
        };
        let right = |cell: &Cell| {
            cell.polygon
                .vertices()
                .iter()
                .map(|v| v.x)
                .fold(f64::MIN, f64::max)
        };
        // Over 2 s it gets to x = 2, give or take 0.5 · 0.5 · 2² = 1 m.
        let cell = braking_cell(&agent, &[], &[], &[o], 2.0, &LOCAL).unwrap();
        assert!((right(&cell) - (2.0 - 1.0 - 2.0 * R)).abs() < 1e-12);
        // Had it to keep going for 4 s, it could already be here: no room is left.
        assert_eq!(
            braking_cell(&agent, &[], &[], &[o], 4.0, &LOCAL),
            Err(GeometryError::EmptyCell(
                EmptyCellReason::BrakingPathObstacleTooClose { obstacle: 0 }
            ))
        );
        assert!(braking_cell(&agent, &[], &[], &[o], f64::NAN, &LOCAL).is_err());
    }

    #[test]
    fn braking_cell_rejects_bad_acceleration() {
        let mut agent = still(0.0, 0.0);
        agent.max_accel = 0.0;
        assert!(matches!(
            braking_cell(&agent, &[], &[], &[], 0.0, &LOCAL),
            Err(GeometryError::NonPositiveAcceleration { .. })
        ));
        agent.max_accel = 1.0;
        agent.velocity = DVec2::new(f64::NAN, 0.0);
        assert!(matches!(
            braking_cell(&agent, &[], &[], &[], 0.0, &LOCAL),
            Err(GeometryError::NonFinite { .. })
        ));
    }
}
