cmake_minimum_required(VERSION 3.16)
project(sparse_nav_downstream LANGUAGES CXX)

# A user's package: only what an installed sparse_nav exports (include dirs, libraries and the
# dependencies of its public headers), nothing from sparse_nav's source or build tree.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(catkin REQUIRED COMPONENTS sparse_nav)
catkin_package()

message(STATUS "downstream: sparse_nav_DIR=${sparse_nav_DIR}")
message(STATUS "downstream: sparse_nav_INCLUDE_DIRS=${sparse_nav_INCLUDE_DIRS}")
message(STATUS "downstream: sparse_nav_LIBRARIES=${sparse_nav_LIBRARIES}")

add_executable(downstream_check src/downstream_check.cpp)
target_include_directories(downstream_check SYSTEM PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(downstream_check PRIVATE ${catkin_LIBRARIES})
