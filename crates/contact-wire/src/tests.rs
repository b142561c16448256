use super::*;
use proptest::prelude::*;
use std::{vec, vec::Vec};

fn f64_any() -> impl Strategy<Value = f64> {
    // Every bit pattern, NaNs and infinities included: the wire must carry them exactly.
    any::<u64>().prop_map(f64::from_bits)
}

fn sensor() -> impl Strategy<Value = SensorFrame> {
    (
        any::<u32>(),
        f64_any(),
        f64_any(),
        f64_any(),
        f64_any(),
        f64_any(),
        any::<u8>(),
    )
        .prop_map(
            |(seq, time, position, velocity, acceleration, force, status)| SensorFrame {
                seq,
                time,
                position,
                velocity,
                acceleration,
                force,
                status,
            },
        )
}

fn rig_msg() -> impl Strategy<Value = RigMsg> {
    prop_oneof![
        sensor().prop_map(RigMsg::Sensor),
        (any::<u8>(), f64_any(), any::<u8>()).prop_map(|(version, period, status)| {
            RigMsg::Hello(Hello {
                version,
                period,
                status,
            })
        }),
    ]
}

fn controller_msg() -> impl Strategy<Value = ControllerMsg> {
    prop_oneof![
        any::<u8>().prop_map(|version| ControllerMsg::Connect { version }),
        (any::<u32>(), f64_any(), any::<u8>()).prop_map(|(seq, command, flags)| {
            ControllerMsg::Command(CommandFrame {
                seq,
                command,
                flags,
            })
        }),
    ]
}

/// Bitwise equality (NaN == NaN when the bits agree), through the postcard bytes.
fn same<M: serde::Serialize>(a: &M, b: &M) -> bool {
    let (mut x, mut y) = ([0u8; MAX_MESSAGE], [0u8; MAX_MESSAGE]);
    postcard::to_slice(a, &mut x).unwrap() == postcard::to_slice(b, &mut y).unwrap()
}

fn frame<M: serde::Serialize>(m: &M) -> Vec<u8> {
    let mut buf = [0u8; MAX_FRAME];
    encode(m, &mut buf).unwrap().to_vec()
}

/// Everything a decoder reports for `bytes`.
fn decode_all<M: serde::de::DeserializeOwned>(bytes: &[u8]) -> Vec<Result<M, WireError>> {
    let mut d = Decoder::<M>::new();
    bytes.iter().filter_map(|&b| d.feed(b)).collect()
}

#[test]
fn crc_is_iso_hdlc() {
    // The catalogue check value of CRC-32/ISO-HDLC, as documented in docs/wire-protocol.md.
    assert_eq!(CRC.checksum(b"123456789"), 0xCBF4_3926);
}

#[test]
fn golden_command_frame() {
    // Pinned byte layout (docs/wire-protocol.md); CRC and COBS computed independently with
    // Python's zlib.crc32 and a reference COBS encoder.
    let m = ControllerMsg::Command(CommandFrame {
        seq: 1,
        command: 1.0,
        flags: flags::STOP,
    });
    assert_eq!(
        frame(&m),
        [
            0x00, 0x03, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x08, 0xf0, 0x3f, 0x01, 0x68,
            0x6c, 0xd6, 0xdf, 0x00
        ]
    );
}

#[test]
fn largest_frame_fits() {
    let m = RigMsg::Sensor(SensorFrame {
        seq: u32::MAX,
        time: f64::MAX,
        position: -1.0,
        velocity: f64::NAN,
        acceleration: 1e300,
        force: -0.0,
        status: 0xFF,
    });
    let f = frame(&m);
    assert!(f.len() <= MAX_FRAME);
    let mut buf = [0u8; MAX_MESSAGE];
    assert_eq!(postcard::to_slice(&m, &mut buf).unwrap().len(), 47);
}

#[test]
fn oversize_frame_is_reported_once_then_resyncs() {
    let mut bytes = vec![0x55u8; 3 * MAX_ENCODED];
    bytes.push(0);
    let good = RigMsg::Hello(Hello {
        version: VERSION,
        period: 1e-3,
        status: 0,
    });
    bytes.extend(frame(&good));
    let out = decode_all::<RigMsg>(&bytes);
    assert_eq!(out, vec![Err(WireError::Oversize), Ok(good)]);
    assert_eq!(WireError::Oversize.class(), ErrorClass::Framing);
}

