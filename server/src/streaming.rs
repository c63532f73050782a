//! The streaming runtime: the async workers that feed every long-lived
//! stream (the dashboards' telemetry sockets, the Foxglove sessions'
//! fan-out), apart from the runtime that accepts connections and answers
//! requests.
//!
//! Why two runtimes (DESIGN §8: the e-stop must always get in): with a
//! few hundred full-rate readers, every worker of one shared runtime is
//! busy serialising and sending frames, and a task that reads an e-stop
//! waits in the same run queue behind hundreds of stream tasks — measured
//! at 532 ms p99 on two cores. Here the streams have workers of their
//! own, at a lower CPU priority (nice [`STREAMING_NICE`]), so the request
//! runtime's workers, which are idle between requests, are scheduled as
//! soon as a request arrives, whatever the streams cost. The streams'
//! sockets stay registered with the request runtime's reactor (readiness
//! is cheap); only their work runs here.

use std::future::Future;

use tokio::runtime::{Handle, Runtime};
use tokio::task::JoinHandle;

/// Worker threads of the streaming runtime.
pub const STREAMING_WORKERS: usize = 2;

/// The streaming workers' nice value: under contention a request worker
/// (nice 0, weight 1024) gets about nine times the CPU of a streaming
/// worker (weight 110). Raising one's own nice needs no privilege.
pub const STREAMING_NICE: i32 = 10;

/// `thread_priority`'s cross-platform value that maps to nice
/// [`STREAMING_NICE`] under SCHED_OTHER (its scale: 99 is nice −20, 0 is
/// nice 19).
const STREAMING_PRIORITY: u8 = 22;

/// The runtime, shut down (without waiting) when the last holder drops
/// it, so it may be dropped inside the other runtime.
#[derive(Debug)]
pub struct StreamingRuntime {
    runtime: Option<Runtime>,
    handle: Handle,
}

impl StreamingRuntime {
    /// Starts the workers (`tandem-stream`).
    ///
    /// # Errors
    /// The OS refused the threads.
    pub fn start() -> std::io::Result<Self> {
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(STREAMING_WORKERS)
            .thread_name("tandem-stream")
            .on_thread_start(|| {
                if let Err(e) = lower_current_thread_priority() {
                    tracing::debug!("streaming worker keeps nice 0: {e}");
                }
            })
            .enable_all()
            .build()?;
        let handle = runtime.handle().clone();
        Ok(Self {
            runtime: Some(runtime),
            handle,
        })
    }

    /// Runs `future` on the streaming workers.
    pub fn spawn<F>(&self, future: F) -> JoinHandle<F::Output>
    where
        F: Future + Send + 'static,
        F::Output: Send + 'static,
    {
        self.handle.spawn(future)
    }
}

impl Drop for StreamingRuntime {
    fn drop(&mut self) {
        if let Some(rt) = self.runtime.take() {
            rt.shutdown_background();
        }
    }
}

/// Puts the calling thread at nice [`STREAMING_NICE`] (SCHED_OTHER).
///
/// # Errors
/// Why the OS refused.
pub fn lower_current_thread_priority() -> Result<(), String> {
    use thread_priority::{
        NormalThreadSchedulePolicy, ThreadPriority, ThreadPriorityValue, ThreadSchedulePolicy,
        set_thread_priority_and_policy, thread_native_id,
    };
    let value = ThreadPriorityValue::try_from(STREAMING_PRIORITY).map_err(|e| e.to_string())?;
    set_thread_priority_and_policy(
        thread_native_id(),
        ThreadPriority::Crossplatform(value),
        ThreadSchedulePolicy::Normal(NormalThreadSchedulePolicy::Other),
    )
    .map_err(|e| format!("nice {STREAMING_NICE} refused: {e:?}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// This thread's nice value, from the kernel's own account.
    fn nice_of_current_thread() -> i32 {
        let stat = std::fs::read_to_string("/proc/thread-self/stat").expect("stat");
        // Fields after the command's closing parenthesis; nice is the 19th
        // field of the line, the 17th after it.
        let rest = &stat[stat.rfind(')').expect("comm") + 2..];
        rest.split(' ')
            .nth(16)
            .expect("nice")
            .parse()
            .expect("number")
    }

    #[test]
    fn streaming_workers_run_at_the_lower_priority() {
        let before = nice_of_current_thread();
        let rt = StreamingRuntime::start().expect("runtime");
        let worker = rt.spawn(async {
            (
                nice_of_current_thread(),
                std::thread::current().name().map(str::to_owned),
            )
        });
        let (nice, name) = rt.handle.block_on(worker).expect("join");
        assert!(nice >= STREAMING_NICE, "nice {nice}");
        assert_eq!(name.as_deref(), Some("tandem-stream"));
        // The caller's own priority is untouched.
        assert_eq!(nice_of_current_thread(), before);
    }

    #[tokio::test]
    async fn dropping_it_inside_another_runtime_does_not_panic() {
        let rt = StreamingRuntime::start().expect("runtime");
        let answer = rt.spawn(async { 41 + 1 }).await.expect("join");
        assert_eq!(answer, 42);
        drop(rt);
    }
}
