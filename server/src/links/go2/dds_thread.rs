//! The `go2-dds` thread: the link's DDS participant, its three endpoints
//! (requests out, replies and states in), and the stop duty.
//!
//! Each poll ([`super::POLL`]) it takes every state (keeping the robot's
//! writer only, and only states whose stamp moved), every reply to its own
//! calls, and the loop's newest command; then it publishes what the stop
//! duty ([`crate::links::stop_duty`]) says: a Move for each new walking command, or
//! StopMove and a zero Move on entering a stop and again while it lasts. QoS: requests reliable (keep last 16), as CycloneDDS's
//! writer default that the SDK uses, so any reader matches; replies and
//! states best effort (keep last), which matches any writer, and a lost
//! state is replaced 2 ms later.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::SyncSender;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use rustdds::policy::{Durability, History, Reliability};
use rustdds::{DomainParticipantBuilder, QosPolicies, QosPolicyBuilder, TopicKind};
use tandem_core::go2::sport::{self, ApiId};
use tandem_core::go2::wire::{
    Request, RequestHeader, RequestIdentity, RequestPolicy, Response, SportModeState,
};

use super::{Go2Health, Go2LinkConfig, Go2LinkError, Go2State, POLL, Tick};
use crate::links::stop_duty::StopDuty;

/// After the last StopMove at close, time for RustDDS to send it.
const CLOSE_GRACE: Duration = Duration::from_millis(100);
/// Until the sport service answers the api version call, it is asked
/// again this often (the first calls go out before discovery has matched
/// the service's reader, and are lost).
const VERSION_RETRY: Duration = Duration::from_secs(1);
/// Replying calls in flight it remembers (older ones are forgotten).
const PENDING: usize = 8;

/// The thread's ends of the rings and flags.
pub(super) struct Ends {
    pub commands: rtrb::Consumer<Tick>,
    pub states: rtrb::Producer<Go2State>,
    pub latencies: rtrb::Producer<Duration>,
    pub health: Arc<Go2Health>,
    pub forced: Arc<AtomicBool>,
    /// Set once the StopMove a forced stop asked for is written.
    pub forced_sent: Arc<AtomicBool>,
    pub closing: Arc<AtomicBool>,
}

pub(super) fn spawn(
    config: Go2LinkConfig,
    ends: Ends,
    ready: SyncSender<Result<(), Go2LinkError>>,
) -> std::io::Result<JoinHandle<()>> {
    std::thread::Builder::new()
        .name("go2-dds".into())
        .spawn(move || run(&config, ends, &ready))
}

fn dds_error(
    domain: u16,
    what: &'static str,
) -> impl Fn(rustdds::dds::CreateError) -> Go2LinkError {
    move |e| Go2LinkError::Dds {
        domain,
        what,
        reason: e.to_string(),
    }
}

fn reliable(depth: i32) -> QosPolicies {
    QosPolicyBuilder::new()
        .reliability(Reliability::Reliable {
            max_blocking_time: rustdds::Duration::ZERO,
        })
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth })
        .build()
}

fn best_effort(depth: i32) -> QosPolicies {
    QosPolicyBuilder::new()
        .reliability(Reliability::BestEffort)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth })
        .build()
}

/// Request ids: the SDK's are a monotonic nanosecond clock; these start
/// at one and count, unique for the link's life.
struct Caller {
    next_id: i64,
    pending: [(i64, i64, Option<Instant>); PENDING],
}

impl Caller {
    fn request(&mut self, api: ApiId, parameter: String, noreply: bool) -> Request {
        self.next_id += 1;
        if !noreply {
            let slot = usize::try_from(self.next_id).unwrap_or(0) % PENDING;
            self.pending[slot] = (self.next_id, api.0, Some(Instant::now()));
        }
        Request {
            header: RequestHeader {
                identity: RequestIdentity {
                    id: self.next_id,
                    api_id: api.0,
                },
                policy: RequestPolicy {
                    priority: 0,
                    noreply,
                },
                ..RequestHeader::default()
            },
            parameter,
            binary: Vec::new(),
        }
    }

    /// The api and latency of a reply to one of this link's calls.
    fn answered(&mut self, r: &Response) -> Option<(i64, Duration)> {
        let slot = self
            .pending
            .iter_mut()
            .find(|(id, _, at)| *id == r.header.identity.id && at.is_some())?;
        let at = slot.2.take()?;
        Some((slot.1, at.elapsed()))
    }
}

