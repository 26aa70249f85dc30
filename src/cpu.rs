//! What the CPU offers the hot loops: the contact step's kernels are built twice, plainly and
//! for AVX2 (`#[target_feature]`, the same operations in the same order, so the same bits),
//! and pick the second at run time where this says so. The kernels that accumulate by fused
//! multiply-adds (`f64::mul_add` in the plain build: one rounding, the same bits as the FMA
//! instruction) take the second build only where the CPU has FMA as well.

/// Whether the CPU has AVX2 (std caches the detection: one relaxed atomic load).
#[cfg(target_arch = "x86_64")]
#[inline]
pub fn has_avx2() -> bool {
    std::is_x86_feature_detected!("avx2")
}

/// Whether the CPU has AVX2 and FMA (every x86-64 CPU with AVX2 since 2013 has both).
#[cfg(target_arch = "x86_64")]
#[inline]
pub fn has_avx2_fma() -> bool {
    std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
}
