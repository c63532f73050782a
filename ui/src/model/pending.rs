//! Mode switches sent and not yet confirmed: the BAP toggle, the BAP mode
//! and the damping mode show what was asked (the toggle with a spinner)
//! until the server's parameters say so, or the patch is refused.

use tandem_core::params::{BapMode, DampingMode, Params};

/// What was asked of each switch, while it is on its way.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PendingModes {
    /// BAP value requested and not yet confirmed.
    pub bap: Option<bool>,
    /// Damping mode requested and not yet confirmed.
    pub damping: Option<DampingMode>,
    /// A BAP mode sent and not yet confirmed by the server.
    pub bap_mode: Option<BapMode>,
}

impl PendingModes {
    /// The server's parameters `p`: what they confirm is no longer pending.
    pub fn confirmed(&mut self, p: &Params) {
        if self.bap == Some(p.bap) {
            self.bap = None;
        }
        if self.damping == Some(p.damping_mode) {
            self.damping = None;
        }
        if self.bap_mode == Some(p.bap_mode) {
            self.bap_mode = None;
        }
    }

    /// A patch was refused: nothing asked is on its way any more.
    pub fn refused(&mut self) {
        *self = Self::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_switch_is_pending_until_the_parameters_say_so() {
        let mut p = PendingModes {
            bap: Some(false),
            damping: Some(DampingMode::Low),
            bap_mode: None,
        };
        let params = Params {
            bap: true,
            damping_mode: DampingMode::Low,
            ..Params::default()
        };
        p.confirmed(&params);
        assert_eq!((p.bap, p.damping), (Some(false), None), "BAP not yet off");
        p.refused();
        assert_eq!(p, PendingModes::default());
    }
}
