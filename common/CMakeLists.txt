find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

# The bottom layer: the value types every layer shares and the random-stream family. Eigen and
# the standard library only.
add_library(ipsim_common
  pose.cc
  joint.cc
  random.cc
  format.cc
)
target_include_directories(ipsim_common PUBLIC ${IPSIM_SOURCE_ROOT})
target_link_libraries(ipsim_common PUBLIC Eigen3::Eigen Threads::Threads ipsim_flags)
