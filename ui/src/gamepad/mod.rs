//! A gamepad as the manual drive's deadman: the native console reads one
//! through Linux's evdev (`/dev/input/event*`, module `evdev`), the page with
//! the browser's Gamepad API; both report the standard layout, which
//! [`standard`] maps to a [`DriveInput`]. A shoulder button (LB, RB) or a
//! trigger (LT, RT) pressed past half is the deadman; the left stick
//! drives (up forward, left left), the right stick turns (left
//! counter-clockwise).

use crate::model::drive::DriveInput;

/// Stick travel below this is rest (a worn stick never sits at zero).
pub const DEAD_ZONE: f64 = 0.15;
/// A trigger pressed past this holds the deadman.
pub const TRIGGER_HELD: f64 = 0.5;

/// A gamepad's reading.
#[derive(Debug, Clone, PartialEq)]
pub struct Gamepad {
    /// Its name, as the system gives it.
    pub name: String,
    /// Its deadman and axes.
    pub input: DriveInput,
}

/// Where the app reads a gamepad each frame.
pub trait GamepadSource {
    /// The first connected gamepad's reading now, if any.
    fn poll(&mut self) -> Option<Gamepad>;
}

/// A standard-layout reading: the shoulder buttons, the trigger values
/// (0–1), the left stick (x right, y up) and the right stick's x, each in
/// [-1, 1].
#[must_use]
pub fn standard(
    shoulders: [bool; 2],
    triggers: [f64; 2],
    left: [f64; 2],
    right_x: f64,
) -> DriveInput {
    let shape = |x: f64| {
        let x = if x.is_finite() {
            x.clamp(-1.0, 1.0)
        } else {
            0.0
        };
        if x.abs() < DEAD_ZONE {
            0.0
        } else {
            x.signum() * (x.abs() - DEAD_ZONE) / (1.0 - DEAD_ZONE)
        }
    };
    DriveInput {
        deadman: shoulders.iter().any(|&b| b) || triggers.iter().any(|&t| t > TRIGGER_HELD),
        axes: [shape(left[1]), shape(-left[0]), shape(-right_x)],
    }
}

#[cfg(target_os = "linux")]
pub mod evdev;
#[cfg(target_os = "linux")]
pub use self::evdev::EvdevGamepads;

#[cfg(target_arch = "wasm32")]
pub use web::BrowserGamepads;

#[cfg(target_arch = "wasm32")]
mod web {
    use super::{Gamepad, GamepadSource, standard};
    use wasm_bindgen::JsCast;

    /// The page's gamepads (`navigator.getGamepads()`, standard mapping).
    #[derive(Debug, Default)]
    pub struct BrowserGamepads;

    impl GamepadSource for BrowserGamepads {
        fn poll(&mut self) -> Option<Gamepad> {
            let pads = web_sys::window()?.navigator().get_gamepads().ok()?;
            let pad = pads
                .iter()
                .filter_map(|p| p.dyn_into::<web_sys::Gamepad>().ok())
                .find(web_sys::Gamepad::connected)?;
            let buttons = pad.buttons();
            let button = |i: u32| {
                buttons
                    .get(i)
                    .dyn_into::<web_sys::GamepadButton>()
                    .map_or((false, 0.0), |b| (b.pressed(), b.value()))
            };
            let axes = pad.axes();
            let axis = |i: u32| axes.get(i).as_f64().unwrap_or(0.0);
            // The Gamepad API's y axes point down.
            let input = standard(
                [button(4).0, button(5).0],
                [button(6).1, button(7).1],
                [axis(0), -axis(1)],
                axis(2),
            );
            Some(Gamepad {
                name: pad.id(),
                input,
            })
        }
    }
}

// Exact: the mapping is arithmetic on exact inputs.
#[cfg(test)]
#[allow(clippy::float_cmp)]
mod tests {
    use super::*;

    #[test]
    fn the_standard_layout_maps_to_the_drive() {
        // No deadman: the sticks still read, the state decides.
        let rest = standard([false; 2], [0.0; 2], [0.1, -0.1], 0.05);
        assert_eq!(rest, DriveInput::default(), "inside the dead zone is rest");
        let lb = standard([true, false], [0.0; 2], [0.0, 1.0], 0.0);
        assert!(lb.deadman);
        assert_eq!(lb.axes, [1.0, 0.0, 0.0], "stick up is forward at full");
        let rt = standard([false; 2], [0.0, 0.6], [-1.0, 0.0], 1.0);
        assert!(rt.deadman);
        assert_eq!(
            rt.axes,
            [0.0, 1.0, -1.0],
            "left is left; right stick right turns clockwise"
        );
        assert!(
            !standard([false; 2], [0.4, 0.4], [0.0; 2], 0.0).deadman,
            "a trigger half down is not held"
        );
        let nan = standard([true, false], [0.0; 2], [f64::NAN, f64::INFINITY], f64::NAN);
        assert_eq!(
            nan.axes, [0.0; 3],
            "a stick that reads no number is at rest"
        );
    }
}
