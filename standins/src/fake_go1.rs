//! The stand-in Go1: a UDP peer around [`FakeGo1`] on a named thread
//! `fake-go1`. It answers every good HighCmd with a HighState, integrates
//! the commanded velocity with a lag, stands after a second of silence, and
//! serves one client address at a time, like the real robot (DESIGN §5).
//! Its CRC is the encrypted form by default: the only one Unitree's SDK
//! client accepts in its default mode (plain CRC only in its developer
//! mode). Tests can make it send corrupted packets, go mute, report a mode
//! of their choosing (a robot lying down), and read back
//! every command it got and every state it sent.

use std::collections::VecDeque;
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, AtomicU16, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use tandem_core::go1::{CrcForm, FakeGo1, HIGH_CMD_LEN, HIGH_STATE_LEN, HighCmd, HighState, Mode};

/// How the stand-in behaves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FakeGo1Config {
    /// Where to listen (port 0 picks a free one).
    pub listen: SocketAddr,
    /// Velocity-tracking lag, s.
    pub time_constant_s: f64,
    /// Silence after which it stands, s (also how long a client holds it).
    pub silence_timeout_s: f64,
    /// CRC form of the HighStates it sends: [`CrcForm::Encrypted`] by
    /// default, what the SDK's client accepts in every mode;
    /// [`CrcForm::Plain`] only reaches a client in developer mode.
    pub crc_form: CrcForm,
    /// Corrupt every n-th HighState's CRC (0: never).
    pub corrupt_every: u64,
    /// How many received commands to keep for [`FakeGo1Peer::commands`].
    pub history_len: usize,
    /// The `levelFlag` this robot's firmware takes (`None`: any). A
    /// command with another flag is ignored, and the robot stays in the
    /// mode its remote left it in ([`DEAF_MODE`]): the robot that does not
    /// take Tandem's commands, which the pre-flight's `robot_mode` finds.
    pub level_flag: Option<u8>,
}

/// The mode a robot deaf to the level flag sent reports: force stand, as
/// its remote leaves it.
pub const DEAF_MODE: Mode = Mode(1);

impl Default for FakeGo1Config {
    fn default() -> Self {
        Self {
            listen: SocketAddr::from(([127, 0, 0, 1], 0)),
            time_constant_s: 0.1,
            silence_timeout_s: 1.0,
            crc_form: CrcForm::Encrypted,
            corrupt_every: 0,
            history_len: 4096,
            level_flag: None,
        }
    }
}

/// A way to spoil the next reply.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Corruption {
    /// One byte of the body flipped: the CRC no longer matches.
    BadCrc,
    /// Only the first 100 bytes sent.
    Truncated,
    /// The head is not `FE EF` (the CRC is recomputed, so only the head is wrong).
    BadHead,
}

/// A command as the stand-in received it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReceivedCmd {
    /// Seconds since the peer started.
    pub at_s: f64,
    /// The sender.
    pub from: SocketAddr,
    /// The decoded command.
    pub cmd: HighCmd,
}

/// A state as the stand-in sent it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SentState {
    /// Seconds since the peer started.
    pub at_s: f64,
    /// The client it went to.
    pub to: SocketAddr,
    /// What the packet encodes (before any corruption).
    pub state: HighState,
    /// How it was spoiled, if it was.
    pub corruption: Option<Corruption>,
}

/// Counters of the stand-in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FakeGo1Stats {
    /// Good HighCmds taken from the serving client.
    pub commands: u64,
    /// Datagrams that were not a good HighCmd.
    pub bad_commands: u64,
    /// Good HighCmds ignored because another client holds the robot.
    pub other_client: u64,
    /// HighStates sent (corrupted ones included).
    pub states_sent: u64,
    /// Of those, corrupted on purpose.
    pub corrupted_sent: u64,
}

