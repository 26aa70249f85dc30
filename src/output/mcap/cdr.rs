//! ROS 2 `std_msgs/msg/Float64MultiArray` in CDR (little-endian, XCDR1), the one message type
//! that Foxglove's Plot panel and Rerun's MCAP loader (`re_mcap`: → `Scalars`) both plot.
//!
//! CDR aligns each primitive to its own size, counted from the end of the 4-byte
//! encapsulation header; strings are a u32 length (including the NUL), the bytes and a NUL;
//! sequences are a u32 count and the elements.

/// Schema name, as ROS 2 spells it in MCAP files.
pub const FLOAT64_MULTI_ARRAY: &str = "std_msgs/msg/Float64MultiArray";

/// The `ros2msg` schema text: the message and its dependencies, separated as rosbag2 does.
pub const FLOAT64_MULTI_ARRAY_MSG: &str = "\
MultiArrayLayout layout
float64[] data
================================================================================
MSG: std_msgs/MultiArrayLayout
MultiArrayDimension[] dim
uint32 data_offset
================================================================================
MSG: std_msgs/MultiArrayDimension
string label
uint32 size
uint32 stride
";

/// A CDR buffer being filled.
struct Cdr {
    buf: Vec<u8>,
}

impl Cdr {
    fn new(buf: Vec<u8>) -> Cdr {
        let mut buf = buf;
        buf.clear();
        // Encapsulation: CDR_LE, options 0.
        buf.extend_from_slice(&[0x00, 0x01, 0x00, 0x00]);
        Cdr { buf }
    }
    fn align(&mut self, n: usize) {
        while !(self.buf.len() - 4).is_multiple_of(n) {
            self.buf.push(0);
        }
    }
    fn u32(&mut self, v: u32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    fn string(&mut self, s: &str) {
        self.u32(s.len() as u32 + 1);
        self.buf.extend_from_slice(s.as_bytes());
        self.buf.push(0);
    }
    fn f64s(&mut self, v: &[f64]) {
        self.u32(v.len() as u32);
        if !v.is_empty() {
            self.align(8);
        }
        for x in v {
            self.buf.extend_from_slice(&x.to_le_bytes());
        }
    }
}

/// Encode a one-dimensional Float64MultiArray whose dimension is labelled `label` (we put the
/// element names and units there, comma-separated), reusing `buf`'s allocation.
pub fn float64_multi_array(buf: Vec<u8>, label: &str, data: &[f64]) -> Vec<u8> {
    let mut c = Cdr::new(buf);
    c.u32(1); // layout.dim: one dimension
    c.string(label);
    c.u32(data.len() as u32); // size
    c.u32(data.len() as u32); // stride
    c.u32(0); // data_offset
    c.f64s(data);
    c.buf
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Bytes worked out by hand from the CDR rules (the Python reader checks real files).
    #[test]
    fn float64_multi_array_layout_follows_cdr_alignment() {
        let b = float64_multi_array(Vec::new(), "ab", &[1.5]);
        let mut want = vec![0u8, 1, 0, 0];
        want.extend_from_slice(&1u32.to_le_bytes()); // 0..4: dim count
        want.extend_from_slice(&3u32.to_le_bytes()); // 4..8: label length with NUL
        want.extend_from_slice(b"ab\0"); // 8..11
        want.push(0); // pad to 12
        want.extend_from_slice(&1u32.to_le_bytes()); // 12..16 size
        want.extend_from_slice(&1u32.to_le_bytes()); // 16..20 stride
        want.extend_from_slice(&0u32.to_le_bytes()); // 20..24 data_offset
        want.extend_from_slice(&1u32.to_le_bytes()); // 24..28 data count
        want.extend_from_slice(&[0; 4]); // pad to 32
        want.extend_from_slice(&1.5f64.to_le_bytes());
        assert_eq!(b, want, "got {b:?}\nexpected {want:?}");
    }
}
