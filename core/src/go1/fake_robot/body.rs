//! What the stand-in's body reports beyond its motion: twelve joint motors,
//! four foot forces and positions, the battery. A standing Go1, so that an
//! SDK user reading these fields sees numbers of the right kind and size;
//! none of it was measured on a robot. The geometry is the Go1's published
//! one (leg segments, hip offsets); the loads are statics of a robot
//! standing on four feet under hips.

use super::super::{BmsState, HighState, MotorState};

/// Thigh and calf length, m (both 0.213 on a Go1).
const SEGMENT_M: f64 = 0.213;
/// Hip joint from the body centre, forward, m.
const HIP_X_M: f64 = 0.1881;
/// Foot from the body centre, sideways (hip 0.04675 + thigh 0.08), m.
const FOOT_Y_M: f64 = 0.126_75;
/// The thigh's sideways offset from the hip's roll axis, m: the lever of
/// the hip's load.
const THIGH_OFFSET_M: f64 = 0.08;
/// Hip-to-foot distance minus the reported body height, m. Chosen so that
/// the default stand (0.28 m) gives Unitree's own standing joint angles
/// (thigh ≈ 0.65, calf ≈ −1.30 rad) with the foot under the hip.
const LEG_OVER_BODY_HEIGHT_M: f64 = 0.059;
/// Mass carried by the legs, kg (a Go1 with its battery).
const MASS_KG: f64 = 12.0;
/// Gravity, m/s².
pub(super) const GRAVITY_M_PER_S2: f64 = 9.81;
/// Foot-force raw units per newton: 1 unit = 0.1 N, a choice (the airbag
/// sensor's scale is uncalibrated and differs per foot).
const FOOT_FORCE_UNITS_PER_N: f64 = 10.0;
/// Half-width of the foot sensor's noise, raw units.
const FOOT_FORCE_NOISE: f64 = 3.0;
/// Motor mode byte of a servoing joint (SDK comm.h).
const MOTOR_SERVO: u8 = 0x0A;
/// Motor mode byte of a damped joint (SDK comm.h).
const MOTOR_DAMPING: u8 = 0x00;
/// Motor temperatures of hip, thigh, calf, °C: the calf carries the load.
const MOTOR_TEMPERATURE_C: [i8; 3] = [33, 35, 38];
/// Battery state of charge, percent: held, a short run drains nothing.
const SOC_PERCENT: u8 = 92;
/// Cells in a Go1's pack (21.6 V nominal, 6S); the other four slots are 0.
const CELLS: usize = 6;
/// A cell at [`SOC_PERCENT`], mV, and each cell's small spread.
const CELL_MV: u16 = 4128;
const CELL_SPREAD_MV: [i16; CELLS] = [0, -3, 2, -1, 1, -2];
/// Battery current standing and walking, mA (negative: discharging).
const CURRENT_STANDING_MA: i32 = -2500;
const CURRENT_WALKING_MA: i32 = -7000;

/// Each foot's share of the weight, N (four feet, equal shares).
fn foot_share_n() -> f64 {
    MASS_KG * GRAVITY_M_PER_S2 / 4.0
}

/// Which side leg `leg` (FR, FL, RR, RL) is on: −1 right, +1 left.
fn side(leg: usize) -> f64 {
    if leg.is_multiple_of(2) { -1.0 } else { 1.0 }
}