#[derive(Debug, Default)]
struct Shared {
    stop: AtomicBool,
    muted: AtomicBool,
    /// The mode byte every state reports, + 1 (0: the model's own).
    reported_mode: AtomicU16,
    injected: Mutex<VecDeque<Corruption>>,
    history: Mutex<VecDeque<ReceivedCmd>>,
    robot: Mutex<Option<FakeGo1>>,
    commands: AtomicU64,
    bad_commands: AtomicU64,
    other_client: AtomicU64,
    states_sent: AtomicU64,
    corrupted_sent: AtomicU64,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // Plain data behind the lock: a panic elsewhere cannot leave it torn.
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// A callback that sees every command the stand-in takes (the CLI records
/// them with it).
pub type CommandSink = Box<dyn FnMut(&ReceivedCmd) + Send>;

/// A callback that sees every state the stand-in sends, so a test can
/// match what a client decoded against what was on the wire.
pub type StateSink = Box<dyn FnMut(&SentState) + Send>;

/// The callbacks of [`FakeGo1Peer::spawn_with_sinks`]; both optional.
#[derive(Default)]
pub struct Sinks {
    /// Every command taken.
    pub commands: Option<CommandSink>,
    /// Every state sent.
    pub states: Option<StateSink>,
}

impl std::fmt::Debug for Sinks {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Sinks")
            .field("commands", &self.commands.is_some())
            .field("states", &self.states.is_some())
            .finish()
    }
}

/// The running stand-in; dropping it stops the thread.
#[derive(Debug)]
pub struct FakeGo1Peer {
    shared: Arc<Shared>,
    local_addr: SocketAddr,
    thread: Option<JoinHandle<()>>,
}

impl FakeGo1Peer {
    /// Binds `config.listen` and starts answering.
    ///
    /// # Errors
    /// The bind, socket option or thread error.
    pub fn spawn(config: FakeGo1Config, sink: Option<CommandSink>) -> std::io::Result<Self> {
        Self::spawn_with_setup(config, sink, || {})
    }

    /// [`Self::spawn`], running `setup` first on the peer's thread: the UDP
    /// bench puts it under SCHED_FIFO there (tandem-server's `realtime`),
    /// so its stand-in answers like a robot with its own CPU would. The
    /// stand-ins do no real-time calls of their own.
    ///
    /// # Errors
    /// The bind, socket option or thread error.
    pub fn spawn_with_setup(
        config: FakeGo1Config,
        sink: Option<CommandSink>,
        setup: impl FnOnce() + Send + 'static,
    ) -> std::io::Result<Self> {
        let sinks = Sinks {
            commands: sink,
            states: None,
        };
        Self::spawn_with_sinks(config, sinks, setup)
    }

    /// [`Self::spawn_with_setup`] with a callback for the states sent too
    /// (the CLI's `--record-states`).
    ///
    /// # Errors
    /// The bind, socket option or thread error.
    pub fn spawn_with_sinks(
        config: FakeGo1Config,
        sinks: Sinks,
        setup: impl FnOnce() + Send + 'static,
    ) -> std::io::Result<Self> {
        let socket = UdpSocket::bind(config.listen)?;
        socket.set_read_timeout(Some(Duration::from_millis(5)))?;
        let local_addr = socket.local_addr()?;
        let shared = Arc::new(Shared::default());
        let mut robot = FakeGo1::new(config.time_constant_s);
        robot.silence_timeout_s = config.silence_timeout_s;
        let server = Server {
            socket,
            config,
            robot,
            shared: Arc::clone(&shared),
            sinks,
            client: None,
            epoch: Instant::now(),
        };
        let thread = std::thread::Builder::new()
            .name("fake-go1".into())
            .spawn(move || {
                setup();
                server.run();
            })?;
        Ok(Self {
            shared,
            local_addr,
            thread: Some(thread),
        })
    }

    /// The address it listens on: give it to `--robot`.
    #[must_use]
    pub fn local_addr(&self) -> SocketAddr {
        self.local_addr
    }

    /// Spoils the next reply (queued: call twice for two).
    pub fn inject(&self, corruption: Corruption) {
        lock(&self.shared.injected).push_back(corruption);
    }

    /// Stops (true) or resumes (false) replying; commands are still taken.
    pub fn set_muted(&self, muted: bool) {
        self.shared.muted.store(muted, Ordering::Relaxed);
    }

