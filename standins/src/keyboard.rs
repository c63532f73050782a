//! Keyboard control of the stand-in cup: a terminal in raw mode and a
//! decoder from key bytes (letters, space, arrow-key escapes) to
//! [`CupCommand`]s.
//!
//! | key | command |
//! |---|---|
//! | `w` / ↑ | pull +1 N |
//! | `s` / ↓ | pull −1 N |
//! | `a` / ← | turn +0.1 N·m (counter-clockwise) |
//! | `d` / → | turn −0.1 N·m |
//! | space | release |
//! | `v` | toggle vacuum loss |
//! | `x` | toggle stall |
//! | `q`, Ctrl-C | quit |

use std::os::fd::AsFd;

use nix::sys::termios::{SetArg, Termios, cfmakeraw, tcgetattr, tcsetattr};

use crate::cup_commands::CupCommand;

/// Pull change per key press, N.
pub const PULL_STEP_N: f64 = 1.0;
/// Turn change per key press, N·m.
pub const TURN_STEP_NM: f64 = 0.1;

/// Help text for the keys.
pub const KEY_HELP: &str = "keys: w/↑ pull +1 N, s/↓ pull −1 N, a/← turn +0.1 N·m, \
                            d/→ turn −0.1 N·m, space release, v vacuum, x stall, q quit";

/// Decodes key bytes, tracking an arrow key's escape sequence (`ESC [ A`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct KeyDecoder {
    escape: u8,
}

impl KeyDecoder {
    /// The command for this byte, if it completes one.
    pub fn push(&mut self, byte: u8) -> Option<CupCommand> {
        match (self.escape, byte) {
            (0, 0x1B) => {
                self.escape = 1;
                return None;
            }
            (1, b'[') => {
                self.escape = 2;
                return None;
            }
            (2, arrow) => {
                self.escape = 0;
                return match arrow {
                    b'A' => Some(CupCommand::AddPull(PULL_STEP_N)),
                    b'B' => Some(CupCommand::AddPull(-PULL_STEP_N)),
                    b'D' => Some(CupCommand::AddTurn(TURN_STEP_NM)),
                    b'C' => Some(CupCommand::AddTurn(-TURN_STEP_NM)),
                    _ => None,
                };
            }
            _ => self.escape = 0,
        }
        match byte {
            b'w' | b'W' => Some(CupCommand::AddPull(PULL_STEP_N)),
            b's' | b'S' => Some(CupCommand::AddPull(-PULL_STEP_N)),
            b'a' | b'A' => Some(CupCommand::AddTurn(TURN_STEP_NM)),
            b'd' | b'D' => Some(CupCommand::AddTurn(-TURN_STEP_NM)),
            b' ' => Some(CupCommand::Release),
            b'v' | b'V' => Some(CupCommand::ToggleVacuum),
            b'x' | b'X' => Some(CupCommand::ToggleStall),
            b'q' | b'Q' | 0x03 => Some(CupCommand::Quit),
            _ => None,
        }
    }
}

/// A terminal switched to raw mode; the old settings come back on drop.
#[derive(Debug)]
pub struct RawTerminal<F: AsFd> {
    fd: F,
    saved: Termios,
}

impl<F: AsFd> RawTerminal<F> {
    /// Switches `fd`'s terminal to raw mode.
    ///
    /// # Errors
    /// `fd` is not a terminal, or its settings cannot be changed.
    pub fn enable(fd: F) -> nix::Result<Self> {
        let saved = tcgetattr(&fd)?;
        let mut raw = saved.clone();
        cfmakeraw(&mut raw);
        tcsetattr(&fd, SetArg::TCSANOW, &raw)?;
        Ok(Self { fd, saved })
    }
}

impl<F: AsFd> Drop for RawTerminal<F> {
    fn drop(&mut self) {
        // Nothing more to do if the terminal is gone.
        let _ = tcsetattr(&self.fd, SetArg::TCSANOW, &self.saved);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decode(bytes: &[u8]) -> Vec<CupCommand> {
        let mut d = KeyDecoder::default();
        bytes.iter().filter_map(|b| d.push(*b)).collect()
    }

    #[test]
    fn letters_and_arrows_map_to_commands() {
        assert_eq!(
            decode(b"w\x1b[Ba\x1b[C v"),
            [
                CupCommand::AddPull(1.0),
                CupCommand::AddPull(-1.0),
                CupCommand::AddTurn(0.1),
                CupCommand::AddTurn(-0.1),
                CupCommand::Release,
                CupCommand::ToggleVacuum,
            ]
        );
        assert_eq!(decode(b"\x03"), [CupCommand::Quit]);
        // An escape that is not an arrow swallows nothing after it.
        assert_eq!(decode(b"\x1bq"), [CupCommand::Quit]);
    }
}
