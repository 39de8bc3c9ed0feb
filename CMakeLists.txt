cmake_minimum_required(VERSION 3.16)
project(sparse_nav VERSION 0.1.0 LANGUAGES CXX)

# sparse_nav: efficient 2D navigation (sparse point map ICP SLAM, Voronoi planner, two-stage
# controller). The repository root is the catkin package; it also builds standalone with
#   cmake -S . -B build && cmake --build build -j2

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
add_compile_options(-Wall -Wextra -Wpedantic)

# ROS layer (src/ros, src/nodelets): only these targets see ROS headers.
set(SPARSE_NAV_CATKIN_COMPONENTS
  roscpp nodelet pluginlib tf2 tf2_ros sensor_msgs nav_msgs geometry_msgs std_msgs std_srvs
  visualization_msgs actionlib actionlib_msgs move_base_msgs rosbag_storage rosgraph_msgs
  diagnostic_updater diagnostic_msgs)
find_package(catkin REQUIRED COMPONENTS
  ${SPARSE_NAV_CATKIN_COMPONENTS} message_generation rostest)

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
find_package(tsl-robin-map REQUIRED)

# srv/: only what std_srvs / nav_msgs do not already have (SaveMap, LoadMap, GoToPlace).
add_service_files(DIRECTORY srv)
generate_messages(DEPENDENCIES std_msgs nav_msgs geometry_msgs)

# What a downstream package gets from find_package(catkin REQUIRED COMPONENTS sparse_nav): the
# public headers (include/ and the generated services), the libraries, and the dependencies of
# the public headers: the ROS packages (include/sparse_nav/ros), Eigen and tsl-robin-map
# (header-only, include/sparse_nav/core). CGAL, zlib and libpng are used only inside the
# libraries' sources, which link them themselves.
get_target_property(TSL_ROBIN_MAP_INCLUDE_DIRS tsl::robin_map INTERFACE_INCLUDE_DIRECTORIES)
catkin_package(
  INCLUDE_DIRS include
  LIBRARIES sparse_nav_core sparse_nav_planner sparse_nav_io sparse_nav_ros sparse_nav_nodelets
  CATKIN_DEPENDS ${SPARSE_NAV_CATKIN_COMPONENTS} message_runtime
  DEPENDS EIGEN3 TSL_ROBIN_MAP
)

