//! Frontiers and subgoals (paper §IV). A *frontier cell* is an unknown cell 8-adjacent to observed
//! free space that the robot can reach; 8-connected frontier cells that border the same kind of
//! space (room, blue paint, or other: [`side`]) form one *frontier*, and fragments of fewer than
//! 4 cells join the frontier within 2 cells (Chebyshev) of them, so 1–2 cell gaps do not leave
//! stray subgoals; each frontier is one *subgoal*, placed at
//! its reachable cell nearest the frontier's mean. Subgoals keep their id while their frontier
//! persists.
//!
//! ```text
//!   # # # # #      . free (observed)   ? unknown   # wall
//!   # . . ? ?      the unknown cells (3,1), (3,2), (3,3) touch free space: one frontier,
//!   # . . ? ?      whose subgoal is (3,2), the cell nearest the frontier's mean.
//!   # . . ? ?
//!   # # # # #
//! ```

use crate::env::{Cell, SemanticClass};
use crate::grid::distance::{DIAGONAL, MOVES, STRAIGHT, UNREACHABLE};
use crate::grid::Grid;
use glam::Vec2;
use serde::{Deserialize, Serialize};

/// How far apart (Chebyshev, cells) a fragment of a frontier may be and still join it.
pub const GROUPING_GAP: i64 = 2;
/// Frontier components smaller than this join a neighbour across a gap (see [`group`]).
pub const SMALL_FRONTIER: usize = 4;

/// One subgoal: a frontier the robot can leave known space through.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Subgoal {
    /// Stable identity across steps while the frontier persists.
    pub id: u32,
    /// Row-major index of the representative cell.
    pub cell: usize,
    /// Centre of the representative cell (cell units).
    pub point: Vec2,
    /// Every frontier cell of the group, row-major.
    pub cells: Vec<usize>,
    /// Travel distance from the robot to the representative cell through known space (integer
    /// distance units, see `grid::distance`).
    pub robot_distance: u32,
}

/// Frontier cells of `partial`: unknown, with an observed free 8-neighbour.
pub fn frontier_cells(partial: &Grid<Cell>) -> Vec<usize> {
    let (w, h) = (partial.width() as i64, partial.height() as i64);
    let mut out = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            if partial[i] != Cell::Unknown {
                continue;
            }
            let touches_free = MOVES
                .iter()
                .any(|&(dx, dy, _)| partial.get(x + dx, y + dy).is_some_and(|c| c.is_free()));
            if touches_free {
                out.push(i);
            }
        }
    }
    out
}

/// The frontier cells of a partial map, kept up to date from the cells each observation reveals
/// (a partial map only ever gains cells): a frontier cell stays one until it is revealed, and new
/// ones can only be unknown neighbours of newly revealed free cells.
#[derive(Clone, Debug, Default)]
pub struct FrontierSet {
    is_frontier: Vec<bool>,
    cells: Vec<usize>,
}

impl FrontierSet {
    /// An empty set (the first [`update`](Self::update) sizes it).
    pub fn new() -> Self {
        Self::default()
    }

    /// The frontier cells as of the last update, ascending.
    pub fn cells(&self) -> &[usize] {
        &self.cells
    }

    /// Applies the cells revealed since the last update; returns the frontier cells, ascending.
    pub fn update(&mut self, partial: &Grid<Cell>, newly_revealed: &[usize]) -> &[usize] {
        let (w, h) = (partial.width() as i64, partial.height() as i64);
        if self.is_frontier.len() != partial.len() {
            self.is_frontier = vec![false; partial.len()];
            self.cells.clear();
            for c in frontier_cells(partial) {
                self.is_frontier[c] = true;
                self.cells.push(c);
            }
            return &self.cells;
        }
        let mut changed = false;
        for &c in newly_revealed {
            if self.is_frontier[c] {
                self.is_frontier[c] = false;
                changed = true;
            }
            if !partial[c].is_free() {
                continue;
            }
            let (x, y) = ((c as i64) % w, (c as i64) / w);
            for &(dx, dy, _) in &MOVES {
                let (nx, ny) = (x + dx, y + dy);
                if nx < 0 || ny < 0 || nx >= w || ny >= h {
                    continue;
                }
                let n = (ny * w + nx) as usize;
                if partial[n] == Cell::Unknown && !self.is_frontier[n] {
                    self.is_frontier[n] = true;
                    self.cells.push(n);
                    changed = true;
                }
            }
        }
        if changed {
            let flags = &self.is_frontier;
            self.cells.retain(|&c| flags[c]);
            self.cells.sort_unstable();
        }
        &self.cells
    }
}

