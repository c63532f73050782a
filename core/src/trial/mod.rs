//! A live trial, from the stream to the file and back: cutting the stream
//! into trials and their events (`recording`), the trial's log CSV with
//! what each tick saw (`log`, `log_records`), its `NAME.trial.json`
//! (`record`: labels, the start state, every applied command), its exact
//! replay and the open-loop what-if (`replay`), and the simulator's
//! closed-loop what-if (`closed_loop`); docs/trials.md.

pub mod closed_loop;
pub mod log;
pub mod log_records;
pub mod record;
pub mod recording;
pub mod replay;
