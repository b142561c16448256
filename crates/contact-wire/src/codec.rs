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
    let message =
        postcard::to_slice(message, &mut bytes).map_err(|_| WireError::MessageTooLarge)?;
    let crc = CRC.checksum(message);
    encode_raw(message, crc, out)
}

/// Frame already-serialised message bytes with the CRC `crc` as trailer. [`encode`] passes
/// the true CRC; a device emulator passes a wrong one to inject a checksum fault.
pub fn encode_raw<'a>(
    message: &[u8],
    crc: u32,
    out: &'a mut FrameBuf,
) -> Result<&'a [u8], WireError> {
    let len = message.len();
    if len > MAX_MESSAGE {
        return Err(WireError::MessageTooLarge);
    }
    let mut body = [0u8; MAX_BODY];
    let (head, tail) = body.split_at_mut(len.min(MAX_BODY));
    head.copy_from_slice(message);
    let trailer = tail.get_mut(..CRC_LEN).ok_or(WireError::MessageTooLarge)?;
    trailer.copy_from_slice(&crc.to_le_bytes());
    let body = body
        .get(..len + CRC_LEN)
        .ok_or(WireError::MessageTooLarge)?;
    let (first, rest) = out.split_at_mut(1);
    first.fill(0);
    let encoded = rest
        .get_mut(..MAX_ENCODED)
        .ok_or(WireError::MessageTooLarge)?;
    // Cannot fail: `encoded` holds max_encoding_length(MAX_BODY) bytes.
    let n = cobs::try_encode(body, encoded).map_err(|_| WireError::MessageTooLarge)?;
    *rest.get_mut(n).ok_or(WireError::MessageTooLarge)? = 0;
    out.get(..n + 2).ok_or(WireError::MessageTooLarge)
}

/// Streaming frame decoder for messages of type `M` ([`super::RigMsg`] on the host,
/// [`super::ControllerMsg`] on the device).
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
            return match self.buf.get_mut(self.len) {
                Some(slot) => {
                    *slot = byte;
                    self.len += 1;
                    None
                }
                None => {
                    self.overflow = true;
                    self.len = 0;
                    Some(Err(WireError::Oversize))
                }
            };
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
        let mut rest = bytes;
        while let Some((&b, tail)) = rest.split_first() {
            rest = tail;
            if let Some(r) = self.feed(b) {
                return (Some(r), rest);
            }
        }
        (None, &[])
    }

    fn decode(&mut self, len: usize) -> Result<M, WireError> {
        let body = self.buf.get_mut(..len).ok_or(WireError::Oversize)?;
        let n = cobs_decode_in_place(body)?;
        if n <= CRC_LEN {
            return Err(WireError::TooShort);
        }
        let body = body.get(..n).ok_or(WireError::Cobs)?;
        let (message, trailer) = body.split_at(n - CRC_LEN);
        let trailer: [u8; CRC_LEN] = trailer.try_into().map_err(|_| WireError::TooShort)?;
        let received = u32::from_le_bytes(trailer);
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

/// COBS decoding in place: the decoded length, or [`WireError::Cobs`]. Byte for byte what
/// `cobs::decode_in_place` (0.3) computes (a unit proptest compares the two), written with
/// checked accesses only, so the decoder has no panicking branch for the firmware's
/// panic-free link to trip over.
pub(crate) fn cobs_decode_in_place(buf: &mut [u8]) -> Result<usize, WireError> {
    if buf.is_empty() {
        return Err(WireError::Cobs);
    }
    let end = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
    let (mut src, mut dst) = (0usize, 0usize);
    while src < end {
        let code = usize::from(*buf.get(src).ok_or(WireError::Cobs)?);
        if src + code > end && code != 1 {
            return Err(WireError::Cobs);
        }
        src += 1;
        for _ in 1..code {
            let b = *buf.get(src).ok_or(WireError::Cobs)?;
            *buf.get_mut(dst).ok_or(WireError::Cobs)? = b;
            src += 1;
            dst += 1;
        }
        if code != 0xFF && src < end {
            *buf.get_mut(dst).ok_or(WireError::Cobs)? = 0;
            dst += 1;
        }
    }
    Ok(dst)
}
