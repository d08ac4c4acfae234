//! Pixels into a canvas (`Session.draw`, `MapImage.put`) through an `ImageData`, without copying
//! through JS arrays, and the kept map image the page's panels and timeline draw with.

use super::errors::indices;
use super::trials::render_options;
use crate::env::Cell;
use crate::grid::Grid;
use crate::render::Rect;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

/// Puts `rgba` (rows of `width` pixels) into a 2D context at its top-left corner; with `dirty`,
/// only those pixels.
pub(super) fn put_pixels(
    context: &JsValue,
    rgba: &[u8],
    width: usize,
    dirty: Option<Rect>,
) -> Result<(), JsError> {
    let height = rgba.len() / 4 / width.max(1);
    let whole = Rect {
        x: 0,
        y: 0,
        width,
        height,
    };
    let r = dirty.unwrap_or(whole);
    // A small change is copied out, so the ImageData holds just it; a large one is put from the
    // whole image with the change as the dirty rectangle.
    let small = 2 * r.width * r.height < width * height;
    let mut part = Vec::new();
    if small {
        part.reserve(4 * r.width * r.height);
        for y in r.y..r.y + r.height {
            part.extend_from_slice(&rgba[4 * (y * width + r.x)..4 * (y * width + r.x + r.width)]);
        }
    }
    let (pixels, w, h) = if small {
        (&part[..], r.width, r.height)
    } else {
        (rgba, width, height)
    };
    let data = web_sys::ImageData::new_with_u8_clamped_array_and_sh(
        wasm_bindgen::Clamped(pixels),
        w as u32,
        h as u32,
    )
    .map_err(|_| JsError::new("the picture could not become an ImageData"))?;
    // Where the ImageData goes, and which part of it is put.
    let (at, from) = if small {
        ((r.x, r.y), (0, 0))
    } else {
        ((0, 0), (r.x, r.y))
    };
    let [ax, ay, fx, fy, fw, fh] =
        [at.0, at.1, from.0, from.1, r.width, r.height].map(|v| v as f64);
    let put = if let Some(c) = context.dyn_ref::<web_sys::CanvasRenderingContext2d>() {
        c.put_image_data_with_dirty_x_and_dirty_y_and_dirty_width_and_dirty_height(
            &data, ax, ay, fx, fy, fw, fh,
        )
    } else if let Some(c) = context.dyn_ref::<web_sys::OffscreenCanvasRenderingContext2d>() {
        c.put_image_data_with_dirty_x_and_dirty_y_and_dirty_width_and_dirty_height(
            &data, ax, ay, fx, fy, fw, fh,
        )
    } else {
        return Err(JsError::new(
            "draw needs a 2D context: canvas.getContext('2d') of a canvas or an OffscreenCanvas",
        ));
    };
    put.map_err(|_| JsError::new("the canvas refused the picture"))
}

/// The map layers (truth, partial, frontiers) of one trial at any recorded step, kept between
/// paints, one pixel per cell ([`crate::render::MapImage`]).
#[wasm_bindgen]
pub struct MapImage {
    image: crate::render::MapImage,
    /// What the last paint changed, for the next `put`.
    dirty: Option<Rect>,
}

#[wasm_bindgen]
impl MapImage {
    /// The image of a true map given as cell codes (`Session.trueMap()`), `width` cells a row.
    #[wasm_bindgen(constructor)]
    pub fn new(cells: Vec<u8>, width: u32) -> Result<MapImage, JsError> {
        let grid = grid_from_codes(&cells, width)?;
        Ok(MapImage {
            image: crate::render::MapImage::new(&grid),
            dirty: None,
        })
    }

    /// Records the next step: the cells its observation revealed (`Session.revealedCells()`).
    pub fn record(&mut self, revealed: Vec<f64>) -> Result<(), JsError> {
        let cells = indices(&revealed, "revealed cell")?;
        self.image.record(&cells).map_err(|e| JsError::new(&e))
    }

    /// Steps recorded.
    #[wasm_bindgen(getter)]
    pub fn steps(&self) -> usize {
        self.image.steps()
    }

    /// Paints recorded `step` with `layers` (names; truth, partial and frontiers are drawn) and
    /// that step's `frontier` cells; returns whether any pixel changed.
    pub fn paint(
        &mut self,
        step: u32,
        #[wasm_bindgen(unchecked_param_type = "string[] | undefined")] layers: JsValue,
        frontier: Vec<f64>,
    ) -> Result<bool, JsError> {
        let (_, layers) = render_options(1.0, layers)?;
        let cells = indices(&frontier, "frontier cell")?;
        let changed = self
            .image
            .paint(step as usize, &layers, &cells)
            .map_err(|e| JsError::new(&e))?;
        self.dirty = match (self.dirty, changed) {
            (Some(a), Some(b)) => Some(a.union(b)),
            (a, b) => a.or(b),
        };
        Ok(changed.is_some())
    }

    /// Puts the pixels changed since the last `put` (all, the first time) into a 2D context whose
    /// canvas is `width × height` cells.
    pub fn put(
        &mut self,
        #[wasm_bindgen(
            unchecked_param_type = "CanvasRenderingContext2D | OffscreenCanvasRenderingContext2D"
        )]
        context: JsValue,
    ) -> Result<(), JsError> {
        if let Some(dirty) = self.dirty.take() {
            put_pixels(&context, self.image.rgba(), self.image.width(), Some(dirty))?;
        }
        Ok(())
    }

    /// RGBA bytes of the whole image (tests, screenshots).
    pub fn rgba(&self) -> Vec<u8> {
        self.image.rgba().to_vec()
    }
}

/// Draws map cells (codes as in `mapCells`, `width` a row) in the renderer's colours, one pixel
/// per cell, into a 2D context (the page's map editor).
#[wasm_bindgen(js_name = drawCells)]
pub fn draw_cells(
    #[wasm_bindgen(
        unchecked_param_type = "CanvasRenderingContext2D | OffscreenCanvasRenderingContext2D"
    )]
    context: JsValue,
    cells: Vec<u8>,
    width: u32,
) -> Result<(), JsError> {
    let grid = grid_from_codes(&cells, width)?;
    let image = crate::render::render_grid(&grid, 1);
    put_pixels(&context, &image.rgba, image.width, None)
}

/// A grid of cells from their codes, `width` a row; an error names a bad length or code.
fn grid_from_codes(cells: &[u8], width: u32) -> Result<Grid<Cell>, JsError> {
    let width = width as usize;
    if width == 0 || cells.is_empty() || !cells.len().is_multiple_of(width) {
        return Err(JsError::new(&format!(
            "{} cells do not make rows of {width}",
            cells.len()
        )));
    }
    let mut decoded = Vec::with_capacity(cells.len());
    for (i, &code) in cells.iter().enumerate() {
        decoded.push(
            Cell::from_code(code)
                .ok_or_else(|| JsError::new(&format!("cell {i} has no cell code {code}")))?,
        );
    }
    Grid::from_cells(width, cells.len() / width, decoded)
        .ok_or_else(|| JsError::new("the cells do not make a grid"))
}
