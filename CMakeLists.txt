cmake_minimum_required(VERSION 3.18)
project(illustrator LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python 3.10 COMPONENTS Interpreter Development.Module REQUIRED)
execute_process(
  COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)
find_package(Threads REQUIRED)

nanobind_add_module(_kernel NB_STATIC LTO illustrator/kernel/binding.cpp)
target_include_directories(_kernel PRIVATE illustrator/kernel)
target_link_libraries(_kernel PRIVATE Threads::Threads)
# -O3 for the clipping loops; no -ffast-math: the double-double arithmetic of the
# multiple-root refinement relies on exact IEEE rounding (TwoSum, FMA-based TwoProd).
# -fno-math-errno alone of its parts: nothing reads errno, and with it std::sqrt is one
# instruction instead of one with a test and a libm call for negative arguments (2% of
# the instructions a ray on four shared STEP files, callgrind; results bit-identical).
target_compile_options(_kernel PRIVATE -O3 -fno-math-errno -Wall -Wextra)
install(TARGETS _kernel LIBRARY DESTINATION illustrator)
