cmake_minimum_required(VERSION 3.25)
project(decal VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
add_compile_options(-Wall -Wextra)
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(DECAL_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(DECAL_BUILD_TESTS "Build the unit tests and register the CTest suite" ON)
if(DECAL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc calib3d imgcodecs aruco)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
if(DECAL_BUILD_TESTS)
  find_package(Catch2 REQUIRED)
endif()
find_package(nlohmann_json 3.11 REQUIRED)
find_package(ZLIB REQUIRED)  # zlib1g-dev, a dependency of libopencv-dev: gzip of --maps FILE.gz
find_path(MRCAL_INCLUDE_DIR mrcal/mrcal.h REQUIRED)
find_library(MRCAL_LIBRARY mrcal REQUIRED)

# core/: the library everything else uses. Shared, so that decal and the module it dlopens
# (decal_validate) share one copy of it, and because core/plugin.cc finds decal's modules
# (decal_imageio, decal_validate) in the directory of libdecal_core.so. The camera models are
# listed explicitly in core/camera/registry.h.
file(GLOB_RECURSE DECAL_CORE_SOURCES CONFIGURE_DEPENDS core/*.cc)
add_library(decal_core SHARED ${DECAL_CORE_SOURCES})
target_include_directories(decal_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${OpenCV_INCLUDE_DIRS})
# Not opencv_imgcodecs: Debian's pulls in GDAL and ~140 libraries (~0.08 s CPU at every
# process start). Image files go through the module below, dlopen-ed by core/imaging/image_io.cc.
target_link_libraries(decal_core PUBLIC opencv_core opencv_imgproc opencv_calib3d Eigen3::Eigen NLopt::nlopt
                      nlohmann_json::nlohmann_json
                      ${CMAKE_DL_LIBS})
# aruco (ChArUco detection, core/imaging/charuco.cc) adds only features2d and flann to the
# libraries every process loads (below the noise of 400 starts, < 0.5 ms each): linked, not dlopen-ed.
target_link_libraries(decal_core PRIVATE opencv_aruco)
target_link_libraries(decal_core PRIVATE ZLIB::ZLIB)
add_library(decal_imageio MODULE imageio/decal_imageio.cc)
target_include_directories(decal_imageio PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(decal_imageio PRIVATE opencv_core opencv_imgcodecs)
add_dependencies(decal_core decal_imageio)
target_compile_definitions(decal_core PUBLIC DECAL_VERSION="${PROJECT_VERSION}")

# validate/: comparison with mrcal.
file(GLOB_RECURSE DECAL_VALIDATE_SOURCES CONFIGURE_DEPENDS validate/*.cc)
if(DECAL_VALIDATE_SOURCES)
  add_library(decal_validate SHARED ${DECAL_VALIDATE_SOURCES})
  target_include_directories(decal_validate PUBLIC ${MRCAL_INCLUDE_DIR})
  target_link_libraries(decal_validate PUBLIC decal_core ${MRCAL_LIBRARY} PRIVATE nlohmann_json::nlohmann_json)
else()  # until validate/ has sources
  add_library(decal_validate INTERFACE)
  target_include_directories(decal_validate INTERFACE ${MRCAL_INCLUDE_DIR})
  target_link_libraries(decal_validate INTERFACE decal_core ${MRCAL_LIBRARY})
endif()

# splined/: the least squares of the splined .cameramodel export on libmrcal, dlopen-ed by
# core/calibrate/splined_fit.cc only when a spline is written.
add_library(decal_splined MODULE splined/splined_fit.cc)
target_include_directories(decal_splined PRIVATE ${MRCAL_INCLUDE_DIR})
target_link_libraries(decal_splined PRIVATE decal_core ${MRCAL_LIBRARY})

# tool/: the decal executable, one file per sub-command.
file(GLOB DECAL_TOOL_SOURCES CONFIGURE_DEPENDS tool/*.cc)
add_executable(decal ${DECAL_TOOL_SOURCES})
# Not linked with decal_validate: `decal validate` dlopen-s it (core/os/plugin.h), so that mrcal
# and its ~30 libraries are not loaded by every other command (~12 ms CPU per start).
target_link_libraries(decal PRIVATE decal_core nlohmann_json::nlohmann_json)
target_include_directories(decal PRIVATE ${MRCAL_INCLUDE_DIR})
add_dependencies(decal decal_validate decal_splined)

# bench/: small C++ helpers used by the benchmark scripts.
file(GLOB DECAL_BENCH_SOURCES CONFIGURE_DEPENDS bench/*.cc)
foreach(src ${DECAL_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE decal_core decal_validate)
endforeach()
target_sources(opencv_calibrate PRIVATE tool/args.cc)  # its --board and --spacing texts

# tests/ (not indented down to the matching endif)
if(DECAL_BUILD_TESTS)
enable_testing()
include(Catch)
file(GLOB_RECURSE DECAL_TEST_SOURCES CONFIGURE_DEPENDS tests/*_test.cc)
# tool/args.cc: the argument parser's own tests (tests/tool/).
add_executable(decal_tests ${DECAL_TEST_SOURCES} tool/args.cc)
target_include_directories(decal_tests PRIVATE tests)
target_link_libraries(decal_tests PRIVATE decal_core decal_validate opencv_imgcodecs opencv_aruco nlohmann_json::nlohmann_json
                      Catch2::Catch2WithMain)
target_compile_definitions(decal_tests PRIVATE
  DECAL_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}" DECAL_BINARY="$<TARGET_FILE:decal>")
add_dependencies(decal_tests decal)
# tool/'s report and batch summary formatters: the figure table's tests (tests/calibrate/figures_test.cc).
target_sources(decal_tests PRIVATE tool/calibrate_report.cc tool/batch_summary.cc)
# The rendered ChArUco images of tests/cli/charuco.sh (found next to the decal binary).
add_executable(render_charuco tests/support/render_charuco.cc)
target_include_directories(render_charuco PRIVATE tests)
target_link_libraries(render_charuco PRIVATE decal_core opencv_aruco opencv_imgcodecs)
add_dependencies(decal_tests render_charuco)
catch_discover_tests(decal_tests)

# End-to-end CLI tests: each tests/cli/*.sh gets the decal binary and the source dir.
file(GLOB DECAL_CLI_TESTS CONFIGURE_DEPENDS tests/cli/*.sh)
foreach(script ${DECAL_CLI_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME cli.${name} COMMAND bash ${script} $<TARGET_FILE:decal> ${CMAKE_CURRENT_SOURCE_DIR})
endforeach()
# tests/cli/install.sh installs this build tree with this cmake.
set_tests_properties(cli.install PROPERTIES ENVIRONMENT "CMAKE=${CMAKE_COMMAND}")

# docs/cli.md is scripts/gen-cli-doc.sh's output for the built binary.
add_test(NAME docs.cli_fresh COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check-cli-doc.sh
         $<TARGET_FILE:decal> ${CMAKE_CURRENT_SOURCE_DIR})
# The layer table of docs/architecture.md holds for every include; and its checker catches
# planted violations (in a temporary copy of the tree).
add_test(NAME layers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check-layers.sh ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME layers.checker COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/scripts/check_layers_test.sh ${CMAKE_CURRENT_SOURCE_DIR})
endif()

# Installed layout: bin/decal, and lib/decal/ holding libdecal_core.so with the modules it
# dlopens from its own directory (libdecal_imageio.so, libdecal_validate.so, libdecal_splined.so).
include(GNUInstallDirs)
set(DECAL_INSTALL_LIBDIR ${CMAKE_INSTALL_LIBDIR}/decal)
file(RELATIVE_PATH DECAL_BIN_TO_LIB /${CMAKE_INSTALL_BINDIR} /${DECAL_INSTALL_LIBDIR})
set_target_properties(decal PROPERTIES INSTALL_RPATH "$ORIGIN/${DECAL_BIN_TO_LIB}")
install(TARGETS decal RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(lib decal_core decal_imageio decal_validate decal_splined)
  get_target_property(type ${lib} TYPE)
  if(NOT type STREQUAL "INTERFACE_LIBRARY")
    set_target_properties(${lib} PROPERTIES INSTALL_RPATH "$ORIGIN")
    install(TARGETS ${lib} LIBRARY DESTINATION ${DECAL_INSTALL_LIBDIR})
  endif()
endforeach()
