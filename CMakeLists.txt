cmake_minimum_required(VERSION 3.16)
project(mftyre VERSION 0.1.0 LANGUAGES C
        DESCRIPTION "Magic Formula tyre model (MF 5.2/6.1/6.2) with an ODE wheel binding")

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(MFT_TOP_LEVEL ON)
else()
  set(MFT_TOP_LEVEL OFF)
endif()

option(MFT_BUILD_TESTS "Build the tests" ${MFT_TOP_LEVEL})
option(MFT_BUILD_DEMOS "Build the command-line programs" ${MFT_TOP_LEVEL})
option(MFT_WITH_ODE "Build the ODE wheel binding (needs ODE, double precision)" ON)
option(MFT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MFT_TSAN "Build with ThreadSanitizer (not together with MFT_SANITIZE)" OFF)
option(MFT_FUZZ "Build the libFuzzer targets (clang only)" OFF)
if(CMAKE_BUILD_TYPE STREQUAL "Debug")
  set(MFT_ASSERTS_DEFAULT ON)
else()
  set(MFT_ASSERTS_DEFAULT OFF)
endif()
option(MFT_ASSERTS "Check programming errors with MFT_ASSERT (file:line, abort)" ${MFT_ASSERTS_DEFAULT})
option(BUILD_SHARED_LIBS "Build shared libraries" OFF)
if(NOT MFT_TOP_LEVEL)
  mark_as_advanced(MFT_BUILD_TESTS MFT_BUILD_DEMOS MFT_WITH_ODE MFT_SANITIZE MFT_TSAN MFT_FUZZ
    MFT_ASSERTS)
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_C_VISIBILITY_PRESET hidden)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# Warnings for our own targets; errors only where CMAKE_COMPILE_WARNING_AS_ERROR is set (CI).
add_library(mft_warnings INTERFACE)
target_compile_options(mft_warnings INTERFACE
  $<$<C_COMPILER_ID:GNU,Clang,AppleClang>:-Wall -Wextra -Wshadow -Wstrict-prototypes
  -Wmissing-prototypes -Wpointer-arith -Wformat=2 -Wundef -Wvla>)
# Reproducible floating point: no fused multiply-add contraction (matches MFeval bit for bit
# more often and gives the same numbers on every machine).
target_compile_options(mft_warnings INTERFACE $<$<C_COMPILER_ID:GNU,Clang,AppleClang>:-ffp-contract=off>)
if(MFT_ASSERTS)
  target_compile_definitions(mft_warnings INTERFACE MFT_ENABLE_ASSERT)