/// Distance from the robot into frontier cell `cell`: the best neighbour's distance in
/// `robot_field` (computed over cells where `passable` holds) plus the move into the cell. A
/// diagonal move needs both cells it cuts past passable (or `cell` itself), as in
/// `grid::distance`, so the result equals a distance field that admits `cell` as a target.
pub fn entry_distance(
    robot_field: &[u32],
    width: usize,
    height: usize,
    cell: usize,
    passable: impl Fn(usize) -> bool,
) -> u32 {
    let (x, y) = ((cell % width) as i64, (cell / width) as i64);
    let open = |cx: i64, cy: i64| {
        let i = cy as usize * width + cx as usize;
        i == cell || passable(i)
    };
    let mut best = UNREACHABLE;
    for &(dx, dy, cost) in &MOVES {
        let (nx, ny) = (x + dx, y + dy);
        if nx < 0 || ny < 0 || nx as usize >= width || ny as usize >= height {
            continue;
        }
        if dx != 0 && dy != 0 && !(open(nx, y) && open(x, ny)) {
            continue;
        }
        let d = robot_field[ny as usize * width + nx as usize];
        if d != UNREACHABLE {
            best = best.min(d + cost);
        }
    }
    best
}

/// How frontier cells form frontiers ([`group`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Grouping {
    /// 8-connected cells on the same [`side`]: what the planners use.
    #[default]
    BySide,
    /// 8-connected cells whatever they border: the grouping before 2026-12-24, which the
    /// committed models' training data had (`lsp-gnn gen-data --grouping connected`).
    Connected,
}

/// Tracks subgoals across steps, handing out stable ids.
#[derive(Clone, Debug, Default)]
pub struct SubgoalTracker {
    previous: Vec<Subgoal>,
    next_id: u32,
    grouping: Grouping,
    /// [`group_with`]'s per-cell labels, kept between updates.
    labels: Vec<u32>,
}

impl SubgoalTracker {
    /// A tracker that has seen no subgoals.
    pub fn new() -> Self {
        Self::default()
    }

    /// A tracker that groups frontier cells the way `grouping` says.
    pub fn with_grouping(grouping: Grouping) -> Self {
        Self {
            grouping,
            ..Self::default()
        }
    }

    /// The subgoals of `partial` for a robot whose distance field `robot_field` was computed
    /// over the cells where `passable` holds. Groups none of whose cells can be entered are
    /// dropped. Order: by id.
    pub fn update(
        &mut self,
        partial: &Grid<Cell>,
        robot_field: &[u32],
        passable: impl Fn(usize) -> bool,
    ) -> Vec<Subgoal> {
        let cells = frontier_cells(partial);
        self.update_with(partial, &cells, robot_field, passable)
    }

