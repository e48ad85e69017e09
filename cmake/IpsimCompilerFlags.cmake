# Compile flags required by the determinism rules of DESIGN.md: no host-specific instruction
# sets, no fast-math reassociation and no fused multiply-add contraction, so that the same build
# gives the same floating-point results on every machine of the project's kind.
add_library(ipsim_flags INTERFACE)
target_compile_options(ipsim_flags INTERFACE -Wall -Wextra -ffp-contract=off -fno-fast-math)

# GCC 12 at -O2/-O3 reports -Wrestrict for ordinary std::string concatenation (GCC bug 105329, a
# false positive inside libstdc++'s char_traits); silence only that one, only on GCC 12.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12
   AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(ipsim_flags INTERFACE -Wno-restrict)
endif()
