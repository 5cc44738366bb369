use super::*;

fn tr(v: f64) -> ([f64; 2], [f64; 1], [f64; 2]) {
    ([v, -v], [v / 10.0], [v + 1.0, 0.0])
}

fn push_val(b: &mut ReplayBuffer, v: f64, term: bool, trunc: bool) {
    let (o, a, n) = tr(v);
    b.push(Transition {
        obs: &o,
        action: &a,
        reward: v,
        next_obs: &n,
        terminated: term,
        truncated: trunc,
        demonstration: false,
    })
    .unwrap();
}

#[test]
fn wraps_around_overwriting_oldest() {
    let mut b = ReplayBuffer::new(4, 2, 1, 0).unwrap();
    for i in 0..6 {
        push_val(&mut b, f64::from(i), i == 5, i == 4);
    }
    assert_eq!(b.len(), 4);
    assert_eq!(b.total_pushed(), 6);
    assert_eq!(b.next_slot(), 2);
    // slots 0,1 hold pushes 4,5; slots 2,3 hold pushes 2,3
    let rewards: Vec<f32> = (0..4).map(|s| b.get(s).unwrap().reward).collect();
    assert_eq!(rewards, vec![4.0, 5.0, 2.0, 3.0]);
    let t = b.get(1).unwrap();
    assert_eq!(t.obs, &[5.0, -5.0]);
    assert_eq!(t.action, &[0.5]);
    assert_eq!(t.next_obs, &[6.0, 0.0]);
    assert!(t.terminated && !t.truncated);
    assert!(b.get(0).unwrap().truncated && !b.get(0).unwrap().terminated);
    assert!(b.get(4).is_none());
}

#[test]
fn every_slot_is_sampled_roughly_uniformly() {
    let cap = 50;
    let mut b = ReplayBuffer::new(cap, 2, 1, 9).unwrap();
    for i in 0..(cap + 7) {
        push_val(&mut b, i as f64, false, false);
    }
    let mut counts = vec![0usize; cap];
    let draws = 100_000;
    for _ in 0..draws / 100 {
        let batch = b.sample(100).unwrap();
        for &s in &batch.slots {
            counts[s] += 1;
        }
        // rows agree with the stored slot
        assert_eq!(batch.rewards[0], b.get(batch.slots[0]).unwrap().reward);
    }
    let expect = draws as f64 / cap as f64; // 2000, sd ≈ 44
    for (s, &c) in counts.iter().enumerate() {
        assert!(
            (c as f64 - expect).abs() < 250.0,
            "slot {s} drawn {c} times, expected ≈ {expect}"
        );
    }
}

#[test]
fn partially_filled_buffer_samples_only_stored_slots_including_last() {
    let mut b = ReplayBuffer::new(100, 2, 1, 1).unwrap();
    for i in 0..3 {
        push_val(&mut b, f64::from(i), false, false);
    }
    let batch = b.sample(3000).unwrap();
    assert!(batch.slots.iter().all(|&s| s < 3));
    assert!(batch.slots.contains(&2), "last stored slot never sampled");
    assert!(batch.slots.contains(&0));
}

#[test]
fn rejects_bad_input_without_changing_state() {
    let mut b = ReplayBuffer::new(4, 2, 1, 0).unwrap();
    push_val(&mut b, 1.0, false, false);
    let err = b
        .push(Transition {
            obs: &[f64::NAN, 0.0],
            action: &[0.0],
            reward: 0.0,
            next_obs: &[0.0, 0.0],
            terminated: false,
            truncated: false,
            demonstration: false,
        })
        .unwrap_err();
    assert!(matches!(
        err,
        RlError::NonFinite {
            what: "observation",
            index: 0,
            ..
        }
    ));
    let err = b
        .push(Transition {
            obs: &[0.0],
            action: &[0.0],
            reward: 0.0,
            next_obs: &[0.0, 0.0],
            terminated: false,
            truncated: false,
            demonstration: false,
        })
        .unwrap_err();
    assert!(matches!(
        err,
        RlError::Dimension {
            got: 1,
            expected: 2,
            ..
        }
    ));
    assert!(
        b.push(Transition {
            obs: &[1e300, 0.0],
            action: &[0.0],
            reward: 0.0,
            next_obs: &[0.0, 0.0],
            terminated: false,
            truncated: false,
            demonstration: false,
        })
        .is_err()
    );
    assert_eq!(b.len(), 1);
    assert!(ReplayBuffer::new(4, 2, 1, 0).unwrap().sample(1).is_err());
    assert!(ReplayBuffer::new(0, 2, 1, 0).is_err());
}

