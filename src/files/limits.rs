//! Reading input files within limits: sizes are checked *before* anything is
//! allocated, so a file that claims or holds absurd amounts is refused with a clear error
//! instead of exhausting memory.
//!
//! * A file larger than its reader's limit is refused from its metadata, before it is read.
//! * Text is read line by line with a cap on the line length: a 2 GB line costs at most
//!   [`MAX_LINE_BYTES`] of memory before it is refused, naming the line.
//! * Invalid UTF-8 is refused naming the line and byte offset.
//!
//! The byte-slice forms ([`text_from_bytes`]) apply the same rules to data already in memory;
//! the fuzz targets and the corpus runner go through them, so they test what the file readers
//! do.

use std::io::{BufRead, Read};
use std::path::Path;

/// Longest line any text reader accepts (1 MiB). Real files have lines of at most a few
/// hundred bytes (a road CSV row with 100 lateral tracks is about 1.2 kB).
pub const MAX_LINE_BYTES: usize = 1 << 20;

/// Largest text file of roads, CalculiX results and matrices (16 GiB: a fine 3D mesh with 300
/// modes writes `.frd` files of a few GB).
pub const MAX_DATA_FILE_BYTES: u64 = 16 << 30;

/// Largest scenario, model or road-composition TOML (16 MiB).
pub const MAX_TOML_BYTES: u64 = 16 << 20;

/// Most samples a road grid may hold (2³¹ ≈ 2.1e9 heights, 17 GB of f64).
pub const MAX_GRID_POINTS: u64 = 1 << 31;

/// Why an input was refused before it was parsed.
#[derive(Debug, thiserror::Error)]
pub enum LimitError {
    #[error("{0}")]
    Io(#[from] std::io::Error),
    #[error("empty file")]
    Empty,
    #[error("{size} bytes is more than this reader accepts ({max} bytes)")]
    TooLarge { size: u64, max: u64 },
    #[error("line {line} is longer than {max} bytes")]
    LongLine { line: usize, max: usize },
    #[error("byte {offset} (line {line}): not valid UTF-8 text")]
    NotUtf8 { offset: u64, line: usize },
}

impl LimitError {
    /// The 1-based line the error is on, when it has one.
    pub fn line(&self) -> Option<usize> {
        match self {
            LimitError::LongLine { line, .. } | LimitError::NotUtf8 { line, .. } => Some(*line),
            _ => None,
        }
    }
}

fn check_size(path: &Path, max: u64) -> Result<(), LimitError> {
    let size = std::fs::metadata(path)?.len();
    if size > max {
        return Err(LimitError::TooLarge { size, max });
    }
    if size == 0 {
        return Err(LimitError::Empty);
    }
    Ok(())
}

/// A whole binary file of at most `max` bytes (checked from the metadata first; a file that
/// grows while it is read is cut at `max + 1` bytes and refused).
pub fn read_bytes(path: &Path, max: u64) -> Result<Vec<u8>, LimitError> {
    check_size(path, max)?;
    let mut out = Vec::new();
    std::fs::File::open(path)?.take(max + 1).read_to_end(&mut out)?;
    if out.len() as u64 > max {
        return Err(LimitError::TooLarge { size: out.len() as u64, max });
    }
    if out.is_empty() {
        return Err(LimitError::Empty);
    }
    Ok(out)
}

/// A text file of at most `max` bytes with lines of at most [`MAX_LINE_BYTES`], as UTF-8.
pub fn read_text(path: &Path, max: u64) -> Result<String, LimitError> {
    check_size(path, max)?;
    let file = std::fs::File::open(path)?;
    let mut r = std::io::BufReader::with_capacity(1 << 16, file);
    let mut text = String::new();
    let mut line = Vec::new();
    let mut offset = 0u64;
    for n in 1.. {
        line.clear();
        // One byte over the cap (plus the newline) tells a long line from a full one.
        let got = (&mut r).take(MAX_LINE_BYTES as u64 + 2).read_until(b'\n', &mut line)?;
        if got == 0 {
            break;
        }
        check_line(&line, n, offset)?;
        text.push_str(std::str::from_utf8(&line).expect("validated"));
        offset += got as u64;
        if offset > max {
            return Err(LimitError::TooLarge { size: offset, max });
        }
    }
    if text.is_empty() {
        return Err(LimitError::Empty);
    }
    Ok(text)
}

fn check_line(line: &[u8], n: usize, offset: u64) -> Result<(), LimitError> {
    let body = line.strip_suffix(b"\n").unwrap_or(line);
    let body = body.strip_suffix(b"\r").unwrap_or(body);
    if body.len() > MAX_LINE_BYTES {
        return Err(LimitError::LongLine { line: n, max: MAX_LINE_BYTES });
    }
    if let Err(e) = std::str::from_utf8(line) {
        return Err(LimitError::NotUtf8 { offset: offset + e.valid_up_to() as u64, line: n });
    }
    Ok(())
}

/// The rules of [`read_text`] on bytes already in memory (fuzz targets, tests).
pub fn text_from_bytes(bytes: &[u8]) -> Result<&str, LimitError> {
    if bytes.is_empty() {
        return Err(LimitError::Empty);
    }
    let mut offset = 0u64;
    for (i, line) in bytes.split_inclusive(|&b| b == b'\n').enumerate() {
        check_line(line, i + 1, offset)?;
        offset += line.len() as u64;
    }
    Ok(std::str::from_utf8(bytes).expect("validated line by line"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_line_and_utf8_are_located() {
        let mut b = b"a,b\n1,2\n".to_vec();
        b.extend(std::iter::repeat(b'x').take(MAX_LINE_BYTES + 1));
        match text_from_bytes(&b) {
            Err(LimitError::LongLine { line: 3, .. }) => {}
            other => panic!("got {other:?}, expected a long line 3"),
        }
        match text_from_bytes(b"ok\n\xffbad\n") {
            Err(LimitError::NotUtf8 { offset: 3, line: 2 }) => {}
            other => panic!("got {other:?}, expected byte 3 line 2"),
        }
        assert!(matches!(text_from_bytes(b""), Err(LimitError::Empty)));
        assert_eq!(text_from_bytes(b"x\r\ny").unwrap(), "x\r\ny");
    }

    #[test]
    fn two_gigabyte_line_refused_after_one_mebibyte() {
        // A sparse 2 GiB file of zeros with no newline: refused at line 1 without reading it.
        let dir = std::env::temp_dir().join(format!("rolltyre-input-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("huge.csv");
        let f = std::fs::File::create(&p).unwrap();
        f.set_len(2 << 30).unwrap();
        drop(f);
        let got = read_text(&p, MAX_DATA_FILE_BYTES);
        let _ = std::fs::remove_dir_all(&dir);
        match got {
            Err(LimitError::LongLine { line: 1, .. }) => {}
            other => panic!("got {other:?}, expected a long line 1"),
        }
    }
}
