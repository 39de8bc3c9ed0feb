# libFuzzer targets (SPARSE_NAV_FUZZ=ON, clang only), built and run by scripts/fuzz.sh:
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DSPARSE_NAV_FUZZ=ON
#   cmake --build build-fuzz --target fuzzers
# Each target compiles the io sources it exercises with the fuzzer's coverage instrumentation,
# ASan and UBSan (not the sparse_nav_io library of the normal build, which has neither), into
# build-fuzz/fuzz/fuzz_<name>. A new fuzz/fuzz_<name>.cpp needs its sparse_nav_add_fuzzer() here.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SPARSE_NAV_FUZZ needs clang (-fsanitize=fuzzer): configure with "
    "-DCMAKE_CXX_COMPILER=clang++ (got ${CMAKE_CXX_COMPILER_ID})")
endif()

add_custom_target(fuzzers)
set(SPARSE_NAV_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
  -fno-omit-frame-pointer -O1 -g)

# sparse_nav_add_fuzzer(NAME SOURCES src/io/a.cpp ... [LIBS lib...]): fuzz/fuzz_NAME.cpp plus
# SOURCES (relative to the repository root), linked with LIBS.
function(sparse_nav_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  set(target fuzz_${name})
  list(TRANSFORM ARG_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/)
  add_executable(${target} ${CMAKE_CURRENT_SOURCE_DIR}/${target}.cpp ${ARG_SOURCES})
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/include)
  target_compile_options(${target} PRIVATE ${SPARSE_NAV_FUZZ_FLAGS})
  target_link_options(${target} PRIVATE ${SPARSE_NAV_FUZZ_FLAGS})
  target_link_libraries(${target} PRIVATE Eigen3::Eigen tsl::robin_map ${ARG_LIBS})
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  add_dependencies(fuzzers ${target})
endfunction()

sparse_nav_add_fuzzer(log_parser
  SOURCES src/io/line_source.cpp src/io/log_reader.cpp src/io/carmen_log.cpp src/io/exp1_log.cpp
          src/io/number_format.cpp
  LIBS ZLIB::ZLIB)
sparse_nav_add_fuzzer(map_file
  SOURCES src/io/map_file.cpp src/io/map_file_graph.cpp src/io/crc32.cpp src/io/atomic_file.cpp)
sparse_nav_add_fuzzer(pcd_reader
  SOURCES src/io/pcd_reader.cpp src/io/pcd.cpp src/io/number_format.cpp src/io/atomic_file.cpp)
sparse_nav_add_fuzzer(places
  SOURCES src/io/places.cpp src/io/number_format.cpp src/io/atomic_file.cpp)

# Every fuzz/fuzz_*.cpp must be a target above (scripts/fuzz.sh runs them all).
file(GLOB FUZZ_TARGET_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src ${FUZZ_TARGET_SOURCES})
  get_filename_component(target ${src} NAME_WE)
  if(NOT TARGET ${target})
    message(FATAL_ERROR "fuzz/${target}.cpp has no sparse_nav_add_fuzzer() in fuzz/CMakeLists.txt")
  endif()
endforeach()
# The list scripts/fuzz.sh runs: one "name path" line per target.
set(fuzz_list "")
foreach(src ${FUZZ_TARGET_SOURCES})
  get_filename_component(target ${src} NAME_WE)
  string(REGEX REPLACE "^fuzz_" "" name ${target})
  string(APPEND fuzz_list "${name} $<TARGET_FILE:${target}>\n")
endforeach()
file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/fuzzers.txt CONTENT "${fuzz_list}")
