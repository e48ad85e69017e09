# The robot core: the Backend interface, kinematics, actions, their execution, the episode loop,
# replay and recording. No OSMesa (no renderer) and no Simbody: what a lab
# backend links.
add_library(ipsim_robot
  action.cc
  action_executor.cc
  arm_impedance.cc
  episode.cc
  wam_kinematics.cc
  wrist_reach.cc
  replay_backend.cc
  recording_backend.cc
)
target_include_directories(ipsim_robot PUBLIC ${IPSIM_SOURCE_ROOT})
target_link_libraries(ipsim_robot PUBLIC ipsim_world_model ipsim_sensor_models ipsim_flags)

# The robot's self-filter: its arm rendered from the measured joint angles (OSMesa).
add_library(ipsim_self_filter self_filter.cc)
target_include_directories(ipsim_self_filter PUBLIC ${IPSIM_SOURCE_ROOT})
target_link_libraries(ipsim_self_filter PUBLIC ipsim_robot ipsim_sensors ipsim_flags)

# The simulated backends: the robot and the scripted demonstration over the world's simulation
# (world::RobotSimulation, world::ScriptedSimulation) and the simulated sensors. Simbody is
# linked through ipsim_world; nothing here includes it.
add_library(ipsim_robot_sim
  sim_backend.cc
  demonstration_backend.cc
)
target_include_directories(ipsim_robot_sim PUBLIC ${IPSIM_SOURCE_ROOT})
target_link_libraries(ipsim_robot_sim PUBLIC ipsim_robot ipsim_world ipsim_sensors ipsim_flags)
