//! The native console's gamepad on Linux, read from the kernel's evdev
//! interface (`/dev/input/event*`) with the pure-Rust `evdev` crate: no
//! libudev, so the build needs no system library. The first device with
//! the gamepad button (`BTN_SOUTH`) and a stick (`ABS_X`, `ABS_Y`) is
//! opened non-blocking; each poll reads its key and axis state (two
//! ioctls and an empty read, no allocation), which [`drive_input`] maps
//! onto [`standard`]. Hot-plug without udev: while no pad is open the
//! directory is scanned again at most every [`RESCAN`], and a pad whose
//! read fails (unplugged) is dropped.

use std::fs::OpenOptions;
use std::io;
use std::os::unix::fs::OpenOptionsExt;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use evdev::raw_stream::RawDevice;
use evdev::{AbsoluteAxisCode as Abs, KeyCode as Key};

use super::{Gamepad, GamepadSource, standard};
use crate::model::drive::DriveInput;

/// Where Linux puts its input devices.
pub const INPUT_DIR: &str = "/dev/input";
/// While no pad is open, the directory is scanned at most this often.
pub const RESCAN: Duration = Duration::from_secs(2);
/// What still drives when no pad can be read, for the log line.
const FALLBACK: &str = "the keyboard still drives (Shift + W/S, A/D, Q/E)";

/// One absolute axis: its value and its range (the absinfo's min, max).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RawAxis {
    /// The value now.
    pub value: i32,
    /// The least value the device reports.
    pub min: i32,
    /// The greatest value the device reports.
    pub max: i32,
}

impl RawAxis {
    /// The axis's share of its range, in [0, 1]; a range without width
    /// (min ≥ max) is 0.
    fn share(self) -> f64 {
        let (lo, hi) = (f64::from(self.min), f64::from(self.max));
        if hi <= lo {
            return 0.0;
        }
        ((f64::from(self.value) - lo) / (hi - lo)).clamp(0.0, 1.0)
    }

    /// As a stick: [-1, 1] across the range, 0 at its centre (and for a
    /// range without width).
    #[must_use]
    pub fn stick(self) -> f64 {
        if self.max <= self.min {
            0.0
        } else {
            2.0 * self.share() - 1.0
        }
    }

    /// As a trigger: [0, 1] from released (min) to pressed (max).
    #[must_use]
    pub fn trigger(self) -> f64 {
        self.share()
    }
}

/// A pad's state as evdev gives it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RawPad {
    /// The shoulder buttons: `BTN_TL`, `BTN_TR`.
    pub shoulders: [bool; 2],
    /// The digital triggers (or an analog trigger's click): `BTN_TL2`,
    /// `BTN_TR2`; pressed is a trigger pressed fully.
    pub trigger_buttons: [bool; 2],
    /// The analog triggers (left, right), where the pad has them.
    pub triggers: [Option<RawAxis>; 2],
    /// The left stick: `ABS_X` (right positive), `ABS_Y` (down positive,
    /// as Linux reports it).
    pub left: [RawAxis; 2],
    /// The right stick's x, where the pad has one.
    pub right_x: Option<RawAxis>,
}

/// A pad's evdev state as the drive reads it: sticks normalised to
/// [-1, 1] with y flipped to point up, triggers to [0, 1], then
/// [`standard`].
#[must_use]
pub fn drive_input(pad: &RawPad) -> DriveInput {
    let trigger = |i: usize| {
        if pad.trigger_buttons[i] {
            1.0
        } else {
            pad.triggers[i].map_or(0.0, RawAxis::trigger)
        }
    };
    standard(
        pad.shoulders,
        [trigger(0), trigger(1)],
        [pad.left[0].stick(), -pad.left[1].stick()],
        pad.right_x.map_or(0.0, RawAxis::stick),
    )
}

/// Which axes carry a pad's right stick and its analog triggers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// The right stick's x.
    pub right_x: Option<Abs>,
    /// The analog triggers, left and right.
    pub triggers: [Option<Abs>; 2],
}

