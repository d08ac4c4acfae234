//! A distance field from one source kept exact while cells turn impassable: what the graph's
//! goal distances need, since a robot's map only ever gains walls.
//!
//! When cells close, only the cells whose every shortest path ran through them change. They are
//! found in order of their old distance (a cell is *affected* when none of its neighbours that
//! still stands gave it its distance), then searched again from the unaffected cells around them
//! (the repair of Ramalingam and Reps for edge deletions). The result equals a fresh
//! [`DistanceMapper::distance_field`] bit for bit; when a cell opens, the grid size changes or
//! the source moves, the field is computed afresh.

use super::distance::{to_next_occupied, DistanceMapper, BUCKET_BIT, DIAGONAL, MOVES, UNREACHABLE};

/// What the repair knows of a cell.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
enum Mark {
    #[default]
    Untouched,
    /// Closed since the last field (and not the source).
    Closed,
    /// Queued for the support check.
    Queued,
    /// Checked: still has a shortest path through cells that stand.
    Supported,
    /// Checked: lost every shortest path; searched again.
    Affected,
}

/// A distance field from one source (see the module documentation).
#[derive(Clone, Debug, Default)]
pub struct IncrementalField {
    width: usize,
    height: usize,
    source: usize,
    passable: Vec<bool>,
    distance: Vec<u32>,
    mark: Vec<Mark>,
    touched: Vec<usize>,
    affected: Vec<usize>,
    queue: SeededQueue,
}

const BUCKETS: usize = DIAGONAL as usize + 1;

/// A monotone priority queue for searches that start from many cells at scattered keys and then
/// only push keys at most [`DIAGONAL`] above the last one popped: the starts sorted, later
/// pushes in circular buckets (Dial's algorithm).
#[derive(Clone, Debug, Default)]
struct SeededQueue {
    seeds: Vec<(u32, usize)>,
    next_seed: usize,
    buckets: Vec<Vec<usize>>,
    queued: usize,
    current: u32,
    /// Bit k: bucket k may hold entries (every bucket that does has its bit).
    occupied: u128,
}

impl SeededQueue {
    /// Empties the queue and makes `seeds` (any order) its first entries.
    fn start(&mut self) {
        self.seeds.sort_unstable();
        self.next_seed = 0;
        self.buckets.resize(BUCKETS, Vec::new());
        self.buckets.iter_mut().for_each(Vec::clear);
        self.queued = 0;
        self.occupied = 0;
        self.current = self.seeds.first().map_or(0, |s| s.0);
    }

    /// Queues `cell` at `key`, which must lie within [`DIAGONAL`] above the last key popped.
    fn push(&mut self, key: u32, cell: usize) {
        debug_assert!(key >= self.current && key - self.current <= DIAGONAL);
        self.put(key, cell);
    }

    fn put(&mut self, key: u32, cell: usize) {
        let slot = key as usize % BUCKETS;
        self.buckets[slot].push(cell);
        self.occupied |= BUCKET_BIT[slot];
        self.queued += 1;
    }

    /// The entry with the smallest key (ties in no particular order).
    fn pop(&mut self) -> Option<(u32, usize)> {
        loop {
            if self.queued == 0 {
                let &(key, _) = self.seeds.get(self.next_seed)?;
                self.current = self.current.max(key);
            }
            while let Some(&(key, cell)) = self
                .seeds
                .get(self.next_seed)
                .filter(|s| s.0 == self.current)
            {
                self.put(key, cell);
                self.next_seed += 1;
            }
            let slot = self.current as usize % BUCKETS;
            if let Some(cell) = self.buckets[slot].pop() {
                self.queued -= 1;
                return Some((self.current, cell));
            }
            // On to the next key with entries: the next full bucket or the next seed.
            self.occupied &= !BUCKET_BIT[slot];
            let mut step = u32::MAX;
            if self.occupied != 0 {
                step = to_next_occupied(self.occupied, slot);
            }
            if let Some(&(key, _)) = self.seeds.get(self.next_seed) {
                step = step.min(key - self.current);
            }
            self.current += step;
        }
    }
}

