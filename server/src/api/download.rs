//! Streamed downloads: a recording file or a regenerated run log
//! is produced on a blocking thread into 64 KiB chunks that travel through
//! a channel of four to the response body, so a download holds at most
//! ~320 KiB however large the file — a 3600 s run's CSV (~0.7 GB) used to
//! be built whole in memory, 1 GB RSS per request. The channel is the
//! backpressure: the producer waits while the client reads slowly, and
//! stops (`BrokenPipe`) once the client has gone and the body is dropped.
//! A cap on downloads at once bounds the blocking threads and the CPU that
//! log regeneration takes; beyond it the answer is 503.

use std::io::{self, Write};
use std::sync::Arc;

use axum::body::{Body, Bytes};
use tokio::sync::{OwnedSemaphorePermit, Semaphore, mpsc};

use super::error::ApiError;

/// Bytes per chunk sent to the body.
pub const CHUNK_BYTES: usize = 64 * 1024;
/// Chunks in flight between the producer and the body.
const CHUNKS_IN_FLIGHT: usize = 4;
/// Downloads served at once (each holds a blocking thread).
pub const MAX_DOWNLOADS: usize = 4;

type Chunk = Result<Bytes, io::Error>;

/// A writer that sends full chunks to the body; `BrokenPipe` once the
/// client has gone.
#[derive(Debug)]
pub struct ChunkWriter {
    buf: Vec<u8>,
    tx: mpsc::Sender<Chunk>,
}

impl ChunkWriter {
    fn send_buffered(&mut self) -> io::Result<()> {
        if self.buf.is_empty() {
            return Ok(());
        }
        let chunk = std::mem::replace(&mut self.buf, Vec::with_capacity(CHUNK_BYTES));
        self.tx
            .blocking_send(Ok(Bytes::from(chunk)))
            .map_err(|_| io::ErrorKind::BrokenPipe.into())
    }
}

impl Write for ChunkWriter {
    fn write(&mut self, data: &[u8]) -> io::Result<usize> {
        if self.tx.is_closed() {
            return Err(io::ErrorKind::BrokenPipe.into());
        }
        let room = CHUNK_BYTES - self.buf.len();
        let n = data.len().min(room);
        self.buf.extend_from_slice(&data[..n]);
        if self.buf.len() >= CHUNK_BYTES {
            self.send_buffered()?;
        }
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.send_buffered()
    }
}

/// A permit for one download, or 503 when [`MAX_DOWNLOADS`] are running.
///
/// # Errors
/// [`ApiError::Unavailable`].
pub fn permit(downloads: &Arc<Semaphore>) -> Result<OwnedSemaphorePermit, ApiError> {
    Arc::clone(downloads)
        .try_acquire_owned()
        .map_err(|_| ApiError::Unavailable {
            message: "too many downloads at once: try again",
        })
}

/// A body that `produce` writes on a blocking thread (holding `permit`
/// until it returns). An error of `produce` other than the client's going
/// aborts the body, so the client sees a broken transfer, never a short
/// file that looks whole.
pub fn blocking_body<F>(permit: OwnedSemaphorePermit, produce: F) -> Body
where
    F: FnOnce(&mut ChunkWriter) -> io::Result<()> + Send + 'static,
{
    let (tx, rx) = mpsc::channel::<Chunk>(CHUNKS_IN_FLIGHT);
    tokio::task::spawn_blocking(move || {
        let _permit = permit;
        let mut out = ChunkWriter {
            buf: Vec::with_capacity(CHUNK_BYTES),
            tx,
        };
        let done = produce(&mut out).and_then(|()| out.flush());
        if let Err(e) = done
            && e.kind() != io::ErrorKind::BrokenPipe
        {
            tracing::warn!("download aborted: {e}");
            let _ = out.tx.blocking_send(Err(e));
        }
    });
    let chunks = futures_util::stream::unfold(rx, |mut rx| async move {
        rx.recv().await.map(|chunk| (chunk, rx))
    });
    Body::from_stream(chunks)
}

#[cfg(test)]
mod tests {
    use super::*;
    use http_body_util::BodyExt;

    async fn collect(body: Body) -> Result<Vec<u8>, axum::Error> {
        body.collect().await.map(|c| c.to_bytes().to_vec())
    }

    /// A permit once the last producer has returned its own.
    async fn next_permit(downloads: &Arc<Semaphore>) -> OwnedSemaphorePermit {
        for _ in 0..500 {
            if let Ok(p) = permit(downloads) {
                return p;
            }
            tokio::time::sleep(std::time::Duration::from_millis(10)).await;
        }
        panic!("permit never returned");
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn a_large_body_arrives_whole_and_in_order() {
        let downloads = Arc::new(Semaphore::new(1));
        let p = permit(&downloads).expect("free");
        let body = blocking_body(p, |out| {
            for k in 0u32..200_000 {
                writeln!(out, "{k}")?;
            }
            Ok(())
        });
        assert!(permit(&downloads).is_err(), "the permit is held");
        let bytes = collect(body).await.expect("whole");
        let text = String::from_utf8(bytes).expect("utf8");
        assert!(
            text.lines()
                .map(|l| l.parse::<u32>().expect("n"))
                .eq(0..200_000)
        );
        // The producer drops its permit when it returns.
        drop(next_permit(&downloads).await);
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn a_dropped_body_stops_the_producer_and_an_error_aborts_the_body() {
        let downloads = Arc::new(Semaphore::new(1));
        let (seen_tx, seen_rx) = std::sync::mpsc::sync_channel(1);
        let body = blocking_body(permit(&downloads).expect("free"), move |out| {
            let r = (0..).try_for_each(|_| out.write_all(&[b'x'; 1000]));
            let _ = seen_tx.send(r.map_err(|e| e.kind()));
            Ok(())
        });
        drop(body);
        let stopped = tokio::task::spawn_blocking(move || {
            seen_rx.recv_timeout(std::time::Duration::from_secs(5))
        });
        let kind = stopped.await.expect("task").expect("producer ended");
        assert_eq!(kind, Err(io::ErrorKind::BrokenPipe));

        let body = blocking_body(next_permit(&downloads).await, |out| {
            out.write_all(b"partial")?;
            Err(io::Error::other("disk gone"))
        });
        assert!(collect(body).await.is_err(), "a failed producer aborts");
    }
}
