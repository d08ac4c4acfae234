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
    let mut image = BitImage::from_fn(width, height, |x, y| mask[y * width + x]);
    image.thin();
    for y in 0..height {
        for x in 0..width {
            mask[y * width + x] = image.get(x, y);
        }
    }
}

/// A binary image packed 64 pixels to a word (bit `k` of word `j` is pixel `64 j + k`), with a
/// zero word before and after each row and a zero row above and below, so that every pixel's
/// 8 neighbours can be read as whole words.
#[derive(Clone, Debug)]
pub struct BitImage {
    width: usize,
    height: usize,
    /// Words per row, the two padding words included.
    stride: usize,
    words: Vec<u64>,
}

impl BitImage {
    /// The `width × height` image with pixel `(x, y)` set where `set(x, y)` holds.
    pub fn from_fn(width: usize, height: usize, set: impl Fn(usize, usize) -> bool) -> Self {
        Self::from_rows(width, height, |y, row| {
            for (x, bit) in row.iter_mut().enumerate() {
                *bit = set(x, y);
            }
        })
    }

    /// The `width × height` image whose row `y` is what `fill(y, row)` writes into `row` (one
    /// `bool` per pixel, all `false` on entry).
    pub fn from_rows(
        width: usize,
        height: usize,
        mut fill: impl FnMut(usize, &mut [bool]),
    ) -> Self {
        let stride = width.div_ceil(64) + 2;
        let mut words = vec![0u64; stride * (height + 2)];
        let mut row = vec![false; width];
        for y in 0..height {
            row.fill(false);
            fill(y, &mut row);
            let packed = &mut words[(y + 1) * stride + 1..(y + 2) * stride - 1];
            for (word, bits) in packed.iter_mut().zip(row.chunks(64)) {
                *word = bits
                    .iter()
                    .enumerate()
                    .fold(0, |word, (k, &bit)| word | (bit as u64) << k);
            }
        }
        Self {
            width,
            height,
            stride,
            words,
        }
    }

    /// Whether pixel `(x, y)` is set (`false` outside the image).
    pub fn get(&self, x: usize, y: usize) -> bool {
        x < self.width
            && y < self.height
            && self.words[(y + 1) * self.stride + 1 + x / 64] >> (x % 64) & 1 == 1
    }

    /// Calls `visit(x, y)` for every set pixel, in row-major order.
    pub fn for_each_set(&self, mut visit: impl FnMut(usize, usize)) {
        for y in 0..self.height {
            let row = &self.words[(y + 1) * self.stride + 1..(y + 2) * self.stride - 1];
            for (j, &word) in row.iter().enumerate() {
                let mut bits = word;
                while bits != 0 {
                    visit(64 * j + bits.trailing_zeros() as usize, y);
                    bits &= bits - 1;
                }
            }
        }
    }

    /// Zhang–Suen thinning in place; pixels on the image border are cleared first.
    ///
    /// Each sub-iteration tests 64 pixels at once with word operations (the same test as
    /// the published test, on the state before the sub-iteration, as published), and only
    /// rows next to a row that changed since that sub-iteration last tested them: a pixel's
    /// answer changes only when its neighbourhood does.
    pub fn thin(&mut self) {
        let (w, h, s) = (self.width, self.height, self.stride);
        if w < 3 || h < 3 {
            self.words.iter_mut().for_each(|word| *word = 0);
            return;
        }
        for x in 0..w {
            self.words[s + 1 + x / 64] &= !(1 << (x % 64));
            self.words[h * s + 1 + x / 64] &= !(1 << (x % 64));
        }
        for y in 1..=h {
            self.words[y * s + 1] &= !1;
            self.words[y * s + 1 + (w - 1) / 64] &= !(1 << ((w - 1) % 64));
        }
        // Rows (padded numbering, 1..=h) each sub-iteration still has to test.
        let mut untested = [vec![true; h + 2], vec![true; h + 2]];
        let mut removal = vec![0u64; self.words.len()];
        let mut changed_rows = Vec::new();
        loop {
            let mut changed = false;
            for pass in 0..2 {
                changed_rows.clear();
                // Rows 1..=h: the padding rows' flags are set but never read.
                for (y, untested) in untested[pass].iter_mut().enumerate().take(h + 1).skip(1) {
                    if !std::mem::take(untested) {
                        continue;
                    }
                    let mut any = 0;
                    for j in 1..s - 1 {
                        let i = y * s + j;
                        let bits = self.deletable(i, pass);
                        removal[i] = bits;
                        any |= bits;
                    }
                    if any != 0 {
                        changed_rows.push(y);
                    }
                }
                for &y in &changed_rows {
                    let row = y * s + 1..(y + 1) * s - 1;
                    for (word, gone) in self.words[row.clone()].iter_mut().zip(&removal[row]) {
                        *word &= !gone;
                    }
                    for flags in &mut untested {
                        flags[y - 1..=y + 1].fill(true);
                    }
                }
                changed |= !changed_rows.is_empty();
            }
            if !changed {
                return;
            }
        }
    }

