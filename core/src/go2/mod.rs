//! The Unitree Go2 on DDS (Unitree SDK2): the sport service's messages
//! ([`wire`]), its verbs, modes and limits ([`sport`]), and the stand-in
//! robot behind `tandem fake-go2` ([`fake_robot`]). Pure: the DDS
//! transport lives in the server.

pub mod fake_robot;
pub mod sport;
pub mod wire;

/// Why a Go2 message was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Go2Error {
    /// An api's JSON parameter broke its rule.
    #[error("{api}: bad parameter: {rule}")]
    BadParameter {
        /// The api's SDK name.
        api: &'static str,
        /// What was wrong.
        rule: String,
    },
}
