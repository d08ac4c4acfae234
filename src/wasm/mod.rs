//! The WebAssembly boundary, split by what it exports: [`worlds`] (generated, drawn and
//! imported maps), [`trials`] (a `Session`: one trial stepped from JavaScript), [`images`] (pixels into canvases, the
//! page's kept map image), [`overlay`] (the line and marker layers on a canvas), [`batches`]
//! (timing many trials) and [`errors`] (checked conversions of JS values). It converts values
//! and turns every error into a JS `Error` with a message; all algorithms live in the core
//! modules.

pub mod batches;
pub mod errors;
pub mod images;
pub mod overlay;
pub mod trials;
pub mod worlds;

pub use batches::{bench, memory_bytes};
pub use images::{draw_cells, MapImage};
pub use overlay::draw_overlay;
pub use trials::Session;
pub use worlds::{
    environments, floor_map, floor_world_map, generate_map, map_cells, map_info, planners,
    robot_config, university_floors, validate_map,
};

use wasm_bindgen::prelude::*;

#[wasm_bindgen(start)]
fn start() {
    console_error_panic_hook::set_once();
}
