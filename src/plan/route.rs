//! The route from the robot to a target: descend the target's distance field from the robot's
//! cell, escaping first if the robot stands where the inflated map says it cannot be.

use crate::grid::distance::{descend, DistanceMapper, STRAIGHT, UNREACHABLE};

/// Cells of the shortest path from `robot` to the sources of `field`, `robot` first.
///
/// - `field`: distances to the target over cells where `passable` holds;
/// - `is_wall`: true obstacles (not inflation); used only to escape from a blocked robot cell:
///   the robot may then cross blocked-but-not-wall cells within `escape_radius` cells to rejoin
///   the field.
///
/// Returns `None` when no escape reaches the field.
#[allow(clippy::too_many_arguments)] // the grid's shape, two masks and the scratch space, as `descend`
pub fn route(
    field: &[u32],
    width: usize,
    height: usize,
    passable: impl Fn(usize) -> bool,
    is_wall: impl Fn(usize) -> bool,
    robot: usize,
    escape_radius: f32,
    scratch: &mut DistanceMapper,
) -> Option<Vec<usize>> {
    if robot >= field.len() {
        return None;
    }
    if field[robot] != UNREACHABLE {
        return descend(field, width, height, &passable, robot);
    }
    let limit = ((escape_radius.max(1.0) + 1.5) * STRAIGHT as f32) as u32;
    let local = scratch.distance_field_within(width, height, |i| !is_wall(i), &[robot], limit);
    let mut best: Option<(u64, usize)> = None;
    for (cell, &d) in local.iter().enumerate() {
        if d == UNREACHABLE || field[cell] == UNREACHABLE || !passable(cell) {
            continue;
        }
        let total = d as u64 + field[cell] as u64;
        if best.is_none_or(|(b, _)| total < b) {
            best = Some((total, cell));
        }
    }
    let (_, joint) = best?;
    let mut path = descend(local, width, height, |i| !is_wall(i), joint)?;
    path.reverse();
    let rest = descend(field, width, height, &passable, joint)?;
    path.extend_from_slice(&rest[1..]);
    Some(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocked_robot_escapes_to_the_field() {
        // 6×1 corridor: cells 0 and 1 are "blocked" (inflation), nothing is a wall.
        let passable = |i: usize| i >= 2;
        let mut mapper = DistanceMapper::new();
        let field = mapper.distance_field(6, 1, passable, &[5]).to_vec();
        assert_eq!(field[0], UNREACHABLE);
        let mut scratch = DistanceMapper::new();
        let path = route(&field, 6, 1, passable, |_| false, 0, 2.0, &mut scratch).unwrap();
        assert_eq!(path, vec![0, 1, 2, 3, 4, 5]);
        // Behind a wall there is no escape.
        let path = route(&field, 6, 1, passable, |i| i == 1, 0, 2.0, &mut scratch);
        assert_eq!(path, None);
    }
}
