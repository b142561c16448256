//! Arbitrary bytes into both decoders (device -> host and host -> device messages), fed whole
//! and split at an arbitrary point: no panic, and every accepted message is exactly the frame
//! the encoder writes for it (no corrupt frame accepted).
//!
//! `cargo +nightly fuzz run decoder -- -max_total_time=600` (from this directory).

#![no_main]

use contact_wire::{encode, ControllerMsg, Decoder, FrameBuf, RigMsg, MAX_FRAME};
use libfuzzer_sys::fuzz_target;
use serde::{de::DeserializeOwned, Serialize};

fn check<M: Serialize + DeserializeOwned + core::fmt::Debug>(bytes: &[u8], split: usize) {
    let mut decoder = Decoder::<M>::new();
    let mut start = 0;
    let (head, tail) = bytes.split_at(split.min(bytes.len()));
    for (i, &b) in head.iter().chain(tail).enumerate() {
        let result = decoder.feed(b);
        if b != 0 {
            continue;
        }
        if let Some(Ok(message)) = result {
            let mut buf: FrameBuf = [0; MAX_FRAME];
            let frame = encode(&message, &mut buf).expect("a decoded message re-encodes");
            assert_eq!(
                &frame[1..frame.len() - 1],
                &bytes[start..i],
                "accepted {message:?} from bytes that are not its frame"
            );
        }
        start = i + 1;
    }
}

fuzz_target!(|data: &[u8]| {
    let split = data.first().map_or(0, |&b| usize::from(b));
    check::<RigMsg>(data, split);
    check::<ControllerMsg>(data, split);
});
