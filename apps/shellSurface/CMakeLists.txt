snapfoam_add_foam_app(shellSurface LINK snapfoam::shell)
