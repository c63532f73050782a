//! `FakeGo2`: a pure model of the Go2's sport service for the stand-in
//! behind `tandem fake-go2`.
//!
//! It answers the SDK's requests as the service does (api version,
//! BalanceStand, StopMove, StandUp, StandDown, RecoveryStand, Damp; Move
//! without a reply; anything else 3203 "api not implemented"), tracks
//! the commanded body velocity with a first-order lag, integrates its pose
//! in the odometry frame, and drops the target to zero when no fresh Move
//! has come for [`FakeGo2::move_timeout_s`] (default 0.5 s). That timeout
//! is the stand-in's: what a real Go2 does when Moves stop is not
//! documented, and Tandem never relies on it (it sends StopMove on every
//! stop path). Its IMU carries a little noise, as a real one does. Time is
//! passed in; a step allocates nothing.

use super::sport::{API_VERSION, ApiId, Mode, clamp_move, parse_move};
use super::wire::{Request, Response, ResponseHeader, ResponseStatus, SportModeState, TimeSpec};

/// Default velocity-tracking time constant, s (the Go1 stand-in's).
pub const DEFAULT_TIME_CONSTANT_S: f64 = 0.1;
/// Default silence after which the target velocity drops to zero, s.
pub const DEFAULT_MOVE_TIMEOUT_S: f64 = 0.5;
/// Largest integration sub-step, s.
const MAX_SUBSTEP_S: f64 = 0.001;
/// Most sub-steps per `step`.
const MAX_SUBSTEPS: u32 = 10_000;
/// Standing body height, m.
const BODY_HEIGHT_M: f32 = 0.32;
/// Gravity the accelerometer reads at rest, m/s².
const GRAVITY_M_PER_S2: f32 = 9.81;
/// The accelerometer's noise amplitude, m/s².
const ACCEL_NOISE_M_PER_S2: f32 = 0.02;

/// The SDK's "api not implemented".
pub const CODE_NOT_IMPLEMENTED: i32 = 3203;
/// The SDK's "bad parameter".
pub const CODE_BAD_PARAMETER: i32 = 3204;

/// A simulated Go2 sport service. Time is passed in (s, any epoch).
#[derive(Debug, Clone, PartialEq)]
pub struct FakeGo2 {
    /// Velocity-tracking time constant, s (≤ 0: tracks instantly).
    pub time_constant_s: f64,
    /// No fresh Move for this long → the target velocity is zero, s.
    pub move_timeout_s: f64,
    mode: Mode,
    target: [f64; 3],
    velocity: [f64; 3],
    pose: [f64; 3],
    last_move_s: Option<f64>,
    last_step_s: Option<f64>,
    /// Move requests taken.
    pub moves: u64,
    /// StopMove requests taken.
    pub stop_moves: u64,
    noise: u32,
}

impl FakeGo2 {
    /// A robot balancing at the odometry origin with the given lag, s.
    #[must_use]
    pub fn new(time_constant_s: f64) -> Self {
        Self {
            time_constant_s,
            move_timeout_s: DEFAULT_MOVE_TIMEOUT_S,
            mode: Mode::BALANCE_STAND,
            target: [0.0; 3],
            velocity: [0.0; 3],
            pose: [0.0; 3],
            last_move_s: None,
            last_step_s: None,
            moves: 0,
            stop_moves: 0,
            noise: 0x9E37_79B9,
        }
    }

    /// Takes one request at `now_s`; the reply, unless it asked for none.
    #[must_use]
    pub fn on_request(&mut self, request: &Request, now_s: f64) -> Option<Response> {
        let api = ApiId(request.header.identity.api_id);
        let (code, data) = self.handle(api, &request.parameter, now_s);
        if request.header.policy.noreply {
            return None;
        }
        Some(Response {
            header: ResponseHeader {
                identity: request.header.identity,
                status: ResponseStatus { code },
            },
            data,
            binary: Vec::new(),
        })
    }

