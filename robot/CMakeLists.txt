# The robot: actions and their execution phases (and, with the robot issue, the WAM's kinematics,
# its control and the Backend interface).
add_library(ipsim_robot
  action.cc
  wam_kinematics.cc
)
target_include_directories(ipsim_robot PUBLIC ${IPSIM_SOURCE_ROOT})
target_link_libraries(ipsim_robot PUBLIC ipsim_world ipsim_flags)
