snapfoam_add_foam_app(shellContinuation LINK snapfoam::shell)
