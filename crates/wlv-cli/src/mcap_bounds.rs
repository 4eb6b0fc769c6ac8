//! The checks an MCAP file must pass before the `mcap` crate reads it. That reader trusts the
//! lengths a file states: it reserves whatever a record's string, byte or map length prefix or a
//! chunk's uncompressed size claims before it finds the data missing, so one damaged length in
//! a small file can ask for gigabytes and abort the process (found by tests/bad_input.rs for
//! chunks and by the `mcap_log` fuzz target for the summary's strings). Here every record is
//! walked as the reader walks it, in the data section and from the footer's summary offsets, and
//! every length prefix must fit inside its record, every record inside the file, every chunk's
//! data inside its record and decompress to its stated size and CRC; the records inside each
//! chunk are checked likewise.

use anyhow::{anyhow, bail, Result};

const FOOTER: u8 = 0x02;
const CHUNK: u8 = 0x06;
/// The magic at both ends of a file.
const MAGIC_LEN: usize = 8;
/// A footer record: opcode, length (20), summary start, summary offset start, CRC.
const FOOTER_RECORD_LEN: usize = 1 + 8 + 20;

/// One field of a record's body, as the MCAP specification lays it out.
#[derive(Clone, Copy)]
enum Field {
    /// Fixed-size integers, this many bytes.
    Fixed(usize),
    /// A string or a byte array: u32 length, then the bytes.
    Prefixed32,
    /// A byte array: u64 length, then the bytes.
    Prefixed64,
    /// A map of strings to strings: u32 byte length, then (key, value) string pairs.
    StringMap,
}

use Field::{Fixed, Prefixed32, Prefixed64, StringMap};

/// The fields of each record kind the reader parses (unknown opcodes are skipped by it and
/// here; a message's data is the rest of its record).
fn layout(op: u8) -> &'static [Field] {
    match op {
        // header: profile, library
        0x01 => &[Prefixed32, Prefixed32],
        // schema: id, name, encoding, data
        0x03 => &[Fixed(2), Prefixed32, Prefixed32, Prefixed32],
        // channel: id, schema id, topic, message encoding, metadata
        0x04 => &[Fixed(4), Prefixed32, Prefixed32, StringMap],
        // message: channel id, sequence, log time, publish time
        0x05 => &[Fixed(22)],
        // chunk: start and end times, uncompressed size, CRC, compression, records
        0x06 => &[Fixed(28), Prefixed32, Prefixed64],
        // message index: channel id, (time, offset) pairs
        0x07 => &[Fixed(2), Prefixed32],
        // chunk index: times, offset, length, message index offsets, their length,
        // compression, compressed and uncompressed sizes
        0x08 => &[Fixed(32), Prefixed32, Fixed(8), Prefixed32, Fixed(16)],
        // attachment: times, name, media type, data, CRC
        0x09 => &[Fixed(16), Prefixed32, Prefixed32, Prefixed64, Fixed(4)],
        // attachment index: offset, length, times, data size, name, media type
        0x0A => &[Fixed(40), Prefixed32, Prefixed32],
        // statistics: counts and times, per-channel message counts
        0x0B => &[Fixed(42), Prefixed32],
        // metadata: name, metadata
        0x0C => &[Prefixed32, StringMap],
        // metadata index: offset, length, name
        0x0D => &[Fixed(16), Prefixed32],
        // summary offset: opcode, start, length
        0x0E => &[Fixed(17)],
        // data end: CRC
        0x0F => &[Fixed(4)],
        _ => &[],
    }
}

fn u32_at(b: &[u8], at: usize) -> Option<u32> {
    Some(u32::from_le_bytes(
        b.get(at..at.checked_add(4)?)?.try_into().ok()?,
    ))
}

fn u64_at(b: &[u8], at: usize) -> Option<u64> {
    Some(u64::from_le_bytes(
        b.get(at..at.checked_add(8)?)?.try_into().ok()?,
    ))
}

