//! Live view: the recorded channels (`/contact/state`, `/contact/events`,
//! `/contact/diagnostics`, the same JSON and JSON Schemas as the MCAP file) streamed to
//! Foxglove over its WebSocket protocol with the `foxglove` crate. The server binds to
//! 127.0.0.1:8765 unless told otherwise; connect the Foxglove app to `ws://127.0.0.1:8765`.
//!
//! It is fed through a recorder [`Tap`], so it runs on the recorder's writer thread, at the
//! writer's pace, never on the control thread: a slow client cannot delay a tick.

use crate::recorder::schema;
use crate::recorder::Tap;
use foxglove::WebSocketServerHandle;
use foxglove::{ChannelBuilder, Context, PartialMetadata, RawChannel, Schema, WebSocketServer};
use std::fmt;
use std::sync::Arc;

/// The default port, Foxglove's.
pub const DEFAULT_PORT: u16 = 8765;

/// The live-view server could not start.
#[derive(Debug)]
pub struct LiveError(String);

impl fmt::Display for LiveError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "cannot start the Foxglove live view: {}", self.0)
    }
}

impl std::error::Error for LiveError {}

/// A running live-view server; stops on drop.
pub struct LiveView {
    handle: Option<WebSocketServerHandle>,
    // The server holds its context weakly: the view keeps it alive, or nothing is advertised.
    _context: Arc<Context>,
    channels: Arc<Vec<Arc<RawChannel>>>,
    port: u16,
}

impl fmt::Debug for LiveView {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("LiveView")
            .field("port", &self.port)
            .finish()
    }
}

impl LiveView {
    /// Serve on 127.0.0.1 at `port` (0: any free port; see [`LiveView::port`]).
    pub fn start(port: u16) -> Result<Self, LiveError> {
        Self::start_on("127.0.0.1", port)
    }

    /// Serve on `host` (an address to bind, e.g. `0.0.0.0` to allow other machines) at `port`.
    /// A port another process holds is refused, naming the address.
    pub fn start_on(host: &str, port: u16) -> Result<Self, LiveError> {
        let err = |e: foxglove::FoxgloveError| LiveError(e.to_string());
        // A context of its own: two live views in one process do not mix their channels.
        let ctx = Context::new();
        let state = schema::state_schema();
        let defs: [(&str, &str, String); 3] = [
            (schema::STATE_TOPIC, "contact_rs.State", state),
            (
                schema::EVENTS_TOPIC,
                "contact_rs.ModeEvent",
                schema::events_schema().to_string(),
            ),
            (
                schema::DIAGNOSTICS_TOPIC,
                "contact_rs.Diagnostics",
                schema::diagnostics_schema().to_string(),
            ),
        ];
        let mut channels = Vec::with_capacity(3);
        for (topic, name, text) in defs {
            let ch = ChannelBuilder::new(topic)
                .context(&ctx)
                .message_encoding("json")
                .schema(Schema::new(name, "jsonschema", text.into_bytes()))
                .build_raw()
                .map_err(err)?;
            channels.push(ch);
        }
        let handle = WebSocketServer::new()
            .name("contact-rs")
            .context(&ctx)
            .bind(host, port)
            .start_blocking()
            .map_err(|e| match e {
                foxglove::FoxgloveError::Bind(io) if io.kind() == std::io::ErrorKind::AddrInUse => {
                    LiveError(format!(
                        "{host}:{port} is in use by another process ({io}); choose another port"
                    ))
                }
                other => LiveError(format!("{host}:{port}: {other}")),
            })?;
        let port = handle.port();
        Ok(Self {
            handle: Some(handle),
            _context: ctx,
            channels: Arc::new(channels),
            port,
        })
    }

    /// The port served.
    pub fn port(&self) -> u16 {
        self.port
    }

    /// The recorder tap that feeds this view (give it to [`crate::RecorderOptions::tap`]).
    pub fn tap(&self) -> Tap {
        let channels = Arc::clone(&self.channels);
        Box::new(move |topic, data, log_time| {
            if let Some(ch) = channels.iter().find(|c| c.topic() == topic) {
                ch.log_with_meta(
                    data,
                    PartialMetadata {
                        log_time: Some(log_time),
                    },
                );
            }
        })
    }
}

impl Drop for LiveView {
    fn drop(&mut self) {
        if let Some(h) = self.handle.take() {
            h.stop().wait_blocking();
        }
    }
}
