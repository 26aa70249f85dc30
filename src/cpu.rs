//! What the CPU offers the hot loops: the contact step's kernels are built twice, plainly and
//! for AVX2 (`#[target_feature]`, the same operations in the same order, so the same bits),
//! and pick the second at run time where this says so.

/// Whether the CPU has AVX2 (std caches the detection: one relaxed atomic load).
#[cfg(target_arch = "x86_64")]
#[inline]
pub fn has_avx2() -> bool {
    std::is_x86_feature_detected!("avx2")
}
