# python/: the `_sinew` extension module behind the `sinew` Python package (../sinew/).
# Built for Debian's /usr/bin/python3 (the one with numpy, pytest and dask), whatever python3 comes
# first on PATH; the module lands in build/python/, where sinew/__init__.py looks for it.
set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python the extension is built for")
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG REQUIRED)

# NO_EXTRAS: no LTO or stripping, so the extension runs exactly the code the command runs
pybind11_add_module(_sinew NO_EXTRAS ${CMAKE_CURRENT_SOURCE_DIR}/sinew_module.cpp)
target_link_libraries(_sinew PRIVATE sinew_app)
sinew_sundials_first(_sinew)
set_target_properties(_sinew PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)

# pytest through CTest: the bindings against the command, the batch runner on a LocalCluster
add_test(NAME python_tests
  COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(python_tests PROPERTIES
  ENVIRONMENT "SINEW_BUILD_DIR=${CMAKE_BINARY_DIR}" TIMEOUT 600 LABELS slow)
