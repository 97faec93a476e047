# The reduced-shell library: geometry, energy, equilibria, surface, forces.
# No OpenFOAM here (by design): it is tested and benchmarked on its own.
file(GLOB_RECURSE SNAPFOAM_SHELL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(snapfoamShell ${SNAPFOAM_SHELL_SOURCES})
add_library(snapfoam::shell ALIAS snapfoamShell)
target_include_directories(snapfoamShell PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(snapfoamShell PUBLIC Eigen3::Eigen)
snapfoam_shell_checks(snapfoamShell)

find_package(CGAL REQUIRED)
find_package(NLopt REQUIRED)
# GLOBAL: the apps that link snapfoam::shell live in sibling directories.
find_package(nlohmann_json 3 REQUIRED GLOBAL)
target_link_libraries(snapfoamShell PUBLIC CGAL::CGAL NLopt::nlopt nlohmann_json::nlohmann_json)
