//! The [`Builder`] every cell construction shares: the bounding box, the half-planes as they
//! come, and the clipping; with the half-planes of neighbours and static obstacles that [`bvc`]
//! and [`babvc`] both add.
//!
//! [`bvc`]: super::bvc
//! [`babvc`]: super::babvc

use glam::DVec2;

use crate::{Bounds, ConvexPolygon, GeometryError, HalfPlane, StaticObstacle, EPSILON};

use super::{Cell, Constraint, ConstraintSource, Disc};

/// The box's sides: the first constraints of every cell, which the box itself satisfies.
const BOX_SIDES: usize = 4;

/// Collects the half-planes of a cell and clips the box by them, in a cell it borrows.
///
/// The half-planes are only recorded as they come; [`Builder::finish`] clips the box by them in
/// the same order. Computing every plane before any clip lets the square roots and divisions of
/// the planes run independently of the clips (the clips depend on one another; the planes do
/// not), and gives the same polygon as clipping each plane at once.
pub(super) struct Builder<'a> {
    position: DVec2,
    cell: &'a mut Cell,
}

impl<'a> Builder<'a> {
    /// Resets `cell` to the bounding box of the agent at `position`.
    pub(super) fn start(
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
    pub(super) fn push(&mut self, n: DVec2, from: DVec2, slack: f64, source: ConstraintSource) {
        let plane = HalfPlane::from_unit(n, n.dot(from) + slack.max(0.0));
        self.cell.constraints.push(Constraint { plane, source });
    }

    /// Adds the separating half-plane of two discs: normal from `from` towards `to`, the boundary
    /// `share` of the gap `|to - from| - r_self - r_other` beyond `from`. Errors as `overlap` when
    /// the gap is negative beyond [`EPSILON`] or the centres coincide.
    pub(super) fn push_pair(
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
    pub(super) fn finish(self) -> Result<(), GeometryError> {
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
pub(super) fn push_static(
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

/// Adds one half-plane per neighbour: the separating line of the two discs, half of the gap
/// each ([`Builder::push_pair`] with share 0.5).
pub(super) fn push_neighbours(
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
