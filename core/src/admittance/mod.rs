//! The admittance controller of the paper §IV (eq. admittance) with variable
//! damping and the barrier torque, one tick exactly in the order of DESIGN §3.

pub mod damping;

use serde::{Deserialize, Serialize};

use crate::barrier;
use crate::barrier::predictive::{BapPredictor, PredictorGains, PredictorInput};
use crate::barrier::rls::BapRls;
use crate::params::{BapMode, ParamError, Params};

/// The controller's whole state: it serialises, so a run can be resumed or
/// replayed bit for bit.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ControllerState {
    /// Admittance state v = [v_x, v_y, ω] in {B} (m/s, m/s, rad/s); the command.
    pub v: [f64; 3],
    /// Cumulative energy E = ∫ v·u_h dt (J) transferred by the person.
    pub energy_j: f64,
    /// Integrated pose [x, y, θ] (m, m, rad) in the start frame.
    pub pose: [f64; 3],
}

/// One tick's inputs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControllerInput {
    /// Human wrench u_h = [f_x, f_y, τ_z] in {B} (N, N, N·m), DESIGN §3.
    pub u_h: [f64; 3],
    /// Chamber forces f_1..f_4 (N), compression positive.
    pub f: [f64; 4],
    /// Time (s) this tick integrates over; 2 ms nominal, the real elapsed
    /// time after a late wake-up (the ZOH step is exact for any dt).
    pub dt_s: f64,
}

/// Every signal of one tick (the dashboard plots these; the log row of
/// DESIGN §6 is made from them).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct TickOutput {
    /// The command v_{k+1} (m/s, m/s, rad/s).
    pub v: [f64; 3],
    /// The human wrench u_h used.
    pub u_h: [f64; 3],
    /// Total input u = u_h + F_v.
    pub u: [f64; 3],
    /// P_k = v_k · u_h (W).
    pub power_w: f64,
    /// Damping factor ζ_k.
    pub zeta: f64,
    /// Chamber forces (N).
    pub f: [f64; 4],
    /// Margin f_m (N), true value.
    pub f_m: f64,
    /// Barrier potential W (J).
    pub w: f64,
    /// ∂W/∂f_m.
    pub dw_dfm: f64,
    /// BAP torque F_v,z (N·m).
    pub f_v: f64,
    /// E_{k+1} (J).
    pub energy_j: f64,
    /// pose_{k+1} [x, y, θ].
    pub pose: [f64; 3],
    /// f_m ≤ 0.
    pub barrier_violated: bool,
    /// f̂ (N): the chamber forces the predictive BAP predicts;
    /// computed in either `bap_mode`, used by the barrier in `predictive`.
    pub f_hat: [f64; 4],
    /// f̂_m = h(f̂) − f_min (N): the margin of the predicted forces.
    pub f_hat_m: f64,
    /// The input held a non-finite value or dt was not finite and > 0: the
    /// tick was refused, the state was stopped (v = 0) and nothing else moved.
    pub input_rejected: bool,
    /// The dt this tick integrated over (s).
    pub dt_s: f64,
}

/// Exact zero-order-hold step of one axis of M v̇ + c v = u with c = ζ D
/// (DESIGN §3 step 5): a = exp(−c dt / M), v⁺ = a v + (1 − a) u / c.
#[must_use]
pub fn zoh_step(v: f64, u: f64, c: f64, m: f64, dt: f64) -> f64 {
    let a = (-c * dt / m).exp();
    a * v + (1.0 - a) * u / c
}

/// The work ∫₀^dt v(t) u dt done by a constant input u on one axis over the
/// exact step from v (before any clamp); the port supply of the passivity
/// inequality (DESIGN §3).
#[must_use]
pub fn zoh_port_work(v: f64, u: f64, c: f64, m: f64, dt: f64) -> f64 {
    let v_inf = u / c;
    let a = (-c * dt / m).exp();
    u * (v_inf * dt + (v - v_inf) * (1.0 - a) * m / c)
}