    /// Reports `mode` in every state whatever it was told (a robot lying
    /// down, or taken over by its remote), or the model's own (`None`).
    pub fn set_reported_mode(&self, mode: Option<Mode>) {
        let word = mode.map_or(0, |m| u16::from(m.0) + 1);
        self.shared.reported_mode.store(word, Ordering::Relaxed);
    }

    /// The commands received so far (the newest `history_len`).
    #[must_use]
    pub fn commands(&self) -> Vec<ReceivedCmd> {
        lock(&self.shared.history).iter().copied().collect()
    }

    /// The model's state after the last packet.
    #[must_use]
    pub fn robot(&self) -> Option<FakeGo1> {
        lock(&self.shared.robot).clone()
    }

    /// The counters now.
    #[must_use]
    pub fn stats(&self) -> FakeGo1Stats {
        let s = &*self.shared;
        let load = |a: &AtomicU64| a.load(Ordering::Relaxed);
        FakeGo1Stats {
            commands: load(&s.commands),
            bad_commands: load(&s.bad_commands),
            other_client: load(&s.other_client),
            states_sent: load(&s.states_sent),
            corrupted_sent: load(&s.corrupted_sent),
        }
    }
}

impl Drop for FakeGo1Peer {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Relaxed);
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// The peer thread's state.
struct Server {
    socket: UdpSocket,
    config: FakeGo1Config,
    robot: FakeGo1,
    shared: Arc<Shared>,
    sinks: Sinks,
    /// The client served and when it last sent, s.
    client: Option<(SocketAddr, f64)>,
    epoch: Instant,
}

impl Server {
    fn run(mut self) {
        let mut buf = [0u8; 2048];
        while !self.shared.stop.load(Ordering::Relaxed) {
            let received = self.socket.recv_from(&mut buf);
            let now_s = self.epoch.elapsed().as_secs_f64();
            match received {
                Ok((len, from)) => self.on_datagram(&buf[..len], from, now_s),
                Err(_) => {
                    // Timeout: keep the model's clock (and its silence rule) moving.
                    self.robot.step(now_s);
                }
            }
            *lock(&self.shared.robot) = Some(self.robot.clone());
        }
    }

    fn on_datagram(&mut self, bytes: &[u8], from: SocketAddr, now_s: f64) {
        let Ok(cmd) = HighCmd::decode(bytes) else {
            self.shared.bad_commands.fetch_add(1, Ordering::Relaxed);
            return;
        };
        // One client at a time: another address is ignored until the
        // current one has been silent for the timeout.
        if let Some((client, last_s)) = self.client
            && client != from
            && now_s - last_s <= self.config.silence_timeout_s
        {
            self.shared.other_client.fetch_add(1, Ordering::Relaxed);
            return;
        }
        self.client = Some((from, now_s));
        let shared = &*self.shared;
        shared.commands.fetch_add(1, Ordering::Relaxed);
        let received = ReceivedCmd {
            at_s: now_s,
            from,
            cmd,
        };
        {
            let mut history = lock(&shared.history);
            if history.len() >= self.config.history_len {
                history.pop_front();
            }
            history.push_back(received);
        }
        if let Some(sink) = self.sinks.commands.as_mut() {
            sink(&received);
        }
        let deaf = self.config.level_flag.is_some_and(|f| f != cmd.level_flag);
        if !deaf {
            self.robot.on_cmd(&cmd, now_s);
        }
        let mut state = self.robot.step(now_s);
        if deaf {
            state.mode = DEAF_MODE;
        }
        if let Some(m) = shared.reported_mode.load(Ordering::Relaxed).checked_sub(1) {
            state.mode = Mode(u8::try_from(m).unwrap_or(u8::MAX));
        }
        if shared.muted.load(Ordering::Relaxed) {
            return;
        }
        let mut packet = state.encode(self.config.crc_form);
        let sent = shared.states_sent.fetch_add(1, Ordering::Relaxed) + 1;
        let periodic =
            self.config.corrupt_every > 0 && sent.is_multiple_of(self.config.corrupt_every);
        let corruption = lock(&shared.injected)
            .pop_front()
            .or(periodic.then_some(Corruption::BadCrc));
        let len = match corruption {
            None => HIGH_STATE_LEN,
            Some(kind) => {
                shared.corrupted_sent.fetch_add(1, Ordering::Relaxed);
                corrupt(&mut packet, kind, self.config.crc_form)
            }
        };
        // A send error (client gone) is the client's problem, as on the robot.
        let _ = self.socket.send_to(&packet[..len], from);
        if let Some(sink) = self.sinks.states.as_mut() {
            sink(&SentState {
                at_s: now_s,
                to: from,
                state,
                corruption,
            });
        }
    }
}

