//! Zhang–Suen thinning kept between a robot's steps and repaired where its input changed.
//!
//! Thinning is a cellular automaton: a pixel's state after sub-iteration `t` depends only on its
//! 3 × 3 neighbourhood after `t − 1`. So when the input changes at some pixels, the new run can
//! differ from the old one only inside the 3 × 3 neighbourhoods of pixels that differed one
//! sub-iteration earlier. The kept state is each pixel's removal time (0 for background, the
//! sub-iteration that removed it, or [`SURVIVES`]); a repair replays the run sub-iteration by
//! sub-iteration, evaluating only the pixels next to a difference, and stops when no difference
//! is left or both runs have stopped changing. The result is the fresh thinning's, pixel for
//! pixel (tests below compare them on random edits).

use super::skeleton::{neighbourhood, thin_timed, DELETABLE};

/// Removal time of a pixel that is never removed (a skeleton pixel).
pub const SURVIVES: u32 = u32::MAX;

/// A thinning kept between calls; see the module documentation.
#[derive(Debug, Default)]
pub struct IncrementalThinning {
    width: usize,
    height: usize,
    input: Vec<bool>,
    /// State after sub-iteration `t`: `removed_at > t`.
    removed_at: Vec<u32>,
    /// A sub-iteration after which the kept run removes nothing.
    settled_by: u32,
    /// `differs[i] == stamp` marks pixel `i` as differing from the kept run in the sub-iteration
    /// `stamp` stands for; `listed` dedupes the pixels to evaluate in the same way.
    differs: Vec<u64>,
    listed: Vec<u64>,
    stamp: u64,
    /// Skeleton pixels, ascending.
    survivors: Vec<usize>,
}

impl IncrementalThinning {
    /// An empty thinning; the first [`update`](Self::update) thins from scratch.
    pub fn new() -> Self {
        Self::default()
    }

    /// Thins `input` (row-major `width × height`, `true` = foreground; border pixels are taken as
    /// background) and returns the skeleton pixels in ascending order: exactly
    /// [`thin`](super::skeleton::thin)'s, repaired from the last call when the size is the same.
    pub fn update(&mut self, width: usize, height: usize, input: &[bool]) -> &[usize] {
        assert_eq!(input.len(), width * height, "input is not width × height");
        let on_border = |i: usize| {
            let (x, y) = (i % width, i / width);
            x == 0 || y == 0 || x + 1 == width || y + 1 == height
        };
        if width != self.width || height != self.height || width < 3 || height < 3 {
            self.thin_afresh(width, height, input);
            return &self.survivors;
        }
        let differing: Vec<usize> = (0..input.len())
            .filter(|&i| input[i] != self.input[i] && !on_border(i))
            .collect();
        if !differing.is_empty() {
            for &i in &differing {
                self.input[i] = input[i];
            }
            self.replay(differing);
        }
        &self.survivors
    }

    /// The skeleton pixels of the last update, ascending.
    pub fn survivors(&self) -> &[usize] {
        &self.survivors
    }

    fn thin_afresh(&mut self, width: usize, height: usize, input: &[bool]) {
        let n = width * height;
        self.width = width;
        self.height = height;
        self.input = input.to_vec();
        let mut mask = input.to_vec();
        let mut removed_at = vec![SURVIVES; n];
        self.settled_by = thin_timed(&mut mask, width, height, |i, t| removed_at[i] = t);
        for (i, r) in removed_at.iter_mut().enumerate() {
            if !mask[i] && *r == SURVIVES {
                *r = 0; // background, or a border pixel taken as background
            }
            if *r == 0 {
                self.input[i] = false;
            }
        }
        self.removed_at = removed_at;
        self.survivors = (0..n).filter(|&i| mask[i]).collect();
        self.differs = vec![0; n];
        self.listed = vec![0; n];
        self.stamp = 0;
    }

