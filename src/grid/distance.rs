//! Shortest 8-connected travel distances on a grid (Dijkstra with a bucket queue), and the
//! descent that turns a distance field into a path.
//!
//! Costs are integers: a straight move costs [`STRAIGHT`], a diagonal [`DIAGONAL`]
//! (99/70 = 1.41429 ≈ √2, relative error 5e-5). Integer costs make a circular bucket queue
//! exact (Dial's algorithm: O(cells + distance/STRAIGHT·buckets)) and make results
//! bit-identical natively and in wasm. A diagonal move is allowed only when both cells it
//! cuts past are passable, so paths never squeeze between two diagonal obstacles.

/// Cost of a move to a 4-neighbour.
pub const STRAIGHT: u32 = 70;
/// Cost of a move to a diagonal neighbour.
pub const DIAGONAL: u32 = 99;
/// Distance of a cell no source can reach.
pub const UNREACHABLE: u32 = u32::MAX;

/// Converts an integer distance to cells.
pub fn to_cells(distance: u32) -> f64 {
    distance as f64 / STRAIGHT as f64
}

const BUCKETS: usize = DIAGONAL as usize + 1;

/// Bit `k` of a bucket mask: bucket `k`.
pub(crate) const BUCKET_BIT: [u128; BUCKETS] = {
    let mut bits = [0u128; BUCKETS];
    let mut k = 0;
    while k < BUCKETS {
        bits[k] = 1 << k;
        k += 1;
    }
    bits
};

/// The buckets a search's moves from bucket `k` push into: one straight and one diagonal move on.
const MOVED_TO: [u128; BUCKETS] = {
    let mut bits = [0u128; BUCKETS];
    let mut k = 0;
    while k < BUCKETS {
        bits[k] =
            (1 << ((k + STRAIGHT as usize) % BUCKETS)) | (1 << ((k + DIAGONAL as usize) % BUCKETS));
        k += 1;
    }
    bits
};

/// How far past `slot` (1 to [`BUCKETS`], circularly) the next bucket whose bit is set in
/// `occupied` lies: a bucket queue's jump over empty buckets. `occupied` must not be 0 and must
/// not have `slot`'s bit set.
pub(crate) fn to_next_occupied(occupied: u128, slot: usize) -> u32 {
    // A mask from a table, not a shift by `slot`: wasm has no 128-bit shift and calls a helper.
    let after = occupied & ABOVE[slot];
    if after != 0 {
        after.trailing_zeros() - slot as u32
    } else {
        occupied.trailing_zeros() + (BUCKETS - slot) as u32
    }
}

/// The bits of the buckets after bucket `k`.
const ABOVE: [u128; BUCKETS] = {
    let mut bits = [0u128; BUCKETS];
    let mut k = 0;
    while k < BUCKETS {
        bits[k] = !((2u128 << k) - 1) & ((1u128 << BUCKETS) - 1);
        k += 1;
    }
    bits
};

/// The 8 moves as (dx, dy, cost); the 4 straight ones first.
pub const MOVES: [(i64, i64, u32); 8] = [
    (1, 0, STRAIGHT),
    (-1, 0, STRAIGHT),
    (0, 1, STRAIGHT),
    (0, -1, STRAIGHT),
    (1, 1, DIAGONAL),
    (-1, 1, DIAGONAL),
    (1, -1, DIAGONAL),
    (-1, -1, DIAGONAL),
];

/// Reusable buffers for repeated distance fields on grids of one size.
#[derive(Clone, Debug, Default)]
pub struct DistanceMapper {
    distance: Vec<u32>,
    /// The cells the last search gave a distance: all others are [`UNREACHABLE`], so the next
    /// search on a grid of the same size resets only these.
    reached: Vec<u32>,
    buckets: Vec<Vec<u32>>,
    is_target: Vec<bool>,
    /// The cells flagged in `is_target` (cleared when a search settles them).
    targets: Vec<usize>,
}

