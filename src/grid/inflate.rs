//! Obstacle inflation: the cells a disc-shaped robot of a given radius cannot have its centre in.
//!
//! A cell is blocked when its centre lies within `radius` (cell units, inclusive) of the centre of
//! an obstacle cell. Planning a point through the unblocked cells is planning the disc through
//! the map.

/// The `(dx, dy)` offsets of the cells whose centres are within `radius` of a cell's centre.
///
/// ```
/// use lsp_gnn::grid::inflate::disc_offsets;
/// // 0.75 m at 0.4 m per cell = 1.875 cells: the 3×3 block around the cell.
/// assert_eq!(disc_offsets(1.875).len(), 9);
/// assert_eq!(disc_offsets(0.0), vec![(0, 0)]);
/// assert_eq!(disc_offsets(2.0).len(), 13);
/// ```
pub fn disc_offsets(radius: f32) -> Vec<(i64, i64)> {
    let radius = if radius.is_finite() {
        radius.max(0.0)
    } else {
        0.0
    };
    let r = radius.floor() as i64;
    let r2 = radius * radius;
    let mut offsets = Vec::new();
    for dy in -r..=r {
        for dx in -r..=r {
            if (dx * dx + dy * dy) as f32 <= r2 {
                offsets.push((dx, dy));
            }
        }
    }
    offsets
}

/// Incrementally maintained inflation of a set of obstacle cells.
#[derive(Clone, Debug)]
pub struct Inflation {
    width: usize,
    height: usize,
    offsets: Vec<(i64, i64)>,
    blocked: Vec<bool>,
}

impl Inflation {
    /// No obstacles yet on a `width × height` grid, for a robot of `radius` cells.
    pub fn new(width: usize, height: usize, radius: f32) -> Self {
        Self {
            width,
            height,
            offsets: disc_offsets(radius),
            blocked: vec![false; width * height],
        }
    }

    /// The inflation of every cell for which `is_obstacle(index)` holds.
    ///
    /// ```
    /// use lsp_gnn::grid::inflate::Inflation;
    /// // One obstacle in the middle of a 5×5 grid, radius 1.5: the 3×3 around it is blocked.
    /// let inflation = Inflation::of(5, 5, 1.5, |i| i == 12);
    /// assert_eq!(inflation.blocked().iter().filter(|&&b| b).count(), 9);
    /// assert!(inflation.is_blocked(6) && !inflation.is_blocked(2));
    /// ```
    pub fn of(
        width: usize,
        height: usize,
        radius: f32,
        is_obstacle: impl Fn(usize) -> bool,
    ) -> Self {
        let mut inflation = Self::new(width, height, radius);
        for cell in 0..width * height {
            if is_obstacle(cell) {
                inflation.add_obstacle(cell);
            }
        }
        inflation
    }

    /// Marks the disc around the obstacle at `cell` (row-major) as blocked.
    pub fn add_obstacle(&mut self, cell: usize) {
        self.add_obstacle_reporting(cell, |_| {});
    }

    /// [`add_obstacle`](Self::add_obstacle), telling `newly_blocked` each cell it blocks that
    /// was not blocked before.
    pub fn add_obstacle_reporting(&mut self, cell: usize, mut newly_blocked: impl FnMut(usize)) {
        if cell >= self.blocked.len() {
            return;
        }
        let (x, y) = ((cell % self.width) as i64, (cell / self.width) as i64);
        for &(dx, dy) in &self.offsets {
            let (nx, ny) = (x + dx, y + dy);
            if nx >= 0 && ny >= 0 && (nx as usize) < self.width && (ny as usize) < self.height {
                let i = ny as usize * self.width + nx as usize;
                if !self.blocked[i] {
                    self.blocked[i] = true;
                    newly_blocked(i);
                }
            }
        }
    }

    /// True when a robot centred in `cell` would overlap an obstacle.
    pub fn is_blocked(&self, cell: usize) -> bool {
        self.blocked.get(cell).copied().unwrap_or(true)
    }

    /// The blocked flags, row-major.
    pub fn blocked(&self) -> &[bool] {
        &self.blocked
    }
}
