//! NPZ archives (a ZIP of `.npy` arrays, stored uncompressed) that numpy reads with
//! `np.load`. Writes little-endian `<f8` and `<i8` arrays in C order; reads those dtypes in
//! C or Fortran order, from archives written by this module or by `np.savez` (ZIP64 local
//! headers included). Compressed archives (`np.savez_compressed`) are refused with a clear
//! message. Sizes are checked against the bytes present before anything is allocated.

use std::collections::BTreeMap;

/// Array payload.
#[derive(Debug, Clone, PartialEq)]
pub enum NpyData {
    F64(Vec<f64>),
    I64(Vec<i64>),
}

/// One n-dimensional array, C order.
#[derive(Debug, Clone, PartialEq)]
pub struct NpyArray {
    pub shape: Vec<usize>,
    pub data: NpyData,
}

impl NpyArray {
    pub fn f64(shape: Vec<usize>, data: Vec<f64>) -> NpyArray {
        debug_assert_eq!(shape.iter().product::<usize>(), data.len());
        NpyArray { shape, data: NpyData::F64(data) }
    }
    pub fn i64(shape: Vec<usize>, data: Vec<i64>) -> NpyArray {
        debug_assert_eq!(shape.iter().product::<usize>(), data.len());
        NpyArray { shape, data: NpyData::I64(data) }
    }
}

/// A member of the archive: an array (`NAME.npy`) or raw bytes (any other name).
#[derive(Debug, Clone, PartialEq)]
pub enum Member {
    Array(NpyArray),
    Raw(Vec<u8>),
}

fn npy_bytes(a: &NpyArray) -> Vec<u8> {
    let descr = match a.data {
        NpyData::F64(_) => "<f8",
        NpyData::I64(_) => "<i8",
    };
    let shape = match a.shape.len() {
        1 => format!("({},)", a.shape[0]),
        _ => format!("({})", a.shape.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(", ")),
    };
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    let unpadded = 10 + header.len() + 1;
    let pad = (64 - unpadded % 64) % 64;
    header.push_str(&" ".repeat(pad));
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + 8 * a.shape.iter().product::<usize>());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    match &a.data {
        NpyData::F64(v) => v.iter().for_each(|x| out.extend_from_slice(&x.to_le_bytes())),
        NpyData::I64(v) => v.iter().for_each(|x| out.extend_from_slice(&x.to_le_bytes())),
    }
    out
}

