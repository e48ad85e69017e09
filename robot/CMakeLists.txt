# The robot: its kinematics and actions (no Simbody, C++20), and its simulated control.
add_library(ipsim_robot
  action.cc
  action_executor.cc
  episode.cc
  wam_kinematics.cc
  replay_backend.cc
  self_filter.cc
  recording_backend.cc
)
target_include_directories(ipsim_robot PUBLIC ${IPSIM_SOURCE_ROOT})
target_link_libraries(ipsim_robot PUBLIC ipsim_world ipsim_sensors ipsim_flags)

# The simulated robot's control in Simbody. As in world/: Simbody 3.7 needs C++17 and must see
# Debian's build without NDEBUG; the public headers do not include Simbody.
add_library(ipsim_robot_sim
  joint_impedance_controller.cc
  sim_backend.cc
  demonstration_backend.cc
)
target_include_directories(ipsim_robot_sim PUBLIC ${IPSIM_SOURCE_ROOT})
target_link_libraries(ipsim_robot_sim PUBLIC ipsim_robot ipsim_world ipsim_sensors ipsim_flags
                                      PRIVATE ${Simbody_LIBRARIES})
target_include_directories(ipsim_robot_sim SYSTEM PRIVATE ${Simbody_INCLUDE_DIR})
set_target_properties(ipsim_robot_sim PROPERTIES CXX_STANDARD 17)
target_compile_options(ipsim_robot_sim PRIVATE -UNDEBUG)
