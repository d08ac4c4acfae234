//! Skeletonization by Zhang–Suen thinning (Zhang & Suen 1984, the paper's ref. `zhang1984`):
//! repeatedly peel boundary pixels of the foreground that are not needed to keep it connected,
//! in two alternating sub-iterations, until nothing changes; what remains is one pixel wide.
//! Pixels on the grid border are treated as background.

/// Thins `mask` (row-major, `true` = foreground) of a `width × height` grid in place.
///
/// ```
/// use lsp_gnn::graph::skeleton::thin;
/// // A 3-pixel-thick horizontal bar thins to its middle row.
/// let (w, h) = (9, 5);
/// let mut mask: Vec<bool> = (0..w * h).map(|i| (1..4).contains(&(i / w)) && (1..8).contains(&(i % w))).collect();
/// thin(&mut mask, w, h);
/// let rows: Vec<usize> = (0..w * h).filter(|&i| mask[i]).map(|i| i / w).collect();
/// assert!(!rows.is_empty() && rows.iter().all(|&r| r == 2));
/// ```
pub fn thin(mask: &mut [bool], width: usize, height: usize) {
    if width < 3 || height < 3 {
        mask.iter_mut().for_each(|m| *m = false);
        return;
    }
    for x in 0..width {
        mask[x] = false;
        mask[(height - 1) * width + x] = false;
    }
    for y in 0..height {
        mask[y * width] = false;
        mask[y * width + width - 1] = false;
    }
    // Only a foreground pixel with a background 8-neighbour can be deletable (the test needs at
    // most 6 foreground neighbours), and a pixel's answer in a sub-iteration changes only when
    // its neighbourhood does. So each sub-iteration keeps its own list of pixels to test: the
    // boundary at the start, then the foreground neighbours of every pixel removed since the
    // list was last tested. Same result as testing every pixel, in time proportional to the
    // pixels removed rather than the area per iteration.
    let neighbours = |i: usize| {
        [
            i - width - 1,
            i - width,
            i - width + 1,
            i - 1,
            i + 1,
            i + width - 1,
            i + width,
            i + width + 1,
        ]
    };
    let mut boundary = Vec::new();
    for y in 1..height - 1 {
        for i in y * width + 1..(y + 1) * width - 1 {
            if mask[i] && neighbours(i).iter().any(|&n| !mask[n]) {
                boundary.push(i);
            }
        }
    }
    let mut listed = [vec![false; mask.len()], vec![false; mask.len()]];
    for &i in &boundary {
        listed[0][i] = true;
        listed[1][i] = true;
    }
    let mut to_test = [boundary.clone(), boundary];
    let mut remove = Vec::new();
    loop {
        let mut changed = false;
        for pass in 0..2 {
            remove.clear();
            for &i in &to_test[pass] {
                listed[pass][i] = false;
                if mask[i] && deletable(mask, width, i, pass) {
                    remove.push(i);
                }
            }
            to_test[pass].clear();
            for &i in &remove {
                mask[i] = false;
            }
            for &i in &remove {
                for n in neighbours(i) {
                    if mask[n] {
                        for (list, flags) in to_test.iter_mut().zip(listed.iter_mut()) {
                            if !flags[n] {
                                flags[n] = true;
                                list.push(n);
                            }
                        }
                    }
                }
            }
            changed |= !remove.is_empty();
        }
        if !changed {
            return;
        }
    }
}

/// The Zhang–Suen test for pixel `i` in sub-iteration `pass` (0 or 1): one lookup of its
/// 8-neighbourhood in [`DELETABLE`].
fn deletable(mask: &[bool], width: usize, i: usize, pass: usize) -> bool {
    let w = width;
    // Neighbours P2..P9 clockwise from north, as bits 0..7.
    let code = mask[i - w] as usize
        | (mask[i - w + 1] as usize) << 1
        | (mask[i + 1] as usize) << 2
        | (mask[i + w + 1] as usize) << 3
        | (mask[i + w] as usize) << 4
        | (mask[i + w - 1] as usize) << 5
        | (mask[i - 1] as usize) << 6
        | (mask[i - w - 1] as usize) << 7;
    DELETABLE[pass][code]
}

