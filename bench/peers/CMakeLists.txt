cmake_minimum_required(VERSION 3.16)
project(bezclip_peers CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2")
add_compile_options(-Wno-deprecated-declarations)

find_package(nlohmann_json 3 REQUIRED)
# OpenCASCADE: plain libraries, not the exported CMake targets (Debian's
# targets drag in libtbb.so, which only libtbb-dev provides).
find_path(OCCT_INCLUDE_DIR Standard_Version.hxx PATH_SUFFIXES opencascade REQUIRED)
set(OCCT_LIBS)
foreach(tk TKTopAlgo TKGeomAlgo TKBRep TKGeomBase TKG3d TKG2d TKMath TKernel)
  find_library(OCCT_${tk} NAMES ${tk} REQUIRED)
  list(APPEND OCCT_LIBS ${OCCT_${tk}})
endforeach()

# SISL (Debian's libsisl-dev ships only a static library and the header).
find_path(SISL_INCLUDE_DIR sisl.h REQUIRED)
find_library(SISL_LIBRARY NAMES sisl REQUIRED)
execute_process(COMMAND dpkg-query -W -f=\${Version} libsisl-dev
                OUTPUT_VARIABLE SISL_PKG_VERSION ERROR_QUIET)
string(REGEX REPLACE "[-+].*" "" SISL_PKG_VERSION "${SISL_PKG_VERSION}")
if(NOT SISL_PKG_VERSION)
  set(SISL_PKG_VERSION "unknown")
endif()

add_executable(occt_bench occt_bench.cpp)
target_include_directories(occt_bench PRIVATE ${OCCT_INCLUDE_DIR})
target_link_libraries(occt_bench PRIVATE nlohmann_json::nlohmann_json ${OCCT_LIBS})

add_executable(sisl_bench sisl_bench.cpp)
target_include_directories(sisl_bench PRIVATE ${SISL_INCLUDE_DIR})
target_compile_definitions(sisl_bench PRIVATE SISL_PKG_VERSION="${SISL_PKG_VERSION}")
target_link_libraries(sisl_bench PRIVATE nlohmann_json::nlohmann_json ${SISL_LIBRARY} m)
