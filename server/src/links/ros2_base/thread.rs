//! The `ros2-base` thread: a RustDDS participant with a reliable Twist
//! writer (ROS 2's default QoS for commands: reliable, keep last 10) and
//! a best-effort Odometry reader (matches any writer: drivers publish
//! odometry reliable or as sensor data). Each poll (250 µs) it takes
//! every odometry sample (the first writer's only, finite, stamp moving),
//! the loop's newest command, and publishes what the stop duty says.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::SyncSender;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use rustdds::policy::{Durability, History, Reliability};
use rustdds::{DomainParticipantBuilder, QosPolicies, QosPolicyBuilder, TopicKind};
use tandem_core::ros2::msgs::{RosMessage, Twist, Vector3};
use tandem_core::ros2::nav::Odometry;

use super::{BaseHealth, BaseLinkConfig, BaseLinkError, BaseState, LinkCommand, WALK_PERIOD};
use crate::links::stop_duty::StopDuty;

const POLL: Duration = Duration::from_micros(250);
/// After the last zero Twist at close, time for RustDDS to send it.
const CLOSE_GRACE: Duration = Duration::from_millis(100);

pub(super) struct Ends {
    pub commands: rtrb::Consumer<LinkCommand>,
    pub states: rtrb::Producer<BaseState>,
    pub health: Arc<BaseHealth>,
    pub forced: Arc<AtomicBool>,
    pub closing: Arc<AtomicBool>,
}

pub(super) fn spawn(
    config: BaseLinkConfig,
    ends: Ends,
    ready: SyncSender<Result<(), BaseLinkError>>,
) -> std::io::Result<JoinHandle<()>> {
    std::thread::Builder::new()
        .name("ros2-base".into())
        .spawn(move || run(&config, ends, &ready))
}

fn qos(reliable: bool) -> QosPolicies {
    let b = QosPolicyBuilder::new()
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 });
    if reliable {
        b.reliability(Reliability::Reliable {
            max_blocking_time: rustdds::Duration::ZERO,
        })
        .build()
    } else {
        b.reliability(Reliability::BestEffort).build()
    }
}

fn twist(v: [f64; 3]) -> Twist {
    // The supervisor's output is finite; a non-finite one stands still.
    let [vx, vy, wz] = v.map(|x| if x.is_finite() { x } else { 0.0 });
    Twist {
        linear: Vector3 {
            x: vx,
            y: vy,
            z: 0.0,
        },
        angular: Vector3 {
            x: 0.0,
            y: 0.0,
            z: wz,
        },
    }
}

fn state_of(o: &Odometry, received_at: Instant) -> Option<BaseState> {
    let t = o.twist.twist;
    let s = BaseState {
        received_at,
        stamp_s: f64::from(o.header.stamp.sec) + f64::from(o.header.stamp.nanosec) * 1e-9,
        position_m: [o.pose.pose.position.x, o.pose.pose.position.y],
        yaw_rad: o.yaw(),
        velocity: [t.linear.x, t.linear.y, t.angular.z],
    };
    let finite = s
        .position_m
        .iter()
        .chain(&s.velocity)
        .all(|x| x.is_finite())
        && s.yaw_rad.is_finite();
    finite.then_some(s)
}

fn run(config: &BaseLinkConfig, mut ends: Ends, ready: &SyncSender<Result<(), BaseLinkError>>) {
    let domain = config.domain;
    let err = |what: &'static str| {
        move |e: rustdds::dds::CreateError| BaseLinkError::Dds {
            domain,
            what,
            reason: e.to_string(),
        }
    };
    let setup = (|| {
        let dp = DomainParticipantBuilder::new(domain)
            .build()
            .map_err(err("participant"))?;
        let (out_q, in_q) = (qos(true), qos(false));
        let cmd_t = dp
            .create_topic(
                config.cmd_vel.clone(),
                Twist::TYPE_NAME.into(),
                &out_q,
                TopicKind::NoKey,
            )
            .map_err(err("cmd_vel topic"))?;
        let odom_t = dp
            .create_topic(
                config.odom.clone(),
                Odometry::TYPE_NAME.into(),
                &in_q,
                TopicKind::NoKey,
            )
            .map_err(err("odom topic"))?;
        let writer = dp
            .create_publisher(&out_q)
            .map_err(err("publisher"))?
            .create_datawriter_no_key_cdr::<Twist>(&cmd_t, Some(out_q))
            .map_err(err("cmd_vel writer"))?;
        let reader = dp
            .create_subscriber(&in_q)
            .map_err(err("subscriber"))?
            .create_datareader_no_key_cdr::<Odometry>(&odom_t, Some(in_q))
            .map_err(err("odom reader"))?;
        Ok((dp, writer, reader))
    })();
    let (_dp, writer, mut reader) = match setup {
        Ok(parts) => {
            let _ = ready.send(Ok(()));
            parts
        }
        Err(e) => {
            let _ = ready.send(Err(e));
            return;
        }
    };
    let health = Arc::clone(&ends.health);
    let publish = |v: [f64; 3], zero: bool| {
        if writer.write(twist(v), None).is_err() {
            BaseHealth::add(&health.write_errors);
        } else if zero {
            BaseHealth::add(&health.zero_twists);
        } else {
            BaseHealth::add(&health.twists);
        }
    };
    publish([0.0; 3], true);
    let mut duty = StopDuty::new(Instant::now());
    let mut base_writer = None;
    let mut last_stamp = None;
    let mut last_walk: Option<Instant> = None;
    let mut pending_walk: Option<[f64; 3]> = None;
    while !ends.closing.load(Ordering::SeqCst) {
        let now = Instant::now();
        if health.relock.swap(false, Ordering::Relaxed) {
            base_writer = None;
            last_stamp = None;
        }
        while let Ok(Some(sample)) = reader.take_next_sample() {
            let from = sample.sample_info().writer_guid();
            if *base_writer.get_or_insert(from) != from {
                health.count_foreign();
                continue;
            }
            let Some(state) = state_of(sample.value(), Instant::now()) else {
                BaseHealth::add(&health.non_finite);
                continue;
            };
            if last_stamp == Some(state.stamp_s) {
                BaseHealth::add(&health.repeated);
                continue;
            }
            last_stamp = Some(state.stamp_s);
            BaseHealth::add(&health.states);
            if ends.states.push(state).is_err() {
                BaseHealth::add(&health.dropped);
            }
        }
        let mut newest = None;
        while let Ok(c) = ends.commands.pop() {
            newest = Some(c);
        }
        let act = duty.poll(now, newest, ends.forced.load(Ordering::Relaxed));
        if act.watchdog {
            BaseHealth::add(&health.watchdog_stops);
        }
        if act.stop_move || act.zero_move {
            pending_walk = None;
            publish([0.0; 3], true);
        }
        if let Some(v) = act.walk {
            pending_walk = Some(v);
        }
        if let Some(v) = pending_walk
            && last_walk.is_none_or(|t| now.duration_since(t) >= WALK_PERIOD)
        {
            publish(v, false);
            last_walk = Some(now);
            pending_walk = None;
        }
        std::thread::sleep(POLL);
    }
    publish([0.0; 3], true);
    std::thread::sleep(CLOSE_GRACE);
}