/// Spoils `packet` and returns how many of its bytes to send.
fn corrupt(packet: &mut [u8; HIGH_STATE_LEN], kind: Corruption, form: CrcForm) -> usize {
    match kind {
        Corruption::BadCrc => {
            packet[HIGH_STATE_LEN / 2] ^= 0x5A;
            HIGH_STATE_LEN
        }
        Corruption::Truncated => 100,
        Corruption::BadHead => {
            packet[0] = 0x00;
            let crc = form.apply(tandem_core::go1::packet_crc(packet));
            packet[HIGH_STATE_LEN - 4..].copy_from_slice(&crc.to_le_bytes());
            HIGH_STATE_LEN
        }
    }
}

// A HighCmd fits the receive buffer with room to spare.
const _: () = assert!(HIGH_CMD_LEN < 2048);

#[cfg(test)]
mod tests {
    use std::sync::mpsc;

    use tandem_core::go1::{HIGH_LEVEL_FLAG, HighState};

    use super::*;

    /// A client socket on loopback, its timeout long enough for a busy machine.
    fn client() -> UdpSocket {
        let socket = UdpSocket::bind("127.0.0.1:0").expect("bind");
        socket
            .set_read_timeout(Some(Duration::from_secs(2)))
            .expect("timeout");
        socket
    }

    #[test]
    fn the_default_crc_is_the_one_the_sdk_client_accepts() {
        assert_eq!(FakeGo1Config::default().crc_form, CrcForm::Encrypted);
        let peer = FakeGo1Peer::spawn(FakeGo1Config::default(), None).expect("peer");
        let socket = client();
        let cmd = HighCmd::stand(HIGH_LEVEL_FLAG).encode();
        socket.send_to(&cmd, peer.local_addr()).expect("send");
        let mut buf = [0u8; 2048];
        let (len, _) = socket.recv_from(&mut buf).expect("a state");
        let (_, form) = HighState::decode_with_crc_form(&buf[..len]).expect("decodes");
        assert_eq!(form, CrcForm::Encrypted);
    }

    #[test]
    fn the_state_sink_sees_what_went_on_the_wire() {
        let (tx, rx) = mpsc::sync_channel(16);
        let sinks = Sinks {
            commands: None,
            states: Some(Box::new(move |sent: &SentState| {
                let _ = tx.try_send(*sent);
            })),
        };
        let config = FakeGo1Config {
            crc_form: CrcForm::Plain,
            ..FakeGo1Config::default()
        };
        let peer = FakeGo1Peer::spawn_with_sinks(config, sinks, || {}).expect("peer");
        peer.inject(Corruption::Truncated);
        let socket = client();
        let mut buf = [0u8; 2048];
        for (k, corruption) in [Some(Corruption::Truncated), None, None].iter().enumerate() {
            let cmd = HighCmd::walk(0.1 * k as f32, 0.0, 0.0, HIGH_LEVEL_FLAG).encode();
            socket.send_to(&cmd, peer.local_addr()).expect("send");
            let (len, _) = socket.recv_from(&mut buf).expect("a reply");
            let sent = rx.recv_timeout(Duration::from_secs(2)).expect("recorded");
            assert_eq!(sent.corruption, *corruption);
            assert_eq!(sent.to, socket.local_addr().expect("addr"));
            if corruption.is_none() {
                assert_eq!(HighState::decode(&buf[..len]), Ok(sent.state));
            } else {
                assert_eq!(len, 100);
            }
        }
        assert_eq!(peer.stats().states_sent, 3);
    }
}
