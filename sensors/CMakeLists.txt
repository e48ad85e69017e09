find_package(PkgConfig REQUIRED)
# libOSMesa (Debian: libosmesa6-dev) exports the OpenGL entry points itself; linking libGL as well
# would let glvnd's libGL take the gl* symbols and dispatch them to no context.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

# The sensor models and the recorded-log format: what a lab robot's drivers need too, so no
# OSMesa and no Simbody (the common/ layer only).
add_library(ipsim_sensor_models
  depth_noise.cc
  force_torque_sensor.cc
  joint_encoders.cc
  interaction_log.cc
)
target_include_directories(ipsim_sensor_models PUBLIC ${IPSIM_SOURCE_ROOT})
target_link_libraries(ipsim_sensor_models PUBLIC ipsim_common ipsim_flags)

# Offscreen RGB-D rendering with OSMesa, the conversion of link geometry to render meshes and the
# simulated camera.
add_library(ipsim_sensors
  procedural_texture.cc
  rgbd_renderer.cc
  scene_meshes.cc
  render_benchmark.cc
  room.cc
  simulated_camera.cc
)
target_include_directories(ipsim_sensors PUBLIC ${IPSIM_SOURCE_ROOT})
target_link_libraries(ipsim_sensors PUBLIC ipsim_world_model ipsim_sensor_models ipsim_flags
                                     PRIVATE PkgConfig::OSMESA)
# The benchmark renders the shipped cabinet of the source tree.
target_compile_definitions(ipsim_sensors PRIVATE IPSIM_SOURCE_ROOT="${IPSIM_SOURCE_ROOT}")
