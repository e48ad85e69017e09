# The fuzz targets' entry points (fuzz_targets.h): built in every configuration, because the
# regression test tests/fuzz_regression_test.cc replays fuzz/regressions/ through them.
# One library per target, so that the log target does not wait for the whole application.
add_library(ipsim_fuzz_scenario scenario_target.cc)
target_include_directories(ipsim_fuzz_scenario PUBLIC ${IPSIM_SOURCE_ROOT})
target_link_libraries(ipsim_fuzz_scenario PUBLIC ipsim_app ipsim_flags)
target_compile_definitions(ipsim_fuzz_scenario PRIVATE IPSIM_SOURCE_ROOT="${IPSIM_SOURCE_ROOT}")
add_library(ipsim_fuzz_interaction_log interaction_log_target.cc)
target_include_directories(ipsim_fuzz_interaction_log PUBLIC ${IPSIM_SOURCE_ROOT})
target_link_libraries(ipsim_fuzz_interaction_log PUBLIC ipsim_robot ipsim_sensors ipsim_flags)

# The libFuzzer executables (cmake -DIPSIM_FUZZ=ON with clang; ./dev fuzz). The whole project is
# compiled with -fsanitize=fuzzer-no-link for coverage (cmake/IpsimCompilerFlags.cmake); only
# these link libFuzzer's main.
if(IPSIM_FUZZ)
  foreach(target scenario interaction_log)
    add_executable(${target}_fuzzer ${target}_fuzzer.cc)
    target_link_libraries(${target}_fuzzer PRIVATE ipsim_fuzz_${target})
    target_link_options(${target}_fuzzer PRIVATE -fsanitize=fuzzer)
  endforeach()
  add_executable(make_log_seeds make_log_seeds.cc)
  target_link_libraries(make_log_seeds PRIVATE ipsim_sensor_models)
endif()
