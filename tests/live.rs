//! `wlv run --live`: a Foxglove WebSocket client connected to a short live run receives the
//! MCAP's topics, each message byte for byte as the MCAP has it at the same log time, and the
//! scene that was written before it subscribed.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::{HashMap, HashSet};
use std::io::{BufRead, BufReader};
use std::net::TcpStream;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use tungstenite::client::IntoClientRequest;
use tungstenite::Message;

/// What the client received: topic, log time, payload.
type Received = Vec<(String, u64, Vec<u8>)>;

/// Connects to `addr`, subscribes to every channel advertised and collects messages until
/// the server closes the connection or `deadline`.
fn listen(addr: &str, deadline: Instant) -> Received {
    let stream = TcpStream::connect(addr).expect("connect to the live view");
    stream
        .set_read_timeout(Some(Duration::from_millis(500)))
        .unwrap();
    let mut request = format!("ws://{addr}").into_client_request().unwrap();
    request
        .headers_mut()
        .insert("Sec-WebSocket-Protocol", "foxglove.sdk.v1".parse().unwrap());
    let (mut ws, response) = tungstenite::client(request, stream).expect("WebSocket handshake");
    assert_eq!(
        response.headers()["Sec-WebSocket-Protocol"],
        "foxglove.sdk.v1"
    );
    let mut topics: HashMap<u32, String> = HashMap::new();
    let mut sub_of: HashMap<u64, u32> = HashMap::new();
    let mut resubscribed = 0;
    let mut next_id = 1u32;
    let mut got = Vec::new();
    while Instant::now() < deadline {
        let msg = match ws.read() {
            Ok(m) => m,
            Err(tungstenite::Error::Io(e))
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) =>
            {
                continue
            }
            Err(_) => break, // the run ended and the server went away
        };
        match msg {
            Message::Text(t) => {
                let v: serde_json::Value = serde_json::from_str(&t).unwrap();
                if v["op"] == "advertise" {
                    let mut subs = Vec::new();
                    for ch in v["channels"].as_array().unwrap() {
                        topics.insert(next_id, ch["topic"].as_str().unwrap().to_string());
                        assert_eq!(ch["encoding"], "json", "{ch}");
                        assert_eq!(ch["schemaEncoding"], "jsonschema", "{ch}");
                        let channel = ch["id"].as_u64().unwrap();
                        sub_of.insert(channel, next_id);
                        subs.push(serde_json::json!({"id": next_id, "channelId": channel}));
                        next_id += 1;
                    }
                    let sub = serde_json::json!({"op": "subscribe", "subscriptions": subs});
                    ws.send(Message::Text(sub.to_string().into())).unwrap();
                }
                // The SDK (foxglove 0.30.3, `ConnectedClient::advertise_channels`) queues a
                // channel's advertisement before it records the channel as advertised: a
                // subscription that overtakes the record is refused with this status (seen in
                // CI twice: every topic came but /tf, then but /scene). A client subscribes
                // again, as the advertisement stands.
                let refused = v["op"] == "status"
                    && v["message"]
                        .as_str()
                        .is_some_and(|m| m.starts_with("Unknown channel ID: "));
                if v["op"] == "status" && !refused {
                    eprintln!("live view status: {t}");
                }
                if refused {
                    let m = v["message"].as_str().unwrap();
                    let channel: u64 = m["Unknown channel ID: ".len()..].trim().parse().unwrap();
                    let id = sub_of[&channel];
                    resubscribed += 1;
                    std::thread::sleep(Duration::from_millis(10));
                    let sub = serde_json::json!({"op": "subscribe",
                        "subscriptions": [{"id": id, "channelId": channel}]});
                    ws.send(Message::Text(sub.to_string().into())).unwrap();
                }
            }
            Message::Binary(b) if b.first() == Some(&1) && b.len() >= 13 => {
                let sub = u32::from_le_bytes(b[1..5].try_into().unwrap());
                let t = u64::from_le_bytes(b[5..13].try_into().unwrap());
                let topic = topics
                    .get(&sub)
                    .expect("a message of a subscription")
                    .clone();
                got.push((topic, t, b[13..].to_vec()));
            }
            Message::Close(_) => break,
            _ => {}
        }
    }
    if resubscribed > 0 {
        eprintln!("{resubscribed} subscription(s) refused as unknown, then made again");
    }
    got
}

/// One live run of 3 s at real time with a client connected: what it received, and the run's
/// output directory.
fn live_run() -> (Received, tempfile::TempDir) {
    let out = tempfile::tempdir().unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_wlv"))
        .args(["run", "step-test", "--variant", "attitude", "--quiet"])
        .args([
            "--set",
            "duration_s=3",
            "--set",
            "metrics.from_s=0",
            "--live=127.0.0.1:0",
            "--real-time",
        ])
        .arg("--out")
        .arg(out.path())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let mut line = String::new();
    let addr = loop {
        line.clear();
        assert!(
            stderr.read_line(&mut line).unwrap() > 0,
            "wlv ended without serving"
        );
        if let Some(rest) = line.trim().strip_prefix("live: serving on ws://") {
            break rest.split_whitespace().next().unwrap().to_string();
        }
    };
    let got = listen(&addr, Instant::now() + Duration::from_secs(60));
    let status = child.wait().unwrap();
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut stderr, &mut rest).unwrap();
    assert!(status.success(), "wlv run --live failed: {rest}");
    (got, out)
}

#[test]
fn a_client_of_a_live_run_gets_the_mcap_messages() {
    let (got, out) = live_run();

    let topics: HashSet<&str> = got.iter().map(|(t, _, _)| t.as_str()).collect();
    for t in [
        "/tf",
        "/attitude",
        "/joints",
        "/scene",
        "/terrain",
        "/events",
    ] {
        assert!(topics.contains(t), "no {t} received; got {topics:?}");
    }
    // real-time pacing: 3 s at 100 Hz, most of which the client saw
    let tf = got.iter().filter(|(t, _, _)| t == "/tf").count();
    assert!(tf > 150, "only {tf} /tf messages of about 300");

    // every message as the MCAP has it: same topic, same log time, same bytes
    let bytes = std::fs::read(out.path().join("attitude.mcap")).unwrap();
    let mut logged: HashMap<(String, u64), Vec<Vec<u8>>> = HashMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        logged
            .entry((m.channel.topic.clone(), m.log_time))
            .or_default()
            .push(m.data.into_owned());
    }
    let logged_topics: HashSet<&str> = logged.keys().map(|(t, _)| t.as_str()).collect();
    assert_eq!(topics, logged_topics, "live and MCAP topics differ");
    for (topic, t, data) in &got {
        let same = logged
            .get(&(topic.clone(), *t))
            .is_some_and(|v| v.contains(data));
        assert!(same, "{topic} at {t} ns is not in the MCAP as sent live");
    }
}
