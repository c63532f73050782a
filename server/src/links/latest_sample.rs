//! The latest MIGHTY sample, handed from the serial reader thread to the
//! control thread lock-free (DESIGN §2: sample-and-hold, the control thread
//! never blocks or allocates).
//!
//! A seqlock over atomics: one [`SamplePublisher`] (the reader thread) and
//! any number of [`SampleReader`]s. The writer makes the version odd, stores
//! the words, then makes it even; a reader retries while the version is odd
//! or changed under it, so it never sees half of one sample and half of
//! another. Every access is an atomic, so there is no `unsafe` and no lock.

use std::hint::spin_loop;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering, fence};
use std::time::{Duration, Instant};

use tandem_core::mighty::Pressures;
use tandem_core::mighty::plausibility::Verdict;

use super::sensor_gate::{pack_verdict, unpack_verdict};

/// One calibrated MIGHTY sample, as the control thread sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorSample {
    /// 1 for the first sample published, then counting up: a reader can tell
    /// a new sample from the one it already holds.
    pub seq: u64,
    /// When the reader thread finished reading the line (monotonic clock).
    pub received_at: Instant,
    /// The raw pressures of the line.
    pub pressures: Pressures,
    /// Chamber forces f_1..f_4 (N, compression positive), DESIGN §4.
    pub chamber_forces_n: [f64; 4],
    /// Human wrench u_h = [f_x N, f_y N, τ_z N·m] in {B} (DESIGN §3).
    pub u_h: [f64; 3],
    /// p_v ≥ the calibration's threshold: the object is off the cup.
    pub vacuum_lost: bool,
    /// The plausibility gate's verdict (DESIGN §8): only an accepted
    /// sample reaches the controller.
    pub verdict: Verdict,
}

impl SensorSample {
    /// Time since the sample was read, zero if `now` is earlier.
    #[must_use]
    pub fn age(&self, now: Instant) -> Duration {
        now.saturating_duration_since(self.received_at)
    }
}

/// seq, time, 5 pressures, 4 forces, 3 wrench components, vacuum flag,
/// verdict.
const WORDS: usize = 1 + 1 + 5 + 4 + 3 + 1 + 1;
/// How often a reader retries a read the writer raced with before giving up
/// for this tick (the writer's critical section is 16 stores).
const MAX_READ_TRIES: usize = 64;

#[derive(Debug)]
struct Shared {
    /// Origin of the stored timestamps.
    epoch: Instant,
    /// Even: stable; odd: a write is in progress. 0: nothing published yet.
    version: AtomicU64,
    words: [AtomicU64; WORDS],
}

/// A new empty slot: the publisher for the reader thread and a reader for
/// the control thread (clone it for more).
#[must_use]
pub fn latest_sample() -> (SamplePublisher, SampleReader) {
    let shared = Arc::new(Shared {
        epoch: Instant::now(),
        version: AtomicU64::new(0),
        words: std::array::from_fn(|_| AtomicU64::new(0)),
    });
    (
        SamplePublisher {
            shared: Arc::clone(&shared),
        },
        SampleReader { shared },
    )
}

/// The single writer of a slot. Not `Clone`: a seqlock has one writer.
#[derive(Debug)]
pub struct SamplePublisher {
    shared: Arc<Shared>,
}

impl SamplePublisher {
    /// Makes `sample` the latest one.
    pub fn publish(&self, sample: &SensorSample) {
        let shared = &*self.shared;
        let words = encode(sample, shared.epoch);
        let version = shared.version.load(Ordering::Relaxed);
        shared
            .version
            .store(version.wrapping_add(1), Ordering::Relaxed);
        // Orders the odd version before the data stores (Boehm 2012, §5).
        fence(Ordering::Release);
        for (slot, word) in shared.words.iter().zip(words) {
            slot.store(word, Ordering::Relaxed);
        }
        shared
            .version
            .store(version.wrapping_add(2), Ordering::Release);
    }
}

/// A reader of a slot; cheap to clone, never blocks, never allocates.
#[derive(Debug, Clone)]
pub struct SampleReader {
    shared: Arc<Shared>,
}

