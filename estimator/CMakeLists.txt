# Debian ships OpenCV's CMake package only with the all-modules libopencv-dev; the estimator needs
# three modules (libopencv-{core,imgproc,video}-dev), found directly.
find_path(IPSIM_OPENCV_INCLUDE_DIR opencv2/video/tracking.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(module core imgproc video)
  find_library(IPSIM_OPENCV_${module} opencv_${module} REQUIRED)
  list(APPEND IPSIM_OPENCV_LIBRARIES ${IPSIM_OPENCV_${module}})
endforeach()

# Shape reconstruction meshes with CGAL; its jet smoothing solves with Eigen, which CGAL uses
# where CGAL_EIGEN3_ENABLED is defined.
find_package(CGAL REQUIRED)

# The estimator: features -> rigid bodies -> joints, their belief and its entropy. OpenCV stays
# inside the .cc files of the feature tracker so that users of the estimator only pay for Eigen.
add_library(ipsim_estimator
  lie.cc
  entropy.cc
  joint_filters.cc
  joint_model_estimator.cc
  track_io.cc
  feature_tracker.cc
  rigid_alignment.cc
  rigid_body_tracker.cc
  belief.cc
  friction_estimator.cc
  hand_hold.cc
  shape_reconstructor.cc
  surface_alignment.cc
  estimator.cc
)
target_include_directories(ipsim_estimator PUBLIC ${IPSIM_SOURCE_ROOT})
target_link_libraries(ipsim_estimator PUBLIC ipsim_world_model ipsim_flags PRIVATE ${IPSIM_OPENCV_LIBRARIES} CGAL::CGAL)
target_compile_definitions(ipsim_estimator PRIVATE CGAL_EIGEN3_ENABLED)
target_include_directories(ipsim_estimator SYSTEM PRIVATE ${IPSIM_OPENCV_INCLUDE_DIR})
