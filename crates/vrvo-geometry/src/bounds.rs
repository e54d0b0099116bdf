//! Axis-aligned boxes and the bounds that keep every cell a bounded polygon.

use glam::DVec2;

use crate::GeometryError;

/// An axis-aligned box `[min.x, max.x] × [min.y, max.y]` (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    min: DVec2,
    max: DVec2,
}

impl Aabb {
    /// The box with corners `min` and `max`; `min` must be below `max` on both axes.
    pub fn new(min: DVec2, max: DVec2) -> Result<Self, GeometryError> {
        crate::error::check_finite(min, || "bounds min".into())?;
        crate::error::check_finite(max, || "bounds max".into())?;
        if !(min.x < max.x && min.y < max.y) {
            return Err(GeometryError::EmptyBounds {
                min: min.to_array(),
                max: max.to_array(),
            });
        }
        Ok(Self { min, max })
    }

    /// The square of half-side `half_extent` (m) centred on `center`.
    pub fn around(center: DVec2, half_extent: f64) -> Result<Self, GeometryError> {
        let h = DVec2::splat(half_extent);
        Self::new(center - h, center + h)
    }

    /// Lower corner (m).
    pub fn min(&self) -> DVec2 {
        self.min
    }

    /// Upper corner (m).
    pub fn max(&self) -> DVec2 {
        self.max
    }

    /// Whether `p` is in the closed box.
    pub fn contains(&self, p: DVec2) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }

    /// The box shrunk by `margin` metres on every side, or `None` if nothing is left.
    pub fn shrunk(&self, margin: f64) -> Option<Self> {
        let m = DVec2::splat(margin);
        let (min, max) = (self.min + m, self.max - m);
        (min.x <= max.x && min.y <= max.y).then_some(Self { min, max })
    }
}

/// What closes off a cell that its neighbours leave open.
///
/// A Voronoi cell with few neighbours is unbounded; V-RVO needs a bounded polygon.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bounds {
    /// The workspace walls. The agent's whole disc must stay inside, so the cell is clipped by the
    /// box shrunk by the agent's radius; an agent whose disc is not inside, by more than
    /// [`EPSILON`](crate::EPSILON) (a step that ends on the wall by rounding), is an error.
    Workspace(Aabb),
    /// No walls: a square of half-side `half_extent` (m) around the agent's position. Use a value at
    /// least the neighbour sensing radius so that the box never cuts closer than a neighbour would.
    Local {
        /// Half-side of the square (m).
        half_extent: f64,
    },
}

impl Bounds {
    /// The box that clips the cell of an agent at `position` with `radius` (m).
    pub(crate) fn clip_box(&self, position: DVec2, radius: f64) -> Result<Aabb, GeometryError> {
        match *self {
            Bounds::Workspace(b) => b
                .shrunk(radius)
                .filter(|inner| {
                    let e = DVec2::splat(crate::EPSILON);
                    position.cmpge(inner.min - e).all() && position.cmple(inner.max + e).all()
                })
                .ok_or(GeometryError::OutsideBounds {
                    position: position.to_array(),
                    radius,
                }),
            Bounds::Local { half_extent } => {
                if !(half_extent.is_finite() && half_extent > 0.0) {
                    return Err(GeometryError::NonPositiveRadius {
                        what: "local bounds half-extent".into(),
                        value: half_extent,
                    });
                }
                Aabb::around(position, half_extent)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_or_inverted_box_is_an_error() {
        assert!(Aabb::new(DVec2::ZERO, DVec2::ZERO).is_err());
        assert!(Aabb::new(DVec2::ONE, DVec2::ZERO).is_err());
        assert!(Aabb::new(DVec2::new(f64::NAN, 0.0), DVec2::ONE).is_err());
    }

    #[test]
    fn workspace_bounds_reject_agent_whose_disc_sticks_out_beyond_rounding() {
        let b = Bounds::Workspace(Aabb::new(DVec2::ZERO, DVec2::splat(10.0)).unwrap());
        assert!(b.clip_box(DVec2::new(0.25, 5.0), 0.25).is_ok());
        // A step that ends on the wall lands a rounding error beyond it (seen: 1e-16 m, which
        // held a robot still for good before): touching.
        assert!(b.clip_box(DVec2::new(0.25 - 1e-12, 5.0), 0.25).is_ok());
        assert!(b.clip_box(DVec2::new(0.25 - 2e-9, 5.0), 0.25).is_err());
        assert!(matches!(
            b.clip_box(DVec2::new(0.2, 5.0), 0.25),
            Err(GeometryError::OutsideBounds { .. })
        ));
        assert!(b.clip_box(DVec2::new(-1.0, 5.0), 0.25).is_err());
    }

    #[test]
    fn local_bounds_need_positive_extent() {
        assert!(Bounds::Local { half_extent: 0.0 }
            .clip_box(DVec2::ZERO, 0.25)
            .is_err());
        assert!(Bounds::Local {
            half_extent: f64::NAN
        }
        .clip_box(DVec2::ZERO, 0.25)
        .is_err());
        let b = Bounds::Local { half_extent: 5.0 }
            .clip_box(DVec2::ONE, 0.25)
            .unwrap();
        assert_eq!(b.min(), DVec2::splat(-4.0));
    }
}
