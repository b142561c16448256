//! Sequence numbers: every sensor frame is the previous one plus one (wrapping at `u32::MAX`).

use super::WireError;

/// Checks that sequence numbers come one after another; reports a gap (lost frames) or a
/// repeat/step back (duplicated or stale frames) as [`WireError::Sequence`].
///
/// After an error the check re-bases on the number received, so one lost frame gives one
/// error, not one per following frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SequenceCheck {
    next: Option<u32>,
}

impl SequenceCheck {
    /// A check that accepts any first number.
    pub const fn new() -> Self {
        Self { next: None }
    }

    /// A check whose first number must be `first` (0 after a [`super::Hello`]).
    pub const fn expecting(first: u32) -> Self {
        Self { next: Some(first) }
    }

    /// The number expected next, if known.
    pub fn expected(&self) -> Option<u32> {
        self.next
    }

    /// A frame came where the next one was expected but could not be decoded (cut short,
    /// corrupted): let it stand for that number, so the frame after it is in sequence and
    /// one spoiled frame costs one period, not two. Nothing changes while no number is known.
    #[inline]
    pub fn skip(&mut self) {
        self.next = self.next.map(|n| n.wrapping_add(1));
    }

    /// Accept `seq` if it is the next one, otherwise report what was expected.
    #[inline]
    pub fn check(&mut self, seq: u32) -> Result<(), WireError> {
        let expected = self.next;
        self.next = Some(seq.wrapping_add(1));
        match expected {
            Some(e) if e != seq => Err(WireError::Sequence {
                expected: e,
                received: seq,
            }),
            _ => Ok(()),
        }
    }
}
