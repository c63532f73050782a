//! E-stop identity (DESIGN §8, ISO 13850): every press has a sequence
//! number and a source, and only a reset that names the latest press can
//! clear the latch. A reset sent before an e-stop was seen cannot name it,
//! so no request already in flight can undo a press.
//!
//! The server carries presses into the control thread as one packed `u64`
//! (sequence number and source), so an e-stop needs no queue slot, no lock
//! and no allocation; [`EstopPress::pack`] and [`EstopPress::unpack`] are
//! that encoding.

use serde::{Deserialize, Serialize};

/// Who pressed the e-stop.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum EstopSource {
    /// A REST client (`POST /api/control/estop` without a source).
    #[default]
    Rest,
    /// The dashboard's E-STOP button or its Space key.
    Dashboard,
    /// A Foxglove / Lichtblick client.
    Foxglove,
    /// The process itself: SIGINT/SIGTERM, or a panic of the control path.
    Signal,
    /// A script, by the automation token (whatever source its body names):
    /// the one source the automation token may reset ([`super::Role`]).
    Script,
    /// A ROS 2 node, on the e-stop topic (`tandem serve --ros2
    /// --ros2-control`, docs/ros2.md).
    Ros2,
}

impl EstopSource {
    /// Every source, in code order.
    pub const ALL: [Self; 6] = [
        Self::Rest,
        Self::Dashboard,
        Self::Foxglove,
        Self::Signal,
        Self::Script,
        Self::Ros2,
    ];

    /// The wire name.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Rest => "rest",
            Self::Dashboard => "dashboard",
            Self::Foxglove => "foxglove",
            Self::Signal => "signal",
            Self::Script => "script",
            Self::Ros2 => "ros2",
        }
    }

    const fn code(self) -> u64 {
        match self {
            Self::Rest => 0,
            Self::Dashboard => 1,
            Self::Foxglove => 2,
            Self::Signal => 3,
            Self::Script => 4,
            Self::Ros2 => 5,
        }
    }

    const fn from_code(code: u64) -> Self {
        match code {
            1 => Self::Dashboard,
            2 => Self::Foxglove,
            3 => Self::Signal,
            4 => Self::Script,
            5 => Self::Ros2,
            _ => Self::Rest,
        }
    }
}

/// One e-stop press: its number (1, 2, … since the server started) and
/// its source.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
pub struct EstopPress {
    /// Sequence number, from 1; a later press has a larger number.
    pub seq: u64,
    /// Who pressed it.
    pub source: EstopSource,
}

impl EstopPress {
    /// Bits of the packed word that hold the source.
    const SOURCE_BITS: u32 = 8;

    /// The packed word: `seq << 8 | source`. 0 means "never pressed".
    #[must_use]
    pub const fn pack(self) -> u64 {
        (self.seq << Self::SOURCE_BITS) | self.source.code()
    }

    /// The press a packed word holds; `None` for 0 (never pressed).
    #[must_use]
    pub const fn unpack(word: u64) -> Option<Self> {
        let seq = word >> Self::SOURCE_BITS;
        if seq == 0 {
            None
        } else {
            Some(Self {
                seq,
                source: EstopSource::from_code(word & ((1 << Self::SOURCE_BITS) - 1)),
            })
        }
    }

    /// The word after one more press by `source` on top of `word`.
    #[must_use]
    pub const fn next_word(word: u64, source: EstopSource) -> u64 {
        Self {
            seq: (word >> Self::SOURCE_BITS) + 1,
            source,
        }
        .pack()
    }
}

/// Whether a reset naming `named` may be queued, given the server's
/// e-stop word at the moment the request is received: a reset may not
/// name a press that has not happened yet (a guessed number would clear a
/// press that comes after the request was sent). The control thread then
/// applies it only if it names the latest press ([`super::transition`]).
///
/// # Errors
/// [`Refusal::ResetNamesAnotherEstop`] for a number beyond the latest press.
pub fn reset_admissible(named: Option<u64>, word_now: u64) -> Result<(), super::Refusal> {
    let latest = EstopPress::unpack(word_now).map_or(0, |p| p.seq);
    match named {
        Some(n) if n > latest || n == 0 => Err(super::Refusal::ResetNamesAnotherEstop),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packing_round_trips_and_counts_up() {
        assert_eq!(EstopPress::unpack(0), None);
        let mut word = 0;
        for (k, source) in EstopSource::ALL.iter().cycle().take(9).enumerate() {
            word = EstopPress::next_word(word, *source);
            let press = EstopPress::unpack(word).expect("pressed");
            assert_eq!(press.seq, k as u64 + 1);
            assert_eq!(press.source, *source);
            assert_eq!(press.pack(), word);
        }
    }

    #[test]
    fn a_reset_cannot_name_a_press_not_yet_made() {
        let one = EstopPress::next_word(0, EstopSource::Rest);
        assert!(reset_admissible(None, 0).is_ok());
        assert!(reset_admissible(Some(1), 0).is_err());
        assert!(reset_admissible(Some(1), one).is_ok());
        assert!(reset_admissible(Some(2), one).is_err());
        assert!(reset_admissible(Some(0), one).is_err());
    }

    #[test]
    fn wire_names() {
        for s in EstopSource::ALL {
            assert_eq!(
                serde_json::to_string(&s).expect("ser"),
                format!("\"{}\"", s.as_str())
            );
        }
        let press = EstopPress {
            seq: 3,
            source: EstopSource::Dashboard,
        };
        assert_eq!(
            serde_json::to_value(press).expect("ser"),
            serde_json::json!({"seq": 3, "source": "dashboard"})
        );
    }
}