impl SampleReader {
    /// The latest sample, or `None` if nothing was published yet (or, very
    /// rarely, the writer was preempted mid-write for all retries: the
    /// caller holds the sample it had, as it would between samples).
    #[must_use]
    pub fn latest(&self) -> Option<SensorSample> {
        let shared = &*self.shared;
        for _ in 0..MAX_READ_TRIES {
            let before = shared.version.load(Ordering::Acquire);
            if before == 0 {
                return None;
            }
            if before & 1 == 1 {
                spin_loop();
                continue;
            }
            let words: [u64; WORDS] =
                std::array::from_fn(|i| shared.words[i].load(Ordering::Relaxed));
            // Orders the data loads before the second version load.
            fence(Ordering::Acquire);
            let after = shared.version.load(Ordering::Relaxed);
            if before == after {
                return Some(decode(&words, shared.epoch));
            }
            spin_loop();
        }
        None
    }
}

fn encode(s: &SensorSample, epoch: Instant) -> [u64; WORDS] {
    let nanos = u64::try_from(s.received_at.saturating_duration_since(epoch).as_nanos())
        .unwrap_or(u64::MAX);
    let mut w = [0u64; WORDS];
    w[0] = s.seq;
    w[1] = nanos;
    for (dst, x) in w[2..6].iter_mut().zip(s.pressures.chambers) {
        *dst = x.to_bits();
    }
    w[6] = s.pressures.vacuum.to_bits();
    for (dst, x) in w[7..11].iter_mut().zip(s.chamber_forces_n) {
        *dst = x.to_bits();
    }
    for (dst, x) in w[11..14].iter_mut().zip(s.u_h) {
        *dst = x.to_bits();
    }
    w[14] = u64::from(s.vacuum_lost);
    w[15] = pack_verdict(s.verdict);
    w
}

fn decode(w: &[u64; WORDS], epoch: Instant) -> SensorSample {
    SensorSample {
        seq: w[0],
        received_at: epoch + Duration::from_nanos(w[1]),
        pressures: Pressures {
            chambers: std::array::from_fn(|i| f64::from_bits(w[2 + i])),
            vacuum: f64::from_bits(w[6]),
        },
        chamber_forces_n: std::array::from_fn(|i| f64::from_bits(w[7 + i])),
        u_h: std::array::from_fn(|i| f64::from_bits(w[11 + i])),
        vacuum_lost: w[14] != 0,
        verdict: unpack_verdict(w[15]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(k: u64) -> SensorSample {
        let x = k as f64;
        SensorSample {
            seq: k,
            received_at: Instant::now(),
            pressures: Pressures {
                chambers: [x, x + 1.0, x + 2.0, x + 3.0],
                vacuum: x + 4.0,
            },
            chamber_forces_n: [x; 4],
            u_h: [x, -x, 2.0 * x],
            vacuum_lost: k.is_multiple_of(2),
            verdict: if k.is_multiple_of(3) {
                Verdict::Accepted
            } else {
                Verdict::Rejected(tandem_core::mighty::plausibility::Rejection {
                    reason: tandem_core::mighty::plausibility::RejectReason::Jump,
                    field: tandem_core::mighty::plausibility::SampleField::FX,
                })
            },
        }
    }

    #[test]
    fn empty_until_published_then_round_trips() {
        let (publisher, reader) = latest_sample();
        assert_eq!(reader.latest(), None);
        let s = sample(7);
        publisher.publish(&s);
        let got = reader.latest().expect("published");
        assert_eq!(got.seq, 7);
        assert_eq!(got.pressures, s.pressures);
        assert_eq!(got.chamber_forces_n, s.chamber_forces_n);
        assert_eq!(got.u_h, s.u_h);
        assert!(!got.vacuum_lost);
        assert_eq!(got.verdict, s.verdict);
        let skew = got
            .received_at
            .max(s.received_at)
            .duration_since(got.received_at.min(s.received_at));
        assert!(skew < Duration::from_micros(1));
    }

    #[test]
    fn a_reader_never_sees_a_torn_sample() {
        let (publisher, reader) = latest_sample();
        let writer = std::thread::Builder::new()
            .name("seqlock-writer".into())
            .spawn(move || {
                for k in 1..=200_000 {
                    publisher.publish(&sample(k));
                }
            })
            .expect("spawn");
        let mut seen = 0u64;
        let mut last = 0;
        while !writer.is_finished() || seen == 0 {
            if let Some(s) = reader.latest() {
                let expected = sample(s.seq);
                assert_eq!(s.pressures, expected.pressures, "torn at {}", s.seq);
                assert_eq!(s.u_h, expected.u_h);
                assert_eq!(s.vacuum_lost, expected.vacuum_lost);
                assert_eq!(s.verdict, expected.verdict);
                assert!(s.seq >= last, "went backwards");
                last = s.seq;
                seen += 1;
            }
        }
        writer.join().expect("join");
        assert_eq!(reader.latest().map(|s| s.seq), Some(200_000));
    }
}
