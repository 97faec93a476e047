snapfoam_add_foam_app(shellStep LINK snapfoam::shell)
