# Offshore modules (sea, vessel motion, Morison, seabed, wind) arrive with the
# sea issue; the target exists so the layout of DESIGN.md holds from the start.
add_library(offdyn_modules STATIC register.cpp)
target_link_libraries(offdyn_modules PUBLIC offdyn_elements)
