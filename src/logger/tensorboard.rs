//! A TensorBoard event-file writer for scalars (the `tfevents` format that `tensorboard` and
//! `wandb sync --sync-tensorboard` read). Written here because the maintained writers
//! (`tensorboard-rs` and kin) need protoc or pull in a protobuf stack for three message types: each record is
//! `u64 length | u32 masked_crc32c(length) | data | u32 masked_crc32c(data)`, and each data
//! block an `Event` protocol buffer (wall_time = 1, step = 2, file_version = 3, summary = 5;
//! `Summary.value` = 1; `Value.tag` = 1, `Value.simple_value` = 2).

use std::fs::File;
use std::io::{self, BufWriter, Read, Write};
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

/// The CRC TensorFlow's record format stores: rotated right by 15 plus a constant.
pub fn masked_crc32c(data: &[u8]) -> u32 {
    crc32c::crc32c(data).rotate_right(15).wrapping_add(0xa282_ead8)
}

fn varint(mut v: u64, out: &mut Vec<u8>) {
    while v >= 0x80 {
        out.push((v as u8) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

/// Appends a length-delimited field.
fn bytes_field(field: u64, data: &[u8], out: &mut Vec<u8>) {
    varint(field << 3 | 2, out);
    varint(data.len() as u64, out);
    out.extend_from_slice(data);
}

fn event(wall_time: f64, step: i64, body: impl FnOnce(&mut Vec<u8>)) -> Vec<u8> {
    let mut e = Vec::new();
    e.push(1 << 3 | 1); // wall_time: double
    e.extend_from_slice(&wall_time.to_le_bytes());
    varint(2 << 3, &mut e); // step: varint
    varint(step as u64, &mut e);
    body(&mut e);
    e
}

/// Appends scalar events to one `events.out.tfevents.*` file.
pub struct EventWriter {
    out: BufWriter<File>,
    path: PathBuf,
}

fn now() -> f64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0.0, |d| d.as_secs_f64())
}

impl EventWriter {
    /// Creates a new event file in `dir` and writes its version record.
    pub fn create(dir: &Path) -> io::Result<Self> {
        let secs = now() as u64;
        let path = dir.join(format!("events.out.tfevents.{secs}.cinder"));
        let mut w = EventWriter { out: BufWriter::new(File::create(&path)?), path };
        let version = event(now(), 0, |e| bytes_field(3, b"brain.Event:2", e));
        w.record(&version)?;
        Ok(w)
    }

    /// Continues an event file written before, `file` being it opened for appending.
    pub fn append(path: PathBuf, file: File) -> Self {
        EventWriter { out: BufWriter::new(file), path }
    }

    /// The file written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn record(&mut self, data: &[u8]) -> io::Result<()> {
        let len = (data.len() as u64).to_le_bytes();
        self.out.write_all(&len)?;
        self.out.write_all(&masked_crc32c(&len).to_le_bytes())?;
        self.out.write_all(data)?;
        self.out.write_all(&masked_crc32c(data).to_le_bytes())
    }

    /// Writes scalars `(tag, value)` at `step`, one event.
    pub fn scalars(&mut self, step: u64, values: &[(String, f64)]) -> io::Result<()> {
        let e = event(now(), step as i64, |e| {
            let mut summary = Vec::new();
            for (tag, v) in values {
                let mut value = Vec::new();
                bytes_field(1, tag.as_bytes(), &mut value);
                value.push(2 << 3 | 5); // simple_value: float
                value.extend_from_slice(&(*v as f32).to_le_bytes());
                bytes_field(1, &value, &mut summary);
            }
            bytes_field(5, &summary, e);
        });
        self.record(&e)
    }

    /// Pushes buffered events to the file.
    pub fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }
}

/// One scalar read back from an event file.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalarEvent {
    /// Global step.
    pub step: i64,
    /// Tag, e.g. `eval/return_mean`.
    pub tag: String,
    /// Value (stored as f32).
    pub value: f32,
}

/// Reads every scalar from an event file, checking each record's framing and both CRCs.
pub fn read_scalars(path: &Path) -> Result<Vec<ScalarEvent>, String> {
    let mut bytes = Vec::new();
    File::open(path).and_then(|mut f| f.read_to_end(&mut bytes)).map_err(|e| e.to_string())?;
    let mut out = Vec::new();
    let mut at = 0;
    while at < bytes.len() {
        let take = |at: usize, n: usize| {
            bytes.get(at..at + n).ok_or(format!("truncated record at byte {at}"))
        };
        let len_bytes = take(at, 8)?;
        let len = u64::from_le_bytes(len_bytes.try_into().expect("8 bytes")) as usize;
        let len_crc = u32::from_le_bytes(take(at + 8, 4)?.try_into().expect("4 bytes"));
        if len_crc != masked_crc32c(len_bytes) {
            return Err(format!("bad length CRC at byte {at}"));
        }
        let data = take(at + 12, len)?;
        let data_crc = u32::from_le_bytes(take(at + 12 + len, 4)?.try_into().expect("4 bytes"));
        if data_crc != masked_crc32c(data) {
            return Err(format!("bad data CRC at byte {at}"));
        }
        parse_event(data, &mut out)?;
        at += 16 + len;
    }
    Ok(out)
}

