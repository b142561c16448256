//! Line-oriented text output to the host through semihosting (QEMU's stdout).

use cortex_m_semihosting::hio::{self, HostStream};

/// The host's standard output, or nothing when no debugger answers.
pub struct Console {
    out: Option<HostStream>,
}

impl Console {
    /// Open the host's stdout.
    pub fn new() -> Self {
        Self {
            out: hio::hstdout().ok(),
        }
    }

    /// Write text. Out of line, as the other writers.
    #[inline(never)]
    pub fn str(&mut self, s: &str) -> &mut Self {
        if let Some(out) = self.out.as_mut() {
            // A lost line cannot be reported anywhere else; the host notices missing keys.
            let _ = out.write_all(s.as_bytes());
        }
        self
    }

    /// Write an unsigned integer in decimal. Out of line: inlined into each caller it is most
    /// of a KiB each time.
    #[inline(never)]
    pub fn dec(&mut self, v: u64) -> &mut Self {
        // Long division by 10 over 16-bit limbs, so only the core's 32-bit `udiv` is used:
        // a `u64 % 10` would link compiler-rt's 64-bit division (most of a KiB of flash).
        let mut limbs = [
            (v >> 48) as u32,
            (v >> 32) as u32 & 0xFFFF,
            (v >> 16) as u32 & 0xFFFF,
            v as u32 & 0xFFFF,
        ];
        let mut buf = [0u8; 20];
        let mut i = buf.len();
        loop {
            let mut rem = 0u32;
            for limb in limbs.iter_mut() {
                let cur = (rem << 16) | *limb;
                *limb = cur / 10;
                rem = cur % 10;
            }
            i -= 1;
            if let Some(b) = buf.get_mut(i) {
                *b = b'0' + rem as u8;
            }
            if limbs.iter().all(|&l| l == 0) || i == 0 {
                break;
            }
        }
        self.bytes(buf.get(i..).unwrap_or(&[]))
    }

    /// Write `v` as `0x` and `digits` hex digits.
    pub fn hex(&mut self, v: u64, digits: u32) -> &mut Self {
        let mut buf = [0u8; 18];
        buf[0] = b'0';
        buf[1] = b'x';
        let digits = digits.clamp(1, 16);
        for k in 0..digits {
            let nibble = ((v >> (4 * (digits - 1 - k))) & 0xF) as u8;
            if let Some(b) = buf.get_mut(2 + k as usize) {
                *b = if nibble < 10 {
                    b'0' + nibble
                } else {
                    b'a' + nibble - 10
                };
            }
        }
        self.bytes(buf.get(..2 + digits as usize).unwrap_or(&[]))
    }

    /// Write `key=0x<bits of v>` (the host turns the bits back into the `f32`).
    pub fn f32_bits(&mut self, key: &str, v: f32) -> &mut Self {
        self.str(" ")
            .str(key)
            .str("=")
            .hex(u64::from(v.to_bits()), 8)
    }

    /// Write ` key=<decimal>`.
    #[inline(never)]
    pub fn kv(&mut self, key: &str, v: u64) -> &mut Self {
        self.str(" ").str(key).str("=").dec(v)
    }

    fn bytes(&mut self, b: &[u8]) -> &mut Self {
        if let Some(out) = self.out.as_mut() {
            let _ = out.write_all(b);
        }
        self
    }
}

impl Default for Console {
    fn default() -> Self {
        Self::new()
    }
}
