cmake_minimum_required(VERSION 3.16)
project(sinew VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Debian builds Simbody without NDEBUG and its State classes change layout with that flag, so
# every build type here keeps NDEBUG undefined (model/simbody_guard.h refuses it at compile time).
# Eigen's own range checks would then be on: EIGEN_NO_DEBUG turns just those off.
set(CMAKE_CXX_FLAGS_RELEASE "-O2")
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -g")
add_compile_definitions(EIGEN_NO_DEBUG)
add_compile_options(-Wall -Wextra)

option(SINEW_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(SINEW_SANITIZE)
  # GCC 12 reports -Wmaybe-uninitialized false positives inside libstdc++'s <regex> under ASan
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
                      -Wno-maybe-uninitialized)
  add_link_options(-fsanitize=address,undefined)
endif()

# tests/fuzz (clang only, a separate build: scripts/test --fuzz): every library instrumented for
# libFuzzer's coverage, with address and undefined-behaviour checks that abort on the first error
option(SINEW_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only)" OFF)
if(SINEW_FUZZ)
  # -O1 and line tables only: stack traces with file:line, at a third of the compile time of -O2 -g
  set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O1")
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -gline-tables-only)
  add_link_options(-fsanitize=address,undefined)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_package(Simbody REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(NLopt REQUIRED)
find_package(SUNDIALS REQUIRED)
find_package(tinyxml2 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

# Each folder is one library; sources are globbed so adding a file needs no edit here.
function(sinew_library name)
  cmake_parse_arguments(ARG "" "" "DIRS;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  set(srcs)
  foreach(dir ${ARG_DIRS})
    file(GLOB dir_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${dir}/*.cpp)
    list(APPEND srcs ${dir_srcs})
  endforeach()
  if(srcs)
    add_library(${name} STATIC ${srcs})
    # position-independent so the Python extension (python/) can link the same libraries
    set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR})
    target_link_libraries(${name} PUBLIC ${ARG_PUBLIC_LIBS} PRIVATE ${ARG_PRIVATE_LIBS})
  else()  # a folder whose code is all in headers so far
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${CMAKE_SOURCE_DIR})
    target_link_libraries(${name} INTERFACE ${ARG_PUBLIC_LIBS})
  endif()
endfunction()

# base/: errors, text and number helpers, units, the spline, the XML helpers, the parallel loop:
# what every other folder may use.
sinew_library(sinew_base DIRS base PUBLIC_LIBS Eigen3::Eigen tinyxml2::tinyxml2)
# capture/io and capture/signal: time series files and signal processing, no model needed.
sinew_library(sinew_data DIRS capture/io capture/signal PUBLIC_LIBS sinew_base Eigen3::Eigen)
sinew_library(sinew_model DIRS model
  PUBLIC_LIBS ${Simbody_LIBRARIES} Eigen3::Eigen sinew_base sinew_data PRIVATE_LIBS yaml-cpp tinyxml2::tinyxml2)
target_include_directories(sinew_model SYSTEM PUBLIC ${Simbody_INCLUDE_DIR})
# the wrap constructions run in Eigen's forward-mode scalar: at -O2 its six-wide derivative loops
# stay out of line, several times slower (issue 15, README "Wrapping"); EIGEN_NO_DEBUG is global
set_source_files_properties(model/wrap_path.cpp PROPERTIES COMPILE_OPTIONS "-O3")
sinew_library(sinew_capture DIRS capture PUBLIC_LIBS sinew_model sinew_data PRIVATE_LIBS yaml-cpp)
# Simbody's SimTKmath exports an old copy of SUNDIALS' N_Vector functions (N_VNew_Serial, ...)
# under the same names. Every executable puts the SUNDIALS libraries ahead of everything on its
# link line (as link options, which precede the objects) and keeps them needed, so the dynamic
# linker binds those names to SUNDIALS 6. tests/problems/forward_dynamics_test.cpp fails if not.
set(SINEW_SUNDIALS_LIBS SUNDIALS::cvodes_shared SUNDIALS::nvecserial_shared SUNDIALS::generic_shared
    SUNDIALS::sunlinsoldense_shared SUNDIALS::sunlinsolband_shared SUNDIALS::sunmatrixdense_shared
    SUNDIALS::sunmatrixband_shared)
function(sinew_sundials_first target)
  set(files)
  foreach(lib ${SINEW_SUNDIALS_LIBS})
    list(APPEND files "$<TARGET_FILE:${lib}>")
  endforeach()
  target_link_options(${target} PRIVATE "LINKER:--no-as-needed" ${files} "LINKER:--as-needed")
endfunction()
sinew_library(sinew_solvers DIRS solvers
  PUBLIC_LIBS sinew_base Eigen3::Eigen
  PRIVATE_LIBS PkgConfig::IPOPT NLopt::nlopt ${SINEW_SUNDIALS_LIBS} Threads::Threads)
sinew_library(sinew_problems DIRS problems
  PUBLIC_LIBS sinew_model sinew_capture sinew_solvers Threads::Threads)

# server/: the browser viewer's web server (civetweb) and what it streams. Debian's civetweb CMake
# package names a /usr/bin/civetweb it does not install, so the library is found directly.
find_path(CIVETWEB_INCLUDE_DIR civetweb.h)
find_library(CIVETWEB_LIBRARY civetweb)
if(NOT CIVETWEB_INCLUDE_DIR OR NOT CIVETWEB_LIBRARY)
  message(FATAL_ERROR "civetweb not found: install libcivetweb-dev (scripts/setup)")
endif()
sinew_library(sinew_server DIRS server
  PUBLIC_LIBS sinew_problems nlohmann_json::nlohmann_json PRIVATE_LIBS ${CIVETWEB_LIBRARY})
target_include_directories(sinew_server SYSTEM PRIVATE ${CIVETWEB_INCLUDE_DIR})

# the commands are a library too, so the Python extension runs the very same code as `sinew`
file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/app/*.cpp)
list(REMOVE_ITEM app_srcs ${CMAKE_SOURCE_DIR}/app/main.cpp)
add_library(sinew_app STATIC ${app_srcs})
set_target_properties(sinew_app PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(sinew_app PUBLIC sinew_server sinew_problems sinew_capture sinew_model sinew_solvers
  nlohmann_json::nlohmann_json CLI11::CLI11 yaml-cpp)
target_compile_definitions(sinew_app PRIVATE SINEW_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_executable(sinew ${CMAKE_SOURCE_DIR}/app/main.cpp)
target_link_libraries(sinew PRIVATE sinew_app)
sinew_sundials_first(sinew)
target_compile_definitions(sinew_model PRIVATE SINEW_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

enable_testing()
add_subdirectory(tests)
option(SINEW_PYTHON "Build the Python extension (python/)" ON)
if(SINEW_PYTHON)
  add_subdirectory(python)
endif()
option(SINEW_BENCH "Build the benchmarks" ON)
if(SINEW_BENCH)
  add_subdirectory(bench)
endif()
