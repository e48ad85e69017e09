// libFuzzer target: the scenario loader (ipsim::app::ParseScenario), see fuzz_targets.h.
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_targets.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ipsim::fuzz::ScenarioTarget({data, size});
  return 0;
}
