//! The simulated robot: its configuration, the laser that reveals the map, and its partial map.

pub mod laser;

use crate::env::{Cell, World, DEFAULT_INFLATION_M};
use crate::grid::Grid;
use glam::Vec2;
use serde::{Deserialize, Serialize};

/// Robot and trial parameters, in metres where physical.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimConfig {
    /// Laser beams over 360°.
    pub beams: u32,
    /// Laser range, metres.
    pub range_m: f32,
    /// Distance moved per step, metres (1.8 cells at 0.4 m).
    pub step_m: f32,
    /// Robot radius by which walls are inflated for planning, metres.
    pub inflation_m: f32,
    /// A trial fails once it has travelled this many times the known shortest path plus two
    /// tours of the floor ([`crate::trial::tour_cells`]). It catches endless loops; it is no
    /// quality bar: LSP fed random predictions may tour most of a building.
    pub budget_factor: f64,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            beams: 1024,
            range_m: 12.0,
            step_m: 0.72,
            inflation_m: DEFAULT_INFLATION_M,
            budget_factor: 30.0,
        }
    }
}

impl SimConfig {
    /// The field names, as files and JS objects spell them.
    pub const FIELDS: [&'static str; 5] =
        ["beams", "range_m", "step_m", "inflation_m", "budget_factor"];

    /// Checks every field is a sane positive number; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("{name} must be a positive finite number, got {v}"))
            }
        };
        positive("range_m", self.range_m as f64)?;
        positive("step_m", self.step_m as f64)?;
        positive("budget_factor", self.budget_factor)?;
        if !(self.inflation_m.is_finite() && self.inflation_m >= 0.0) {
            return Err(format!(
                "inflation_m must be a non-negative finite number, got {}",
                self.inflation_m
            ));
        }
        if !(1..=65_536).contains(&self.beams) {
            return Err(format!(
                "beams must be between 1 and 65536, got {}",
                self.beams
            ));
        }
        Ok(())
    }
}

/// What the robot has seen: the partial map, starting all unknown.
#[derive(Clone, Debug)]
pub struct PartialMap {
    /// Observed cells (as observed: class included); unobserved cells are [`Cell::Unknown`].
    pub grid: Grid<Cell>,
    /// Cells revealed by the last observation, row-major indices.
    pub newly_revealed: Vec<usize>,
}

impl PartialMap {
    /// An all-unknown map of the world's size.
    pub fn new(world: &World) -> Self {
        Self {
            grid: Grid::new(world.grid.width(), world.grid.height(), Cell::Unknown),
            newly_revealed: Vec::new(),
        }
    }

    /// The walls among the cells revealed by the last observation.
    pub fn revealed_walls(&self) -> impl Iterator<Item = usize> + '_ {
        self.newly_revealed
            .iter()
            .copied()
            .filter(|&c| self.grid[c] == Cell::Wall)
    }

    /// Scans from `origin` (cell units) and copies every cell a beam reaches from the true map.
    pub fn observe(&mut self, world: &World, origin: Vec2, config: &SimConfig) {
        self.newly_revealed.clear();
        let range = config.range_m / world.resolution;
        let partial = &mut self.grid;
        let revealed = &mut self.newly_revealed;
        laser::scan(&world.grid, origin, range, config.beams, |cell| {
            if partial[cell] == Cell::Unknown {
                // The outside of the building (unknown in a true map) is seen as an obstacle.
                partial[cell] = if world.grid[cell] == Cell::Unknown {
                    Cell::Wall
                } else {
                    world.grid[cell]
                };
                revealed.push(cell);
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::{Pose, World};
    use glam::Vec2;

    #[test]
    fn field_names_are_the_serialised_ones_and_unknown_fields_are_refused() {
        let value = serde_json::to_value(SimConfig::default()).unwrap();
        let keys: Vec<&str> = value
            .as_object()
            .unwrap()
            .keys()
            .map(String::as_str)
            .collect();
        let mut expected = SimConfig::FIELDS.to_vec();
        expected.sort_unstable();
        assert_eq!(keys, expected);
        let error = serde_json::from_str::<SimConfig>(r#"{"range_m": 5, "speed": 2}"#)
            .unwrap_err()
            .to_string();
        assert!(error.contains("unknown field `speed`"), "{error}");
        assert_eq!(
            serde_json::from_str::<SimConfig>(r#"{"range_m": 5}"#)
                .unwrap()
                .range_m,
            5.0
        );
    }

    #[test]
    fn the_outside_of_a_building_is_observed_as_a_wall_and_stops_beams() {
        // One row: free, free, outside (unknown in the true map), free.
        let grid = Grid::from_cells(
            4,
            1,
            vec![Cell::HALLWAY, Cell::HALLWAY, Cell::Unknown, Cell::HALLWAY],
        )
        .unwrap();
        let world = World {
            grid,
            resolution: 0.4,
            start: Pose::at(Vec2::new(0.5, 0.5)),
            goal: Vec2::new(1.5, 0.5),
        };
        let mut partial = PartialMap::new(&world);
        partial.observe(&world, world.start.position, &SimConfig::default());
        assert_eq!(
            partial.grid.cells(),
            &[Cell::HALLWAY, Cell::HALLWAY, Cell::Wall, Cell::Unknown]
        );
    }
}
