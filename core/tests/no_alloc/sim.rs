//! `SimWorld::step` and `Controller::step`: what the control thread drives
//! on the simulator backend.

use tandem_core::admittance::{Controller, ControllerInput};
use tandem_core::params::Params;
use tandem_core::sim::{HandInput, PersonMode, Scenario, ScenarioKind, SimWorld};

use crate::allocations;

#[test]
fn world_and_controller_steps_do_not_allocate() {
    for (kind, person) in [
        (ScenarioKind::Arc, PersonMode::Scripted),
        (ScenarioKind::Translate, PersonMode::Scripted),
        (ScenarioKind::Translate, PersonMode::External),
    ] {
        let mut world = SimWorld::new(Scenario::new(kind), person).expect("valid");
        world.set_hand_input(Some(HandInput {
            fx_n: 10.0,
            fy_n: 1.0,
            tau_nm: 0.0,
        }));
        let mut controller = Controller::new(Params::default()).expect("valid");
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
        assert_eq!(allocations(), before, "{kind:?} {person:?}");
    }
}