/// The layout of a pad with the axes `has` says: the right stick on
/// `ABS_RX`, the triggers on `ABS_Z`/`ABS_RZ` (xpad, hid-playstation) or
/// else `ABS_BRAKE`/`ABS_GAS`. A pad without `ABS_RX` (a DirectInput
/// layout) has its right stick on `ABS_Z`/`ABS_RZ`, centred at rest: read
/// as triggers they would sit at half, so they are the stick there and
/// the triggers are buttons.
#[must_use]
pub fn layout(has: impl Fn(Abs) -> bool) -> Layout {
    let pick = |first: Abs, second: Abs| {
        if has(first) {
            Some(first)
        } else if has(second) {
            Some(second)
        } else {
            None
        }
    };
    if has(Abs::ABS_RX) {
        Layout {
            right_x: Some(Abs::ABS_RX),
            triggers: [
                pick(Abs::ABS_Z, Abs::ABS_BRAKE),
                pick(Abs::ABS_RZ, Abs::ABS_GAS),
            ],
        }
    } else {
        Layout {
            right_x: has(Abs::ABS_Z).then_some(Abs::ABS_Z),
            triggers: [
                has(Abs::ABS_BRAKE).then_some(Abs::ABS_BRAKE),
                has(Abs::ABS_GAS).then_some(Abs::ABS_GAS),
            ],
        }
    }
}

/// An open gamepad.
#[derive(Debug)]
struct Pad {
    device: RawDevice,
    path: PathBuf,
    name: String,
    layout: Layout,
}

impl Pad {
    /// Opens `path` non-blocking; `Ok(None)` where it is an input device
    /// but not a gamepad.
    fn open(path: &Path) -> io::Result<Option<Self>> {
        let file = OpenOptions::new()
            .read(true)
            .custom_flags(libc::O_NONBLOCK)
            .open(path)?;
        // Not an evdev device (a regular file, another character device):
        // its first ioctl fails.
        let device = RawDevice::try_from(file)?;
        let keys = device.supported_keys();
        let axes = device.supported_absolute_axes();
        let has = |a: Abs| axes.is_some_and(|s| s.contains(a));
        let gamepad =
            keys.is_some_and(|k| k.contains(Key::BTN_SOUTH)) && has(Abs::ABS_X) && has(Abs::ABS_Y);
        if !gamepad {
            return Ok(None);
        }
        let layout = layout(has);
        let name = device.name().unwrap_or("gamepad").to_owned();
        Ok(Some(Self {
            device,
            path: path.to_owned(),
            name,
            layout,
        }))
    }

    /// The pad's state now; an error where it is gone (unplugged).
    fn read(&mut self) -> io::Result<RawPad> {
        // The state comes from ioctls; the queued events are read only to
        // keep the queue empty and to see an unplugged pad (ENODEV).
        for _ in 0..8 {
            match self.device.fetch_events() {
                Ok(events) => {
                    if events.count() == 0 {
                        break;
                    }
                }
                Err(e) if e.kind() == io::ErrorKind::WouldBlock => break,
                Err(e) => return Err(e),
            }
        }
        let keys = self.device.get_key_state()?;
        let abs = self.device.get_abs_state()?;
        let axis = |a: Abs| {
            let info = abs[usize::from(a.0)];
            RawAxis {
                value: info.value,
                min: info.minimum,
                max: info.maximum,
            }
        };
        Ok(RawPad {
            shoulders: [keys.contains(Key::BTN_TL), keys.contains(Key::BTN_TR)],
            trigger_buttons: [keys.contains(Key::BTN_TL2), keys.contains(Key::BTN_TR2)],
            triggers: self.layout.triggers.map(|t| t.map(axis)),
            left: [axis(Abs::ABS_X), axis(Abs::ABS_Y)],
            right_x: self.layout.right_x.map(axis),
        })
    }
}

/// What a scan of the input directory found.
#[derive(Debug)]
enum Scan {
    Found(Box<Pad>),
    /// The directory could not be listed (missing, no permission).
    NoDir(io::Error),
    /// No gamepad among `devices` event devices, `denied` of which could
    /// not be opened for want of permission.
    None {
        devices: usize,
        denied: usize,
    },
}

