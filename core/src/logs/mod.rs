//! The log CSV of DESIGN §6 and what reads it: the format itself
//! (`format`: the writer, the tolerant reader, the streaming column
//! reader), the authors' column projection (`columns`), and the offline
//! replay of a log through the controller (`replay`).

pub mod columns;
pub mod format;
pub mod replay;
