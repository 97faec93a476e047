# SPDX-License-Identifier: GPL-3.0-or-later
snapfoam_add_foam_app(shellCouplingUpdate LINK snapfoam::shell)
