//! A dense 2-D grid of cells and the grid algorithms every stage shares: obstacle inflation and
//! shortest-path distance fields.
//!
//! Coordinates: `x` is the column (grows right), `y` the row (grows down). Cell `(x, y)` covers
//! the square `[x, x+1) × [y, y+1)` in *cell units*; its centre is `(x + 0.5, y + 0.5)`.

pub mod distance;
pub mod incremental;
pub mod inflate;

use glam::Vec2;
use serde::{Deserialize, Serialize};

/// A row-major `width × height` grid.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Grid<T> {
    width: usize,
    height: usize,
    cells: Vec<T>,
}

impl<T: Clone> Grid<T> {
    /// A grid of `width × height` cells, all equal to `fill`.
    pub fn new(width: usize, height: usize, fill: T) -> Self {
        Self {
            width,
            height,
            cells: vec![fill; width * height],
        }
    }
}

impl<T> Grid<T> {
    /// Wraps `cells` (row-major); `None` when the length is not `width * height`.
    pub fn from_cells(width: usize, height: usize, cells: Vec<T>) -> Option<Self> {
        (cells.len() == width * height).then_some(Self {
            width,
            height,
            cells,
        })
    }
    /// Number of columns.
    pub fn width(&self) -> usize {
        self.width
    }
    /// Number of rows.
    pub fn height(&self) -> usize {
        self.height
    }
    /// Number of cells.
    pub fn len(&self) -> usize {
        self.cells.len()
    }
    /// True for a grid without cells.
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }
    /// The cells, row-major.
    pub fn cells(&self) -> &[T] {
        &self.cells
    }
    /// The cells, row-major, mutable.
    pub fn cells_mut(&mut self) -> &mut [T] {
        &mut self.cells
    }
    /// Row-major index of `(x, y)`, or `None` outside the grid.
    pub fn index(&self, x: i64, y: i64) -> Option<usize> {
        (x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height)
            .then(|| y as usize * self.width + x as usize)
    }
    /// `(x, y)` of a row-major index.
    pub fn coords(&self, index: usize) -> (usize, usize) {
        (index % self.width, index / self.width)
    }
    /// The cell containing the point `p` (cell units), or `None` outside the grid.
    pub fn index_of_point(&self, p: Vec2) -> Option<usize> {
        if !p.x.is_finite() || !p.y.is_finite() {
            return None;
        }
        self.index(p.x.floor() as i64, p.y.floor() as i64)
    }
    /// Centre of the cell at `index`, in cell units.
    pub fn center(&self, index: usize) -> Vec2 {
        let (x, y) = self.coords(index);
        Vec2::new(x as f32 + 0.5, y as f32 + 0.5)
    }
    /// The cell at `(x, y)`, or `None` outside the grid.
    pub fn get(&self, x: i64, y: i64) -> Option<&T> {
        self.index(x, y).map(|i| &self.cells[i])
    }
    /// Mutable cell at `(x, y)`, or `None` outside the grid.
    pub fn get_mut(&mut self, x: i64, y: i64) -> Option<&mut T> {
        self.index(x, y).map(|i| &mut self.cells[i])
    }
    /// Applies `f` to every cell, giving a grid of the same shape.
    pub fn map<U>(&self, f: impl FnMut(&T) -> U) -> Grid<U> {
        Grid {
            width: self.width,
            height: self.height,
            cells: self.cells.iter().map(f).collect(),
        }
    }
}

impl<T> std::ops::Index<usize> for Grid<T> {
    type Output = T;
    fn index(&self, index: usize) -> &T {
        &self.cells[index]
    }
}

impl<T> std::ops::IndexMut<usize> for Grid<T> {
    fn index_mut(&mut self, index: usize) -> &mut T {
        &mut self.cells[index]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_and_coords_are_inverse_and_bounded() {
        let g = Grid::new(4, 3, 0u8);
        assert_eq!(g.index(3, 2), Some(11));
        assert_eq!(g.coords(11), (3, 2));
        assert_eq!(g.index(4, 0), None);
        assert_eq!(g.index(-1, 0), None);
        assert_eq!(g.index_of_point(Vec2::new(2.9, 0.1)), Some(2));
        assert_eq!(g.index_of_point(Vec2::new(f32::NAN, 0.1)), None);
        assert_eq!(g.center(5), Vec2::new(1.5, 1.5));
    }

    #[test]
    fn from_cells_checks_length() {
        assert!(Grid::from_cells(2, 2, vec![0u8; 3]).is_none());
        assert!(Grid::from_cells(2, 2, vec![0u8; 4]).is_some());
    }
}