    fn handle(&mut self, api: ApiId, parameter: &str, now_s: f64) -> (i32, String) {
        match api {
            ApiId::VERSION => (0, API_VERSION.to_owned()),
            ApiId::MOVE => match parse_move(parameter) {
                Ok(v) => {
                    self.moves += 1;
                    let [vx, vy, wz] = clamp_move(v);
                    self.target = [vx, vy, wz].map(f64::from);
                    self.last_move_s = Some(now_s);
                    if matches!(
                        self.mode,
                        Mode::BALANCE_STAND | Mode::IDLE | Mode::LOCOMOTION
                    ) {
                        self.mode = Mode::LOCOMOTION;
                    }
                    (0, String::new())
                }
                Err(_) => (CODE_BAD_PARAMETER, String::new()),
            },
            ApiId::STOP_MOVE => {
                self.stop_moves += 1;
                self.target = [0.0; 3];
                self.last_move_s = None;
                (0, String::new())
            }
            ApiId::BALANCE_STAND | ApiId::STAND_UP | ApiId::RECOVERY_STAND => {
                self.target = [0.0; 3];
                self.mode = Mode::BALANCE_STAND;
                (0, String::new())
            }
            ApiId::STAND_DOWN | ApiId::DAMP => {
                self.target = [0.0; 3];
                self.mode = if api == ApiId::DAMP {
                    Mode::DAMPING
                } else {
                    Mode::LIE_DOWN
                };
                (0, String::new())
            }
            _ => (CODE_NOT_IMPLEMENTED, String::new()),
        }
    }

    /// Advances to `now_s` and reports the state the service would publish.
    pub fn step(&mut self, now_s: f64) -> SportModeState {
        if self
            .last_move_s
            .is_some_and(|t| now_s - t > self.move_timeout_s)
        {
            self.target = [0.0; 3];
            self.last_move_s = None;
        }
        let dt = self.last_step_s.map_or(0.0, |t| (now_s - t).max(0.0));
        self.last_step_s = Some(now_s);
        self.integrate(dt);
        self.state(now_s)
    }

    fn integrate(&mut self, dt: f64) {
        if dt <= 0.0 {
            return;
        }
        // float → int: a bounded count of sub-steps
        let n = ((dt / MAX_SUBSTEP_S).ceil() as u32).clamp(1, MAX_SUBSTEPS);
        let h = dt / f64::from(n);
        let alpha = if self.time_constant_s > 0.0 {
            1.0 - (-h / self.time_constant_s).exp()
        } else {
            1.0
        };
        for _ in 0..n {
            for i in 0..3 {
                self.velocity[i] += alpha * (self.target[i] - self.velocity[i]);
            }
            let (s, c) = self.pose[2].sin_cos();
            let [vx, vy, wz] = self.velocity;
            self.pose[0] += h * (c * vx - s * vy);
            self.pose[1] += h * (s * vx + c * vy);
            self.pose[2] = wrap(self.pose[2] + h * wz);
        }
    }

    fn next_noise(&mut self) -> f32 {
        // xorshift32: a different accelerometer reading each sample
        self.noise ^= self.noise << 13;
        self.noise ^= self.noise >> 17;
        self.noise ^= self.noise << 5;
        // a u32 scaled to [-1, 1]
        (f64::from(self.noise) / f64::from(u32::MAX)).mul_add(2.0, -1.0) as f32
    }

    fn state(&mut self, now_s: f64) -> SportModeState {
        let mut s = SportModeState::default();
        // the stamp's seconds fit an i32 for 68 years
        let sec = now_s.max(0.0).floor();
        s.stamp = TimeSpec {
            sec: sec as i32,
            nanosec: ((now_s.max(0.0) - sec) * 1e9) as u32,
        };
        s.mode = self.mode.0;
        s.gait_type = u8::from(self.mode == Mode::LOCOMOTION);
        // f32 is the wire's type
        let pose = self.pose.map(|x| x as f32);
        let velocity = self.velocity.map(|x| x as f32);
        s.position = [pose[0], pose[1], 0.0];
        s.body_height = BODY_HEIGHT_M;
        s.velocity = [velocity[0], velocity[1], 0.0];
        s.yaw_speed = velocity[2];
        let half = pose[2] / 2.0;
        s.imu_state.quaternion = [half.cos(), 0.0, 0.0, half.sin()];
        s.imu_state.rpy = [0.0, 0.0, pose[2]];
        s.imu_state.gyroscope = [0.0, 0.0, velocity[2]];
        s.imu_state.accelerometer = [
            ACCEL_NOISE_M_PER_S2 * self.next_noise(),
            ACCEL_NOISE_M_PER_S2 * self.next_noise(),
            GRAVITY_M_PER_S2 + ACCEL_NOISE_M_PER_S2 * self.next_noise(),
        ];
        s.imu_state.temperature = 40;
        s.foot_force = [120; 4];
        s
    }