#[test]
fn demonstration_flags_are_kept_sampled_and_saved() {
    let mut b = ReplayBuffer::new(6, 2, 1, 9).unwrap();
    for i in 0..6 {
        let (o, a, n) = tr(f64::from(i));
        b.push(Transition {
            obs: &o,
            action: &a,
            reward: f64::from(i),
            next_obs: &n,
            terminated: i == 5,
            truncated: false,
            demonstration: i % 3 == 0,
        })
        .unwrap();
    }
    for s in 0..6 {
        assert_eq!(b.get(s).unwrap().demonstration, s % 3 == 0, "slot {s}");
    }
    let batch = b.sample(40).unwrap();
    assert_eq!(batch.demonstration.len(), 40);
    for (row, &slot) in batch.slots.iter().enumerate() {
        let want = if slot % 3 == 0 { 1.0 } else { 0.0 };
        assert_eq!(batch.demonstration[row], want, "row {row} from slot {slot}");
        // the reward tells which slot the row came from
        assert_eq!(batch.rewards[row], slot as f32);
    }
    let mut bytes = Vec::new();
    b.write_to(&mut bytes).unwrap();
    let c = ReplayBuffer::read_from(bytes.as_slice()).unwrap();
    for s in 0..6 {
        assert_eq!(b.get(s), c.get(s), "slot {s}");
    }
}

#[test]
fn serialisation_round_trips_and_detects_corruption() {
    let mut b = ReplayBuffer::new(5, 2, 1, 4).unwrap();
    for i in 0..7 {
        push_val(&mut b, f64::from(i), i % 3 == 0, i % 2 == 0);
    }
    let _ = b.sample(3).unwrap();
    let mut bytes = Vec::new();
    b.write_to(&mut bytes).unwrap();
    let mut c = ReplayBuffer::read_from(bytes.as_slice()).unwrap();
    assert_eq!(c.len(), b.len());
    assert_eq!(c.next_slot(), b.next_slot());
    for s in 0..5 {
        assert_eq!(b.get(s), c.get(s));
    }
    assert_eq!(b.sample(20).unwrap(), c.sample(20).unwrap());

    let mut bad = bytes.clone();
    let k = bad.len() - 20;
    bad[k] ^= 0x40;
    let err = ReplayBuffer::read_from(bad.as_slice()).unwrap_err();
    assert!(err.to_string().contains("checksum"), "{err}");
    let err = ReplayBuffer::read_from(&bytes[..bytes.len() - 3]).unwrap_err();
    assert!(err.to_string().contains("truncated"), "{err}");
    let err = ReplayBuffer::read_from(&b"NOTRPLY0xxxxxxxx"[..]).unwrap_err();
    assert!(err.to_string().contains("magic"), "{err}");
    assert!(
        matches!(
            err,
            RlError::Format {
                what: "replay buffer",
                ..
            }
        ),
        "{err:?}"
    );
}

/// A writer that always fails, to see the OS error kept as the source.
struct FailingWriter;
impl std::io::Write for FailingWriter {
    fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
        Err(std::io::Error::new(
            std::io::ErrorKind::PermissionDenied,
            "nope",
        ))
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

#[test]
fn write_failure_keeps_the_io_error_as_source() {
    let b = ReplayBuffer::new(2, 1, 1, 0).unwrap();
    let err = b.write_to(FailingWriter).unwrap_err();
    let source = std::error::Error::source(&err)
        .and_then(|s| s.downcast_ref::<std::io::Error>())
        .expect("an io::Error source");
    assert_eq!(source.kind(), std::io::ErrorKind::PermissionDenied);
}

#[test]
fn zero_sizes_name_the_field_and_range() {
    let err = ReplayBuffer::new(4, 0, 1, 0).unwrap_err();
    assert!(
        matches!(
            err,
            RlError::OutOfRange {
                field: "replay buffer obs_dim",
                allowed: ">= 1",
                ..
            }
        ),
        "{err:?}"
    );
    assert!(err.to_string().contains("obs_dim = 0"), "{err}");
}

#[test]
fn storage_the_allocator_refuses_is_an_error_not_an_abort() {
    // 2⁶⁰ observations of one f32: no overflow in the size, but no machine has 4 EiB.
    let e = ReplayBuffer::new(1 << 60, 1, 1, 0).expect_err("refused");
    assert!(
        matches!(
            e,
            RlError::OutOfMemory {
                what: "replay buffer observations",
                bytes
            } if bytes == 4 << 60
        ),
        "{e:?}"
    );
    assert!(
        e.to_string()
            .contains("cannot allocate replay buffer observations")
    );
    // A buffer the allocator grants is zeroed as before.
    let b = ReplayBuffer::new(3, 2, 1, 0).expect("small");
    assert_eq!((b.capacity(), b.len()), (3, 0));
}