/// Serialise members into NPZ bytes (ZIP, stored).
pub fn to_npz_bytes(members: &[(String, Member)]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut central = Vec::new();
    for (name, member) in members {
        let (fname, data) = match member {
            Member::Array(a) => (format!("{name}.npy"), npy_bytes(a)),
            Member::Raw(b) => (name.clone(), b.clone()),
        };
        assert!(data.len() < u32::MAX as usize, "member {fname} too large for a plain ZIP");
        let crc = crc32fast::hash(&data);
        let offset = out.len() as u32;
        let fixed = |buf: &mut Vec<u8>| {
            buf.extend_from_slice(&20u16.to_le_bytes()); // version needed
            buf.extend_from_slice(&0u16.to_le_bytes()); // flags
            buf.extend_from_slice(&0u16.to_le_bytes()); // stored
            buf.extend_from_slice(&0u16.to_le_bytes()); // time
            buf.extend_from_slice(&0x21u16.to_le_bytes()); // date 1980-01-01
            buf.extend_from_slice(&crc.to_le_bytes());
            buf.extend_from_slice(&(data.len() as u32).to_le_bytes());
            buf.extend_from_slice(&(data.len() as u32).to_le_bytes());
            buf.extend_from_slice(&(fname.len() as u16).to_le_bytes());
            buf.extend_from_slice(&0u16.to_le_bytes()); // extra length
        };
        out.extend_from_slice(&0x04034b50u32.to_le_bytes());
        fixed(&mut out);
        out.extend_from_slice(fname.as_bytes());
        out.extend_from_slice(&data);
        central.extend_from_slice(&0x02014b50u32.to_le_bytes());
        central.extend_from_slice(&20u16.to_le_bytes()); // version made by
        fixed(&mut central);
        central.extend_from_slice(&0u16.to_le_bytes()); // comment length
        central.extend_from_slice(&0u16.to_le_bytes()); // disk
        central.extend_from_slice(&0u16.to_le_bytes()); // internal attrs
        central.extend_from_slice(&0u32.to_le_bytes()); // external attrs
        central.extend_from_slice(&offset.to_le_bytes());
        central.extend_from_slice(fname.as_bytes());
    }
    let cd_offset = out.len() as u32;
    let cd_len = central.len() as u32;
    out.extend_from_slice(&central);
    out.extend_from_slice(&0x06054b50u32.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    out.extend_from_slice(&(members.len() as u16).to_le_bytes());
    out.extend_from_slice(&(members.len() as u16).to_le_bytes());
    out.extend_from_slice(&cd_len.to_le_bytes());
    out.extend_from_slice(&cd_offset.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    out
}

fn u16_at(b: &[u8], at: usize) -> Result<u16, String> {
    b.get(at..at + 2).map(|s| u16::from_le_bytes([s[0], s[1]])).ok_or_else(|| format!("truncated at byte {at}"))
}
fn u32_at(b: &[u8], at: usize) -> Result<u32, String> {
    b.get(at..at + 4).map(|s| u32::from_le_bytes([s[0], s[1], s[2], s[3]])).ok_or_else(|| format!("truncated at byte {at}"))
}

/// Parse NPZ bytes into members keyed by name (`.npy` stripped from array names).
pub fn from_npz_bytes(b: &[u8]) -> Result<BTreeMap<String, Member>, String> {
    // End of central directory: search backwards for its signature.
    if b.len() < 22 {
        return Err("too short for a ZIP archive".into());
    }
    let mut eocd = None;
    let lo = b.len().saturating_sub(22 + 65535);
    for at in (lo..=b.len() - 22).rev() {
        if u32_at(b, at)? == 0x06054b50 {
            eocd = Some(at);
            break;
        }
    }
    let eocd = eocd.ok_or("no ZIP end-of-central-directory record (not an NPZ archive?)")?;
    let count = u16_at(b, eocd + 10)? as usize;
    let cd_offset = u32_at(b, eocd + 16)? as usize;
    let mut members = BTreeMap::new();
    let mut at = cd_offset;
    for _ in 0..count {
        if u32_at(b, at)? != 0x02014b50 {
            return Err(format!("bad central directory entry at byte {at}"));
        }
        let method = u16_at(b, at + 10)?;
        let csize = u32_at(b, at + 20)? as usize;
        let usize_ = u32_at(b, at + 24)? as usize;
        let nlen = u16_at(b, at + 28)? as usize;
        let xlen = u16_at(b, at + 30)? as usize;
        let clen = u16_at(b, at + 32)? as usize;
        let local = u32_at(b, at + 42)? as usize;
        let name_bytes = b.get(at + 46..at + 46 + nlen).ok_or("truncated central directory")?;
        let name = String::from_utf8(name_bytes.to_vec()).map_err(|_| "member name is not UTF-8".to_string())?;
        at += 46 + nlen + xlen + clen;
        if method != 0 {
            return Err(format!(
                "member '{name}' is compressed (method {method}); save with np.savez, not np.savez_compressed"
            ));
        }
        if csize != usize_ {
            return Err(format!("member '{name}': stored sizes disagree"));
        }
        if u32_at(b, local)? != 0x04034b50 {
            return Err(format!("member '{name}': bad local header at byte {local}"));
        }
        let lnlen = u16_at(b, local + 26)? as usize;
        let lxlen = u16_at(b, local + 28)? as usize;
        let start = local + 30 + lnlen + lxlen;
        let data = b.get(start..start.checked_add(csize).ok_or("size overflow")?).ok_or_else(|| {
            format!("member '{name}' runs past the end of the file (truncated?)")
        })?;
        if let Some(stem) = name.strip_suffix(".npy") {
            let arr = parse_npy(data).map_err(|e| format!("member '{name}': {e}"))?;
            members.insert(stem.to_string(), Member::Array(arr));
        } else {
            members.insert(name, Member::Raw(data.to_vec()));
        }
    }
    Ok(members)
}

/// Parse one `.npy` payload.
pub fn parse_npy(b: &[u8]) -> Result<NpyArray, String> {
    if b.len() < 10 || &b[..6] != b"\x93NUMPY" {
        return Err("not an .npy array (bad magic)".into());
    }
    let (hlen, hstart) = match b[6] {
        1 => (u16_at(b, 8)? as usize, 10),
        2 | 3 => (u32_at(b, 8)? as usize, 12),
        v => return Err(format!("unsupported .npy version {v}")),
    };
    let header = b.get(hstart..hstart + hlen).ok_or("truncated .npy header")?;
    let header = std::str::from_utf8(header).map_err(|_| ".npy header is not text")?;
    let field = |key: &str| -> Result<&str, String> {
        let k = format!("'{key}':");
        let i = header.find(&k).ok_or_else(|| format!(".npy header lacks '{key}'"))?;
        Ok(header[i + k.len()..].trim_start())
    };
    let descr = field("descr")?;
    let dtype = if descr.starts_with("'<f8'") {
        8
    } else if descr.starts_with("'<i8'") {
        1
    } else {
        return Err(format!("unsupported dtype {}: expected '<f8' or '<i8'", descr.split(',').next().unwrap_or("")));
    };
    let fortran = field("fortran_order")?.starts_with("True");
    let shape_s = field("shape")?;
    let inner = shape_s.strip_prefix('(').ok_or("bad shape in .npy header: expected a tuple '(…)'")?;
    let close = inner.find(')').ok_or("bad shape in .npy header: no closing ')'")?;
    let shape: Vec<usize> = inner[..close]
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<usize>().map_err(|_| format!("bad shape entry '{s}'")))
        .collect::<Result<_, _>>()?;
    let n = shape.iter().try_fold(1usize, |acc, &d| acc.checked_mul(d)).ok_or("shape overflows")?;
    let body = &b[hstart + hlen..];
    if body.len() / 8 < n {
        return Err(format!("shape {shape:?} needs {} bytes but only {} are present", n.saturating_mul(8), body.len()));
    }
    let mut idx: Vec<usize> = (0..n).collect();
    if fortran && shape.len() == 2 {
        // element (i, j) of C order sits at j * rows + i in Fortran order.
        let (r, c) = (shape[0], shape[1]);
        idx = (0..n).map(|p| (p % c) * r + p / c).collect();
    } else if fortran && shape.len() > 2 {
        return Err("Fortran-order arrays of more than 2 dimensions are not supported".into());
    }
    let word = |p: usize| -> [u8; 8] { body[8 * p..8 * p + 8].try_into().unwrap() };
    let data = if dtype == 8 {
        NpyData::F64(idx.iter().map(|&p| f64::from_le_bytes(word(p))).collect())
    } else {
        NpyData::I64(idx.iter().map(|&p| i64::from_le_bytes(word(p))).collect())
    };
    Ok(NpyArray { shape, data })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn npz_round_trips_arrays_and_raw_members() {
        let members = vec![
            ("a".to_string(), Member::Array(NpyArray::f64(vec![2, 3], vec![1.0, 2.0, 3.0, 4.0, 5.0, -6.5]))),
            ("b".to_string(), Member::Array(NpyArray::i64(vec![4], vec![1, -2, 3, 1 << 40]))),
            ("header.json".to_string(), Member::Raw(b"{\"x\": 1}".to_vec())),
        ];
        let bytes = to_npz_bytes(&members);
        let back = from_npz_bytes(&bytes).unwrap();
        assert_eq!(back.len(), 3);
        assert_eq!(back["a"], members[0].1);
        assert_eq!(back["b"], members[1].1);
        assert_eq!(back["header.json"], members[2].1);
    }

    #[test]
    fn truncated_npz_is_an_error_not_a_panic() {
        let bytes = to_npz_bytes(&[("a".into(), Member::Array(NpyArray::f64(vec![100], vec![0.5; 100])))]);
        for cut in [0, 10, 100, bytes.len() / 2, bytes.len() - 1] {
            assert!(from_npz_bytes(&bytes[..cut]).is_err(), "cut at {cut} accepted");
        }
    }

    /// A version-1 `.npy` payload with header text `hdr` and `body` zero bytes.
    fn npy_with_header(hdr: &str, body: usize) -> Vec<u8> {
        let mut b = b"\x93NUMPY\x01\x00".to_vec();
        b.extend_from_slice(&(hdr.len() as u16).to_le_bytes());
        b.extend_from_slice(hdr.as_bytes());
        b.resize(b.len() + body, 0);
        b
    }

    #[test]
    fn huge_claimed_shape_is_refused_before_allocation() {
        // A header that claims 10¹² doubles over an 8-byte body.
        let b = npy_with_header("{'descr': '<f8', 'fortran_order': False, 'shape': (1000000000000,), }", 8);
        let e = parse_npy(&b).unwrap_err();
        assert!(e.contains("needs"), "{e}");
    }

    /// A shape that is not a tuple (found by the modal_base fuzz target: `'shape': )` once
    /// sliced `[1..0]` and panicked) is an error.
    #[test]
    fn shape_that_is_not_a_tuple_is_an_error() {
        for shape in [")", "", "(", "3,", "(3", ") (3,)"] {
            let b = npy_with_header(&format!("{{'descr': '<f8', 'fortran_order': False, 'shape': {shape}}}"), 24);
            let e = parse_npy(&b).unwrap_err();
            assert!(e.contains("shape"), "shape {shape:?}: {e}");
        }
    }
}