/// Looks for a gamepad among `dir`'s `event*` devices, in their order.
fn scan(dir: &Path) -> Scan {
    let entries = match std::fs::read_dir(dir) {
        Ok(entries) => entries,
        Err(e) => return Scan::NoDir(e),
    };
    let mut events: Vec<(u32, PathBuf)> = entries
        .filter_map(Result::ok)
        .filter_map(|entry| {
            let name = entry.file_name();
            let n = name.to_str()?.strip_prefix("event")?.parse().ok()?;
            Some((n, entry.path()))
        })
        .collect();
    events.sort_unstable();
    let mut denied = 0;
    for (_, path) in &events {
        match Pad::open(path) {
            Ok(Some(pad)) => return Scan::Found(Box::new(pad)),
            Ok(None) => {}
            Err(e) if e.kind() == io::ErrorKind::PermissionDenied => denied += 1,
            Err(_) => {}
        }
    }
    Scan::None {
        devices: events.len(),
        denied,
    }
}

/// The one line the console logs where a scan found no pad: why, and that
/// the keyboard still drives.
fn no_pad_line(dir: &Path, scan: &Scan) -> String {
    let dir = dir.display();
    match scan {
        Scan::Found(_) => String::new(),
        Scan::NoDir(e) => format!(
            "no gamepad: {dir} cannot be read ({e}); {FALLBACK}; looking again every {}s",
            RESCAN.as_secs()
        ),
        Scan::None { devices, denied } if *denied > 0 => format!(
            "no gamepad: {denied} of the {devices} input devices in {dir} may not be read \
             (permission denied: the user needs read access to {dir}/event*, on Debian \
             membership in the `input` group or a udev uaccess rule for the pad); {FALLBACK}"
        ),
        Scan::None { devices, .. } => format!(
            "no gamepad among the {devices} input devices in {dir}; {FALLBACK}; \
             one plugged in is found within {}s",
            RESCAN.as_secs()
        ),
    }
}

/// The native console's gamepads, read through evdev.
#[derive(Debug)]
pub struct EvdevGamepads {
    dir: PathBuf,
    pad: Option<Box<Pad>>,
    scanned: Instant,
}

impl EvdevGamepads {
    /// Reads the system's gamepads ([`INPUT_DIR`]).
    #[must_use]
    pub fn open() -> Self {
        Self::in_dir(INPUT_DIR)
    }

    /// Reads the gamepads among `dir`'s `event*` devices. Logs one line:
    /// the pad found, or why there is none.
    #[must_use]
    pub fn in_dir(dir: impl Into<PathBuf>) -> Self {
        let dir = dir.into();
        let found = scan(&dir);
        let pad = match found {
            Scan::Found(pad) => {
                log::info!("gamepad: {} ({})", pad.name, pad.path.display());
                Some(pad)
            }
            Scan::NoDir(_) | Scan::None { denied: 1.., .. } => {
                log::warn!("{}", no_pad_line(&dir, &found));
                None
            }
            Scan::None { .. } => {
                log::info!("{}", no_pad_line(&dir, &found));
                None
            }
        };
        Self {
            dir,
            pad,
            scanned: Instant::now(),
        }
    }
}

impl GamepadSource for EvdevGamepads {
    fn poll(&mut self) -> Option<Gamepad> {
        if self.pad.is_none() && self.scanned.elapsed() >= RESCAN {
            self.scanned = Instant::now();
            if let Scan::Found(pad) = scan(&self.dir) {
                log::info!("gamepad connected: {} ({})", pad.name, pad.path.display());
                self.pad = Some(pad);
            }
        }
        let pad = self.pad.as_mut()?;
        match pad.read() {
            Ok(raw) => Some(Gamepad {
                name: pad.name.clone(),
                input: drive_input(&raw),
            }),
            Err(e) => {
                log::warn!(
                    "gamepad {} gone ({e}); {FALLBACK}; looking again every {}s",
                    pad.name,
                    RESCAN.as_secs()
                );
                self.pad = None;
                self.scanned = Instant::now();
                None
            }
        }
    }
}

#[cfg(test)]
mod tests;
