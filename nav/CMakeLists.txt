# nav/: floor maps, costmaps, planners, alignment. Math only (OpenCV, OMPL, Eigen), no JSON.

# map: occupancy grids and the map_server / MovingAI file formats.
add_library(holonav_map map/occupancy_grid.cc map/map_io.cc)
target_include_directories(holonav_map PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(holonav_map PUBLIC Eigen3::Eigen holonav_common PRIVATE holonav_warnings)
