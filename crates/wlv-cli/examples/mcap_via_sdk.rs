//! What moving wlv's MCAP recorder to the Foxglove SDK would change, measured on a real log: the
//! `/tf` messages of LOG (wlv writes them as JSON against Foxglove's JSON schema) are written
//! again twice, once as wlv writes them (JSON, the `mcap` crate, zstd chunks) and once through
//! the Foxglove SDK (`foxglove::McapWriter`, protobuf `foxglove.FrameTransforms`, the same
//! chunking and compression), and the sizes and the time to write are printed.
//!
//! ```sh
//! cargo run --release -p wlv-cli -- run terrain-2 --variant attitude --out out/sdk
//! cargo run --release -p wlv-cli --example mcap_via_sdk -- out/sdk/attitude.mcap
//! ```

use anyhow::{anyhow, bail, Context as _, Result};
use foxglove::messages::{FrameTransform, FrameTransforms, Quaternion, Timestamp, Vector3};
use foxglove::{ChannelBuilder, Context, McapWriter};
use mcap::{Compression, WriteOptions};
use serde_json::Value;
use std::collections::BTreeMap;
use std::io::BufWriter;
use std::time::Instant;

fn options() -> WriteOptions {
    // as wlv's recorder writes its logs
    WriteOptions::new()
        .compression(Some(Compression::Zstd))
        .chunk_size(Some(WriteOptions::DEFAULT_CHUNK_SIZE))
}

fn num(v: &Value, path: &[&str]) -> Result<f64> {
    let mut v = v;
    for k in path {
        v = v
            .get(k)
            .ok_or_else(|| anyhow!("no field {}", path.join(".")))?;
    }
    v.as_f64()
        .ok_or_else(|| anyhow!("{} is not a number", path.join(".")))
}

fn text(v: &Value, key: &str) -> Result<String> {
    Ok(v.get(key)
        .and_then(Value::as_str)
        .ok_or_else(|| anyhow!("no field {key}"))?
        .to_owned())
}

/// One JSON `foxglove.FrameTransforms` as the SDK's message.
fn to_sdk(json: &Value) -> Result<FrameTransforms> {
    let list = json
        .get("transforms")
        .and_then(Value::as_array)
        .ok_or_else(|| anyhow!("no transforms"))?;
    let transforms = list
        .iter()
        .map(|t| {
            Ok(FrameTransform {
                timestamp: Some(Timestamp::new(
                    num(t, &["timestamp", "sec"])? as u32,
                    num(t, &["timestamp", "nsec"])? as u32,
                )),
                parent_frame_id: text(t, "parent_frame_id")?,
                child_frame_id: text(t, "child_frame_id")?,
                translation: Some(Vector3 {
                    x: num(t, &["translation", "x"])?,
                    y: num(t, &["translation", "y"])?,
                    z: num(t, &["translation", "z"])?,
                }),
                rotation: Some(Quaternion {
                    x: num(t, &["rotation", "x"])?,
                    y: num(t, &["rotation", "y"])?,
                    z: num(t, &["rotation", "z"])?,
                    w: num(t, &["rotation", "w"])?,
                }),
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(FrameTransforms { transforms })
}

fn main() -> Result<()> {
    let Some(path) = std::env::args().nth(1) else {
        bail!("usage: mcap_via_sdk LOG.mcap");
    };
    let bytes = std::fs::read(&path).with_context(|| format!("reading {path}"))?;
    let mut tf: Vec<(u64, Vec<u8>)> = Vec::new();
    let mut schema = None;
    for m in mcap::MessageStream::new(&bytes).map_err(|e| anyhow!("{path}: {e}"))? {
        let m = m.map_err(|e| anyhow!("{path}: {e}"))?;
        if m.channel.topic == "/tf" {
            schema = schema.or_else(|| m.channel.schema.clone());
            tf.push((m.log_time, m.data.into_owned()));
        }
    }
    let schema = schema.ok_or_else(|| anyhow!("{path}: no /tf messages"))?;
    let parsed = tf
        .iter()
        .map(|(t, d)| Ok((*t, serde_json::from_slice::<Value>(d)?)))
        .collect::<Result<Vec<_>>>()?;
    let dir = tempfile::tempdir()?;

    // JSON, as wlv writes it
    let json_path = dir.path().join("json.mcap");
    let start = Instant::now();
    let mut w = mcap::Writer::with_options(
        BufWriter::new(std::fs::File::create(&json_path)?),
        options(),
    )?;
    let sid = w.add_schema(&schema.name, &schema.encoding, &schema.data)?;
    let cid = w.add_channel(sid, "/tf", "json", &BTreeMap::new())?;
    for (seq, (t, value)) in parsed.iter().enumerate() {
        // encoded from the parsed message, as the recorder encodes its own
        let data = serde_json::to_vec(value)?;
        w.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: cid,
                sequence: seq as u32,
                log_time: *t,
                publish_time: *t,
            },
            &data,
        )?;
    }
    w.finish()?;
    drop(w);
    let json_s = start.elapsed().as_secs_f64();

    // protobuf, through the Foxglove SDK
    let sdk_path = dir.path().join("sdk.mcap");
    let messages = parsed
        .iter()
        .map(|(t, v)| Ok((*t, to_sdk(v)?)))
        .collect::<Result<Vec<_>>>()?;
    let start = Instant::now();
    let ctx = Context::new();
    let handle = McapWriter::with_options(options())
        .context(&ctx)
        .create(BufWriter::new(std::fs::File::create(&sdk_path)?))?;
    let channel = ChannelBuilder::new("/tf")
        .context(&ctx)
        .build::<FrameTransforms>();
    for (t, msg) in &messages {
        channel.log_with_time(msg, *t);
    }
    handle.close()?;
    let sdk_s = start.elapsed().as_secs_f64();

    let raw_json: usize = tf.iter().map(|(_, d)| d.len()).sum();
    let raw_proto: usize = messages
        .iter()
        .map(|(_, m)| foxglove::Encode::encoded_len(m).unwrap_or(0))
        .sum();
    let size = |p: &std::path::Path| std::fs::metadata(p).map(|m| m.len()).unwrap_or(0);
    println!("{path}: {} /tf messages", tf.len());
    println!(
        "  messages before compression: JSON {raw_json} B, protobuf {raw_proto} B ({:.2})",
        raw_proto as f64 / raw_json as f64
    );
    println!(
        "  file (zstd chunks): JSON {} B, protobuf via the SDK {} B ({:.2})",
        size(&json_path),
        size(&sdk_path),
        size(&sdk_path) as f64 / size(&json_path) as f64
    );
    println!(
        "  time to encode and write: JSON {:.1} ms, SDK {:.1} ms ({:.2})",
        json_s * 1e3,
        sdk_s * 1e3,
        sdk_s / json_s
    );
    Ok(())
}