/// `len` bytes from `at` within `b`: where they end.
fn span(b: &[u8], at: usize, len: u64) -> Option<usize> {
    let end = at.checked_add(usize::try_from(len).ok()?)?;
    (end <= b.len()).then_some(end)
}

/// Every length prefix of a record's body fits inside it.
fn check_body(op: u8, body: &[u8]) -> Result<(), &'static str> {
    let mut at = 0usize;
    for field in layout(op) {
        at = match *field {
            Fixed(n) => span(body, at, n as u64),
            Prefixed32 => u32_at(body, at).and_then(|l| span(body, at + 4, u64::from(l))),
            Prefixed64 => u64_at(body, at).and_then(|l| span(body, at + 8, l)),
            StringMap => u32_at(body, at).and_then(|l| {
                let end = span(body, at + 4, u64::from(l))?;
                let map = body.get(at + 4..end)?;
                let mut p = 0usize;
                while p < map.len() {
                    p = u32_at(map, p).and_then(|l| span(map, p + 4, u64::from(l)))?;
                }
                Some(end)
            }),
        }
        .ok_or("a length in it runs past the record's end")?;
    }
    Ok(())
}

/// The records of `bytes` from `at`, each checked, up to the footer or the end; chunks are
/// checked whole (`inner`: the records inside a chunk, which has no footer and no chunks).
fn check_records(bytes: &[u8], mut at: usize, limit: u64, inner: bool) -> Result<()> {
    let place = if inner {
        "in a chunk at byte"
    } else {
        "at byte"
    };
    while at < bytes.len() {
        let (Some(&op), Some(len)) = (bytes.get(at), u64_at(bytes, at + 1)) else {
            if inner {
                bail!("a record {place} {at} is cut short");
            }
            // the trailing magic, or a file cut short: the reader says which
            return Ok(());
        };
        // the reader goes on past the data end (the summary section) up to the footer
        if op == FOOTER && !inner {
            return Ok(());
        }
        let body_at = at + 9;
        let end = span(bytes, body_at, len)
            .ok_or_else(|| anyhow!("a record {place} {at} runs past the end of the file"))?;
        let body = &bytes[body_at..end];
        check_body(op, body).map_err(|e| anyhow!("the record {place} {at}: {e}"))?;
        if op == CHUNK {
            if inner {
                bail!("a chunk inside the chunk at byte {at}");
            }
            check_chunk(body, at, limit)?;
        }
        at = end;
    }
    Ok(())
}

/// A chunk's body (its fields already known to fit): its stated uncompressed size within
/// reason, its data decompressing to exactly that size with its CRC, its records checked.
fn check_chunk(body: &[u8], at: usize, limit: u64) -> Result<()> {
    let cut = || anyhow!("the chunk at byte {at} is cut short");
    let size = u64_at(body, 16).ok_or_else(cut)?;
    if size > limit {
        bail!("a chunk at byte {at} claims {size} bytes uncompressed");
    }
    let crc = u32_at(body, 24).ok_or_else(cut)?;
    let name_len = u32_at(body, 28).ok_or_else(cut)? as usize;
    let name = body.get(32..32 + name_len).ok_or_else(cut)?;
    let data_at = 32 + name_len;
    let data_len = u64_at(body, data_at).ok_or_else(cut)?;
    let data_end = span(body, data_at + 8, data_len).ok_or_else(cut)?;
    let data = &body[data_at + 8..data_end];
    let plain = match name {
        b"" => data.to_vec(),
        b"zstd" => zstd::bulk::decompress(data, size as usize)
            .map_err(|e| anyhow!("the chunk at byte {at} does not decompress: {e}"))?,
        other => bail!(
            "the chunk at byte {at} uses compression {:?}, which wlv does not write",
            String::from_utf8_lossy(other)
        ),
    };
    if plain.len() as u64 != size {
        bail!(
            "the chunk at byte {at} decompresses to {} bytes, not its stated {size}",
            plain.len()
        );
    }
    if crc != 0 && crc32fast::hash(&plain) != crc {
        bail!("the chunk at byte {at} fails its CRC");
    }
    check_records(&plain, 0, limit, true)
}