/// A protocol-buffer field: (field number, wire type, payload).
type Field<'a> = (u64, u8, &'a [u8]);

/// The fields of a message.
fn fields(mut data: &[u8]) -> Result<Vec<Field<'_>>, String> {
    fn read_varint(data: &mut &[u8]) -> Result<u64, String> {
        let mut v = 0u64;
        for shift in (0..64).step_by(7) {
            let (&b, rest) = data.split_first().ok_or("truncated varint")?;
            *data = rest;
            v |= ((b & 0x7f) as u64) << shift;
            if b < 0x80 {
                return Ok(v);
            }
        }
        Err("varint too long".into())
    }
    let mut out = Vec::new();
    while !data.is_empty() {
        let key = read_varint(&mut data)?;
        let wire = (key & 7) as u8;
        let start = data;
        let payload = match wire {
            0 => {
                let before = data.len();
                read_varint(&mut data)?;
                &start[..before - data.len()]
            }
            1 | 5 => {
                let n = if wire == 1 { 8 } else { 4 };
                let (p, rest) = data.split_at_checked(n).ok_or("truncated fixed field")?;
                data = rest;
                p
            }
            2 => {
                let n = read_varint(&mut data)? as usize;
                let (p, rest) = data.split_at_checked(n).ok_or("truncated bytes field")?;
                data = rest;
                p
            }
            w => return Err(format!("unsupported wire type {w}")),
        };
        out.push((key >> 3, wire, payload));
    }
    Ok(out)
}

fn parse_event(data: &[u8], out: &mut Vec<ScalarEvent>) -> Result<(), String> {
    let mut step = 0i64;
    let mut summary = None;
    for (field, _, payload) in fields(data)? {
        match field {
            2 => {
                let mut v = 0u64;
                for (i, b) in payload.iter().enumerate() {
                    v |= ((b & 0x7f) as u64) << (7 * i);
                }
                step = v as i64;
            }
            5 => summary = Some(payload),
            _ => {}
        }
    }
    if let Some(summary) = summary {
        for (field, _, value) in fields(summary)? {
            if field != 1 {
                continue;
            }
            let (mut tag, mut val) = (String::new(), None);
            for (f, _, p) in fields(value)? {
                match f {
                    1 => tag = String::from_utf8(p.to_vec()).map_err(|e| e.to_string())?,
                    2 => val = Some(f32::from_le_bytes(p.try_into().map_err(|_| "bad float")?)),
                    _ => {}
                }
            }
            if let Some(value) = val {
                out.push(ScalarEvent { step, tag, value });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32c_matches_the_standard_check_value() {
        // The CRC-32C check value of "123456789" (RFC 3720, appendix B.4).
        assert_eq!(crc32c::crc32c(b"123456789"), 0xE306_9283);
        assert_eq!(crc32c::crc32c(&[0u8; 32]), 0x8A91_36AA);
    }

    #[test]
    fn writes_and_reads_back_scalars() {
        let dir = std::env::temp_dir().join(format!("cinder-tb-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut w = EventWriter::create(&dir).unwrap();
        w.scalars(0, &[("eval/return_mean".into(), -1234.5)]).unwrap();
        w.scalars(300, &[("train/actor_loss".into(), 0.25), ("train/lr".into(), 3e-4)]).unwrap();
        w.flush().unwrap();
        let got = read_scalars(w.path()).unwrap();
        assert_eq!(
            got,
            vec![
                ScalarEvent { step: 0, tag: "eval/return_mean".into(), value: -1234.5 },
                ScalarEvent { step: 300, tag: "train/actor_loss".into(), value: 0.25 },
                ScalarEvent { step: 300, tag: "train/lr".into(), value: 3e-4 },
            ]
        );
        // A flipped byte is caught by the CRC.
        let mut bytes = std::fs::read(w.path()).unwrap();
        let last = bytes.len() - 6;
        bytes[last] ^= 1;
        std::fs::write(w.path(), &bytes).unwrap();
        assert!(read_scalars(w.path()).unwrap_err().contains("CRC"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
