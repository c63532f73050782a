//! `GET|PATCH /api/params`: the reply is the whole parameter set, the
//! PATCH body any subset of its keys (DESIGN §6). Both are the core's own
//! types, whose table drives validation and the dashboard's editor.

pub use crate::params::{DampingMode, Params, ParamsPatch};

/// The reply of `GET /api/params` and of an applied `PATCH`.
pub type ParamsReply = Params;

/// The body of `PATCH /api/params`: all of it applies or none.
pub type ParamsRequest = ParamsPatch;