endif()
if(MFT_SANITIZE)
  target_compile_options(mft_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  target_link_options(mft_warnings INTERFACE -fsanitize=address,undefined)
endif()
if(MFT_TSAN)
  target_compile_options(mft_warnings INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(mft_warnings INTERFACE -fsanitize=thread)
endif()

# ---- tyre core (no ODE) -------------------------------------------------------------------------
file(GLOB MFT_CORE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/core/*.c)
add_library(mftyre ${MFT_CORE_SOURCES})
add_library(mftyre::mftyre ALIAS mftyre)
target_include_directories(mftyre PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${PROJECT_SOURCE_DIR}/src/core)
target_compile_definitions(mftyre PRIVATE MFT_BUILDING)
if(BUILD_SHARED_LIBS)
  target_compile_definitions(mftyre PUBLIC MFT_SHARED)
endif()
find_library(MFT_LIBM m)
if(MFT_LIBM)
  target_link_libraries(mftyre PUBLIC ${MFT_LIBM})
  set(MFT_PC_LIBM "-lm")
endif()
target_link_libraries(mftyre PRIVATE $<BUILD_INTERFACE:mft_warnings>)
set_target_properties(mftyre PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
set(MFT_INSTALL_TARGETS mftyre)

# ---- ODE wheel binding ----------------------------------------------------------------------------
file(GLOB MFT_ODE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/ode/*.c)
if(MFT_WITH_ODE AND MFT_ODE_SOURCES)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
  # Debian's libode-dev is double precision; refuse anything else at configure time.
  include(CheckCSourceCompiles)
  set(CMAKE_REQUIRED_INCLUDES ${ODE_INCLUDE_DIRS})
  set(CMAKE_REQUIRED_DEFINITIONS ${ODE_CFLAGS_OTHER})
  check_c_source_compiles("#include <ode/ode.h>\n#ifndef dDOUBLE\n#error single\n#endif\nint main(void){return 0;}" MFT_ODE_IS_DOUBLE)
  if(NOT MFT_ODE_IS_DOUBLE)
    message(FATAL_ERROR "mftyre needs ODE built in double precision (dDOUBLE); this ODE is not")
  endif()
  add_library(mftyre_ode ${MFT_ODE_SOURCES})
  add_library(mftyre::mftyre_ode ALIAS mftyre_ode)
  target_include_directories(mftyre_ode PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${PROJECT_SOURCE_DIR}/src/ode ${PROJECT_SOURCE_DIR}/src/core)
  target_compile_definitions(mftyre_ode PRIVATE MFT_BUILDING)
  target_link_libraries(mftyre_ode PUBLIC mftyre PkgConfig::ODE PRIVATE $<BUILD_INTERFACE:mft_warnings>)
  set_target_properties(mftyre_ode PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
  list(APPEND MFT_INSTALL_TARGETS mftyre_ode)
  set(MFT_HAVE_ODE ON)
else()
  set(MFT_HAVE_ODE OFF)
endif()

# ---- vehicle, drivers, manoeuvres, metrics (on the ODE wheel binding) ------------------------------
file(GLOB MFT_VEHICLE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/vehicle/*.c)
if(MFT_HAVE_ODE AND MFT_VEHICLE_SOURCES)
  add_library(mftyre_vehicle ${MFT_VEHICLE_SOURCES})
  add_library(mftyre::mftyre_vehicle ALIAS mftyre_vehicle)
  target_include_directories(mftyre_vehicle PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${PROJECT_SOURCE_DIR}/src/vehicle ${PROJECT_SOURCE_DIR}/src/core)
  target_compile_definitions(mftyre_vehicle PRIVATE MFT_BUILDING)
  target_link_libraries(mftyre_vehicle PUBLIC mftyre_ode PRIVATE $<BUILD_INTERFACE:mft_warnings>)
  set_target_properties(mftyre_vehicle PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
  list(APPEND MFT_INSTALL_TARGETS mftyre_vehicle)
  set(MFT_HAVE_VEHICLE ON)
else()
  set(MFT_HAVE_VEHICLE OFF)
endif()

# ---- programs ------------------------------------------------------------------------------------
if(MFT_BUILD_DEMOS)
  add_subdirectory(demos)
endif()

# ---- tests ---------------------------------------------------------------------------------------
if(MFT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# ---- install -------------------------------------------------------------------------------------
install(TARGETS ${MFT_INSTALL_TARGETS} EXPORT mftyreTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/mftyre DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT mftyreTargets NAMESPACE mftyre:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mftyre)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/mftyreConfig.cmake.in
  ${PROJECT_BINARY_DIR}/mftyreConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mftyre)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/mftyreConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/mftyreConfig.cmake ${PROJECT_BINARY_DIR}/mftyreConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mftyre)
# Relocatable: the prefix is found from the .pc file's own place (pcfiledir), whatever
# CMAKE_INSTALL_LIBDIR is (lib, lib64, lib/x86_64-linux-gnu).
file(RELATIVE_PATH MFT_PC_TO_PREFIX "/prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/prefix")
string(REGEX REPLACE "/$" "" MFT_PC_TO_PREFIX "${MFT_PC_TO_PREFIX}")
configure_file(cmake/mftyre.pc.in ${PROJECT_BINARY_DIR}/mftyre.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/mftyre.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
if(MFT_HAVE_ODE)
  configure_file(cmake/mftyre_ode.pc.in ${PROJECT_BINARY_DIR}/mftyre_ode.pc @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/mftyre_ode.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endif()
install(DIRECTORY tyres/ DESTINATION ${CMAKE_INSTALL_DATADIR}/mftyre/tyres FILES_MATCHING PATTERN "*.tir" PATTERN "README.md")
