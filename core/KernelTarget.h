// VITREO_KERNEL: a hot solver loop compiled twice, for the x86-64 baseline every build runs on
// and for x86-64-v3 (AVX2, BMI1/2, LZCNT, MOVBE); the dynamic loader picks one per processor
// (target_clones, an ifunc), so a build stays portable. The v3 clone executes fewer
// instructions per move (three-operand VEX forms, BMI2 shifts). Both clones compute the same
// floats: the kernels only add and compare, and vitreo_core is compiled with
// -ffp-contract=off (core/CMakeLists.txt), so no clone fuses a multiply-add (ChainMail test
// SameBytesFromEveryKernelBuild). Left out under AddressSanitizer, which must see every call,
// and where VITREO_NO_KERNEL_CLONES is defined.
#pragma once

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VITREO_ASAN_BUILD 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define VITREO_ASAN_BUILD 1
#endif

#if defined(__x86_64__) && defined(__GNUC__) && !defined(VITREO_ASAN_BUILD) && \
    !defined(VITREO_NO_KERNEL_CLONES)
#define VITREO_KERNEL __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define VITREO_KERNEL
#endif