/// [`deletable_by_rule`] for every neighbourhood code and both sub-iterations.
const DELETABLE: [[bool; 256]; 2] = {
    let mut table = [[false; 256]; 2];
    let mut code = 0;
    while code < 256 {
        table[0][code] = deletable_by_rule(code as u8, 0);
        table[1][code] = deletable_by_rule(code as u8, 1);
        code += 1;
    }
    table
};

/// The published test on a neighbourhood code (bit k = P(k+2), clockwise from north).
// The side conditions are written as published (P2·P4·P6 = 0 and P4·P6·P8 = 0).
#[allow(clippy::nonminimal_bool)]
const fn deletable_by_rule(code: u8, pass: usize) -> bool {
    const fn p_of(code: u8, k: u32) -> bool {
        code >> (k % 8) & 1 == 1
    }
    let b = code.count_ones();
    if b < 2 || b > 6 {
        return false;
    }
    let mut a = 0;
    let mut k = 0;
    while k < 8 {
        if !p_of(code, k) && p_of(code, k + 1) {
            a += 1;
        }
        k += 1;
    }
    if a != 1 {
        return false;
    }
    let (p2, p4, p6, p8) = (p_of(code, 0), p_of(code, 2), p_of(code, 4), p_of(code, 6));
    if pass == 0 {
        !(p2 && p4 && p6) && !(p4 && p6 && p8)
    } else {
        !(p2 && p4 && p8) && !(p2 && p6 && p8)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn from_rows(rows: &[&str]) -> (Vec<bool>, usize, usize) {
        (
            rows.iter()
                .flat_map(|r| r.chars().map(|c| c == '#'))
                .collect(),
            rows[0].len(),
            rows.len(),
        )
    }

    fn components(mask: &[bool], w: usize, h: usize) -> usize {
        let mut seen = vec![false; mask.len()];
        let mut count = 0;
        for s in 0..mask.len() {
            if !mask[s] || seen[s] {
                continue;
            }
            count += 1;
            let mut stack = vec![s];
            seen[s] = true;
            while let Some(c) = stack.pop() {
                let (x, y) = ((c % w) as i64, (c / w) as i64);
                for dy in -1..=1 {
                    for dx in -1..=1 {
                        let (nx, ny) = (x + dx, y + dy);
                        if nx >= 0 && ny >= 0 && (nx as usize) < w && (ny as usize) < h {
                            let n = ny as usize * w + nx as usize;
                            if mask[n] && !seen[n] {
                                seen[n] = true;
                                stack.push(n);
                            }
                        }
                    }
                }
            }
        }
        count
    }

    /// The Zhang–Suen test written out as published, pixel by pixel (independent of the table).
    fn deletable_reference(mask: &[bool], w: usize, i: usize, pass: usize) -> bool {
        // P2..P9 clockwise from north.
        let p = [
            mask[i - w],
            mask[i - w + 1],
            mask[i + 1],
            mask[i + w + 1],
            mask[i + w],
            mask[i + w - 1],
            mask[i - 1],
            mask[i - w - 1],
        ];
        let b = p.iter().filter(|&&v| v).count();
        let a = (0..8).filter(|&k| !p[k] && p[(k + 1) % 8]).count();
        let (p2, p4, p6, p8) = (p[0], p[2], p[4], p[6]);
        #[allow(clippy::nonminimal_bool)]
        let side = if pass == 0 {
            !(p2 && p4 && p6) && !(p4 && p6 && p8)
        } else {
            !(p2 && p4 && p8) && !(p2 && p6 && p8)
        };
        (2..=6).contains(&b) && a == 1 && side
    }

    /// Zhang–Suen as published: every foreground pixel tested in every sub-iteration.
    fn thin_reference(mask: &mut [bool], w: usize, h: usize) {
        for (i, m) in mask.iter_mut().enumerate() {
            if i % w == 0 || i % w == w - 1 || i / w == 0 || i / w == h - 1 {
                *m = false;
            }
        }
        loop {
            let mut changed = false;
            for pass in 0..2 {
                let remove: Vec<usize> = (0..w * h)
                    .filter(|&i| mask[i] && deletable_reference(mask, w, i, pass))
                    .collect();
                remove.iter().for_each(|&i| mask[i] = false);
                changed |= !remove.is_empty();
            }
            if !changed {
                return;
            }
        }
    }

    #[test]
    fn boundary_candidates_thin_exactly_like_the_published_algorithm() {
        // Random blobs of varied density on varied grids (a fixed LCG, so the test is stable).
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 33) as u32
        };
        for case in 0..300 {
            let (w, h) = (3 + (next() % 40) as usize, 3 + (next() % 40) as usize);
            let density = 40 + next() % 55;
            // Rectangles of foreground on background, then salt: open areas, corridors and holes.
            let mut mask = vec![false; w * h];
            for _ in 0..1 + next() % 6 {
                let (x0, y0) = ((next() as usize) % w, (next() as usize) % h);
                let (x1, y1) = (
                    (x0 + (next() as usize) % w).min(w - 1),
                    (y0 + (next() as usize) % h).min(h - 1),
                );
                for y in y0..=y1 {
                    for x in x0..=x1 {
                        mask[y * w + x] = next() % 100 < density;
                    }
                }
            }
            let mut expected = mask.clone();
            thin_reference(&mut expected, w, h);
            thin(&mut mask, w, h);
            assert_eq!(mask, expected, "case {case}: {w}×{h}");
        }
    }

    #[test]
    fn a_ring_stays_a_ring_and_a_blob_stays_connected() {
        // A thick square ring: the skeleton keeps its hole (one component, the centre empty).
        let (mut mask, w, h) = from_rows(&[
            "...........",
            ".#########.",
            ".#########.",
            ".##.....##.",
            ".##.....##.",
            ".##.....##.",
            ".#########.",
            ".#########.",
            "...........",
        ]);
        thin(&mut mask, w, h);
        assert_eq!(components(&mask, w, h), 1);
        assert!(!mask[4 * w + 5]);
        // Each pixel of a ring skeleton has exactly 2 skeleton neighbours in 4-connectivity terms
        // or forms a closed curve: no pixel is an end point (exactly one 8-neighbour).
        for i in (0..w * h).filter(|&i| mask[i]) {
            let n = [
                i - w - 1,
                i - w,
                i - w + 1,
                i - 1,
                i + 1,
                i + w - 1,
                i + w,
                i + w + 1,
            ]
            .iter()
            .filter(|&&j| mask[j])
            .count();
            assert!(n >= 2, "ring skeleton pixel {:?} is an end", (i % w, i / w));
        }
    }

    #[test]
    fn thinning_is_one_pixel_wide_on_a_cross() {
        let (mut mask, w, h) = from_rows(&[
            ".............",
            ".....###.....",
            ".....###.....",
            ".....###.....",
            ".....###.....",
            ".###########.",
            ".###########.",
            ".###########.",
            ".....###.....",
            ".....###.....",
            ".....###.....",
            ".....###.....",
            ".............",
        ]);
        thin(&mut mask, w, h);
        assert_eq!(components(&mask, w, h), 1);
        // No 2×2 block of skeleton pixels.
        for y in 0..h - 1 {
            for x in 0..w - 1 {
                let i = y * w + x;
                assert!(
                    !(mask[i] && mask[i + 1] && mask[i + w] && mask[i + w + 1]),
                    "thick at {x},{y}"
                );
            }
        }
        // The four arms survive: the skeleton reaches within 2 pixels of each arm's end.
        let reach = |x0: usize, y0: usize| {
            (0..w * h).any(|i| mask[i] && (i % w).abs_diff(x0) <= 2 && (i / w).abs_diff(y0) <= 2)
        };
        assert!(reach(6, 1) && reach(6, 11) && reach(1, 6) && reach(11, 6));
    }
}