impl DistanceMapper {
    /// A mapper with empty buffers; they grow to the grid size on first use.
    pub fn new() -> Self {
        Self::default()
    }

    /// Distances from the nearest of `sources` to every cell of a `width × height` grid whose
    /// cells are passable where `passable(index)` holds.
    ///
    /// - `sources`: row-major indices; a source is reached at distance 0 even if it is not
    ///   passable itself (so a robot standing in an inflated zone can still leave it).
    ///   Out-of-range sources are ignored.
    ///
    /// Returns the field (row-major, [`UNREACHABLE`] where no source connects). The slice is
    /// valid until the next call.
    ///
    /// ```
    /// use lsp_gnn::grid::distance::{DistanceMapper, STRAIGHT, DIAGONAL, UNREACHABLE};
    /// // 3×3 open grid, source in the top-left corner: the far corner is two diagonals away.
    /// let mut mapper = DistanceMapper::new();
    /// let field = mapper.distance_field(3, 3, |_| true, &[0]);
    /// assert_eq!(field[8], 2 * DIAGONAL);
    /// assert_eq!(field[2], 2 * STRAIGHT);
    /// // A wall column in the middle separates the two sides.
    /// let field = mapper.distance_field(3, 3, |i| i % 3 != 1, &[0]);
    /// assert_eq!(field[2], UNREACHABLE);
    /// ```
    pub fn distance_field(
        &mut self,
        width: usize,
        height: usize,
        passable: impl Fn(usize) -> bool,
        sources: &[usize],
    ) -> &[u32] {
        self.run(width, height, &passable, sources, UNREACHABLE);
        &self.distance
    }

    /// Like [`distance_field`](Self::distance_field) but stops expanding beyond `limit`:
    /// cells farther than `limit` keep [`UNREACHABLE`].
    pub fn distance_field_within(
        &mut self,
        width: usize,
        height: usize,
        passable: impl Fn(usize) -> bool,
        sources: &[usize],
        limit: u32,
    ) -> &[u32] {
        self.run(width, height, &passable, sources, limit);
        &self.distance
    }

    /// Like [`distance_field`](Self::distance_field) but stops once every cell of `targets` has
    /// its final distance. Exact are the targets and every cell no farther than the farthest
    /// reachable target; other cells hold upper bounds or [`UNREACHABLE`]. A path descending from
    /// a target (see [`descend`]) is therefore exact.
    ///
    /// ```
    /// use lsp_gnn::grid::distance::{DistanceMapper, STRAIGHT, UNREACHABLE};
    /// let mut mapper = DistanceMapper::new();
    /// let field = mapper.distance_field_until(100, 1, |_| true, &[0], &[3]);
    /// assert_eq!(field[3], 3 * STRAIGHT);
    /// assert_eq!(field[50], UNREACHABLE); // never expanded
    /// ```
    pub fn distance_field_until(
        &mut self,
        width: usize,
        height: usize,
        passable: impl Fn(usize) -> bool,
        sources: &[usize],
        targets: &[usize],
    ) -> &[u32] {
        self.clear_targets();
        self.is_target.resize(width * height, false);
        let mut remaining = 0;
        for &t in targets {
            if t < self.is_target.len() && !self.is_target[t] {
                self.is_target[t] = true;
                self.targets.push(t);
                remaining += 1;
            }
        }
        self.run_until(width, height, &passable, sources, UNREACHABLE, remaining);
        &self.distance
    }

    /// The largest distance the last search gave a cell (`None` when it reached none): the
    /// maximum of its field over the cells that are not [`UNREACHABLE`], read from the cells it
    /// reached instead of the whole grid.
    ///
    /// ```
    /// use lsp_gnn::grid::distance::{DistanceMapper, STRAIGHT};
    /// let mut mapper = DistanceMapper::new();
    /// mapper.distance_field(5, 1, |i| i != 3, &[0]);
    /// assert_eq!(mapper.farthest_reached(), Some(2 * STRAIGHT));
    /// ```
    pub fn farthest_reached(&self) -> Option<u32> {
        self.reached
            .iter()
            .map(|&c| self.distance[c as usize])
            .max()
    }

