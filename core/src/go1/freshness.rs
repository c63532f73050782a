//! Freshness of received HighStates: a replayed or stale state never
//! keeps the link `ok`.
//!
//! The SDK 3.8 `HighState` carries no tick or sequence number (only the
//! low-level `LowState` has `tick`), so "the state's own tick must advance"
//! is judged on the content: a live robot's state is never byte-identical
//! to an earlier one, because its IMU (accelerometer, gyroscope) and joint
//! encoders are noisy floats read anew for every packet. A state whose
//! bytes repeat one of the last [`RECENT_STATES`] accepted states is a
//! replay, a duplicate from the network, or a frozen robot still sending
//! its last buffer: it is counted and does not count as a live robot, so
//! the link goes stale and the loop halts (DESIGN §5, §8).
//!
//! What this cannot catch: a replay of a recorded sequence longer than the
//! window, or a forged state with a valid CRC. The Go1 protocol has no
//! authentication; the address-and-port filter of the link and a wired,
//! isolated robot network are the rest of the defence (docs/hardware.md).

use super::HIGH_STATE_LEN;

/// How many accepted states a new one is compared with: about 2 s of
/// states at the loop's 500 Hz.
pub const RECENT_STATES: usize = 1024;

/// What identifies a HighState's bytes: the plain CRC (bytes 0..1080, the
/// SDK's word loop) and the three bytes 1080..1083 it leaves out. Equal
/// bodies give equal fingerprints, whichever CRC form they were sent in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct StateFingerprint(pub u64);

impl StateFingerprint {
    /// The fingerprint of a HighState packet whose plain CRC is `plain_crc`.
    #[must_use]
    pub fn of(packet: &[u8], plain_crc: u32) -> Self {
        let tail = match packet.get(HIGH_STATE_LEN - 7..HIGH_STATE_LEN - 4) {
            Some(&[a, b, c]) => u64::from(u32::from_le_bytes([a, b, c, 0])),
            _ => 0,
        };
        Self(u64::from(plain_crc) << 32 | tail)
    }
}

/// The fingerprints of the last [`RECENT_STATES`] accepted states, in a
/// fixed ring (no allocation after construction: the control thread uses it).
#[derive(Debug, Clone)]
pub struct Freshness {
    recent: [StateFingerprint; RECENT_STATES],
    len: usize,
    next: usize,
}

impl Default for Freshness {
    fn default() -> Self {
        Self {
            recent: [StateFingerprint::default(); RECENT_STATES],
            len: 0,
            next: 0,
        }
    }
}

impl Freshness {
    /// Whether a state with `fingerprint` is fresh (none of the recent
    /// accepted ones); a fresh one is remembered.
    pub fn admit(&mut self, fingerprint: StateFingerprint) -> bool {
        if self.recent[..self.len].contains(&fingerprint) {
            return false;
        }
        self.recent[self.next] = fingerprint;
        self.next = (self.next + 1) % RECENT_STATES;
        self.len = (self.len + 1).min(RECENT_STATES);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::go1::{CrcForm, FakeGo1, HighCmd, HighState, Mode};

    fn fingerprint(packet: &[u8]) -> StateFingerprint {
        let (_, _, fp) = HighState::decode_with_fingerprint(packet).expect("good packet");
        fp
    }

    #[test]
    fn a_repeat_is_not_fresh_whatever_its_crc_form() {
        let state = HighState {
            mode: Mode::WALK,
            ..HighState::default()
        };
        let plain = state.encode(CrcForm::Plain);
        let encrypted = state.encode(CrcForm::Encrypted);
        let mut fresh = Freshness::default();
        assert!(fresh.admit(fingerprint(&plain)));
        assert!(!fresh.admit(fingerprint(&plain)), "the same bytes again");
        assert!(
            !fresh.admit(fingerprint(&encrypted)),
            "re-sealed in the other form"
        );
    }

    #[test]
    fn a_change_anywhere_in_the_body_is_fresh() {
        let base = HighState::default().encode(CrcForm::Plain);
        let mut fresh = Freshness::default();
        assert!(fresh.admit(fingerprint(&base)));
        // Every byte before the CRC, the three the SDK's CRC leaves out too.
        for index in 2..HIGH_STATE_LEN - 4 {
            let mut packet = HighState::decode(&base)
                .expect("good")
                .encode(CrcForm::Plain);
            packet[index] ^= 0x01;
            let crc = crate::go1::packet_crc(&packet);
            packet[HIGH_STATE_LEN - 4..].copy_from_slice(&crc.to_le_bytes());
            assert!(fresh.admit(fingerprint(&packet)), "byte {index}");
        }
    }

    #[test]
    fn the_window_forgets_the_oldest_state() {
        let mut fresh = Freshness::default();
        for k in 0..=RECENT_STATES as u64 {
            assert!(fresh.admit(StateFingerprint(k)));
        }
        // 0 has left the window; 1 … RECENT_STATES are still in it.
        assert!(fresh.admit(StateFingerprint(0)));
        assert!(!fresh.admit(StateFingerprint(RECENT_STATES as u64)));
        assert!(!fresh.admit(StateFingerprint(2)));
    }

    #[test]
    fn the_stand_in_robot_never_repeats_itself_even_standing_still() {
        // Like a real robot's IMU, the stand-in's readings are noisy: a
        // standing robot's states are all fresh.
        let mut robot = FakeGo1::default();
        let mut fresh = Freshness::default();
        let stand = HighCmd::stand(0xEE);
        for k in 0..5000u32 {
            let now_s = f64::from(k) * 0.002;
            robot.on_cmd(&stand, now_s);
            let packet = robot.step(now_s).encode(CrcForm::Plain);
            assert!(fresh.admit(fingerprint(&packet)), "state {k} repeats");
        }
    }
}
