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

# Opt-in sanitizer build (`./dev sanitize` configures build-asan/ with it; gcc or clang): a
# comma-separated list for -fsanitize=, e.g. "address,undefined". UndefinedBehaviorSanitizer is
# made fatal so that a report fails the test that triggered it. Applied through ipsim_flags,
# which every ipsim target links, so that the Simbody translation units (C++17, -UNDEBUG) get the
# same instrumentation as the rest, and to the link of every executable.
set(IPSIM_SANITIZE "" CACHE STRING
    "Sanitizers to build with, as for -fsanitize= (e.g. address,undefined); empty for none")
if(IPSIM_SANITIZE)
  set(ipsim_sanitize_flags -fsanitize=${IPSIM_SANITIZE} -fno-omit-frame-pointer)
  if(IPSIM_SANITIZE MATCHES "undefined")
    list(APPEND ipsim_sanitize_flags -fno-sanitize-recover=undefined)
  endif()
  target_compile_options(ipsim_flags INTERFACE ${ipsim_sanitize_flags})
  target_link_options(ipsim_flags INTERFACE ${ipsim_sanitize_flags})
  # Executables that do not link ipsim_flags directly (GoogleTest's main, say) still need the
  # runtime: link it everywhere.
  add_link_options(-fsanitize=${IPSIM_SANITIZE})
  message(STATUS "ipsim: building with -fsanitize=${IPSIM_SANITIZE}")
endif()

# Opt-in libFuzzer build (`./dev sanitize` and `./dev fuzz` configure build-asan/ with it and with
# IPSIM_SANITIZE): clang only. Every ipsim translation unit gets libFuzzer's coverage instrumentation; the fuzz
# targets in fuzz/ link its main.
option(IPSIM_FUZZ "Build the libFuzzer targets in fuzz/ (clang only)" OFF)
if(IPSIM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "IPSIM_FUZZ needs clang (libFuzzer), e.g. CXX=clang++-14; this is "
                        "${CMAKE_CXX_COMPILER_ID}")
  endif()
  target_compile_options(ipsim_flags INTERFACE -fsanitize=fuzzer-no-link)
endif()