    /// Replays the run from the pixels whose input changed (`differing`, with `self.input`
    /// already the new input) and stores the new removal times and survivors.
    fn replay(&mut self, mut differing: Vec<usize>) {
        let w = self.width;
        // Stamps: `base + t` stands for sub-iteration t of this replay.
        let base = self.stamp + 1;
        let mut updates: Vec<(usize, u32)> = Vec::new();
        let mut changed_at_all: Vec<usize> = differing.clone();
        for &i in differing.iter() {
            self.differs[i] = base;
            if !self.input[i] {
                updates.push((i, 0));
            }
        }
        let mut candidates = Vec::new();
        let mut next = Vec::new();
        let mut t: u32 = 1;
        let mut last_removal = 0;
        loop {
            let pass = ((t - 1) % 2) as usize;
            let (before, now) = (base + u64::from(t) - 1, base + u64::from(t));
            candidates.clear();
            for &d in differing.iter() {
                for i in [
                    d - w - 1,
                    d - w,
                    d - w + 1,
                    d - 1,
                    d,
                    d + 1,
                    d + w - 1,
                    d + w,
                    d + w + 1,
                ] {
                    if self.listed[i] != now {
                        self.listed[i] = now;
                        candidates.push(i);
                    }
                }
            }
            let removed_at = &self.removed_at;
            let differs = &self.differs;
            let state_before = |i: usize| (removed_at[i] > t - 1) ^ (differs[i] == before);
            next.clear();
            let mut removed_any = false;
            for &i in &candidates {
                let was = state_before(i); // false on the border, so its neighbours exist
                let is = was && !DELETABLE[pass][neighbourhood(state_before, w, i)];
                if was && !is {
                    updates.push((i, t));
                    removed_any = true;
                }
                if is != (removed_at[i] > t) {
                    next.push(i);
                }
            }
            for &i in &next {
                self.differs[i] = now;
            }
            changed_at_all.extend_from_slice(&next);
            std::mem::swap(&mut differing, &mut next);
            if removed_any {
                last_removal = t;
            }
            // No difference left: the runs agree from here on. Both runs still: they never will.
            let both_still = t >= self.settled_by + 2 && t >= last_removal + 2;
            if differing.is_empty() || both_still {
                break;
            }
            t += 1;
        }
        self.stamp = base + u64::from(t) + 1;
        // Pixels still differing at the end never change again: new survivors where the kept
        // run had removed them (the others were removed in this replay, so are in `updates`).
        for &i in differing.iter() {
            if self.removed_at[i] != SURVIVES {
                updates.push((i, SURVIVES));
            }
        }
        for &(i, r) in &updates {
            self.removed_at[i] = r;
        }
        self.settled_by = self.settled_by.max(last_removal);
        changed_at_all.sort_unstable();
        changed_at_all.dedup();
        let mut was_survivor = std::mem::take(&mut self.survivors);
        was_survivor.retain(|&i| self.removed_at[i] == SURVIVES);
        let fresh: Vec<usize> = changed_at_all
            .into_iter()
            .filter(|&i| self.removed_at[i] == SURVIVES)
            .collect();
        self.survivors = merge_sorted(&was_survivor, &fresh);
    }
}

/// The union of two ascending lists, ascending, without repeats.
fn merge_sorted(a: &[usize], b: &[usize]) -> Vec<usize> {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() || j < b.len() {
        let take_a = j == b.len() || (i < a.len() && a[i] <= b[j]);
        let v = if take_a { a[i] } else { b[j] };
        if out.last() != Some(&v) {
            out.push(v);
        }
        if take_a {
            i += 1;
        } else {
            j += 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::graph::skeleton::thin;

    fn fresh(input: &[bool], w: usize, h: usize) -> Vec<usize> {
        let mut mask = input.to_vec();
        thin(&mut mask, w, h);
        (0..w * h).filter(|&i| mask[i]).collect()
    }

    /// A fixed LCG, so the tests are stable.
    fn lcg(seed: u64) -> impl FnMut() -> u32 {
        let mut state = seed;
        move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 33) as u32
        }
    }

    #[test]
    fn repaired_thinning_is_the_fresh_thinning_after_every_edit() {
        let mut next = lcg(0x9e37_79b9_7f4a_7c15);
        for case in 0..60 {
            let (w, h) = (3 + (next() % 45) as usize, 3 + (next() % 45) as usize);
            let mut input: Vec<bool> = (0..w * h).map(|_| next() % 100 < 70).collect();
            let mut kept = IncrementalThinning::new();
            assert_eq!(kept.update(w, h, &input), fresh(&input, w, h), "case {case}, start");
            for edit in 0..25 {
                // A rectangle set to foreground or background (space revealed, a wall seen), or
                // a few single pixels flipped.
                if next() % 3 == 0 {
                    for _ in 0..1 + next() % 4 {
                        let i = (next() as usize) % (w * h);
                        input[i] = !input[i];
                    }
                } else {
                    let (x0, y0) = ((next() as usize) % w, (next() as usize) % h);
                    let (x1, y1) = (
                        (x0 + (next() as usize) % 12).min(w - 1),
                        (y0 + (next() as usize) % 12).min(h - 1),
                    );
                    let value = next() % 2 == 0;
                    for y in y0..=y1 {
                        for x in x0..=x1 {
                            input[y * w + x] = value;
                        }
                    }
                }
                assert_eq!(
                    kept.update(w, h, &input),
                    fresh(&input, w, h),
                    "case {case}, edit {edit}: {w}×{h}"
                );
            }
        }
    }

    #[test]
    fn a_new_size_thins_afresh_and_no_change_keeps_the_skeleton() {
        let (w, h) = (20, 12);
        let input: Vec<bool> = (0..w * h)
            .map(|i| (2..10).contains(&(i / w)) && (2..18).contains(&(i % w)))
            .collect();
        let mut kept = IncrementalThinning::new();
        let first = kept.update(w, h, &input).to_vec();
        assert!(!first.is_empty());
        assert_eq!(kept.update(w, h, &input), first);
        let (w2, h2) = (12, 20);
        let tall: Vec<bool> = (0..w2 * h2)
            .map(|i| (2..18).contains(&(i / w2)) && (2..10).contains(&(i % w2)))
            .collect();
        assert_eq!(kept.update(w2, h2, &tall), fresh(&tall, w2, h2));
    }
}