#[test]
fn good_crc_on_a_wrong_message_is_malformed() {
    let mut buf = [0u8; MAX_FRAME];
    // Variant tag 7 exists in neither direction.
    let f = encode_raw(&[7, 1, 2], CRC.checksum(&[7, 1, 2]), &mut buf).unwrap();
    assert_eq!(decode_all::<RigMsg>(f), vec![Err(WireError::Malformed)]);
    // A host message decoded as a device message leaves bytes over or fails.
    let cmd = frame(&ControllerMsg::Connect { version: 1 });
    assert!(matches!(decode_all::<RigMsg>(&cmd)[..], [Err(_)]));
}

#[test]
fn wrong_crc_is_checksum() {
    let mut buf = [0u8; MAX_FRAME];
    let f = encode_raw(&[0, 1], CRC.checksum(&[0, 1]) ^ 1, &mut buf).unwrap();
    let out = decode_all::<ControllerMsg>(f);
    assert!(matches!(out[..], [Err(WireError::Checksum { .. })]));
    assert_eq!(out[0].unwrap_err().class(), ErrorClass::Checksum);
}

#[test]
fn empty_frames_are_ignored_and_short_ones_rejected() {
    assert!(decode_all::<ControllerMsg>(&[0, 0, 0]).is_empty());
    // COBS of [1, 2] is [3, 1, 2]: two bytes is shorter than a CRC.
    assert_eq!(
        decode_all::<ControllerMsg>(&[0, 3, 1, 2, 0]),
        vec![Err(WireError::TooShort)]
    );
}

#[test]
fn sequence_gap_repeat_and_wrap() {
    let mut s = SequenceCheck::expecting(0);
    assert_eq!(s.check(0), Ok(()));
    assert_eq!(s.check(1), Ok(()));
    assert_eq!(
        s.check(3),
        Err(WireError::Sequence {
            expected: 2,
            received: 3
        })
    );
    // Re-based on 3: one lost frame, one error.
    assert_eq!(s.check(4), Ok(()));
    assert_eq!(
        s.check(4),
        Err(WireError::Sequence {
            expected: 5,
            received: 4
        })
    );
    let mut w = SequenceCheck::expecting(u32::MAX);
    assert_eq!(w.check(u32::MAX), Ok(()));
    assert_eq!(w.check(0), Ok(()));
    assert_eq!(SequenceCheck::new().check(17), Ok(()));
    assert_eq!(
        WireError::Sequence {
            expected: 0,
            received: 1
        }
        .class(),
        ErrorClass::Sequence
    );
}

#[test]
fn an_undecodable_frame_stands_for_the_number_expected() {
    let mut s = SequenceCheck::expecting(7);
    s.skip();
    assert_eq!(s.check(8), Ok(()));
    s.skip();
    s.skip();
    assert_eq!(s.check(11), Ok(()));
    let mut w = SequenceCheck::expecting(u32::MAX);
    w.skip();
    assert_eq!(w.check(0), Ok(()));
    // Before the first number nothing is known, and nothing is assumed.
    let mut n = SequenceCheck::new();
    n.skip();
    assert_eq!(n.expected(), None);
}

