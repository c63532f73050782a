//! Controller parameters: the names of DESIGN.md §6, the paper's §V defaults
//! (DESIGN §3), validation that names the field and the rule, and partial
//! updates ("patches") that either apply whole or not at all.
//!
//! Every parameter is one row of the table below, in DESIGN §6 order: its
//! name, type, default and doc comment, and either its numeric rules
//! (symbol, unit, sign, and the envelope of DESIGN §8: each bound with the
//! reason for it) or `choice` for a flag or a mode. `define_params!`
//! (`params/define.rs`) makes of it [`Params`] and its [`Default`],
//! [`PARAM_NAMES`], [`ParamsPatch`] and its serde rules,
//! [`Params::patched`], [`NUMERIC_PARAMS`] and [`CHOICE_PARAMS`]; from
//! those come validation (`params/rules.rs`), the JSON schema's
//! descriptions and bounds, docs/controller.md's envelope table
//! ([`envelope_markdown`]) and the dashboard's editor. A new parameter is
//! one row here (and, if it is not a number, a [`ChoiceValue`] type).

#[macro_use]
mod define;
mod bap_mode;
mod choice;
mod damping_mode;
mod envelope;
mod numeric;
mod patch_de;
mod rules;

pub use bap_mode::BapMode;
pub use choice::{ChoiceParam, ChoiceValue, choice_param};
pub use damping_mode::DampingMode;
pub use envelope::envelope_markdown;
pub use numeric::{FINITE_RULE, NumericParam, Sign, numeric_param};
pub use rules::{MAX_COAST_TIME_S, ParamError, ParamsParseError};