/// The in-grid neighbours of `cell` as (neighbour, dx, dy, cost), in [`MOVES`] order.
fn neighbours(
    width: usize,
    height: usize,
    cell: usize,
) -> impl Iterator<Item = (usize, i64, i64, u32)> {
    let (x, y) = ((cell % width) as i64, (cell / width) as i64);
    // Away from the border every neighbour exists: one test for the cell, not one per move.
    let interior = x > 0 && y > 0 && x + 1 < width as i64 && y + 1 < height as i64;
    MOVES.iter().filter_map(move |&(dx, dy, cost)| {
        let (nx, ny) = (x + dx, y + dy);
        (interior || (nx >= 0 && ny >= 0 && (nx as usize) < width && (ny as usize) < height))
            .then(|| (ny as usize * width + nx as usize, dx, dy, cost))
    })
}

/// Records a block's changes (`was[k]` against `now(k)`, cells `start + k`): cells that closed go
/// to `closed`, any that opened sets `opened`; `was` is updated.
fn note_changes(
    was: &mut [bool],
    start: usize,
    now: impl Fn(usize) -> bool,
    closed: &mut Vec<usize>,
    opened: &mut bool,
) {
    for (k, was) in was.iter_mut().enumerate() {
        let now = now(k);
        if now != *was {
            if now {
                *opened = true;
            } else {
                closed.push(start + k);
            }
            *was = now;
        }
    }
}

impl IncrementalField {
    /// An empty field; the first call computes it in full.
    pub fn new() -> Self {
        Self::default()
    }

    /// The distances of the last call (empty before the first).
    pub fn distances(&self) -> &[u32] {
        &self.distance
    }

    /// The distances from `source` to every cell of a `width × height` grid passable where
    /// `passable(index)` holds: exactly [`DistanceMapper::distance_field`] with `&[source]`.
    /// Cheap when the only change since the last call is cells that became impassable.
    ///
    /// ```
    /// use lsp_gnn::grid::incremental::IncrementalField;
    /// use lsp_gnn::grid::distance::{STRAIGHT, UNREACHABLE};
    /// let mut field = IncrementalField::new();
    /// assert_eq!(field.field(5, 1, |_| true, 0)[4], 4 * STRAIGHT);
    /// // A wall at 2 cuts the corridor: 3 and 4 are lost, 1 keeps its distance.
    /// let after = field.field(5, 1, |i| i != 2, 0);
    /// assert_eq!((after[1], after[3], after[4]), (STRAIGHT, UNREACHABLE, UNREACHABLE));
    /// ```
    pub fn field(
        &mut self,
        width: usize,
        height: usize,
        passable: impl Fn(usize) -> bool,
        source: usize,
    ) -> &[u32] {
        let n = width * height;
        let same_search = (width, height, source) == (self.width, self.height, self.source)
            && self.distance.len() == n;
        let mut closed = Vec::new();
        let mut opened = false;
        if same_search {
            // Walls are few and new ones fewer: a branch-free test per block of 64 cells, and a
            // cell-by-cell pass only over the blocks where something changed.
            for (block, was) in self.passable.chunks_mut(64).enumerate() {
                let start = block * 64;
                let mut differs = false;
                for (k, &w) in was.iter().enumerate() {
                    differs |= passable(start + k) != w;
                }
                if differs {
                    note_changes(
                        was,
                        start,
                        |k| passable(start + k),
                        &mut closed,
                        &mut opened,
                    );
                }
            }
        }
        self.finish(
            width,
            height,
            passable,
            source,
            same_search && !opened,
            &closed,
        )
    }

    /// [`field`](Self::field) when the caller knows what changed: since the last call, only the
    /// cells in `closed` may have become impassable, and none became passable. Then no cell is
    /// compared; otherwise (the first call, another grid or source) it searches afresh through
    /// `passable`. The same field as [`field`](Self::field) whenever that promise holds.
    pub fn field_closing(
        &mut self,
        width: usize,
        height: usize,
        passable: impl Fn(usize) -> bool,
        source: usize,
        closed: &[usize],
    ) -> &[u32] {
        let n = width * height;
        let same_search = (width, height, source) == (self.width, self.height, self.source)
            && self.distance.len() == n;
        let mut now_closed = Vec::new();
        if same_search {
            for &c in closed {
                if c < n && self.passable[c] && !passable(c) {
                    self.passable[c] = false;
                    now_closed.push(c);
                }
            }
        }
        self.finish(width, height, passable, source, same_search, &now_closed)
    }