    /// Like [`update`](Self::update) with the frontier cells given (e.g. from a [`FrontierSet`]).
    pub fn update_with(
        &mut self,
        partial: &Grid<Cell>,
        cells: &[usize],
        robot_field: &[u32],
        passable: impl Fn(usize) -> bool,
    ) -> Vec<Subgoal> {
        let (w, h) = (partial.width(), partial.height());
        let groups = match self.grouping {
            Grouping::BySide => group_with(cells, w, h, |c| side(partial, c), &mut self.labels),
            Grouping::Connected => group_with(cells, w, h, |_| OTHER_SIDE, &mut self.labels),
        };
        let mut found: Vec<Subgoal> = Vec::new();
        for group in groups {
            let mean = group
                .iter()
                .fold(Vec2::ZERO, |acc, &c| acc + partial.center(c))
                / group.len() as f32;
            let mut best: Option<(f32, usize, u32)> = None;
            for &c in &group {
                let d = entry_distance(robot_field, w, h, c, &passable);
                if d == UNREACHABLE {
                    continue;
                }
                let off = partial.center(c).distance_squared(mean);
                if best.is_none_or(|(b, bc, _)| off < b || (off == b && c < bc)) {
                    best = Some((off, c, d));
                }
            }
            if let Some((_, cell, robot_distance)) = best {
                found.push(Subgoal {
                    id: 0,
                    cell,
                    point: partial.center(cell),
                    cells: group,
                    robot_distance,
                });
            }
        }
        self.assign_ids(&mut found);
        found.sort_by_key(|s| s.id);
        self.previous = found.clone();
        found
    }

    /// Gives each new subgoal the id of the previous subgoal sharing most frontier cells with it
    /// (or, failing that, the nearest previous one within 4 cells); others get fresh ids.
    fn assign_ids(&mut self, found: &mut [Subgoal]) {
        let mut taken = vec![false; self.previous.len()];
        let mut candidates: Vec<(i64, usize, usize)> = Vec::new();
        for (n, s) in found.iter().enumerate() {
            for (p, old) in self.previous.iter().enumerate() {
                let shared = count_shared(&s.cells, &old.cells);
                if shared > 0 {
                    candidates.push((-(shared as i64) * 1000, n, p));
                } else {
                    let d = s.point.distance(old.point);
                    if d <= 4.0 {
                        candidates.push(((d * 10.0) as i64, n, p));
                    }
                }
            }
        }
        candidates.sort();
        let mut assigned = vec![false; found.len()];
        for (_, n, p) in candidates {
            if !assigned[n] && !taken[p] {
                found[n].id = self.previous[p].id;
                assigned[n] = true;
                taken[p] = true;
            }
        }
        for (n, s) in found.iter_mut().enumerate() {
            if !assigned[n] {
                s.id = self.next_id;
                self.next_id += 1;
            }
        }
    }
}

fn count_shared(a: &[usize], b: &[usize]) -> usize {
    // Both sorted ascending (cells come from a row-major scan).
    match (a.first(), a.last(), b.first(), b.last()) {
        (Some(&a0), Some(&a1), Some(&b0), Some(&b1)) if a1 >= b0 && b1 >= a0 => {}
        _ => return 0, // disjoint ranges (or an empty list) share nothing
    }
    let (mut i, mut j, mut n) = (0, 0, 0);
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => {
                n += 1;
                i += 1;
                j += 1;
            }
        }
    }
    n
}

/// Which side of known space a frontier cell borders: the class channel (room or red, blue,
/// other — the GNN's, `graph::features::class_one_hot`) most of its observed free 8-neighbours
/// have, ties to the lower channel; `OTHER_SIDE` with none.
pub fn side(partial: &Grid<Cell>, cell: usize) -> u8 {
    let w = partial.width() as i64;
    let (x, y) = ((cell as i64) % w, (cell as i64) / w);
    let mut count = [0u8; 3];
    for &(dx, dy, _) in MOVES.iter() {
        if let Some(Cell::Free(class)) = partial.get(x + dx, y + dy) {
            count[channel(*class) as usize] += 1;
        }
    }
    let best = *count.iter().max().expect("three channels");
    if best == 0 {
        return OTHER_SIDE;
    }
    count
        .iter()
        .position(|&n| n == best)
        .expect("the maximum is there") as u8
}

/// The side given to a frontier cell with no observed free neighbour.
const OTHER_SIDE: u8 = 2;

fn channel(class: SemanticClass) -> u8 {
    match class {
        SemanticClass::Room | SemanticClass::Red => 0,
        SemanticClass::Blue => 1,
        SemanticClass::Hallway | SemanticClass::Door => OTHER_SIDE,
    }
}

