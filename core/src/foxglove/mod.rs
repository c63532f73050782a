//! Foxglove's side of the recordings and the live port: the channels,
//! defined once for the MCAP files and the Foxglove port (`channels`:
//! signal messages, Foxglove's well-known types, the 3D scene), and the
//! Foxglove WebSocket protocol's messages and frames (`ws`).

pub mod channels;
pub mod ws;
