find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED CONFIG)
find_package(CGAL REQUIRED)

# The world's description: articulated objects, their URDF import and mesh files, the soft
# hand, scripted interactions and the arm's controller gains. No Simbody: what the robot core,
# the sensors and the estimator link.
add_library(ipsim_world_model
  articulated_object.cc
  mesh_io.cc
  mesh_simplification.cc
  urdf_import.cc
  contact_geometry.cc
  distance_grid.cc
  soft_hand.cc
  soft_hand_physics.cc
  rigid_tree.cc
  hand_object_stepper.cc
  hand_clearance.cc
  scripted_interaction.cc
  joint_impedance_gains.cc
)
target_include_directories(ipsim_world_model PUBLIC ${IPSIM_SOURCE_ROOT})
target_link_libraries(ipsim_world_model
  PUBLIC ipsim_common Eigen3::Eigen ipsim_flags
  PRIVATE urdfdom::urdfdom_model CGAL::CGAL)

# The world's Simbody simulation: the object under scripted interactions, the hand on its own,
# and the robot (arm, controller, hand) with the object. Simbody headers stay inside the .cc
# files and the world-internal headers, so that users of the world only pay for Eigen.
add_library(ipsim_world
  joint_friction.cc
  simbody_object.cc
  simulation.cc
  stepping.cc
  hand_object_simulation.cc
  simbody_hand.cc
  joint_impedance_controller.cc
  robot_simulation.cc
)
target_include_directories(ipsim_world PUBLIC ${IPSIM_SOURCE_ROOT})
target_link_libraries(ipsim_world
  PUBLIC ipsim_world_model ipsim_flags
  PRIVATE ${Simbody_LIBRARIES})
target_include_directories(ipsim_world SYSTEM PRIVATE ${Simbody_INCLUDE_DIR})
# The CVODE integrator driver (cvode_integrator.cc) is a shared library of its own. Simbody's
# SimTKmath exports an old copy of SUNDIALS' N_Vector functions (N_VClone, N_VNew_Serial, ...)
# under the same names with another ABI: linked side by side, whichever definition the linker or
# the dynamic linker meets first serves both, and CPodes or CVODE corrupts memory. So SUNDIALS is
# linked statically into this library ahead of Simbody and its symbols are made local
# (--exclude-libs): CVODE and the driver call their own copies, SimTKmath its own, in any link
# order. The archives are found by file name: SUNDIALS' CMake targets (SUNDIALS::*_static) drag
# in shared libraries (sunlinsoldense_static links sunmatrixdense_shared).
add_library(ipsim_cvode SHARED cvode_integrator.cc)
find_path(IPSIM_SUNDIALS_INCLUDE_DIR cvode/cvode.h REQUIRED)
foreach(component cvode sunlinsoldense sunmatrixdense nvecserial)
  find_library(IPSIM_SUNDIALS_${component} NAMES libsundials_${component}.a REQUIRED)
  target_link_libraries(ipsim_cvode PRIVATE ${IPSIM_SUNDIALS_${component}})
endforeach()
target_link_libraries(ipsim_cvode PRIVATE ${Simbody_LIBRARIES} Eigen3::Eigen ipsim_flags)
target_link_options(ipsim_cvode PRIVATE "LINKER:--exclude-libs,ALL")
target_include_directories(ipsim_cvode PUBLIC ${IPSIM_SOURCE_ROOT})
target_include_directories(ipsim_cvode SYSTEM PRIVATE ${IPSIM_SUNDIALS_INCLUDE_DIR}
                                                      ${Simbody_INCLUDE_DIR})
set_target_properties(ipsim_cvode PROPERTIES CXX_STANDARD 17)
target_compile_options(ipsim_cvode PRIVATE -UNDEBUG)
target_link_libraries(ipsim_world PRIVATE ipsim_cvode)
# Simbody 3.7's index types declare operator== both as members and as templates, which C++20's
# rewritten comparisons make ambiguous; the translation units that include Simbody are C++17.
# The public headers of this folder do not include Simbody, so its users stay on C++20.
set_target_properties(ipsim_world PROPERTIES CXX_STANDARD 17)
# Debian builds Simbody without NDEBUG, and some of its classes (StateImpl's cache entries) change
# layout with NDEBUG; code that includes Simbody must see the same definition or it corrupts the
# State.
target_compile_options(ipsim_world PRIVATE -UNDEBUG)
