//! The parameter set the loop has applied, as it publishes it (DESIGN §8
//! "one owner per state"): the control thread is the only owner of the
//! parameters in force; it pushes each set it swaps in, with the sequence
//! number of the command that carried it, into a small lock-free ring the
//! telemetry pump drains. The pump hands it to the recorder (in the loop's
//! order, between the records before and after it) and to the status
//! board, which `GET /api/params`, `GET /api/state`, the PATCH
//! acknowledgement and the WebSocket hello read.

use tandem_core::params::Params;

/// One applied set.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AppliedParams {
    /// The sequence number of the command that carried it (0: the set the
    /// loop started with). Telemetry records carry it as `params_seq`.
    pub seq: u64,
    /// The set.
    pub params: Params,
}

/// Applied commands that fit between two pump flushes: every parameter set
/// and every accepted request with the tick it preceded
/// ([`tandem_core::trial::record::TimedCommand`]; the recorder's trial file
/// lists them). PATCHes are serialised and each waits for its
/// acknowledgement; requests too, per client; 64 is far beyond a flush.
pub const APPLIED_RING: usize = 64;