    /// The field of the last search (empty before the first).
    pub fn last_field(&self) -> &[u32] {
        &self.distance
    }

    /// The field of the last search, keeping no buffers.
    pub fn into_field(self) -> Vec<u32> {
        self.distance
    }

    fn run<F: Fn(usize) -> bool>(
        &mut self,
        width: usize,
        height: usize,
        passable: &F,
        sources: &[usize],
        limit: u32,
    ) {
        self.clear_targets();
        self.run_until(width, height, passable, sources, limit, usize::MAX);
    }

    /// Unflags the last search's targets.
    fn clear_targets(&mut self) {
        for t in self.targets.drain(..) {
            if let Some(flag) = self.is_target.get_mut(t) {
                *flag = false;
            }
        }
    }

    /// Sets `cell`'s distance, remembering it for the next reset.
    #[inline]
    fn reach(&mut self, cell: usize, distance: u32) {
        if self.distance[cell] == UNREACHABLE {
            self.reached.push(cell as u32);
        }
        self.distance[cell] = distance;
    }

    /// Dijkstra; stops early once `targets_left` cells flagged in `is_target` are settled.
    /// Never inlined: inside LSP's large `plan`, V8 compiled this loop about a sixth slower
    /// (docs/performance.md); natively it makes no difference.
    #[inline(never)]
    fn run_until<F: Fn(usize) -> bool>(
        &mut self,
        width: usize,
        height: usize,
        passable: &F,
        sources: &[usize],
        limit: u32,
        mut targets_left: usize,
    ) {
        let n = width * height;
        // Scattered resets beat a fill while the last search reached a small part of the grid.
        if self.distance.len() == n && self.reached.len() < n / 4 {
            for &c in &self.reached {
                self.distance[c as usize] = UNREACHABLE;
            }
        } else {
            self.distance.clear();
            self.distance.resize(n, UNREACHABLE);
        }
        self.reached.clear();
        if self.buckets.len() != BUCKETS {
            self.buckets = vec![Vec::new(); BUCKETS];
        }
        for bucket in &mut self.buckets {
            bucket.clear();
        }
        let mut queued = 0usize;
        // Bit k: bucket k may hold entries (every bucket that does has its bit; set for the two
        // buckets a bucket's moves reach once it pushed anything, cleared once emptied).
        let mut occupied = 0u128;
        let mut pushed = false;
        for &s in sources {
            if s < n && self.distance[s] != 0 {
                self.reach(s, 0);
                self.buckets[0].push(s as u32);
                occupied |= 1;
                queued += 1;
            }
        }
        let mut current = 0u32;
        while queued > 0 {
            let slot = current as usize % BUCKETS;
            while let Some(cell) = self.buckets[slot].pop() {
                queued -= 1;
                let cell = cell as usize;
                if self.distance[cell] != current {
                    continue; // stale entry: a shorter distance was found after it was queued
                }
                if self.is_target.get(cell).copied().unwrap_or(false) {
                    self.is_target[cell] = false;
                    targets_left -= 1;
                    if targets_left == 0 {
                        return;
                    }
                }
                let (x, y) = (cell % width, cell / width);
                if x > 0 && y > 0 && x + 1 < width && y + 1 < height {
                    // Away from the border every neighbour exists. The same moves in the same
                    // order as below (so the same queue and the same field), with each straight
                    // neighbour's passability asked once and reused for the diagonals beside it.
                    let straight = [cell + 1, cell - 1, cell + width, cell - width];
                    let open = straight.map(passable);
                    let candidate = current + STRAIGHT;
                    for (next, is_open) in straight.into_iter().zip(open) {
                        if is_open && candidate < self.distance[next] && candidate <= limit {
                            self.reach(next, candidate);
                            let to = candidate as usize % BUCKETS;
                            self.buckets[to].push(next as u32);
                            pushed = true;
                            queued += 1;
                        }
                    }
                    let candidate = current + DIAGONAL;
                    // (1, 1), (-1, 1), (1, -1), (-1, -1) and the two straight cells each cuts past.
                    let diagonal = [
                        (cell + width + 1, 0, 2),
                        (cell + width - 1, 1, 2),
                        (cell - width + 1, 0, 3),
                        (cell - width - 1, 1, 3),
                    ];
                    for (next, a, b) in diagonal {
                        if open[a]
                            && open[b]
                            && candidate < self.distance[next]
                            && candidate <= limit
                            && passable(next)
                        {
                            self.reach(next, candidate);
                            let to = candidate as usize % BUCKETS;
                            self.buckets[to].push(next as u32);
                            pushed = true;
                            queued += 1;
                        }
                    }
                    continue;
                }
                for &(dx, dy, cost) in &MOVES {
                    let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                    if nx < 0 || ny < 0 || nx as usize >= width || ny as usize >= height {
                        continue;
                    }
                    let next = (cell as i64 + dy * width as i64 + dx) as usize;
                    if !passable(next) {
                        continue;
                    }
                    if dx != 0
                        && dy != 0
                        && !(passable((cell as i64 + dx) as usize)
                            && passable((cell as i64 + dy * width as i64) as usize))
                    {
                        continue;
                    }
                    let candidate = current + cost;
                    if candidate < self.distance[next] && candidate <= limit {
                        self.reach(next, candidate);
                        let to = candidate as usize % BUCKETS;
                        self.buckets[to].push(next as u32);
                        pushed = true;
                        queued += 1;
                    }
                }
            }
            if pushed {
                occupied |= MOVED_TO[slot];
                pushed = false;
            }
            // This bucket is empty now (moves cost less than a full turn of the buckets).
            occupied &= !BUCKET_BIT[slot];
            if queued > 0 {
                current += to_next_occupied(occupied, slot);
            }
        }
    }
}

