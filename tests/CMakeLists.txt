find_package(GTest REQUIRED)
include(GoogleTest)

# The sanitizer build (cmake -DIPSIM_SANITIZE=..., see ./dev sanitize) runs every test with
# LeakSanitizer's suppressions of third-party leaks (sanitizers/lsan.supp) and with
# UndefinedBehaviorSanitizer's stack traces; its reports are fatal (cmake/IpsimCompilerFlags.cmake).
set(IPSIM_TEST_PROPERTIES)
if(IPSIM_SANITIZE)
  set(IPSIM_TEST_PROPERTIES PROPERTIES ENVIRONMENT
      "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/sanitizers/lsan.supp:print_suppressions=0")
endif()

# One test executable per module; CTest sees every GoogleTest case on its own.
# SIMBODY: the tests include Simbody themselves, so they build as world/ does (C++17, -UNDEBUG).
function(ipsim_add_test_executable name)
  cmake_parse_arguments(ARG "SIMBODY" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main)
  if(ARG_SIMBODY)
    target_link_libraries(${name} PRIVATE ${Simbody_LIBRARIES})
    target_include_directories(${name} SYSTEM PRIVATE ${Simbody_INCLUDE_DIR})
    set_target_properties(${name} PROPERTIES CXX_STANDARD 17)
    target_compile_options(${name} PRIVATE -UNDEBUG)
  endif()
  target_compile_definitions(${name} PRIVATE IPSIM_SOURCE_ROOT="${IPSIM_SOURCE_ROOT}"
                                             IPSIM_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 ${IPSIM_TEST_PROPERTIES})
endfunction()

ipsim_add_test_executable(world_tests
  SOURCES articulated_object_test.cc joint_friction_test.cc urdf_import_test.cc
          contact_geometry_test.cc hand_object_stepper_test.cc hand_clearance_test.cc
          joint_motion_test.cc
  LIBS ipsim_world)
ipsim_add_test_executable(outputs_tests
  SOURCES csv_test.cc report_test.cc golden_compare_test.cc
  LIBS ipsim_outputs)
ipsim_add_test_executable(app_tests
  SOURCES scenario_test.cc bad_input_test.cc schema_test.cc golden_regression_test.cc
          determinism_test.cc bench_variations_test.cc
  LIBS ipsim_app)
# The app tests run the ipsim command line too.
add_dependencies(app_tests ipsim)
ipsim_add_test_executable(selector_tests
  SOURCES selector_test.cc
  LIBS ipsim_selector)
ipsim_add_test_executable(selector_scenario_tests
  SOURCES selector_scenario_test.cc
  LIBS ipsim_app)
ipsim_add_test_executable(robot_tests
  SOURCES hand_action_test.cc sim_backend_test.cc self_filter_test.cc run_log_test.cc
          episode_test.cc
  LIBS ipsim_robot ipsim_robot_sim ipsim_app)
# World-internal parts tested through their Simbody interfaces.
ipsim_add_test_executable(world_simbody_tests SIMBODY
  SOURCES joint_impedance_controller_test.cc rigid_tree_test.cc
  LIBS ipsim_world)
# The robot core on its own (what a lab backend links): kinematics, the log, replay.
ipsim_add_test_executable(robot_core_tests
  SOURCES wam_kinematics_test.cc interaction_log_test.cc interaction_log_layout_test.cc
  LIBS ipsim_robot)
# ... and that it really links neither Simbody nor OSMesa.
add_test(NAME RobotCoreLinksNeitherSimbodyNorOsmesa
         COMMAND ${CMAKE_COMMAND} -DEXECUTABLE=$<TARGET_FILE:robot_core_tests>
                 -DFORBIDDEN=SimTK|OSMesa -P ${CMAKE_CURRENT_SOURCE_DIR}/check_not_linked.cmake)
ipsim_add_test_executable(sensors_tests
  SOURCES rgbd_renderer_test.cc
  LIBS ipsim_sensors)
ipsim_add_test_executable(sensor_models_tests SOURCES sensor_models_test.cc random_test.cc LIBS ipsim_sensors)
# Levels 1 and 2 of the estimator (features, rigid bodies) on frames rendered by sensors/.
ipsim_add_test_executable(estimator_tracking_tests
  SOURCES estimator_tracking_test.cc
  LIBS ipsim_estimator ipsim_sensors)
# The estimator (joint-model level; the pipeline's tests join this executable).
ipsim_add_test_executable(estimator_tests
  SOURCES estimator_joint_test.cc estimator_joint_tum_test.cc estimator_joint_track_io_test.cc
          estimator_friction_test.cc estimator_shape_test.cc estimator_hand_hold_test.cc
  LIBS ipsim_estimator)
# The whole estimator on rendered streams and on the live robot scenarios.
ipsim_add_test_executable(estimator_pipeline_tests
  SOURCES estimator_pipeline_test.cc
  LIBS ipsim_app ipsim_estimator ipsim_sensors)
# `ipsim estimate-joint` (app code).
ipsim_add_test_executable(estimator_cli_tests SOURCES estimator_joint_cli_test.cc LIBS ipsim_app)
# Inputs that crashed a fuzz target, and the fuzz seeds, through the fuzz targets' entry points.
ipsim_add_test_executable(fuzz_regression_tests SOURCES fuzz_regression_test.cc
                          LIBS ipsim_fuzz_scenario ipsim_fuzz_interaction_log)
