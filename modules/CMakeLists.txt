# Offshore modules: the sea (water, current, waves, spectra), probes, Morison
# loads with buoyancy and added mass, seabed, wind, and RAO vessel motion.
add_library(offdyn_modules STATIC
  register.cpp sea/sea.cpp sea/waves.cpp sea/spectrum.cpp
  probe.cpp morison.cpp seabed.cpp wind.cpp rao_table.cpp rao_motion.cpp rao_check.cpp
  line/section.cpp line/pipe_plasticity.cpp line/catenary.cpp line/guide.cpp line/reel_winding.cpp line/line_common.cpp line/line.cpp
  line/beam_element.cpp line/beam.cpp
  surrogate/mlp.cpp surrogate/surrogate.cpp)
target_link_libraries(offdyn_modules PUBLIC offdyn_elements)