    /// [`field`](Self::field) for passability read from one value per cell, `passable(index,
    /// value)`: the same field, with the comparison against the last call's passability running
    /// over contiguous blocks of `cells` (which the compiler vectorises). Cells beyond `cells`
    /// are impassable.
    pub fn field_over<T>(
        &mut self,
        width: usize,
        height: usize,
        cells: &[T],
        passable: impl Fn(usize, &T) -> bool,
        source: usize,
    ) -> &[u32] {
        let n = width * height;
        let same_search = (width, height, source) == (self.width, self.height, self.source)
            && self.distance.len() == n
            && cells.len() == n;
        let mut closed = Vec::new();
        let mut opened = false;
        if same_search {
            for (block, (was, now)) in self
                .passable
                .chunks_mut(64)
                .zip(cells.chunks(64))
                .enumerate()
            {
                let start = block * 64;
                let differs = was
                    .iter()
                    .zip(now)
                    .enumerate()
                    .fold(false, |d, (k, (&w, c))| d | (passable(start + k, c) != w));
                if differs {
                    let now_passable = |k: usize| passable(start + k, &now[k]);
                    note_changes(was, start, now_passable, &mut closed, &mut opened);
                }
            }
        }
        let by_index = |i: usize| cells.get(i).is_some_and(|c| passable(i, c));
        self.finish(
            width,
            height,
            by_index,
            source,
            same_search && !opened,
            &closed,
        )
    }

    /// The field after the passability check: repaired where cells `closed` when `repairable`,
    /// else searched afresh.
    fn finish(
        &mut self,
        width: usize,
        height: usize,
        passable: impl Fn(usize) -> bool,
        source: usize,
        repairable: bool,
        closed: &[usize],
    ) -> &[u32] {
        if !repairable {
            (self.width, self.height, self.source) = (width, height, source);
            self.passable.clear();
            self.passable.extend((0..width * height).map(&passable));
            // A mapper for this search alone: its buffers would double the memory kept.
            let mut mapper = DistanceMapper::new();
            mapper.distance_field(width, height, &passable, &[source]);
            self.distance = mapper.into_field();
        } else {
            // The source keeps distance 0 when it closes, and no shortest path runs past it.
            let closed: Vec<usize> = closed.iter().copied().filter(|&c| c != source).collect();
            if !closed.is_empty() {
                self.repair(&closed);
            }
        }
        &self.distance
    }

    /// Whether the move from `from` by `(dx, dy)` to `to` exists now (the rule of
    /// [`DistanceMapper`]: `to` passable, a diagonal only past two passable cells).
    fn move_allowed(&self, from: usize, dx: i64, dy: i64, to: usize) -> bool {
        self.passable[to]
            && (dx == 0
                || dy == 0
                || (self.passable[(from as i64 + dx) as usize]
                    && self.passable[(from as i64 + dy * self.width as i64) as usize]))
    }

    fn neighbours(&self, cell: usize) -> impl Iterator<Item = (usize, i64, i64, u32)> {
        neighbours(self.width, self.height, cell)
    }

    fn touch(&mut self, cell: usize, mark: Mark) {
        if self.mark[cell] == Mark::Untouched {
            self.touched.push(cell);
        }
        self.mark[cell] = mark;
    }

    /// Whether `next` is a cell whose distance may need checking: reachable, open, not the
    /// source, not seen by the repair yet.
    fn checkable(&self, next: usize) -> bool {
        self.mark[next] == Mark::Untouched
            && self.distance[next] != UNREACHABLE
            && next != self.source
            && self.passable[next]
    }

