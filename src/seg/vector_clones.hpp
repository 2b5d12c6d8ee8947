#pragma once
// Run-time choice of the vector width for the hot loops of the segmenter.
//
// The release build targets generic x86-64 (SSE2), so a loop the compiler vectorizes runs 4 float
// lanes on every machine. A function marked TRUSSSEG_VECTOR_CLONES is compiled three times (for
// AVX-512F, for AVX2 and for the baseline) through the compiler's target_clones attribute: an ELF
// ifunc whose resolver asks cpuid once, when the program is loaded, and binds the widest clone the
// processor runs. Nothing to configure: a build for any x86-64 machine takes the wide paths where
// they exist. TRUSSSEG_VECTOR_CLONES is empty elsewhere (other architectures, non-ELF targets),
// where the one baseline version remains.
//
// No multiply and add are fused: the avx2 target has no FMA, and for AVX-512F, which has, the
// core is compiled with -ffp-contract=off (CMakeLists.txt). No clone reassociates (no
// -ffast-math). So every clone rounds each operation as the baseline does, and the results are
// the same bits whichever clone runs (tests/core/test_vector_clones.cpp).
#if defined(__x86_64__) && defined(__ELF__) && defined(__has_attribute)
#if __has_attribute(target_clones)
#define TRUSSSEG_VECTOR_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#endif
#endif
#ifndef TRUSSSEG_VECTOR_CLONES
#define TRUSSSEG_VECTOR_CLONES
#endif

namespace trussseg::detail {

/// std::max / std::min by value: the standard ones return references, and selecting between
/// addresses keeps GCC from vectorizing the loops that use them ("control flow in loop").
inline float max_value(float a, float b) { return a < b ? b : a; }
inline float min_value(float a, float b) { return b < a ? b : a; }

}  // namespace trussseg::detail
