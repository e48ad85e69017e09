find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)

# Output formats of a run directory: CSV, the HTML report and the golden comparison.
add_library(ipsim_outputs
  csv.cc
  plot_svg.cc
  report.cc
  golden_messages.cc
  golden_series.cc
  golden_frames.cc
  golden.cc
  png_io.cc
)
target_include_directories(ipsim_outputs PUBLIC ${IPSIM_SOURCE_ROOT})
target_link_libraries(ipsim_outputs PUBLIC nlohmann_json::nlohmann_json ipsim_flags PRIVATE PNG::PNG)

# Scenario files, runs, golden updates and benchmarks: everything the command line does.
add_library(ipsim_app
  scenario.cc
  yaml_archive.cc
  schema_docs.cc
  run.cc
  scenario_episode.cc
  bench.cc
  bench_simulate.cc
  bench_variations.cc
  estimate.cc
  shape_evaluation.cc
  shape_picture.cc
  estimate_joint.cc
  recorded_episode_io.cc
  select.cc
  bench_select.cc
)
target_include_directories(ipsim_app PUBLIC ${IPSIM_SOURCE_ROOT})
target_link_libraries(ipsim_app PUBLIC ipsim_world ipsim_robot ipsim_robot_sim ipsim_self_filter ipsim_sensors ipsim_outputs
                                ipsim_estimator ipsim_selector yaml-cpp PRIVATE ZLIB::ZLIB)
target_compile_definitions(ipsim_app PRIVATE IPSIM_SOURCE_ROOT="${IPSIM_SOURCE_ROOT}")

add_executable(ipsim main.cc)
target_link_libraries(ipsim PRIVATE ipsim_app CLI11::CLI11)
