//! The live viewer's connection, kept apart from the run. A viewer that accepts the connection
//! and then stops reading (a stalled or suspended viewer, a silent listener) makes the SDK's
//! sends and its stream's drop block without bound. So the viewer's stream lives on a thread of
//! its own, fed through a bounded queue that the run never waits on: when the queue is full the
//! live view loses chunks (the file does not), and closing waits a bounded time and then leaves
//! the thread behind rather than the run.

use re_sdk::RecordingStream;
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, TrySendError, sync_channel};
use std::time::Duration;

/// Chunks queued for the viewer at most: about 40 MB of 4096-row signal chunks.
const QUEUE: usize = 32;

/// What the viewer's thread does next with its stream.
type Job = Box<dyn FnOnce(&RecordingStream) + Send>;

/// Checks that something listens at the viewer address `url` (`rerun+http://HOST:PORT/...`):
/// the SDK would otherwise buffer, then block logging, for a viewer that is not there.
pub(super) fn probe(url: &str) -> Result<(), String> {
    use std::net::ToSocketAddrs;
    let rest = url.split_once("://").map_or(url, |(_, r)| r);
    let host_port = rest.split('/').next().unwrap_or(rest);
    let addrs: Vec<_> =
        host_port.to_socket_addrs().map_err(|e| format!("not a host:port address ({e})"))?.collect();
    for a in &addrs {
        if std::net::TcpStream::connect_timeout(a, Duration::from_secs(1)).is_ok() {
            return Ok(());
        }
    }
    Err("no Rerun viewer is listening there (start one with `rerun`)".to_string())
}

/// A viewer's stream on its own thread.
pub(super) struct ViewerLink {
    url: String,
    jobs: Option<SyncSender<Job>>,
    /// The thread's answer once it has flushed and closed the stream: `Err` with the SDK's
    /// message when the flush failed.
    closed: Receiver<Result<(), String>>,
    /// Chunks the queue had no room for.
    dropped: u64,
}

impl ViewerLink {
    /// Hands `rec`, streaming to `url`, to a thread of its own.
    pub(super) fn spawn(url: String, rec: RecordingStream, flush_timeout: Duration) -> std::io::Result<Self> {
        let (jobs, queue) = sync_channel::<Job>(QUEUE);
        let (done, closed) = sync_channel(1);
        std::thread::Builder::new().name("rerun-viewer".into()).spawn(move || {
            for job in queue {
                job(&rec);
            }
            let flushed = rec.flush_with_timeout(flush_timeout).map_err(|e| e.to_string());
            drop(rec);
            let _ = done.send(flushed);
        })?;
        Ok(Self { url, jobs: Some(jobs), closed, dropped: 0 })
    }

    /// Queues `job` for the stream, or drops it when the viewer is not keeping up.
    pub(super) fn send(&mut self, job: impl FnOnce(&RecordingStream) + Send + 'static) {
        let Some(jobs) = &self.jobs else { return };
        match jobs.try_send(Box::new(job)) {
            Ok(()) => {}
            Err(TrySendError::Full(_)) => self.dropped += 1,
            // The thread is gone (it cannot end early, but a panic in the SDK could end it).
            Err(TrySendError::Disconnected(_)) => self.dropped += 1,
        }
    }

    /// Closes the stream, waiting at most `wait` for the thread to flush and close it; says why
    /// the viewer did not get all the data, if it did not.
    pub(super) fn close(mut self, wait: Duration) -> Option<String> {
        drop(self.jobs.take());
        let mut why = Vec::new();
        if self.dropped > 0 {
            why.push(format!("{} chunks were not sent to it, as it was not keeping up", self.dropped));
        }
        match self.closed.recv_timeout(wait) {
            Ok(Ok(())) => {}
            Ok(Err(e)) => why.push(e),
            Err(RecvTimeoutError::Timeout) => {
                why.push(format!("it was still not done after {:.0} s and was left", wait.as_secs_f64()))
            }
            Err(RecvTimeoutError::Disconnected) => why.push("the connection failed".to_string()),
        }
        (!why.is_empty())
            .then(|| format!("the viewer at {} did not take all data: {}", self.url, why.join("; ")))
    }
}