    /// The robot's mode.
    #[must_use]
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// Its body velocity [v_x, v_y, ω] (m/s, m/s, rad/s).
    #[must_use]
    pub fn velocity_body(&self) -> [f64; 3] {
        self.velocity
    }

    /// Its pose [x, y, θ] in the odometry frame.
    #[must_use]
    pub fn pose(&self) -> [f64; 3] {
        self.pose
    }
}

fn wrap(angle: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    (angle + std::f64::consts::PI).rem_euclid(two_pi) - std::f64::consts::PI
}

#[cfg(test)]
mod tests {
    use super::super::sport::move_parameter;
    use super::super::wire::{RequestHeader, RequestIdentity, RequestPolicy};
    use super::*;

    fn request(api: ApiId, parameter: String, noreply: bool) -> Request {
        Request {
            header: RequestHeader {
                identity: RequestIdentity {
                    id: 7,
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

    #[test]
    fn answers_as_the_service_does() {
        let mut go2 = FakeGo2::new(0.1);
        let r = go2
            .on_request(&request(ApiId::VERSION, "{}".into(), false), 0.0)
            .expect("reply");
        assert_eq!((r.header.identity.id, r.data.as_str()), (7, API_VERSION));
        let none = go2.on_request(
            &request(ApiId::MOVE, move_parameter([0.3, 0.0, 0.0]), true),
            0.0,
        );
        assert!(none.is_none(), "Move is noreply");
        let bad = go2
            .on_request(&request(ApiId::MOVE, "{}".into(), false), 0.0)
            .expect("reply");
        assert_eq!(bad.header.status.code, CODE_BAD_PARAMETER);
        let unknown = go2
            .on_request(&request(ApiId(1030), "{}".into(), false), 0.0)
            .expect("reply");
        assert_eq!(unknown.header.status.code, CODE_NOT_IMPLEMENTED);
    }

    #[test]
    fn tracks_with_a_lag_and_stops_on_silence_or_stop_move() {
        let mut go2 = FakeGo2::new(0.1);
        let _ = go2.step(0.0);
        let _ = go2.on_request(
            &request(ApiId::MOVE, move_parameter([0.4, 0.0, 0.2]), true),
            0.0,
        );
        let at_tau = go2.step(0.1);
        let expected = 0.4 * (1.0 - (-1.0f64).exp());
        assert!(
            (f64::from(at_tau.velocity[0]) - expected).abs() < 0.01,
            "{:?}",
            at_tau.velocity
        );
        assert_eq!(Mode(at_tau.mode), Mode::LOCOMOTION);
        let late = go2.step(0.45);
        assert!(late.velocity[0] > 0.38, "still moving before the timeout");
        let _ = go2.step(0.51);
        let silent = go2.step(1.5);
        assert!(
            silent.velocity[0].abs() < 1e-3,
            "silence stops it: {:?}",
            silent.velocity
        );
        assert!(go2.pose()[0] > 0.1, "it walked forward");
        let _ = go2.on_request(
            &request(ApiId::MOVE, move_parameter([0.4, 0.0, 0.0]), true),
            2.0,
        );
        let _ = go2.step(2.3);
        let _ = go2.on_request(&request(ApiId::STOP_MOVE, "{}".into(), false), 2.3);
        let stopped = go2.step(3.3);
        assert!(stopped.velocity[0].abs() < 1e-3);
        assert_eq!(go2.stop_moves, 1);
        assert_ne!(
            go2.step(3.4).imu_state.accelerometer,
            stopped.imu_state.accelerometer
        );
    }
}
