//! Tests of the client slots: the bound, eviction of a stalled send, room
//! made by the client stalled longest, and never for one that drains.

use std::future::pending;
use std::sync::Arc;
use std::time::Duration;

use super::*;
use crate::clock::now_ns;

const MS: u64 = 1_000_000;

fn registry(max: usize, stall_ms: u64) -> Arc<ClientRegistry> {
    Arc::new(ClientRegistry::new(max, Duration::from_millis(stall_ms)))
}

#[tokio::test]
async fn a_send_that_never_completes_is_evicted_after_the_bound_and_counted() {
    let reg = registry(4, 200);
    let slot = reg.admit(now_ns()).expect("room");
    assert_eq!(reg.count(), 1);
    assert_eq!(slot.send(async { 7 }).await, Ok(7), "a send that completes");
    let started = std::time::Instant::now();
    let out = slot.send(pending::<()>()).await;
    assert_eq!(out, Err(Eviction::Stalled));
    let waited = started.elapsed();
    assert!(
        waited >= Duration::from_millis(200) && waited < Duration::from_secs(2),
        "{waited:?}"
    );
    assert_eq!((reg.count(), reg.evicted()), (0, 1), "slot freed, counted");
    drop(slot);
    assert_eq!((reg.count(), reg.evicted()), (0, 1), "not counted twice");
}

#[tokio::test]
async fn a_slow_send_within_the_bound_keeps_its_slot() {
    let reg = registry(1, 500);
    let slot = reg.admit(now_ns()).expect("room");
    let slow = tokio::time::sleep(Duration::from_millis(100));
    assert_eq!(slot.send(slow).await, Ok(()));
    assert_eq!((reg.count(), reg.evicted()), (1, 0));
}

#[test]
fn when_full_of_draining_clients_a_new_one_is_refused() {
    let reg = registry(2, 2000);
    let _a = reg.admit(now_ns()).expect("room");
    let _b = reg.admit(now_ns()).expect("room");
    assert_eq!(reg.admit(now_ns()).err(), Some(Full));
    assert_eq!((reg.count(), reg.evicted()), (2, 0));
}

#[test]
fn dropping_a_slot_frees_it() {
    let reg = registry(1, 2000);
    let a = reg.admit(now_ns()).expect("room");
    assert!(reg.admit(now_ns()).is_err());
    drop(a);
    assert_eq!(reg.count(), 0);
    assert!(reg.admit(now_ns()).is_ok());
}

/// Marks `slot` as busy in a send since `since_ns`.
fn busy(slot: &ClientSlot, since_ns: u64) {
    slot.entry.busy_since_ns.store(since_ns, Ordering::Release);
}

#[test]
fn when_full_the_client_stalled_longest_makes_room() {
    let reg = registry(3, 2000);
    let t0 = 1_000 * MS;
    let a = reg.admit(t0).expect("room");
    let b = reg.admit(t0).expect("room");
    let c = reg.admit(t0).expect("room");
    busy(&a, t0 + 300 * MS);
    busy(&b, t0 + 100 * MS); // stalled longest
    busy(&c, t0 + 350 * MS); // too recent to count as stalled
    let now = t0 + 400 * MS;
    let d = reg.admit(now).expect("room made");
    assert!(b.entry.made_room.load(Ordering::Acquire), "b evicted");
    assert!(!a.entry.made_room.load(Ordering::Acquire));
    assert_eq!((reg.count(), reg.evicted()), (3, 1));
    // Next: a (in one send for 100 ms); c has been busy only 50 ms.
    let _e = reg.admit(now).expect("room made");
    assert!(a.entry.made_room.load(Ordering::Acquire), "a evicted");
    assert_eq!(reg.admit(now).err(), Some(Full), "c and d still drain");
    drop(b);
    assert_eq!(
        (reg.count(), reg.evicted()),
        (3, 2),
        "b's drop frees nothing more"
    );
    drop(d);
    assert_eq!(reg.count(), 2);
}

#[tokio::test]
async fn an_evicted_client_learns_it_in_its_send() {
    let reg = registry(1, 60_000);
    let a = reg.admit(now_ns()).expect("room");
    let a = Arc::new(a);
    let sender = tokio::spawn({
        let a = Arc::clone(&a);
        async move { a.send(pending::<()>()).await }
    });
    // Let the send start, then be in it for longer than the admission bound.
    while a.entry.busy_since_ns.load(Ordering::Acquire) == 0 {
        tokio::task::yield_now().await;
    }
    let later = now_ns() + nanos(STALLED_FOR_ADMISSION) + MS;
    let _b = reg.admit(later).expect("room made");
    assert_eq!(sender.await.expect("task"), Err(Eviction::MadeRoom));
    assert_eq!(a.send(async {}).await, Err(Eviction::MadeRoom), "stays out");
    assert_eq!((reg.count(), reg.evicted()), (1, 1));
    tokio::time::timeout(Duration::from_millis(1), a.made_room())
        .await
        .expect("made_room resolves at once");
}
