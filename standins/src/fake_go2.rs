//! `FakeGo2Peer`: [`tandem_core::go2::fake_robot::FakeGo2`] as a Go2 sport
//! service on DDS, for `tandem fake-go2`: it reads Unitree SDK2 requests on
//! `rt/api/sport/request`, answers replying calls on
//! `rt/api/sport/response`, and publishes `SportModeState_` on
//! `rt/sportmodestate` at a set rate, with the SDK's topics, type names
//! and CycloneDDS's default QoS (reliable writers; readers best effort,
//! which match any writer). One thread does it all, polling every
//! 250 µs.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use rustdds::policy::{Durability, History, Reliability};
use rustdds::{DomainParticipantBuilder, QosPolicies, QosPolicyBuilder, TopicKind};
use tandem_core::go2::fake_robot::FakeGo2;
use tandem_core::go2::sport::{self, ApiId};
use tandem_core::go2::wire::{Request, Response, SportModeState};

/// How the stand-in runs.
#[derive(Debug, Clone, PartialEq)]
pub struct FakeGo2Config {
    /// The DDS domain.
    pub domain: u16,
    /// The interfaces it announces itself on and joins multicast on
    /// (default loopback only: a stand-in must not appear on a lab's
    /// network beside a real robot); empty: every interface.
    pub only_networks: Vec<std::net::IpAddr>,
    /// State rate (Hz): the SDK's stand-in publishes at 500.
    pub rate_hz: f64,
    /// Velocity lag (s).
    pub time_constant_s: f64,
    /// No fresh Move for this long → target velocity zero (s).
    pub move_timeout_s: f64,
    /// Publish no state (a robot off the network, or its service down).
    pub silent: bool,
}

impl Default for FakeGo2Config {
    fn default() -> Self {
        Self {
            domain: 0,
            only_networks: vec![std::net::IpAddr::from([127, 0, 0, 1])],
            rate_hz: 500.0,
            time_constant_s: tandem_core::go2::fake_robot::DEFAULT_TIME_CONSTANT_S,
            move_timeout_s: tandem_core::go2::fake_robot::DEFAULT_MOVE_TIMEOUT_S,
            silent: false,
        }
    }
}

/// One request as the stand-in took it, for a recording sink.
#[derive(Debug, Clone, PartialEq)]
pub struct TakenRequest {
    /// Seconds since the stand-in started.
    pub at_s: f64,
    /// The request.
    pub request: Request,
}

/// Where taken requests go (e.g. a CSV writer), on the peer's thread.
pub type RequestSink = Box<dyn FnMut(&TakenRequest) + Send>;

/// Why the stand-in could not start.
#[derive(Debug, thiserror::Error)]
pub enum FakeGo2Error {
    /// RustDDS refused an entity.
    #[error("DDS on domain {domain}: {what}: {reason}")]
    Dds {
        /// The domain.
        domain: u16,
        /// Which entity.
        what: &'static str,
        /// RustDDS's words.
        reason: String,
    },
    /// The thread.
    #[error("starting the fake-go2 thread: {0}")]
    Thread(#[from] std::io::Error),
}

/// A running stand-in; dropping it stops it.
#[derive(Debug)]
pub struct FakeGo2Peer {
    stop: Arc<AtomicBool>,
    requests: Arc<AtomicU64>,
    thread: Option<JoinHandle<()>>,
}

fn qos(reliable: bool) -> QosPolicies {
    let b = QosPolicyBuilder::new()
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 16 });
    if reliable {
        b.reliability(Reliability::Reliable {
            max_blocking_time: rustdds::Duration::ZERO,
        })
        .build()
    } else {
        b.reliability(Reliability::BestEffort).build()
    }
}

impl FakeGo2Peer {
    /// Creates the service's endpoints and starts publishing.
    ///
    /// # Errors
    /// [`FakeGo2Error`] naming the entity RustDDS refused.
    pub fn spawn(
        config: &FakeGo2Config,
        mut sink: Option<RequestSink>,
    ) -> Result<Self, FakeGo2Error> {
        let domain = config.domain;
        let err = |what: &'static str| {
            move |e: rustdds::dds::CreateError| FakeGo2Error::Dds {
                domain,
                what,
                reason: e.to_string(),
            }
        };
        let mut builder = DomainParticipantBuilder::new(domain);
        if !config.only_networks.is_empty() {
            builder = builder.with_only_networks(config.only_networks.iter().copied());
        }
        let dp = builder.build().map_err(err("participant"))?;
        let (out_q, in_q) = (qos(true), qos(false));
        let topic = |name: &str, ty: &str, q: &QosPolicies| {
            dp.create_topic(name.into(), ty.into(), q, TopicKind::NoKey)
                .map_err(err("topic"))
        };
        let req_t = topic(sport::REQUEST_TOPIC, Request::TYPE_NAME, &in_q)?;
        let res_t = topic(sport::RESPONSE_TOPIC, Response::TYPE_NAME, &out_q)?;
        let state_t = topic(sport::STATE_TOPIC, SportModeState::TYPE_NAME, &out_q)?;
        let publisher = dp.create_publisher(&out_q).map_err(err("publisher"))?;
        let subscriber = dp.create_subscriber(&in_q).map_err(err("subscriber"))?;
        let replies = publisher
            .create_datawriter_no_key_cdr::<Response>(&res_t, Some(out_q.clone()))
            .map_err(err("reply writer"))?;
        let states = publisher
            .create_datawriter_no_key_cdr::<SportModeState>(&state_t, Some(out_q))
            .map_err(err("state writer"))?;
        let mut reader = subscriber
            .create_datareader_no_key_cdr::<Request>(&req_t, Some(in_q))
            .map_err(err("request reader"))?;
        let stop = Arc::new(AtomicBool::new(false));
        let requests = Arc::new(AtomicU64::new(0));
        let (stop_t, requests_t) = (Arc::clone(&stop), Arc::clone(&requests));
        let period = Duration::from_secs_f64(1.0 / config.rate_hz.max(1.0));
        let config = config.clone();
        let thread = std::thread::Builder::new()
            .name("fake-go2".into())
            .spawn(move || {
                let _dp = dp;
                let start = Instant::now();
                let mut robot = FakeGo2::new(config.time_constant_s);
                robot.move_timeout_s = config.move_timeout_s;
                let mut next = start;
                while !stop_t.load(Ordering::Relaxed) {
                    let now_s = start.elapsed().as_secs_f64();
                    while let Ok(Some(sample)) = reader.take_next_sample() {
                        let request = sample.into_value();
                        requests_t.fetch_add(1, Ordering::Relaxed);
                        if let Some(reply) = robot.on_request(&request, now_s) {
                            let _ = replies.write(reply, None);
                        }
                        if let Some(s) = sink.as_mut() {
                            s(&TakenRequest {
                                at_s: now_s,
                                request,
                            });
                        }
                    }
                    let now = Instant::now();
                    if now >= next {
                        let state = robot.step(now_s);
                        if !config.silent {
                            let _ = states.write(state, None);
                        }
                        next += period;
                        if next < now {
                            next = now + period;
                        }
                    }
                    std::thread::sleep(Duration::from_micros(250));
                }
            })?;
        Ok(Self {
            stop,
            requests,
            thread: Some(thread),
        })
    }

    /// Requests taken so far.
    #[must_use]
    pub fn requests(&self) -> u64 {
        self.requests.load(Ordering::Relaxed)
    }
}

impl Drop for FakeGo2Peer {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// The api name of a request, for a sink's record.
#[must_use]
pub fn api_name(request: &Request) -> &'static str {
    ApiId(request.header.identity.api_id).name()
}
