# The robot core: the Backend interface, kinematics, actions, their execution, the episode loop,
# replay and recording. No OSMesa (no renderer) and no Simbody code of its own: what a lab
# backend links.
add_library(ipsim_robot
  action.cc
  action_executor.cc
  episode.cc
  wam_kinematics.cc
  replay_backend.cc
  recording_backend.cc
)
target_include_directories(ipsim_robot PUBLIC ${IPSIM_SOURCE_ROOT})
target_link_libraries(ipsim_robot PUBLIC ipsim_world ipsim_sensor_models ipsim_flags)

# The robot's self-filter: its arm rendered from the measured joint angles (OSMesa).
add_library(ipsim_self_filter self_filter.cc)
target_include_directories(ipsim_self_filter PUBLIC ${IPSIM_SOURCE_ROOT})
target_link_libraries(ipsim_self_filter PUBLIC ipsim_robot ipsim_sensors ipsim_flags)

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
