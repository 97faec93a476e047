snapfoam_add_foam_app(shellEquilibria LINK snapfoam::shell)
# The plot script is run from the source tree (no install step in this project).
target_compile_definitions(shellEquilibria PRIVATE SNAPFOAM_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")
