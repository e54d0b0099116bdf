//! A uniform grid for "every agent within r" queries: the safety monitor's broad phase and the
//! critical neighbours of V-RVO agents. Built in O(N) each step; results come in a fixed order
//! (by cell, then by agent index), so runs are deterministic.

use glam::DVec2;

/// Bucketed agent indices.
#[derive(Debug, Default, Clone)]
pub(crate) struct Grid {
    origin: DVec2,
    cell: f64,
    width: usize,
    height: usize,
    /// `starts[c]..starts[c + 1]` indexes `entries` for cell `c`.
    starts: Vec<usize>,
    entries: Vec<usize>,
    cell_of: Vec<usize>,
    /// Where the next entry of each cell goes while building (reused).
    fill: Vec<usize>,
}

impl Grid {
    /// Rebuilds over `positions` with cells of side at least `cell` (m). The side grows when the
    /// agents are so spread out that the grid would have more than `4 N` cells.
    pub(crate) fn build(&mut self, positions: &[DVec2], cell: f64) {
        let n = positions.len();
        self.entries.clear();
        self.cell_of.clear();
        if n == 0 {
            self.starts.clear();
            self.width = 0;
            self.height = 0;
            return;
        }
        let (mut lo, mut hi) = (positions[0], positions[0]);
        for &p in positions {
            lo = lo.min(p);
            hi = hi.max(p);
        }
        let span = (hi - lo).max(DVec2::splat(1e-9));
        let max_cells = (4 * n).max(16) as f64;
        let mut side = cell.max(1e-6);
        while (span.x / side + 1.0) * (span.y / side + 1.0) > max_cells {
            side *= 2.0;
        }
        self.origin = lo;
        self.cell = side;
        self.width = (span.x / side) as usize + 1;
        self.height = (span.y / side) as usize + 1;
        let cells = self.width * self.height;
        self.starts.clear();
        self.starts.resize(cells + 1, 0);
        for &p in positions {
            let c = self.cell_index(p);
            self.cell_of.push(c);
            self.starts[c + 1] += 1;
        }
        for c in 0..cells {
            self.starts[c + 1] += self.starts[c];
        }
        self.entries.resize(n, 0);
        self.fill.clone_from(&self.starts);
        for (i, &c) in self.cell_of.iter().enumerate() {
            self.entries[self.fill[c]] = i;
            self.fill[c] += 1;
        }
    }

    fn coords(&self, p: DVec2) -> (usize, usize) {
        let q = (p - self.origin) / self.cell;
        let x = (q.x.max(0.0) as usize).min(self.width - 1);
        let y = (q.y.max(0.0) as usize).min(self.height - 1);
        (x, y)
    }

    fn cell_index(&self, p: DVec2) -> usize {
        let (x, y) = self.coords(p);
        y * self.width + x
    }

    /// Calls `f(j)` for every agent `j` whose position may be within `radius` (m) of `p`: all agents
    /// of the cells the disc overlaps. The caller filters by exact distance.
    pub(crate) fn for_each_near(&self, p: DVec2, radius: f64, mut f: impl FnMut(usize)) {
        if self.width == 0 {
            return;
        }
        let (x0, y0) = self.coords(p - DVec2::splat(radius));
        let (x1, y1) = self.coords(p + DVec2::splat(radius));
        for y in y0..=y1 {
            for x in x0..=x1 {
                let c = y * self.width + x;
                for &j in &self.entries[self.starts[c]..self.starts[c + 1]] {
                    f(j);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_every_agent_within_the_radius() {
        let positions: Vec<DVec2> = (0..500)
            .map(|i| {
                let f = i as f64;
                DVec2::new(
                    (f * 0.618_034).fract() * 30.0 - 10.0,
                    (f * 0.414_214).fract() * 30.0,
                )
            })
            .collect();
        let mut g = Grid::default();
        g.build(&positions, 1.3);
        for (i, &p) in positions.iter().enumerate().step_by(7) {
            let mut found = Vec::new();
            g.for_each_near(p, 2.0, |j| {
                if positions[j].distance(p) <= 2.0 {
                    found.push(j)
                }
            });
            found.sort_unstable();
            let expected: Vec<usize> = (0..positions.len())
                .filter(|&j| positions[j].distance(p) <= 2.0)
                .collect();
            assert_eq!(found, expected, "agent {i}");
        }
    }

    #[test]
    fn far_apart_agents_do_not_blow_up_the_grid() {
        let positions = [DVec2::ZERO, DVec2::new(1e6, 1e6)];
        let mut g = Grid::default();
        g.build(&positions, 0.5);
        assert!(g.width * g.height <= 16);
        let mut n = 0;
        g.for_each_near(DVec2::ZERO, 1.0, |_| n += 1);
        assert!(n >= 1);
    }
}
