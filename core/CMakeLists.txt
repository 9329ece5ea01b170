add_library(fenestra_core STATIC
  math/alias_table.cpp
  math/distribution.cpp
  math/cell_grid.cpp
  scene/material.cpp
  scene/glass.cpp
  scene/scene_desc.cpp
  scene/scene.cpp
  sky/sky.cpp
  sky/cie_sky.cpp
  sky/sun.cpp
  film/camera.cpp
  film/sensors.cpp
  film/feedback_weights.cpp
  film/tally.cpp
  emission/light_sources.cpp
  emission/uniform_emission.cpp
  emission/portals.cpp
  emission/portal_sky_flux.cpp
  emission/portal_emission.cpp
  emission/position_tree.cpp
  emission/direction_regions.cpp
  emission/learned_density.cpp
  emission/mixture_share.cpp
  emission/box_silhouette.cpp
  emission/adaptive_emission.cpp
  emission/portal_adaptive_emission.cpp
  emission/emission_factory.cpp
  transport/bounce_guide.cpp
  transport/light_tracer.cpp
  transport/portal_bounce.cpp
  transport/direct_light.cpp
  session/session.cpp
  io/image_output.cpp
  io/scene_file.cpp
)
target_include_directories(fenestra_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fenestra_core PUBLIC embree TBB::tbb PRIVATE PkgConfig::OIIO nlohmann_json::nlohmann_json Qhull::qhull_r)