/// A frame cut short (its delimiter came early, the rest of its bytes lost) is a framing
/// error at that delimiter, and the frame that follows decodes.
#[test]
fn truncated_frame_then_the_next_frame_decodes() {
    let a = ControllerMsg::Command(CommandFrame {
        seq: 41,
        command: -0.25,
        flags: 0,
    });
    let b = ControllerMsg::Command(CommandFrame {
        seq: 42,
        command: 0.5,
        flags: 0,
    });
    let (mut fa, mut fb) = ([0u8; MAX_FRAME], [0u8; MAX_FRAME]);
    let fa = encode(&a, &mut fa).unwrap().to_vec();
    let fb = encode(&b, &mut fb).unwrap().to_vec();
    // Every cut inside the first frame's body, delimiter early or missing altogether.
    for cut in 2..fa.len() - 1 {
        for early_delimiter in [true, false] {
            let mut line = fa[..cut].to_vec();
            if early_delimiter {
                line.push(0);
            }
            line.extend_from_slice(&fb);
            let out = decode_all::<ControllerMsg>(&line);
            assert_eq!(out.last(), Some(&Ok(b)), "cut {cut}: {out:?}");
            assert_eq!(out.len(), 2, "cut {cut}: {out:?}");
            let e = out[0].unwrap_err();
            assert!(
                matches!(e.class(), ErrorClass::Framing | ErrorClass::Checksum),
                "cut {cut}: {e:?}"
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn device_round_trip(m in rig_msg()) {
        let f = frame(&m);
        prop_assert!(f.len() <= MAX_FRAME);
        prop_assert_eq!(f[0], 0);
        prop_assert_eq!(f[f.len() - 1], 0);
        prop_assert!(f[1..f.len() - 1].iter().all(|&b| b != 0));
        let out = decode_all::<RigMsg>(&f);
        prop_assert_eq!(out.len(), 1);
        prop_assert!(same(out[0].as_ref().unwrap(), &m));
    }

    #[test]
    fn host_round_trip(m in controller_msg()) {
        let out = decode_all::<ControllerMsg>(&frame(&m));
        prop_assert_eq!(out.len(), 1);
        prop_assert!(same(out[0].as_ref().unwrap(), &m));
    }

    /// Any single bit flip anywhere in a frame (delimiters included) is detected: the decoder
    /// reports at least one error and never accepts a message; the next frame still decodes.
    #[test]
    fn single_bit_flip_is_detected(m in rig_msg(), pos in any::<prop::sample::Index>(), bit in 0u8..8) {
        let mut f = frame(&m);
        let i = pos.index(f.len());
        f[i] ^= 1 << bit;
        f.push(0);
        let next = RigMsg::Hello(Hello { version: VERSION, period: 0.5, status: 3 });
        f.extend(frame(&next));
        let out = decode_all::<RigMsg>(&f);
        let (last, before) = out.split_last().unwrap();
        prop_assert!(!before.is_empty(), "flip at {} not detected", i);
        for r in before {
            let e = r.as_ref().unwrap_err();
            prop_assert!(matches!(e.class(), ErrorClass::Framing | ErrorClass::Checksum), "{:?}", e);
        }
        prop_assert_eq!(last, &Ok(next));
    }

    /// After arbitrary garbage, every following frame is decoded, in order.
    #[test]
    fn resync_after_garbage(garbage in prop::collection::vec(any::<u8>(), 0..400), frames in prop::collection::vec(sensor(), 1..5)) {
        let mut bytes = garbage;
        for s in &frames {
            bytes.extend(frame(&RigMsg::Sensor(*s)));
        }
        let out = decode_all::<RigMsg>(&bytes);
        prop_assert!(out.len() >= frames.len());
        let tail = &out[out.len() - frames.len()..];
        for (r, s) in tail.iter().zip(&frames) {
            prop_assert!(same(r.as_ref().unwrap(), &RigMsg::Sensor(*s)));
        }
        // Garbage yields errors, never a message (a false accept would need a CRC match).
        prop_assert!(out[..out.len() - frames.len()].iter().all(|r| r.is_err()));
    }

    /// A decoder fed in arbitrary chunks gives the same messages as byte by byte.
    #[test]
    fn push_in_chunks(frames in prop::collection::vec(sensor(), 1..6), chunk in 1usize..40) {
        let bytes: Vec<u8> = frames.iter().flat_map(|s| frame(&RigMsg::Sensor(*s))).collect();
        let mut d = Decoder::<RigMsg>::new();
        let mut got = Vec::new();
        for mut c in bytes.chunks(chunk) {
            while !c.is_empty() {
                let (r, rest) = d.push(c);
                if let Some(r) = r { got.push(r.unwrap()); }
                c = rest;
            }
        }
        prop_assert_eq!(got.len(), frames.len());
        for (g, s) in got.iter().zip(&frames) {
            prop_assert!(same(g, &RigMsg::Sensor(*s)));
        }
    }

    /// Sequence checking over a stream with frames dropped or repeated: exactly one error per
    /// disturbance, naming the expected and received numbers.
    #[test]
    fn sequence_gaps_are_found(start in any::<u32>(), steps in prop::collection::vec(0u32..4, 1..50)) {
        let mut s = SequenceCheck::expecting(start);
        let mut seq = start;
        prop_assert_eq!(s.check(seq), Ok(()));
        for step in steps {
            let expected = seq.wrapping_add(1);
            seq = seq.wrapping_add(step);
            let r = s.check(seq);
            if step == 1 {
                prop_assert_eq!(r, Ok(()));
            } else {
                prop_assert_eq!(r, Err(WireError::Sequence { expected, received: seq }));
            }
        }
    }

    /// The checked COBS decoder computes what the `cobs` crate's does, on any input.
    #[test]
    fn cobs_decoder_agrees_with_the_cobs_crate(bytes in prop::collection::vec(any::<u8>(), 0..300)) {
        let (mut a, mut b) = (bytes.clone(), bytes);
        let ours = codec::cobs_decode_in_place(&mut a);
        let theirs = cobs::decode_in_place(&mut b);
        match (ours, theirs) {
            (Ok(n), Ok(m)) => {
                prop_assert_eq!(n, m);
                prop_assert_eq!(&a[..n], &b[..m]);
            }
            (Err(_), Err(_)) => {}
            (o, t) => prop_assert!(false, "ours {:?}, cobs {:?}", o, t),
        }
    }

    /// Arbitrary byte streams never panic the decoder, and whatever it accepts is a frame the
    /// encoder would have written byte for byte (no message comes out of bytes that are not
    /// exactly its frame).
    #[test]
    fn arbitrary_bytes_never_give_a_corrupt_message(bytes in prop::collection::vec(any::<u8>(), 0..2000)) {
        assert_accepts_only_true_frames::<RigMsg>(&bytes);
        assert_accepts_only_true_frames::<ControllerMsg>(&bytes);
    }

    /// A stream of good frames with random bits flipped (one to many flips, anywhere,
    /// delimiters included): every message that comes out is one that was sent, in order, and
    /// every frame left untouched by the flips still comes out.
    #[test]
    fn bit_flipped_stream_accepts_only_sent_frames(
        msgs in prop::collection::vec(rig_msg(), 1..12),
        flips in prop::collection::vec((any::<prop::sample::Index>(), 0u8..8), 1..24),
    ) {
        let frames: Vec<Vec<u8>> = msgs.iter().map(frame).collect();
        let mut bytes: Vec<u8> = frames.concat();
        let mut touched = vec![false; frames.len()];
        for (pos, bit) in &flips {
            let i = pos.index(bytes.len());
            bytes[i] ^= 1 << bit;
            // Which frame the byte belongs to (a delimiter flip may damage its neighbour).
            let mut start = 0;
            for (k, f) in frames.iter().enumerate() {
                if i < start + f.len() {
                    touched[k] = true;
                    if i == start && k > 0 { touched[k - 1] = true; }
                    if i == start + f.len() - 1 && k + 1 < frames.len() { touched[k + 1] = true; }
                    break;
                }
                start += f.len();
            }
        }
        let got: Vec<RigMsg> = decode_all::<RigMsg>(&bytes).into_iter().filter_map(Result::ok).collect();
        // Accepted messages are a subsequence of the sent ones...
        let mut sent = msgs.iter().enumerate();
        let mut matched = vec![false; msgs.len()];
        for g in &got {
            let found = sent.by_ref().find(|(_, m)| same(*m, g));
            prop_assert!(found.is_some(), "accepted a message that was never sent: {:?}", g);
            if let Some((k, _)) = found { matched[k] = true; }
        }
        // ... and no untouched frame is lost.
        for k in 0..msgs.len() {
            prop_assert!(touched[k] || matched[k], "untouched frame {} lost", k);
        }
    }
}

/// Every message decoded from `bytes` re-encodes to the exact bytes it came from.
fn assert_accepts_only_true_frames<M>(bytes: &[u8])
where
    M: serde::Serialize + serde::de::DeserializeOwned + core::fmt::Debug,
{
    let mut d = Decoder::<M>::new();
    let mut start = 0;
    for (i, &b) in bytes.iter().enumerate() {
        if b == 0 {
            if let Some(Ok(m)) = d.feed(b) {
                let body = &bytes[start..i];
                let f = frame(&m);
                assert_eq!(&f[1..f.len() - 1], body, "accepted {m:?} from other bytes");
            }
            start = i + 1;
        } else {
            let _ = d.feed(b);
        }
    }
}