fn run(config: &Go2LinkConfig, mut ends: Ends, ready: &SyncSender<Result<(), Go2LinkError>>) {
    let domain = config.domain;
    let mut builder = DomainParticipantBuilder::new(domain);
    if let Some(ip) = config.interface {
        builder = builder.with_only_networks([ip]);
    }
    let setup = (|| {
        let dp = builder.build().map_err(dds_error(domain, "participant"))?;
        let topic = |name: &str, ty: &str, qos: &QosPolicies| {
            dp.create_topic(name.into(), ty.into(), qos, TopicKind::NoKey)
                .map_err(dds_error(domain, "topic"))
        };
        let req_qos = reliable(16);
        let in_qos = best_effort(16);
        let requests = topic(sport::REQUEST_TOPIC, Request::TYPE_NAME, &req_qos)?;
        let replies = topic(sport::RESPONSE_TOPIC, Response::TYPE_NAME, &in_qos)?;
        let states = topic(sport::STATE_TOPIC, SportModeState::TYPE_NAME, &in_qos)?;
        let publisher = dp
            .create_publisher(&req_qos)
            .map_err(dds_error(domain, "publisher"))?;
        let subscriber = dp
            .create_subscriber(&in_qos)
            .map_err(dds_error(domain, "subscriber"))?;
        let writer = publisher
            .create_datawriter_no_key_cdr::<Request>(&requests, Some(req_qos))
            .map_err(dds_error(domain, "request writer"))?;
        let reply_reader = subscriber
            .create_datareader_no_key_cdr::<Response>(&replies, Some(in_qos.clone()))
            .map_err(dds_error(domain, "reply reader"))?;
        let state_reader = subscriber
            .create_datareader_no_key_cdr::<SportModeState>(&states, Some(in_qos))
            .map_err(dds_error(domain, "state reader"))?;
        Ok((dp, writer, reply_reader, state_reader))
    })();
    let (_dp, writer, mut reply_reader, mut state_reader) = match setup {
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
    let mut caller = Caller {
        next_id: 0,
        pending: [(0, 0, None); PENDING],
    };
    let publish = |caller: &mut Caller, api: ApiId, parameter: String, noreply: bool| {
        let request = caller.request(api, parameter, noreply);
        if writer.write(request, None).is_err() {
            health.count_write_error();
        } else if api == ApiId::MOVE {
            health.count_move();
        } else if api == ApiId::STOP_MOVE {
            health.count_stop_move();
        }
    };
    let stop_now = |caller: &mut Caller| {
        publish(caller, ApiId::STOP_MOVE, "{}".into(), false);
        publish(caller, ApiId::MOVE, sport::move_parameter([0.0; 3]), true);
    };
    // The SDK's first call: tells whether the sport service is there.
    publish(&mut caller, ApiId::VERSION, "{}".into(), false);
    let mut version_at = Instant::now();
    // At open the robot is asked to stand still, whatever it was doing.
    stop_now(&mut caller);
    let mut robot_writer = None;
    let mut last_stamp = None;
    let mut duty = StopDuty::new(Instant::now());
    // The newest state a published Move answered: each state is timed once.
    let mut answered: Option<Instant> = None;
    while !ends.closing.load(Ordering::SeqCst) {
        let now = Instant::now();
        if !health.report().api_version_ok && now.duration_since(version_at) >= VERSION_RETRY {
            publish(&mut caller, ApiId::VERSION, "{}".into(), false);
            version_at = now;
        }
        if health.take_relock() {
            robot_writer = None;
            last_stamp = None;
        }
        while let Ok(Some(sample)) = state_reader.take_next_sample() {
            let from = sample.sample_info().writer_guid();
            if *robot_writer.get_or_insert(from) != from {
                health.count_foreign();
                continue;
            }
            let state = Go2State::from_wire(sample.value(), Instant::now());
            if last_stamp == Some(state.stamp_s) {
                health.count_repeated();
                continue;
            }
            last_stamp = Some(state.stamp_s);
            health.count_state();
            if ends.states.push(state).is_err() {
                health.count_state_ring_full();
            }
        }
        while let Ok(Some(sample)) = reply_reader.take_next_sample() {
            let r = sample.value();
            if let Some((api, latency)) = caller.answered(r) {
                let ns = u64::try_from(latency.as_nanos()).unwrap_or(u64::MAX);
                health.reply(r.header.status.code, ns, api == ApiId::VERSION.0);
            }
        }
        let mut newest = None;
        let mut answers = None;
        while let Ok(t) = ends.commands.pop() {
            newest = Some(t.command);
            answers = t.answers;
        }
        let forced = ends.forced.load(Ordering::Relaxed);
        let act = duty.poll(now, newest, forced);
        if act.watchdog {
            health.count_watchdog_stop();
        }
        if act.stop_move {
            publish(&mut caller, ApiId::STOP_MOVE, "{}".into(), false);
        }
        if act.zero_move {
            publish(
                &mut caller,
                ApiId::MOVE,
                sport::move_parameter([0.0; 3]),
                true,
            );
        }
        if forced && duty.forced_sent() {
            ends.forced_sent.store(true, Ordering::SeqCst);
        }
        if let Some(v) = act.walk {
            publish(&mut caller, ApiId::MOVE, sport::move_parameter(v), true);
            if let Some(at) = answers.filter(|a| answered.is_none_or(|b| *a > b)) {
                answered = Some(at);
                let _ = ends.latencies.push(at.elapsed());
            }
        }
        std::thread::sleep(POLL);
    }
    stop_now(&mut caller);
    std::thread::sleep(CLOSE_GRACE);
}
