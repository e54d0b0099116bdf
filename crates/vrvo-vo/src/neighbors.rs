//! RVO2's choice of agent neighbours: at most `max_neighbors` agents strictly within range,
//! nearest first, with the range shrinking to the farthest kept once the list is full; and a port of
//! RVO2's agent kd-tree, whose traversal order decides ties between equally distant agents.

use std::cell::RefCell;

use glam::DVec2;
use smallvec::SmallVec;

/// RVO2's `MAX_LEAF_SIZE` of the agent kd-tree.
pub const MAX_LEAF_SIZE: usize = 10;

/// An agent's neighbour list, filled as RVO2's `Agent::insertAgentNeighbor` fills it.
///
/// ```
/// use glam::DVec2;
/// use vrvo_vo::AgentNeighbors;
/// let positions = [DVec2::ZERO, DVec2::new(3.0, 0.0), DVec2::new(1.0, 0.0), DVec2::new(2.0, 0.0)];
/// let mut nb = AgentNeighbors::new(2);
/// nb.query_brute_force(&positions, 0, 25.0);
/// assert_eq!(nb.indices().collect::<Vec<_>>(), vec![2, 3]); // the two nearest, nearest first
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AgentNeighbors {
    max_neighbors: usize,
    list: Vec<(f64, usize)>,
}

impl AgentNeighbors {
    /// An empty list that keeps at most `max_neighbors` neighbours.
    pub fn new(max_neighbors: usize) -> Self {
        Self {
            max_neighbors,
            list: Vec::with_capacity(max_neighbors),
        }
    }

    /// The capacity `max_neighbors`.
    pub fn max_neighbors(&self) -> usize {
        self.max_neighbors
    }

    /// Empties the list (keeps its memory).
    pub fn clear(&mut self) {
        self.list.clear();
    }

    /// RVO2's insertion of agent `index` at squared distance `dist_sq` (m²): kept if
    /// `dist_sq < *range_sq` (strict), inserted after every neighbour at a distance `<= dist_sq`
    /// (so ties keep insertion order), and once the list is full `*range_sq` shrinks to the squared
    /// distance of the farthest kept. The caller skips the agent itself.
    #[inline]
    pub fn insert(&mut self, dist_sq: f64, index: usize, range_sq: &mut f64) {
        // Most candidates of a query are out of range: that test is inlined, the insertion not.
        if dist_sq < *range_sq && self.max_neighbors != 0 {
            *range_sq = self.insert_in_range(dist_sq, index, *range_sq);
        }
    }

    /// [`AgentNeighbors::insert`] of an agent within range, into a list that keeps at least one:
    /// returns the new range.
    fn insert_in_range(&mut self, dist_sq: f64, index: usize, range_sq: f64) -> f64 {
        if self.list.len() < self.max_neighbors {
            self.list.push((dist_sq, index));
        }
        let mut i = self.list.len() - 1;
        while i != 0 && dist_sq < self.list[i - 1].0 {
            self.list[i] = self.list[i - 1];
            i -= 1;
        }
        self.list[i] = (dist_sq, index);
        if self.list.len() == self.max_neighbors {
            self.list[self.list.len() - 1].0
        } else {
            range_sq
        }
    }

    /// Clears the list and fills it by brute force for agent `me` among `positions` (m), visiting
    /// the others in index order, within `range_sq` (m², RVO2: `neighborDist²`).
    pub fn query_brute_force(&mut self, positions: &[DVec2], me: usize, range_sq: f64) {
        self.clear();
        let Some(&p) = positions.get(me) else {
            return;
        };
        let mut range_sq = range_sq;
        for (j, &q) in positions.iter().enumerate() {
            if j != me {
                self.insert((p - q).length_squared(), j, &mut range_sq);
            }
        }
    }

    /// The neighbours as `(squared distance in m², index)`, nearest first.
    pub fn as_slice(&self) -> &[(f64, usize)] {
        &self.list
    }

    /// The neighbours' indices, nearest first.
    pub fn indices(&self) -> impl ExactSizeIterator<Item = usize> + '_ {
        self.list.iter().map(|&(_, j)| j)
    }

    /// The number of neighbours.
    pub fn len(&self) -> usize {
        self.list.len()
    }

    /// Whether the list is empty.
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }
}

