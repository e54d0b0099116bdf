//! Closed half-planes `n · p <= c`.

use glam::DVec2;

use crate::GeometryError;

/// The closed half-plane `{ p : normal · p <= offset }`, with `normal` a unit vector pointing out of
/// the half-plane.
///
/// `offset` is in metres: it is the signed distance of the boundary line from the origin along
/// `normal`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfPlane {
    normal: DVec2,
    offset: f64,
}

impl HalfPlane {
    /// The half-plane `normal · p <= offset`. The normal need not be unit length (it is
    /// normalised, and `offset` scaled with it); it must be non-zero and finite.
    pub fn new(normal: DVec2, offset: f64) -> Result<Self, GeometryError> {
        let len = normal.length();
        if !(len.is_finite() && len > 0.0) {
            return Err(GeometryError::DegenerateNormal);
        }
        if !offset.is_finite() {
            return Err(GeometryError::NonFinite {
                what: "half-plane offset".into(),
            });
        }
        Ok(Self {
            normal: normal / len,
            offset: offset / len,
        })
    }

    /// The half-plane whose boundary passes through `point` with outward normal `normal`.
    pub fn through(point: DVec2, normal: DVec2) -> Result<Self, GeometryError> {
        crate::error::check_finite(point, || "half-plane point".into())?;
        let len = normal.length();
        if !(len.is_finite() && len > 0.0) {
            return Err(GeometryError::DegenerateNormal);
        }
        let n = normal / len;
        Ok(Self {
            normal: n,
            offset: n.dot(point),
        })
    }

    /// Builds from a unit normal without checks. Callers guarantee `|normal| = 1` and finiteness.
    pub(crate) fn from_unit(normal: DVec2, offset: f64) -> Self {
        Self { normal, offset }
    }

    /// Unit outward normal.
    pub fn normal(&self) -> DVec2 {
        self.normal
    }

    /// Offset `c` of `n · p <= c` (m).
    pub fn offset(&self) -> f64 {
        self.offset
    }

    /// Signed distance of `p` from the boundary (m): negative inside, positive outside.
    pub fn signed_distance(&self, p: DVec2) -> f64 {
        self.normal.dot(p) - self.offset
    }

    /// Whether `p` lies in the half-plane, allowing it to be up to `tolerance` metres outside.
    pub fn contains(&self, p: DVec2, tolerance: f64) -> bool {
        self.signed_distance(p) <= tolerance
    }

    /// The half-plane with its boundary moved inwards by `distance` metres (outwards when negative).
    pub fn shrunk(&self, distance: f64) -> Self {
        Self {
            normal: self.normal,
            offset: self.offset - distance,
        }
    }

    /// The point of the boundary line closest to `p`.
    pub fn project(&self, p: DVec2) -> DVec2 {
        p - self.signed_distance(p) * self.normal
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn new_normalises_normal_and_offset_together() {
        let h = HalfPlane::new(DVec2::new(0.0, 2.0), 4.0).unwrap();
        assert_eq!(h.normal(), DVec2::Y);
        assert_eq!(h.offset(), 2.0);
        assert!(h.contains(DVec2::new(5.0, 2.0), 0.0));
        assert!(!h.contains(DVec2::new(5.0, 2.1), 0.0));
    }

    #[test]
    fn zero_or_nan_normal_is_an_error() {
        assert_eq!(
            HalfPlane::new(DVec2::ZERO, 1.0),
            Err(GeometryError::DegenerateNormal)
        );
        assert_eq!(
            HalfPlane::new(DVec2::new(f64::NAN, 1.0), 1.0),
            Err(GeometryError::DegenerateNormal)
        );
        assert!(HalfPlane::new(DVec2::X, f64::INFINITY).is_err());
        assert!(HalfPlane::through(DVec2::new(f64::NAN, 0.0), DVec2::X).is_err());
    }

    #[test]
    fn through_puts_point_on_boundary() {
        let h = HalfPlane::through(DVec2::new(1.0, 1.0), DVec2::new(1.0, 1.0)).unwrap();
        assert!(h.signed_distance(DVec2::new(1.0, 1.0)).abs() < 1e-12);
        assert!(h.signed_distance(DVec2::ZERO) < 0.0);
        let p = DVec2::new(3.0, 0.0);
        assert!(h.signed_distance(h.project(p)).abs() < 1e-12);
    }

    #[test]
    fn shrunk_moves_boundary_inwards() {
        let h = HalfPlane::new(DVec2::X, 1.0).unwrap().shrunk(0.25);
        assert!((h.offset() - 0.75).abs() < 1e-15);
        assert!(!h.contains(DVec2::new(0.8, 0.0), 0.0));
    }
}