/// Groups `cells` (row-major, ascending) into frontiers: 8-connected components of cells on the
/// same side (`side(c)`: where a hallway's end meets a room's doorway, the two stay two subgoals
/// rather than one that reads as the room), then each small component (fewer than
/// [`SMALL_FRONTIER`] cells: a fragment cut off by a 1–2 cell gap) joins the component of the
/// nearest other cell within [`GROUPING_GAP`] (Chebyshev), one on its own side first. Large
/// components never join each other across a gap: where a hallway's frontier ends a cell or two
/// from a door's (at a wall corner), they stay two subgoals instead of one placed in the door.
/// Each group is sorted ascending.
pub fn group(
    cells: &[usize],
    width: usize,
    height: usize,
    side: impl Fn(usize) -> u8,
) -> Vec<Vec<usize>> {
    group_with(cells, width, height, side, &mut Vec::new())
}

/// Calls `visit` on the cells within Chebyshev distance `r` of `c` (itself included), row by row.
fn for_each_within(c: usize, r: usize, width: usize, height: usize, mut visit: impl FnMut(usize)) {
    let (x, y) = (c % width, c / width);
    let columns = x.saturating_sub(r)..=(x + r).min(width - 1);
    for ny in y.saturating_sub(r)..=(y + r).min(height - 1) {
        for nx in columns.clone() {
            visit(ny * width + nx);
        }
    }
}

/// [`group`] with the per-cell labels in `label`: all `u32::MAX` between calls (so only the
/// frontier cells are reset, not the grid); resized when the grid size changes.
fn group_with(
    cells: &[usize],
    width: usize,
    height: usize,
    side: impl Fn(usize) -> u8,
    label: &mut Vec<u32>,
) -> Vec<Vec<usize>> {
    if label.len() != width * height {
        label.clear();
        label.resize(width * height, u32::MAX);
    }
    let mut components: Vec<Vec<usize>> = Vec::new();
    let mut sides: Vec<u8> = Vec::new();
    let mut stack = Vec::new();
    for &c in cells {
        label[c] = u32::MAX - 1; // a frontier cell not yet in a component
    }
    for &start in cells {
        if label[start] != u32::MAX - 1 {
            continue;
        }
        let id = components.len() as u32;
        let own = side(start);
        let mut members = vec![];
        label[start] = id;
        stack.push(start);
        while let Some(c) = stack.pop() {
            members.push(c);
            for_each_within(c, 1, width, height, |n| {
                if label[n] == u32::MAX - 1 && side(n) == own {
                    label[n] = id;
                    stack.push(n);
                }
            });
        }
        sides.push(own);
        components.push(members);
    }
    // Small components join the component of their nearest cell across a gap (union-find, so
    // chains of fragments end up together).
    let mut parent: Vec<usize> = (0..components.len()).collect();
    fn root(parent: &mut [usize], mut k: usize) -> usize {
        while parent[k] != k {
            parent[k] = parent[parent[k]];
            k = parent[k];
        }
        k
    }
    for (k, component) in components.iter().enumerate() {
        if component.len() >= SMALL_FRONTIER {
            continue;
        }
        // (other side?, distance, component): its own side first, then the nearest.
        let mut best: Option<(bool, i64, usize)> = None;
        for &c in component {
            let (x, y) = ((c % width) as i64, (c / width) as i64);
            for_each_within(c, GROUPING_GAP as usize, width, height, |n| {
                let other = label[n];
                if other < u32::MAX - 1 && other as usize != k {
                    let d = (n % width) as i64 - x;
                    let e = (n / width) as i64 - y;
                    let key = (
                        sides[other as usize] != sides[k],
                        d.abs().max(e.abs()),
                        other as usize,
                    );
                    if best.is_none_or(|b| key < b) {
                        best = Some(key);
                    }
                }
            });
        }
        if let Some((_, _, other)) = best {
            let (a, b) = (root(&mut parent, k), root(&mut parent, other));
            parent[a.max(b)] = a.min(b);
        }
    }
    let mut merged: Vec<Vec<usize>> = vec![Vec::new(); components.len()];
    for (k, part) in components.into_iter().enumerate() {
        merged[root(&mut parent, k)].extend(part);
    }
    let mut groups: Vec<Vec<usize>> = merged.into_iter().filter(|g| !g.is_empty()).collect();
    for g in &mut groups {
        g.sort_unstable();
    }
    groups.sort_by_key(|g| g[0]);
    for &c in cells {
        label[c] = u32::MAX;
    }
    groups
}