/// The controller: validated parameters plus state.
#[derive(Debug, Clone, PartialEq)]
pub struct Controller {
    params: Params,
    state: ControllerState,
    /// The predictive BAP's lag model and last sample; it runs in
    /// either `bap_mode`, so a live switch to `predictive` finds it warm.
    predictor: BapPredictor,
    /// The online estimate of ŝ, b̂ (`bap_mode = "adaptive"`); it learns in
    /// every mode for the same reason.
    rls: BapRls,
}

impl Controller {
    /// A controller at rest with validated parameters.
    ///
    /// # Errors
    /// The first parameter that breaks its rule.
    pub fn new(params: Params) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(Self {
            params,
            state: ControllerState::default(),
            predictor: BapPredictor::default(),
            rls: BapRls::default(),
        })
    }

    /// The parameters in force.
    #[must_use]
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The state (v, E, pose).
    #[must_use]
    pub fn state(&self) -> &ControllerState {
        &self.state
    }

    /// Swaps in a new parameter set at a tick boundary without resetting the
    /// admittance state. An invalid set changes nothing.
    ///
    /// # Errors
    /// The first parameter that breaks its rule.
    pub fn set_params(&mut self, params: Params) -> Result<(), ParamError> {
        params.validate()?;
        self.params = params;
        Ok(())
    }

    /// The predictive BAP's state.
    #[must_use]
    pub fn predictor(&self) -> &BapPredictor {
        &self.predictor
    }

    /// Back to rest: v = 0, E = 0, pose = 0, the predictor cleared.
    pub fn reset(&mut self) {
        self.state = ControllerState::default();
        self.predictor = BapPredictor::default();
        self.rls = BapRls::default();
    }

    /// The online estimate of ŝ, b̂.
    #[must_use]
    pub fn rls(&self) -> &BapRls {
        &self.rls
    }

    /// Keeps the predictor's lag model on a command sent outside the
    /// admittance law (a stop ramp, manual drive): `v_z` over `dt_s`.
    pub fn follow_command(&mut self, v_z: f64, dt_s: f64) {
        if v_z.is_finite() && dt_s.is_finite() && dt_s > 0.0 {
            self.predictor
                .follow_command(v_z, dt_s, &predictor_gains(&self.params));
        }
    }

    /// Zeroes the admittance state (a commanded stop) keeping E and pose.
    pub fn halt(&mut self) {
        self.state.v = [0.0; 3];
    }

    /// Sets v, E and pose within a tick (a stop ramp, a halt): the
    /// estimators go on from where they are. Not for restoring a saved
    /// state: that is [`Self::restore`], which takes them too.
    pub(crate) fn set_state(&mut self, state: ControllerState) {
        self.state = state;
    }

    /// Everything carried between ticks (see
    /// [`crate::control::ControllerWhole`]).
    #[must_use]
    pub fn whole(&self) -> crate::control::ControllerWhole {
        (
            self.state,
            crate::control::Estimators {
                predictor: self.predictor,
                rls: self.rls,
            },
        )
    }

    /// Restores a saved [`Self::whole`] (replay, resume): the state and
    /// its estimators together.
    pub fn restore(&mut self, whole: &crate::control::ControllerWhole) {
        self.state = whole.0;
        self.predictor = whole.1.predictor;
        self.rls = whole.1.rls;
    }

    /// One control tick, DESIGN §3 steps 1–6 in order. Allocation-free.
    pub fn step(&mut self, input: &ControllerInput) -> TickOutput {
        let finite = input
            .u_h
            .iter()
            .chain(input.f.iter())
            .all(|x| x.is_finite());
        if !(finite && input.dt_s.is_finite() && input.dt_s > 0.0) {
            return self.reject(input);
        }
        let p = &self.params;
        let s = &mut self.state;
        let v_k = s.v;
        // 1. Power through the port.
        let power_w: f64 = v_k.iter().zip(input.u_h).map(|(v, u)| v * u).sum();
        // 2. Damping factor.
        let zeta = damping::zeta(power_w, p);
        // 3. Barrier, on the held f (paper) or the predicted f̂;
        // f_m and the violation flag are always the held sample's.
        // `adaptive` predicts with the online ŝ, b̂ once they have converged
        // and is the paper's law until then (docs/controller.md).
        let online = match p.bap_mode {
            BapMode::Adaptive => self.rls.gains(p.tau_hat),
            BapMode::Paper | BapMode::Predictive => None,
        };
        let gains = match (p.bap_mode, online) {
            (BapMode::Adaptive, Some(g)) => g,
            _ => predictor_gains(p),
        };
        let pred = self.predictor.step(
            &PredictorInput {
                f: input.f,
                theta_k: s.pose[2],
                v_z: v_k[2],
            },
            &gains,
        );
        if pred.new_sample {
            let q = &self.predictor;
            self.rls
                .sample(q.delta_sample, q.theta_lag_sample, q.omega_lag_sample);
        }
        let bar = barrier::evaluate(&input.f, p);
        let (bar_used, f_hat_m) = match (p.bap_mode, online) {
            (BapMode::Predictive, _) | (BapMode::Adaptive, Some(_)) => {
                let hat = barrier::evaluate(&pred.f_hat, p);
                (hat, hat.f_m)
            }
            _ => (bar, barrier::smooth_min(&pred.f_hat).0 - p.f_min),
        };
        // 4. Total input.
        let u = [
            input.u_h[0],
            input.u_h[1],
            input.u_h[2] + bar_used.torque_nm,
        ];
        // 5. Exact ZOH per axis, then clamp the state (no wind-up).
        let (m, d, lim) = (p.inertia(), p.damping(), p.velocity_limits());
        let mut v = [0.0; 3];
        for j in 0..3 {
            let next = zoh_step(v_k[j], u[j], zeta * d[j], m[j], input.dt_s);
            v[j] = next.clamp(-lim[j], lim[j]);
        }
        // The predictor's lag model follows the new command.
        self.predictor.follow_command(v[2], input.dt_s, &gains);
        // 6. Energy and pose (rotation by the old heading θ_k).
        s.energy_j += power_w * input.dt_s;
        let (sin, cos) = s.pose[2].sin_cos();
        s.pose[0] += (cos * v[0] - sin * v[1]) * input.dt_s;
        s.pose[1] += (sin * v[0] + cos * v[1]) * input.dt_s;
        s.pose[2] += v[2] * input.dt_s;
        s.v = v;
        TickOutput {
            v,
            u_h: input.u_h,
            u,
            power_w,
            zeta,
            f: input.f,
            f_m: bar.f_m,
            w: bar_used.w,
            dw_dfm: bar_used.dw_dfm,
            f_v: bar_used.torque_nm,
            energy_j: s.energy_j,
            pose: s.pose,
            barrier_violated: bar.violated,
            f_hat: pred.f_hat,
            f_hat_m,
            input_rejected: false,
            dt_s: input.dt_s,
        }
    }

    /// A refused tick: stop (v = 0), keep E and pose, report what came in
    /// with its non-finite values zeroed so no NaN leaves the controller
    /// (f_m, W and F_v read 0: nothing is known of the margin).
    fn reject(&mut self, input: &ControllerInput) -> TickOutput {
        self.halt();
        let clean = |x: f64| if x.is_finite() { x } else { 0.0 };
        TickOutput {
            u_h: input.u_h.map(clean),
            f: input.f.map(clean),
            zeta: self.params.zeta_high,
            energy_j: self.state.energy_j,
            pose: self.state.pose,
            input_rejected: true,
            dt_s: clean(input.dt_s),
            ..TickOutput::default()
        }
    }
}

/// ŝ, b̂, τ̂ of `p` for the predictor.
fn predictor_gains(p: &Params) -> PredictorGains {
    PredictorGains {
        s_hat: p.s_hat,
        b_hat: p.b_hat,
        tau_hat: p.tau_hat,
    }
}

#[cfg(test)]
mod tests;

#[cfg(test)]
mod predictive_tests;
