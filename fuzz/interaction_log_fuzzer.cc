// libFuzzer target: the recorded-log reader (sensors::LogReader) and its replay, see
// fuzz_targets.h.
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_targets.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ipsim::fuzz::InteractionLogTarget({data, size});
  return 0;
}