    fn repair(&mut self, closed: &[usize]) {
        let n = self.distance.len();
        if self.mark.len() != n {
            self.mark = vec![Mark::Untouched; n];
        }
        self.affected.clear();
        // 1. Affected cells, in order of old distance: a cell whose neighbours that stand with
        // one move allowed no longer give it its distance lost every shortest path (all cells
        // nearer than it are decided when it is popped).
        for &c in closed {
            self.touch(c, Mark::Closed);
        }
        // Every neighbour of a closed cell: it may have drawn on it, or on a diagonal past it.
        self.queue.seeds.clear();
        for &c in closed {
            for (next, ..) in neighbours(self.width, self.height, c) {
                if self.checkable(next) {
                    self.touch(next, Mark::Queued);
                    self.queue.seeds.push((self.distance[next], next));
                }
            }
        }
        self.queue.start();
        while let Some((d, cell)) = self.queue.pop() {
            let supported = self.neighbours(cell).any(|(from, dx, dy, cost)| {
                // The move from `from` to `cell` is the reverse of (dx, dy).
                let df = self.distance[from];
                df != UNREACHABLE
                    && !matches!(self.mark[from], Mark::Closed | Mark::Affected)
                    && df + cost == d
                    && self.move_allowed(from, -dx, -dy, cell)
            });
            if supported {
                self.mark[cell] = Mark::Supported;
            } else {
                self.mark[cell] = Mark::Affected;
                self.affected.push(cell);
                // The neighbours that may have drawn on it: exactly one move farther.
                for (next, _, _, cost) in neighbours(self.width, self.height, cell) {
                    if self.checkable(next) && self.distance[next] == d + cost {
                        self.touch(next, Mark::Queued);
                        self.queue.push(d + cost, next);
                    }
                }
            }
        }
        // 2. Closed cells are unreachable; affected ones are searched again (Dijkstra) from the
        // cells around them, whose distances stand.
        for &c in closed {
            self.distance[c] = UNREACHABLE;
        }
        for i in 0..self.affected.len() {
            self.distance[self.affected[i]] = UNREACHABLE;
        }
        self.queue.seeds.clear();
        for &cell in &self.affected {
            let best = self
                .neighbours(cell)
                .filter(|&(from, dx, dy, _)| {
                    self.distance[from] != UNREACHABLE && self.move_allowed(from, -dx, -dy, cell)
                })
                .map(|(from, _, _, cost)| self.distance[from] + cost)
                .min();
            if let Some(best) = best {
                self.queue.seeds.push((best, cell));
            }
        }
        for &(best, cell) in &self.queue.seeds {
            self.distance[cell] = best;
        }
        self.queue.start();
        while let Some((d, cell)) = self.queue.pop() {
            if d != self.distance[cell] {
                continue;
            }
            for (next, dx, dy, cost) in neighbours(self.width, self.height, cell) {
                let candidate = d + cost;
                if candidate < self.distance[next] && self.move_allowed(cell, dx, dy, next) {
                    self.distance[next] = candidate;
                    self.queue.push(candidate, next);
                }
            }
        }
        for &c in &self.touched {
            self.mark[c] = Mark::Untouched;
        }
        self.touched.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::distance::STRAIGHT;
    use rand::{Rng, SeedableRng};

    /// Walls are added a few at a time (sometimes on the source, sometimes a whole line that
    /// splits the grid); after each batch the kept field must equal a fresh one.
    #[test]
    fn closing_cells_gives_the_field_a_fresh_search_gives() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut fresh = DistanceMapper::new();
        for _ in 0..60 {
            let (w, h) = (rng.random_range(1..16), rng.random_range(1..16));
            let mut walls: Vec<bool> = (0..w * h).map(|_| rng.random_bool(0.15)).collect();
            let source = rng.random_range(0..w * h);
            let mut kept = IncrementalField::new();
            for _ in 0..12 {
                match rng.random_range(0..4) {
                    0 => walls[source] = true,
                    1 => {
                        let x = rng.random_range(0..w);
                        for y in 0..h {
                            walls[y * w + x] = true;
                        }
                    }
                    _ => {
                        for _ in 0..rng.random_range(1..4) {
                            walls[rng.random_range(0..w * h)] = true;
                        }
                    }
                }
                let expected = fresh
                    .distance_field(w, h, |i| !walls[i], &[source])
                    .to_vec();
                assert_eq!(kept.field(w, h, |i| !walls[i], source), &expected[..]);
            }
        }
    }

