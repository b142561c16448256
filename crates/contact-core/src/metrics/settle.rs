//! Settling (the last exit from the band), the RMS error after settling, and the tail window
//! kept as a fixed ring of block summaries.

use num_traits::Float;

/// Number of blocks the tail window is cut into. The window therefore has a resolution of
/// `tail / TAIL_BLOCKS`: it spans between `TAIL_BLOCKS - 1` and `TAIL_BLOCKS` blocks plus the
/// block being filled.
pub const TAIL_BLOCKS: usize = 16;

/// Running mean update `m + (x - m) / n`, which cannot overflow where `x` and `m` are bounded.
pub(crate) fn running_mean<T: Float>(m: T, x: T, n: u64) -> T {
    let n = T::from(n).unwrap_or_else(T::one);
    m + (x - m) / n
}

/// Summary of one block of consecutive samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Block<T> {
    /// Samples in the block.
    pub samples: u64,
    /// Mean of `f_d(t) - f` over the block.
    pub mean_err: T,
    /// Largest `|f - f_d(t)|` in the block.
    pub max_abs_err: T,
    /// Some sample of the block was out of contact.
    pub lost_contact: bool,
}

impl<T: Float> Block<T> {
    /// A block without samples.
    pub fn empty() -> Self {
        Self {
            samples: 0,
            mean_err: T::zero(),
            max_abs_err: T::zero(),
            lost_contact: false,
        }
    }

    fn push(&mut self, err: T, in_contact: bool) {
        self.samples = self.samples.saturating_add(1);
        self.mean_err = running_mean(self.mean_err, err, self.samples);
        self.max_abs_err = self.max_abs_err.max(err.abs());
        self.lost_contact |= !in_contact;
    }

    fn merge(&mut self, b: &Block<T>) {
        if b.samples == 0 {
            return;
        }
        let samples = self.samples.saturating_add(b.samples);
        let w = T::from(b.samples).unwrap_or_else(T::one) / T::from(samples).unwrap_or_else(T::one);
        self.mean_err = self.mean_err + (b.mean_err - self.mean_err) * w;
        self.samples = samples;
        self.max_abs_err = self.max_abs_err.max(b.max_abs_err);
        self.lost_contact |= b.lost_contact;
    }
}

/// The latest `tail` seconds of the record, as [`TAIL_BLOCKS`] block summaries.
#[derive(Clone, Debug)]
pub struct TailWindow<T> {
    block_len: u64,
    current: Block<T>,
    ring: [Block<T>; TAIL_BLOCKS],
    /// Completed blocks so far (saturating).
    done: u64,
}

/// What the tail window says, split into its older and newer halves for the growth test.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TailStats<T> {
    /// The whole window.
    pub all: Block<T>,
    /// Its older half.
    pub early: Block<T>,
    /// Its newer half.
    pub late: Block<T>,
    /// The window covers the full tail span (enough samples since it started).
    pub full: bool,
}

impl<T: Float> TailWindow<T> {
    /// A window of `TAIL_BLOCKS` blocks of `block_len >= 1` samples each.
    pub fn new(block_len: u64) -> Self {
        Self {
            block_len: block_len.max(1),
            current: Block::empty(),
            ring: [Block::empty(); TAIL_BLOCKS],
            done: 0,
        }
    }

    /// Empties the window.
    pub fn reset(&mut self) {
        *self = Self::new(self.block_len);
    }

    /// Adds one sample with tracking error `err = f_d(t) - f`.
    pub fn push(&mut self, err: T, in_contact: bool) {
        self.current.push(err, in_contact);
        if self.current.samples >= self.block_len {
            self.ring[(self.done % TAIL_BLOCKS as u64) as usize] = self.current;
            self.done = self.done.saturating_add(1);
            self.current = Block::empty();
        }
    }