#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Node {
    begin: usize,
    end: usize,
    left: usize,
    right: usize,
    min_x: f64,
    max_x: f64,
    min_y: f64,
    max_y: f64,
}

/// A port of RVO2's agent kd-tree (`KdTree::buildAgentTree` / `computeAgentNeighbors`), so that a
/// simulator can visit candidates in RVO2's order. As in RVO2, the permutation of the agents is
/// kept from one build to the next (each build starts from the previous order), so build it once
/// per step from the same agent set.
///
/// ```
/// use glam::DVec2;
/// use vrvo_vo::{AgentKdTree, AgentNeighbors};
/// let positions: Vec<DVec2> = (0..30).map(|i| DVec2::new(i as f64, 0.0)).collect();
/// let mut tree = AgentKdTree::new();
/// tree.build(&positions);
/// let mut nb = AgentNeighbors::new(3);
/// tree.query(&positions, 10, 100.0, &mut nb);
/// let got: Vec<usize> = nb.indices().collect();
/// assert_eq!(got.len(), 3);
/// assert!(got[..2].contains(&9) && got[..2].contains(&11));
/// assert!(got[2] == 8 || got[2] == 12); // the tie at 2 m goes to the agent visited first
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AgentKdTree {
    order: Vec<usize>,
    /// `positions[order[k]]` for every `k`: a leaf's agents are contiguous here, so a query reads
    /// them in sequence rather than at random.
    ordered: Vec<DVec2>,
    nodes: Vec<Node>,
}

impl AgentKdTree {
    /// An empty tree.
    pub fn new() -> Self {
        Self::default()
    }

    /// Builds the tree over `positions` (m). New agents are appended to the kept order, as RVO2
    /// appends agents added since the last build; if the set shrank, the order restarts from
    /// the identity.
    pub fn build(&mut self, positions: &[DVec2]) {
        let n = positions.len();
        if self.order.len() > n {
            self.order.clear();
        }
        if self.order.len() < n {
            let start = self.order.len();
            self.order.extend(start..n);
            self.nodes.resize(2 * n - 1, Node::default());
        }
        // The split works on the positions in the tree's order, swapped along with the order, so
        // that it reads them in sequence rather than at random.
        self.ordered.clear();
        self.ordered
            .extend(self.order.iter().map(|&agent| positions[agent]));
        if n > 0 {
            // RVO2 recurses; an explicit stack gives the same tree without deep recursion when many
            // agents coincide (each split then peels off one agent).
            let mut stack: SmallVec<[(usize, usize, usize); 32]> = SmallVec::new();
            stack.push((0, n, 0));
            while let Some((begin, end, node)) = stack.pop() {
                if let Some((left, right)) = self.build_node(begin, end, node) {
                    stack.push(right);
                    stack.push(left);
                }
            }
        }
    }

    /// Fills node `node` over `order[begin..end]`, partitions it as RVO2 does, and returns the
    /// children's `(begin, end, node)` unless it is a leaf.
    #[allow(clippy::type_complexity)]
    fn build_node(
        &mut self,
        begin: usize,
        end: usize,
        node: usize,
    ) -> Option<((usize, usize, usize), (usize, usize, usize))> {
        let first = self.ordered[begin];
        let (mut min_x, mut max_x, mut min_y, mut max_y) = (first.x, first.x, first.y, first.y);
        for p in &self.ordered[begin + 1..end] {
            max_x = max_x.max(p.x);
            min_x = min_x.min(p.x);
            max_y = max_y.max(p.y);
            min_y = min_y.min(p.y);
        }
        let nd = &mut self.nodes[node];
        nd.begin = begin;
        nd.end = end;
        (nd.min_x, nd.max_x, nd.min_y, nd.max_y) = (min_x, max_x, min_y, max_y);

        if end - begin > MAX_LEAF_SIZE {
            // No leaf node.
            let is_vertical = max_x - min_x > max_y - min_y;
            let split_value = if is_vertical {
                0.5 * (max_x + min_x)
            } else {
                0.5 * (max_y + min_y)
            };
            let coord = |p: DVec2| if is_vertical { p.x } else { p.y };

            let mut left = begin;
            let mut right = end;
            while left < right {
                while left < right && coord(self.ordered[left]) < split_value {
                    left += 1;
                }
                while right > left && coord(self.ordered[right - 1]) >= split_value {
                    right -= 1;
                }
                if left < right {
                    self.order.swap(left, right - 1);
                    self.ordered.swap(left, right - 1);
                    left += 1;
                    right -= 1;
                }
            }
            if left == begin {
                left += 1;
            }

            let left_node = node + 1;
            let right_node = node + 2 * (left - begin);
            self.nodes[node].left = left_node;
            self.nodes[node].right = right_node;
            Some(((begin, left, left_node), (left, end, right_node)))
        } else {
            None
        }
    }

