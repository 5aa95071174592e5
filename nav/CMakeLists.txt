# nav/: floor maps, costmaps, planners, alignment. Math only (OpenCV, OMPL, Eigen), no JSON.

# map: occupancy grids and the map_server / MovingAI file formats.
add_library(holonav_map map/occupancy_grid.cc map/map_io.cc)
target_include_directories(holonav_map PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(holonav_map PUBLIC Eigen3::Eigen holonav_common PRIVATE holonav_warnings)

# costmap: static, run-time and live (sensor) layers, inflation by a distance transform.
add_library(holonav_costmap costmap/costmap.cc costmap/obstacle_layer.cc costmap/obstacle_tracks.cc)
target_include_directories(holonav_costmap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(holonav_costmap PUBLIC holonav_map PRIVATE opencv_imgproc opencv_core holonav_warnings)

# planning: global planners (grid A*/Dijkstra; OMPL). Debian's omplConfig.cmake lists the
# unversioned Boost .so files of the -dev packages; libompl.so itself already names its Boost
# libraries, so only it is linked.
find_library(HOLONAV_OMPL_LIBRARY NAMES ompl PATHS ${OMPL_LIBRARY_DIRS} REQUIRED)
add_library(holonav_planning planning/plan.cc planning/segment.cc planning/run_bits.cc planning/landmarks.cc planning/grid_planner.cc planning/background_planner.cc planning/ompl_planner.cc)
target_include_directories(holonav_planning PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(holonav_planning SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(holonav_planning PUBLIC holonav_costmap Threads::Threads PRIVATE ${HOLONAV_OMPL_LIBRARY} holonav_warnings)

# dwa: the local planner.
add_library(holonav_dwa dwa/dwa_controller.cc)
target_include_directories(holonav_dwa PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(holonav_dwa PUBLIC holonav_costmap PRIVATE opencv_imgproc opencv_core holonav_warnings)

# alignment: HoloLens spatial mesh onto the floor map (render + chamfer registration).
add_library(holonav_alignment alignment/alignment.cc alignment/render.cc alignment/map_capture.cc
  alignment/reanchoring.cc)
target_include_directories(holonav_alignment PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(holonav_alignment PUBLIC holonav_map holonav_geometry PRIVATE opencv_imgproc opencv_core
  holonav_warnings)
