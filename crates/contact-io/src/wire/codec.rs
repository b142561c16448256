//! Encoding a message into a frame, and the streaming decoder.

use super::{WireError, CRC, CRC_LEN, MAX_BODY, MAX_ENCODED, MAX_FRAME, MAX_MESSAGE};
use core::marker::PhantomData;
use serde::de::DeserializeOwned;
use serde::Serialize;

/// A buffer that holds one encoded frame.
pub type FrameBuf = [u8; MAX_FRAME];

/// Encode `message` into `out` as one delimited frame (see the module docs); returns the
/// bytes to send. No allocation.
pub fn encode<'a, M: Serialize>(message: &M, out: &'a mut FrameBuf) -> Result<&'a [u8], WireError> {
    let mut bytes = [0u8; MAX_MESSAGE];
    let len = postcard::to_slice(message, &mut bytes)
        .map_err(|_| WireError::MessageTooLarge)?
        .len();
    let crc = CRC.checksum(&bytes[..len]);
    encode_raw(&bytes[..len], crc, out)
}

/// Frame already-serialised message bytes with the CRC `crc` as trailer. [`encode`] passes
/// the true CRC; a device emulator passes a wrong one to inject a checksum fault.
pub fn encode_raw<'a>(
    message: &[u8],
    crc: u32,
    out: &'a mut FrameBuf,
) -> Result<&'a [u8], WireError> {
    if message.len() > MAX_MESSAGE {
        return Err(WireError::MessageTooLarge);
    }
    let mut body = [0u8; MAX_BODY];
    body[..message.len()].copy_from_slice(message);
    body[message.len()..message.len() + CRC_LEN].copy_from_slice(&crc.to_le_bytes());
    let body = &body[..message.len() + CRC_LEN];
    out[0] = 0;
    // Cannot fail: `out` holds max_encoding_length(MAX_BODY) + 2 bytes.
    let n = cobs::try_encode(body, &mut out[1..MAX_FRAME - 1])
        .map_err(|_| WireError::MessageTooLarge)?;
    out[1 + n] = 0;
    Ok(&out[..n + 2])
}

/// Streaming frame decoder for messages of type `M` ([`super::DeviceMsg`] on the host,
/// [`super::HostMsg`] on the device).
///
/// Feed it bytes as they arrive; it returns a message or a typed error at each delimiter and
/// resynchronises on the next `0x00` after any error, so garbage on the line costs at most
/// the frame it overlaps. Holds one frame in a fixed buffer; never allocates.
#[derive(Clone, Debug)]
pub struct Decoder<M> {
    buf: [u8; MAX_ENCODED],
    len: usize,
    overflow: bool,
    _message: PhantomData<fn() -> M>,
}

impl<M> Default for Decoder<M> {
    fn default() -> Self {
        Self::new()
    }
}

impl<M> Decoder<M> {
    /// An empty decoder.
    pub const fn new() -> Self {
        Self {
            buf: [0; MAX_ENCODED],
            len: 0,
            overflow: false,
            _message: PhantomData,
        }
    }

    /// Forget any partial frame (the next byte starts a new one).
    pub fn reset(&mut self) {
        self.len = 0;
        self.overflow = false;
    }

    /// Bytes of the partial frame held.
    pub fn pending(&self) -> usize {
        self.len
    }
}

impl<M: DeserializeOwned> Decoder<M> {
    /// Feed one byte. Returns `Some` at the end of a frame (a message or why it was rejected)
    /// and once when a frame grows past [`MAX_ENCODED`] ([`WireError::Oversize`]; the rest of
    /// that frame is skipped).
    #[inline]
    pub fn feed(&mut self, byte: u8) -> Option<Result<M, WireError>> {
        if byte != 0 {
            if self.overflow {
                return None;
            }
            if self.len == MAX_ENCODED {
                self.overflow = true;
                self.len = 0;
                return Some(Err(WireError::Oversize));
            }
            self.buf[self.len] = byte;
            self.len += 1;
            return None;
        }
        let len = self.len;
        let overflow = self.overflow;
        self.reset();
        if overflow || len == 0 {
            // The end of an oversize frame (already reported) or an empty frame.
            return None;
        }
        Some(self.decode(len))
    }

    /// Feed bytes until the first complete frame (or error); returns it and the bytes not yet
    /// consumed.
    #[inline]
    pub fn push<'a>(&mut self, bytes: &'a [u8]) -> (Option<Result<M, WireError>>, &'a [u8]) {
        for (i, &b) in bytes.iter().enumerate() {
            if let Some(r) = self.feed(b) {
                return (Some(r), &bytes[i + 1..]);
            }
        }
        (None, &[])
    }

    fn decode(&mut self, len: usize) -> Result<M, WireError> {
        let body = &mut self.buf[..len];
        let n = cobs::decode_in_place(body).map_err(|_| WireError::Cobs)?;
        if n <= CRC_LEN {
            return Err(WireError::TooShort);
        }
        let (message, trailer) = body[..n].split_at(n - CRC_LEN);
        let received = u32::from_le_bytes([trailer[0], trailer[1], trailer[2], trailer[3]]);
        let computed = CRC.checksum(message);
        if computed != received {
            return Err(WireError::Checksum { computed, received });
        }
        match postcard::take_from_bytes::<M>(message) {
            Ok((m, [])) => Ok(m),
            _ => Err(WireError::Malformed),
        }
    }
}