    /// Summaries of the window, or `None` before its first sample.
    pub fn stats(&self) -> Option<TailStats<T>> {
        // With a partly filled current block, one ring block fewer keeps the span <= tail.
        let want = if self.current.samples > 0 {
            TAIL_BLOCKS - 1
        } else {
            TAIL_BLOCKS
        };
        let have = (self.done.min(want as u64)) as usize;
        let blocks = have + usize::from(self.current.samples > 0);
        if blocks == 0 {
            return None;
        }
        // Walk oldest to newest: ring blocks, then the current one.
        let mut all = Block::empty();
        let mut early = Block::empty();
        let mut late = Block::empty();
        for k in 0..blocks {
            let b = if k < have {
                let idx = (self.done - have as u64 + k as u64) % TAIL_BLOCKS as u64;
                self.ring[idx as usize]
            } else {
                self.current
            };
            all.merge(&b);
            if 2 * k < blocks {
                early.merge(&b);
            } else {
                late.merge(&b);
            }
        }
        Some(TailStats {
            all,
            early,
            late,
            full: have == want,
        })
    }
}

/// Last entry into the band and the RMS error since then.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settling<T> {
    /// Time of the first sample of the current in-band stretch, if the latest sample is in band.
    pub entered: Option<T>,
    /// Mean of `e^2` since `entered`.
    pub mean_sq: T,
    /// Samples since `entered`.
    pub samples: u64,
}

impl<T: Float> Default for Settling<T> {
    fn default() -> Self {
        Self {
            entered: None,
            mean_sq: T::zero(),
            samples: 0,
        }
    }
}

impl<T: Float> Settling<T> {
    /// Adds one sample: `in_band` when in contact and `|e| <= band`.
    pub fn push(&mut self, t: T, err: T, in_band: bool) {
        if !in_band {
            *self = Self::default();
            return;
        }
        if self.entered.is_none() {
            self.entered = Some(t);
        }
        self.samples = self.samples.saturating_add(1);
        self.mean_sq = running_mean(self.mean_sq, err * err, self.samples);
    }

    /// RMS error since the force last entered the band.
    pub fn rms(&self) -> Option<T> {
        (self.samples > 0).then(|| self.mean_sq.sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tail_window_keeps_only_the_latest_blocks() {
        let mut w = TailWindow::<f64>::new(10);
        assert!(w.stats().is_none());
        // 1000 samples of error 5 followed by 160 of error 1: the window sees only the 1s.
        for _ in 0..1000 {
            w.push(5.0, true);
        }
        for _ in 0..160 {
            w.push(1.0, true);
        }
        let s = w.stats().unwrap();
        assert!(s.full);
        assert_eq!(s.all.samples, 160);
        assert_eq!(s.all.mean_err, 1.0);
        assert_eq!(s.all.max_abs_err, 1.0);
        // A partial block: 15 ring blocks + 3 samples.
        for _ in 0..3 {
            w.push(-2.0, false);
        }
        let s = w.stats().unwrap();
        assert_eq!(s.all.samples, 153);
        assert!((s.all.mean_err - (150.0 - 6.0) / 153.0).abs() < 1e-12);
        assert!(s.all.lost_contact && s.late.lost_contact && !s.early.lost_contact);
        assert_eq!(s.late.max_abs_err, 2.0);
    }

    #[test]
    fn short_window_is_not_full() {
        let mut w = TailWindow::<f32>::new(10);
        for _ in 0..25 {
            w.push(1.0, true);
        }
        let s = w.stats().unwrap();
        assert!(!s.full);
        assert_eq!(s.all.samples, 25);
    }

    #[test]
    fn settling_restarts_on_every_exit() {
        let mut s = Settling::<f64>::default();
        s.push(0.0, 0.1, true);
        s.push(0.001, 1.0, false);
        assert_eq!(s.rms(), None);
        s.push(0.002, 0.3, true);
        s.push(0.003, 0.4, true);
        assert_eq!(s.entered, Some(0.002));
        assert!((s.rms().unwrap() - (0.125f64).sqrt()).abs() < 1e-12);
    }
}
