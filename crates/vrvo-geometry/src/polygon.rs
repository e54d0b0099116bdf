//! Convex polygons with counter-clockwise vertices, stored inline for the sizes a cell has.

use glam::DVec2;
use smallvec::SmallVec;

use crate::{Aabb, GeometryError, HalfPlane, EPSILON};

/// Vertices stored without heap allocation up to this count. A cell with 20 neighbours, four box
/// sides and a few obstacles has at most about 28 vertices, so cells are computed on the stack.
pub const INLINE_VERTICES: usize = 32;

/// The vertex buffer of a [`ConvexPolygon`].
pub type Vertices = SmallVec<[DVec2; INLINE_VERTICES]>;

/// A convex polygon, vertices counter-clockwise (m).
///
/// It may be *empty* (no vertices) or *degenerate* (a point, a segment or a sliver of zero width):
/// clipping produces those when neighbours press an agent from opposite sides. Every query treats a
/// degenerate polygon as the point set it is (see [`ConvexPolygon::is_degenerate`]), never as the
/// whole plane.
#[derive(Debug, PartialEq, Default)]
pub struct ConvexPolygon {
    vertices: Vertices,
}

impl Clone for ConvexPolygon {
    fn clone(&self) -> Self {
        Self {
            vertices: self.vertices.clone(),
        }
    }

    /// Copies only the vertices, into the buffer already there.
    fn clone_from(&mut self, source: &Self) {
        self.vertices.clone_from(&source.vertices);
    }
}

/// One boundary edge of a polygon, from `start` to `end` (counter-clockwise).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edge {
    /// Index of the edge: it starts at vertex `index`.
    pub index: usize,
    /// First end point (m).
    pub start: DVec2,
    /// Second end point (m).
    pub end: DVec2,
    /// Arc length of the boundary from vertex 0 to `start` (m).
    pub arc_start: f64,
}

impl Edge {
    /// Length of the edge (m).
    pub fn length(&self) -> f64 {
        self.start.distance(self.end)
    }

    /// The point at parameter `t` in `[0, 1]` along the edge.
    pub fn point_at(&self, t: f64) -> DVec2 {
        self.start + t * (self.end - self.start)
    }

    /// Unit normal pointing out of the polygon, or zero for a zero-length edge.
    pub fn outward_normal(&self) -> DVec2 {
        let e = self.end - self.start;
        DVec2::new(e.y, -e.x).normalize_or_zero()
    }
}

/// Where a ray leaves a polygon: see [`ConvexPolygon::ray_exit`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayHit {
    /// The exit point (m).
    pub point: DVec2,
    /// Ray parameter of the exit: `point = origin + t * direction`.
    pub t: f64,
    /// Index of the edge crossed.
    pub edge: usize,
    /// Parameter of `point` along that edge, in `[0, 1]`.
    pub edge_t: f64,
}

impl ConvexPolygon {
    /// The empty polygon.
    pub fn empty() -> Self {
        Self::default()
    }

    /// The rectangle of a box, counter-clockwise from its lower-left corner.
    pub fn from_aabb(b: &Aabb) -> Self {
        let mut p = Self::default();
        p.set_aabb(b);
        p
    }

    /// Makes this polygon the rectangle of `b`, in place.
    pub(crate) fn set_aabb(&mut self, b: &Aabb) {
        let (lo, hi) = (b.min(), b.max());
        self.vertices.clear();
        self.vertices
            .extend([lo, DVec2::new(hi.x, lo.y), hi, DVec2::new(lo.x, hi.y)]);
    }

    /// Removes every vertex, keeping the buffer.
    pub fn clear(&mut self) {
        self.vertices.clear();
    }

    /// A polygon from vertices that must already be convex and counter-clockwise.
    ///
    /// Consecutive duplicates are dropped and collinear vertices are kept. Errors: non-finite
    /// coordinates, fewer than three distinct vertices, a clockwise turn or a zero area.
    pub fn new(vertices: &[DVec2]) -> Result<Self, GeometryError> {
        for (i, v) in vertices.iter().enumerate() {
            crate::error::check_finite(*v, || format!("polygon vertex {i}"))?;
        }
        let mut poly = Self {
            vertices: vertices.iter().copied().collect(),
        };
        poly.dedup();
        if poly.vertices.len() < 3 {
            return Err(GeometryError::TooFewVertices {
                count: poly.vertices.len(),
            });
        }
        let n = poly.vertices.len();
        let scale = poly.perimeter().max(1.0);
        for i in 0..n {
            let (a, b, c) = (
                poly.vertices[i],
                poly.vertices[(i + 1) % n],
                poly.vertices[(i + 2) % n],
            );
            if (b - a).perp_dot(c - b) < -EPSILON * scale {
                return Err(GeometryError::NotConvex {
                    vertex: (i + 1) % n,
                });
            }
        }
        // A star polygon turns left at every vertex yet winds more than once.
        let mut winding = 0.0;
        for i in 0..n {
            let (a, b, c) = (
                poly.vertices[i],
                poly.vertices[(i + 1) % n],
                poly.vertices[(i + 2) % n],
            );
            winding += (b - a).angle_to(c - b);
        }
        if winding > std::f64::consts::TAU + 1e-6 {
            return Err(GeometryError::NotConvex { vertex: 0 });
        }
        if poly.area() <= EPSILON * scale {
            return Err(GeometryError::TooFewVertices { count: n });
        }
        Ok(poly)
    }

