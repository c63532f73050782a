//! `SimWorld::step` and `Controller::step`: what the control thread drives
//! on the simulator backend.

use tandem_core::admittance::{Controller, ControllerInput};
use tandem_core::params::{BapMode, Params};
use tandem_core::sim::{HandInput, PersonMode, PersonModel, Scenario, ScenarioKind, SimWorld};

use crate::allocations;

/// Every `bap_mode` (the predictor and the online estimate run
/// on the control thread) and both person models.
#[test]
fn world_and_controller_steps_do_not_allocate() {
    let modes = [BapMode::Paper, BapMode::Predictive, BapMode::Adaptive];
    for (kind, person, model, bap_mode) in [
        (
            ScenarioKind::Arc,
            PersonMode::Scripted,
            PersonModel::Arm,
            modes[0],
        ),
        (
            ScenarioKind::Arc,
            PersonMode::Scripted,
            PersonModel::DampedEnd,
            modes[1],
        ),
        (
            ScenarioKind::Arc,
            PersonMode::Scripted,
            PersonModel::DampedEnd,
            modes[2],
        ),
        (
            ScenarioKind::Translate,
            PersonMode::Scripted,
            PersonModel::Arm,
            modes[2],
        ),
        (
            ScenarioKind::Translate,
            PersonMode::External,
            PersonModel::Arm,
            modes[1],
        ),
    ] {
        let scenario = Scenario {
            person_model: model,
            person_stiffness_n_per_m: 150.0,
            person_damping_ns_per_m: 30.0,
            ..Scenario::new(kind)
        };
        let mut world = SimWorld::new(scenario, person).expect("valid");
        world.set_hand_input(Some(HandInput {
            fx_n: 10.0,
            fy_n: 1.0,
            tau_nm: 0.0,
        }));
        let params = Params {
            bap_mode,
            ..Params::default()
        };
        let mut controller = Controller::new(params).expect("valid");
        let before = allocations();
        let mut sample = world.observe();
        for _ in 0..6000 {
            let out = controller.step(&ControllerInput {
                u_h: sample.u_h,
                f: sample.f_n,
                dt_s: 0.002,
            });
            sample = world.step(out.v, 0.002);
        }
        world.reset();
        assert_eq!(
            allocations(),
            before,
            "{kind:?} {person:?} {model:?} {bap_mode:?}"
        );
    }
}