// The reasons: DESIGN §4 gives the MIGHTY's c = 0.4172 N per pressure unit
// and its ±5-unit dead-zone (≈ ±2 N); the stop ramp decelerates at 2 m/s²
// and 7.04 rad/s² (`StopRamp`); a person leads with tens of newtons through
// a ~0.6 m lever (DESIGN §7). Each range holds the paper's §V value and the
// translation experiment's ζ ∈ [0.4, 1.5] with a wide margin.
define_params! {
    /// Target translational inertia M_d (kg), the same on x and y.
    mass_xy: f64 = 13.0 => number {
        "M_d", "kg", Positive,
        min 1.0: "lighter, one 2 N sensor step (the MIGHTY's dead-zone, DESIGN §4) asks for more than the 2 m/s² of the stop ramp",
        max 200.0: "heavier, a person's 100 N accelerates it at under 0.5 m/s²: it cannot be led",
    },
    /// Target rotational inertia m_θ (kg·m²).
    inertia_theta: f64 = 1.5 => number {
        "m_θ", "kg·m²", Positive,
        min 0.1: "lighter, a 1 N·m step asks for more than the 7 rad/s² of the stop ramp",
        max 20.0: "heavier, a person's 20 N·m turns it at under 1 rad/s²",
    },
    /// Base translational damping D_1 (N·s/m), the same on x and y.
    damping_xy: f64 = 20.0 => number {
        "D_1", "N·s/m", Positive,
        min 1.0: "less, a 1 N push at ζ = 1 asks for 1 m/s: sensor noise would walk the robot; with ζ ≥ 0.01 the ZOH divisor ζ·D stays ≥ 0.01, DESIGN §3 step 5",
        max 1000.0: "more, at ζ = 1 a person needs over 100 N for 0.1 m/s",
    },
    /// Base rotational damping d_θ (N·m·s/rad).
    damping_theta: f64 = 5.0 => number {
        "d_θ", "N·m·s/rad", Positive,
        min 0.1: "less, a 0.1 N·m moment at ζ = 1 asks for 1 rad/s; with ζ ≥ 0.01 the ZOH divisor ζ·d_θ stays ≥ 0.001, DESIGN §3 step 5",
        max 200.0: "more, at ζ = 1 a person needs over 20 N·m for 0.1 rad/s",
    },
    /// Minimum damping factor ζ_low.
    zeta_low: f64 = 0.1 => number {
        "ζ_low", "", Positive,
        min 0.01: "ζ·D divides the ZOH step, DESIGN §3 step 5: below, the damping all but vanishes",
        max 10.0: "ten times the base damping D: raise D instead",
    },
    /// Maximum damping factor ζ_high.
    zeta_high: f64 = 1.0 => number {
        "ζ_high", "", Positive,
        min 0.01: "ζ·D divides the ZOH step, DESIGN §3 step 5: below, the damping all but vanishes",
        max 10.0: "ten times the base damping D: raise D instead",
    },
    /// Rate λ (1/W) of the exponential in ζ(P⁺).
    lambda: f64 = 3.0 => number {
        "λ", "1/W", Positive,
        min 0.01: "smaller, ζ falls by 1/e only at 100 W of leading power: use damping_mode \"high\"",
        max 100.0: "larger, ζ falls by 1/e at 0.01 W, within sensor noise: use damping_mode \"low\"",
    },
    /// Barrier gain k1 of the non-linear term.
    k1: f64 = 10.0 => number {
        "k1", "", Positive,
        min 0.01: "a thousandth of the paper's 10; bap = false turns the barrier off",
        max 1000.0: "a hundred times the paper's 10; with f0 ≥ 2 N, ∂W/∂f_m stays finite at the 1e-3·f0 floor, DESIGN §3 step 3",
    },
    /// Barrier gain k2 of the linear term.
    k2: f64 = 1.0 => number {
        "k2", "", Positive,
        min 0.01: "a hundredth of the paper's 1; bap = false turns the barrier off",
        max 100.0: "a hundred times the paper's 1: beyond, the barrier sits at its τ_v,max clamp as soon as it acts",
    },
    /// Region of effect f0 (N) of the barrier potential.
    f0: f64 = 20.0 => number {
        "f0", "N", Positive,
        min 2.0: "a region of effect narrower than the MIGHTY's ±2 N dead-zone cannot be sensed, DESIGN §4",
        max 450.0: "wider than the deepest allowed f_min, the barrier would act on a cup at rest",
    },
    /// Chamber distance β (m) from the cup centre along y of {B}.
    beta: f64 = 0.04 => number {
        "β", "m", Positive,
        min 0.001: "shorter, the barrier's yaw sensitivity βκ vanishes",
        max 0.2: "the chambers sit 14 mm off the cup's centre, DESIGN §4, the paper uses 40 mm: 0.2 m is off any suction cup",
    },
    /// Stiffness κ of the cup's deformable part (N/m as in the paper).
    kappa: f64 = 20.0 => number {
        "κ", "N/m", Positive,
        min 0.1: "softer, the barrier's yaw sensitivity βκ vanishes",
        max 10000.0: "stiffer than the cup's rubber lip can be",
    },
    /// Chamber force (N) below which the object detaches; negative.
    f_min: f64 = -48.0 => number {
        "f_min", "N", Negative,
        min -450.0: "the MIGHTY reads no tension below c·b ≈ −487 N at p_i = 0, DESIGN §4: a lower threshold could never be seen",
        max -5.0: "a cup at rest reads within the ±2 N dead-zone, h(0) = −ln 4: a higher threshold would flag a resting cup",
    },
    /// Clamp (N·m) on the BAP torque F_v,z.
    tau_v_max: f64 = 20.0 => number {
        "τ_v,max", "N·m", Positive,
        min 0.1: "a smaller clamp cannot turn the robot; bap = false turns the barrier off",
        max 100.0: "a person's 100 N on the 0.6 m lever is 60 N·m: a larger barrier torque would overpower any person",
    },
    /// Limit (m/s) on each of v_x, v_y.
    v_max_xy: f64 = 1.0 => number {
        "v_max", "m/s", Positive,
        min 0.01: "slower, the robot cannot be led; stop halts it",
        max 1.0: "the Go1's lateral trot limit, DESIGN §5",
    },
    /// Limit (rad/s) on the yaw rate.
    omega_max: f64 = 3.52 => number {
        "ω_max", "rad/s", Positive,
        min 0.01: "slower, the robot cannot be turned; stop halts it",
        max 4.0: "the Go1's yaw trot limit, DESIGN §5",
    },
    /// Whether the barrier torque is applied.
    bap: bool = true => choice,
    /// How ζ is chosen.
    damping_mode: DampingMode = DampingMode::Variable => choice,
    /// Which forces the barrier sees: the held sample (`paper`), the
    /// predicted f̂ (`predictive`), or f̂ with ŝ, b̂ estimated online
    /// (`adaptive`).
    bap_mode: BapMode = BapMode::Paper => choice,
    // ŝ, b̂, τ̂ default to the stiff cup (≈ 1.5 kN/rad), its yaw-rate term
    // and the simulated Go1's 0.1 s lag (DESIGN §7). Calibrate them
    // (`tandem calibrate bap`) before trusting `predictive`.
    /// ŝ (N/rad): the predictive BAP's chamber sensitivity to heading error.
    s_hat: f64 = 1500.0 => number {
        "ŝ", "N/rad", Positive,
        min 1.0: "less, the person's yaw-rate estimate (Δδ)/(ŝ·T) of the predictive BAP divides by almost nothing",
        max 100000.0: "a chamber moving 100 kN per radian would tear the seal at a 0.05° wobble",
    },
    /// b̂ (N·s/rad): the predictive BAP's chamber sensitivity to yaw-rate error.
    b_hat: f64 = 100.0 => number {
        "b̂", "N·s/rad", Positive,
        min 0.01: "less is no yaw-rate term at all (the predictor's b̂·Δω)",
        max 10000.0: "a chamber moving 10 kN per rad/s would tear the seal at 0.01 rad/s",
    },
    /// τ̂ (s): the predictive BAP's model of the robot's velocity lag.
    tau_hat: f64 = 0.1 => number {
        "τ̂", "s", Positive,
        min 0.002: "shorter than one 2 ms tick the lag model ω_ℓ += (v_z − ω_ℓ)·dt/τ̂ overshoots",
        max 2.0: "a robot that lags its command by seconds cannot be led",
    },
}

#[cfg(test)]
mod tests;

#[cfg(test)]
mod envelope_tests;

#[cfg(test)]
mod table_tests;
