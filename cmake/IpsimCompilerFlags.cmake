# Compile flags required by the determinism rules of DESIGN.md: no -march=native, no -ffast-math,
# no fused multiply-add contraction, so that a build gives the same floating-point results with
# every optimization level that the project uses.
add_library(ipsim_flags INTERFACE)
target_compile_options(ipsim_flags INTERFACE -Wall -Wextra -ffp-contract=off -fno-fast-math)

