# shellSimpleFoam: simpleFoam's SIMPLE iterations (its createFields.H, UEqn.H and pEqn.H,
# included from the OpenFOAM source tree as simpleFoam's own Make/options would) with the
# reduced shell coupled inside and the mesh moving with it.
# SPDX-License-Identifier: GPL-3.0-or-later
snapfoam_add_foam_app(shellSimpleFoam LINK snapfoam::shell
  OpenFOAM::incompressibleTurbulenceModels OpenFOAM::fvOptions OpenFOAM::sampling
  OpenFOAM::dynamicFvMesh OpenFOAM::dynamicMesh)
target_include_directories(shellSimpleFoam PRIVATE
  ${OpenFOAM_SOURCE_DIR}/applications/solvers/incompressible/simpleFoam
  ${OpenFOAM_SOURCE_DIR}/src/dynamicFvMesh/include)