    /// Clears `out` and fills it with the neighbours of agent `me` within `range_sq` (m²), visiting
    /// candidates in RVO2's kd-tree order. `positions` must be the ones the tree was built from.
    ///
    /// The list is RVO2's, ties included, but it is not built by RVO2's insertion at every
    /// candidate, whose exit from the shifting loop the processor cannot predict. The candidates
    /// in range are gathered without a branch, each with its rank in the visit, and sorted by
    /// distance and then rank at the end. RVO2's list is the first `max_neighbors` of that order.
    /// It keeps a candidate only when it is strictly closer than the farthest of a full list,
    /// which comes after `max_neighbors` others in that order; and the boxes it skips hold only
    /// such candidates. The range shrinks as RVO2's does, only later: whenever twice
    /// `max_neighbors` are gathered, all but the first `max_neighbors` are dropped and the range
    /// becomes the farthest kept.
    pub fn query(&self, positions: &[DVec2], me: usize, range_sq: f64, out: &mut AgentNeighbors) {
        out.clear();
        let k = out.max_neighbors;
        if self.nodes.is_empty() || self.order.len() != positions.len() || me >= positions.len() {
            return;
        }
        if k == 0 {
            return;
        }
        SCRATCH.with_borrow_mut(|scratch| {
            let Scratch { found, stack } = scratch;
            let found = self.gather(positions, me, range_sq, k, found, stack);
            sort_by_distance(found);
            out.list.extend(
                found
                    .iter()
                    .take(k)
                    .map(|c| (f64::from_bits(c.dist_sq_bits), c.agent)),
            );
        });
    }

    /// The candidates of [`AgentKdTree::query`] for `k >= 1`, in `buffer`: every agent within
    /// the range as it shrinks, with candidates of equal distance in the order of their visit.
    /// `stack` is a buffer for the traversal.
    fn gather<'a>(
        &self,
        positions: &[DVec2],
        me: usize,
        range_sq: f64,
        k: usize,
        buffer: &'a mut Vec<Candidate>,
        stack: &mut Vec<(usize, f64)>,
    ) -> &'a mut [Candidate] {
        let mut range_sq = range_sq;
        let p = positions[me];
        let dist_sq = |n: &Node| {
            sqr((n.min_x - p.x).max(0.0))
                + sqr((p.x - n.max_x).max(0.0))
                + sqr((n.min_y - p.y).max(0.0))
                + sqr((p.y - n.max_y).max(0.0))
        };
        // `buffer[..count]` are the candidates so far; every agent visited is written at
        // `buffer[count]`, which only advances when the agent is in range.
        let (mut count, mut rank) = (0, 0);
        // RVO2's recursion, with an explicit stack of the farther children and their box
        // distances²: the nearer child is searched completely before the farther one is tested
        // against the (possibly shrunk) range.
        stack.clear();
        let mut node = 0;
        loop {
            let nd = &self.nodes[node];
            if nd.end - nd.begin <= MAX_LEAF_SIZE {
                let leaf = nd.begin..nd.end;
                if buffer.len() < count + MAX_LEAF_SIZE {
                    buffer.resize(count + 4 * MAX_LEAF_SIZE, Candidate::default());
                }
                for (&agent, &q) in self.order[leaf.clone()].iter().zip(&self.ordered[leaf]) {
                    let d = (p - q).length_squared();
                    buffer[count] = Candidate {
                        dist_sq_bits: d.to_bits(),
                        rank,
                        agent,
                    };
                    rank += 1;
                    count += usize::from(d < range_sq && agent != me);
                }
                if count >= 2 * k {
                    // The nearest `k`, sorted by distance and visit; the later candidates are
                    // appended in their visit order.
                    let (kept, kth, _) = buffer[..count].select_nth_unstable(k - 1);
                    range_sq = f64::from_bits(kth.dist_sq_bits);
                    kept.sort_unstable();
                    count = k;
                }
            } else {
                let dist_sq_left = dist_sq(&self.nodes[nd.left]);
                let dist_sq_right = dist_sq(&self.nodes[nd.right]);
                let (near, near_sq, far, far_sq) = if dist_sq_left < dist_sq_right {
                    (nd.left, dist_sq_left, nd.right, dist_sq_right)
                } else {
                    (nd.right, dist_sq_right, nd.left, dist_sq_left)
                };
                if near_sq < range_sq {
                    stack.push((far, far_sq));
                    node = near;
                    continue;
                }
            }
            // The next farther child still within range, if any.
            loop {
                match stack.pop() {
                    None => return &mut buffer[..count],
                    Some((far, far_sq)) if far_sq < range_sq => {
                        node = far;
                        break;
                    }
                    Some(_) => {}
                }
            }
        }
    }
}

