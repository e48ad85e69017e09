# The selector: the action space, constrain(a) (the arm's reach), simulate(a, o) on models
# sampled from the belief, the three samplers and Algorithm 1.
add_library(ipsim_selector
  action_space.cc
  gaussian_process.cc
  local_penalization.cc
  samplers.cc
  reachability.cc
  hand_fit.cc
  selector.cc
)
target_include_directories(ipsim_selector PUBLIC ${IPSIM_SOURCE_ROOT})
target_link_libraries(ipsim_selector PUBLIC ipsim_estimator ipsim_robot ipsim_world ipsim_flags)