    /// The pixels of word `i` that sub-iteration `pass` deletes.
    #[inline]
    fn deletable(&self, i: usize, pass: usize) -> u64 {
        let words = &self.words;
        let centre = words[i];
        if centre == 0 {
            return 0;
        }
        let (up, down) = (i - self.stride, i + self.stride);
        // Pixel x + 1 moved to bit x (east), pixel x − 1 to bit x (west).
        let east = |k: usize| words[k] >> 1 | words[k + 1] << 63;
        let west = |k: usize| words[k] << 1 | words[k - 1] >> 63;
        // P2..P9 clockwise from north.
        let p = [
            words[up],
            east(up),
            east(i),
            east(down),
            words[down],
            west(down),
            west(i),
            west(up),
        ];
        // The count B of foreground neighbours as bits b0..b3, by carry-save adders.
        let add = |a: u64, b: u64, c: u64| (a ^ b ^ c, (a & b) | (c & (a ^ b)));
        let (s1, c1) = add(p[0], p[1], p[2]);
        let (s2, c2) = add(p[3], p[4], p[5]);
        let (s3, c3) = add(s1, s2, p[6]);
        let (b0, c4) = (s3 ^ p[7], s3 & p[7]);
        let (t1, f1) = add(c1, c2, c3);
        let (b1, f2) = (t1 ^ c4, t1 & c4);
        let (b2, b3) = (f1 ^ f2, f1 & f2);
        let two_to_six = (b1 | b2 | b3) & !(b3 | (b2 & b1 & b0));
        // Exactly one 0 → 1 transition around P2, P3, …, P9, P2.
        let (mut once, mut more) = (0u64, 0u64);
        for k in 0..8 {
            let rise = !p[k] & p[(k + 1) % 8];
            more |= once & rise;
            once |= rise;
        }
        let (p2, p4, p6, p8) = (p[0], p[2], p[4], p[6]);
        let side = if pass == 0 {
            !(p2 & p4 & p6) & !(p4 & p6 & p8)
        } else {
            !(p2 & p4 & p8) & !(p2 & p6 & p8)
        };
        centre & two_to_six & once & !more & side
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn the_word_test_is_the_published_test_on_every_neighbourhood() {
        for code in 0..=255u8 {
            // Pixel (1, 1) of a 3 × 3 image with neighbours P2..P9 clockwise from north.
            let offsets = [
                (1, 0),
                (2, 0),
                (2, 1),
                (2, 2),
                (1, 2),
                (0, 2),
                (0, 1),
                (0, 0),
            ];
            let image = BitImage::from_fn(3, 3, |x, y| {
                (x, y) == (1, 1)
                    || offsets
                        .iter()
                        .position(|&o| o == (x, y))
                        .is_some_and(|k| code >> k & 1 == 1)
            });
            for pass in 0..2 {
                let word = image.deletable(2 * image.stride + 1, pass);
                assert_eq!(
                    word & 2 != 0,
                    deletable_by_rule(code, pass),
                    "code {code:08b}, pass {pass}"
                );
            }
        }
    }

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
            // Widths past 64 and 128 so that neighbourhoods straddle the packed words.
            let (w, h) = (3 + (next() % 150) as usize, 3 + (next() % 40) as usize);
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