    /// `field_closing` is `field` when told every cell that closed (and some twice or already
    /// closed).
    #[test]
    fn field_closing_gives_what_field_gives_when_told_every_closed_cell() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for _ in 0..40 {
            let (w, h) = (rng.random_range(1..40), rng.random_range(1..40));
            let mut walls: Vec<bool> = (0..w * h).map(|_| rng.random_bool(0.15)).collect();
            let source = rng.random_range(0..w * h);
            let (mut told, mut scanned) = (IncrementalField::new(), IncrementalField::new());
            for _ in 0..12 {
                // New walls only, a few of them listed twice or already walls.
                let mut closed = Vec::new();
                for _ in 0..rng.random_range(0..8) {
                    let cell = rng.random_range(0..w * h);
                    walls[cell] = true;
                    closed.push(cell);
                    if rng.random_bool(0.2) {
                        closed.push(cell);
                    }
                }
                let expected = scanned.field(w, h, |i| !walls[i], source).to_vec();
                let got = told.field_closing(w, h, |i| !walls[i], source, &closed);
                assert_eq!(got, &expected[..], "{w} × {h}");
            }
        }
    }

    /// `field_over` is `field` with passability read from a slice: the same fields along
    /// random sequences of closing and opening cells, on grids of several 64-cell blocks.
    #[test]
    fn field_over_a_slice_gives_what_field_gives() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for _ in 0..40 {
            let (w, h) = (rng.random_range(1..40), rng.random_range(1..40));
            let mut walls: Vec<bool> = (0..w * h).map(|_| rng.random_bool(0.15)).collect();
            let source = rng.random_range(0..w * h);
            let (mut by_closure, mut by_slice) = (IncrementalField::new(), IncrementalField::new());
            for _ in 0..12 {
                let cell = rng.random_range(0..w * h);
                walls[cell] = rng.random_bool(0.8);
                let expected = by_closure.field(w, h, |i| !walls[i], source).to_vec();
                let got = by_slice.field_over(w, h, &walls, |_, &wall| !wall, source);
                assert_eq!(got, &expected[..], "{w} × {h}");
            }
            // A slice shorter than the grid: the missing cells are impassable.
            let short = by_slice.field_over(w, h, &walls[..w * h - 1], |_, &wall| !wall, source);
            let mut closed = walls.clone();
            closed[w * h - 1] = true;
            assert_eq!(short, by_closure.field(w, h, |i| !closed[i], source));
        }
    }

    /// A diagonal move lost because a cell beside it closed (both ends still open) counts too.
    #[test]
    fn a_diagonal_cut_off_by_a_new_wall_is_repaired() {
        // 2×2: source top-left; the bottom-right cell is reached diagonally, then only around.
        let mut kept = IncrementalField::new();
        assert_eq!(kept.field(2, 2, |_| true, 0)[3], DIAGONAL);
        let after = kept.field(2, 2, |i| i != 1, 0).to_vec();
        assert_eq!(after[3], 2 * STRAIGHT);
        assert_eq!(after[1], UNREACHABLE);
    }

    /// Opening a cell, a new size or a new source is answered with a fresh field.
    #[test]
    fn opened_cells_a_new_size_or_source_start_afresh() {
        let mut fresh = DistanceMapper::new();
        let mut kept = IncrementalField::new();
        let wall_at = |c: usize| move |i: usize| i != c;
        kept.field(6, 4, wall_at(8), 0);
        assert_eq!(
            kept.field(6, 4, wall_at(9), 0),
            fresh.distance_field(6, 4, wall_at(9), &[0])
        );
        assert_eq!(
            kept.field(6, 4, wall_at(9), 23),
            fresh.distance_field(6, 4, wall_at(9), &[23])
        );
        assert_eq!(
            kept.field(4, 6, wall_at(9), 23),
            fresh.distance_field(4, 6, wall_at(9), &[23])
        );
    }
}
