//! `wlv run --live`: the run served over the Foxglove WebSocket protocol while it simulates,
//! with the MCAP's topics, schemas and messages, byte for byte (the MCAP recorder hands each
//! message it writes to the live view too).
//!
//! The scene, the terrain and the course are written once at the start of a run: a client that
//! connects later gets them when it subscribes (they are latched, as ROS says), so the 3D view
//! is complete whenever Foxglove joins. Each variant of a scenario starts a new session, so
//! Foxglove drops the previous variant's data when the next begins.

use anyhow::{anyhow, Context as _, Result};
use foxglove::websocket::{ChannelView, Client, ServerListener};
use foxglove::{
    ChannelBuilder, Context, PartialMetadata, RawChannel, Schema, WebSocketServer,
    WebSocketServerHandle,
};
use std::collections::HashMap;
use std::net::{SocketAddr, ToSocketAddrs};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// The address `--live` serves on when none is given (Foxglove's default for a WebSocket
/// connection).
pub const DEFAULT_ADDR: &str = "127.0.0.1:8765";

/// Topics whose last message every subscriber receives when it subscribes: written once.
const LATCHED: [&str; 3] = ["/scene", "/terrain", "/course"];

/// The last message of each latched channel, by channel id.
#[derive(Default)]
struct Latched(Mutex<HashMap<u64, (u64, Vec<u8>)>>);

impl Latched {
    fn lock(&self) -> std::sync::MutexGuard<'_, HashMap<u64, (u64, Vec<u8>)>> {
        // a poisoned lock only means another thread panicked holding it: the map is intact
        self.0.lock().unwrap_or_else(|p| p.into_inner())
    }
}

/// Sends a newly subscribed client the latched message of its channel.
struct Listener {
    latched: Arc<Latched>,
    channels: Arc<Mutex<HashMap<u64, Arc<RawChannel>>>>,
}

impl ServerListener for Listener {
    fn on_subscribe(&self, client: Client, channel: ChannelView) {
        let id = u64::from(channel.id());
        let Some((t, msg)) = self.latched.lock().get(&id).cloned() else {
            return;
        };
        let ch = self
            .channels
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .get(&id)
            .cloned();
        // a client without a sink would make this a broadcast: only to this one
        if let (Some(ch), Some(sink)) = (ch, client.sink_id()) {
            ch.log_with_meta_to_sink(&msg, PartialMetadata::with_log_time(t), Some(sink));
        }
    }
}

/// A Foxglove WebSocket server the runs of one `wlv run` log to.
pub struct LiveView {
    ctx: Arc<Context>,
    server: Option<WebSocketServerHandle>,
    addr: SocketAddr,
    by_topic: Mutex<HashMap<String, Arc<RawChannel>>>,
    by_id: Arc<Mutex<HashMap<u64, Arc<RawChannel>>>>,
    latched: Arc<Latched>,
}

impl LiveView {
    /// Starts serving on `addr` (`host:port`; port 0 picks a free one, see [`LiveView::addr`]).
    pub fn start(addr: &str) -> Result<Self> {
        let sock = addr
            .to_socket_addrs()
            .with_context(|| format!("--live {addr}: not an address (want host:port)"))?
            .next()
            .ok_or_else(|| anyhow!("--live {addr}: the host resolves to no address"))?;
        let ctx = Context::new();
        let latched = Arc::new(Latched::default());
        let by_id = Arc::new(Mutex::new(HashMap::new()));
        let server = WebSocketServer::new()
            .name(format!("wlv {}", env!("CARGO_PKG_VERSION")))
            .bind(sock.ip().to_string(), sock.port())
            .context(&ctx)
            .listener(Arc::new(Listener {
                latched: latched.clone(),
                channels: by_id.clone(),
            }))
            .start_blocking()
            .map_err(|e| anyhow!("--live {addr}: cannot serve: {e}"))?;
        let addr = SocketAddr::new(sock.ip(), server.port());
        Ok(Self {
            ctx,
            server: Some(server),
            addr,
            by_topic: Mutex::new(HashMap::new()),
            by_id,
            latched,
        })
    }

    /// Where it serves (the port chosen when 0 was asked for).
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// How many clients are connected.
    pub fn clients(&self) -> usize {
        self.server.as_ref().map_or(0, |s| s.client_count())
    }

    /// Waits until a client connects or `stop` is set; false if stopped.
    pub fn wait_for_client(&self, stop: &AtomicBool) -> bool {
        while self.clients() == 0 {
            if stop.load(Ordering::Relaxed) {
                return false;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        true
    }

    /// A new run begins: clients drop what they have (a new session) and the latched
    /// messages of the previous run are forgotten.
    pub fn new_session(&self, name: &str) {
        self.latched.lock().clear();
        if let Some(s) = &self.server {
            s.clear_session(Some(name.to_string()));
        }
    }

    /// Logs one message as the MCAP has it: `topic` with JSON Schema `schema_name` (`schema`),
    /// at `t_ns` simulated nanoseconds.
    pub fn log(
        &self,
        topic: &str,
        schema_name: &str,
        schema: &'static str,
        t_ns: u64,
        msg: &[u8],
    ) -> Result<()> {
        let ch = {
            let mut map = self.by_topic.lock().unwrap_or_else(|p| p.into_inner());
            match map.get(topic) {
                Some(c) => c.clone(),
                None => {
                    let c = ChannelBuilder::new(topic)
                        .message_encoding("json")
                        .schema(Schema::new(schema_name, "jsonschema", schema.as_bytes()))
                        .context(&self.ctx)
                        .build_raw()
                        .map_err(|e| anyhow!("live view: cannot add the channel {topic}: {e}"))?;
                    self.by_id
                        .lock()
                        .unwrap_or_else(|p| p.into_inner())
                        .insert(u64::from(c.id()), c.clone());
                    map.insert(topic.to_string(), c.clone());
                    c
                }
            }
        };
        if LATCHED.contains(&topic) {
            self.latched
                .lock()
                .insert(u64::from(ch.id()), (t_ns, msg.to_vec()));
        }
        ch.log_with_meta(msg, PartialMetadata::with_log_time(t_ns));
        Ok(())
    }
}

impl Drop for LiveView {
    fn drop(&mut self) {
        if let Some(s) = self.server.take() {
            s.stop().wait_blocking();
        }
    }
}