/// Integer move cost between adjacent cells `a` and `b` (straight or diagonal).
pub fn step_cost(a: usize, b: usize, width: usize) -> u32 {
    if a % width != b % width && a / width != b / width {
        DIAGONAL
    } else {
        STRAIGHT
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::map_json::char_cell;
    use crate::grid::distance::DistanceMapper;

    fn grid(rows: &[&str]) -> Grid<Cell> {
        let cells = rows
            .iter()
            .flat_map(|r| r.chars().map(|c| char_cell(c).unwrap()))
            .collect();
        Grid::from_cells(rows[0].len(), rows.len(), cells).unwrap()
    }

    fn open_field(g: &Grid<Cell>, from: usize) -> Vec<u32> {
        // (tests pass `|i| g[i].is_free()` as the passability to `update`)
        DistanceMapper::new()
            .distance_field(g.width(), g.height(), |i| g[i].is_free(), &[from])
            .to_vec()
    }

    #[test]
    fn the_doc_example() {
        let g = grid(&["#####", "#..??", "#..??", "#..??", "#####"]);
        assert_eq!(frontier_cells(&g), vec![8, 13, 18]);
        let field = open_field(&g, 6);
        let subgoals = SubgoalTracker::new().update(&g, &field, |i| g[i].is_free());
        assert_eq!(subgoals.len(), 1);
        assert_eq!(subgoals[0].cell, g.index(3, 2).unwrap());
        assert_eq!(subgoals[0].cells, vec![8, 13, 18]);
        // From (1,1): two steps right-down-ish: (1,1)->(2,2)? no: (1,1)->(2,1)->(3,2) = 70 + 99.
        assert_eq!(subgoals[0].robot_distance, STRAIGHT + DIAGONAL);
    }

    #[test]
    fn long_frontiers_stay_apart_across_a_gap_fragments_join() {
        let w = 12;
        let at = |x: usize, y: usize| y * w + x;
        // A hallway's frontier (x = 8, y = 0..6) ends two cells from a door's (y = 7, x = 2..7):
        // two frontiers. A 2-cell fragment (x = 10, y = 2..4) one cell off the first joins it.
        let mut cells: Vec<usize> = (0..6)
            .map(|y| at(8, y))
            .chain((2..7).map(|x| at(x, 7)))
            .chain([at(10, 2), at(10, 3)])
            .collect();
        cells.sort_unstable();
        let groups = group(&cells, w, 10, |_| OTHER_SIDE);
        assert_eq!(groups.len(), 2, "{groups:?}");
        let hallway = groups.iter().find(|g| g.contains(&at(8, 0))).unwrap();
        assert!(
            hallway.contains(&at(10, 2))
                && hallway.contains(&at(10, 3))
                && !hallway.contains(&at(6, 7))
        );
        assert_eq!(hallway.len(), 8);
    }

    #[test]
    fn a_hallways_end_and_a_rooms_doorway_are_two_subgoals() {
        // The hallway (x 0..4) ends in unknown space at x = 5; a room's doorway (r at (4,5))
        // opens beside that end, its frontier 8-connected to the hallway's.
        let g = grid(&[
            "########", ".....???", ".....???", ".....???", ".....???", "####r???", "###?????",
            "########",
        ]);
        let at = |x: i64, y: i64| g.index(x, y).unwrap();
        let cells = frontier_cells(&g);
        assert_eq!(
            group(&cells, 8, 8, |_| OTHER_SIDE).len(),
            1,
            "one 8-connected frontier"
        );
        assert_eq!(side(&g, at(5, 2)), OTHER_SIDE);
        // (5,5) touches the hallway's (4,4) and the doorway's (4,5): a tie, the room's side.
        assert_eq!((side(&g, at(5, 5)), side(&g, at(4, 6))), (0, 0));
        let field = open_field(&g, at(0, 2));
        let subgoals = SubgoalTracker::new().update(&g, &field, |i| g[i].is_free());
        let groups: Vec<&Vec<usize>> = subgoals.iter().map(|s| &s.cells).collect();
        let hallway: Vec<usize> = (1..5).map(|y| at(5, y)).collect();
        let room = vec![at(5, 5), at(3, 6), at(4, 6), at(5, 6)];
        assert_eq!(groups.len(), 2, "{groups:?}");
        assert!(
            groups.contains(&&hallway) && groups.contains(&&room),
            "{groups:?}"
        );
    }

    #[test]
    fn two_frontiers_and_small_gaps() {
        // Unknown on both ends of a corridor: two subgoals. A single wall cell inside one
        // frontier (a 1-cell gap) does not split it.
        let g = grid(&["#######", "?.....?", "#.....#", "?.....?", "#######"]);
        let field = open_field(&g, g.index(3, 2).unwrap());
        let subgoals = SubgoalTracker::new().update(&g, &field, |i| g[i].is_free());
        assert_eq!(subgoals.len(), 2, "{subgoals:?}");
        assert!(
            subgoals.iter().all(|s| s.cells.len() == 2),
            "each end's two cells form one frontier"
        );
    }

    #[test]
    fn unreachable_frontiers_are_not_subgoals() {
        // The right room's unknown cell touches free space the robot cannot reach.
        let g = grid(&["#######", "#..#.?#", "#######"]);
        let field = open_field(&g, g.index(1, 1).unwrap());
        assert_eq!(frontier_cells(&g), vec![g.index(5, 1).unwrap()]);
        assert!(SubgoalTracker::new()
            .update(&g, &field, |i| g[i].is_free())
            .is_empty());
    }

    #[test]
    fn incremental_frontier_set_matches_a_full_scan_along_trials() {
        use crate::env::EnvKind;
        use crate::plan::PlannerKind;
        use crate::sim::SimConfig;
        use crate::trial::Trial;
        for kind in EnvKind::SYNTHETIC {
            let mut trial = Trial::new(
                kind.generate(1).unwrap(),
                PlannerKind::Optimistic,
                SimConfig::default(),
            )
            .unwrap();
            let mut set = FrontierSet::new();
            for _ in 0..60 {
                let partial = trial.partial();
                assert_eq!(
                    set.update(&partial.grid, &partial.newly_revealed),
                    frontier_cells(&partial.grid).as_slice()
                );
                trial.step();
            }
        }
    }

    #[test]
    fn ids_persist_while_the_frontier_persists() {
        let mut tracker = SubgoalTracker::new();
        let a = grid(&["#########", "#....????", "#....????", "#########"]);
        let first = tracker.update(&a, &open_field(&a, a.index(1, 1).unwrap()), |i| {
            a[i].is_free()
        });
        // The robot saw one column further: the frontier moved by one cell.
        let b = grid(&["#########", "#.....???", "#.....???", "#########"]);
        let second = tracker.update(&b, &open_field(&b, b.index(1, 1).unwrap()), |i| {
            b[i].is_free()
        });
        assert_eq!(first.len(), 1);
        assert_eq!(second.len(), 1);
        assert_eq!(first[0].id, second[0].id);
        // A new, separate frontier gets a new id.
        let c = grid(&["##?######", "#.....???", "#.....???", "#########"]);
        let third = tracker.update(&c, &open_field(&c, c.index(1, 1).unwrap()), |i| {
            c[i].is_free()
        });
        assert_eq!(third.len(), 2);
        assert!(third.iter().any(|s| s.id == first[0].id));
        assert!(third.iter().any(|s| s.id != first[0].id));
    }
}