/// Sorts `found` by distance, keeping the order of equal distances: an insertion sort, which
/// compares one key and, on the few dozen candidates of a query, does fewer steps than the
/// library's sorts.
///
/// [`AgentKdTree::gather`] leaves candidates of equal distance in the order of their visit (its
/// kept prefix is sorted by distance and visit, and the later candidates follow in visit order),
/// so this is the order by distance and then visit.
fn sort_by_distance(found: &mut [Candidate]) {
    for i in 1..found.len() {
        let c = found[i];
        let mut j = i;
        while j > 0 && found[j - 1].dist_sq_bits > c.dist_sq_bits {
            found[j] = found[j - 1];
            j -= 1;
        }
        found[j] = c;
    }
}

/// A candidate of a kd-tree query: ordered by distance, then by when the search visited it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, PartialOrd, Ord)]
struct Candidate {
    /// The squared distance's bits: for the finite, non-negative distances in range, they order
    /// as the distances do.
    dist_sq_bits: u64,
    rank: usize,
    agent: usize,
}

/// The buffers of a kd-tree query.
#[derive(Default)]
struct Scratch {
    /// The candidates: at most twice `max_neighbors` and a leaf.
    found: Vec<Candidate>,
    /// The traversal's farther children still to visit, with their box distances² (m²): at most
    /// the tree's depth.
    stack: Vec<(usize, f64)>,
}

thread_local! {
    /// This thread's query buffers, reused from query to query.
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
}

