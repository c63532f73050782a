//! The e-stop race, exhaustively (DESIGN §8): every order of
//! up to four requests (estop, reset, start, stop, manual) spread over
//! three ticks,
//! from every starting state, with every number a reset could name. The
//! model is the server's pipeline with the real pieces: the API's check at
//! receipt ([`reset_admissible`] against the e-stop word), the inbox, and
//! the control thread's tick ([`Supervisor::request`] for each queued
//! request, then [`Supervisor::observe_estop`]).
//!
//! Asserted after every tick: (1) a press sent during a tick leaves that
//! tick e-stopped, whatever was queued with it; (2) after any press the
//! mode is running (or manual drive) only after a reset that
//! named the latest press was applied and a start (a manual request) was
//! applied after it.

use tandem_core::control::{
    ControlMode, ControlRequest, EstopPress, EstopSource, Supervisor, SupervisorConfig,
    reset_admissible,
};
use tandem_core::params::Params;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Estop,
    Reset,
    Start,
    Stop,
    Manual,
}

/// What a reset names, relative to the e-stop word when it is sent.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Naming {
    Nothing,
    /// The latest press the client could know of (already pressed).
    Latest,
    /// One press older than the latest.
    Older,
    /// A guess: the number the next press will get.
    Next,
}

#[derive(Debug, Clone, Copy)]
struct Event {
    tick: usize,
    kind: Kind,
    naming: Naming,
}

const TICKS: usize = 3;
const KINDS: [Kind; 5] = [
    Kind::Estop,
    Kind::Reset,
    Kind::Start,
    Kind::Stop,
    Kind::Manual,
];
const NAMINGS: [Naming; 4] = [Naming::Nothing, Naming::Latest, Naming::Older, Naming::Next];

/// A supervisor in `mode`; e-stopped means one press (seq 1) already.
fn start_in(mode: ControlMode) -> (Supervisor, u64) {
    let mut s = Supervisor::new(Params::default(), SupervisorConfig::default()).expect("valid");
    let mut word = 0;
    match mode {
        ControlMode::Idle => {}
        ControlMode::Running => {
            s.request(ControlRequest::Start).expect("start");
        }
        ControlMode::Manual => {
            s.request(ControlRequest::Manual).expect("manual");
        }
        ControlMode::Estopped => {
            word = EstopPress::next_word(word, EstopSource::Rest);
            s.observe_estop(word).expect("pressed");
        }
        ControlMode::Detached => {
            let input = tandem_core::control::SupervisorInput {
                detached: true,
                dt_s: 0.002,
                ..Default::default()
            };
            s.request(ControlRequest::Start).expect("start");
            s.tick(&input);
        }
    }
    assert_eq!(s.mode(), mode, "set-up");
    (s, word)
}