/// Writes joints, feet and battery for a body at `body_height_m` whose
/// height changes at `height_rate_m_per_s`. `damped` (mode 7) reports the
/// motors damped and unloaded; `walking` draws more current. `noise` in
/// [−1, 1] per foot spoils the foot sensors' readings as a real one's are.
pub(super) fn write(
    state: &mut HighState,
    body_height_m: f64,
    height_rate_m_per_s: f64,
    damped: bool,
    walking: bool,
    noise: [f64; 4],
) {
    // Feet under the hips: the leg is an isosceles triangle of two
    // segments, thigh at θ from the vertical, calf folded back by 2θ.
    let leg_m = (body_height_m + LEG_OVER_BODY_HEIGHT_M).clamp(0.05, 2.0 * SEGMENT_M - 1e-3);
    let cos_thigh = leg_m / (2.0 * SEGMENT_M);
    let thigh_rad = cos_thigh.acos();
    let sin_thigh = thigh_rad.sin();
    // d(leg)/dt = −2 l sin θ · dθ/dt.
    let thigh_rate = -height_rate_m_per_s / (2.0 * SEGMENT_M * sin_thigh);
    let share_n = foot_share_n();
    for (leg, noise) in noise.into_iter().enumerate() {
        // Statics (τ = Jᵀ f, the foot pushing down by its share): the
        // thigh carries none with the foot under it, the calf F·l·sin θ,
        // the hip the share on the thigh's sideways lever.
        let q = [0.0, thigh_rad, -2.0 * thigh_rad];
        let dq = [0.0, thigh_rate, -2.0 * thigh_rate];
        let tau = [
            -side(leg) * share_n * THIGH_OFFSET_M,
            0.0,
            share_n * SEGMENT_M * sin_thigh,
        ];
        let motors = &mut state.motor_state[leg * 3..leg * 3 + 3];
        for (joint, motor) in motors.iter_mut().enumerate() {
            *motor = MotorState {
                mode: if damped { MOTOR_DAMPING } else { MOTOR_SERVO },
                q_rad: q[joint] as f32,
                dq_rad_per_s: dq[joint] as f32,
                tau_est_nm: if damped { 0.0 } else { tau[joint] as f32 },
                q_raw_rad: q[joint] as f32,
                dq_raw_rad_per_s: dq[joint] as f32,
                temperature_c: MOTOR_TEMPERATURE_C[joint],
                ..MotorState::default()
            };
        }
        let forward = if leg < 2 { 1.0 } else { -1.0 };
        state.foot_position_m[leg] = [
            (forward * HIP_X_M) as f32,
            (side(leg) * FOOT_Y_M) as f32,
            -leg_m as f32,
        ];
        state.foot_speed_m_per_s[leg] = [0.0, 0.0, -height_rate_m_per_s as f32];
        let raw = share_n * FOOT_FORCE_UNITS_PER_N;
        state.foot_force_est[leg] = raw.round() as i16;
        state.foot_force[leg] = (raw + FOOT_FORCE_NOISE * noise).round() as i16;
    }
    state.bms = battery(walking);
}

/// The battery: charged, six cells near 4.1 V, discharging.
fn battery(walking: bool) -> BmsState {
    let mut cell_voltage_mv = [0u16; 10];
    for (cell, spread) in cell_voltage_mv.iter_mut().zip(CELL_SPREAD_MV) {
        *cell = CELL_MV.saturating_add_signed(spread);
    }
    BmsState {
        // comm.h: 0x01 discharge.
        status: 0x01,
        soc_percent: SOC_PERCENT,
        current_ma: if walking {
            CURRENT_WALKING_MA
        } else {
            CURRENT_STANDING_MA
        },
        cycle: 37,
        bq_ntc_c: [30, 31],
        mcu_ntc_c: [36, 35],
        cell_voltage_mv,
        ..BmsState::default()
    }
}

#[cfg(test)]
pub(super) mod expect {
    //! The numbers the tests hold the body to.
    pub(crate) const SEGMENT_M: f64 = super::SEGMENT_M;
    pub(crate) const LEG_OVER_BODY_HEIGHT_M: f64 = super::LEG_OVER_BODY_HEIGHT_M;
    pub(crate) const FOOT_FORCE_UNITS_PER_N: f64 = super::FOOT_FORCE_UNITS_PER_N;
    pub(crate) const FOOT_FORCE_NOISE: f64 = super::FOOT_FORCE_NOISE;
    pub(crate) const MASS_KG: f64 = super::MASS_KG;
    pub(crate) const SOC_PERCENT: u8 = super::SOC_PERCENT;
    pub(crate) const CELLS: usize = super::CELLS;
}