#[inline]
fn sqr(x: f64) -> f64 {
    x * x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_list_shrinks_range_and_rejects_equally_distant_newcomers() {
        let mut nb = AgentNeighbors::new(2);
        let mut range_sq = 100.0;
        nb.insert(4.0, 1, &mut range_sq);
        nb.insert(1.0, 2, &mut range_sq);
        assert_eq!(range_sq, 4.0);
        nb.insert(4.0, 3, &mut range_sq); // not strictly closer than the farthest kept
        assert_eq!(nb.as_slice(), &[(1.0, 2), (4.0, 1)]);
        nb.insert(2.0, 4, &mut range_sq);
        assert_eq!(nb.as_slice(), &[(1.0, 2), (2.0, 4)]);
        assert_eq!(range_sq, 2.0);
    }

    #[test]
    fn ties_keep_insertion_order() {
        let mut nb = AgentNeighbors::new(5);
        let mut range_sq = 100.0;
        for j in [7, 3, 5] {
            nb.insert(1.0, j, &mut range_sq);
        }
        assert_eq!(nb.indices().collect::<Vec<_>>(), vec![7, 3, 5]);
    }

    /// RVO2's `queryAgentTreeRecursive`, written as recursion, as the reference for the stack.
    fn query_rvo2_recursive(
        tree: &AgentKdTree,
        positions: &[DVec2],
        me: usize,
        range_sq: &mut f64,
        node: usize,
        out: &mut AgentNeighbors,
    ) {
        let nd = tree.nodes[node];
        let p = positions[me];
        if nd.end - nd.begin <= MAX_LEAF_SIZE {
            for &agent in &tree.order[nd.begin..nd.end] {
                if agent != me {
                    out.insert((p - positions[agent]).length_squared(), agent, range_sq);
                }
            }
            return;
        }
        let d = |n: &Node| {
            sqr((n.min_x - p.x).max(0.0))
                + sqr((p.x - n.max_x).max(0.0))
                + sqr((n.min_y - p.y).max(0.0))
                + sqr((p.y - n.max_y).max(0.0))
        };
        let (dl, dr) = (d(&tree.nodes[nd.left]), d(&tree.nodes[nd.right]));
        if dl < dr {
            if dl < *range_sq {
                query_rvo2_recursive(tree, positions, me, range_sq, nd.left, out);
                if dr < *range_sq {
                    query_rvo2_recursive(tree, positions, me, range_sq, nd.right, out);
                }
            }
        } else if dr < *range_sq {
            query_rvo2_recursive(tree, positions, me, range_sq, nd.right, out);
            if dl < *range_sq {
                query_rvo2_recursive(tree, positions, me, range_sq, nd.left, out);
            }
        }
    }

    #[test]
    fn kd_tree_query_keeps_rvo2_order_on_ties() {
        // A grid has many equal distances; the list (ties included) must be RVO2's.
        let positions: Vec<DVec2> = (0..400)
            .map(|i| DVec2::new((i % 20) as f64 * 0.5, (i / 20) as f64 * 0.5))
            .collect();
        let mut tree = AgentKdTree::new();
        tree.build(&positions);
        let (mut a, mut b) = (AgentNeighbors::new(20), AgentNeighbors::new(20));
        for me in 0..positions.len() {
            tree.query(&positions, me, 25.0, &mut a);
            b.clear();
            let mut range_sq = 25.0;
            query_rvo2_recursive(&tree, &positions, me, &mut range_sq, 0, &mut b);
            assert_eq!(a.as_slice(), b.as_slice(), "agent {me}");
        }
    }

    #[test]
    fn kd_tree_query_keeps_rvo2_order_on_ties_for_any_count_and_range() {
        // Short lists drop candidates often (at twice their length); a list longer than the
        // agents in range never does.
        let positions: Vec<DVec2> = (0..900)
            .map(|i| DVec2::new((i % 30) as f64 * 0.5, (i / 30) as f64 * 0.5))
            .collect();
        let mut tree = AgentKdTree::new();
        tree.build(&positions);
        for (k, range_sq) in [
            (1, 25.0),
            (2, 1.0),
            (3, 9.0),
            (7, 0.26),
            (50, 4.0),
            (200, 100.0),
        ] {
            let (mut a, mut b) = (AgentNeighbors::new(k), AgentNeighbors::new(k));
            for me in (0..positions.len()).step_by(7) {
                tree.query(&positions, me, range_sq, &mut a);
                b.clear();
                let mut r = range_sq;
                query_rvo2_recursive(&tree, &positions, me, &mut r, 0, &mut b);
                assert_eq!(
                    a.as_slice(),
                    b.as_slice(),
                    "agent {me}, {k} within {range_sq} m²"
                );
            }
        }
    }

    #[test]
    fn kd_tree_of_coincident_agents_is_built_and_searched() {
        // Each split peels off one agent (a chain as deep as the agent count; the build is
        // quadratic, as RVO2's); the explicit stacks keep it off the call stack.
        let positions = vec![DVec2::new(1.0, 2.0); 3000];
        let mut tree = AgentKdTree::new();
        tree.build(&positions);
        let mut nb = AgentNeighbors::new(5);
        tree.query(&positions, 7, 1.0, &mut nb);
        assert_eq!(nb.len(), 5);
    }

    #[test]
    fn kd_tree_finds_the_same_neighbour_set_as_brute_force() {
        // A deterministic scatter of 200 points (a low-discrepancy sequence).
        let positions: Vec<DVec2> = (0..200)
            .map(|i| {
                let f = i as f64;
                DVec2::new(
                    (f * 0.618_034).fract() * 20.0,
                    (f * 0.414_214).fract() * 20.0,
                )
            })
            .collect();
        let mut tree = AgentKdTree::new();
        tree.build(&positions);
        let (mut a, mut b) = (AgentNeighbors::new(20), AgentNeighbors::new(20));
        for me in 0..positions.len() {
            tree.query(&positions, me, 25.0, &mut a);
            b.query_brute_force(&positions, me, 25.0);
            let mut x: Vec<_> = a.as_slice().to_vec();
            let mut y: Vec<_> = b.as_slice().to_vec();
            x.sort_by(|p, q| p.0.total_cmp(&q.0).then(p.1.cmp(&q.1)));
            y.sort_by(|p, q| p.0.total_cmp(&q.0).then(p.1.cmp(&q.1)));
            assert_eq!(x, y, "agent {me}");
        }
    }
}