    /// The intersection of `planes` with the box `bounds`: a bounded, possibly empty, polygon.
    pub fn from_half_planes<'a>(
        planes: impl IntoIterator<Item = &'a HalfPlane>,
        bounds: &Aabb,
    ) -> Self {
        let mut poly = Self::from_aabb(bounds);
        for h in planes {
            poly.clip(h);
            if poly.is_empty() {
                break;
            }
        }
        poly
    }

    /// The vertices, counter-clockwise (m).
    pub fn vertices(&self) -> &[DVec2] {
        &self.vertices
    }

    /// Whether the polygon has no point at all.
    pub fn is_empty(&self) -> bool {
        self.vertices.is_empty()
    }

    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.vertices.len()
    }

    /// Area (m²); zero for degenerate polygons.
    pub fn area(&self) -> f64 {
        let n = self.vertices.len();
        if n < 3 {
            return 0.0;
        }
        let o = self.vertices[0];
        let mut twice = 0.0;
        for i in 1..n - 1 {
            twice += (self.vertices[i] - o).perp_dot(self.vertices[i + 1] - o);
        }
        0.5 * twice.max(0.0)
    }

    /// Length of the boundary (m). A segment counts both of its sides.
    pub fn perimeter(&self) -> f64 {
        self.edges().map(|e| e.length()).sum()
    }

    /// Whether the polygon has no interior: fewer than three vertices, or narrower than about
    /// [`EPSILON`]. Such a cell cannot be moved in safely by direction-based planning; hold the
    /// agent still.
    pub fn is_degenerate(&self) -> bool {
        self.vertices.len() < 3 || self.area() <= EPSILON * self.perimeter().max(1.0)
    }

    /// The boundary edges, counter-clockwise, with their arc-length offsets.
    pub fn edges(&self) -> impl ExactSizeIterator<Item = Edge> + '_ {
        let n = self.vertices.len();
        let mut arc = 0.0;
        (0..if n < 2 { 0 } else { n }).map(move |i| {
            let e = Edge {
                index: i,
                start: self.vertices[i],
                end: self.vertices[(i + 1) % n],
                arc_start: arc,
            };
            arc += e.length();
            e
        })
    }

    /// The boundary point at arc length `s` (m) from vertex 0, wrapping around; `None` when empty.
    pub fn boundary_point(&self, s: f64) -> Option<DVec2> {
        let perimeter = self.perimeter();
        if self.vertices.is_empty() || !s.is_finite() {
            return None;
        }
        if perimeter <= 0.0 {
            return Some(self.vertices[0]);
        }
        let s = s.rem_euclid(perimeter);
        self.edges()
            .find(|e| s <= e.arc_start + e.length())
            .map(|e| {
                let len = e.length();
                if len > 0.0 {
                    e.point_at(((s - e.arc_start) / len).clamp(0.0, 1.0))
                } else {
                    e.start
                }
            })
            .or(Some(self.vertices[0]))
    }

    /// Clips the polygon in place by a half-plane (Sutherland–Hodgman for one plane). Never grows
    /// the polygon; may leave it empty or degenerate. No heap allocation for up to
    /// [`INLINE_VERTICES`] vertices.
    ///
    /// Vertices within [`EPSILON`] of the line count as on it and are kept; new vertices are only
    /// made where an edge crosses from more than `EPSILON` inside to more than `EPSILON` outside.
    /// Without that rule, clipping by a line that nearly coincides with an edge (an agent touching
    /// neighbours on opposite sides) makes crossing points out of rounding noise.
    pub fn clip(&mut self, h: &HalfPlane) {
        let mut out = Self::default();
        if self.clip_into(h, &mut out) {
            // Copy the few vertices back rather than moving the whole inline buffer.
            self.vertices.clone_from(&out.vertices);
        }
    }

    /// [`ConvexPolygon::clip`] into another buffer: writes the clipped polygon into `out` and
    /// returns `true`, or returns `false` (leaving `out` as it was) when the half-plane takes nothing
    /// away, so that this polygon is the answer. A caller that clips by many half-planes swaps
    /// between two buffers and copies no polygon per cut.
    pub(crate) fn clip_into(&self, h: &HalfPlane, out: &mut Self) -> bool {
        let n = self.vertices.len();
        if n == 0 {
            return false;
        }
        let (mut any_out, mut any_in) = (false, false);
        for &v in &self.vertices {
            let d = h.signed_distance(v);
            any_out |= d > EPSILON;
            any_in |= d <= EPSILON;
        }
        if !any_out {
            return false;
        }
        out.vertices.clear();
        if !any_in {
            return true;
        }
        let mut a = self.vertices[n - 1];
        let mut da = h.signed_distance(a);
        for &b in &self.vertices {
            let db = h.signed_distance(b);
            if (da < -EPSILON && db > EPSILON) || (da > EPSILON && db < -EPSILON) {
                let t = da / (da - db);
                // Project onto the line so the new vertex satisfies the plane up to rounding.
                out.vertices.push(h.project(a + t * (b - a)));
            }
            if db <= EPSILON {
                out.vertices.push(b);
            }
            (a, da) = (b, db);
        }
        out.dedup();
        true
    }

    /// The polygon clipped by a half-plane; see [`ConvexPolygon::clip`].
    pub fn clipped(&self, h: &HalfPlane) -> Self {
        let mut p = self.clone();
        p.clip(h);
        p
    }

    /// Whether `p` is in the closed polygon, allowing it to be up to `tolerance` metres outside.
    ///
    /// A polygon without area (a point, a segment, collinear vertices) contains only the points
    /// within `tolerance` of it; a tiny or thin one with area is tested edge by edge like any other.
    pub fn contains(&self, p: DVec2, tolerance: f64) -> bool {
        if self.vertices.is_empty() || !p.is_finite() {
            return false;
        }
        if self.vertices.len() < 3 || self.area() <= EPSILON * EPSILON {
            return self.boundary_distance(p) <= tolerance;
        }
        self.edges().all(|e| {
            let len = e.length();
            len <= EPSILON || (e.end - e.start).perp_dot(p - e.start) / len >= -tolerance
        })
    }

    /// Distance from `p` to the boundary (m), inside or outside.
    pub fn boundary_distance(&self, p: DVec2) -> f64 {
        match self.vertices.len() {
            0 => f64::INFINITY,
            1 => p.distance(self.vertices[0]),
            _ => self
                .edges()
                .map(|e| p.distance(closest_on_segment(p, e.start, e.end)))
                .fold(f64::INFINITY, f64::min),
        }
    }

    /// Signed distance from `p` to the polygon (m): negative inside (minus the distance to the
    /// boundary), positive outside. Infinite for the empty polygon.
    pub fn signed_distance(&self, p: DVec2) -> f64 {
        let d = self.boundary_distance(p);
        if self.area() > EPSILON * EPSILON && self.contains(p, 0.0) {
            -d
        } else {
            d
        }
    }

    /// The point of the closed polygon closest to `p`; `p` itself when inside. `None` when empty.
    pub fn closest_point(&self, p: DVec2) -> Option<DVec2> {
        match self.vertices.len() {
            0 => None,
            1 => Some(self.vertices[0]),
            _ if self.area() > EPSILON * EPSILON && self.contains(p, 0.0) => Some(p),
            _ => self
                .edges()
                .map(|e| closest_on_segment(p, e.start, e.end))
                .min_by(|a, b| a.distance_squared(p).total_cmp(&b.distance_squared(p))),
        }
    }

    /// Where the ray `origin + t * direction`, `t >= 0`, leaves the polygon, for an `origin` inside
    /// (or on the boundary). `None` for a zero or non-finite direction, or a degenerate polygon.
    pub fn ray_exit(&self, origin: DVec2, direction: DVec2) -> Option<RayHit> {
        if self.is_degenerate() || !(direction.is_finite() && origin.is_finite()) {
            return None;
        }
        if direction.length_squared() == 0.0 {
            return None;
        }
        let mut best: Option<(f64, Edge)> = None;
        for e in self.edges() {
            let n = e.outward_normal();
            let speed = n.dot(direction);
            if speed <= 0.0 || n == DVec2::ZERO {
                continue;
            }
            let t = (n.dot(e.start - origin) / speed).max(0.0);
            if best.is_none_or(|(bt, _)| t < bt) {
                best = Some((t, e));
            }
        }
        best.map(|(t, e)| {
            let point = origin + t * direction;
            let ev = e.end - e.start;
            let edge_t = ((point - e.start).dot(ev) / ev.length_squared()).clamp(0.0, 1.0);
            RayHit {
                point,
                t,
                edge: e.index,
                edge_t,
            }
        })
    }

    /// Removes consecutive (and wrap-around) vertices closer than [`EPSILON`].
    fn dedup(&mut self) {
        const EPS2: f64 = EPSILON * EPSILON;
        self.vertices
            .dedup_by(|b, a| a.distance_squared(*b) <= EPS2);
        while self.vertices.len() > 1 {
            let (first, last) = (self.vertices[0], self.vertices[self.vertices.len() - 1]);
            if first.distance_squared(last) <= EPS2 {
                self.vertices.pop();
            } else {
                break;
            }
        }
    }
}

/// The point of the segment `[a, b]` closest to `p`.
pub fn closest_on_segment(p: DVec2, a: DVec2, b: DVec2) -> DVec2 {
    let ab = b - a;
    let len2 = ab.length_squared();
    if len2 == 0.0 {
        return a;
    }
    a + ((p - a).dot(ab) / len2).clamp(0.0, 1.0) * ab
}

#[cfg(test)]
mod tests;
