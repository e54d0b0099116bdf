//! A uniform grid of points, so that the pairwise checks of large scenes (tens of thousands of
//! agents) are not quadratic.

use std::collections::HashMap;

use glam::DVec2;

use crate::EPSILON;

/// Whether two discs overlap by more than [`EPSILON`] (touching is allowed).
pub(crate) fn discs_overlap(a: DVec2, ra: f64, b: DVec2, rb: f64) -> bool {
    a.distance(b) < ra + rb - EPSILON
}

/// Indices of points bucketed by square cells of side `cell` (m): every point within `cell` of a
/// query lies in the 3 × 3 cells around it.
pub(crate) struct PointGrid {
    cell: f64,
    buckets: HashMap<(i64, i64), Vec<usize>>,
}

impl PointGrid {
    /// An empty grid; `cell` must be positive. An infinite one (a sum of huge radii that
    /// overflowed) becomes `f64::MAX`, one cell for everything, which is still correct; a
    /// non-positive or NaN one is taken as 1 m, correct for queries up to 1 m only, so callers
    /// pass a real bound.
    pub(crate) fn new(cell: f64) -> Self {
        let cell = if cell == f64::INFINITY {
            f64::MAX
        } else if cell > 0.0 {
            cell
        } else {
            1.0
        };
        Self {
            cell,
            buckets: HashMap::new(),
        }
    }

    fn key(&self, p: DVec2) -> (i64, i64) {
        // `as` saturates, so far-away or huge coordinates share the outermost cells: still correct.
        (
            (p.x / self.cell).floor() as i64,
            (p.y / self.cell).floor() as i64,
        )
    }

    /// Adds point `index` at `p`.
    pub(crate) fn insert(&mut self, index: usize, p: DVec2) {
        self.buckets.entry(self.key(p)).or_default().push(index);
    }

    /// The indices of the points within `cell` of `p`, and maybe some farther ones.
    pub(crate) fn near(&self, p: DVec2) -> impl Iterator<Item = usize> + '_ {
        let (kx, ky) = self.key(p);
        (-1i64..=1)
            .flat_map(move |dx| {
                (-1i64..=1).map(move |dy| (kx.saturating_add(dx), ky.saturating_add(dy)))
            })
            .filter_map(|k| self.buckets.get(&k))
            .flatten()
            .copied()
    }
}

/// The first disc, in order, that overlaps an earlier one, as `(earlier, later)`; the earliest
/// such partner is named.
pub(crate) fn first_overlap(discs: &[(DVec2, f64)]) -> Option<(usize, usize)> {
    let max_radius = discs.iter().map(|d| d.1).fold(0.0, f64::max);
    let mut grid = PointGrid::new(2.0 * max_radius);
    for (j, &(p, r)) in discs.iter().enumerate() {
        let partner = grid
            .near(p)
            .filter(|&i| discs_overlap(discs[i].0, discs[i].1, p, r))
            .min();
        if let Some(i) = partner {
            return Some((i, j));
        }
        grid.insert(j, p);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The grid must find exactly the pairs a brute-force scan finds.
    #[test]
    fn first_overlap_matches_brute_force_on_a_dense_random_scene() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for _ in 0..200 {
            let n = rng.random_range(1..40);
            let discs: Vec<(DVec2, f64)> = (0..n)
                .map(|_| {
                    (
                        DVec2::new(rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0)),
                        rng.random_range(0.1..0.6),
                    )
                })
                .collect();
            let brute = (0..n).find_map(|j| {
                (0..j)
                    .find(|&i| discs_overlap(discs[i].0, discs[i].1, discs[j].0, discs[j].1))
                    .map(|i| (i, j))
            });
            assert_eq!(first_overlap(&discs), brute);
        }
    }

    #[test]
    fn touching_discs_do_not_overlap() {
        let discs = [(DVec2::ZERO, 0.25), (DVec2::new(0.5, 0.0), 0.25)];
        assert_eq!(first_overlap(&discs), None);
        let discs = [(DVec2::ZERO, 0.25), (DVec2::new(0.49, 0.0), 0.25)];
        assert_eq!(first_overlap(&discs), Some((0, 1)));
    }

    #[test]
    fn first_overlap_finds_discs_whose_radius_sum_overflows() {
        // 2 × 1e308 is infinite: the grid must still put both centres in reach of each other.
        let discs = [(DVec2::ZERO, 1.0), (DVec2::new(0.0, 10.5), 1e308)];
        assert_eq!(first_overlap(&discs), Some((0, 1)));
    }
}
