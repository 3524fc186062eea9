//! One RTDE client's session: its connection, negotiated recipes, reader thread, and the
//! answers to its setup requests.

use std::net::TcpStream;
use std::sync::mpsc::{self, Receiver};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crate::link::{Link, Received};
use crate::{Direction, FieldType, Package, Recipe, RtdeError, SetupReply};

/// How often a session's reader thread wakes without data (it ends when the socket closes).
const READER_WAKE: Duration = Duration::from_millis(50);

/// The channel of packages (or the error that ended the stream) from a session's reader.
pub(crate) type Incoming = Receiver<Result<Package, RtdeError>>;

/// One RTDE client's connection and what it negotiated.
pub(crate) struct Session {
    /// The connection, for writing.
    pub(crate) link: Link,
    /// Packages from the session's reader thread.
    pub(crate) incoming: Incoming,
    pub(crate) outputs: Option<Recipe>,
    pub(crate) inputs: Option<Recipe>,
    pub(crate) publish_every: u64,
    pub(crate) streaming: bool,
    pub(crate) next_id: u8,
}

/// Reads the client's packages in a thread of their own: waiting on a channel is precise to
/// tens of microseconds, where socket read timeouts round up to scheduler ticks (4 ms and
/// more), too coarse to pace a 500 Hz cycle.
pub(crate) fn spawn_reader(stream: &TcpStream) -> Result<(Incoming, JoinHandle<()>), RtdeError> {
    let clone = stream
        .try_clone()
        .map_err(|e| RtdeError::io("session reader", &e))?;
    let (tx, rx) = mpsc::channel();
    let handle = std::thread::Builder::new()
        .name("vc-session".to_owned())
        .spawn(move || {
            let mut link = Link::new(clone, Direction::ToController);
            loop {
                match link.recv_until(Instant::now() + READER_WAKE) {
                    Ok(Received::Idle) => {}
                    Ok(Received::Package(p)) => {
                        if tx.send(Ok(p)).is_err() {
                            return;
                        }
                    }
                    Err(e) => {
                        let _ = tx.send(Err(e));
                        return;
                    }
                }
            }
        })
        .map_err(|e| RtdeError::io("session reader", &e))?;
    Ok((rx, handle))
}

/// The reply to a setup request and the recipe it creates (none when any name is unknown).
pub(crate) fn setup(
    names: &[String],
    lookup: fn(&str) -> Option<crate::DataType>,
    s: &mut Session,
    allowed: bool,
    unknown: &[String],
) -> (SetupReply, Option<Recipe>) {
    let types: Vec<FieldType> = names
        .iter()
        .map(|n| {
            lookup(n)
                .filter(|_| !unknown.contains(n))
                .map_or(FieldType::NotFound, FieldType::Known)
        })
        .collect();
    let fields: Option<Vec<_>> = names
        .iter()
        .zip(&types)
        .map(|(n, t)| match t {
            FieldType::Known(t) => Some((n.clone(), *t)),
            _ => None,
        })
        .collect();
    match fields.filter(|f| allowed && !f.is_empty()) {
        Some(fields) => {
            let id = s.next_id;
            s.next_id = s.next_id.checked_add(1).unwrap_or(1);
            (
                SetupReply {
                    recipe_id: id,
                    types,
                },
                Some(Recipe { id, fields }),
            )
        }
        None => (
            SetupReply {
                recipe_id: 0,
                types,
            },
            None,
        ),
    }
}