# --- the ROS-free core, one folder per concept (include/sparse_nav/core/<concept>, src/core/<concept>):
# common, eval, slam, slam/backend, slam3d, control, sim in sparse_nav_core (Eigen, robin-map, std);
# planner in sparse_nav_planner, the only library that compiles against CGAL. Headers beside the
# sources in src/core/<concept> are implementation details, not installed.
file(GLOB_RECURSE CORE_SOURCES CONFIGURE_DEPENDS src/core/*.cpp)
file(GLOB_RECURSE PLANNER_SOURCES CONFIGURE_DEPENDS src/core/planner/*.cpp)
list(REMOVE_ITEM CORE_SOURCES ${PLANNER_SOURCES})
add_library(sparse_nav_core ${CORE_SOURCES})
target_include_directories(sparse_nav_core PUBLIC include)
target_link_libraries(sparse_nav_core PUBLIC Eigen3::Eigen tsl::robin_map)
set_target_properties(sparse_nav_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(sparse_nav_planner ${PLANNER_SOURCES})
target_include_directories(sparse_nav_planner PRIVATE src)
target_link_libraries(sparse_nav_planner PUBLIC sparse_nav_core PRIVATE CGAL::CGAL)
set_target_properties(sparse_nav_planner PROPERTIES POSITION_INDEPENDENT_CODE ON)

# --- sparse_nav_io: file formats (CARMEN logs, exp1.dat, map file, PNG/PGM/PCD/TUM) ---
file(GLOB IO_SOURCES CONFIGURE_DEPENDS src/io/*.cpp)
add_library(sparse_nav_io ${IO_SOURCES})
# planner: the planner map loader builds the free mask (io/planner_map).
target_link_libraries(sparse_nav_io PUBLIC sparse_nav_planner ZLIB::ZLIB PNG::PNG)
set_target_properties(sparse_nav_io PROPERTIES POSITION_INDEPENDENT_CODE ON)

# --- sparse_nav_ros: message conversions and parameter loading (the only ROS-aware headers) ---
file(GLOB ROS_SOURCES CONFIGURE_DEPENDS src/ros/*.cpp)
add_library(sparse_nav_ros ${ROS_SOURCES})
target_include_directories(sparse_nav_ros SYSTEM PUBLIC ${catkin_INCLUDE_DIRS})
target_link_libraries(sparse_nav_ros PUBLIC sparse_nav_io ${catkin_LIBRARIES})
set_target_properties(sparse_nav_ros PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_dependencies(sparse_nav_ros ${catkin_EXPORTED_TARGETS} ${PROJECT_NAME}_generate_messages_cpp)

# --- sparse_nav_nodelets: one file per nodelet, registered in nodelets.xml ---
file(GLOB NODELET_SOURCES CONFIGURE_DEPENDS src/nodelets/*.cpp)
add_library(sparse_nav_nodelets ${NODELET_SOURCES})
# io: Slam saves and loads map files; the simulator reads map_server worlds.
target_link_libraries(sparse_nav_nodelets PUBLIC sparse_nav_ros sparse_nav_io)
add_dependencies(sparse_nav_nodelets ${catkin_EXPORTED_TARGETS} ${PROJECT_NAME}_generate_messages_cpp)

# --- tools ---
file(GLOB OFFLINE_SOURCES CONFIGURE_DEPENDS src/tools/sparse_nav_offline/*.cpp)
add_executable(sparse_nav_offline ${OFFLINE_SOURCES})
# sparse_nav_ros: rosbag input goes through the nodelets' conversions (no roscore needed).
target_link_libraries(sparse_nav_offline PRIVATE sparse_nav_io sparse_nav_ros ${catkin_LIBRARIES})
set_target_properties(sparse_nav_offline PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# carmen_to_bag: CARMEN/exp1 log -> rosbag (rosbag_storage, no roscore); shares the CLI's parser.
file(GLOB CARMEN_TO_BAG_SOURCES CONFIGURE_DEPENDS src/tools/carmen_to_bag/*.cpp)
add_executable(carmen_to_bag ${CARMEN_TO_BAG_SOURCES} src/tools/sparse_nav_offline/args.cpp)
target_link_libraries(carmen_to_bag PRIVATE sparse_nav_io sparse_nav_ros ${catkin_LIBRARIES})
set_target_properties(carmen_to_bag PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# pcd_to_bag: a folder of PCD scans -> a rosbag of PointCloud2 (map3d BAG, slam3d.launch).
add_executable(pcd_to_bag src/tools/pcd_to_bag/main.cpp src/tools/sparse_nav_offline/args.cpp)
target_link_libraries(pcd_to_bag PRIVATE sparse_nav_io sparse_nav_ros ${catkin_LIBRARIES})
set_target_properties(pcd_to_bag PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# nav_benchmark: the closed-loop benchmark's driver (bench/closed_loop.launch), in libexec.
add_executable(nav_benchmark src/tools/nav_benchmark/main.cpp src/tools/nav_benchmark/world_clearance.cpp)
target_link_libraries(nav_benchmark PRIVATE sparse_nav_io sparse_nav_ros ${catkin_LIBRARIES})
set_target_properties(nav_benchmark PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})

# bag_player: replays a bag into the nodelets with flow control (launch/offline_mapping.launch);
# in the package's libexec directory, where roslaunch looks for type="bag_player".
file(GLOB BAG_PLAYER_SOURCES CONFIGURE_DEPENDS src/tools/bag_player/*.cpp)
add_executable(bag_player ${BAG_PLAYER_SOURCES})
target_link_libraries(bag_player PRIVATE sparse_nav_io sparse_nav_ros ${catkin_LIBRARIES})
add_dependencies(bag_player ${PROJECT_NAME}_generate_messages_cpp)
set_target_properties(bag_player PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})

# --- install space (catkin layout): cmake --install build [--prefix DIR], or make install ---
# scripts/install_test.sh installs into a temporary prefix and builds test/downstream against it.
install(TARGETS sparse_nav_core sparse_nav_planner sparse_nav_io sparse_nav_ros sparse_nav_nodelets
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
# The public headers (src/core/<concept>/*.hpp stay private); the generated service headers are installed
# beside them by generate_messages().
install(DIRECTORY include/sparse_nav/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION}
  FILES_MATCHING PATTERN "*.hpp")
# The tools in the package's libexec directory: rosrun sparse_nav sparse_nav_offline ..., and
# type="bag_player" in launch/offline_mapping.launch.
install(TARGETS sparse_nav_offline carmen_to_bag pcd_to_bag bag_player nav_benchmark
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(FILES nodelets.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY launch config rviz DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
# data/: only what the launch files use, the demo flat (sim.launch and simulator.launch load
# data/worlds/flat.yaml + flat.pgm; flat.map is the README's map:= for localization, 58 KB) and
# its sources. The Intel logs and bags (3.5 MB) are inputs of scripts/demo.sh and the tests, read
# from the source tree; they are not installed.
install(FILES data/worlds/flat.yaml data/worlds/flat.pgm data/worlds/flat.map
  data/worlds/SOURCES.md DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/data/worlds)

# --- benchmarks (bench/*.cpp, one executable each) ---
# bench/*_micro.cpp are Google Benchmark programs (skipped when libbenchmark-dev is missing);
# the others are plain dataset benchmarks. SPARSE_NAV_BENCH=OFF skips them all (the sanitizer
# build, scripts/sanitize.sh).
option(SPARSE_NAV_BENCH "Build the benchmarks in bench/" ON)
if(SPARSE_NAV_BENCH)
  find_package(benchmark QUIET)
  if(NOT benchmark_FOUND)
    message(STATUS "sparse_nav: Google Benchmark not found: bench/*_micro.cpp not built "
      "(apt-get install libbenchmark-dev)")
  endif()
  file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS bench/*.cpp)
else()
  set(BENCH_SOURCES "")
endif()
foreach(src ${BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  if(name MATCHES "_micro$" AND NOT benchmark_FOUND)
    continue()
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE sparse_nav_io)
  target_include_directories(${name} PRIVATE src)  # planner internals (site_index, path_shortcut)
  if(name MATCHES "_micro$")
    target_link_libraries(${name} PRIVATE benchmark::benchmark_main)
  endif()
  # bench/ros_*.cpp load the nodelets in-process (needs a ROS master, see bench/ros_overhead.sh).
  if(name MATCHES "^ros_")
    target_link_libraries(${name} PRIVATE sparse_nav_ros)
    add_dependencies(${name} sparse_nav_nodelets)
  endif()
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endforeach()

# --- tests: test/core and test/io are gtests without roscore (one executable per file) ---
if(CATKIN_ENABLE_TESTING)
  file(GLOB_RECURSE GTEST_SOURCES CONFIGURE_DEPENDS test/core/*_test.cpp test/io/*_test.cpp)
  foreach(src ${GTEST_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    catkin_add_gtest(${name} ${src} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} sparse_nav_io gtest_main)
    # test/core: the shared fixtures (synthetic worlds); src: the planner's internal headers.
    target_include_directories(${name} PRIVATE test/core src)
    target_compile_definitions(${name} PRIVATE SPARSE_NAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endforeach()

  # test/ros: conversions without roscore; the nodelet pipeline as a rostest (one manager).
  catkin_add_gtest(conversions_test test/ros/conversions_test.cpp)
  target_link_libraries(conversions_test sparse_nav_ros gtest_main)
  catkin_add_gtest(cloud3_conversions_test test/ros/cloud3_conversions_test.cpp)
  target_link_libraries(cloud3_conversions_test sparse_nav_ros gtest_main)
  catkin_add_gtest(scan_messages_test test/ros/scan_messages_test.cpp)
  target_link_libraries(scan_messages_test sparse_nav_ros sparse_nav_io gtest_main)
  # Stamp arithmetic that never throws, and the callbacks' exception guard (issue 17).
  catkin_add_gtest(time_math_test test/ros/time_math_test.cpp)
  target_link_libraries(time_math_test sparse_nav_ros gtest_main)
  catkin_add_gtest(callback_guard_test test/ros/callback_guard_test.cpp)
  target_link_libraries(callback_guard_test sparse_nav_ros gtest_main)
  catkin_add_gtest(tf_wait_test test/ros/tf_wait_test.cpp)
  target_link_libraries(tf_wait_test sparse_nav_ros gtest_main)

  # Every gtest without roscore (not the rostests): the target `gtests` builds only them and the
  # libraries they link, and build/gtests.txt lists their executables (scripts/sanitize.sh).
  set(SPARSE_NAV_GTESTS conversions_test cloud3_conversions_test scan_messages_test
    time_math_test callback_guard_test tf_wait_test)
  foreach(src ${GTEST_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    list(APPEND SPARSE_NAV_GTESTS ${name})
  endforeach()
  add_custom_target(gtests DEPENDS ${SPARSE_NAV_GTESTS})
  set(gtest_files "")
  foreach(name ${SPARSE_NAV_GTESTS})
    string(APPEND gtest_files "$<TARGET_FILE:${name}>\n")
  endforeach()
  file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/gtests.txt CONTENT "${gtest_files}")
  # Every test/ros/NAME.test with a test/ros/NAME_test.cpp is a rostest (nodelets in one manager).
  file(GLOB ROSTEST_LAUNCH_FILES CONFIGURE_DEPENDS test/ros/*.test)
  foreach(launch ${ROSTEST_LAUNCH_FILES})
    get_filename_component(name ${launch} NAME_WE)
    add_rostest_gtest(${name}_test ${launch} test/ros/${name}_test.cpp)
    target_link_libraries(${name}_test sparse_nav_ros sparse_nav_io)
    # For data beside the repository (../shared), used when present (slam3d_test).
    target_compile_definitions(${name}_test PRIVATE SPARSE_NAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    add_dependencies(${name}_test sparse_nav_nodelets ${PROJECT_NAME}_generate_messages_cpp)
  endforeach()

  # The offline tool end to end (exit codes, output files), as a shell script writing JUnit XML.
  catkin_run_tests_target("tools" offline_tool_test "offline_tool_test.xml"
    COMMAND "bash ${PROJECT_SOURCE_DIR}/test/tools/offline_tool_test.sh ${CMAKE_BINARY_DIR}/bin/sparse_nav_offline ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/offline_tool_test.xml"
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    DEPENDENCIES sparse_nav_offline carmen_to_bag)

  # map3d and eval --se3 end to end on synthetic PCD scans, same style.
  catkin_run_tests_target("tools" map3d_tool_test "map3d_tool_test.xml"
    COMMAND "bash ${PROJECT_SOURCE_DIR}/test/tools/map3d_tool_test.sh ${CMAKE_BINARY_DIR}/bin/sparse_nav_offline ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/map3d_tool_test.xml"
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    DEPENDENCIES sparse_nav_offline pcd_to_bag)

  # launch/offline_mapping.launch end to end (bag_player + nodelets, its own master), same style.
  catkin_run_tests_target("tools" offline_mapping_test "offline_mapping_test.xml"
    COMMAND "bash ${PROJECT_SOURCE_DIR}/test/tools/offline_mapping_test.sh ${CMAKE_BINARY_DIR}/bin ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/offline_mapping_test.xml"
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    DEPENDENCIES sparse_nav_offline carmen_to_bag bag_player sparse_nav_nodelets)

  # The README's "Move to the fridge!" commands, literally (roslaunch, rosservice, rostopic).
  catkin_run_tests_target("tools" readme_fridge_test "readme_fridge_test.xml"
    COMMAND "bash ${PROJECT_SOURCE_DIR}/test/tools/readme_fridge_test.sh ${CATKIN_DEVEL_PREFIX} ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/readme_fridge_test.xml"
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    DEPENDENCIES sparse_nav_nodelets ${PROJECT_NAME}_generate_messages_py)

  # Each rviz config opened under Xvfb: it loads without errors and its window spans the screen.
  catkin_run_tests_target("tools" rviz_load_test "rviz_load_test.xml"
    COMMAND "bash ${PROJECT_SOURCE_DIR}/test/tools/rviz_load_test.sh ${CATKIN_DEVEL_PREFIX} ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/rviz_load_test.xml"
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    DEPENDENCIES sparse_nav_nodelets)
endif()

# --- libFuzzer targets (fuzz/CMakeLists.txt; clang only, its own build dir: scripts/fuzz.sh) ---
option(SPARSE_NAV_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)
if(SPARSE_NAV_FUZZ)
  add_subdirectory(fuzz)
endif()