/// Checks a whole file before the `mcap` crate reads it (see the module's text): the data
/// section from its start, and the summary section from where the footer says it starts.
pub(crate) fn check(bytes: &[u8]) -> Result<()> {
    let limit = (1u64 << 30).min(1000 * bytes.len() as u64);
    check_records(bytes, MAGIC_LEN, limit, false)?;
    // the footer is the record before the trailing magic; the summary reader starts from it
    let footer_at = bytes.len().checked_sub(MAGIC_LEN + FOOTER_RECORD_LEN);
    if let Some(f) = footer_at.filter(|&f| bytes.get(f) == Some(&FOOTER)) {
        for offset in [f + 9, f + 17] {
            let start = u64_at(bytes, offset).unwrap_or(0);
            if start == 0 {
                continue;
            }
            let start = usize::try_from(start)
                .ok()
                .filter(|&s| s >= MAGIC_LEN && s <= f)
                .ok_or_else(|| {
                    anyhow!("the footer's summary offset {start} is outside the file")
                })?;
            check_records(&bytes[..f], start, limit, false)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(op: u8, body: &[u8]) -> Vec<u8> {
        let mut r = vec![op];
        r.extend((body.len() as u64).to_le_bytes());
        r.extend(body);
        r
    }

    fn string(s: &str) -> Vec<u8> {
        let mut b = (s.len() as u32).to_le_bytes().to_vec();
        b.extend(s.as_bytes());
        b
    }

    #[test]
    fn a_length_past_its_record_is_refused_and_one_inside_passes() {
        // a schema: id, name, encoding, data
        let mut good = vec![1, 0];
        good.extend(string("wlv.X"));
        good.extend(string("jsonschema"));
        good.extend(string("{}"));
        assert!(check_body(0x03, &good).is_ok());
        // the name's length made 4 GB
        let mut bad = good.clone();
        bad[2..6].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(check_body(0x03, &bad).is_err());
        // a record cut one byte short
        assert!(check_body(0x03, &good[..good.len() - 1]).is_err());
        // metadata: a name and a map whose value claims more than the map holds
        let mut map = string("config_toml");
        map.extend(string("x = 1"));
        let mut meta = string("wlv.run");
        meta.extend((map.len() as u32).to_le_bytes());
        meta.extend(&map);
        assert!(check_body(0x0C, &meta).is_ok());
        let n = meta.len();
        meta[n - 9..n - 5].copy_from_slice(&100u32.to_le_bytes());
        assert!(check_body(0x0C, &meta).is_err());
    }

    #[test]
    fn the_summary_is_checked_from_the_footers_offset() {
        // a valid file whose only message carries, as its data, a schema record with a 4 GB
        // name: the data section's walk sees a message, the summary's (from the footer) the
        // schema
        let mut fake = vec![1, 0];
        fake.extend(u32::MAX.to_le_bytes());
        fake.extend(b"x");
        let fake = record(0x03, &fake);
        let mut f = b"\x89MCAP0\r\n".to_vec();
        f.extend(record(0x01, &[string(""), string("wlv")].concat()));
        let fake_at = f.len() + 9 + 22;
        f.extend(record(0x05, &[vec![0u8; 22], fake].concat()));
        let footer_at = f.len();
        let mut footer = 0u64.to_le_bytes().to_vec();
        footer.extend(0u64.to_le_bytes());
        footer.extend(0u32.to_le_bytes());
        f.extend(record(FOOTER, &footer));
        f.extend(b"\x89MCAP0\r\n");
        assert!(check(&f).is_ok());
        let mut pointed = f.clone();
        pointed[footer_at + 9..footer_at + 17].copy_from_slice(&(fake_at as u64).to_le_bytes());
        let e = check(&pointed).unwrap_err().to_string();
        assert!(e.contains(&format!("at byte {fake_at}")), "{e}");
        // the footer pointing outside the file
        let mut far = f.clone();
        far[footer_at + 9..footer_at + 17].copy_from_slice(&(1u64 << 40).to_le_bytes());
        assert!(check(&far).is_err());
    }
}