/// Runs one schedule; panics with the schedule on a broken rule.
fn check(initial: ControlMode, events: &[Event]) {
    let (mut sup, mut word) = start_in(initial);
    // Application log: (request, applied ok) in the order the loop applied them.
    let mut applied: Vec<(ControlRequest, bool)> = Vec::new();
    let mut pressed_before = EstopPress::unpack(word).map(|p| p.seq);
    for tick in 0..TICKS {
        let mut queue = Vec::new();
        let mut pressed_this_tick = false;
        for e in events.iter().filter(|e| e.tick == tick) {
            let latest = EstopPress::unpack(word).map_or(0, |p| p.seq);
            match e.kind {
                Kind::Estop => {
                    word = EstopPress::next_word(word, EstopSource::Dashboard);
                    pressed_this_tick = true;
                }
                Kind::Start => queue.push(ControlRequest::Start),
                Kind::Stop => queue.push(ControlRequest::Stop),
                Kind::Manual => queue.push(ControlRequest::Manual),
                Kind::Reset => {
                    let named = match e.naming {
                        Naming::Nothing => None,
                        Naming::Latest => Some(latest),
                        Naming::Older => Some(latest.saturating_sub(1)),
                        Naming::Next => Some(latest + 1),
                    };
                    // The API refuses (409/422) before queueing.
                    if reset_admissible(named, word).is_ok() {
                        queue.push(ControlRequest::Reset { estop: named });
                    }
                }
            }
        }
        // The control thread's tick: queued requests, then the e-stop word.
        for r in queue {
            let ok = sup.request(r).is_ok();
            applied.push((r, ok));
        }
        if let Some(p) = sup.observe_estop(word) {
            applied.push((ControlRequest::Estop(p), true));
        }
        let mode = sup.mode();
        if pressed_this_tick {
            assert_eq!(
                mode,
                ControlMode::Estopped,
                "a press must win its tick: {initial:?} {events:?}"
            );
        }
        if let Some(latest) = EstopPress::unpack(word).map(|p| p.seq) {
            pressed_before = Some(latest);
        }
        let moving = matches!(mode, ControlMode::Running | ControlMode::Manual);
        let entry = if mode == ControlMode::Manual {
            ControlRequest::Manual
        } else {
            ControlRequest::Start
        };
        if moving && let Some(latest) = pressed_before {
            let reset_at = applied.iter().rposition(|(r, ok)| {
                *ok && *r
                    == ControlRequest::Reset {
                        estop: Some(latest),
                    }
            });
            let press_at = applied
                .iter()
                .rposition(|(r, _)| matches!(r, ControlRequest::Estop(p) if p.seq == latest));
            let cleared = match (reset_at, press_at) {
                (Some(r), Some(p)) => r > p,
                // The initial press (e-stopped start) is not in the log.
                (Some(_), None) => true,
                _ => false,
            };
            let restarted =
                reset_at.is_some_and(|r| applied[r + 1..].iter().any(|(q, ok)| *ok && *q == entry));
            assert!(
                cleared && restarted,
                "{mode:?} after e-stop {latest} without a reset naming it and a later entry: \
                 {initial:?} {events:?} applied {applied:?}"
            );
        }
    }
}

/// Every schedule of `n` events: kinds, non-decreasing ticks, namings.
fn schedules(n: usize, prefix: &mut Vec<Event>, out: &mut dyn FnMut(&[Event])) {
    if prefix.len() == n {
        out(prefix);
        return;
    }
    let first_tick = prefix.last().map_or(0, |e| e.tick);
    for tick in first_tick..TICKS {
        for kind in KINDS {
            let namings: &[Naming] = if kind == Kind::Reset {
                &NAMINGS
            } else {
                &[Naming::Nothing]
            };
            for &naming in namings {
                prefix.push(Event { tick, kind, naming });
                schedules(n, prefix, out);
                prefix.pop();
            }
        }
    }
}

#[test]
fn no_order_of_four_requests_over_three_ticks_undoes_an_estop() {
    let mut count = 0usize;
    for initial in ControlMode::ALL {
        for n in 1..=4 {
            schedules(n, &mut Vec::new(), &mut |events| {
                check(initial, events);
                count += 1;
            });
        }
    }
    // Every schedule was run (not a vacuous pass): 5 starting states.
    assert!(count > 5 * 20_000, "{count} schedules");
}

#[test]
fn the_race_the_hostile_test_found_ends_estopped() {
    // loop { stop; reset; (estop & reset; start) }: the reset and start
    // were sent before the e-stop was seen, so they name no press.
    for order in [[Kind::Estop, Kind::Reset], [Kind::Reset, Kind::Estop]] {
        let events: Vec<Event> = [Kind::Stop, Kind::Reset]
            .into_iter()
            .chain(order)
            .chain([Kind::Start])
            .map(|kind| Event {
                tick: 0,
                kind,
                naming: Naming::Nothing,
            })
            .collect();
        check(ControlMode::Running, &events);
        let (mut sup, mut word) = start_in(ControlMode::Running);
        for e in &events {
            match e.kind {
                Kind::Estop => word = EstopPress::next_word(word, EstopSource::Rest),
                Kind::Reset => drop(sup.request(ControlRequest::Reset { estop: None })),
                Kind::Start => drop(sup.request(ControlRequest::Start)),
                Kind::Stop => drop(sup.request(ControlRequest::Stop)),
                Kind::Manual => drop(sup.request(ControlRequest::Manual)),
            }
        }
        sup.observe_estop(word);
        assert_eq!(sup.mode(), ControlMode::Estopped, "{order:?}");
    }
}
