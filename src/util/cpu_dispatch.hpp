#pragma once
// ILNET_CPU_DISPATCH marks a function holding a hot elementwise loop: GCC
// compiles it for x86-64-v4 (AVX-512) and x86-64-v3 (AVX2, FMA) machines as
// well as for the baseline, and the loader picks one at run time
// (target_clones), so that a portable build (ILNET_NATIVE off) keeps the
// vectorised loops where the CPU has them. oneDNN dispatches its own kernels.
// Empty in a -march=native build (already for this CPU), for other compilers
// and off x86-64. Every clone computes the same elementwise operations; a
// clone with FMA may round a multiply-add once instead of twice.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(ILNET_NATIVE_BUILD)
#define ILNET_CPU_DISPATCH __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define ILNET_CPU_DISPATCH
#endif
