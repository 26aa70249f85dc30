//! RPC III time-history files (`.rsp`), the durability-test format of MTS.
//!
//! Layout (little-endian): a header of 512-byte blocks, each holding four 128-byte parameters
//! (a 32-byte keyword and a 96-byte value, NUL-padded ASCII); `FORMAT`, `NUM_HEADER_BLOCKS`
//! and `NUM_PARAMS` come first. Then the data in groups of [`PTS_PER_GROUP`] points: each
//! group holds that many points of channel 1, then of channel 2, …; the last group is padded
//! with the channel's last value (`FRAMES` says how many frames of [`PTS_PER_FRAME`] hold
//! data). Values are `SHORT_INTEGER` (i16) with `SCALE.CHAN_i` = max |x| / [`INT_FULL_SCALE`]
//! (engineering value = integer × scale), so the quantisation error is at most scale / 2:
//! 1.5e-5 of the channel's peak.

use super::{Channels, CHANNELS};
use std::io::Write;
use std::path::Path;

/// Points per frame and per group (one frame per group).
pub const PTS_PER_FRAME: usize = 1024;
pub const PTS_PER_GROUP: usize = 1024;
/// Integer full scale: the value that maps to max |x| (MTS's 32752, a little under i16::MAX).
pub const INT_FULL_SCALE: i32 = 32752;

/// The header parameters of `ch` (keyword, value), in file order.
pub fn header(ch: &Channels, title: &str) -> Vec<(String, String)> {
    let n = ch.len();
    let nc = ch.data.len();
    let frames = n.div_ceil(PTS_PER_FRAME);
    let mut p: Vec<(String, String)> = Vec::new();
    let mut add = |k: &str, v: String| p.push((k.to_string(), v));
    add("FORMAT", "BINARY_IEEE_LITTLE_END".into());
    add("NUM_HEADER_BLOCKS", String::new()); // filled below
    add("NUM_PARAMS", String::new());
    add("FILE_TYPE", "TIME_HISTORY".into());
    add("TIME_TYPE", "RESPONSE".into());
    add("DATA_TYPE", "SHORT_INTEGER".into());
    add("DELTA_T", format!("{:.12e}", ch.dt_s));
    add("CHANNELS", nc.to_string());
    add("PTS_PER_FRAME", PTS_PER_FRAME.to_string());
    add("PTS_PER_GROUP", PTS_PER_GROUP.to_string());
    add("FRAMES", frames.to_string());
    add("HALF_FRAMES", "0".into());
    add("REPEATS", "1".into());
    add("BYPASS_FILTER", "0".into());
    add("INT_FULL_SCALE", INT_FULL_SCALE.to_string());
    add("PARTITIONS", "1".into());
    add("PART.CHAN_1", "1".into());
    add("PART.NCHAN_1", nc.to_string());
    add("OPERATION", "rolltyre simulate".into());
    add("DESC.RUN", title.chars().take(96).collect());
    for (i, d) in ch.data.iter().enumerate() {
        let (name, unit, _) = CHANNELS[i];
        let peak = d.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let scale = if peak > 0.0 { peak / INT_FULL_SCALE as f64 } else { 1.0 };
        let (lo, hi) = d.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
        let c = i + 1;
        add(&format!("DESC.CHAN_{c}"), name.into());
        add(&format!("UNITS.CHAN_{c}"), unit.into());
        add(&format!("SCALE.CHAN_{c}"), format!("{scale:.12e}"));
        add(&format!("LOWER_LIMIT.CHAN_{c}"), format!("{:.9e}", if lo.is_finite() { lo } else { 0.0 }));
        add(&format!("UPPER_LIMIT.CHAN_{c}"), format!("{:.9e}", if hi.is_finite() { hi } else { 0.0 }));
        add(&format!("MAP.CHAN_{c}"), c.to_string());
    }
    let np = p.len();
    p[1].1 = np.div_ceil(4).to_string();
    p[2].1 = np.to_string();
    p
}

/// The scale of channel `i` as written in the header (parsed back, so that the integers are
/// computed with exactly the number a reader sees).
fn scale_of(header: &[(String, String)], i: usize) -> f64 {
    let key = format!("SCALE.CHAN_{}", i + 1);
    header.iter().find(|(k, _)| *k == key).and_then(|(_, v)| v.parse().ok()).unwrap_or(1.0)
}

/// The whole file as bytes.
pub fn to_bytes(ch: &Channels, title: &str) -> Vec<u8> {
    let h = header(ch, title);
    let blocks = h.len().div_ceil(4);
    let mut out = vec![0u8; blocks * 512];
    for (k, (key, value)) in h.iter().enumerate() {
        let at = k * 128;
        let kb = key.as_bytes();
        let vb = value.as_bytes();
        out[at..at + kb.len().min(32)].copy_from_slice(&kb[..kb.len().min(32)]);
        out[at + 32..at + 32 + vb.len().min(96)].copy_from_slice(&vb[..vb.len().min(96)]);
    }
    let n = ch.len();
    let groups = n.div_ceil(PTS_PER_GROUP);
    let scales: Vec<f64> = (0..ch.data.len()).map(|i| scale_of(&h, i)).collect();
    out.reserve(groups * PTS_PER_GROUP * ch.data.len() * 2);
    for g in 0..groups {
        for (i, d) in ch.data.iter().enumerate() {
            for k in 0..PTS_PER_GROUP {
                let idx = (g * PTS_PER_GROUP + k).min(n - 1);
                let q = (d[idx] / scales[i]).round().clamp(-INT_FULL_SCALE as f64, INT_FULL_SCALE as f64) as i16;
                out.extend_from_slice(&q.to_le_bytes());
            }
        }
    }
    out
}

/// Write `ch` as an RPC III file, atomically.
pub fn write_rsp(path: &Path, ch: &Channels, title: &str) -> std::io::Result<()> {
    let bytes = to_bytes(ch, title);
    crate::files::atomic::atomic_write_with(path, |w| w.write_all(&bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn channels(n: usize) -> Channels {
        let data = (0..6).map(|c| (0..n).map(|k| (c as f64 - 2.5) * 100.0 + (k as f64 * 0.01 * (c + 1) as f64).sin()).collect()).collect();
        Channels { t0_s: 1e-4, dt_s: 1e-4, data }
    }

    /// Our own decoding of the layout documented above (the test against an independent
    /// reader, `rpc3-file`, is in tests/exchange.rs).
    #[test]
    fn rsp_layout_round_trips_within_half_a_quantum() {
        let ch = channels(2500);
        let b = to_bytes(&ch, "test");
        let h = header(&ch, "test");
        assert_eq!(&b[0..6], b"FORMAT");
        let blocks: usize = h[1].1.parse().unwrap();
        assert_eq!(blocks, h.len().div_ceil(4));
        let groups = 2500usize.div_ceil(PTS_PER_GROUP);
        assert_eq!(b.len(), blocks * 512 + groups * PTS_PER_GROUP * 6 * 2);
        for c in 0..6 {
            let scale = scale_of(&h, c);
            for k in [0usize, 1023, 1024, 2499] {
                let g = k / PTS_PER_GROUP;
                let at = blocks * 512 + ((g * 6 + c) * PTS_PER_GROUP + k % PTS_PER_GROUP) * 2;
                let q = i16::from_le_bytes([b[at], b[at + 1]]);
                let got = q as f64 * scale;
                let want = ch.data[c][k];
                assert!((got - want).abs() <= 0.5 * scale * (1.0 + 1e-9), "channel {c} sample {k}: got {got}, expected {want} ± {}", 0.5 * scale);
            }
        }
    }
}
