//! The frame protocol between the host and a rig device: a serial line that is framed,
//! CRC-checked and sequence numbered. `no_std` and heap-free, so the host (`contact-io`) and
//! the firmware on the microcontroller share one codec.
//!
//! One frame on the wire is
//!
//! ```text
//! 0x00 | COBS( postcard(message) | CRC-32/ISO-HDLC(postcard(message)) as u32 LE ) | 0x00
//! ```
//!
//! * [`postcard`] serialises the message: varint integers, `f64` as its 8 IEEE-754 bytes
//!   (little endian), so values cross the line bit for bit, NaN payloads included.
//! * The CRC-32/ISO-HDLC (polynomial `0x04C11DB7`, reflected, init and xor-out `0xFFFFFFFF`;
//!   the Ethernet/zlib CRC) of the postcard bytes is appended, least significant byte first.
//! * COBS removes every `0x00` from the result so `0x00` delimits frames. A frame is both
//!   preceded and followed by `0x00`: after line noise the leading delimiter ends the garbage,
//!   so the first good frame is never lost. Empty frames (two delimiters in a row) are ignored.
//!
//! Messages are named by the side that sends them, whichever machine runs it: the rig sends
//! [`RigMsg`]s ([`Hello`], [`SensorFrame`]), the controller [`ControllerMsg`]s
//! ([`ControllerMsg::Connect`], [`CommandFrame`]); the controller is the host's runner, or the
//! firmware when it runs on the microcontroller. Sensor frames carry a sequence number that
//! increases by one per frame (wrapping); a command carries the sequence number of the sensor
//! frame it answers. [`SequenceCheck`] reports gaps and repeats. The full description, with
//! the lockstep rules, is `docs/wire-protocol.md`.
//!
//! Everything here works in fixed-size buffers: encoding and decoding a frame never allocate,
//! and no path panics (the firmware links with a panic handler that fails the link if one
//! could).
//!
//! Features: `std` (off by default) implements `std::error::Error` for [`WireError`].

#![no_std]
#![deny(
    clippy::panic,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing
)]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::indexing_slicing))]

#[cfg(any(test, feature = "std"))]
extern crate std;

mod codec;
mod message;
mod sequence;
#[cfg(test)]
mod tests;

pub use codec::{encode, encode_raw, Decoder, FrameBuf};
pub use message::{
    flags, status, CommandFrame, ControllerMsg, Hello, RigMsg, SensorFrame, VERSION,
};
pub use sequence::SequenceCheck;

use core::fmt;

/// The CRC appended to every frame: CRC-32/ISO-HDLC (poly `0x04C11DB7`, reflected, init and
/// xor-out `0xFFFF_FFFF`, check value `0xCBF4_3926`).
pub const CRC: crc::Crc<u32> = crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC);

/// Bytes of the CRC trailer.
pub const CRC_LEN: usize = 4;

/// Largest postcard-encoded message, bytes (a [`SensorFrame`] needs at most 47).
pub const MAX_MESSAGE: usize = 60;

/// Largest decoded frame body: message plus CRC.
pub const MAX_BODY: usize = MAX_MESSAGE + CRC_LEN;

/// Largest COBS-encoded body (without delimiters).
pub const MAX_ENCODED: usize = cobs::max_encoding_length(MAX_BODY);

/// Largest frame on the wire, both delimiters included.
pub const MAX_FRAME: usize = MAX_ENCODED + 2;

/// What can go wrong with a frame. [`WireError::class`] sorts the variants into the classes a
/// rig reports (framing, checksum, sequence).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum WireError {
    /// More bytes than [`MAX_ENCODED`] before a delimiter ([`ErrorClass::Framing`]).
    Oversize,
    /// The bytes between two delimiters are not valid COBS ([`ErrorClass::Framing`]).
    Cobs,
    /// A body shorter than the CRC trailer plus one byte ([`ErrorClass::Framing`]).
    TooShort,
    /// The CRC over the message does not match the trailer ([`ErrorClass::Checksum`]).
    Checksum {
        /// The CRC computed over the received message.
        computed: u32,
        /// The CRC the frame carried.
        received: u32,
    },
    /// A body with a good CRC that is not a message of the expected direction, or has
    /// bytes left over ([`ErrorClass::Framing`]).
    Malformed,
    /// A sequence number other than the next one ([`ErrorClass::Sequence`]).
    Sequence {
        /// The number that should have come.
        expected: u32,
        /// The number that came.
        received: u32,
    },
    /// A message too large for [`MAX_MESSAGE`] (encoder side, [`ErrorClass::Encode`]).
    MessageTooLarge,
}

/// The class of a [`WireError`]: what a receiver counts it as.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ErrorClass {
    /// The bytes do not form a frame of the expected direction (COBS, length, message).
    Framing,
    /// The frame's CRC does not match its message.
    Checksum,
    /// A good frame out of sequence (lost, repeated or stale).
    Sequence,
    /// The message could not be encoded.
    Encode,
}

impl WireError {
    /// The class of the error.
    pub fn class(&self) -> ErrorClass {
        match self {
            WireError::Oversize | WireError::Cobs | WireError::TooShort | WireError::Malformed => {
                ErrorClass::Framing
            }
            WireError::Checksum { .. } => ErrorClass::Checksum,
            WireError::Sequence { .. } => ErrorClass::Sequence,
            WireError::MessageTooLarge => ErrorClass::Encode,
        }
    }
}

impl fmt::Display for WireError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            WireError::Oversize => write!(f, "frame longer than {MAX_ENCODED} bytes"),
            WireError::Cobs => f.write_str("invalid COBS encoding"),
            WireError::TooShort => f.write_str("frame shorter than its CRC"),
            WireError::Checksum { computed, received } => write!(
                f,
                "CRC mismatch: computed {computed:#010x}, frame carries {received:#010x}"
            ),
            WireError::Malformed => f.write_str("CRC good but not a valid message"),
            WireError::Sequence { expected, received } => {
                write!(f, "sequence {received}, expected {expected}")
            }
            WireError::MessageTooLarge => {
                write!(f, "message longer than {MAX_MESSAGE} bytes")
            }
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for WireError {}