/// The path that descends `field` from `from` to a cell at distance 0, as row-major indices
/// starting with `from`.
///
/// - `field`: a distance field of a `width × height` grid (from [`DistanceMapper`]);
/// - `passable`: the same passability the field was computed with.
///
/// Each step goes to the neighbour that minimises `field[next] + move cost` (ties: first in
/// [`MOVES`] order), so the path's length equals `field[from]`. Returns `None` when `from` is
/// unreachable or outside the grid.
///
/// ```
/// use lsp_gnn::grid::distance::{descend, DistanceMapper};
/// let mut mapper = DistanceMapper::new();
/// let field = mapper.distance_field(4, 1, |_| true, &[0]).to_vec();
/// assert_eq!(descend(&field, 4, 1, |_| true, 3), Some(vec![3, 2, 1, 0]));
/// ```
pub fn descend(
    field: &[u32],
    width: usize,
    height: usize,
    passable: impl Fn(usize) -> bool,
    from: usize,
) -> Option<Vec<usize>> {
    if from >= field.len() || field[from] == UNREACHABLE || field.len() != width * height {
        return None;
    }
    let mut path = vec![from];
    let mut cell = from;
    while field[cell] != 0 {
        let (x, y) = ((cell % width) as i64, (cell / width) as i64);
        let mut best: Option<(u32, usize)> = None;
        for &(dx, dy, cost) in &MOVES {
            let (nx, ny) = (x + dx, y + dy);
            if nx < 0 || ny < 0 || nx as usize >= width || ny as usize >= height {
                continue;
            }
            let next = ny as usize * width + nx as usize;
            if field[next] == UNREACHABLE {
                continue;
            }
            if dx != 0
                && dy != 0
                && !(passable(y as usize * width + nx as usize)
                    && passable(ny as usize * width + x as usize))
            {
                continue;
            }
            let total = field[next].saturating_add(cost);
            if best.is_none_or(|(b, _)| total < b) {
                best = Some((total, next));
            }
        }
        let (_, next) = best?;
        if field[next] >= field[cell] {
            return None; // not a descent: the field does not belong to this passability
        }
        path.push(next);
        cell = next;
    }
    Some(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_next_occupied_bucket_is_the_first_set_bit_after_the_slot_circularly() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let all = (1u128 << BUCKETS) - 1;
        for trial in 0..2_000 {
            // Sparse and dense masks, a single bit among them.
            let mut occupied = match trial % 3 {
                0 => 1u128 << rng.random_range(0..BUCKETS),
                1 => rng.random::<u128>() & rng.random::<u128>() & rng.random::<u128>() & all,
                _ => rng.random::<u128>() & all,
            };
            let slot = rng.random_range(0..BUCKETS);
            occupied &= !(1u128 << slot);
            if occupied == 0 {
                continue;
            }
            // By hand: walk the buckets after `slot` until a set bit.
            let walked = (1..=BUCKETS as u32)
                .find(|&d| occupied >> ((slot + d as usize) % BUCKETS) & 1 == 1)
                .unwrap();
            assert_eq!(
                to_next_occupied(occupied, slot),
                walked,
                "{occupied:#x} after {slot}"
            );
        }
    }

    /// Brute-force reference: Bellman-Ford relaxation until nothing changes.
    fn bellman_ford(
        width: usize,
        height: usize,
        passable: &dyn Fn(usize) -> bool,
        source: usize,
    ) -> Vec<u32> {
        let n = width * height;
        let mut d = vec![UNREACHABLE; n];
        d[source] = 0;
        loop {
            let mut changed = false;
            for c in 0..n {
                if d[c] == UNREACHABLE {
                    continue;
                }
                let (x, y) = ((c % width) as i64, (c / width) as i64);
                for &(dx, dy, cost) in &MOVES {
                    let (nx, ny) = (x + dx, y + dy);
                    if nx < 0 || ny < 0 || nx as usize >= width || ny as usize >= height {
                        continue;
                    }
                    let m = ny as usize * width + nx as usize;
                    if !passable(m) {
                        continue;
                    }
                    if dx != 0
                        && dy != 0
                        && !(passable(y as usize * width + nx as usize)
                            && passable(ny as usize * width + x as usize))
                    {
                        continue;
                    }
                    if d[c] + cost < d[m] {
                        d[m] = d[c] + cost;
                        changed = true;
                    }
                }
            }
            if !changed {
                return d;
            }
        }
    }

    #[test]
    fn matches_brute_force_on_random_grids() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut mapper = DistanceMapper::new();
        for _ in 0..50 {
            let (w, h) = (rng.random_range(1..12), rng.random_range(1..12));
            let walls: Vec<bool> = (0..w * h).map(|_| rng.random_bool(0.3)).collect();
            let passable = |i: usize| !walls[i];
            let source = rng.random_range(0..w * h);
            let expected = bellman_ford(w, h, &passable, source);
            let field = mapper.distance_field(w, h, passable, &[source]).to_vec();
            assert_eq!(field, expected);
            for (cell, &d) in field.iter().enumerate() {
                if d == UNREACHABLE || !passable(cell) {
                    continue;
                }
                let path =
                    descend(&field, w, h, passable, cell).expect("reachable cell has a path");
                let length: u32 = path
                    .windows(2)
                    .map(|p| {
                        let (a, b) = ((p[0] % w, p[0] / w), (p[1] % w, p[1] / w));
                        if a.0 != b.0 && a.1 != b.1 {
                            DIAGONAL
                        } else {
                            STRAIGHT
                        }
                    })
                    .sum();
                assert_eq!(length, d);
                assert_eq!(*path.last().unwrap(), source);
            }
        }
    }

    #[test]
    fn a_reused_mapper_gives_what_a_fresh_one_gives() {
        // One mapper through a mixed sequence of full, bounded and early-stopping searches on
        // grids of one size and of changing sizes: what an earlier search left behind (its
        // touched cells, its target flags) must never show in a later field.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut reused = DistanceMapper::new();
        let (mut w, mut h) = (20, 15);
        for round in 0..300 {
            if round % 40 == 39 {
                (w, h) = (rng.random_range(1..40), rng.random_range(1..40));
            }
            let density = rng.random_range(0.0..0.6);
            let walls: Vec<bool> = (0..w * h).map(|_| rng.random_bool(density)).collect();
            let passable = |i: usize| !walls[i];
            let sources: Vec<usize> = (0..rng.random_range(1..3))
                .map(|_| rng.random_range(0..w * h))
                .collect();
            let targets: Vec<usize> = (0..rng.random_range(0..4))
                .map(|_| rng.random_range(0..w * h + 2))
                .collect();
            let limit = rng.random_range(0..20 * STRAIGHT);
            let mut fresh = DistanceMapper::new();
            let (got, expected) = match round % 3 {
                0 => (
                    reused.distance_field(w, h, passable, &sources).to_vec(),
                    fresh.distance_field(w, h, passable, &sources).to_vec(),
                ),
                1 => (
                    reused
                        .distance_field_within(w, h, passable, &sources, limit)
                        .to_vec(),
                    fresh
                        .distance_field_within(w, h, passable, &sources, limit)
                        .to_vec(),
                ),
                _ => (
                    reused
                        .distance_field_until(w, h, passable, &sources, &targets)
                        .to_vec(),
                    fresh
                        .distance_field_until(w, h, passable, &sources, &targets)
                        .to_vec(),
                ),
            };
            assert_eq!(got, expected, "round {round}, {w}×{h}");
            // The farthest reached cell, from the reached list, is the maximum of the field.
            let scanned = got.iter().copied().filter(|&d| d != UNREACHABLE).max();
            assert_eq!(reused.farthest_reached(), scanned, "round {round}");
        }
    }

    #[test]
    fn early_exit_is_exact_on_targets_and_their_paths() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let (mut full, mut early) = (DistanceMapper::new(), DistanceMapper::new());
        for _ in 0..50 {
            let (w, h) = (rng.random_range(2..30), rng.random_range(2..30));
            let walls: Vec<bool> = (0..w * h).map(|_| rng.random_bool(0.25)).collect();
            let passable = |i: usize| !walls[i];
            let source = rng.random_range(0..w * h);
            let targets: Vec<usize> = (0..3).map(|_| rng.random_range(0..w * h)).collect();
            let exact = full.distance_field(w, h, passable, &[source]).to_vec();
            let partial = early
                .distance_field_until(w, h, passable, &[source], &targets)
                .to_vec();
            for &t in &targets {
                assert_eq!(partial[t], exact[t]);
                if exact[t] != UNREACHABLE && passable(t) {
                    assert_eq!(
                        descend(&partial, w, h, passable, t),
                        descend(&exact, w, h, passable, t)
                    );
                }
            }
        }
    }

    #[test]
    fn no_corner_cutting_between_diagonal_walls() {
        // . #
        // # .   the two free cells touch only at a corner: unreachable.
        let walls = [false, true, true, false];
        let mut mapper = DistanceMapper::new();
        let field = mapper.distance_field(2, 2, |i| !walls[i], &[0]);
        assert_eq!(field[3], UNREACHABLE);
    }

    #[test]
    fn limit_stops_expansion() {
        let mut mapper = DistanceMapper::new();
        let field = mapper.distance_field_within(10, 1, |_| true, &[0], 3 * STRAIGHT);
        assert_eq!(field[3], 3 * STRAIGHT);
        assert_eq!(field[4], UNREACHABLE);
    }

    #[test]
    fn impassable_source_still_expands() {
        let mut mapper = DistanceMapper::new();
        let field = mapper.distance_field(3, 1, |i| i != 0, &[0]);
        assert_eq!(field[2], 2 * STRAIGHT);
    }
}
