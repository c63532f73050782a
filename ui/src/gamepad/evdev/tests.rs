//! The evdev reader's mapping and scan, on exact inputs and on
//! directories that hold no gamepad.

// Exact: the mapping is arithmetic on exact inputs.
#![allow(clippy::float_cmp)]

use super::*;

fn axis(value: i32, min: i32, max: i32) -> RawAxis {
    RawAxis { value, min, max }
}

#[test]
fn sticks_normalise_over_their_absinfo_range() {
    assert!(axis(0, -32768, 32767).stick().abs() < 1e-4);
    assert_eq!(axis(-32768, -32768, 32767).stick(), -1.0);
    assert_eq!(axis(32767, -32768, 32767).stick(), 1.0);
    assert!(axis(128, 0, 255).stick().abs() < 0.01, "0..255's centre");
    assert_eq!(axis(255, 0, 255).stick(), 1.0);
    assert_eq!(axis(0, 0, 255).stick(), -1.0);
    assert_eq!(axis(400, 0, 255).stick(), 1.0, "past the range is clamped");
}

#[test]
fn triggers_normalise_to_released_and_pressed() {
    for max in [1, 255, 1023] {
        assert_eq!(axis(0, 0, max).trigger(), 0.0, "0..{max} released");
        assert_eq!(axis(max, 0, max).trigger(), 1.0, "0..{max} pressed");
    }
    assert_eq!(axis(1023, 0, 1023).trigger(), 1.0);
    assert!((axis(512, 0, 1023).trigger() - 0.5).abs() < 1e-3);
    assert_eq!(
        axis(-5, 0, 255).trigger(),
        0.0,
        "below the range is clamped"
    );
}

#[test]
fn a_degenerate_absinfo_is_rest_not_nan() {
    for (value, min, max) in [(0, 0, 0), (7, 7, 7), (3, 10, -10)] {
        let a = axis(value, min, max);
        assert_eq!(a.stick(), 0.0);
        assert_eq!(a.trigger(), 0.0);
    }
    let pad = RawPad {
        left: [axis(5, 5, 5); 2],
        right_x: Some(axis(0, 0, 0)),
        triggers: [Some(axis(1, 1, 1)); 2],
        ..RawPad::default()
    };
    assert_eq!(drive_input(&pad), DriveInput::default());
}

/// An xpad-style pad: sticks −32768..32767, triggers 0..255.
fn xpad() -> RawPad {
    RawPad {
        left: [axis(0, -32768, 32767); 2],
        right_x: Some(axis(0, -32768, 32767)),
        triggers: [Some(axis(0, 0, 255)); 2],
        ..RawPad::default()
    }
}

#[test]
fn a_centred_pad_is_at_rest() {
    assert_eq!(drive_input(&xpad()), DriveInput::default());
}

#[test]
fn stick_up_is_forward_linux_y_points_down() {
    let mut pad = xpad();
    pad.shoulders = [true, false];
    pad.left[1] = axis(-32768, -32768, 32767);
    let up = drive_input(&pad);
    assert!(up.deadman);
    assert_eq!(up.axes, [1.0, 0.0, 0.0], "y at its min is up, forward");
    pad.left[1] = axis(32767, -32768, 32767);
    assert_eq!(
        drive_input(&pad).axes,
        [-1.0, 0.0, 0.0],
        "y at its max is back"
    );
    pad.left = [axis(-32768, -32768, 32767), axis(0, -32768, 32767)];
    pad.right_x = Some(axis(32767, -32768, 32767));
    assert_eq!(
        drive_input(&pad).axes,
        [0.0, 1.0, -1.0],
        "stick left is left; right stick right turns clockwise"
    );
}

#[test]
fn the_deadman_is_a_shoulder_or_a_trigger_past_half() {
    let mut pad = xpad();
    assert!(!drive_input(&pad).deadman);
    pad.shoulders = [false, true];
    assert!(drive_input(&pad).deadman, "RB");
    pad = xpad();
    pad.triggers[0] = Some(axis(100, 0, 255));
    assert!(!drive_input(&pad).deadman, "LT under half");
    pad.triggers[0] = Some(axis(800, 0, 1023));
    assert!(drive_input(&pad).deadman, "LT past half, 0..1023");
    pad = xpad();
    pad.triggers = [None; 2];
    pad.trigger_buttons = [false, true];
    assert!(
        drive_input(&pad).deadman,
        "a digital ZR is a trigger pressed"
    );
}

#[test]
fn the_layout_puts_triggers_beside_a_right_stick() {
    let with = |axes: &[Abs]| layout(|a| axes.contains(&a));
    let xpad = with(&[
        Abs::ABS_X,
        Abs::ABS_Y,
        Abs::ABS_RX,
        Abs::ABS_RY,
        Abs::ABS_Z,
        Abs::ABS_RZ,
    ]);
    assert_eq!(xpad.right_x, Some(Abs::ABS_RX));
    assert_eq!(xpad.triggers, [Some(Abs::ABS_Z), Some(Abs::ABS_RZ)]);
    let sim = with(&[
        Abs::ABS_X,
        Abs::ABS_Y,
        Abs::ABS_RX,
        Abs::ABS_BRAKE,
        Abs::ABS_GAS,
    ]);
    assert_eq!(sim.triggers, [Some(Abs::ABS_BRAKE), Some(Abs::ABS_GAS)]);
    let direct = with(&[Abs::ABS_X, Abs::ABS_Y, Abs::ABS_Z, Abs::ABS_RZ]);
    assert_eq!(
        direct.right_x,
        Some(Abs::ABS_Z),
        "DirectInput: Z is the right stick"
    );
    assert_eq!(direct.triggers, [None, None], "a centred Z is no trigger");
    let bare = with(&[Abs::ABS_X, Abs::ABS_Y]);
    assert_eq!((bare.right_x, bare.triggers), (None, [None, None]));
}

/// A fresh directory under the system's temp dir.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tandem-evdev-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

#[test]
fn a_directory_without_a_gamepad_gives_none() {
    let empty = temp_dir("empty");
    let missing = empty.join("missing");
    let file = temp_dir("file");
    std::fs::write(file.join("event0"), b"not a device").expect("event0");
    std::fs::write(file.join("mouse0"), b"not an event device").expect("mouse0");
    for dir in [&empty, &missing, &file] {
        let mut pads = EvdevGamepads::in_dir(dir);
        assert_eq!(pads.poll(), None, "{}", dir.display());
        // Past the rescan interval the directory is scanned again.
        pads.scanned -= RESCAN;
        assert_eq!(pads.poll(), None, "{} rescanned", dir.display());
    }
    assert!(matches!(scan(&missing), Scan::NoDir(_)));
    assert!(
        matches!(scan(&file), Scan::None { devices: 1, .. }),
        "only event* counts"
    );
    let line = no_pad_line(&missing, &scan(&missing));
    assert!(
        line.contains("cannot be read") && line.contains("keyboard"),
        "{line}"
    );
    let line = no_pad_line(
        &file,
        &Scan::None {
            devices: 3,
            denied: 2,
        },
    );
    assert!(
        line.contains("input` group") && line.contains("keyboard"),
        "{line}"
    );
    for dir in [empty, file] {
        std::fs::remove_dir_all(dir).expect("cleanup");
    }
}
